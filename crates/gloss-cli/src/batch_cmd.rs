//! `gloss batch JOB -o OUT`: every frame of a job file (docs/batch.md) on
//! every core, resumable: the frames already done (by the manifest in OUT)
//! are skipped, the rest rendered, each failure recorded and told at the
//! end with a non-zero exit. `--verify` re-hashes what is there instead;
//! `--ray ADDRESS` hands the same job to the Python package's Ray backend.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Instant;

use clap::Args;
use gloss::{Error, Result};
use gloss_batch::local::{self, Event, Workers};
use gloss_batch::manifest::{self, Output};
use gloss_batch::{Job, Plan};

use crate::deadline;
use crate::progress::{self, Status};

#[derive(Args, Debug)]
pub struct BatchArgs {
    /// The job file (TOML, docs/batch.md): inputs, views, sweep, size, samples, passes, output names.
    pub job: PathBuf,
    /// The output folder: the frames' files and manifest.jsonl (made if missing; a folder with a
    /// manifest is resumed).
    #[arg(short, long, value_name = "DIR")]
    pub output: PathBuf,
    /// Frames rendered at once [default: the job's `workers`, else one per core].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub workers: Option<u64>,
    /// Render threads per frame [default: the job's `threads`, else 1].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1024))]
    pub threads: Option<u64>,
    /// Render nothing: re-hash every file the manifest lists and say which are missing or
    /// changed (exit 1 if any is, or any frame failed).
    #[arg(long)]
    pub verify: bool,
    /// List the frames and which of them a run would render, render nothing.
    #[arg(long)]
    pub dry_run: bool,
    /// Jobs and models from others: inputs only from inside the job's folder, and every file an
    /// input names only from inside the input's folder: no absolute path, no `..`, no symbolic link
    /// leading out, no device (docs/robustness.md, "Paths and sandbox").
    #[arg(long)]
    pub sandbox: bool,
    /// Render on a Ray cluster instead (`auto`: the one running on this machine), through the
    /// Python package (`python3 -m gloss.batch`, or the interpreter in GLOSS_PYTHON).
    #[arg(long, value_name = "ADDRESS")]
    pub ray: Option<String>,
}

pub fn run(a: BatchArgs) -> Result<()> {
    if a.verify {
        return verify(&a);
    }
    if let Some(address) = &a.ray {
        return ray(&a, address);
    }
    let mut job = Job::load(&a.job)?;
    job.sandbox = a.sandbox;
    let w = Workers::choose(
        a.workers.map(|n| n as usize).or(job.workers),
        a.threads.map(|n| n as usize).or(job.threads),
    );
    let plan = Plan::new(job)?;
    let (records, broken) = manifest::read_manifest(&a.output)?;
    if broken > 0 {
        eprintln!(
            "warning: {}: {broken} line(s) that are not whole records (a killed run's last) were skipped",
            a.output.join(manifest::MANIFEST).display()
        );
    }
    let pending = manifest::pending(&plan, &a.output, &records);
    let total = plan.frames.len();
    if a.dry_run {
        for f in &plan.frames {
            let todo = if pending.binary_search(&f.index).is_ok() {
                "render"
            } else {
                "done"
            };
            let files: Vec<String> = f
                .outputs
                .iter()
                .map(|o| o.1.display().to_string())
                .collect();
            println!("{todo}\t{}\t{}", f.key, files.join(" "));
        }
        println!("{} of {total} frame(s) to render", pending.len());
        return Ok(());
    }
    let out = Output::open(&a.output)?;
    let show = std::io::stderr().is_terminal();
    let done = AtomicU64::new(0);
    let start = Instant::now();
    let cancel = AtomicBool::new(false);
    let n = pending.len() as u64;
    let status = || {
        let d = done.load(Ordering::Relaxed);
        let secs = start.elapsed().as_secs_f64();
        let fps = if secs > 0.0 { d as f64 / secs } else { 0.0 };
        let eta = if d > 0 {
            (n - d) as f64 / fps
        } else {
            f64::NAN
        };
        Status {
            what: format!("rendering ({fps:.1} frames/s, ETA {})", clock(eta)),
            counts: Some((d, n, "frames")),
        }
    };
    let warned = AtomicU64::new(0);
    let on_event = |e: Event| {
        let Event::Frame(r) = e;
        done.fetch_add(1, Ordering::Relaxed);
        if !r.warnings.is_empty() {
            warned.fetch_add(1, Ordering::Relaxed);
        }
    };
    // Ctrl-C stops the job gently: the frames in flight are cancelled and
    // left undone, the manifest stays whole, and a re-run resumes.
    deadline::catch_interrupt();
    let stop = || cancel.store(true, Ordering::Relaxed);
    let summary = progress::run_stoppable(show, status, &stop, || {
        local::run(&plan, &out, &pending, w, &on_event, &cancel)
    })?;
    let secs = start.elapsed().as_secs_f64();
    println!(
        "{}: {} frame(s): {} rendered in {:.1} s ({:.2} frames/s, {} worker(s) x {} thread(s)), {} already done, {} failed",
        a.output.display(),
        summary.total,
        summary.rendered,
        secs,
        summary.rendered as f64 / secs.max(1e-9),
        w.workers,
        w.threads,
        summary.skipped,
        summary.failed.len()
    );
    if summary.cancelled > 0 {
        eprintln!(
            "stopped: {} frame(s) left undone; the same command resumes the job",
            summary.cancelled
        );
    }
    let warned = warned.load(Ordering::Relaxed);
    if warned > 0 {
        eprintln!(
            "warning: {warned} frame(s) have warnings (their records' \"warnings\" in {})",
            a.output.join(manifest::MANIFEST).display()
        );
    }
    for (key, e) in &summary.failed {
        eprintln!("failed: {key}: {e}");
    }
    if summary.cancelled > 0 && deadline::expired() {
        return Err(deadline::error());
    }
    if summary.cancelled > 0 {
        return Err(Error::Cancelled);
    }
    if summary.failed.is_empty() {
        return Ok(());
    }
    Err(Error::Invalid {
        what: "batch",
        message: format!(
            "{} of {} frame(s) failed (recorded in {}; a re-run tries them again)",
            summary.failed.len(),
            summary.total,
            a.output.join(manifest::MANIFEST).display()
        ),
    })
}

