//! Benchmarks of `session` (not written yet).

fn main() {}
