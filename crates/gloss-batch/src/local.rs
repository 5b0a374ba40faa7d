//! The local backend (docs/batch.md, "On this machine"): `workers` threads,
//! each with its own [`Renderer`] of `threads` threads, take the pending
//! frames in plan order; the frames of one input and variant share one
//! loaded scene, dropped when its last frame is done. A frame that fails
//! (its input does not load, its render returns an error or panics) is
//! recorded as failed and the run goes on.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use gloss::resolve::{Disk, Resolver, Sandbox};
use gloss::{Progress, Renderer, Result};

use crate::manifest::{Output, Record};
use crate::plan::Plan;
use crate::render::{self, Loaded};

/// How many frames at once, and threads per frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Workers {
    /// Frames rendered at once.
    pub workers: usize,
    /// Render threads per frame.
    pub threads: usize,
}

impl Workers {
    /// The job's choice, else one single-threaded worker per core: on the
    /// 512×512 teapot, two workers of one thread each beat one frame at a
    /// time with two threads (benches/README.md, "Batch rendering").
    pub fn choose(job_workers: Option<usize>, job_threads: Option<usize>) -> Workers {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let threads = job_threads.unwrap_or(1).max(1);
        let workers = job_workers.unwrap_or((cores / threads).max(1));
        Workers { workers, threads }
    }
}

/// What the runner tells as it goes.
pub enum Event<'a> {
    /// A frame is done (rendered or failed): its record.
    Frame(&'a Record),
}

/// What a run did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Summary {
    /// Frames in the plan.
    pub total: usize,
    /// Frames already done, not rendered again.
    pub skipped: usize,
    /// Frames rendered now.
    pub rendered: usize,
    /// Frames that failed now: (key, error).
    pub failed: Vec<(String, String)>,
    /// Frames left undone because the run was cancelled.
    pub cancelled: usize,
}

/// One input and variant's scene, shared by the workers on its frames.
struct Slot {
    scene: Mutex<Option<Arc<std::result::Result<Loaded, String>>>>,
    left: AtomicUsize,
}

/// Renders the frames `pending` of `plan` into `out` with `w`, reading
/// inputs from the disk; `on_event` hears of each frame; setting `cancel`
/// stops the run: no frame starts after it, and the frames in flight stop
/// at their next tile and are left undone (not recorded, so a re-run
/// renders them).
pub fn run(
    plan: &Plan,
    out: &Output,
    pending: &[usize],
    w: Workers,
    on_event: &(dyn Fn(Event) + Sync),
    cancel: &AtomicBool,
) -> Result<Summary> {
    let groups = plan.groups(pending);
    let mut slot_of = vec![usize::MAX; plan.frames.len()];
    let slots: Vec<Slot> = groups
        .iter()
        .enumerate()
        .map(|(g, (_, _, frames))| {
            frames.iter().for_each(|&f| slot_of[f] = g);
            Slot {
                scene: Mutex::new(None),
                left: AtomicUsize::new(frames.len()),
            }
        })
        .collect();
    let next = AtomicUsize::new(0);
    let summary = Mutex::new(Summary {
        total: plan.frames.len(),
        skipped: plan.frames.len() - pending.len(),
        ..Summary::default()
    });
    let first_error: Mutex<Option<gloss::Error>> = Mutex::new(None);
    let n = w.workers.max(1);
    // The frame each worker renders now, for `cancel` to reach it.
    let in_flight: Vec<Mutex<Option<Arc<Progress>>>> = (0..n).map(|_| Mutex::new(None)).collect();
    let running = AtomicUsize::new(n);
    std::thread::scope(|s| {
        s.spawn(|| stop_in_flight(cancel, &in_flight, &running));
        for k in 0..n {
            let (slots, slot_of, next, summary, first_error) =
                (&slots, &slot_of, &next, &summary, &first_error);
            let (in_flight, running) = (&in_flight[k], &running);
            s.spawn(move || {
                // Counted down however the worker ends, so the watcher ends too.
                let _done = Countdown(running);
                let worker = format!("local:{}:{k}", std::process::id());
                let renderer = match Renderer::new(w.threads) {
                    Ok(r) => r,
                    Err(e) => {
                        first_error
                            .lock()
                            .unwrap_or_else(|p| p.into_inner())
                            .get_or_insert(e);
                        return;
                    }
                };
                loop {
                    if cancel.load(Ordering::Relaxed) {
                        return;
                    }
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&f) = pending.get(i) else { return };
                    let slot = &slots[slot_of[f]];
                    let progress = Arc::new(Progress::default());
                    *in_flight.lock().unwrap_or_else(|p| p.into_inner()) = Some(progress.clone());
                    let done = frame(plan, out, f, slot, &renderer, &worker, &progress);
                    *in_flight.lock().unwrap_or_else(|p| p.into_inner()) = None;
                    if slot.left.fetch_sub(1, Ordering::AcqRel) == 1 {
                        *slot.scene.lock().unwrap_or_else(|p| p.into_inner()) = None;
                    }
                    let mut sum = summary.lock().unwrap_or_else(|p| p.into_inner());
                    match done {
                        // Cancelled in flight: not recorded, rendered again by a re-run.
                        Ok(None) => {}
                        Ok(Some(record)) => {
                            match &record.error {
                                None => sum.rendered += 1,
                                Some(e) => sum.failed.push((record.key.clone(), e.clone())),
                            }
                            drop(sum);
                            on_event(Event::Frame(&record));
                        }
                        Err(e) => {
                            // The output folder cannot be written: stop.
                            drop(sum);
                            first_error
                                .lock()
                                .unwrap_or_else(|p| p.into_inner())
                                .get_or_insert(e);
                            cancel.store(true, Ordering::Relaxed);
                        }
                    }
                }
            });
        }
    });
    if let Some(e) = first_error.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    let mut sum = summary.into_inner().unwrap_or_else(|p| p.into_inner());
    sum.cancelled = pending.len() - sum.rendered - sum.failed.len();
    Ok(sum)
}

