//! Golden images: the default scene
//! `gloss::default_scene(w, h)` — the teapot on a plane — in each shading
//! mode, with its key light's shadows and without, and textured third-party models loaded the way a user loads them
//! (a scene file naming the OBJ; its MTL maps, or a `texture` key) at
//! 160×120, compared with PNGs in `tests/golden/`. The textured ones need the
//! shared assets and print `SKIPPED` without them.
//!
//! Regenerate with `GLOSS_BLESS=1 cargo test -p gloss --test golden`, and
//! look at the new PNGs before committing them. On a mismatch the test writes
//! `<name>.actual.png` and `<name>.diff.png` (|actual − golden| × 8) into
//! `target/test-output/` and says where.
//!
//! Tolerance: every channel within 2/255, and at most 0.1 % of the pixels
//! beyond 1/255. A render is deterministic on one machine (see
//! determinism.rs), so on the machine that blessed the images the difference
//! is zero; elsewhere the f32 arithmetic may round differently (fused
//! multiply-add, another `powf` in libm) and move a value across an 8-bit
//! rounding boundary: that is at most 1/255 and happens on few pixels.
//! A difference of 2/255 or more, or widespread 1/255 differences, mean the
//! picture changed — a real regression or an intended change to re-bless.

use std::path::{Path, PathBuf};

use glam::Vec3;
use gloss::obj;
use gloss::scene_file::{from_str, Format};
use gloss::Renderer;
use gloss::{Encoding, Shading};

const W: u32 = 192;
const H: u32 = 144;
const MAX_DIFF: u8 = 2;
const MAX_FRACTION_ABOVE_1: f64 = 0.001;

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// The default scene in `shading`, its key light's shadows on or off.
fn render_default(shading: Shading, shadows: bool) -> Vec<u8> {
    let mut scene = gloss::default_scene(W, H).expect("default scene");
    for o in &mut scene.objects {
        o.shading = shading;
    }
    if !shadows {
        crate::common::without_shadows(&mut scene);
    }
    let frame = Renderer::new(2).unwrap().render(&scene).expect("render");
    frame.to_rgba8(Encoding::Srgb)
}

/// Compares `actual` (`W`×`H`) with the golden `name.png` (or writes it when blessing).
fn check_golden(name: &str, actual: &[u8]) {
    check_golden_sized(name, W, H, actual)
}

/// As [`check_golden`] for a `w`×`h` image.
fn check_golden_sized(name: &str, w: u32, h: u32, actual: &[u8]) {
    let path = golden_dir().join(format!("{name}.png"));
    if std::env::var_os("GLOSS_BLESS").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(golden_dir()).unwrap();
        gloss::output::save_rgba8(&path, w, h, actual).unwrap();
        eprintln!("blessed {}", path.display());
        return;
    }
    let (gw, gh, golden) = match gloss::output::load_rgba8(&path) {
        Ok(g) => g,
        Err(e) => panic!(
            "no golden image {} ({e}); run with GLOSS_BLESS=1 to create it",
            path.display()
        ),
    };
    assert_eq!((gw, gh), (w, h), "{name}: golden image has another size");
    let mut worst = 0u8;
    let mut above_1 = 0usize;
    let mut diff = vec![0u8; actual.len()];
    for (i, (a, g)) in actual.iter().zip(&golden).enumerate() {
        let d = a.abs_diff(*g);
        if i % 4 == 3 {
            diff[i] = 255;
            continue;
        }
        diff[i] = d.saturating_mul(8);
        worst = worst.max(d);
    }
    for (a, g) in actual.chunks_exact(4).zip(golden.chunks_exact(4)) {
        if (0..3).any(|k| a[k].abs_diff(g[k]) > 1) {
            above_1 += 1;
        }
    }
    let fraction = above_1 as f64 / (w * h) as f64;
    if worst > MAX_DIFF || fraction > MAX_FRACTION_ABOVE_1 {
        let out = crate::common::test_output_dir();
        let actual_path = out.join(format!("{name}.actual.png"));
        let diff_path = out.join(format!("{name}.diff.png"));
        gloss::output::save_rgba8(&actual_path, w, h, actual).unwrap();
        gloss::output::save_rgba8(&diff_path, w, h, &diff).unwrap();
        panic!(
            "{name}: differs from {}: largest channel difference {worst}/255 (allowed {MAX_DIFF}), \
             {above_1} pixels ({:.3} %) beyond 1/255 (allowed {:.1} %).\n  actual: {}\n  diff (×8): {}\n\
             If the change is intended, re-bless with GLOSS_BLESS=1.",
            path.display(),
            fraction * 100.0,
            MAX_FRACTION_ABOVE_1 * 100.0,
            actual_path.display(),
            diff_path.display()
        );
    }
}

// Without shadows: the pictures from before shadow maps, unchanged.
#[test]
fn golden_default_scene_constant() {
    check_golden(
        "default_constant",
        &render_default(Shading::Constant, false),
    );
}

#[test]
fn golden_default_scene_gouraud() {
    check_golden("default_gouraud", &render_default(Shading::Gouraud, false));
}

