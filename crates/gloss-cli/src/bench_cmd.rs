//! `gloss bench`: renders the llvmpipe benchmark scenes and reports ms per
//! frame as a markdown table on stdout, with llvmpipe's figure beside each and
//! the PSNR against llvmpipe's reference frame where the export has one.
//!
//! Protocol (bench.py's): per (tris, mode, threads), `--warmup` frames, then
//! `--frames` timed frames; a frame's time is one whole
//! `Renderer::render_rgba8_into` call into an 8-bit linear RGBA picture kept
//! from frame to frame, as llvmpipe's 'finish' figure is a frame in its
//! RGBA8 renderbuffer (the clear and the 8-bit encoding, done in the tile
//! pass, are included); `--frame float` times `Renderer::render_into` into
//! a float framebuffer instead (the 8-bit conversion for the PSNR not
//! timed). Building the scene (loading or generating the mesh) is not timed. Before
//! each measurement it waits up to `--quiet-wait` s for other processes to go
//! idle, and records the share of the machine they used while it ran; a
//! contended measurement (over 5 %) is retried up to `--retries` times, the
//! least contended kept, and marked `*` in the table. Beside the wall-clock
//! median it reports the renderer's CPU time per frame (all its threads,
//! from `/proc/self/task/*/schedstat`): on a shared machine the 1-thread CPU
//! time is the figure that other processes disturb least.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use clap::Args;
use gloss::Encoding;
use gloss::{output, Error, Framebuffer, Progress, Renderer, Result, Rgba8Image};
use gloss_llvmpipe::{BenchMode, BenchTris, Comparison, LlvmpipeExport};

use crate::args::{parse_mode, parse_threads, parse_tris};
use crate::cpu::{self, CpuSample};

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// The export folder of `bench.py --export` [default: $GLOSS_SHARED/bench/llvmpipe/export, else ../shared beside the repository].
    #[arg(long, value_name = "DIR")]
    pub export: Option<PathBuf>,
    /// Shading modes, a comma list.
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "flat,gouraud,phong,texture,bump,envmap", value_parser = parse_mode)]
    pub modes: Vec<BenchMode>,
    /// Frame size, WxH [default: the export's, 1920x1080]; at another size llvmpipe's frames
    /// are not compared (its timings, from its own size, are shown as they are).
    #[arg(long, value_name = "WxH", value_parser = crate::args::parse_size)]
    size: Option<crate::args::Size>,
    /// Triangle presets, a comma list of 1k, 100k, 1M (the harness's) and 10M.
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "1k,100k,1M", value_parser = parse_tris)]
    pub tris: Vec<BenchTris>,
    /// Thread counts, a comma list (0 = one per core).
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "1,2", value_parser = parse_threads)]
    pub threads: Vec<usize>,
    /// Samples per pixel, a comma list of 1, 2, 4, 8, 16 (llvmpipe's frames are single-sampled).
    #[arg(long, value_name = "LIST", value_delimiter = ',', default_value = "1", value_parser = crate::args::parse_samples)]
    pub samples: Vec<u32>,
    /// Timed frames per measurement (the median is reported).
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub frames: u32,
    /// Untimed frames before the timed ones.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(0..=100_000))]
    pub warmup: u32,
    /// Write each frame (and its difference to llvmpipe's, |a-b|x8) as PNG into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Also write every measurement as JSON to this file.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// llvmpipe's figures from a bench.py results.json measured on this machine
    /// [default: the timings recorded in the export's scene.json, from another machine].
    #[arg(long, value_name = "FILE")]
    pub llvmpipe: Option<PathBuf>,
    /// What a timed frame is written into: `rgba8`, an 8-bit picture encoded in the tile
    /// pass (`Renderer::render_rgba8_into`, what llvmpipe's 'finish' frame is), or `float`,
    /// the linear RGBA f32 + depth framebuffer (`Renderer::render_into`).
    #[arg(long, value_enum, default_value_t = FrameKind::Rgba8)]
    pub frame: FrameKind,
    /// Seconds to wait for other processes to go idle before each measurement.
    #[arg(long, value_name = "SECS", default_value_t = 20.0)]
    pub quiet_wait: f64,
    /// Times a contended measurement is retried (the least contended is kept).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(0..=20))]
    pub retries: u32,
}

