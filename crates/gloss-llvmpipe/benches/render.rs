//! Criterion benches of the llvmpipe scenes (shared/bench/llvmpipe/export):
//! flat / Gouraud / Phong shading, the texture mode (Phong with the diffuse
//! texture, trilinear), the bump mode (texture plus the height map's
//! per-texel slopes) and the envmap mode (Phong plus the reflected cube map)
//! of the 1k, 100k and 1M torus at 1920×1080,
//! on 1 and 2 threads. One group per triangle count; the time is one whole
//! `Renderer::render_into` call into a framebuffer reused from frame to frame
//! (the clear included, as llvmpipe's clear + draw + finish); scene building
//! is not timed. Sample counts are small so the whole run takes a few minutes;
//! for the side-by-side numbers with llvmpipe use `gloss bench` (see
//! benches/README.md). Without the export the benches print why they skip.

use std::time::Duration;

use criterion::{
    criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode, Throughput,
};
use gloss::{Framebuffer, Progress, Renderer};
use gloss_llvmpipe::{default_export_dir, BenchMode, BenchTris, LlvmpipeExport};

const THREADS: [usize; 2] = [1, 2];

fn llvmpipe_scenes(c: &mut Criterion) {
    let dir = default_export_dir();
    if !dir.join("scene.json").is_file() {
        eprintln!("SKIPPED: the llvmpipe benches because {} is missing (set GLOSS_SHARED to the shared folder)", dir.join("scene.json").display());
        return;
    }
    let export = match LlvmpipeExport::open(&dir) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("SKIPPED: the llvmpipe benches because the export does not read: {e}");
            return;
        }
    };
    let renderers: Vec<(usize, Renderer)> = THREADS
        .iter()
        .filter_map(|&t| Renderer::new(t).ok().map(|r| (t, r)))
        .collect();
    for tris in BenchTris::ALL {
        let mesh = match export.mesh(tris) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("SKIPPED: the {tris} torus because it does not load: {e}");
                continue;
            }
        };
        let mut group = c.benchmark_group(format!("llvmpipe_{tris}"));
        group
            .sample_size(10)
            // Frames of 5-150 ms: the same iteration count per sample keeps the 1M group short.
            .sampling_mode(SamplingMode::Flat)
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(2))
            .throughput(Throughput::Elements(tris.triangles() as u64));
        for mode in BenchMode::ALL {
            for (threads, renderer) in &renderers {
                let scene = match export.scene(mode, mesh.clone(), *threads) {
                    Ok(s) => s,
                    Err(e) => {
                        eprintln!("SKIPPED: {mode} {tris} because {e}");
                        continue;
                    }
                };
                let s = &scene.settings;
                let Ok(mut frame) = Framebuffer::new(s.width, s.height, s.background) else {
                    eprintln!("SKIPPED: {mode} {tris} because its frame size is invalid");
                    continue;
                };
                let progress = Progress::default();
                let id = BenchmarkId::new(mode.name(), format!("{threads}t"));
                group.bench_with_input(id, &scene, |b, scene| {
                    b.iter(|| {
                        renderer
                            .render_into(scene, &mut frame, &progress)
                            .expect("the llvmpipe scene renders")
                    })
                });
            }
        }
        group.finish();
    }
}

criterion_group!(benches, llvmpipe_scenes);
criterion_main!(benches);
