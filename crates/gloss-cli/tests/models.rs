//! A model file shown alone (`gloss render model.obj`, `.gltf`, `.glb`):
//! framed and lit by default, its camera set by the command's flags, its
//! normals made with the default crease angle; and what a broken one says.

mod common;

use std::path::PathBuf;

use common::{assert_fails_naming, gloss, rgba, stderr, stdout};

/// A fresh folder for one test.
fn temp_dir(test: &str) -> PathBuf {
    common::temp_dir("models", test)
}

fn test_data(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../gloss/tests/data")
        .join(rel)
}

/// Pixels of an RGBA image whose colour is not the corner's (the background).
fn drawn_pixels(rgba: &[u8]) -> usize {
    let bg = &rgba[..4];
    rgba.chunks(4).filter(|p| *p != bg).count()
}

#[test]
fn renders_a_gltf_file_alone_framed() {
    let dir = temp_dir("gltf-alone");
    let out = dir.join("tri.png");
    let model = test_data("scenes/tri.gltf");
    let o = gloss(&[
        "render",
        model.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "64x48",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("64x48, 1 object(s)"), "{}", stdout(&o));
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (64, 48));
    // The framed triangle covers a good part of the picture, not all of it.
    let n = drawn_pixels(&img.into_rgba8().into_raw());
    assert!(n > 64 * 48 / 10 && n < 64 * 48, "{n} pixels drawn");
}