/// What `gloss bench` times a frame into (`--frame`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FrameKind {
    /// 8-bit linear RGBA, encoded in the tile pass.
    Rgba8,
    /// Linear RGBA f32 and f32 depth.
    Float,
}

impl FrameKind {
    fn name(self) -> &'static str {
        match self {
            FrameKind::Rgba8 => "rgba8",
            FrameKind::Float => "float",
        }
    }

    /// What the table's header says a timed frame is.
    fn describe(self) -> &'static str {
        match self {
            FrameKind::Rgba8 => "a frame = render_rgba8_into an 8-bit RGBA picture (encoded in the tile pass, as llvmpipe's finish)",
            FrameKind::Float => "a frame = render_into the float RGBA + depth framebuffer (8-bit conversion not timed)",
        }
    }
}

/// Other processes above this share of the machine make a measurement "contended".
const CONTENDED: f64 = 0.05;

/// One row of the table.
struct Row {
    tris: BenchTris,
    mode: BenchMode,
    samples: u32,
    threads: usize,
    median_ms: f64,
    min_ms: f64,
    /// CPU ms per timed frame, all threads of the process.
    cpu_ms: Option<f64>,
    foreign: Option<f64>,
    /// Median ms of the frame's stages: prepare (vertex stage), setup and
    /// binning, tiles (raster and shading) (`Progress::*_ns`).
    stages_ms: [f64; 3],
    /// The process's peak resident memory over the measurement, MiB.
    peak_mib: Option<f64>,
    /// llvmpipe's median and whether that measurement was contended.
    llvmpipe_ms: Option<(f64, bool)>,
    cmp: Option<Comparison>,
}

