//! Fuzz target: `monoslam::fuzzing::track_parser` (see there for what it checks).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| monoslam::fuzzing::track_parser(data));
