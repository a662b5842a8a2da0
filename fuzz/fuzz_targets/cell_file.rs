#![no_main]
//! Fuzz target `cell_file`: see `fuzz_checks::checks::cell_file`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::checks::cell_file(data));
