#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| pta_walker_fuzz::imu_cdr(data));
