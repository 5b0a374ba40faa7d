//! Any bytes as each image format the library decodes, under limits (gloss_fuzz::image).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| gloss_fuzz::image(data));