#[test]
fn info_describes_a_gltf_and_an_obj_file_alone() {
    let model = test_data("scenes/tri.gltf");
    let o = gloss(&["info", model.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("[0] tri/tri"), "{out}");
    assert!(out.contains("tri.gltf (glTF)"), "{out}");
    assert!(out.contains("3 vertices, 1 triangles"), "{out}");
    assert!(out.contains("cull none"), "doubleSided: {out}");
    assert!(out.contains("lights: 3"), "{out}");
    // The default camera looks at the middle of the bounds: the triangle
    // (0..1, 0..1 at z = 0) moved by its node's x = 1.
    assert!(out.contains("target (1.5, 0.5, 0)"), "{out}");

    let obj = test_data("scenes/tri.obj");
    let o = gloss(&["info", obj.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("objects: 1"), "{}", stdout(&o));
}

#[test]
fn renders_the_shared_box_glb_alone() {
    let assets = std::env::var_os("GLOSS_ASSETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets")
        });
    let glb = assets.join("gltf/BoxTextured/glTF-Binary/BoxTextured.glb");
    if !glb.is_file() {
        println!(
            "SKIPPED: renders_the_shared_box_glb_alone because {} is missing (set GLOSS_ASSETS)",
            glb.display()
        );
        return;
    }
    let dir = temp_dir("glb-alone");
    let out = dir.join("box.png");
    let o = gloss(&[
        "render",
        glb.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "80x60",
        "--filter",
        "nearest",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("no textures"), "{}", stderr(&o));
    let rgba = rgba(&out);
    let n = drawn_pixels(&rgba);
    assert!(n > 80 * 60 / 8, "{n} pixels drawn");
    // The centre pixel is the box.
    let c = ((30 * 80 + 40) * 4) as usize;
    assert_ne!(&rgba[c..c + 4], &rgba[..4]);
}

#[test]
fn a_broken_model_is_a_clear_error() {
    let dir = temp_dir("broken-model");
    let bad = dir.join("bad.glb");
    std::fs::write(&bad, b"glTF\x02\x00\x00\x00garbage").unwrap();
    let o = gloss(&[
        "render",
        bad.to_str().unwrap(),
        "-o",
        dir.join("x.png").to_str().unwrap(),
    ]);
    assert_fails_naming(&o, "bad.glb");
    assert!(!stderr(&o).contains("model.toml"), "{}", stderr(&o));
    let o = gloss(&["info", dir.join("missing.gltf").to_str().unwrap()]);
    assert_fails_naming(&o, "missing.gltf");
}

/// A 2-unit cube without normals, as an OBJ.
const CUBE_OBJ: &str =
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n\
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1 5 8 4\nf 2 3 7 6\n";

/// The bounding box of the pixels that are not the background (the top
/// left pixel's colour), as (x0, y0, x1, y1), and the picture's size.
fn silhouette(path: &std::path::Path) -> ((u32, u32, u32, u32), (u32, u32)) {
    let img = image::open(path).unwrap().to_rgb8();
    let bg = *img.get_pixel(0, 0);
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for (x, y, p) in img.enumerate_pixels() {
        if p.0.iter().zip(bg.0).any(|(a, b)| a.abs_diff(b) > 8) {
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
    }
    ((x0, y0, x1, y1), img.dimensions())
}

/// Issue 13 §4: a model alone is framed from a three-quarter view so that
/// it reaches 80 % of the way to the frame's edge (it was a bounding
/// sphere with 5 % to spare: about half the frame); `--view`, `--orbit`,
/// `--fit`, `--eye`, `--target`, `--fov`, `--background`, `--cull` and
/// `--crease-angle` set what a viewer would.
#[test]
fn a_model_alone_is_framed_and_the_camera_flags_work() {
    let dir = temp_dir("framing");
    let cube = dir.join("cube.obj");
    std::fs::write(&cube, CUBE_OBJ).unwrap();
    let c = cube.to_str().unwrap();
    let render = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        let mut args = vec![
            "render",
            c,
            "-o",
            out.to_str().unwrap(),
            "--size",
            "200x150",
            "--samples",
            "1",
        ];
        args.extend_from_slice(extra);
        let o = gloss(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("warning"), "{args:?}: {}", stderr(&o));
        out
    };
    // The farthest-out corner reaches 80 % of the way to an edge (±1.5 px).
    let ((x0, y0, x1, y1), (w, h)) = silhouette(&render("default.png", &[]));
    let reach = |lo: u32, hi: u32, n: u32| {
        let c = n as f32 / 2.0;
        ((c - lo as f32).max(hi as f32 + 1.0 - c)) / c
    };
    let r = reach(x0, x1, w).max(reach(y0, y1, h));
    assert!((r - 0.8).abs() < 0.02, "the cube reaches {r} of the frame");
    // From the front, the cube is a square in the middle.
    let ((x0, y0, x1, y1), _) = silhouette(&render("front.png", &["--view", "front"]));
    let (sw, sh) = (x1 - x0 + 1, y1 - y0 + 1);
    assert!(
        sw.abs_diff(sh) <= 2 && (x0 + x1).abs_diff(w - 1) <= 2,
        "front: {sw}x{sh} at {x0}..{x1}"
    );
    assert!(
        (sh as f32 / h as f32 - 0.8).abs() < 0.02,
        "front: {sh} of {h} rows"
    );
    // --fit 0.5 from the right: half as far out.
    let ((_, y0, _, y1), _) = silhouette(&render("half.png", &["--orbit", "90,0", "--fit", "0.5"]));
    assert!(((y1 - y0 + 1) as f32 / h as f32 - 0.5).abs() < 0.02);
    // --eye far away and a narrow --fov: still seen (near and far follow the eye).
    let ((x0, _, x1, _), _) = silhouette(&render(
        "far.png",
        &["--eye", "0,0,100", "--target", "0,0,0", "--fov", "5"],
    ));
    assert!(x1 > x0, "the cube from 100 units away");
    // --background: the corner is its sRGB value (0.5 linear = 188).
    let bg = image::open(render("bg.png", &["--background", "0.5,0.5,0.5"]))
        .unwrap()
        .to_rgb8();
    assert_eq!(bg.get_pixel(0, 0).0, [188, 188, 188]);
    // --cull front shows the inside; --crease-angle 180 makes the box a blob
    // again (both change the picture).
    let base = rgba(&dir.join("front.png"));
    assert_ne!(
        rgba(&render("cull.png", &["--view", "front", "--cull", "front"])),
        base
    );
    assert_ne!(
        rgba(&render(
            "blob.png",
            &["--view", "front", "--crease-angle", "180"]
        )),
        base
    );
    // Bad values are usage errors naming the flag.
    for (flag, value) in [
        ("--view", "sideways"),
        ("--orbit", "10"),
        ("--orbit", "0,95"),
        ("--fit", "0"),
        ("--fov", "180"),
        ("--background", "1,1"),
        ("--crease-angle", "200"),
        ("--eye", "1,2"),
    ] {
        let o = gloss(&["render", c, "-o", "/tmp/never.png", flag, value]);
        assert_fails_naming(&o, flag);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}");
    }
}

/// Issue 13 §4: a box from a file without normals looks like a box: its
/// corners are split into their faces' vertices (60° crease by default).
#[test]
fn a_box_without_normals_keeps_its_faces() {
    let dir = temp_dir("box-faces");
    let cube = dir.join("cube.obj");
    std::fs::write(&cube, CUBE_OBJ).unwrap();
    let o = gloss(&["info", cube.to_str().unwrap()]);
    assert!(
        stdout(&o).contains("24 vertices, 12 triangles, 6 polygons"),
        "{}",
        stdout(&o)
    );
}
