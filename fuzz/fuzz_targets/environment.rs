//! Any bytes as the images of an environment: six faces, cross, panoramas (gloss_fuzz::environment).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| gloss_fuzz::environment(data));
