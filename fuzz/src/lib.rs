//! The checks behind the fuzz targets, shared with the main crate's `tests/fuzz_regressions.rs`.

pub mod checks;
