//! Benchmarks of `apply` (not written yet).

fn main() {}
