//! What the command's test files share: running the binary and a fresh
//! folder per test.
#![allow(dead_code)] // each test file uses its own part

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A scene file: a Phong-shaded sphere named "ball", 64x48, under an
/// ambient and a point light.
pub const BALL_SCENE: &str = r#"
[render]
width = 64
height = 48
background = [0.1, 0.1, 0.1]

[camera]
eye = [0, 0, 4]
target = [0, 0, 0]
fov = 45

[[lights]]
type = "ambient"
color = [0.2, 0.2, 0.2]

[[lights]]
type = "point"
position = [3, 4, 5]

[[objects]]
name = "ball"
mesh = { shape = "uv_sphere" }
shading = "phong"
"#;

/// A path as the argument the binary takes.
pub fn arg(p: &Path) -> &str {
    p.to_str().expect("test paths are UTF-8")
}

/// The stdout of `gloss ARGS`, which must succeed.
pub fn gloss_ok(args: &[&str]) -> String {
    let o = gloss(args);
    assert!(
        o.status.success(),
        "gloss {}: {}",
        args.join(" "),
        stderr(&o)
    );
    stdout(&o)
}

/// The `gloss` binary run with `args`.
pub fn gloss(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gloss"))
        .args(args)
        .output()
        .expect("the gloss binary runs")
}

/// A fresh folder for one test of one file (`file` tells the files apart).
pub fn temp_dir(file: &str, test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gloss-{file}-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Fails with both streams when `o` is not a clean failure mentioning `needle`.
pub fn assert_fails_naming(o: &Output, needle: &str) {
    let (out, err) = (stdout(o), stderr(o));
    assert!(
        !o.status.success(),
        "expected failure, got success\nstdout: {out}\nstderr: {err}"
    );
    assert!(!err.contains("panicked"), "panicked:\n{err}");
    assert!(err.contains("error"), "no 'error' in stderr:\n{err}");
    assert!(
        err.contains(needle),
        "stderr does not name '{needle}':\n{err}"
    );
}

/// The RGBA bytes of an image file.
pub fn rgba(path: &std::path::Path) -> Vec<u8> {
    image::open(path).unwrap().into_rgba8().into_raw()
}