pub fn run(a: BenchArgs) -> Result<()> {
    let export_dir = a
        .export
        .clone()
        .unwrap_or_else(gloss_llvmpipe::default_export_dir);
    if !export_dir.join("scene.json").is_file() {
        return Err(Error::Io {
            path: export_dir.join("scene.json"),
            source: std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "no llvmpipe export here (give its folder with --export DIR)",
            ),
        });
    }
    let export = LlvmpipeExport::open(&export_dir)?;
    let (llvmpipe, llvmpipe_from) = match &a.llvmpipe {
        Some(p) => (
            LlvmpipeTimes::from_results_json(p)?,
            format!("{} (this machine)", p.display()),
        ),
        None => (
            LlvmpipeTimes::from_scene_json(&export_dir.join("scene.json"))?,
            "the export's scene.json (measured on the export's machine, not this one)".to_string(),
        ),
    };
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).map_err(|e| Error::Io {
            path: dir.clone(),
            source: e,
        })?;
    }

    let mut rows = Vec::new();
    let mut nondeterministic = Vec::new();
    for &tris in &a.tris {
        eprintln!("bench: building the {tris} torus…");
        let mesh = export.mesh(tris)?;
        for &mode in &a.modes {
            let reference = match export.reference_path(mode, tris) {
                Some(p) => Some(output::load_rgba8(&p)?),
                None => None,
            };
            for &samples in &a.samples {
                let mut first: Option<Vec<u8>> = None;
                for &threads in &a.threads {
                    let mut scene = export.scene(mode, mesh.clone(), threads)?;
                    scene.settings.samples = samples;
                    if let Some(size) = a.size {
                        (scene.settings.width, scene.settings.height) = (size.width, size.height);
                    }
                    let renderer = Renderer::new(threads)?;
                    let mut best: Option<Measurement> = None;
                    for _attempt in 0..=a.retries {
                        cpu::wait_for_quiet(
                            Duration::from_secs_f64(a.quiet_wait.max(0.0)),
                            CONTENDED,
                        );
                        let m = measure(&renderer, &scene, a.frame, a.warmup, a.frames)?;
                        let contended = m.foreign.is_some_and(|f| f > CONTENDED);
                        if best
                            .as_ref()
                            .is_none_or(|b| m.foreign.unwrap_or(0.0) < b.foreign.unwrap_or(0.0))
                        {
                            best = Some(m);
                        }
                        if !contended {
                            break;
                        }
                    }
                    let Some(m) = best else { continue };
                    let rgba = m.frame;
                    let cmp = match &reference {
                        Some((w, h, r))
                            if *w == scene.settings.width && *h == scene.settings.height =>
                        {
                            Some(Comparison::new(*w, *h, &rgba, r)?)
                        }
                        Some((w, h, _)) => {
                            eprintln!("warning: llvmpipe's {mode}_{tris}.png is {w}x{h}, not the scene's size: not compared");
                            None
                        }
                        None => None,
                    };
                    match &first {
                        None => {
                            if let Some(dir) = &a.out {
                                let (w, h) = (scene.settings.width, scene.settings.height);
                                let ms = if samples > 1 {
                                    format!("_{samples}x")
                                } else {
                                    String::new()
                                };
                                output::save_rgba8(
                                    &dir.join(format!("{mode}_{tris}{ms}.png")),
                                    w,
                                    h,
                                    &rgba,
                                )?;
                                if let Some((_, _, r)) = &reference {
                                    let diff = gloss_llvmpipe::diff_rgba8(&rgba, r);
                                    output::save_rgba8(
                                        &dir.join(format!("{mode}_{tris}{ms}_diff.png")),
                                        w,
                                        h,
                                        &diff,
                                    )?;
                                }
                            }
                            first = Some(rgba);
                        }
                        Some(f) if *f != rgba => nondeterministic.push(format!(
                            "{mode} {tris} ({samples} samples) at {threads} threads"
                        )),
                        Some(_) => {}
                    }
                    let row = Row {
                        tris,
                        mode,
                        samples,
                        threads,
                        median_ms: m.median_ms,
                        min_ms: m.min_ms,
                        cpu_ms: m.cpu_ms,
                        foreign: m.foreign,
                        stages_ms: m.stages_ms,
                        peak_mib: m.peak_mib,
                        llvmpipe_ms: llvmpipe.get(mode, tris, threads),
                        cmp,
                    };
                    eprintln!(
                    "bench: {mode} {tris}, {samples} sample(s), {threads} thread(s): median {:.2} ms, min {:.2} ms, CPU {} ms/frame{}",
                    row.median_ms,
                    row.min_ms,
                    row.cpu_ms.map(|c| format!("{c:.2}")).unwrap_or_else(|| "?".into()),
                    row.cmp
                        .as_ref()
                        .map(|c| format!(", PSNR {}", psnr_text(c.psnr)))
                        .unwrap_or_default()
                );
                    rows.push(row);
                }
            }
        }
    }
    let size = a.size.map_or(export.image_size(), |s| (s.width, s.height));
    print!("{}", table(&rows, &a, size, &llvmpipe_from));
    if let Some(path) = &a.json {
        let text = json_report(&rows, &a, &nondeterministic, &llvmpipe_from);
        std::fs::write(path, text).map_err(|e| Error::Io {
            path: path.clone(),
            source: e,
        })?;
    }
    if nondeterministic.is_empty() {
        println!("\nFrames identical across thread counts: yes.");
    } else {
        println!(
            "\nFrames NOT identical to the first thread count's: {}.",
            nondeterministic.join("; ")
        );
    }
    Ok(())
}

struct Measurement {
    median_ms: f64,
    min_ms: f64,
    cpu_ms: Option<f64>,
    foreign: Option<f64>,
    stages_ms: [f64; 3],
    peak_mib: Option<f64>,
    /// The last frame, 8-bit linear RGBA.
    frame: Vec<u8>,
}

