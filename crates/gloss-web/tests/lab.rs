//! The browser lab's functions, natively: what the page calls in its Web
//! Worker gives `gloss render`'s bytes (the library with 4 samples by
//! default), and every bad input is an error with the library's message.
//! The same functions in WebAssembly are checked in Chromium by
//! scripts/browser-test (tests/browser/check-lab.mjs).

use std::path::{Path, PathBuf};

use gloss::scene_file::{self, Format};
use gloss::{Encoding, RenderSettings, Renderer};
use gloss_web::{default_scene, json_to_toml, toml_to_json, vocabulary, Lab};

/// The library's render of `scene` with `gloss render`'s default samples,
/// 8-bit with the scene's display transform.
fn native(mut scene: gloss::Scene) -> Vec<u8> {
    if scene.settings.samples == 0 {
        scene.settings.samples = RenderSettings::DEFAULT_PICTURE_SAMPLES;
    }
    let frame = Renderer::new(2).unwrap().render(&scene).unwrap();
    frame.to_rgba8(scene.settings.display())
}

/// The default scene's text at `w` × `h`.
fn default_at(w: u32, h: u32) -> String {
    default_scene()
        .replace("width = 800", &format!("width = {w}"))
        .replace("height = 600", &format!("height = {h}"))
}

fn assets() -> Option<PathBuf> {
    let dir = std::env::var_os("GLOSS_ASSETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets"));
    if dir.is_dir() {
        Some(dir)
    } else {
        println!(
            "SKIPPED: the lab's model tests because the shared assets ({}) are missing (set GLOSS_ASSETS)",
            dir.display()
        );
        None
    }
}

#[test]
fn the_default_scene_file_is_the_built_in_scene_byte_for_byte() {
    let lab = Lab::new();
    let picture = lab.render(&default_at(160, 120)).unwrap();
    assert_eq!((picture.width(), picture.height()), (160, 120));
    let built_in = gloss::default_scene(160, 120).unwrap();
    assert_eq!(picture.bytes(), native(built_in).as_slice());
    assert!(picture.warnings().is_empty());
    // And at the size the file gives, as `gloss render docs/examples/teapot.toml` renders it.
    let loaded =
        scene_file::from_str(default_scene().as_str(), Format::Toml, Path::new("t.toml")).unwrap();
    let mut built_in = gloss::default_scene(800, 600).unwrap();
    built_in.settings.samples = 1;
    let mut from_file = loaded.scene;
    from_file.settings.samples = 1;
    let r = Renderer::new(2).unwrap();
    assert_eq!(
        r.render(&from_file).unwrap().to_rgba8(Encoding::Srgb),
        r.render(&built_in).unwrap().to_rgba8(Encoding::Srgb)
    );
}

#[test]
fn a_scene_that_says_its_samples_keeps_them() {
    let lab = Lab::new();
    let text = default_at(64, 48).replace("[render]\n", "[render]\nsamples = 1\n");
    let mut scene = gloss::default_scene(64, 48).unwrap();
    scene.settings.samples = 1;
    assert_eq!(
        lab.render(&text).unwrap().bytes(),
        native(scene.clone()).as_slice()
    );
    scene.settings.samples = 4;
    assert_ne!(lab.render(&text).unwrap().bytes(), native(scene).as_slice());
}

#[test]
fn the_scene_document_round_trips_through_json_to_the_same_picture() {
    let lab = Lab::new();
    let text = default_at(96, 72);
    let json = toml_to_json(&text).unwrap();
    let doc: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(doc["camera"]["fov"], 35);
    assert_eq!(doc["objects"][0]["mesh"]["shape"], "teapot");
    let back = json_to_toml(&json).unwrap();
    assert_eq!(
        lab.render(&back).unwrap().bytes(),
        lab.render(&text).unwrap().bytes()
    );
}

#[test]
fn bad_text_is_an_error_with_line_and_column() {
    let err = toml_to_json("[render]\nwidth = = 3\n").unwrap_err();
    assert!(err.0.starts_with("lab.toml:2:"), "{err}");
    let lab = Lab::new();
    let err = lab.render("[render]\nwidth = 0\n").unwrap_err();
    assert!(err.0.starts_with("lab.toml:2:"), "{err}");
    assert!(err.0.contains("width"), "{err}");
    let err = json_to_toml("[1, 2]").unwrap_err();
    assert!(err.0.starts_with("scene document:"), "{err}");
    let err = lab.render_pass(&default_at(8, 8), "mip_levle").unwrap_err();
    assert!(err.0.contains("unknown pass \"mip_levle\""), "{err}");
    assert!(err.0.contains("mip_level"), "{err}");
}

