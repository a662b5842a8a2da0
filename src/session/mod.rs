//! The teach workflow as a state machine, and its journal.
