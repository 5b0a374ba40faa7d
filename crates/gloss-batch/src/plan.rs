//! A job expanded into frames (docs/batch.md, "Frames"): the inputs found
//! (globs matched, sorted), times the sweep's variants (the product of the
//! `vary` lists, the last key fastest), times the views; each frame with its
//! key, the settings that decide its pixels (and their hash), and its
//! output files. Nothing is loaded or rendered here.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use gloss::{Error, Result};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::job::{Job, MAX_FRAMES};
use crate::pattern::Fill;
use crate::views::View;

/// The file extensions an input may have: scene files, then models.
pub const INPUT_EXTENSIONS: &[&str] = &["toml", "json", "obj", "gltf", "glb"];

/// One input file of a job.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Input {
    /// The path the files are read at (the job's folder joined).
    pub path: PathBuf,
    /// The path from the job's folder, as the manifest and `{path}` show it.
    pub name: PathBuf,
}

/// Everything that decides a frame's pixels: hashed into the manifest, so
/// that a re-run redoes a frame whose settings changed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// The input's path from the job's folder.
    pub input: PathBuf,
    /// The scene keys set (key, TOML value), in order.
    pub edits: Vec<(String, String)>,
    /// The view.
    pub view: View,
    /// The frame's size, `None`: the scene's.
    pub size: Option<(u32, u32)>,
    /// Samples per pixel, `None`: the scene's (else 4).
    pub samples: Option<u32>,
    /// The passes beside the picture.
    pub passes: Vec<String>,
    /// Framed views' field of view, degrees.
    pub fov: f32,
    /// Framed views' reach.
    pub fit: f32,
    /// The output format's extension.
    pub format: String,
    /// The renderer's version.
    pub gloss: String,
}

/// One frame: an input, a variant and a view.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Its place in the plan, from 0.
    pub index: usize,
    /// `input|variant|view`: what the manifest knows it by.
    pub key: String,
    /// The input's index in [`Plan::inputs`].
    pub input: usize,
    /// The variant's index, from 0.
    pub variant: usize,
    /// The view's index, from 0.
    pub view: usize,
    /// What decides its pixels.
    pub settings: Settings,
    /// The settings' SHA-256, hex.
    pub settings_hash: String,
    /// (pass, path from the output folder): `color` first, then the passes.
    pub outputs: Vec<(String, PathBuf)>,
    /// The job's `frame_time_limit`, in milliseconds: how long the frame's
    /// render may take. Not among the settings: it changes no pixel.
    #[serde(default)]
    pub time_limit_ms: Option<u64>,
}

/// A job's frames.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The job.
    pub job: Job,
    /// Its inputs, in order.
    pub inputs: Vec<Input>,
    /// Its frames: input by input, variant by variant, view by view.
    pub frames: Vec<Frame>,
}

impl Plan {
    /// Finds `job`'s inputs on the disk and lists its frames. An input that
    /// matches nothing, two frames writing one file, or more than
    /// [`MAX_FRAMES`] frames is an error naming the job file's key.
    pub fn new(job: Job) -> Result<Plan> {
        let inputs = find_inputs(&job)?;
        // Counted before anything is made of them.
        let n_variants = job
            .vary
            .iter()
            .try_fold(1usize, |n, (_, values)| n.checked_mul(values.len()));
        let total = n_variants
            .and_then(|v| v.checked_mul(inputs.len()))
            .and_then(|n| n.checked_mul(job.views.len()))
            .filter(|n| *n <= MAX_FRAMES)
            .ok_or_else(|| {
                let variants = n_variants.map_or("too many".into(), |v| v.to_string());
                Error::Limit(format!(
                    "{}: {} inputs x {variants} variants x {} views is over {MAX_FRAMES} frames",
                    job.file.display(),
                    inputs.len(),
                    job.views.len()
                ))
            })?;
        let views = job.views.views();
        let variants = variants(&job.vary);
        if !job.pattern.has_pass() && !job.passes.is_empty() {
            return Err(Error::Invalid {
                what: "job",
                message: format!(
                    "{}: output: '{}' has no {{pass}}, so the passes would overwrite the picture",
                    job.file.display(),
                    job.pattern.as_str()
                ),
            });
        }
        let pass_names: Vec<String> = std::iter::once("color".to_string())
            .chain(job.passes.iter().map(|p| p.name().to_string()))
            .collect();
        let mut frames = Vec::with_capacity(total);
        let mut written: BTreeMap<PathBuf, usize> = BTreeMap::new();
        for (i, input) in inputs.iter().enumerate() {
            for (s, edits) in variants.iter().enumerate() {
                for (v, view) in views.iter().enumerate() {
                    let index = frames.len();
                    let settings = Settings {
                        input: input.name.clone(),
                        edits: edits.clone(),
                        view: *view,
                        size: job.size,
                        samples: job.samples,
                        passes: pass_names[1..].to_vec(),
                        fov: job.fov,
                        fit: job.fit,
                        format: extension(job.pattern.format).into(),
                        gloss: env!("CARGO_PKG_VERSION").to_string(),
                    };
                    let key = format!("{}|{s}|{v}", input.name.display());
                    let mut outputs = Vec::with_capacity(pass_names.len());
                    for pass in &pass_names {
                        let fill = Fill {
                            input: &input.name,
                            view: v,
                            variant: s,
                            pass,
                        };
                        let path = job.pattern.fill(&fill).map_err(|m| Error::Invalid {
                            what: "job",
                            message: format!("{}: output: {m}", job.file.display()),
                        })?;
                        if let Some(&other) = written.get(&path) {
                            let f: &Frame = &frames[other];
                            return Err(Error::Invalid {
                                what: "job",
                                message: format!(
                                    "{}: output: '{}' names the same file '{}' for frames {} and {key}: add {{view}}, {{variant}}, {{pass}} or {{path}} to it",
                                    job.file.display(),
                                    job.pattern.as_str(),
                                    path.display(),
                                    f.key
                                ),
                            });
                        }
                        written.insert(path.clone(), index);
                        outputs.push((pass.clone(), path));
                    }
                    let settings_hash = hash_settings(&settings);
                    frames.push(Frame {
                        index,
                        key,
                        input: i,
                        variant: s,
                        view: v,
                        settings,
                        settings_hash,
                        outputs,
                        time_limit_ms: job.frame_time_limit.map(|d| d.as_millis() as u64),
                    });
                }
            }
        }
        Ok(Plan {
            job,
            inputs,
            frames,
        })
    }

