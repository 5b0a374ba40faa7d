//! Golden images (DESIGN convention 9): the default scene
//! `gloss::default_scene(w, h)` — the teapot on a plane — in each shading
//! mode, compared with PNGs in `tests/golden/`.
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

mod common;

use std::path::PathBuf;

use gloss::scene::{Encoding, Shading};
use gloss::Renderer;

const W: u32 = 192;
const H: u32 = 144;
const MAX_DIFF: u8 = 2;
const MAX_FRACTION_ABOVE_1: f64 = 0.001;

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

fn render_default(shading: Shading) -> Vec<u8> {
    let mut scene = gloss::default_scene(W, H).expect("default scene");
    for o in &mut scene.objects {
        o.shading = shading;
    }
    let frame = Renderer::new(2).unwrap().render(&scene).expect("render");
    frame.to_rgba8(Encoding::Srgb)
}

/// Compares `actual` with the golden `name.png` (or writes it when blessing).
fn check_golden(name: &str, actual: &[u8]) {
    let path = golden_dir().join(format!("{name}.png"));
    if std::env::var_os("GLOSS_BLESS").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(golden_dir()).unwrap();
        gloss::output::save_rgba8(&path, W, H, actual).unwrap();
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
    assert_eq!((gw, gh), (W, H), "{name}: golden image has another size");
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
    let fraction = above_1 as f64 / (W * H) as f64;
    if worst > MAX_DIFF || fraction > MAX_FRACTION_ABOVE_1 {
        let out = common::test_output_dir();
        let actual_path = out.join(format!("{name}.actual.png"));
        let diff_path = out.join(format!("{name}.diff.png"));
        gloss::output::save_rgba8(&actual_path, W, H, actual).unwrap();
        gloss::output::save_rgba8(&diff_path, W, H, &diff).unwrap();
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

#[test]
fn golden_default_scene_constant() {
    check_golden("default_constant", &render_default(Shading::Constant));
}

#[test]
fn golden_default_scene_gouraud() {
    check_golden("default_gouraud", &render_default(Shading::Gouraud));
}

#[test]
fn golden_default_scene_phong() {
    check_golden("default_phong", &render_default(Shading::Phong));
}
