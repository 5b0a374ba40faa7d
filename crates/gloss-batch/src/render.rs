//! One frame of a plan: its input loaded (once per input and variant, the
//! files it reads recorded and hashed), its camera placed, its picture and
//! passes rendered and encoded to the bytes of their files. The same steps,
//! with the same library calls, as `gloss render` takes (docs/batch.md,
//! "Same bytes"), so a batch frame is that command's picture.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use gloss::output::{self, Format};
use gloss::resolve::{ReadSeek, Resolver};
use gloss::scene_file::{self, edit::Edit, ModelOptions};
use gloss::{Encoding, Error, PassKind, Progress, Renderer, Result, Scene};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::plan::{hex, Frame, Settings};
use crate::views;

/// The frame size of a model alone when the job gives none (as `gloss render`'s).
pub const MODEL_SIZE: (u32, u32) = (800, 600);

/// A [`Resolver`] that keeps every file read through it: what an input
/// needs, hashed for the manifest and shipped to remote workers once.
pub struct Recorder<'a> {
    inner: &'a dyn Resolver,
    seen: Mutex<BTreeMap<PathBuf, Arc<[u8]>>>,
}

impl<'a> Recorder<'a> {
    /// Reads through `inner`.
    pub fn new(inner: &'a dyn Resolver) -> Recorder<'a> {
        Recorder {
            inner,
            seen: Mutex::new(BTreeMap::new()),
        }
    }

    /// The files read, by path, in path order.
    pub fn files(&self) -> Vec<(PathBuf, Arc<[u8]>)> {
        let seen = self.seen.lock().unwrap_or_else(|e| e.into_inner());
        seen.iter().map(|(p, b)| (p.clone(), b.clone())).collect()
    }

    fn keep(&self, path: &Path, bytes: &[u8]) {
        let mut seen = self.seen.lock().unwrap_or_else(|e| e.into_inner());
        seen.insert(path.to_path_buf(), bytes.into());
    }
}

impl Resolver for Recorder<'_> {
    fn read(&self, path: &Path, max_bytes: u64) -> Result<Vec<u8>> {
        let bytes = self.inner.read(path, max_bytes)?;
        self.keep(path, &bytes);
        Ok(bytes)
    }

    /// The whole file, so that a remote worker has it all (the bound is
    /// the same as for [`Resolver::read`]).
    fn open(&self, path: &Path, max_bytes: u64) -> Result<Box<dyn ReadSeek + '_>> {
        Ok(Box::new(std::io::Cursor::new(self.read(path, max_bytes)?)))
    }

    fn is_file(&self, path: &Path) -> bool {
        self.inner.is_file(path)
    }

    fn is_dir(&self, path: &Path) -> bool {
        self.inner.is_dir(path)
    }

    fn list(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        self.inner.list(dir)
    }

    fn identity(&self, path: &Path) -> PathBuf {
        self.inner.identity(path)
    }

    /// Passed on, so that a sandbox's refusal stays an error.
    fn check(&self, path: &Path) -> Result<()> {
        self.inner.check(path)
    }

    fn size(&self, path: &Path) -> Option<u64> {
        self.inner.size(path)
    }
}

/// A file an input read, by its SHA-256.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct InputFile {
    /// The path it was read at.
    pub path: PathBuf,
    /// Its SHA-256, hex.
    pub sha256: String,
}

