#![no_main]
//! Fuzz target `apply_rapid`: see `fuzz_checks::checks::apply_rapid`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::checks::apply_rapid(data));
