//! The pieces a remote backend (the Python package's Ray driver,
//! docs/batch.md "On a Ray cluster") puts together: the driver
//! [`gather`]s the files an input and variant read, once, and ships them;
//! a worker renders frames from those files alone ([`render_group`], no
//! file system); the driver [`commit`]s each result through the same
//! [`Output`] as the local backend, so the files and records are the same.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use gloss::resolve::{Disk, Memory, Resolver, Sandbox};
use gloss::{Renderer, Result};
use serde::{Deserialize, Serialize};

use crate::local::guard;
use crate::manifest::{Output, Record};
use crate::plan::{Frame, Plan};
use crate::render::{self, CameraRecord, InputFile, OutputBytes, Recorder, Rendered};

/// The files the input of `plan`'s frame `f` reads for its variant, by the
/// path they are read at. Its images are read whole but decoded only to
/// their headers: the driver ships them, the workers decode them.
pub fn gather(plan: &Plan, f: usize) -> Result<Vec<(PathBuf, Arc<[u8]>)>> {
    let frame = &plan.frames[f];
    let path = &plan.inputs[frame.input].path;
    let sandboxed = Sandbox::for_file(Disk, path);
    let files: &dyn Resolver = if plan.job.sandbox { &sandboxed } else { &Disk };
    let recorder = Recorder::new(files);
    render::load_with(path, &frame.settings, &recorder, true)?;
    Ok(recorder.files())
}

/// A frame rendered by a worker, without its files' bytes (which travel
/// beside it, in the order of `outputs`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Done {
    /// The frame's index in the plan.
    pub index: usize,
    /// Who rendered it.
    pub worker: String,
    /// Milliseconds to render and encode it.
    pub ms: f64,
    /// Its camera (`None` when it failed).
    pub camera: Option<CameraRecord>,
    /// Its warnings.
    pub warnings: Vec<String>,
    /// The files its input read.
    pub inputs: Vec<InputFile>,
    /// (pass, path) of each file, in the order of the bytes.
    pub outputs: Vec<(String, PathBuf)>,
    /// Why it failed.
    pub error: Option<String>,
}

/// Renders `frames` (all of one input and variant, the input at `input`)
/// from `files` alone with a renderer of `threads` threads. A frame that
/// fails comes back with its error; it is never an `Err` of the call.
pub fn render_group(
    input: &Path,
    frames: &[Frame],
    files: &Memory,
    threads: usize,
    worker: &str,
) -> Vec<(Done, Vec<Vec<u8>>)> {
    let failed = |f: &Frame, e: String| {
        let done = Done {
            index: f.index,
            worker: worker.to_string(),
            ms: 0.0,
            camera: None,
            warnings: Vec::new(),
            inputs: Vec::new(),
            outputs: Vec::new(),
            error: Some(e),
        };
        (done, Vec::new())
    };
    let Some(first) = frames.first() else {
        return Vec::new();
    };
    let renderer = match Renderer::new(threads.max(1)) {
        Ok(r) => r,
        Err(e) => return frames.iter().map(|f| failed(f, e.to_string())).collect(),
    };
    let loaded = match guard(|| render::load(input, &first.settings, files)) {
        Ok(l) => l,
        Err(e) => return frames.iter().map(|f| failed(f, e.clone())).collect(),
    };
    frames
        .iter()
        .map(|f| {
            let start = Instant::now();
            let progress = gloss::Progress::default();
            let limit = f.time_limit_ms.map(std::time::Duration::from_millis);
            let (result, ran_out) = render::within(limit, &progress, || {
                guard(|| render::render_frame(&renderer, &loaded.scene, f, &progress))
            });
            match result {
                Err(_) if ran_out => failed(f, render::ran_out(f.time_limit_ms.unwrap_or(0))),
                Err(e) => failed(f, e),
                Ok(r) => {
                    let ms = start.elapsed().as_secs_f64() * 1e3;
                    let mut warnings = loaded.warnings.clone();
                    warnings.extend(r.warnings);
                    let done = Done {
                        index: f.index,
                        worker: worker.to_string(),
                        ms,
                        camera: Some(r.camera),
                        warnings,
                        inputs: loaded.files.clone(),
                        outputs: r
                            .outputs
                            .iter()
                            .map(|o| (o.pass.clone(), o.path.clone()))
                            .collect(),
                        error: None,
                    };
                    (done, r.outputs.into_iter().map(|o| o.bytes).collect())
                }
            }
        })
        .collect()
}

/// Writes a worker's result for `plan`'s frame into `out` (its files, then
/// its record), or records its failure. A result whose files are not the
/// frame's is refused.
pub fn commit(plan: &Plan, out: &Output, done: Done, bytes: Vec<Vec<u8>>) -> Result<Record> {
    let frame = plan
        .frames
        .get(done.index)
        .ok_or_else(|| gloss::Error::Invalid {
            what: "batch result",
            message: format!("frame {} is not in the plan", done.index),
        })?;
    if let Some(e) = &done.error {
        return out.fail(frame, e, &done.worker);
    }
    if done.outputs != frame.outputs || bytes.len() != frame.outputs.len() {
        return Err(gloss::Error::Invalid {
            what: "batch result",
            message: format!(
                "the result of {} does not name the frame's files",
                frame.key
            ),
        });
    }
    let rendered = Rendered {
        outputs: done
            .outputs
            .iter()
            .zip(bytes)
            .map(|((pass, path), bytes)| OutputBytes {
                pass: pass.clone(),
                path: path.clone(),
                bytes,
            })
            .collect(),
        camera: done.camera.clone().ok_or_else(|| gloss::Error::Invalid {
            what: "batch result",
            message: format!("the result of {} has no camera", frame.key),
        })?,
        warnings: Vec::new(),
    };
    out.write(
        frame,
        &rendered,
        &done.inputs,
        done.ms,
        &done.worker,
        done.warnings,
    )
}
