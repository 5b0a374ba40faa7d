//! Any bytes as an OBJ file (no MTL is read): an error or a valid mesh,
//! never a panic.
#![no_main]

use std::path::Path;

use gloss::obj::load_from_str;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(obj) = load_from_str(&text, Path::new("fuzz.obj"), None) {
        assert!(obj.mesh.validate().is_ok(), "the loader returned an invalid mesh");
    }
});
