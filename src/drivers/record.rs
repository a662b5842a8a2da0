//! Record (placeholder).
