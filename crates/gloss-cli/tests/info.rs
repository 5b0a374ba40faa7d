//! `gloss info` reads images only to their headers unless `--decode` is
//! given: the description is the same either way, the limits are checked
//! either way, and an image whose pixels are broken is described without
//! an error (it is only an error once its pixels are read).

mod common;

use std::path::PathBuf;

use common::gloss;

fn temp_dir(test: &str) -> PathBuf {
    common::temp_dir("info", test)
}

/// A `w` × `h` RGB PNG; with `broken`, its pixel data (the IDAT chunk's
/// zlib stream) is garbage behind a valid header: the decoder fails only
/// once it reads the pixels.
fn png(w: u32, h: u32, broken: bool) -> Vec<u8> {
    let mut bytes = Vec::new();
    let img = image::RgbImage::from_pixel(w, h, image::Rgb([200, 100, 50]));
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .unwrap();
    if broken {
        let at = bytes.windows(4).position(|c| c == b"IDAT").unwrap() + 4;
        let len = u32::from_be_bytes(bytes[at - 8..at - 4].try_into().unwrap()) as usize;
        bytes[at..at + len].iter_mut().for_each(|b| *b = 0xA5);
    }
    bytes
}

/// A scene with an image texture, a cube-map background of six faces and
/// a cross-layout reflection.
fn scene(dir: &std::path::Path, broken: bool) -> PathBuf {
    std::fs::write(dir.join("wood.png"), png(96, 64, broken)).unwrap();
    std::fs::create_dir_all(dir.join("sky")).unwrap();
    for face in ["px", "nx", "py", "ny", "pz", "nz"] {
        std::fs::write(dir.join(format!("sky/{face}.png")), png(32, 32, broken)).unwrap();
    }
    std::fs::write(dir.join("cross.png"), png(64, 48, broken)).unwrap();
    let path = dir.join("scene.toml");
    std::fs::write(
        &path,
        r#"
[render]
environment = { cube = "sky/" }
[[objects]]
mesh = { shape = "cube" }
texture = { image = "wood.png" }
reflection = { environment = { cross = "cross.png" } }
"#,
    )
    .unwrap();
    path
}

#[test]
fn info_reads_headers_only_and_says_the_same_as_decoding() {
    let dir = temp_dir("same");
    let path = scene(&dir, false);
    let path = path.to_str().unwrap();
    let (headers, decoded) = (gloss(&["info", path]), gloss(&["info", "--decode", path]));
    assert!(headers.status.success() && decoded.status.success());
    let text = String::from_utf8_lossy(&headers.stdout);
    assert_eq!(text, String::from_utf8_lossy(&decoded.stdout));
    for words in [
        "environment (background): cube map, faces 32x32",
        "diffuse map: 96x64 (7 levels)",
        "reflection: cube map, faces 16x16",
    ] {
        assert!(text.contains(words), "no '{words}' in:\n{text}");
    }
}

#[test]
fn info_does_not_decode_pixels_unless_asked() {
    let dir = temp_dir("broken");
    let path = scene(&dir, true);
    let path = path.to_str().unwrap();
    let headers = gloss(&["info", path]);
    assert!(
        headers.status.success(),
        "{}",
        String::from_utf8_lossy(&headers.stderr)
    );
    let decoded = gloss(&["info", "--decode", path]);
    let err = String::from_utf8_lossy(&decoded.stderr);
    assert!(!decoded.status.success() && err.contains("px.png"), "{err}");
}

#[test]
fn info_checks_the_limits_from_the_headers() {
    let dir = temp_dir("limits");
    let path = scene(&dir, false);
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(
        &path,
        text.replace(
            "[render]",
            "[render]\ntexture_limits = { max_width = 64, max_height = 64 }",
        ),
    )
    .unwrap();
    let o = gloss(&["info", path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("wood.png: image size 96x64 exceeds the limit 64x64"),
        "{err}"
    );
}
