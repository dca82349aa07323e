#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| pta_walker_fuzz::joint_states_cdr(data));
