//! The `gloss` binary end to end: what it writes, what it prints, and that bad
//! input ends in `error: …` naming the problem, a non-zero exit code and no panic.

mod common;

use std::path::PathBuf;
use std::process::Output;

use common::{gloss, stderr, stdout};

/// A fresh folder for one test.
fn temp_dir(test: &str) -> PathBuf {
    common::temp_dir("cli", test)
}

/// Fails with both streams when `o` is not a clean failure mentioning `needle`.
fn assert_fails_naming(o: &Output, needle: &str) {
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

const SCENE: &str = r#"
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

#[test]
fn default_render_writes_a_png_of_the_right_size() {
    let dir = temp_dir("default");
    let out = dir.join("teapot.png");
    let o = gloss(&[
        "render",
        "-o",
        out.to_str().unwrap(),
        "--size",
        "96x64",
        "--threads",
        "2",
    ]);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    let img = image::open(&out).expect("a PNG");
    assert_eq!((img.width(), img.height()), (96, 64));
}

#[test]
fn default_size_is_800x600() {
    let dir = temp_dir("default_size");
    let out = dir.join("teapot.png");
    let o = gloss(&["render", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (800, 600));
}

#[test]
fn renders_a_scene_file_to_exr_and_png() {
    let dir = temp_dir("scene");
    let scene = dir.join("ball.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let png = dir.join("ball.png");
    let o = gloss(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--shading",
        "gouraud",
        "--encoding",
        "linear",
    ]);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    assert_eq!(image::open(&png).unwrap().width(), 64);
    let exr = dir.join("ball.exr");
    let o = gloss(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        exr.to_str().unwrap(),
        "--size",
        "32x16",
    ]);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    let img = image::open(&exr).unwrap().into_rgba32f();
    assert_eq!(img.dimensions(), (32, 16));
}

#[test]
fn info_describes_a_scene() {
    let dir = temp_dir("info");
    let scene = dir.join("ball.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let o = gloss(&["info", scene.to_str().unwrap()]);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    let text = stdout(&o);
    for needle in [
        "render: 64x48",
        "camera: eye (0, 0, 4)",
        "lights: 2",
        "point at (3, 4, 5)",
        "objects: 1",
        "ball",
        "triangles",
        "bounds (world)",
        "total: 1 object(s)",
    ] {
        assert!(text.contains(needle), "no '{needle}' in:\n{text}");
    }
}

#[test]
fn info_on_the_default_scene() {
    let o = gloss(&["info"]);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    assert!(stdout(&o).contains("built-in default scene"));
}

#[test]
fn missing_scene_file_is_an_error() {
    let o = gloss(&["render", "/nonexistent/scene.toml", "-o", "/tmp/never.png"]);
    assert_fails_naming(&o, "/nonexistent/scene.toml");
    assert_eq!(o.status.code(), Some(1));
    let o = gloss(&["info", "/nonexistent/scene.toml"]);
    assert_fails_naming(&o, "/nonexistent/scene.toml");
}

#[test]
fn bad_sizes_are_usage_errors() {
    for (size, needle) in [
        ("0x0", "at least 1"),
        ("100000x100000", "largest side"),
        ("800", "WIDTHxHEIGHT"),
        ("ax3", "width"),
    ] {
        let o = gloss(&["render", "-o", "/tmp/never.png", "--size", size]);
        assert_fails_naming(&o, needle);
        assert_eq!(o.status.code(), Some(2), "{size}");
    }
}

#[test]
fn unknown_shading_suggests_the_right_one() {
    let o = gloss(&["render", "-o", "/tmp/never.png", "--shading", "phnog"]);
    assert_fails_naming(&o, "phong");
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn unknown_output_format_and_missing_folder() {
    let o = gloss(&["render", "-o", "/tmp/out.jpg"]);
    assert_fails_naming(&o, ".jpg");
    let o = gloss(&["render", "-o", "/nonexistent/dir/out.png"]);
    assert_fails_naming(&o, "/nonexistent/dir");
}

/// Issue 13: `model.stl` was parsed as TOML ("key with no value" on line 1).
#[test]
fn unknown_input_format_names_the_supported_ones() {
    let dir = temp_dir("stl");
    let stl = dir.join("model.stl");
    std::fs::write(&stl, "solid x\nendsolid x\n").unwrap();
    let o = gloss(&[
        "render",
        stl.to_str().unwrap(),
        "-o",
        dir.join("a.png").to_str().unwrap(),
    ]);
    assert_fails_naming(&o, "unsupported format '.stl'");
    assert!(stderr(&o).contains(".toml, .json") && stderr(&o).contains(".obj, .gltf, .glb"));
    assert!(!stderr(&o).contains("TOML"), "{}", stderr(&o));
    let o = gloss(&["info", stl.to_str().unwrap()]);
    assert_fails_naming(&o, "unsupported format '.stl'");
}

/// Issue 13: the scene allowed 4096 threads, `--threads` stopped at 1024.
#[test]
fn threads_have_one_bound_in_scene_and_command() {
    let bound = gloss::limit::MAX_THREADS;
    let o = gloss(&[
        "render",
        "-o",
        "/tmp/never.png",
        "--threads",
        &(bound + 1).to_string(),
    ]);
    assert_fails_naming(&o, &format!("0..={bound}"));
    let dir = temp_dir("threads");
    let scene = dir.join("s.toml");
    std::fs::write(&scene, format!("[render]\nthreads = {}\n", bound + 1)).unwrap();
    let o = gloss(&["info", scene.to_str().unwrap()]);
    assert_fails_naming(&o, &bound.to_string());
}

/// Issue 13: `near = 1e-7` (every depth rounds to the far plane) and an
/// OBJ of NUL bytes (no triangles) gave a blank picture with exit 0 and no
/// word. Now a warning says why; `--strict` makes it an error.
#[test]
fn a_blank_frame_and_an_empty_model_are_warned_and_strict_fails() {
    let dir = temp_dir("blank");
    let scene = dir.join("near.toml");
    std::fs::write(
        &scene,
        "[render]\nwidth = 64\nheight = 48\n[camera]\nnear = 1e-7\n[[objects]]\nmesh = { shape = \"teapot\", level = 2 }\n",
    )
    .unwrap();
    let out = dir.join("near.png");
    let (s, o) = (scene.to_str().unwrap(), out.to_str().unwrap());
    let r = gloss(&["render", s, "-o", o]);
    assert!(r.status.success(), "{}", stderr(&r));
    let err = stderr(&r);
    assert!(
        err.contains("warning: nothing was drawn") && err.contains("raise `near`"),
        "{err}"
    );
    assert!(out.exists());
    std::fs::remove_file(&out).unwrap();
    let r = gloss(&["render", s, "-o", o, "--strict"]);
    assert_fails_naming(&r, "--strict");
    assert_eq!(r.status.code(), Some(1));
    assert!(!out.exists(), "--strict wrote the blank picture");

    let nul = dir.join("nul.obj");
    std::fs::write(&nul, vec![0u8; 4096]).unwrap();
    let r = gloss(&["render", nul.to_str().unwrap(), "-o", o, "--size", "32x24"]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("object 'nul' has no triangles"),
        "{}",
        stderr(&r)
    );
    let r = gloss(&["render", nul.to_str().unwrap(), "-o", o, "--strict"]);
    assert_fails_naming(&r, "before rendering");

    // A face culled away from the camera: one triangle seen from behind.
    let away = dir.join("away.obj");
    std::fs::write(&away, "v 0 0 0\nv 0 1 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    let r = gloss(&[
        "render",
        away.to_str().unwrap(),
        "-o",
        o,
        "--size",
        "32x24",
        "--view",
        "front",
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(
        stderr(&r).contains("nothing was drawn: all 1 triangle(s) were culled"),
        "{}",
        stderr(&r)
    );
    assert!(stderr(&r).contains("`cull`"), "{}", stderr(&r));
    assert!(
        stderr(&r).contains(
            "object 'away': all 1 of its triangles in front of the camera face away from it"
        ),
        "{}",
        stderr(&r)
    );
    // Before rendering, so --strict stops there; --cull none draws it, unwarned.
    let a = away.to_str().unwrap();
    let r = gloss(&["render", a, "-o", o, "--view", "front", "--strict"]);
    assert_fails_naming(&r, "before rendering");
    let r = gloss(&["render", a, "-o", o, "--view", "front", "--cull", "none"]);
    assert!(
        r.status.success() && !stderr(&r).contains("warning"),
        "{}",
        stderr(&r)
    );

    // A picture that is what was asked for: no warning, strict or not.
    let r = gloss(&["render", "-o", o, "--size", "64x48", "--strict"]);
    assert!(
        r.status.success() && !stderr(&r).contains("warning"),
        "{}",
        stderr(&r)
    );
}

/// Issue 13 §2: an output folder that takes no file fails before the
/// render, not after it. A 0555 folder (for a user other than root, who
/// writes anywhere) and /proc (where nobody can make a file) both do.
#[test]
fn an_unwritable_output_folder_fails_before_rendering() {
    use std::os::unix::fs::PermissionsExt;
    let dir = temp_dir("read-only");
    let locked = dir.join("locked");
    std::fs::create_dir(&locked).unwrap();
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o555)).unwrap();
    let mut folders = vec![PathBuf::from("/proc")];
    if std::fs::write(locked.join("probe"), b"x").is_err() {
        folders.push(locked);
    }
    for folder in folders {
        let out = folder.join("a.png");
        let o = gloss(&["render", "-o", out.to_str().unwrap(), "--size", "32x24"]);
        assert_fails_naming(
            &o,
            &format!("cannot write in the folder {}", folder.display()),
        );
        assert!(
            !stdout(&o).contains("rendered in"),
            "it rendered first: {}",
            stdout(&o)
        );
    }
}

#[test]
fn misspelt_scene_key_names_file_line_and_key() {
    let dir = temp_dir("misspelt");
    let scene = dir.join("bad.toml");
    std::fs::write(&scene, SCENE.replace("fov = 45", "fvo = 45")).unwrap();
    let o = gloss(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        dir.join("x.png").to_str().unwrap(),
    ]);
    assert_fails_naming(&o, "fvo");
    assert!(stderr(&o).contains("bad.toml:"), "{}", stderr(&o));
    assert_eq!(o.status.code(), Some(1));
    let o = gloss(&["info", scene.to_str().unwrap()]);
    assert_fails_naming(&o, "fvo");
}

#[test]
fn malformed_scene_and_missing_mesh() {
    let dir = temp_dir("malformed");
    let scene = dir.join("broken.toml");
    std::fs::write(&scene, "[render\nwidth = ").unwrap();
    let o = gloss(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        dir.join("x.png").to_str().unwrap(),
    ]);
    assert_fails_naming(&o, "broken.toml");
    let scene = dir.join("nomesh.toml");
    std::fs::write(
        &scene,
        SCENE.replace(r#"{ shape = "uv_sphere" }"#, r#""missing.obj""#),
    )
    .unwrap();
    let o = gloss(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        dir.join("x.png").to_str().unwrap(),
    ]);
    assert_fails_naming(&o, "missing.obj");
    // A folder is not a scene file.
    let o = gloss(&["info", dir.to_str().unwrap()]);
    assert_fails_naming(&o, "folder");
}

