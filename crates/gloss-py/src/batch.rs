//! Batch rendering (`gloss.batch`, docs/batch.md): the local backend run
//! with the GIL released (progress and Ctrl-C seen every 50 ms), and the
//! pieces the Ray driver in `python/gloss/batch.py` is made of — a plan
//! with its pending frames, the files of an input gathered once, frames
//! rendered from those files on a worker, results committed by the driver.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

use gloss::resolve::Memory;
use gloss_batch::local::{self, Event, Workers};
use gloss_batch::manifest::{self, Output};
use gloss_batch::remote::{self, Done};
use gloss_batch::{Frame, Job, Plan};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::errors::{guard, internal, panic_message, to_py};

/// The plan of the job file `job`, in the sandbox or not.
fn plan_of(job: &Path, sandbox: bool) -> gloss::Result<Plan> {
    let mut job = Job::load(job)?;
    job.sandbox = sandbox;
    Plan::new(job)
}

fn invalid(message: String) -> PyErr {
    to_py(gloss::Error::Invalid {
        what: "batch",
        message,
    })
}

/// Renders the pending frames of the job file `job` into the folder `out`
/// on this machine: `{"total", "skipped", "rendered", "failed": [(key,
/// error)], "cancelled", "workers", "threads"}`. `progress(done, todo)` is
/// called as frames finish.
#[pyfunction]
#[pyo3(signature = (job, out, workers=None, threads=None, progress=None, sandbox=false))]
pub fn batch_run_local(
    py: Python<'_>,
    job: PathBuf,
    out: PathBuf,
    workers: Option<usize>,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
    sandbox: bool,
) -> PyResult<Py<PyDict>> {
    let plan = py.detach(|| guard(|| plan_of(&job, sandbox)))?;
    let w = Workers::choose(workers.or(plan.job.workers), threads.or(plan.job.threads));
    let (pending, output) = py.detach(|| {
        guard(|| {
            let (records, _) = manifest::read_manifest(&out)?;
            let pending = manifest::pending(&plan, &out, &records);
            Ok((pending, Output::open(&out)?))
        })
    })?;
    let done = AtomicU64::new(0);
    let cancel = AtomicBool::new(false);
    let todo = pending.len() as u64;
    let on_event = |e: Event| {
        let Event::Frame(_) = e;
        done.fetch_add(1, Ordering::Relaxed);
    };
    let report = |py: Python<'_>| -> PyResult<()> {
        if let Some(cb) = &progress {
            cb.call1(py, (done.load(Ordering::Relaxed), todo))?;
        }
        Ok(())
    };
    let outcome = py.detach(|| {
        std::thread::scope(|s| {
            let runner = s.spawn(|| local::run(&plan, &output, &pending, w, &on_event, &cancel));
            let mut interrupted = None;
            while !runner.is_finished() {
                std::thread::sleep(Duration::from_millis(50));
                if interrupted.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals().and_then(|_| report(py)))
                    {
                        cancel.store(true, Ordering::Relaxed);
                        interrupted = Some(e);
                    }
                }
            }
            (runner.join(), interrupted)
        })
    });
    let summary = match outcome {
        (_, Some(e)) => return Err(e),
        (Ok(Ok(s)), None) => s,
        (Ok(Err(e)), None) => return Err(to_py(e)),
        (Err(panic), None) => return Err(internal(&panic_message(&panic))),
    };
    report(py)?;
    let d = PyDict::new(py);
    d.set_item("total", summary.total)?;
    d.set_item("skipped", summary.skipped)?;
    d.set_item("rendered", summary.rendered)?;
    d.set_item("failed", summary.failed)?;
    d.set_item("cancelled", summary.cancelled)?;
    d.set_item("workers", w.workers)?;
    d.set_item("threads", w.threads)?;
    Ok(d.unbind())
}

/// A job's plan with its output folder open: what the Ray driver works from.
#[pyclass(name = "BatchPlan", module = "gloss._gloss", frozen)]
pub struct PyBatchPlan {
    plan: Plan,
    out: Output,
    pending: Vec<usize>,
}

#[pymethods]
impl PyBatchPlan {
    #[new]
    #[pyo3(signature = (job, out, sandbox=false))]
    fn new(py: Python<'_>, job: PathBuf, out: PathBuf, sandbox: bool) -> PyResult<PyBatchPlan> {
        py.detach(|| {
            guard(|| {
                let plan = plan_of(&job, sandbox)?;
                let (records, _) = manifest::read_manifest(&out)?;
                let pending = manifest::pending(&plan, &out, &records);
                let out = Output::open(&out)?;
                Ok(PyBatchPlan { plan, out, pending })
            })
        })
    }

