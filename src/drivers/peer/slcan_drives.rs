//! slcan drives peer (placeholder).