/// SHA-256 of `bytes`, hex.
pub fn sha256(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

/// An input loaded for one variant: the scene every view of it starts from.
pub struct Loaded {
    /// The scene at the job's size and samples, its own camera.
    pub scene: Scene,
    /// The loader's warnings.
    pub warnings: Vec<String>,
    /// The files it read, hashed.
    pub files: Vec<InputFile>,
}

/// Loads the input at `path` as `settings` asks (its scene keys set, the
/// job's size and samples), reading through `files`.
pub fn load(path: &Path, settings: &Settings, files: &dyn Resolver) -> Result<Loaded> {
    load_with(path, settings, files, false)
}

/// [`load`], with images read only to their headers when `headers_only`
/// (`Limits::headers_only`: the files an input reads, without decoding
/// them, for a driver that only ships them).
pub fn load_with(
    path: &Path,
    settings: &Settings,
    files: &dyn Resolver,
    headers_only: bool,
) -> Result<Loaded> {
    let recorder = Recorder::new(files);
    let mut loaded = load_scene(path, settings, &recorder, headers_only)?;
    let s = &mut loaded.scene.settings;
    if let Some((w, h)) = settings.size {
        (s.width, s.height) = (w, h);
    }
    if let Some(n) = settings.samples {
        s.samples = n;
    }
    if s.samples == 0 {
        // Neither the scene nor the job chose: anti-aliased, as `gloss render`.
        s.samples = gloss::RenderSettings::DEFAULT_PICTURE_SAMPLES;
    }
    let mut warnings = loaded.warnings;
    warnings.extend(loaded.scene.empty_mesh_warnings());
    let files = recorder
        .files()
        .into_iter()
        .map(|(path, bytes)| InputFile {
            path,
            sha256: sha256(&bytes),
        })
        .collect();
    Ok(Loaded {
        scene: loaded.scene,
        warnings,
        files,
    })
}

fn load_scene(
    path: &Path,
    settings: &Settings,
    files: &dyn Resolver,
    headers_only: bool,
) -> Result<scene_file::LoadedScene> {
    let edits = settings
        .edits
        .iter()
        .map(|(k, v)| {
            Edit::new(k, v)
                .map(|e| e.from_origin("vary"))
                .map_err(|m| Error::Invalid {
                    what: "vary",
                    message: m,
                })
        })
        .collect::<Result<Vec<Edit>>>()?;
    if scene_file::is_model_file(path) {
        let (width, height) = settings.size.unwrap_or(MODEL_SIZE);
        if edits.is_empty() {
            let options = ModelOptions {
                width,
                height,
                limits: gloss::Limits {
                    headers_only,
                    ..Default::default()
                },
                normals: None,
                memory_limit: None,
            };
            return scene_file::load_model_with(files, path, &options);
        }
        // The model's own scene file, written out (the same bytes as the
        // model alone), so that its keys can be set.
        let text = scene_file::model_scene_toml(files, path, width, height, Default::default())?;
        let name = path.with_extension("model.toml");
        let virtual_file = Path::new(name.file_name().unwrap_or_default());
        let build = Build {
            path: virtual_file,
            files,
            headers_only,
        };
        return build.edited(&text, scene_file::Format::Toml, &edits);
    }
    let text = scene_file::read_text(files, path)?;
    let format = scene_file::Format::from_path(path);
    let build = Build {
        path,
        files,
        headers_only,
    };
    build.edited(&text, format, &edits)
}

/// How a scene file's text is built.
struct Build<'a> {
    path: &'a Path,
    files: &'a dyn Resolver,
    headers_only: bool,
}

impl Build<'_> {
    /// The scene of `text` with `edits` applied.
    fn edited(
        &self,
        text: &str,
        format: scene_file::Format,
        edits: &[Edit],
    ) -> Result<scene_file::LoadedScene> {
        let build = |t: &str, f| {
            let mut desc = scene_file::parse(t, f, self.path)?;
            desc.texture_limits.headers_only |= self.headers_only;
            desc.build_in(self.files)
        };
        if edits.is_empty() {
            return build(text, format);
        }
        scene_file::edit::load(text, format, self.path, edits, build)
    }
}

/// The camera a frame was seen through.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraRecord {
    /// The eye, world space.
    pub eye: [f32; 3],
    /// The point looked at.
    pub target: [f32; 3],
    /// The up direction.
    pub up: [f32; 3],
    /// The vertical field of view, degrees (`None`: orthographic).
    pub fov: Option<f32>,
}

impl CameraRecord {
    /// The record of `c`.
    pub fn of(c: &gloss::Camera) -> CameraRecord {
        CameraRecord {
            eye: c.eye.into(),
            target: c.target.into(),
            up: c.up.into(),
            fov: crate::views::fov_of(c),
        }
    }
}

/// One output file's bytes.
#[derive(Clone, Debug)]
pub struct OutputBytes {
    /// `color` or the pass's name.
    pub pass: String,
    /// Its path from the output folder.
    pub path: PathBuf,
    /// The file's bytes.
    pub bytes: Vec<u8>,
}

