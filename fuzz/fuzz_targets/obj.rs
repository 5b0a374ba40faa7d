//! Any bytes as an OBJ file: an error naming it, or a valid mesh (gloss_fuzz::obj).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| gloss_fuzz::obj(data));
