#![no_main]
//! Fuzz target `apply_json`: see `fuzz_checks::checks::apply_json`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::checks::apply_json(data));
