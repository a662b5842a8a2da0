//! CAN (placeholder).
