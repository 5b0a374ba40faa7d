//! `gloss.render` and `gloss.Frame`: the render runs on a thread of its own
//! with the GIL released, while the calling thread wakes every 50 ms to
//! run Python's signal handlers (Ctrl-C cancels the render) and the
//! progress callback (docs/python.md, "Rendering").

use std::path::PathBuf;
use std::sync::mpsc;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use numpy::PyArray;
use pyo3::exceptions::PyTimeoutError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

use crate::errors::{guard, internal, panic_message, to_py};
use crate::keywords;
use crate::scene::PyScene;

/// A rendered frame: linear RGBA f32 and depth, encoded to 8 bits on demand.
#[pyclass(name = "Frame", module = "gloss._gloss", frozen)]
pub struct PyFrame {
    frame: gloss::Framebuffer,
    /// The scene as rendered (overrides applied) and the renderer's
    /// settings, for `Frame.trace`.
    scene: Arc<gloss::Scene>,
    threads: usize,
    four_wide: bool,
    /// The renderer's own stage times (ns) and triangle count.
    stats: [u64; 4],
    /// Exposure, tone curve and encoding of the 8-bit arrays and files.
    display: gloss::DisplayTransform,
    /// What the frame does not show that the scene asked for (empty
    /// meshes, culled objects, nothing drawn): `Frame.warnings`.
    warnings: Vec<String>,
    rgba8: OnceLock<Vec<u8>>,
    rgb8: OnceLock<Vec<u8>>,
}

/// Renderers kept for reuse: one per (threads, four-wide) asked for
/// lately, shared by every Python thread (a rayon pool serves several
/// callers at once). At most [`KEPT_RENDERERS`] are kept, the least
/// recently used dropped first, so a caller that tries many thread counts
/// does not keep a pool of each alive.
fn renderer(threads: usize, four_wide: bool) -> PyResult<Arc<gloss::Renderer>> {
    type Kept = Vec<(usize, bool, Arc<gloss::Renderer>)>;
    static KEPT: OnceLock<Mutex<Kept>> = OnceLock::new();
    let mut kept = KEPT
        .get_or_init(|| Mutex::new(Vec::new()))
        .lock()
        .unwrap_or_else(|p| p.into_inner());
    let r = match kept
        .iter()
        .position(|(t, f, _)| *t == threads && *f == four_wide)
    {
        Some(i) => kept.remove(i).2,
        None => Arc::new(guard(|| gloss::Renderer::new(threads))?.with_four_wide(four_wide)),
    };
    kept.push((threads, four_wide, r.clone()));
    if kept.len() > KEPT_RENDERERS {
        kept.remove(0);
    }
    Ok(r)
}

/// How many renderers [`renderer`] keeps.
const KEPT_RENDERERS: usize = 4;

/// Renders `scene`; every override is optional, arrives from
/// `gloss.render` as JSON text, and is checked as the scene file checks its
/// key (`keywords`).
#[pyfunction]
#[pyo3(signature = (scene, width=None, height=None, shading=None, threads=None, filter=None,
                    max_anisotropy=None, encoding=None, background=None, exposure=None,
                    tone_map=None, samples=None, supersample=None, shadows=None, four_wide=true,
                    progress=None, progress_stages=false, time_limit=None))]
