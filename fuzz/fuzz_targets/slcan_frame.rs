#![no_main]
//! Fuzz target `slcan_frame`: see `fuzz_checks::checks::slcan_frame`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::checks::slcan_frame(data));
