//! Fuzz target: `monoslam::fuzzing::limits` (see there for what it checks).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| monoslam::fuzzing::limits(data));
