//! Any bytes as a TOML scene file: parsed, built through in-memory files, rendered small (gloss_fuzz::scene_file).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| gloss_fuzz::scene_file(
    data,
    gloss::scene_file::Format::Toml
));