/// Seconds as `1h02m03s`, `2m03s` or `3s`.
fn clock(secs: f64) -> String {
    if !secs.is_finite() {
        return "-".into();
    }
    let s = secs.round() as u64;
    match (s / 3600, s / 60 % 60, s % 60) {
        (0, 0, s) => format!("{s}s"),
        (0, m, s) => format!("{m}m{s:02}s"),
        (h, m, s) => format!("{h}h{m:02}m{s:02}s"),
    }
}

fn verify(a: &BatchArgs) -> Result<()> {
    let mut job = Job::load(&a.job)?;
    job.sandbox = a.sandbox;
    let plan = Plan::new(job)?;
    let v = manifest::verify(&plan, &a.output)?;
    for key in &v.missing {
        eprintln!("missing: {key}: not rendered (or its settings changed since)");
    }
    for (path, why) in &v.bad {
        eprintln!("bad: {}: {why}", a.output.join(path).display());
    }
    for (key, e) in &v.failed {
        eprintln!("failed: {key}: {e}");
    }
    println!(
        "{}: {} file(s) verified, {} missing or changed, {} frame(s) failed, {} not rendered",
        a.output.display(),
        v.good,
        v.bad.len(),
        v.failed.len(),
        v.missing.len()
    );
    if v.bad.is_empty() && v.failed.is_empty() && v.missing.is_empty() {
        return Ok(());
    }
    Err(Error::Invalid {
        what: "batch",
        message: format!(
            "{}: the output does not match its manifest",
            a.output.display()
        ),
    })
}

/// `python3 -m gloss.batch JOB -o OUT --ray ADDRESS [...]`, its exit passed on.
fn ray(a: &BatchArgs, address: &str) -> Result<()> {
    let python = std::env::var("GLOSS_PYTHON").unwrap_or_else(|_| "python3".into());
    let mut cmd = std::process::Command::new(&python);
    cmd.args(["-m", "gloss.batch"])
        .arg(&a.job)
        .arg("-o")
        .arg(&a.output)
        .args(["--ray", address]);
    if let Some(n) = a.threads {
        cmd.args(["--threads", &n.to_string()]);
    }
    if a.dry_run {
        cmd.arg("--dry-run");
    }
    if a.sandbox {
        cmd.arg("--sandbox");
    }
    let status = cmd.status().map_err(|e| Error::Invalid {
        what: "--ray",
        message: format!(
            "could not start {python} (set GLOSS_PYTHON to the Python that has the gloss package and ray): {e}"
        ),
    })?;
    if status.success() {
        return Ok(());
    }
    Err(Error::Invalid {
        what: "--ray",
        message: format!("{python} -m gloss.batch ended with {status}"),
    })
}
