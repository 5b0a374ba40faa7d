//! The `gloss` binary end to end: what it writes, what it prints, and that bad
//! input ends in `error: …` naming the problem, a non-zero exit code and no panic.
//! A model shown alone has models.rs; `gloss info`'s image headers info.rs;
//! the progress display progress.rs; the docs docs.rs and docs_defaults.rs.

mod common;

use common::{arg, assert_fails_naming, gloss, gloss_ok, rgba, stderr, stdout};
use std::path::PathBuf;

/// A fresh folder for one test.
fn temp_dir(test: &str) -> PathBuf {
    common::temp_dir("cli", test)
}

/// A lit sphere, 64x48 (tests/common).
const SCENE: &str = common::BALL_SCENE;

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

/// `--pass` writes each pass beside the picture (`out.NAME.png`, viewable
/// 8-bit; with an EXR output `out.passes.exr`, a layer each), names each
/// on stdout, and refuses an unknown pass naming the ones there are.
#[test]
fn passes_are_written_beside_the_picture() {
    let dir = temp_dir("passes");
    let png = dir.join("out.png");
    let o = gloss(&[
        "render",
        "--size",
        "64x48",
        "--pass",
        "depth",
        "--pass",
        "facing",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for name in ["depth", "facing"] {
        let path = dir.join(format!("out.{name}.png"));
        let px = rgba(&path);
        // The depth pass has its scale in a 46-pixel band below the frame.
        let rows = if name == "depth" { 48 + 46 } else { 48 };
        assert_eq!(px.len(), 64 * rows * 4, "{name}");
        if name == "depth" {
            // The band's bar runs from white (near) to black (far).
            let at = |x: usize| (((48 + 22) * 64 + x) * 4) as usize;
            assert_eq!(&px[at(8)..at(8) + 3], &[255, 255, 255], "the near end");
            assert_eq!(&px[at(55)..at(55) + 3], &[0, 0, 0], "the far end");
        }
        // The teapot's front, at the centre, is green in the facing pass.
        if name == "facing" {
            let i = (24 * 64 + 32) * 4;
            assert_eq!(&px[i..i + 4], &[26, 204, 51, 255], "{name} at the centre");
        }
        assert!(
            stdout(&o).contains(&format!("the {name} pass")),
            "{}",
            stdout(&o)
        );
    }
    let exr = dir.join("out.exr");
    let o = gloss(&[
        "render",
        "--size",
        "64x48",
        "--pass",
        "triangle-id",
        "-o",
        exr.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // An EXR output: every pass in one file, a layer each.
    assert!(dir.join("out.passes.exr").is_file());
    assert!(!dir.join("out.triangle_id.exr").exists());
    assert!(
        stdout(&o).contains("out.passes.exr: the passes triangle_id, a layer each"),
        "{}",
        stdout(&o)
    );
    let o = gloss(&["render", "--pass", "wires", "-o", png.to_str().unwrap()]);
    assert_fails_naming(&o, "unknown pass 'wires' (one of depth, normal");
}

/// `--isa` and `GLOSS_ISA` choose the lanes' instruction set: the same PNG
/// bytes on each one this CPU has; a name it does not know, or one this
/// CPU or build does not have, is an error naming where it came from.
#[test]
fn every_instruction_set_renders_the_same_bytes() {
    let dir = temp_dir("isa");
    let mut pngs = Vec::new();
    for isa in gloss::Isa::available() {
        let out = dir.join(format!("{isa}.png"));
        let o = gloss(&[
            "--isa",
            isa.name(),
            "render",
            "-o",
            out.to_str().unwrap(),
            "--size",
            "160x120",
        ]);
        assert!(o.status.success(), "{isa}: {}", stderr(&o));
        pngs.push((isa, std::fs::read(&out).unwrap()));
    }
    for (isa, png) in &pngs[1..] {
        assert!(
            *png == pngs[0].1,
            "{isa} wrote other bytes than {}",
            pngs[0].0
        );
    }
    if !gloss::Isa::Avx2.supported() {
        eprintln!("skipped avx2: this CPU does not have it");
    }
    assert_fails_naming(
        &gloss(&["--isa", "avx512", "info"]),
        "no AVX-512 path; its widest is avx2 (from --isa)",
    );
    assert_fails_naming(
        &gloss(&["--isa", "neon", "info"]),
        "expected sse2 or avx2 (from --isa)",
    );
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_gloss"))
        .arg("info")
        .env("GLOSS_ISA", "sse3")
        .output()
        .unwrap();
    assert_fails_naming(&o, "\"sse3\": expected sse2 or avx2 (from GLOSS_ISA)");
    assert_eq!(o.status.code(), Some(1));
}

#[test]
fn render_sandbox_refuses_a_mesh_outside_the_scene_folder() {
    let dir = temp_dir("sandbox");
    let inside = dir.join("scene");
    std::fs::create_dir_all(&inside).unwrap();
    std::fs::write(
        dir.join("outside.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let scene = inside.join("s.toml");
    std::fs::write(
        &scene,
        "[render]\nwidth = 32\nheight = 24\n[[objects]]\nmesh = \"../outside.obj\"\n",
    )
    .unwrap();
    let out = dir.join("s.png");
    let (s, o) = (scene.to_str().unwrap(), out.to_str().unwrap());
    // The user's own files: read as always.
    let r = gloss(&["render", s, "-o", o]);
    assert!(r.status.success(), "{}", stderr(&r));
    // --sandbox: the key, its line and the path, and no picture.
    std::fs::remove_file(&out).unwrap();
    let r = gloss(&["render", s, "-o", o, "--sandbox"]);
    assert_fails_naming(&r, "s.toml:5:");
    for w in [
        "objects[0].mesh",
        "../outside.obj",
        "outside the sandbox folder",
    ] {
        assert!(stderr(&r).contains(w), "no {w:?}: {}", stderr(&r));
    }
    assert!(!out.exists());
    // Every command that loads a scene takes --sandbox, refusing the same way.
    let sheet = dir.join("sheet.png");
    let plot = dir.join("plot.svg");
    let (sh, pl) = (sheet.to_str().unwrap(), plot.to_str().unwrap());
    let commands: [&[&str]; 4] = [
        &["info", s, "--sandbox"],
        &["trace", s, "--pixel", "1,1", "--sandbox"],
        &[
            "compare",
            s,
            "--vary",
            "shading=phong,gouraud",
            "-o",
            sh,
            "--sandbox",
        ],
        &["profile", s, "--row", "3", "-o", pl, "--sandbox"],
    ];
    for args in commands {
        let ok: Vec<&str> = args.iter().copied().filter(|a| *a != "--sandbox").collect();
        let r = gloss(&ok);
        assert!(r.status.success(), "{ok:?}: {}", stderr(&r));
        let r = gloss(args);
        assert_fails_naming(&r, "s.toml:5:");
        assert!(
            stderr(&r).contains("outside the sandbox folder"),
            "{args:?}: {}",
            stderr(&r)
        );
    }
}

#[test]
fn a_time_limit_stops_a_render_at_its_next_tile_and_writes_nothing() {
    let dir = temp_dir("time-limit");
    let scene = dir.join("slow.toml");
    // 4096² at 16 samples: far more than a quarter of a second.
    std::fs::write(
        &scene,
        "[render]\nwidth = 4096\nheight = 4096\nsamples = 16\n\
         [[objects]]\nmesh = { shape = \"uv_sphere\", segments = 256, rings = 128 }\n\
         [[lights]]\ntype = \"directional\"\ndirection = [0, -1, -1]\n",
    )
    .unwrap();
    let png = dir.join("slow.png");
    let start = std::time::Instant::now();
    let o = gloss(&[
        "render",
        arg(&scene),
        "-o",
        arg(&png),
        "--time-limit",
        "250ms",
    ]);
    let took = start.elapsed();
    assert_fails_naming(&o, "the time limit of 250 ms (--time-limit) ran out while ");
    assert!(
        took < std::time::Duration::from_millis(2000),
        "took {took:?}"
    );
    assert!(!png.exists(), "a picture was written");
    // A limit the command meets changes nothing.
    let quick = dir.join("quick.png");
    gloss_ok(&[
        "render",
        "-o",
        arg(&quick),
        "--size",
        "64x48",
        "--time-limit",
        "1h",
    ]);
    assert!(quick.exists());
    for bad in ["0", "-1s", "10 parsecs", "9d"] {
        let flag = format!("--time-limit={bad}");
        let o = gloss(&["render", "-o", arg(&quick), &flag]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
        assert!(stderr(&o).contains("--time-limit"), "{}", stderr(&o));
    }
}
