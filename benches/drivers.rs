//! Benchmarks of `drivers` (not written yet).

fn main() {}
