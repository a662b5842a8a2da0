//! The terminal: raw mode and the alternate screen on the way in, and always back out.
//!
//! Back out on every way the program can end but `kill -9`: a normal return, an error (the
//! guard's `Drop`), a panic on any thread (a panic hook that restores first, then reports, and
//! ends the event loop), and SIGTERM, SIGINT, SIGHUP and SIGQUIT (flags the event loop checks;
//! it then returns normally). Without a terminal it refuses at once, saying so.

use std::io::{self, Stdout, stdout};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use crossterm::execute;
use crossterm::terminal::{
    Clear, ClearType, EnterAlternateScreen, LeaveAlternateScreen, disable_raw_mode, enable_raw_mode,
};
use ratatui::Terminal;
use ratatui::backend::CrosstermBackend;

/// Puts the terminal back as it was: leaves raw mode and the alternate screen, shows the cursor.
pub fn restore() {
    let _ = disable_raw_mode();
    let _ = execute!(stdout(), LeaveAlternateScreen, crossterm::cursor::Show);
}

/// While alive, the terminal is in raw mode on the alternate screen; dropping it restores it.
pub struct TerminalGuard {
    terminal: Terminal<CrosstermBackend<Stdout>>,
    stop: Arc<AtomicBool>,
}

/// Set by the panic hook: a panic on any thread ends the event loop (the terminal is restored
/// already, so the screen cannot go on).
static PANICKED: AtomicBool = AtomicBool::new(false);

fn install_panic_hook() {
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        PANICKED.store(true, Ordering::Relaxed);
        restore();
        previous(info);
    }));
}

impl TerminalGuard {
    /// Enters raw mode and the alternate screen, installs the panic hook and the signal flags.
    pub fn enter() -> io::Result<Self> {
        use std::io::IsTerminal;
        if !io::stdin().is_terminal() || !io::stdout().is_terminal() {
            return Err(io::Error::other(
                "the terminal UI needs a terminal on stdin and stdout: run it in one, or run \
                 `teach-station demo` for the whole pipeline without a terminal",
            ));
        }
        let stop = Arc::new(AtomicBool::new(false));
        for signal in [
            signal_hook::consts::SIGTERM,
            signal_hook::consts::SIGINT,
            signal_hook::consts::SIGHUP,
            signal_hook::consts::SIGQUIT,
        ] {
            signal_hook::flag::register(signal, Arc::clone(&stop))?;
        }
        install_panic_hook();
        enable_raw_mode()?;
        // From here on a failure must restore: build the guard before anything else can fail.
        let backend = CrosstermBackend::new(stdout());
        let terminal = match Terminal::new(backend) {
            Ok(t) => t,
            Err(err) => {
                restore();
                return Err(err);
            }
        };
        let guard = Self { terminal, stop };
        // A blank alternate screen (without asking the terminal where its cursor is, which a
        // terminal that does not answer would make wait).
        execute!(stdout(), EnterAlternateScreen, Clear(ClearType::All))?;
        Ok(guard)
    }

    /// The terminal to draw on.
    pub fn terminal(&mut self) -> &mut Terminal<CrosstermBackend<Stdout>> {
        &mut self.terminal
    }

    /// Whether a signal asked the program to end, or a thread panicked.
    pub fn stop_requested(&self) -> bool {
        self.stop.load(Ordering::Relaxed) || PANICKED.load(Ordering::Relaxed)
    }
}

impl Drop for TerminalGuard {
    fn drop(&mut self) {
        restore();
    }
}
