//! Benchmarks of `kinematics` (not written yet).

fn main() {}
