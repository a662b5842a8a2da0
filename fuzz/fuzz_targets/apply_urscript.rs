#![no_main]
//! Fuzz target `apply_urscript`: see `fuzz_checks::checks::apply_urscript`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::checks::apply_urscript(data));
