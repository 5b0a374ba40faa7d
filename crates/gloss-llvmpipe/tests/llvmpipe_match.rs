//! Golden test against Mesa llvmpipe: the 1k torus in flat, Gouraud and Phong
//! shading, in the texture mode (Phong with the diffuse texture, trilinear),
//! the bump mode (texture plus the height map's per-texel slopes) and the
//! envmap mode (Phong plus the reflected cube map) must come within 40 dB PSNR (RGB, 8-bit, compare.py's measure)
//! of llvmpipe's frames `export/reference/<mode>_1k.png`; the 100k torus too
//! (the test profile is optimised, so it takes a second or two).
//!
//! The export is `$GLOSS_SHARED/bench/llvmpipe/export` or the `shared` folder
//! beside the repository; without it the tests print SKIPPED and pass. On a
//! failure the actual frame and |actual − reference| × 8 are written to
//! `target/test-output/llvmpipe_<mode>_<tris>{,_diff}.png`.

use std::path::{Path, PathBuf};

use gloss::Encoding;
use gloss::{output, Renderer};
use gloss_llvmpipe::{BenchMode, BenchTris, Comparison};

/// Smallest PSNR accepted, in dB.
const MIN_PSNR: f64 = 40.0;

fn export_dir() -> Option<PathBuf> {
    let dir = gloss_llvmpipe::default_export_dir();
    if dir.join("scene.json").is_file() {
        Some(dir)
    } else {
        println!(
            "SKIPPED: the llvmpipe comparison because {} is missing",
            dir.join("scene.json").display()
        );
        None
    }
}

fn output_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target"));
    target.join("test-output")
}

fn check(mode: BenchMode, tris: BenchTris) {
    let Some(dir) = export_dir() else { return };
    let export = gloss_llvmpipe::LlvmpipeExport::open(&dir).expect("scene.json reads");
    let Some(reference) = export.reference_path(mode, tris) else {
        println!("SKIPPED: {mode} {tris} because the export has no reference/{mode}_{tris}.png");
        return;
    };
    let scene = export
        .scene(mode, export.mesh(tris).expect("the torus loads"), 0)
        .expect("the scene builds");
    let frame = Renderer::new(0).unwrap().render(&scene).expect("renders");
    let actual = frame.to_rgba8(Encoding::Linear);
    let (w, h, expected) = output::load_rgba8(&reference).expect("the reference frame reads");
    assert_eq!((w, h), (frame.width(), frame.height()), "reference size");
    let cmp = Comparison::new(w, h, &actual, &expected).unwrap();
    println!("{mode} {tris} vs llvmpipe:\n{cmp}");
    if cmp.psnr < MIN_PSNR {
        let out = output_dir();
        std::fs::create_dir_all(&out).unwrap();
        let name = format!("llvmpipe_{mode}_{tris}");
        output::save_rgba8(&out.join(format!("{name}.png")), w, h, &actual).unwrap();
        output::save_rgba8(
            &out.join(format!("{name}_diff.png")),
            w,
            h,
            &gloss_llvmpipe::diff_rgba8(&actual, &expected),
        )
        .unwrap();
        panic!(
            "{mode} {tris}: PSNR {:.2} dB < {MIN_PSNR} dB against {}; wrote {}/{name}.png and {name}_diff.png",
            cmp.psnr,
            reference.display(),
            out.display()
        );
    }
}

#[test]
fn flat_1k_matches_llvmpipe() {
    check(BenchMode::Flat, BenchTris::K1);
}

#[test]
fn gouraud_1k_matches_llvmpipe() {
    check(BenchMode::Gouraud, BenchTris::K1);
}

#[test]
fn phong_1k_matches_llvmpipe() {
    check(BenchMode::Phong, BenchTris::K1);
}

#[test]
fn flat_100k_matches_llvmpipe() {
    check(BenchMode::Flat, BenchTris::K100);
}

#[test]
fn gouraud_100k_matches_llvmpipe() {
    check(BenchMode::Gouraud, BenchTris::K100);
}

#[test]
fn phong_100k_matches_llvmpipe() {
    check(BenchMode::Phong, BenchTris::K100);
}

#[test]
fn texture_1k_matches_llvmpipe() {
    check(BenchMode::Texture, BenchTris::K1);
}

#[test]
fn texture_100k_matches_llvmpipe() {
    check(BenchMode::Texture, BenchTris::K100);
}

