#![no_main]
//! Fuzz target `serial_reply`: see `fuzz_checks::checks::serial_reply`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::checks::serial_reply(data));
