//! The teach workflow as a state machine that knows no terminal and no clock, and its journal.
//!
//! Every step of a session is an [`Event`] appended to the [`Journal`] and synced to disk before
//! it is shown as done; the live session, `--resume` and `replay` rebuild their state by applying
//! the same events, so a resumed or replayed session is the live one, bit for bit.

pub mod event;
pub mod journal;
pub mod still;

pub use event::Event;
pub use journal::{Journal, JournalError};
pub use still::StillDetector;