#[allow(clippy::too_many_arguments)] // one per keyword argument of gloss.render
pub fn render(
    py: Python<'_>,
    scene: &PyScene,
    width: Option<&str>,
    height: Option<&str>,
    shading: Option<&str>,
    threads: Option<&str>,
    filter: Option<&str>,
    max_anisotropy: Option<&str>,
    encoding: Option<&str>,
    background: Option<&str>,
    exposure: Option<&str>,
    tone_map: Option<&str>,
    samples: Option<&str>,
    supersample: Option<&str>,
    shadows: Option<&str>,
    four_wide: bool,
    progress: Option<Py<PyAny>>,
    progress_stages: bool,
    time_limit: Option<f64>,
) -> PyResult<PyFrame> {
    const F: &str = "render";
    let time_limit = time_limit.map(|t| keywords::time_limit(F, t)).transpose()?;
    let threads = threads.map(|t| keywords::threads(F, t)).transpose()?;
    let edited = width.is_some()
        || height.is_some()
        || shading.is_some()
        || filter.is_some()
        || max_anisotropy.is_some()
        || encoding.is_some()
        || background.is_some()
        || exposure.is_some()
        || tone_map.is_some()
        || samples.is_some()
        || supersample.is_some()
        || shadows.is_some();
    let scene: Arc<gloss::Scene> = if edited {
        let mut s = (*scene.scene).clone();
        if let Some(w) = width {
            s.settings.width = keywords::side(F, "width", w)?;
        }
        if let Some(h) = height {
            s.settings.height = keywords::side(F, "height", h)?;
        }
        if let Some(v) = shading {
            s.set_shading(keywords::shading(F, v)?);
        }
        if filter.is_some() || max_anisotropy.is_some() {
            let (min, mag) = match filter {
                Some(f) => keywords::filter(F, f).map(|(min, mag)| (Some(min), mag))?,
                None => (None, None),
            };
            let aniso = max_anisotropy
                .map(|a| keywords::max_anisotropy(F, a))
                .transpose()?;
            s.set_texture_filter(min, mag, aniso);
        }
        if let Some(e) = encoding {
            s.settings.encoding = keywords::encoding(F, e)?;
        }
        if let Some(b) = background {
            s.settings.background = keywords::background(F, b)?;
        }
        if let Some(e) = exposure {
            s.settings.exposure = keywords::render_setting(F, "exposure", e)?.exposure;
        }
        if let Some(t) = tone_map {
            s.settings.tone_map = keywords::render_setting(F, "tone_map", t)?.tone_map;
        }
        if let Some(n) = samples {
            s.settings.samples = keywords::render_setting(F, "samples", n)?.samples;
        }
        if let Some(k) = supersample {
            s.settings.supersample = keywords::render_setting(F, "supersample", k)?.supersample;
        }
        if let Some(on) = shadows {
            s.set_shadows(keywords::shadows(F, on)?);
        }
        Arc::new(s)
    } else {
        scene.scene.clone()
    };
    // The scene's own `threads` (0 = one per core) unless given.
    let renderer = renderer(threads.unwrap_or(scene.settings.threads), four_wide)?;
    let watch = Arc::new(gloss::Progress::default());
    let display = scene.settings.display();

    let (tx, rx) = mpsc::channel();
    {
        let (scene, renderer, watch) = (scene.clone(), renderer.clone(), watch.clone());
        std::thread::Builder::new()
            .name("gloss-render".into())
            .spawn(move || {
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    let (w, h) = (scene.settings.width, scene.settings.height);
                    let frame = match kept_frames::take(w, h) {
                        Some(mut frame) => renderer
                            .render_into(&scene, &mut frame, &watch)
                            .map(|()| frame),
                        None => renderer.render_with_progress(&scene, &watch),
                    }?;
                    // What the frame does not show, found here, off the GIL:
                    // the culling check reads every triangle.
                    let mut warnings = scene.empty_mesh_warnings();
                    warnings.extend(scene.culled_object_warnings());
                    warnings.extend(scene.blank_frame_warning(&frame));
                    Ok((frame, warnings))
                }));
                let _ = tx.send(result);
            })
            .map_err(|e| internal(&format!("cannot start the render thread: {e}")))?;
    }
    let report = |py: Python<'_>| -> PyResult<()> {
        if let Some(cb) = &progress {
            if progress_stages {
                // (done, total, unit, stage in words) of every stage: the tqdm bar's.
                let (done, total, unit) = watch.units().unwrap_or((0, 0, ""));
                cb.call1(py, (done, total, unit, watch.stage().describe()))?;
            } else {
                let (done, total) = watch.get();
                cb.call1(py, (done, total))?;
            }
        }
        Ok(())
    };
    let rx = Mutex::new(rx);
    let started = Instant::now();
    let outcome = py.detach(|| loop {
        let rx = rx.lock().unwrap_or_else(|p| p.into_inner());
        match rx.recv_timeout(Duration::from_millis(50)) {
            Ok(result) => return Ok(result),
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(Python::attach(|_| internal("the render thread vanished")))
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {
                let interrupted = Python::attach(|py| {
                    py.check_signals().and_then(|_| report(py))?;
                    match time_limit {
                        Some(limit) if started.elapsed() >= limit => {
                            Err(PyTimeoutError::new_err(format!(
                                "render: the time limit of {} s (time_limit) ran out while {}",
                                limit.as_secs_f64(),
                                watch.stage().describe()
                            )))
                        }
                        _ => Ok(()),
                    }
                });
                if let Err(e) = interrupted {
                    watch.cancel();
                    // The thread stops at its next tile; wait for it so no
                    // work outlives the call.
                    let _ = rx.recv();
                    return Err(e);
                }
            }
        }
    })?;
    let (frame, warnings) = match outcome {
        Ok(Ok(done)) => done,
        Ok(Err(e)) => return Err(to_py(e)),
        Err(panic) => return Err(internal(&panic_message(&panic))),
    };
    report(py)?;
    let ns = |a: &std::sync::atomic::AtomicU64| a.load(std::sync::atomic::Ordering::Relaxed);
    Ok(PyFrame {
        scene: scene.clone(),
        threads: renderer.threads(),
        four_wide,
        stats: [
            ns(&watch.prepare_ns),
            ns(&watch.setup_ns),
            ns(&watch.tiles_ns),
            ns(&watch.raster_triangles),
        ],
        frame,
        display,
        warnings,
        rgba8: OnceLock::new(),
        rgb8: OnceLock::new(),
    })
}

