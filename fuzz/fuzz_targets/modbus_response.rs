#![no_main]
//! Fuzz target `modbus_response`: see `fuzz_checks::checks::modbus_response`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::checks::modbus_response(data));