#[test]
fn bump_1k_matches_llvmpipe() {
    check(BenchMode::Bump, BenchTris::K1);
}

#[test]
fn bump_100k_matches_llvmpipe() {
    check(BenchMode::Bump, BenchTris::K100);
}

#[test]
fn envmap_1k_matches_llvmpipe() {
    check(BenchMode::Envmap, BenchTris::K1);
}

#[test]
fn envmap_100k_matches_llvmpipe() {
    check(BenchMode::Envmap, BenchTris::K100);
}

fn render_four_wide(scene: &gloss::Scene, four_wide: bool) -> gloss::Framebuffer {
    Renderer::new(2)
        .unwrap()
        .with_four_wide(four_wide)
        .render(scene)
        .expect("renders")
}

/// Pixels where the two frames differ (colour or depth bits).
fn differing(a: &gloss::Framebuffer, b: &gloss::Framebuffer) -> usize {
    let bits = |f: &gloss::Framebuffer| -> Vec<u32> {
        f.color
            .iter()
            .flat_map(|p| p.map(f32::to_bits))
            .chain(f.depth.iter().map(|d| d.to_bits()))
            .collect()
    };
    let (a, b) = (bits(a), bits(b));
    a.iter().zip(&b).filter(|(x, y)| x != y).count()
}

/// The export and its 1k torus, or `None` (saying it skips) where the
/// export is missing.
fn export_and_1k_torus() -> Option<(gloss_llvmpipe::LlvmpipeExport, std::sync::Arc<gloss::Mesh>)> {
    let dir = gloss_llvmpipe::default_export_dir();
    if !dir.join("scene.json").is_file() {
        println!(
            "SKIPPED: the benchmark scenes because {} is missing",
            dir.join("scene.json").display()
        );
        return None;
    }
    let export = gloss_llvmpipe::LlvmpipeExport::open(&dir).expect("scene.json reads");
    let mesh = export.mesh(BenchTris::K1).expect("the torus loads");
    Some((export, mesh))
}

/// The four-pixel paths give the scalar reference's frame on the
/// benchmark scenes too (gloss's own tests hold them on a scene using
/// every branch).
#[test]
fn four_wide_paths_give_the_reference_frame_on_the_benchmark_scenes() {
    let Some((export, mesh)) = export_and_1k_torus() else {
        return;
    };
    for mode in [BenchMode::Texture, BenchMode::Bump, BenchMode::Envmap] {
        let scene = export
            .scene(mode, mesh.clone(), 2)
            .expect("the scene builds");
        let (fast, reference) = (
            render_four_wide(&scene, true),
            render_four_wide(&scene, false),
        );
        assert_eq!(
            differing(&fast, &reference),
            0,
            "{} frames differ",
            mode.name()
        );
    }
}

/// Every instruction set this CPU has gives the baseline's frame on every
/// benchmark scene (all six modes, the 1k torus; 4 samples for Phong too),
/// with the four-pixel paths on.
#[test]
fn every_instruction_set_gives_the_baseline_frame_on_the_benchmark_scenes() {
    let Some((export, mesh)) = export_and_1k_torus() else {
        return;
    };
    let mut scenes: Vec<(String, gloss::Scene)> = BenchMode::ALL
        .iter()
        .map(|&mode| {
            let scene = export
                .scene(mode, mesh.clone(), 2)
                .expect("the scene builds");
            (mode.name().to_string(), scene)
        })
        .collect();
    let mut msaa = export
        .scene(BenchMode::Phong, mesh.clone(), 2)
        .expect("the scene builds");
    msaa.settings.samples = 4;
    scenes.push(("phong, 4 samples".into(), msaa));
    let render = |isa: gloss::Isa| {
        isa.set_active().unwrap();
        let frames: Vec<_> = scenes
            .iter()
            .map(|(_, s)| render_four_wide(s, true))
            .collect();
        assert_eq!(gloss::Isa::active(), isa);
        frames
    };
    let base = render(gloss::Isa::Baseline);
    for isa in gloss::Isa::available().into_iter().skip(1) {
        for ((name, _), (frame, want)) in scenes.iter().zip(render(isa).iter().zip(&base)) {
            assert_eq!(differing(frame, want), 0, "{isa}: {name} frames differ");
        }
    }
    if !gloss::Isa::Avx2.supported() {
        println!("SKIPPED: avx2, which this CPU does not have");
    }
    gloss::Isa::best().set_active().unwrap();
}