#[test]
fn golden_default_scene_phong() {
    check_golden("default_phong", &render_default(Shading::Phong, false));
}

// As the scene is built: the key light's shadow, per polygon (constant),
// per vertex (Gouraud: the one-quad floor's corners are lit, so only the
// teapot's own vertices darken) and per pixel (Phong).
#[test]
fn golden_default_scene_shadowed_constant() {
    check_golden(
        "default_shadows_constant",
        &render_default(Shading::Constant, true),
    );
}

#[test]
fn golden_default_scene_shadowed_gouraud() {
    check_golden(
        "default_shadows_gouraud",
        &render_default(Shading::Gouraud, true),
    );
}

#[test]
fn golden_default_scene_shadowed_phong() {
    check_golden(
        "default_shadows_phong",
        &render_default(Shading::Phong, true),
    );
}

// ------------------------------------------------------------- textured assets

/// Size of the textured goldens (small, so that the suite stays fast).
const TW: u32 = 160;
const TH: u32 = 120;

fn assets(test: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("GLOSS_ASSETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/assets"));
    if dir.is_dir() {
        Some(dir)
    } else {
        println!(
            "SKIPPED: {test} because the test assets ({}) are missing (set GLOSS_ASSETS)",
            dir.display()
        );
        None
    }
}

/// Renders the OBJ `rel` (under the assets) through a generated scene file
/// beside it: its bounding sphere framed from direction `from`, an ambient,
/// a directional and a point light, Phong shading, and `extra` lines added
/// to the object (a `texture` key, say).
fn render_asset(assets: &Path, rel: &str, from: Vec3, extra: &str) -> Vec<u8> {
    let path = assets.join(rel);
    let mesh = obj::load(&path)
        .unwrap_or_else(|e| panic!("{rel}: {e}"))
        .mesh;
    let (lo, hi) = mesh.bounds().expect("bounds");
    let c = (lo + hi) * 0.5;
    let r = (hi - lo).length() * 0.5;
    let eye = c + from.normalize() * r * 2.4;
    let light = c + Vec3::new(1.0, 2.0, 1.5) * r * 3.0;
    let text = format!(
        "[render]\nwidth = {TW}\nheight = {TH}\nbackground = [0.1, 0.1, 0.12]\n\
         [camera]\neye = [{}, {}, {}]\ntarget = [{}, {}, {}]\nfov = 40\nnear = {}\nfar = {}\n\
         [[lights]]\ntype = \"ambient\"\nintensity = 0.3\n\
         [[lights]]\ntype = \"directional\"\ndirection = [-0.5, -1, -0.8]\nintensity = 0.6\n\
         [[lights]]\ntype = \"point\"\nposition = [{}, {}, {}]\nintensity = 0.5\n\
         [[objects]]\nmesh = {:?}\nshading = \"phong\"\n{extra}",
        eye.x,
        eye.y,
        eye.z,
        c.x,
        c.y,
        c.z,
        r * 0.05,
        r * 10.0,
        light.x,
        light.y,
        light.z,
        path.display().to_string(),
    );
    let scene_file = path.with_file_name("golden-scene.toml");
    let loaded =
        from_str(&text, Format::Toml, &scene_file).unwrap_or_else(|e| panic!("{rel}: {e}"));
    let frame = Renderer::new(2)
        .unwrap()
        .render(&loaded.scene)
        .expect("render");
    frame.to_rgba8(Encoding::Srgb)
}

#[test]
fn golden_spot_with_its_texture() {
    let Some(dir) = assets("golden_spot_with_its_texture") else {
        return;
    };
    let img = render_asset(
        &dir,
        "spot/spot_triangulated.obj",
        Vec3::new(-1.2, 0.4, -0.9),
        "texture = { image = \"spot_texture.png\" }\n",
    );
    check_golden_sized("spot_textured", TW, TH, &img);
}

#[test]
fn golden_obj2gltf_box_textured() {
    let Some(dir) = assets("golden_obj2gltf_box_textured") else {
        return;
    };
    let img = render_asset(
        &dir,
        "obj2gltf-specs/box-textured/box-textured.obj",
        Vec3::new(1.0, 0.8, 1.4),
        "",
    );
    check_golden_sized("box_textured", TW, TH, &img);
}

#[test]
fn golden_obj2gltf_box_texture_options() {
    // map_Kd diffuse.png and map_Ks specular.jpeg, with -s and -o.
    let Some(dir) = assets("golden_obj2gltf_box_texture_options") else {
        return;
    };
    let img = render_asset(
        &dir,
        "obj2gltf-specs/box-texture-options/box-texture-options.obj",
        Vec3::new(-1.0, 0.9, 1.3),
        "",
    );
    check_golden_sized("box_texture_options", TW, TH, &img);
}

#[test]
fn golden_assimp_spider() {
    // Five JPEG maps (one progressive) named with Windows paths.
    let Some(dir) = assets("golden_assimp_spider") else {
        return;
    };
    let img = render_asset(&dir, "assimp-obj/spider.obj", Vec3::new(0.6, 1.0, 1.2), "");
    check_golden_sized("spider", TW, TH, &img);
}