impl PyFrame {
    /// The library's trace of pixel (x, y), off the GIL.
    fn traced(&self, py: Python<'_>, x: u32, y: u32) -> PyResult<gloss::PixelTrace> {
        let (scene, threads, four_wide) = (self.scene.clone(), self.threads, self.four_wide);
        let outcome = py.detach(|| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                renderer(threads, four_wide).map(|r| r.trace(&scene, x, y))
            }))
        });
        match outcome {
            Ok(Ok(Ok(t))) => Ok(t),
            Ok(Ok(Err(e))) => Err(to_py(e)),
            Ok(Err(e)) => Err(e),
            Err(panic) => Err(internal(&panic_message(&panic))),
        }
    }
}

impl Drop for PyFrame {
    /// The frame's memory goes back to [`kept_frames`] for the next render
    /// of its size; nothing can still see it, since every NumPy view holds
    /// the `Frame` alive.
    fn drop(&mut self) {
        if let Ok(empty) = gloss::Framebuffer::new(1, 1, [0.0; 4]) {
            kept_frames::put(std::mem::replace(&mut self.frame, empty));
        }
    }
}

/// Framebuffers of dropped frames, reused by the next render of the same
/// size (`Renderer::render_into` writes every pixel), as `gloss bench`
/// reuses one: a 1080p frame is 40 MB whose allocation, first touch and
/// release cost more than the sRGB encode. At most [`KEPT`] frames and
/// [`KEPT_BYTES`] are kept, so a 4K frame is not held after its `Frame` dies.
mod kept_frames {
    use std::sync::{Mutex, OnceLock};

    use gloss::Framebuffer;

    const KEPT: usize = 2;
    const KEPT_BYTES: usize = 128 << 20;

    fn bytes(f: &Framebuffer) -> usize {
        f.color.len() * 16 + f.depth.len() * 4
    }

    fn kept() -> std::sync::MutexGuard<'static, Vec<Framebuffer>> {
        static KEPT_FRAMES: OnceLock<Mutex<Vec<Framebuffer>>> = OnceLock::new();
        KEPT_FRAMES
            .get_or_init(|| Mutex::new(Vec::new()))
            .lock()
            .unwrap_or_else(|p| p.into_inner())
    }

    /// A kept framebuffer of exactly `width` × `height`, if there is one.
    pub fn take(width: u32, height: u32) -> Option<Framebuffer> {
        let mut kept = kept();
        let i = kept
            .iter()
            .position(|f| f.width() == width && f.height() == height)?;
        Some(kept.swap_remove(i))
    }

    /// Keeps `frame` if it fits; the oldest kept ones make room.
    pub fn put(frame: Framebuffer) {
        if bytes(&frame) > KEPT_BYTES || frame.width() * frame.height() <= 1 {
            return;
        }
        let mut kept = kept();
        kept.push(frame);
        while kept.len() > KEPT || kept.iter().map(bytes).sum::<usize>() > KEPT_BYTES {
            kept.remove(0);
        }
    }
}

/// A read-only NumPy array over `data`, kept alive by `owner` (no copy).
fn view<'py, T: numpy::Element>(
    owner: &Bound<'py, PyFrame>,
    data: &[T],
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let array = numpy::ndarray::ArrayViewD::from_shape(numpy::ndarray::IxDyn(shape), data)
        .map_err(|e| internal(&format!("frame layout: {e}")))?;
    // SAFETY: `data` belongs to the frozen `PyFrame` `owner`, which is never
    // changed after it is made and which the array keeps alive as its base;
    // the array is made read-only below, so nothing writes through it.
    let arr = unsafe { PyArray::borrow_from_array(&array, owner.clone().into_any()) };
    let kwargs = PyDict::new(owner.py());
    kwargs.set_item("write", false)?;
    arr.call_method("setflags", (), Some(&kwargs))?;
    Ok(arr.into_any())
}

#[pymethods]
impl PyFrame {
    #[getter]
    fn width(&self) -> u32 {
        self.frame.width()
    }

    #[getter]
    fn height(&self) -> u32 {
        self.frame.height()
    }

