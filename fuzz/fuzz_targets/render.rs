//! A random small scene rendered on one and two threads: same bytes, finite values (gloss_fuzz::render).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| gloss_fuzz::render(data));
