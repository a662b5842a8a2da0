#![no_main]
//! Fuzz target `result_file`: see `fuzz_checks::checks::result_file`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::checks::result_file(data));
