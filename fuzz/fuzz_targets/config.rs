//! Fuzz target: `monoslam::fuzzing::scene_and_config` (see there for what it checks).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| monoslam::fuzzing::scene_and_config(data));
