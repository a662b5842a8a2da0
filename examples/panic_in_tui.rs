//! A panic while the terminal UI is up, for `tests/tui_tmux.rs`: the terminal must be back
//! (cooked mode, the main screen, the cursor shown) before the panic is reported, whether a
//! worker thread panics (the event loop notices and ends) or the main thread does (unwinding).
//! It uses the very `TerminalGuard` and panic hook of `teach-station tui`; the product has no
//! switch that makes it panic.
//!
//! `cargo run --example panic_in_tui -- worker` (or `main`), in a terminal.

use std::time::{Duration, Instant};

use ratatui::widgets::Paragraph;
use teach_station::tui::terminal::TerminalGuard;

fn main() {
    let which = std::env::args().nth(1).unwrap_or_default();
    let mut guard = match TerminalGuard::enter() {
        Ok(guard) => guard,
        Err(err) => {
            eprintln!("panic_in_tui: {err}");
            std::process::exit(2);
        }
    };
    let drawn = guard
        .terminal()
        .draw(|f| f.render_widget(Paragraph::new("UP AND RUNNING"), f.area()));
    if drawn.is_err() {
        std::process::exit(2);
    }
    std::thread::sleep(Duration::from_millis(300));
    if which == "worker" {
        let worker = std::thread::spawn(|| panic!("a worker thread panicked on purpose"));
        let _ = worker.join();
        // The event loop's check: the hook has flagged the panic.
        let deadline = Instant::now() + Duration::from_secs(5);
        while !guard.stop_requested() && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(10));
        }
        let stopped = guard.stop_requested();
        drop(guard);
        std::process::exit(if stopped { 3 } else { 4 });
    }
    panic!("the main thread panicked on purpose");
}
