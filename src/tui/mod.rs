//! The terminal UI: model / update / view over the teach session.