#[test]
fn bench_without_export_says_what_is_missing() {
    let o = gloss(&[
        "bench",
        "--export",
        "/nonexistent/export",
        "--tris",
        "1k",
        "--frames",
        "1",
        "--warmup",
        "0",
    ]);
    assert_fails_naming(&o, "/nonexistent/export");
    let o = gloss(&["bench", "--modes", "flat,bmup"]);
    assert_fails_naming(&o, "bmup");
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn mipmaps_writes_every_level_and_a_contact_sheet() {
    let dir = temp_dir("mipmaps");
    let out = dir.join("mips");
    let o = gloss(&[
        "mipmaps",
        "--procedural",
        "checker",
        "--size",
        "48",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "stderr: {}", stderr(&o));
    // 48, 24, 12, 6, 3, 1: six levels down to 1×1.
    assert!(stdout(&o).starts_with("6 levels"), "stdout: {}", stdout(&o));
    for (k, s) in [48, 24, 12, 6, 3, 1].iter().enumerate() {
        let p = out.join(format!("level_{k:02}_{s}x{s}.png"));
        let img = image::open(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!((img.width(), img.height()), (*s, *s));
    }
    // The 1×1 level of a black/white checker is mid-grey in LINEAR light: sRGB ≈ 188.
    let last = image::open(out.join("level_05_1x1.png"))
        .unwrap()
        .to_rgba8();
    let g = last.get_pixel(0, 0)[0];
    assert!(
        (180..=196).contains(&g),
        "1x1 level is {g}, expected about 188"
    );
    let sheet = image::open(out.join("levels.png")).unwrap();
    assert_eq!(sheet.height(), 48 + 8);
}

#[test]
fn mipmaps_bad_input_is_a_clear_error() {
    let dir = temp_dir("mipmaps-bad");
    let o = gloss(&[
        "mipmaps",
        dir.join("missing.png").to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert_fails_naming(&o, "missing.png");
    let o = gloss(&[
        "mipmaps",
        "--procedural",
        "chekcer",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert_fails_naming(&o, "checker");
}

/// A close-up of a checker-textured plane seen at a grazing angle, so that
/// the minification filter decides what most pixels show.
const TEXTURED: &str = r#"
[render]
width = 64
height = 48

[camera]
eye = [0, 0.4, 3]
target = [0, 0, -2]

[[lights]]
type = "ambient"
intensity = 1

[[objects]]
mesh = { shape = "plane", size = 8 }
material = { ka = 1, kd = 0, ks = 0 }
texture = { procedural = "checker", params = { squares_u = 64, squares_v = 64 }, size = 256 }
"#;

fn rgba(path: &std::path::Path) -> Vec<u8> {
    image::open(path).unwrap().into_rgba8().into_raw()
}

#[test]
fn filter_overrides_every_texture() {
    let dir = temp_dir("filter");
    let scene = dir.join("plane.toml");
    std::fs::write(&scene, TEXTURED).unwrap();
    // One sample: the checker's texels alone, no anti-aliased plane edges.
    let render = |out: &str, extra: &[&str]| {
        let png = dir.join(out);
        let mut args = vec![
            "render",
            scene.to_str().unwrap(),
            "--samples",
            "1",
            "-o",
            png.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = gloss(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        rgba(&png)
    };
    let default = render("default.png", &[]);
    let trilinear = render("trilinear.png", &["--filter", "trilinear"]);
    let nearest = render("nearest.png", &["--filter", "nearest"]);
    let ewa = render("ewa.png", &["--filter", "ewa", "--max-anisotropy", "8"]);
    // The scene's default is trilinear: the override to the same is a no-op,
    // to another filter a different picture.
    assert_eq!(default, trilinear);
    assert_ne!(nearest, trilinear);
    assert_ne!(ewa, trilinear);
    // Nearest keeps the checker's two colours only (no blending).
    let mut greys: Vec<u8> = nearest.chunks_exact(4).map(|p| p[0]).collect();
    greys.sort_unstable();
    greys.dedup();
    assert!(greys.len() <= 3, "nearest: {greys:?}"); // two squares and the background
}

#[test]
fn bad_filter_options_are_usage_errors() {
    for (args, needle) in [
        (&["--filter", "trilnear"][..], "did you mean \"trilinear\""),
        (&["--filter", "blurry"][..], "valid filters"),
        (&["--max-anisotropy", "0"][..], "between 1 and 64"),
        (&["--max-texture-side", "0"][..], "between 1 and 65536"),
    ] {
        let mut all = vec!["render", "-o", "/tmp/never.png"];
        all.extend_from_slice(args);
        let o = gloss(&all);
        assert_fails_naming(&o, needle);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
    }
}

#[test]
fn max_texture_side_refuses_a_larger_image() {
    let dir = temp_dir("texture-side");
    let checker = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../gloss/tests/data/scenes/checker.png");
    let scene = dir.join("s.toml");
    std::fs::write(
        &scene,
        format!(
            "[[objects]]\nmesh = {{ shape = \"plane\" }}\ntexture = {{ image = {:?} }}\n",
            checker.display().to_string()
        ),
    )
    .unwrap();
    let png = dir.join("o.png");
    let (s, p) = (scene.to_str().unwrap(), png.to_str().unwrap());
    let o = gloss(&[
        "render",
        s,
        "-o",
        p,
        "--size",
        "16x16",
        "--max-texture-side",
        "4",
    ]);
    assert_fails_naming(&o, "checker.png");
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("limit"), "{}", stderr(&o));
    let o = gloss(&[
        "render",
        s,
        "-o",
        p,
        "--size",
        "16x16",
        "--max-texture-side",
        "8",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn filter_on_a_scene_without_textures_warns() {
    let o = gloss(&[
        "render",
        "-o",
        &temp_dir("no-tex").join("t.png").display().to_string(),
        "--size",
        "16x16",
        "--filter",
        "ewa",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: --filter / --max-anisotropy: the scene has no textures"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn info_lists_texture_maps() {
    let dir = temp_dir("info-textures");
    let scene = dir.join("plane.toml");
    std::fs::write(&scene, TEXTURED).unwrap();
    let o = gloss(&["info", scene.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("diffuse map: 256x256 (9 levels), uv, filter linear_mipmap_linear, mag_filter linear, wrap [repeat, repeat]"),
        "{out}"
    );
}

/// Issue 13: `gloss info` printed Rust debug names (`Cube { size: 2.0 }`,
/// `LinearMipmapLinear`, `Phong`). It prints the scene file's words now, so
/// that a shape it describes can be pasted back into a scene.
#[test]
fn info_speaks_the_scene_files_words() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let o = gloss(&[
        "info",
        root.join("docs/examples/reflections.toml")
            .to_str()
            .unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for debug in [
        "Phong",
        "Blinn",
        "Back",
        "Perspective",
        "LinearMipmap",
        "Repeat",
        "Mix",
        "SurfaceNormal",
        " {\n",
        "{ size:",
        "UvSphere",
        "Box via",
    ] {
        assert!(!out.contains(debug), "`gloss info` says {debug:?}:\n{out}");
    }
    for words in [
        "shading phong, cull back, interpolation perspective",
        "combine mix",
        "model phong",
    ] {
        assert!(out.contains(words), "no {words:?} in:\n{out}");
    }
    // Every shape it names is a scene file's mesh table.
    let mut shapes = 0;
    for line in out.lines().filter(|l| l.contains(" from { shape = ")) {
        let table = &line[line.find('{').unwrap()..];
        let text = format!("[[objects]]\nmesh = {table}\n");
        gloss::scene_file::parse(
            &text,
            gloss::scene_file::Format::Toml,
            std::path::Path::new("s.toml"),
        )
        .unwrap_or_else(|e| panic!("{table}: {e}"));
        shapes += 1;
    }
    assert!(shapes >= 4, "{out}");
}

// ------------------------------------------------------------- models alone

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

#[test]
fn shading_override_warns_about_bump_maps() {
    let dir = temp_dir("shading-bump");
    let scene = dir.join("bump.toml");
    std::fs::write(
        &scene,
        "[render]\nwidth = 32\nheight = 24\n[[objects]]\nmesh = { shape = \"uv_sphere\" }\n\
         bump = { procedural = \"lecture_bump\", size = 32 }\n",
    )
    .unwrap();
    let out = dir.join("b.png");
    let o = gloss(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--shading",
        "gouraud",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: --shading: 1 object(s) have bump or normal maps"),
        "{}",
        stderr(&o)
    );
    let o = gloss(&["info", scene.to_str().unwrap()]);
    assert!(
        stdout(&o).contains("bump strength 1, space surface"),
        "{}",
        stdout(&o)
    );
}

/// Each `gloss render` with these options is a usage error (exit 2) naming its needle.
fn usage_errors(cases: &[(&[&str], &str)]) {
    for (args, needle) in cases {
        let mut all = vec!["render", "-o", "/tmp/never.png"];
        all.extend_from_slice(args);
        let o = gloss(&all);
        assert_fails_naming(&o, needle);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
    }
}

#[test]
fn exposure_and_tone_map_options() {
    let dir = temp_dir("tone");
    let render = |out: &str, extra: &[&str]| {
        let png = dir.join(out);
        let mut args = vec!["render", "--size", "64x48", "-o", png.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = gloss(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        rgba(&png)
    };
    let plain = render("plain.png", &[]);
    assert_eq!(
        plain,
        render("none.png", &["--tone-map", "none", "--exposure", "0"])
    );
    let dark = render("dark.png", &["--exposure", "-64"]);
    assert!(
        dark.chunks_exact(4).all(|p| p[..3] == [0, 0, 0]),
        "2^-64 of every value is black"
    );
    let brighter = render("bright.png", &["--exposure", "1"]);
    let sum = |v: &[u8]| {
        v.chunks_exact(4)
            .map(|p| p[0] as u64 + p[1] as u64 + p[2] as u64)
            .sum::<u64>()
    };
    assert!(sum(&brighter) > sum(&plain));
    for curve in ["reinhard", "aces", "agx"] {
        let mapped = render(&format!("{curve}.png"), &["--tone-map", curve]);
        assert_ne!(mapped, plain, "{curve}");
    }
    // EXR keeps the linear frame unless the scene asks (tone_map_floats).
    let exr = |out: &str, extra: &[&str]| {
        let p = dir.join(out);
        let mut args = vec!["render", "--size", "16x12", "-o", p.to_str().unwrap()];
        args.extend_from_slice(extra);
        assert!(gloss(&args).status.success());
        std::fs::read(&p).unwrap()
    };
    assert_eq!(
        exr("a.exr", &[]),
        exr("b.exr", &["--tone-map", "aces", "--exposure", "2"])
    );
    usage_errors(&[
        (&["--exposure", "100"], "outside -64 to 64"),
        (&["--exposure", "bright"], "not a number of stops"),
        (&["--tone-map", "filmic"], "possible values"),
    ]);
}

#[test]
fn samples_and_supersample_options() {
    let dir = temp_dir("samples");
    let render = |out: &str, extra: &[&str]| {
        let png = dir.join(out);
        let mut args = vec!["render", "--size", "64x48", "-o", png.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = gloss(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        rgba(&png)
    };
    let one = render("one.png", &["--samples", "1"]);
    let four = render("four.png", &["--samples", "4"]);
    // Neither the scene nor the command chose: 4 samples.
    assert_eq!(render("default.png", &[]), four);
    // A scene's own choice stands.
    let cube = "[[objects]]\nmesh = { shape = \"cube\" }\n";
    let chosen = dir.join("chosen.toml");
    std::fs::write(&chosen, format!("[render]\nsamples = 1\n{cube}")).unwrap();
    let unchosen = dir.join("unchosen.toml");
    std::fs::write(&unchosen, cube).unwrap();
    let scene_one = render("chosen.png", &[chosen.to_str().unwrap()]);
    assert_eq!(
        scene_one,
        render(
            "forced.png",
            &[unchosen.to_str().unwrap(), "--samples", "1"]
        )
    );
    assert_ne!(
        scene_one,
        render("unchosen.png", &[unchosen.to_str().unwrap()])
    );
    let ss = render("ss.png", &["--supersample", "2"]);
    assert_ne!(one, four);
    assert_ne!(one, ss);
    usage_errors(&[
        (&["--samples", "3"], "use 1, 2, 4, 8 or 16"),
        (&["--supersample", "9"], "9 is not in 1..=8"),
    ]);
}

#[test]
fn shadows_option() {
    let dir = temp_dir("shadows");
    let render = |out: &str, extra: &[&str]| {
        let png = dir.join(out);
        let mut args = vec!["render", "--size", "96x72", "-o", png.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = gloss(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        (rgba(&png), stderr(&o))
    };
    // The default scene's key light casts shadows; `off` lightens the
    // floor where they fell and darkens nothing; `on` keeps the scene's.
    let (plain, _) = render("plain.png", &[]);
    let (off, _) = render("off.png", &["--shadows", "off"]);
    let (on, _) = render("on.png", &["--shadows", "on"]);
    let sum = |v: &[u8]| v.iter().map(|&b| b as u64).sum::<u64>();
    assert!(sum(&off) > sum(&plain));
    assert!(plain
        .chunks_exact(4)
        .zip(off.chunks_exact(4))
        .all(|(a, b)| (0..3).all(|k| a[k] <= b[k])));
    // `on` also gives the fill light its shadows: darker still.
    assert!(sum(&on) < sum(&plain));
    // A scene with no light that can cast says so.
    let scene = dir.join("ambient.toml");
    std::fs::write(
        &scene,
        "[[lights]]\ntype = \"ambient\"\n[[objects]]\nmesh = { shape = \"cube\" }\n",
    )
    .unwrap();
    let (_, err) = render("ambient.png", &[scene.to_str().unwrap(), "--shadows", "on"]);
    assert!(
        err.contains("warning: --shadows: the scene has no directional, point or spot light"),
        "{err}"
    );
    usage_errors(&[(&["--shadows", "maybe"], "neither on nor off")]);
}

#[test]
fn info_shows_alpha_modes() {
    let dir = temp_dir("alpha_info");
    let scene = dir.join("alpha.toml");
    std::fs::write(
        &scene,
        "[[objects]]\nmesh = { shape = \"cube\" }\nalpha_mode = \"mask\"\nalpha_cutoff = 0.25\n\
         [[objects]]\nmesh = { shape = \"cube\" }\nalpha_mode = \"blend\"\nmaterial = { alpha = 0.5 }\n\
         [[objects]]\nmesh = { shape = \"cube\" }\nmaterial = { alpha = 0.5 }\n",
    )
    .unwrap();
    let o = gloss(&["info", scene.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for needle in [
        ", alpha 1, masked at 0.25",
        ", alpha 0.5, blended",
        ", alpha 0.5 (drawn opaque)",
    ] {
        assert!(out.contains(needle), "{needle}: {out}");
    }
}

// ------------------------------------------------------------- framing a model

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

/// Issue 13 §3: a non-UTF-8 scene was reported at `0:0`; it names the bad
/// byte's line and column now, as the library's loader does.
#[test]
fn a_non_utf8_scene_names_the_line_of_the_bad_byte() {
    let dir = temp_dir("not-utf8");
    let scene = dir.join("latin1.toml");
    std::fs::write(&scene, b"[render]\nwidth = 64\n# caf\xe9\n").unwrap();
    let o = gloss(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        dir.join("a.png").to_str().unwrap(),
    ]);
    assert_fails_naming(&o, "latin1.toml:3:6: not UTF-8 text: byte 0xe9");
    assert!(!stderr(&o).contains(":0:0"), "{}", stderr(&o));
}

/// Issue 13 §1: a procedural texture has one set of bounds: `gloss mipmaps
/// --size 8192` made what a scene's `size = 8192` refuses (1.43 GB of mips
/// over the default 1 GiB). Both refuse it now, with the same words, and
/// both make the largest square the docs name (7094 is checked without
/// making it: its storage is within the bound).
#[test]
fn procedural_bounds_are_the_same_in_a_scene_and_in_mipmaps() {
    let dir = temp_dir("procedural-bounds");
    let o = gloss(&[
        "mipmaps",
        "--procedural",
        "checker",
        "--size",
        "8192",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert_fails_naming(
        &o,
        "a 8192x8192 checker texture (1431655764 bytes with its mip chain)",
    );
    let scene = dir.join("big.toml");
    std::fs::write(&scene, "[[objects]]\nmesh = { shape = \"plane\" }\ntexture = { procedural = \"checker\", size = 8192 }\n").unwrap();
    let o = gloss(&["info", scene.to_str().unwrap()]);
    assert_fails_naming(
        &o,
        "a 8192x8192 checker texture (1431655764 bytes with its mip chain)",
    );
    let l = gloss::Limits::default();
    assert!(l.check_made("checker", 7094, 7094).is_ok());
    assert!(l.check_made("checker", 7095, 7095).is_err());
}