#[test]
fn files_the_page_was_given_are_read_by_name_and_bad_ones_are_errors() {
    let mut lab = Lab::new();
    lab.add_file(
        "tri.obj",
        b"v -1 -1 0\nv 1 -1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n",
    );
    lab.add_file("not-an-image.png", b"hello");
    assert_eq!(lab.file_names(), ["not-an-image.png", "tri.obj"]);
    let scene = |texture: &str| {
        format!(
            "[render]\nwidth = 32\nheight = 24\n[[lights]]\ntype = \"ambient\"\n\
             [[objects]]\nmesh = \"tri.obj\"\n{texture}"
        )
    };
    let picture = lab.render(&scene("")).unwrap();
    assert!(picture
        .bytes()
        .chunks(4)
        .any(|p| p != &picture.bytes()[..4]));
    let err = lab
        .render(&scene("texture = { image = \"not-an-image.png\" }\n"))
        .unwrap_err();
    assert!(err.0.contains("not-an-image.png"), "{err}");
    let err = lab
        .render(&scene("texture = { image = \"gone.png\" }\n"))
        .unwrap_err();
    assert!(err.0.contains("gone.png"), "{err}");
    lab.add_file("broken.obj", b"v 1 2\nf 1 2 3\n");
    let err = lab.model_scene("broken.obj", 32, 24).unwrap_err();
    assert!(err.0.contains("broken.obj:1"), "{err}");
    lab.clear_files();
    assert!(lab.file_names().is_empty());
}

#[test]
fn a_model_scene_renders_as_gloss_render_renders_the_model() {
    let Some(assets) = assets() else { return };
    let dir = assets.join("assimp-obj");
    let mut lab = Lab::new();
    for name in [
        "spider.obj",
        "spider.mtl",
        "SpiderTex.jpg",
        "drkwood2.jpg",
        "engineflare1.jpg",
        "wal67ar_small.jpg",
        "wal69ar_small.jpg",
    ] {
        lab.add_file(name, &std::fs::read(dir.join(name)).unwrap());
    }
    let text = lab.model_scene("spider.obj", 120, 90).unwrap();
    let picture = lab.render(&text).unwrap();
    let model =
        scene_file::load_model(&dir.join("spider.obj"), 120, 90, gloss::Limits::default()).unwrap();
    assert_eq!(picture.bytes(), native(model.scene).as_slice(), "{text}");
}

#[test]
fn a_trace_ends_in_the_pictures_bytes() {
    let lab = Lab::new();
    let text = default_at(80, 60);
    let picture = lab.render(&text).unwrap();
    for (x, y) in [(40, 30), (10, 50), (0, 0)] {
        let trace = lab.trace(&text, x, y).unwrap();
        let json: serde_json::Value = serde_json::from_str(&trace.json()).unwrap();
        let i = ((y * 80 + x) * 4) as usize;
        let bytes: Vec<u64> = json["display"]["bytes"]
            .as_array()
            .unwrap_or_else(|| panic!("no display.bytes in {json}"))
            .iter()
            .map(|v| v.as_u64().unwrap())
            .collect();
        let want: Vec<u64> = picture.bytes()[i..i + 4]
            .iter()
            .map(|&b| b as u64)
            .collect();
        assert_eq!(bytes, want, "pixel ({x}, {y})");
        assert!(trace.text().contains(&format!("({x}, {y})")));
    }
    assert!(lab.trace(&text, 80, 0).is_err());
}