    /// The renderer's own times of this frame's stages in milliseconds
    /// (prepare, setup, tiles) and the triangles that reached the tiles.
    #[getter]
    fn stats(&self) -> std::collections::HashMap<&'static str, f64> {
        let [p, s, t, tris] = self.stats;
        [
            ("prepare_ms", p as f64 / 1e6),
            ("setup_ms", s as f64 / 1e6),
            ("tiles_ms", t as f64 / 1e6),
            ("triangles", tris as f64),
        ]
        .into_iter()
        .collect()
    }

    /// What this frame does not show that its scene asked for, in words:
    /// objects with no triangles, objects whose every triangle in view is
    /// culled, a frame in which nothing was drawn (`gloss.render` also
    /// raises each as a `gloss.RenderWarning`).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// "srgb" or "linear": how `rgb` and `rgba` are encoded.
    #[getter]
    fn encoding(&self) -> &'static str {
        match self.display.encoding {
            gloss::Encoding::Linear => "linear",
            _ => "srgb",
        }
    }

    /// (H, W, 4) float32, linear RGBA as rendered; no copy, read-only.
    #[getter]
    fn linear<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let f = &slf.get().frame;
        let (w, h) = (f.width() as usize, f.height() as usize);
        view(slf, f.color.as_flattened(), &[h, w, 4])
    }

    /// (H, W) float32 window depth in [0, 1] (1 where nothing was drawn); read-only.
    #[getter]
    fn depth<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let f = &slf.get().frame;
        let (w, h) = (f.width() as usize, f.height() as usize);
        view(slf, &f.depth, &[h, w])
    }

    /// (H, W, 4) uint8 through the exposure, tone curve and `encoding`, made once; read-only.
    #[getter]
    fn rgba<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let me = slf.get();
        let bytes = me.rgba8_bytes(slf.py());
        let (w, h) = (me.frame.width() as usize, me.frame.height() as usize);
        view(slf, bytes, &[h, w, 4])
    }

    /// (H, W, 3) uint8 as `rgba` without alpha, made once; read-only.
    #[getter]
    fn rgb<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let me = slf.get();
        let rgba = me.rgba8_bytes(slf.py());
        let bytes = me.rgb8.get_or_init(|| {
            slf.py().detach(|| {
                rgba.chunks_exact(4)
                    .flat_map(|p| [p[0], p[1], p[2]])
                    .collect()
            })
        });
        let (w, h) = (me.frame.width() as usize, me.frame.height() as usize);
        view(slf, bytes, &[h, w, 3])
    }

    /// Writes the frame; the format is the extension's (.png, .exr, .hdr).
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| guard(|| gloss::output::save(&self.frame, &path, self.display)))
    }

    /// The frame as PNG bytes (what a notebook shows).
    fn png<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = py.detach(|| {
            guard(|| gloss::output::encode(&self.frame, gloss::output::Format::Png, self.display))
        })?;
        Ok(PyBytes::new(py, &bytes))
    }

    fn _repr_png_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        self.png(py)
    }

    /// A PIL image (RGB, or RGBA where some pixel is not opaque); needs Pillow.
    fn to_pil<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let me = slf.get();
        let opaque = me.rgba8_bytes(py).chunks_exact(4).all(|p| p[3] == 255);
        let array = if opaque {
            Self::rgb(slf)?
        } else {
            Self::rgba(slf)?
        };
        py.import("PIL.Image")?.call_method1("fromarray", (array,))
    }

    /// Pixel (x, y) of this frame explained (docs/trace.md): a dict of
    /// the trace's JSON (samples, fragments, lighting terms, texture
    /// lookups, display bytes equal to ``rgba[y, x]``), computed with the
    /// GIL released.
    fn trace<'py>(&self, py: Python<'py>, x: u32, y: u32) -> PyResult<Bound<'py, PyAny>> {
        let json = self.traced(py, x, y)?.to_json();
        py.import("json")?.call_method1("loads", (json,))
    }

    /// The trace of pixel (x, y) as the aligned text `gloss trace` prints.
    fn trace_text(&self, py: Python<'_>, x: u32, y: u32) -> PyResult<String> {
        Ok(self.traced(py, x, y)?.to_text())
    }

    fn __repr__(&self) -> String {
        format!(
            "gloss.Frame({}x{}, {})",
            self.frame.width(),
            self.frame.height(),
            self.encoding()
        )
    }
}

impl PyFrame {
    fn rgba8_bytes(&self, py: Python<'_>) -> &[u8] {
        self.rgba8
            .get_or_init(|| py.detach(|| self.frame.to_rgba8(self.display)))
    }
}
