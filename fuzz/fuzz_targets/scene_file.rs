//! Any bytes as a scene file (TOML and JSON): an error or a scene, never a
//! panic. Parsing stops before meshes are loaded from disk.
#![no_main]

use std::path::Path;

use gloss::scene_file::{parse, Format};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = parse(text, Format::Toml, Path::new("fuzz.toml"));
        let _ = parse(text, Format::Json, Path::new("fuzz.json"));
    }
});