#[test]
fn a_framed_camera_looks_at_the_objects() {
    let lab = Lab::new();
    let json: serde_json::Value =
        serde_json::from_str(&lab.framed_camera(&default_at(64, 48), 0.0, 0.0).unwrap()).unwrap();
    let eye: Vec<f64> = json["eye"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let target: Vec<f64> = json["target"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    // From the front (+z), level with the target.
    assert!(eye[2] > target[2] + 1.0, "{json}");
    assert!(
        (eye[0] - target[0]).abs() < 1e-4 && (eye[1] - target[1]).abs() < 1e-4,
        "{json}"
    );
    // The text is a camera the scene file takes.
    let camera = format!(
        "[camera]\neye = {}\ntarget = {}\nfov = {}\n",
        json["eye"], json["target"], json["fov"]
    );
    let text = default_at(64, 48);
    let (before, after) = text.split_once("[camera]").unwrap();
    let rest = after.split_once("[[lights]]").unwrap().1;
    lab.render(&format!(
        "{before}{camera}near = 0.1\nfar = 50\n[[lights]]{rest}"
    ))
    .unwrap();
}

#[test]
fn the_vocabulary_is_the_scene_files_words() {
    let v: serde_json::Value = serde_json::from_str(&vocabulary()).unwrap();
    let has = |key: &str, word: &str| v[key].as_array().unwrap().iter().any(|w| w == word);
    assert!(has("shadings", "gouraud") && has("procedurals", "lecture_bump"));
    assert!(has("filters", "ewa") && has("surfaces", "cylinder") && has("o_mappings", "centroid"));
    assert!(has("passes", "mip_level") && has("shapes", "teapot"));
    // Each shape is a shape the scene file knows.
    for shape in v["shapes"].as_array().unwrap() {
        let text =
            format!("[render]\nwidth = 8\nheight = 8\n[[objects]]\nmesh = {{ shape = {shape} }}\n");
        Lab::new()
            .render(&text)
            .unwrap_or_else(|e| panic!("{shape}: {e}"));
    }
}

#[test]
fn the_lab_refuses_what_would_exhaust_a_pages_memory_with_a_message() {
    let lab = Lab::new();
    let err = lab
        .render("[render]\nwidth = 8192\nheight = 4096\n")
        .unwrap_err();
    assert!(err.0.contains("up to 16777216 pixels"), "{err}");
    assert!(err.0.contains("8192 x 4096 = 33554432"), "{err}");
    let err = lab
        .render("[render]\nwidth = 2048\nheight = 2048\nsupersample = 4\n")
        .unwrap_err();
    assert!(err.0.contains("2048 x 2048 x 4² = 67108864"), "{err}");
    // 4096 x 4096 f32 RGBA is 256 MiB: over the lab's 128 MiB per texture.
    let big = "[render]\nwidth = 8\nheight = 8\n[[objects]]\nmesh = { shape = \"cube\" }\n\
               texture = { procedural = \"checker\", size = 4096 }\n";
    let err = lab.render(big).unwrap_err();
    assert!(err.0.contains("lab.toml:"), "{err}");
    // A scene may lower the limits further.
    let lower = "[render]\nwidth = 8\nheight = 8\ntexture_limits = { max_width = 64, max_height = 64, max_bytes = 1000000 }\n\
                 [[objects]]\nmesh = { shape = \"cube\" }\ntexture = { procedural = \"checker\", size = 128 }\n";
    assert!(lab.render(lower).is_err());
    assert!(lab
        .render(&lower.replace("size = 128", "size = 64"))
        .is_ok());
    // A plane of 2048 x 2048 quads: under the command's 4 GiB budget, over
    // the lab's 1 GiB, refused at its key before any vertex is made; a
    // scene cannot raise the lab's budget.
    let plane = "[render]\nwidth = 8\nheight = 8\n\
                 [[objects]]\nmesh = { shape = \"plane\", subdivisions = 2048 }\n";
    assert!(
        gloss::scene_file::parse(plane, gloss::scene_file::Format::Toml, "p.toml".as_ref())
            .unwrap()
            .build_in(&gloss::resolve::Memory::default())
            .is_ok()
    );
    for text in [
        plane.to_string(),
        plane.replace("height = 8\n", "height = 8\nmemory_limit = \"8 GiB\"\n"),
    ] {
        let err = lab.render(&text).unwrap_err();
        assert!(err.0.starts_with("lab.toml:"), "{err}");
        assert!(
            err.0.contains("objects[0].mesh") && err.0.contains("over the memory limit of 1.0 GiB"),
            "{err}"
        );
    }
}

#[test]
fn a_scene_text_over_the_scene_file_limit_is_refused_before_parsing() {
    let big = "#".repeat(gloss::scene_file::MAX_SCENE_FILE_BYTES as usize + 1);
    let err = toml_to_json(&big).unwrap_err();
    assert!(
        err.0
            .starts_with("limit exceeded: lab.toml: a scene file may be at most"),
        "{err}"
    );
    assert!(Lab::new().render(&big).is_err());
}
