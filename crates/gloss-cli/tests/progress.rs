//! The progress display of `gloss render` (src/progress.rs) as a user sees
//! it: on a terminal — here a pseudo-terminal made by util-linux's
//! `script` — each slow step shows with its name; when stderr is not a
//! terminal nothing of it is printed.

use std::path::PathBuf;
use std::process::Command;

/// Two mirrors reflecting each other for eight bounces: the scene-made maps
/// take most of the time, long enough for the display to show them.
const MIRRORS: &str = r#"
[render]
width = 160
height = 120
bounces = 8
[[lights]]
type = "directional"
direction = [-1, -1, -1]
shadows = true
[[objects]]
mesh = { shape = "uv_sphere" }
transform = { translate = [-1.2, 0, 0] }
reflection = { environment = "scene", face_size = 160 }
[[objects]]
mesh = { shape = "uv_sphere" }
transform = { translate = [1.2, 0, 0] }
reflection = { environment = "scene", face_size = 160 }
"#;

/// The scene file and an output path in a fresh folder of test `name`.
fn scene(name: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("gloss-progress-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("mirrors.toml");
    std::fs::write(&scene, MIRRORS).unwrap();
    (scene, dir.join("out.png"))
}

/// What a terminal shows, without colours and cursor moves, one line per
/// redraw.
fn plain(bytes: &[u8]) -> String {
    let text = String::from_utf8_lossy(bytes);
    let mut out = String::new();
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\u{1b}' => {
                // CSI: ESC [ parameters final-byte.
                if chars.peek() == Some(&'[') {
                    chars.next();
                    for c in chars.by_ref() {
                        if c.is_ascii_alphabetic() {
                            break;
                        }
                    }
                }
            }
            '\r' => out.push('\n'),
            c => out.push(c),
        }
    }
    out
}

#[test]
fn a_terminal_sees_each_stage_by_name() {
    if Command::new("script").arg("--version").output().is_err() {
        panic!("util-linux `script` is needed for this test (apt install util-linux)");
    }
    let (scene, out) = scene("terminal");
    let command = format!(
        "{} render {} -o {}",
        env!("CARGO_BIN_EXE_gloss"),
        scene.display(),
        out.display()
    );
    let o = Command::new("script")
        .args(["-qec", &command, "/dev/null"])
        .env("GLOSS_BAR_DELAY_MS", "0")
        .output()
        .unwrap();
    let shown = plain(&o.stdout);
    assert!(o.status.success(), "{shown}");
    // Which rounds the display catches depends on the machine's speed.
    for words in [
        "rendering the reflections made from the scene (bounce ",
        " of 8): ",
        " of 96 cube faces",
    ] {
        assert!(shown.contains(words), "no '{words}' in:\n{shown}");
    }
    assert!(shown.contains("out.png: 160x120"), "{shown}");
}

#[test]
fn a_pipe_sees_no_bar() {
    let (scene, out) = scene("pipe");
    let o = Command::new(env!("CARGO_BIN_EXE_gloss"))
        .args([
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .env("GLOSS_BAR_DELAY_MS", "0")
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(String::from_utf8_lossy(&o.stderr), "");
}