fn measure(
    renderer: &Renderer,
    scene: &gloss::Scene,
    kind: FrameKind,
    warmup: u32,
    frames: u32,
) -> Result<Measurement> {
    // One framebuffer (or picture) for all frames, as llvmpipe keeps its
    // renderbuffer: each call writes every pixel (the clear is part of the
    // timed call). The picture is linear 8-bit, as llvmpipe's frames are.
    let s = &scene.settings;
    let mut frame = match kind {
        FrameKind::Float => Some(Framebuffer::new(s.width, s.height, s.background)?),
        FrameKind::Rgba8 => None,
    };
    let mut picture = Rgba8Image::default();
    let progress = Progress::default();
    let mut render = || match &mut frame {
        Some(f) => renderer.render_into(scene, f, &progress),
        None => renderer.render_rgba8_into(scene, Encoding::Linear, &mut picture, &progress),
    };
    for _ in 0..warmup {
        render()?;
    }
    let mut times = Vec::with_capacity(frames as usize);
    let mut stages: [Vec<f64>; 3] = Default::default();
    reset_peak_memory();
    let before = CpuSample::now();
    let cpu_before = process_cpu_ns();
    for _ in 0..frames {
        let t = Instant::now();
        render()?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
        let ns = [&progress.prepare_ns, &progress.setup_ns, &progress.tiles_ns];
        for (v, ns) in stages.iter_mut().zip(ns) {
            v.push(ns.load(std::sync::atomic::Ordering::Relaxed) as f64 * 1e-6);
        }
    }
    let cpu_after = process_cpu_ns();
    let after = CpuSample::now();
    let cpu_ms = cpu_before
        .zip(cpu_after)
        .map(|(b, a)| a.saturating_sub(b) as f64 * 1e-6 / frames as f64);
    let foreign = before.zip(after).and_then(|(b, a)| b.foreign_share(&a));
    times.sort_by(f64::total_cmp);
    let stages_ms = stages.map(|mut v| {
        v.sort_by(f64::total_cmp);
        median(&v)
    });
    Ok(Measurement {
        stages_ms,
        peak_mib: peak_memory_mib(),
        median_ms: median(&times),
        min_ms: times.first().copied().unwrap_or(f64::NAN),
        cpu_ms,
        foreign,
        frame: match frame {
            Some(f) => f.to_rgba8(Encoding::Linear),
            None => picture.rgba,
        },
    })
}

