//! Replay: recompute a journaled session from its touches and check every result it journaled.
//!
//! The journal keeps each touch's tool-tip point and flange pose exactly (JSON numbers that
//! read back to the same bits), so solving them again gives the very result the session
//! showed; any difference is reported with the event it came from.

use std::path::Path;

use super::error::SessionError;
use super::event::{Event, SolveResult};
use super::journal;
use super::state::SessionState;

/// A journal recomputed.
#[derive(Debug, Clone)]
pub struct Replayed {
    /// The state after every event.
    pub state: SessionState,
    /// How many journaled results were recomputed and found equal.
    pub results_checked: usize,
    /// The result recomputed from the final touches (None while a role lacks its minimum).
    pub result: Option<SolveResult>,
    /// Bytes of a torn last line that were left out (a write cut short by a crash).
    pub torn_tail: usize,
}

/// Replays the journal at `path`.
pub fn replay(path: &Path) -> Result<Replayed, SessionError> {
    replay_contents(journal::read(path)?)
}

/// Replays a journal already read ([`journal::parse`]); the fuzz target feeds it bytes.
pub fn replay_contents(contents: journal::Contents) -> Result<Replayed, SessionError> {
    let events = &contents.events;
    let mut state = SessionState::from_events(&events[..1])?;
    let mut results_checked = 0;
    for (i, event) in events.iter().enumerate().skip(1) {
        if let Event::Result(journaled) = event {
            let recomputed = state.solve().transpose()?;
            let same = recomputed.as_ref().is_some_and(|r| {
                r.solution == journaled.solution && r.touches == journaled.touches
            });
            if !same {
                return Err(SessionError::Event {
                    number: i + 1,
                    event: event.name(),
                    message: match recomputed {
                        Some(_) => "the result recomputed from the touches differs from the one \
                                    journaled (another build of the calibration?)"
                            .to_string(),
                        None => "a result journaled where the touches give none".to_string(),
                    },
                });
            }
            results_checked += 1;
        }
        state.apply(event)?;
    }
    let result = state.solve().transpose()?;
    Ok(Replayed {
        state,
        results_checked,
        result,
        torn_tail: contents.torn_tail,
    })
}
