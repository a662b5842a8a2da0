#![no_main]
//! Fuzz target `recording`: see `fuzz_checks::checks::recording`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::checks::recording(data));