    /// Frames in the plan.
    #[getter]
    fn total(&self) -> usize {
        self.plan.frames.len()
    }

    /// The job's render threads per frame, if it gives them.
    #[getter]
    fn threads(&self) -> Option<usize> {
        self.plan.job.threads
    }

    /// The frames still to render, as (input, variant, [frame indices])
    /// groups that share one loaded scene.
    fn pending_groups(&self) -> Vec<(usize, usize, Vec<usize>)> {
        self.plan.groups(&self.pending)
    }

    /// The path input `i` is read at.
    fn input_path(&self, i: usize) -> PyResult<PathBuf> {
        self.plan
            .inputs
            .get(i)
            .map(|inp| inp.path.clone())
            .ok_or_else(|| invalid(format!("no input {i}")))
    }

    /// Frame `f` as JSON (what a worker renders from).
    fn frame_json(&self, f: usize) -> PyResult<String> {
        let frame = self.frame(f)?;
        serde_json::to_string(frame).map_err(|e| internal(&e.to_string()))
    }

    /// The files the input of frame `f` reads for its variant: {path: bytes}.
    fn gather<'py>(&self, py: Python<'py>, f: usize) -> PyResult<Bound<'py, PyDict>> {
        self.frame(f)?;
        let files = py.detach(|| guard(|| remote::gather(&self.plan, f)))?;
        let d = PyDict::new(py);
        for (path, bytes) in files {
            d.set_item(path, PyBytes::new(py, &bytes))?;
        }
        Ok(d)
    }

    /// Records that frame `f` failed with `error`.
    fn fail(&self, py: Python<'_>, f: usize, error: &str, worker: &str) -> PyResult<()> {
        let frame = self.frame(f)?;
        py.detach(|| guard(|| self.out.fail(frame, error, worker).map(drop)))
    }

    /// Writes a worker's result (`done_json`, the files' bytes) into the
    /// output folder and appends its record; returns the record's key and
    /// error (None when it was rendered).
    fn commit(
        &self,
        py: Python<'_>,
        done_json: &str,
        files: Vec<Vec<u8>>,
    ) -> PyResult<(String, Option<String>)> {
        let done: Done = serde_json::from_str(done_json)
            .map_err(|e| invalid(format!("not a batch result: {e}")))?;
        let record = py.detach(|| guard(|| remote::commit(&self.plan, &self.out, done, files)))?;
        Ok((record.key, record.error))
    }
}

impl PyBatchPlan {
    fn frame(&self, f: usize) -> PyResult<&Frame> {
        self.plan.frames.get(f).ok_or_else(|| {
            invalid(format!(
                "no frame {f} (the plan has {})",
                self.plan.frames.len()
            ))
        })
    }
}

/// Renders frames (JSON from `BatchPlan.frame_json`, all of one input and
/// variant, the input at `input`) from `files` ({path: bytes}) alone:
/// a list of (result JSON, [file bytes]) for `BatchPlan.commit`.
#[pyfunction]
#[pyo3(signature = (input, frames, files, threads=1, worker="ray"))]
pub fn batch_render<'py>(
    py: Python<'py>,
    input: PathBuf,
    frames: Vec<String>,
    files: BTreeMap<PathBuf, Vec<u8>>,
    threads: usize,
    worker: &str,
) -> PyResult<Vec<(String, Vec<Bound<'py, PyBytes>>)>> {
    let frames: Vec<Frame> = frames
        .iter()
        .map(|j| serde_json::from_str(j).map_err(|e| invalid(format!("not a frame: {e}"))))
        .collect::<PyResult<_>>()?;
    let mut memory = Memory::new();
    for (path, bytes) in files {
        memory.insert(&path, bytes);
    }
    let results =
        py.detach(|| remote::render_group(Path::new(&input), &frames, &memory, threads, worker));
    results
        .into_iter()
        .map(|(done, bytes)| {
            let json = serde_json::to_string(&done).map_err(|e| internal(&e.to_string()))?;
            Ok((json, bytes.iter().map(|b| PyBytes::new(py, b)).collect()))
        })
        .collect()
}