/// A rendered frame.
#[derive(Clone, Debug)]
pub struct Rendered {
    /// Its files.
    pub outputs: Vec<OutputBytes>,
    /// The camera it was seen through.
    pub camera: CameraRecord,
    /// Warnings: a blank picture, objects culled away.
    pub warnings: Vec<String>,
}

/// Runs `work` and, once `limit` has passed before it ends, cancels
/// `progress` (which `work` renders with): its result, and whether the
/// limit ran out. With no limit, `work` runs as it is.
pub fn within<T>(
    limit: Option<Duration>,
    progress: &Progress,
    work: impl FnOnce() -> T,
) -> (T, bool) {
    let Some(limit) = limit else {
        return (work(), false);
    };
    let (done, wait) = mpsc::channel::<()>();
    std::thread::scope(|s| {
        let watch = s.spawn(move || {
            let ran_out = matches!(wait.recv_timeout(limit), Err(RecvTimeoutError::Timeout));
            if ran_out {
                progress.cancel();
            }
            ran_out
        });
        let result = work();
        // The watcher waits on this (or has already given up waiting).
        let _ = done.send(());
        (result, watch.join().unwrap_or(false))
    })
}

/// The error of a frame past its `frame_time_limit`.
pub fn ran_out(limit_ms: u64) -> String {
    format!(
        "the frame's time limit of {} s (frame_time_limit) ran out while it rendered",
        limit_ms as f64 / 1e3
    )
}

/// Renders `frame` of `base` (its input loaded for the frame's variant)
/// with `renderer`; [`Progress::cancel`] on `progress` stops it at its next
/// tile, or before its passes, with [`Error::Cancelled`].
pub fn render_frame(
    renderer: &Renderer,
    base: &Scene,
    frame: &Frame,
    progress: &Progress,
) -> Result<Rendered> {
    let s = &frame.settings;
    let mut scene = base.clone();
    views::place(&mut scene, &s.view, s.fov, s.fit);
    let mut warnings = scene.culled_object_warnings();
    let format = Format::from_path(Path::new(&format!("x.{}", s.format)))?;
    let mut outputs = Vec::with_capacity(frame.outputs.len());
    let (_, color_path) = &frame.outputs[0];
    let picture = match format {
        Format::Png => {
            let mut picture = gloss::Rgba8Image::default();
            renderer.render_rgba8_into(&scene, scene.settings.display(), &mut picture, progress)?;
            warnings.extend(scene.blank_picture_warning(&picture));
            output::encode_rgba8(picture.width(), picture.height(), &picture.rgba)?
        }
        _ => {
            let f = renderer.render_with_progress(&scene, progress)?;
            warnings.extend(scene.blank_frame_warning(&f));
            output::encode(&f, format, scene.settings.display())?
        }
    };
    outputs.push(OutputBytes {
        pass: "color".into(),
        path: color_path.clone(),
        bytes: picture,
    });
    // A frame from a remote driver may name a pass this build lacks: an
    // error, never a pass silently dropped (the files would shift by one).
    let kinds = s
        .passes
        .iter()
        .map(|p| {
            PassKind::from_name(p).ok_or_else(|| Error::Invalid {
                what: "pass",
                message: format!("{}: unknown pass '{p}'", frame.key),
            })
        })
        .collect::<Result<Vec<PassKind>>>()?;
    if !kinds.is_empty() {
        if progress.is_cancelled() {
            return Err(Error::Cancelled);
        }
        let images = renderer.passes(&scene, &kinds)?;
        for (image, (pass, path)) in images.iter().zip(&frame.outputs[1..]) {
            let bytes = match format {
                Format::Png => output::encode(&image.display(), format, Encoding::Linear)?,
                _ => output::encode(&image.values, format, Encoding::Linear)?,
            };
            outputs.push(OutputBytes {
                pass: pass.clone(),
                path: path.clone(),
                bytes,
            });
        }
    }
    Ok(Rendered {
        outputs,
        camera: CameraRecord::of(&scene.camera),
        warnings,
    })
}
