#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    cspace::fuzzing::xacro_expression(data);
});
