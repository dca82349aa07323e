#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| pta_walker_fuzz::get_parameter_types_cdr(data));
