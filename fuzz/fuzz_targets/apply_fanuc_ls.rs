#![no_main]
//! Fuzz target `apply_fanuc_ls`: see `fuzz_checks::checks::apply_fanuc_ls`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::checks::apply_fanuc_ls(data));
