#![no_main]
//! Fuzz target `apply_csv`: see `fuzz_checks::checks::apply_csv`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::checks::apply_csv(data));