/// Starts the kernel's count of the peak resident memory anew (writing 5 to
/// `/proc/self/clear_refs`, Linux 4.0 and later); nothing elsewhere.
fn reset_peak_memory() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// The peak resident memory since [`reset_peak_memory`] (`VmHWM` of
/// `/proc/self/status`), MiB: the scene (meshes, textures) and the frame's
/// buffers together. `None` where /proc is not there.
fn peak_memory_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// CPU time of this process so far in ns: the sum over its threads of
/// `/proc/self/task/*/schedstat`'s first field (time on a CPU). The
/// renderer's pool threads live as long as the `Renderer`, so the difference
/// over a measurement is the render's CPU time (the waiting main thread
/// adds almost nothing). `None` where /proc is not there.
fn process_cpu_ns() -> Option<u64> {
    let mut sum = 0u64;
    for entry in std::fs::read_dir("/proc/self/task").ok()? {
        let path = entry.ok()?.path().join("schedstat");
        // A thread may end between the listing and the read: skip it.
        let Ok(text) = std::fs::read_to_string(path) else {
            continue;
        };
        sum += text.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(sum)
}

/// numpy's median of sorted values.
fn median(sorted: &[f64]) -> f64 {
    let n = sorted.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => sorted[n / 2],
        _ => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

fn psnr_text(p: f64) -> String {
    if p.is_infinite() {
        "inf dB".into()
    } else {
        format!("{p:.2} dB")
    }
}

fn table(rows: &[Row], a: &BenchArgs, (width, height): (u32, u32), llvmpipe_from: &str) -> String {
    use std::fmt::Write as _;
    let mut o = String::new();
    let cpu = cpu_model().unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(0);
    let _ = writeln!(o, "Gloss {} ({} lanes) on {cpu} ({cores} CPUs), llvmpipe scenes at {width}x{height}, {} warm-up + {} timed frames, median and min ms per frame; {}\n", env!("CARGO_PKG_VERSION"), gloss::Isa::active(), a.warmup, a.frames, a.frame.describe());
    let _ = writeln!(o, "| tris | mode | samples | threads | Gloss median | Gloss min | Gloss CPU | llvmpipe median | llvmpipe / Gloss | PSNR vs llvmpipe | max err RGB | px > 8 levels | covered in one | prepare / setup / tiles | peak MiB |");
    let _ = writeln!(
        o,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in rows {
        let star = if r.foreign.is_some_and(|f| f > CONTENDED) {
            "*"
        } else {
            ""
        };
        let lp = r
            .llvmpipe_ms
            .map(|(x, c)| format!("{x:.2}{}", if c { "*" } else { "" }))
            .unwrap_or_else(|| "–".into());
        let ratio = r
            .llvmpipe_ms
            .map(|(x, _)| format!("{:.2}x", x / r.median_ms))
            .unwrap_or_else(|| "–".into());
        let (psnr, maxe, over8, one) = match &r.cmp {
            Some(c) => (
                psnr_text(c.psnr),
                format!("{} {} {}", c.max_abs[0], c.max_abs[1], c.max_abs[2]),
                format!("{:.4} %", c.over_percent(1)),
                c.covered_in_one.to_string(),
            ),
            None => ("–".into(), "–".into(), "–".into(), "–".into()),
        };
        let cpu = r
            .cpu_ms
            .map(|c| format!("{c:.2}"))
            .unwrap_or_else(|| "–".into());
        let peak = r
            .peak_mib
            .map(|m| format!("{m:.0}"))
            .unwrap_or_else(|| "–".into());
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {:.2}{star} | {:.2} | {cpu} | {lp} | {ratio} | {psnr} | {maxe} | {over8} | {one} | {:.1} / {:.1} / {:.1} | {peak} |",
            r.tris, r.mode, r.samples, r.threads, r.median_ms, r.min_ms,
            r.stages_ms[0], r.stages_ms[1], r.stages_ms[2]
        );
    }
    let _ = writeln!(o, "\nms per frame; Gloss CPU = CPU ms per frame summed over the renderer's threads; `*` = other processes used more than 5 % of the machine during the measurement. llvmpipe figures (LP_NUM_THREADS = threads, 'finish' protocol) from {llvmpipe_from}. prepare / setup / tiles = the medians of the frame's stages: the vertex stage and per-polygon colours, setup and binning, the tiles (raster and shading); the rest of a frame is the shadow and scene maps (none here) and the pool's hand-offs. peak MiB = the process's peak resident memory over the measurement (the scene and the frame's buffers).");
    o
}

fn json_report(
    rows: &[Row],
    a: &BenchArgs,
    nondeterministic: &[String],
    llvmpipe_from: &str,
) -> String {
    use serde_json::json;
    let finite = |x: f64| {
        if x.is_finite() {
            json!(x)
        } else {
            json!(x.to_string())
        }
    };
    let rows: Vec<_> = rows
        .iter()
        .map(|r| {
            json!({
                "tris": r.tris.name(),
                "mode": r.mode.name(),
                "samples": r.samples,
                "threads": r.threads,
                "median_ms": r.median_ms,
                "stages_ms": { "prepare": r.stages_ms[0], "setup": r.stages_ms[1], "tiles": r.stages_ms[2] },
                "peak_mib": r.peak_mib,
                "min_ms": r.min_ms,
                "cpu_ms_per_frame": r.cpu_ms,
                "foreign_cpu_share": r.foreign,
                "llvmpipe_median_ms": r.llvmpipe_ms.map(|x| x.0),
                "llvmpipe_contended": r.llvmpipe_ms.map(|x| x.1),
                "psnr_db": r.cmp.as_ref().map(|c| finite(c.psnr)),
                "max_abs_rgb": r.cmp.as_ref().map(|c| c.max_abs),
                "pixels_over_2_8_32": r.cmp.as_ref().map(|c| c.over),
                "covered_in_one": r.cmp.as_ref().map(|c| c.covered_in_one),
            })
        })
        .collect();
    let v = json!({
        "gloss_version": env!("CARGO_PKG_VERSION"),
        "cpu": cpu_model(),
        "isa": gloss::Isa::active().name(),
        "cpus": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(0),
        "frames": a.frames,
        "frame": a.frame.name(),
        "warmup": a.warmup,
        "llvmpipe_from": llvmpipe_from,
        "frames_identical_across_threads": nondeterministic.is_empty(),
        "rows": rows,
    });
    serde_json::to_string_pretty(&v).unwrap_or_default()
}

fn cpu_model() -> Option<String> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("model name"))?;
    Some(line.split_once(':')?.1.trim().to_string())
}

