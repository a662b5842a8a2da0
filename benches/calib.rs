//! Benchmarks of `calib` (not written yet).

fn main() {}
