#![no_main]
//! Fuzz target `points_file`: see `fuzz_checks::checks::points_file`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::checks::points_file(data));