/// llvmpipe's 'finish' medians per (mode, tris label, LP_NUM_THREADS).
struct LlvmpipeTimes(Vec<(String, String, String, f64, f64)>);

impl LlvmpipeTimes {
    /// (median ms, contended) of the least contended matching entry (of repeats).
    fn get(&self, mode: BenchMode, tris: BenchTris, threads: usize) -> Option<(f64, bool)> {
        let t = threads.to_string();
        self.0
            .iter()
            .filter(|(m, tr, th, _, _)| {
                m == mode.name() && tr.eq_ignore_ascii_case(tris.name()) && *th == t
            })
            .min_by(|a, b| a.4.total_cmp(&b.4))
            .map(|e| (e.3, e.4 > CONTENDED))
    }

    fn read_json(path: &std::path::Path) -> Result<serde_json::Value> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        serde_json::from_str(&text).map_err(|e| Error::Scene {
            file: path.to_path_buf(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })
    }

    /// `results` of a bench.py results.json.
    fn from_results_json(path: &std::path::Path) -> Result<LlvmpipeTimes> {
        let v = Self::read_json(path)?;
        let Some(results) = v.get("results").and_then(|r| r.as_array()) else {
            return Err(Error::Scene {
                file: path.to_path_buf(),
                line: 0,
                column: 0,
                message: "no 'results' list: not a bench.py results.json".into(),
            });
        };
        let rows = results
            .iter()
            .filter_map(|r| {
                Some((
                    r.get("mode")?.as_str()?.to_string(),
                    r.get("tris_label")?.as_str()?.to_string(),
                    r.get("threads")?.as_str()?.to_string(),
                    r.get("finish")?.get("median_ms")?.as_f64()?,
                    r.get("foreign_cpu_share")
                        .and_then(|x| x.as_f64())
                        .unwrap_or(0.0),
                ))
            })
            .collect();
        Ok(LlvmpipeTimes(rows))
    }

    /// `llvmpipe_timings.rows` of the export's scene.json (may be absent).
    fn from_scene_json(path: &std::path::Path) -> Result<LlvmpipeTimes> {
        let v = Self::read_json(path)?;
        let rows = v
            .get("llvmpipe_timings")
            .and_then(|t| t.get("rows"))
            .and_then(|r| r.as_array())
            .map(|rows| {
                rows.iter()
                    .filter_map(|r| {
                        Some((
                            r.get("mode")?.as_str()?.to_string(),
                            r.get("tris")?.as_str()?.to_string(),
                            r.get("LP_NUM_THREADS")?.as_str()?.to_string(),
                            r.get("finish_median_ms")?.as_f64()?,
                            r.get("foreign_cpu_share")
                                .and_then(|x| x.as_f64())
                                .unwrap_or(0.0),
                        ))
                    })
                    .collect()
            })
            .unwrap_or_default();
        Ok(LlvmpipeTimes(rows))
    }
}

#[cfg(test)]
mod tests {
    use super::{median, process_cpu_ns};

    #[test]
    fn process_cpu_time_grows_with_work() {
        let Some(a) = process_cpu_ns() else {
            eprintln!("SKIPPED: no /proc/self/task here");
            return;
        };
        let t = std::time::Instant::now();
        let mut x = 1u64;
        while t.elapsed() < std::time::Duration::from_millis(30) {
            x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
        }
        let b = process_cpu_ns().unwrap();
        // At least a few ms of the 30 ms busy loop were on a CPU.
        assert!(b >= a + 3_000_000, "{a} -> {b}");
    }

    #[test]
    fn median_like_numpy() {
        assert_eq!(median(&[1.0, 2.0, 10.0]), 2.0);
        assert_eq!(median(&[1.0, 2.0, 3.0, 10.0]), 2.5);
        assert!(median(&[]).is_nan());
    }
}
