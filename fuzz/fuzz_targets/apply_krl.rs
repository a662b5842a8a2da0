#![no_main]
//! Fuzz target `apply_krl`: see `fuzz_checks::checks::apply_krl`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::checks::apply_krl(data));
