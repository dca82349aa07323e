#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| pta_walker_fuzz::foot_pressure_cdr(data));
