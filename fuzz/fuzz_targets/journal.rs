#![no_main]
//! Fuzz target `journal`: see `fuzz_checks::checks::journal`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::checks::journal(data));
