//! Serial (placeholder).
