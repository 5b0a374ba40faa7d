//! A glTF JSON and its buffer bytes, through resolve::Memory (gloss_fuzz::gltf).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| gloss_fuzz::gltf(data));