/// Counts a worker out when it ends (or unwinds).
struct Countdown<'a>(&'a AtomicUsize);

impl Drop for Countdown<'_> {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::AcqRel);
    }
}

/// Until every worker has ended: once `cancel` is set, cancels the frame
/// each worker renders (it stops at its next tile).
fn stop_in_flight(
    cancel: &AtomicBool,
    in_flight: &[Mutex<Option<Arc<Progress>>>],
    running: &AtomicUsize,
) {
    while running.load(Ordering::Acquire) > 0 {
        if cancel.load(Ordering::Relaxed) {
            for p in in_flight {
                if let Some(p) = &*p.lock().unwrap_or_else(|p| p.into_inner()) {
                    p.cancel();
                }
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Loads (or takes the loaded) scene of frame `f`, renders, writes and
/// records it; a failure of the frame itself is recorded, and only a
/// failure to write the output folder is an `Err`. A frame cancelled by
/// `progress` is `None`: left undone, not recorded.
fn frame(
    plan: &Plan,
    out: &Output,
    f: usize,
    slot: &Slot,
    renderer: &Renderer,
    worker: &str,
    progress: &Progress,
) -> Result<Option<Record>> {
    let fr = &plan.frames[f];
    let loaded = {
        let mut cell = slot.scene.lock().unwrap_or_else(|p| p.into_inner());
        cell.get_or_insert_with(|| {
            let path: PathBuf = plan.inputs[fr.input].path.clone();
            let sandboxed = Sandbox::for_file(Disk, &path);
            let files: &dyn Resolver = if plan.job.sandbox { &sandboxed } else { &Disk };
            Arc::new(guard(|| render::load(&path, &fr.settings, files)))
        })
        .clone()
    };
    let loaded = match &*loaded {
        Ok(l) => l,
        Err(e) => return out.fail(fr, e, worker).map(Some),
    };
    let start = Instant::now();
    let limit = fr.time_limit_ms.map(Duration::from_millis);
    let (result, ran_out) = render::within(limit, progress, || {
        guard(|| render::render_frame(renderer, &loaded.scene, fr, progress))
    });
    match result {
        Err(_) if ran_out => {
            let why = render::ran_out(fr.time_limit_ms.unwrap_or(0));
            out.fail(fr, &why, worker).map(Some)
        }
        Err(_) if progress.is_cancelled() => Ok(None),
        Ok(r) => {
            let ms = start.elapsed().as_secs_f64() * 1e3;
            out.write(fr, &r, &loaded.files, ms, worker, loaded.warnings.clone())
                .map(Some)
        }
        Err(e) => out.fail(fr, &e, worker).map(Some),
    }
}

/// `work`'s result, its error or panic told in words.
pub fn guard<T>(work: impl FnOnce() -> Result<T>) -> std::result::Result<T, String> {
    match catch_unwind(AssertUnwindSafe(work)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(e.to_string()),
        Err(p) => {
            let why = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown".into());
            Err(format!("internal error (a panic, please report it): {why}"))
        }
    }
}
