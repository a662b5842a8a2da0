#![no_main]
//! Fuzz target `modbus_registers`: see `fuzz_checks::checks::modbus_registers`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_checks::checks::modbus_registers(data));
