//! Any bytes as an image file under the default decode limits: an error or a
//! texture, never a panic and never an allocation past the limits.
#![no_main]

use gloss::image::load;
use gloss::{ColorSpace, Limits};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir().join(format!("gloss-fuzz-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    for ext in ["png", "jpg", "hdr", "exr", "tga", "bmp"] {
        let path = dir.join(format!("input.{ext}"));
        if std::fs::write(&path, data).is_ok() {
            let limits = Limits { max_width: 4096, max_height: 4096, max_bytes: 256 << 20 };
            let _ = load(&path, ColorSpace::Srgb, &limits);
        }
    }
});
