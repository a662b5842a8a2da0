//! The event loop: keys from the terminal and answers from the feed go through
//! [`update`](super::update::update), effects go to the feed, the model is drawn.

use std::io;
use std::sync::mpsc::{Receiver, TryRecvError};
use std::time::Duration;

use crossterm::event::{self, Event, KeyEventKind};

use super::feed::Feed;
use super::model::{LinkStatus, Model};
use super::terminal::TerminalGuard;
use super::update::{Msg, update};
use super::view::view;

/// How long the loop waits for a key before it looks at the feed again.
const POLL: Duration = Duration::from_millis(20);

/// Runs the TUI until the operator quits or a signal arrives; answers the final model.
pub fn run_loop(mut model: Model, mut feed: Feed, inbox: Receiver<Msg>) -> io::Result<Model> {
    let mut guard = TerminalGuard::enter()?;
    guard.terminal().clear()?;
    let mut dirty = true;
    let mut feed_alive = true;
    while !model.quit {
        if dirty {
            guard.terminal().draw(|frame| view(&model, frame))?;
            dirty = false;
        }
        let mut effects = Vec::new();
        if event::poll(POLL)? {
            match event::read()? {
                Event::Key(key) if key.kind != KeyEventKind::Release => {
                    effects.extend(update(&mut model, Msg::Key(key)));
                    dirty = true;
                }
                Event::Resize(..) => dirty = true,
                _ => {}
            }
        }
        while feed_alive {
            match inbox.try_recv() {
                Ok(msg) => {
                    effects.extend(update(&mut model, msg));
                    dirty = true;
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    feed_alive = false;
                    model.link = LinkStatus::Fault("the feed thread stopped".into());
                    dirty = true;
                }
            }
        }
        if guard.stop_requested() {
            update(&mut model, Msg::Terminate);
        }
        for effect in effects {
            feed.send(effect);
        }
    }
    drop(guard);
    feed.stop();
    Ok(model)
}