    /// The frames in groups that share one loaded scene (an input and a
    /// variant): (input, variant, frame indices).
    pub fn groups(&self, frames: &[usize]) -> Vec<(usize, usize, Vec<usize>)> {
        let mut groups: Vec<(usize, usize, Vec<usize>)> = Vec::new();
        for &f in frames {
            let fr = &self.frames[f];
            match groups.last_mut() {
                Some(g) if g.0 == fr.input && g.1 == fr.variant => g.2.push(f),
                _ => groups.push((fr.input, fr.variant, vec![f])),
            }
        }
        groups
    }
}

/// The file extension of an output format.
fn extension(f: gloss::output::Format) -> &'static str {
    match f {
        gloss::output::Format::Png => "png",
        gloss::output::Format::Exr => "exr",
        _ => "hdr",
    }
}

/// SHA-256 of `settings` as JSON (keys in their declared order), hex.
fn hash_settings(settings: &Settings) -> String {
    let json = serde_json::to_string(settings).expect("settings are plain data");
    hex(&Sha256::digest(json.as_bytes()))
}

/// Lower-case hex of `bytes`.
pub(crate) fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The sweep's variants: every combination of the `vary` values, the last
/// key changing fastest; one variant without edits when nothing varies.
fn variants(vary: &[(String, Vec<String>)]) -> Vec<Vec<(String, String)>> {
    let mut out: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for (key, values) in vary {
        out = out
            .iter()
            .flat_map(|prefix| {
                values.iter().map(move |v| {
                    let mut e = prefix.clone();
                    e.push((key.clone(), v.clone()));
                    e
                })
            })
            .collect();
    }
    out
}

/// Whether a path spec is a glob.
fn is_glob(spec: &str) -> bool {
    spec.contains(['*', '?', '['])
}

fn has_input_extension(p: &Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| INPUT_EXTENSIONS.iter().any(|k| e.eq_ignore_ascii_case(k)))
}

/// The job's inputs: each spec a path or a glob (relative to the job's
/// folder); a glob takes the regular files with an input's extension it
/// matches, sorted. An input listed twice is taken once.
fn find_inputs(job: &Job) -> Result<Vec<Input>> {
    let mut found: Vec<Input> = Vec::new();
    for spec in &job.inputs {
        let text = spec.get_ref();
        let bad = |m: String| job.error_at(spec.span(), format!("inputs: '{text}': {m}"));
        if job.sandbox {
            let p = Path::new(text);
            if p.is_absolute()
                || p.components()
                    .any(|c| matches!(c, std::path::Component::ParentDir))
            {
                return Err(bad(
                    "the sandbox takes inputs from inside the job's folder only (no absolute path, no ..)".into(),
                ));
            }
        }
        let joined = job.dir.join(text);
        let mut paths = Vec::new();
        if is_glob(text) {
            let pattern = joined.to_string_lossy().into_owned();
            let matches = glob::glob(&pattern).map_err(|e| bad(format!("not a glob: {e}")))?;
            for m in matches {
                let p = m.map_err(|e| bad(e.to_string()))?;
                if p.is_file() && has_input_extension(&p) {
                    paths.push(p);
                }
            }
            paths.sort();
            if paths.is_empty() {
                return Err(bad(format!(
                    "matches no scene or model file ({})",
                    INPUT_EXTENSIONS.join(", ")
                )));
            }
        } else {
            if !joined.is_file() {
                return Err(bad(format!("no such file ({})", joined.display())));
            }
            if !has_input_extension(&joined) {
                return Err(bad(format!(
                    "not a scene or model file ({})",
                    INPUT_EXTENSIONS.join(", ")
                )));
            }
            paths.push(joined);
        }
        for path in paths {
            if job.sandbox {
                let inside = match (path.canonicalize(), job.dir.canonicalize()) {
                    (Ok(p), Ok(root)) => p.starts_with(root),
                    _ => false,
                };
                if !inside {
                    return Err(bad(format!(
                        "{} leads out of the job's folder (a symbolic link?), which the sandbox refuses",
                        path.display()
                    )));
                }
            }
            let name = path
                .strip_prefix(&job.dir)
                .map(Path::to_path_buf)
                .unwrap_or_else(|_| path.clone());
            let input = Input { path, name };
            if !found.contains(&input) {
                found.push(input);
            }
        }
    }
    Ok(found)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variants_are_the_product_last_key_fastest() {
        let v = variants(&[
            ("a".into(), vec!["1".into(), "2".into()]),
            ("b".into(), vec!["x".into(), "y".into(), "z".into()]),
        ]);
        let shown: Vec<String> = v
            .iter()
            .map(|e| {
                e.iter()
                    .map(|(_, v)| v.as_str())
                    .collect::<Vec<_>>()
                    .join("")
            })
            .collect();
        assert_eq!(shown, ["1x", "1y", "1z", "2x", "2y", "2z"]);
        assert_eq!(variants(&[]), vec![Vec::<(String, String)>::new()]);
    }
}
