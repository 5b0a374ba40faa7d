//! Stage 8 — the renderer: the stages in order, on a pool of worker threads.
//!
//! 0. shadow maps and scene-made environment maps, each drawn by the
//!    same setup and tile loop;
//! 1. prepare: per object, the matrices, the vertex stage (parallel over
//!    vertices) and, for constant shading, one colour per polygon;
//! 2. setup + binning: parallel over fixed chunks of every object's triangles;
//! 3. per tile, in parallel: rasterise into a tile-local depth + visibility
//!    buffer in primitive order, then shade each visible pixel once and write
//!    it to the framebuffer.
//!
//! A render is a function of the scene alone: no globals, no state kept
//! between frames but the thread pool.

use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};

use crate::color::{DisplayTransform, Rgba8Encoder};
use crate::error::{Error, Result};
use crate::exec::{self, Stopwatch};
use crate::framebuffer::{Framebuffer, Rgba8Image};
use crate::model::{Scene, Shading};
use crate::raster::{self, Chunk, Sample, ScreenVertex, SetupMode, Tiles, Viewport, CHUNK_TRIS};

mod alpha;
mod layers;
mod passes;
mod prepare;
mod queue;
mod runs;
mod scene_maps;
mod scratch;
mod shadows;
mod tile;
mod trace;
mod write;

use layers::blend_layers;
pub use passes::{Legend, PassImage, PassKind};
use prepare::*;
#[cfg(any(test, feature = "testing"))]
pub use scene_maps::render_cube;
use scene_maps::*;
use scratch::*;
use shadows::*;
use tile::*;
pub use trace::{
    ConstantTrace, DepthTest, DisplayTrace, EdgePoint, FragmentTrace, GouraudTrace, LayerTrace,
    LevelTrace, LightTrace, LitTrace, LookupTrace, PerturbTrace, PixelTrace, ReflectionTrace,
    SampleTrace, Scanline, SurfaceTrace, TexelRead, VertexTrace,
};
use write::*;

/// Counters a caller can watch from another thread while a frame renders.
#[derive(Debug, Default)]
pub struct Progress {
    /// Tiles finished.
    pub done: AtomicU64,
    /// Tiles in the frame (0 until setup has finished).
    pub total: AtomicU64,
    /// Wall-clock nanoseconds of the last frame's prepare stage (matrices,
    /// vertex stage, per-polygon colours); 0 without the `timing` feature.
    pub prepare_ns: AtomicU64,
    /// Wall-clock nanoseconds of the last frame's triangle setup and
    /// binning; 0 without the `timing` feature.
    pub setup_ns: AtomicU64,
    /// Wall-clock nanoseconds of the last frame's tile loop (raster,
    /// shading, write); 0 without the `timing` feature.
    pub tiles_ns: AtomicU64,
    /// Triangles that reached the tile loop (after culling and clipping).
    pub raster_triangles: AtomicU64,
    /// Set by [`Progress::cancel`]: the frame stops at its next tile and
    /// the render returns [`Error::Cancelled`].
    cancelled: AtomicBool,
    /// The [`Stage`] now running, as its number ([`Stage::code`]).
    stage: AtomicU32,
    /// Scene-made maps: the round (bounce) now rendering, counted from 1,
    /// and how many there are.
    round: AtomicU32,
    rounds: AtomicU32,
    /// Work units of the stage before the tiles (cube faces of the
    /// scene-made maps, or shadow maps): finished and in all.
    stage_done: AtomicU64,
    stage_total: AtomicU64,
}

/// What a frame being rendered is doing, for a progress display
/// ([`Progress::stage`]). The stages run in this order; a frame skips the
/// ones it has no work for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Stage {
    /// Not started yet, or checking the scene.
    Starting,
    /// Rendering the environment maps made from the scene (conventions
    /// §10): `faces_done` of `faces` cube faces, in round `round` of
    /// `rounds` (`[render] bounces`).
    SceneMaps {
        /// The round now rendering, from 1.
        round: u32,
        /// How many rounds (bounces) there are.
        rounds: u32,
        /// Cube faces finished, over all rounds.
        faces_done: u64,
        /// Cube faces in all rounds (6 per map per round).
        faces: u64,
    },
    /// Rendering the shadow maps (conventions §4): `done` of `total` lights.
    ShadowMaps {
        /// Shadow-casting lights finished.
        done: u64,
        /// Shadow-casting lights in the scene.
        total: u64,
    },
    /// Transforming the vertices, then setting up and binning the triangles.
    Setup,
    /// Rendering the frame's tiles: [`Progress::get`] counts them.
    Tiles,
}

impl Stage {
    /// The stage's name in a few words, for a progress bar.
    pub fn name(&self) -> &'static str {
        match self {
            Stage::Starting => "starting",
            Stage::SceneMaps { .. } => "rendering the reflections made from the scene",
            Stage::ShadowMaps { .. } => "rendering shadow maps",
            Stage::Setup => "setting up triangles",
            Stage::Tiles => "rendering",
        }
    }

    /// The stage in words, with the round of the scene-made maps:
    /// "rendering the reflections made from the scene (bounce 2 of 8)".
    pub fn describe(&self) -> String {
        match self {
            Stage::SceneMaps { round, rounds, .. } if *rounds > 1 => {
                format!("{} (bounce {round} of {rounds})", self.name())
            }
            _ => self.name().to_string(),
        }
    }

    fn code(&self) -> u32 {
        match self {
            Stage::Starting => 0,
            Stage::SceneMaps { .. } => 1,
            Stage::ShadowMaps { .. } => 2,
            Stage::Setup => 3,
            Stage::Tiles => 4,
        }
    }
}

impl Progress {
    /// (done, total) work units; total is 0 until the frame's work is known.
    pub fn get(&self) -> (u64, u64) {
        (
            self.done.load(Ordering::Relaxed),
            self.total.load(Ordering::Relaxed),
        )
    }

    /// The stage the frame is in now, with its own counts (the tiles'
    /// counts are [`Progress::get`]'s). Read from another thread while a
    /// frame renders, the counts may lag the stage by a moment.
    ///
    /// ```
    /// use gloss::{Progress, Renderer, Stage};
    /// let scene = gloss::default_scene(64, 48)?;
    /// let progress = Progress::default();
    /// assert_eq!(progress.stage(), Stage::Starting);
    /// Renderer::new(1)?.render_with_progress(&scene, &progress)?;
    /// assert_eq!(progress.stage(), Stage::Tiles); // the last stage
    /// # Ok::<(), gloss::Error>(())
    /// ```
    pub fn stage(&self) -> Stage {
        let (done, total) = (
            self.stage_done.load(Ordering::Relaxed),
            self.stage_total.load(Ordering::Relaxed),
        );
        match self.stage.load(Ordering::Relaxed) {
            1 => Stage::SceneMaps {
                round: self.round.load(Ordering::Relaxed),
                rounds: self.rounds.load(Ordering::Relaxed),
                faces_done: done,
                faces: total,
            },
            2 => Stage::ShadowMaps { done, total },
            3 => Stage::Setup,
            4 => Stage::Tiles,
            _ => Stage::Starting,
        }
    }

    /// The current stage's work units: (done, in all, their name) — cube
    /// faces of the scene-made maps, lights of the shadow maps, the frame's
    /// tiles — or `None` while the stage has nothing to count.
    ///
    /// ```
    /// use gloss::{Progress, Renderer};
    /// let scene = gloss::default_scene(64, 48)?;
    /// let progress = Progress::default();
    /// assert_eq!(progress.units(), None);
    /// Renderer::new(1)?.render_with_progress(&scene, &progress)?;
    /// let (done, total, unit) = progress.units().unwrap();
    /// assert_eq!((done, unit), (total, "tiles"));
    /// # Ok::<(), gloss::Error>(())
    /// ```
    pub fn units(&self) -> Option<(u64, u64, &'static str)> {
        let (done, total, unit) = match self.stage() {
            Stage::SceneMaps {
                faces_done, faces, ..
            } => (faces_done, faces, "cube faces"),
            Stage::ShadowMaps { done, total } => (done, total, "lights"),
            Stage::Tiles => {
                let (done, total) = self.get();
                (done, total, "tiles")
            }
            _ => return None,
        };
        (total > 0).then_some((done.min(total), total, unit))
    }

    /// Enters `stage` with `total` work units (none done yet).
    fn enter(&self, stage: Stage, total: u64) {
        self.stage_done.store(0, Ordering::Relaxed);
        self.stage_total.store(total, Ordering::Relaxed);
        self.stage.store(stage.code(), Ordering::Relaxed);
    }

    /// One more work unit of the stage done.
    fn step(&self) {
        self.stage_done.fetch_add(1, Ordering::Relaxed);
    }

    /// Asks the frame being rendered with this `Progress` to stop (from any
    /// thread): tiles not yet started are skipped, and the render returns
    /// [`Error::Cancelled`] instead of a frame. A `Progress` stays
    /// cancelled: a render started with it afterwards stops at once.
    ///
    /// ```
    /// use gloss::{Error, Progress, Renderer};
    /// let scene = gloss::default_scene(64, 48)?;
    /// let progress = Progress::default();
    /// progress.cancel();
    /// let result = Renderer::new(1)?.render_with_progress(&scene, &progress);
    /// assert!(matches!(result, Err(Error::Cancelled)));
    /// # Ok::<(), gloss::Error>(())
    /// ```
    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }

    /// Whether [`Progress::cancel`] was called.
    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }

    /// `Err(Error::Cancelled)` once cancelled.
    fn check(&self) -> Result<()> {
        if self.is_cancelled() {
            Err(Error::Cancelled)
        } else {
            Ok(())
        }
    }
}

/// Renders scenes on its own pool of worker threads (with the `parallel`
/// feature; without it, on the calling thread). The bytes of a frame do not
/// depend on the number of threads.
///
/// ```
/// use gloss::{Progress, Renderer};
/// let scene = gloss::default_scene(64, 48)?;
/// let renderer = Renderer::new(2)?; // 0 = one worker per core
/// let progress = Progress::default(); // another thread may watch it
/// let frame = renderer.render_with_progress(&scene, &progress)?;
/// assert_eq!((frame.width(), frame.height()), (64, 48));
/// let (done, total) = progress.get();
/// assert!(total > 0 && done == total);
/// // The same scene gives the same bits, whatever the thread count.
/// assert_eq!(Renderer::new(1)?.render(&scene)?.color, frame.color);
/// # Ok::<(), gloss::Error>(())
/// ```
pub struct Renderer {
    pool: exec::Pool,
    four_wide: bool,
}

impl Renderer {
    /// A renderer with `threads` workers (0 = one per core), at most
    /// [`MAX_THREADS`](crate::limit::MAX_THREADS).
    pub fn new(threads: usize) -> Result<Renderer> {
        if threads > crate::limits::MAX_THREADS {
            return Err(Error::Invalid {
                what: "threads",
                message: format!("{threads}: at most {}", crate::limits::MAX_THREADS),
            });
        }
        let pool = exec::Pool::new(threads).map_err(|message| Error::Invalid {
            what: "threads",
            message,
        })?;
        Ok(Renderer {
            pool,
            four_wide: true,
        })
    }

    /// Whether uv-mapped textures, bump maps and reflections of Phong
    /// pixels take the four-pixel paths (on by default). Off, every pixel
    /// goes through the scalar per-pixel code, the reference those paths
    /// are tested against: the frames are byte-identical either way (the
    /// test suite renders both), only the time differs.
    pub fn with_four_wide(mut self, on: bool) -> Renderer {
        self.four_wide = on;
        self
    }

    /// Number of worker threads.
    pub fn threads(&self) -> usize {
        self.pool.threads()
    }

    /// Runs `f` on the renderer's pool. A panic in it, on the calling
    /// thread or on any worker (rayon waits for every task of the frame,
    /// then passes a worker's panic on to the caller), is a bug in Gloss:
    /// it comes back as [`Error::Internal`] instead of unwinding into the
    /// caller (docs/robustness.md, "Guarantees"). What `f` was writing (a
    /// frame given to `render_into`) is then unspecified but valid memory.
    fn run<T: Send>(&self, f: impl FnOnce() -> Result<T> + Send) -> Result<T> {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.pool.install(f)))
            .unwrap_or_else(|panic| Err(Error::from_panic(panic.as_ref())))
    }

    /// Renders one frame.
    pub fn render(&self, scene: &Scene) -> Result<Framebuffer> {
        self.render_with_progress(scene, &Progress::default())
    }

    /// Renders one frame, counting finished tiles in `progress`.
    pub fn render_with_progress(&self, scene: &Scene, progress: &Progress) -> Result<Framebuffer> {
        let s = &scene.settings;
        let mut frame = Framebuffer::new(s.width, s.height, s.background)?;
        self.render_into(scene, &mut frame, progress)?;
        Ok(frame)
    }

    /// Renders one frame into `frame`, reusing its memory (it is resized to the
    /// scene's size if needed). Every pixel is written, so `frame` needs no clearing.
    pub fn render_into(
        &self,
        scene: &Scene,
        frame: &mut Framebuffer,
        progress: &Progress,
    ) -> Result<()> {
        let s = &scene.settings;
        if frame.width() != s.width || frame.height() != s.height {
            *frame = Framebuffer::new(s.width, s.height, s.background)?;
        }
        if s.supersample > 1 {
            return self.render_supersampled(scene, frame, progress);
        }
        self.run(|| render_frame(scene, frame, progress, self.four_wide))
    }

    /// Renders one frame as 8-bit RGBA alone, encoded by `transform` (an
    /// [`Encoding`](crate::Encoding) or a whole [`DisplayTransform`]): the
    /// bytes of `render(scene)?.to_rgba8(transform)`, for every scene, but
    /// each tile is encoded as it is finished (the fused resolve,
    /// conventions §3), so no float frame (16 bytes a pixel) and no depth
    /// buffer (4) are written and read back: 4 bytes a pixel in all. A
    /// supersampled scene, whose k×k average needs the whole float frame,
    /// is rendered and then encoded, with the same bytes.
    ///
    /// ```
    /// use gloss::{Encoding, Renderer};
    /// let scene = gloss::default_scene(64, 48)?;
    /// let r = Renderer::new(1)?;
    /// let picture = r.render_rgba8(&scene, scene.settings.display())?;
    /// assert_eq!((picture.width(), picture.height()), (64, 48));
    /// assert_eq!(picture.rgba, r.render(&scene)?.to_rgba8(scene.settings.display()));
    /// assert!(picture.drawn()); // the teapot: `Scene::blank_picture_warning` is None
    /// // Any encoding: linear 8-bit, as OpenGL without sRGB writes it.
    /// let linear = r.render_rgba8(&scene, Encoding::Linear)?;
    /// assert_eq!(linear.rgba, r.render(&scene)?.to_rgba8(Encoding::Linear));
    /// # Ok::<(), gloss::Error>(())
    /// ```
    pub fn render_rgba8(
        &self,
        scene: &Scene,
        transform: impl Into<DisplayTransform>,
    ) -> Result<Rgba8Image> {
        let mut picture = Rgba8Image::default();
        self.render_rgba8_into(scene, transform, &mut picture, &Progress::default())?;
        Ok(picture)
    }

    /// [`Renderer::render_rgba8`] into `picture`, reusing its memory (it is
    /// resized to the scene's size if needed; every pixel is written),
    /// counting finished tiles in `progress`. `Rgba8Image::default()` is a
    /// picture to start from.
    pub fn render_rgba8_into(
        &self,
        scene: &Scene,
        transform: impl Into<DisplayTransform>,
        picture: &mut Rgba8Image,
        progress: &Progress,
    ) -> Result<()> {
        let transform = transform.into();
        let s = &scene.settings;
        if s.supersample > 1 {
            // The k×k average is taken over the whole float frame
            // (conventions §2, "Supersampling"): that frame, then encoded.
            let frame = self.render_with_progress(scene, progress)?;
            *picture = Rgba8Image::from_frame(&frame, transform);
            return Ok(());
        }
        picture.resize(s.width, s.height)?;
        let out = Out::Rgba8(picture, Rgba8Encoder::new(&transform));
        self.run(|| render_frame_to(scene, out, progress, self.four_wide))
    }

    /// The diagnostic passes `kinds` of `scene`'s frame, in that order
    /// (docs/passes.md): per pixel what the frame's own raster sees at the
    /// pixel centre — one sample, whatever the scene's `samples`; opaque
    /// and cut-out surfaces, not blended ones.
    ///
    /// ```
    /// use gloss::{PassKind, Renderer};
    /// let scene = gloss::default_scene(64, 48)?;
    /// let passes = Renderer::new(1)?.passes(&scene, &[PassKind::Facing])?;
    /// let centre = passes[0].values.color[(24 * 64 + 32) as usize];
    /// assert_eq!(centre, [1.0, 1.0, 1.0, 1.0]); // the teapot's front
    /// # Ok::<(), gloss::Error>(())
    /// ```
    pub fn passes(&self, scene: &Scene, kinds: &[PassKind]) -> Result<Vec<PassImage>> {
        let wires = kinds
            .iter()
            .any(|k| matches!(k, PassKind::Wireframe | PassKind::TriangleWireframe));
        let shaded = |mode: Shading| {
            let mut s = scene.clone();
            s.set_shading(mode);
            self.render(&s)
        };
        let pictures = passes::Pictures {
            frame: wires.then(|| self.render(scene)).transpose()?,
            modes: match kinds.contains(&PassKind::GouraudVsPhong) {
                true => Some((shaded(Shading::Gouraud)?, shaded(Shading::Phong)?)),
                false => None,
            },
        };
        self.run(|| passes::passes(scene, kinds, &pictures))
    }

    /// Pixel (x, y) of `scene`'s frame explained (docs/trace.md): the
    /// depth tests of each sample, the visible triangle, its barycentrics,
    /// the lighting term by term, the texture lookups, the reflection, the
    /// resolve, the blended layers and the encoded bytes — the bytes the
    /// rendered frame has at that pixel.
    ///
    /// ```
    /// use gloss::Renderer;
    /// let scene = gloss::default_scene(64, 48)?;
    /// let r = Renderer::new(1)?;
    /// let trace = r.trace(&scene, 32, 24)?;
    /// let picture = r.render(&scene)?.to_rgba8(scene.settings.display());
    /// assert_eq!(trace.display.bytes[..], picture[(24 * 64 + 32) * 4..][..4]);
    /// assert!(trace.to_text().contains("Phong shading"));
    /// # Ok::<(), gloss::Error>(())
    /// ```
    pub fn trace(&self, scene: &Scene, x: u32, y: u32) -> Result<PixelTrace> {
        let mut one = self.trace_pixels(scene, &[(x, y)])?;
        Ok(one.remove(0))
    }

    /// [`Renderer::trace`] of several pixels (x, y) of one frame, in that
    /// order: the frame's maps, vertices and triangles are made once.
    pub fn trace_pixels(&self, scene: &Scene, pixels: &[(u32, u32)]) -> Result<Vec<PixelTrace>> {
        self.run(|| trace::trace(scene, pixels, self.four_wide))
    }

    /// `supersample = k`: the scene rendered k×k times larger, then each
    /// k×k block averaged in linear light into `frame` (conventions §2,
    /// "Supersampling"): colour and alpha are the mean of the block (summed
    /// in f32 row by row, then scaled by 1/k²), depth its nearest value.
    fn render_supersampled(
        &self,
        scene: &Scene,
        frame: &mut Framebuffer,
        progress: &Progress,
    ) -> Result<()> {
        let s = &scene.settings;
        let k = s.supersample;
        let big_scene = enlarged(scene)?;
        let mut big = Framebuffer::new(s.width * k, s.height * k, s.background)?;
        self.run(|| render_frame(&big_scene, &mut big, progress, self.four_wide))?;
        frame.downsample_from(&big, k);
        Ok(())
    }
}

/// Where a frame's finished tiles go.
enum Out<'a> {
    /// The linear float frame: colour and depth.
    Float(&'a mut Framebuffer),
    /// 8-bit pixels alone, each tile encoded as it is finished (the fused
    /// resolve, conventions §3); sized to the scene's frame already.
    Rgba8(&'a mut Rgba8Image, Rgba8Encoder),
}

/// [`Out`] as the tile tasks share it.
#[derive(Clone, Copy)]
enum SharedOut {
    Float(SharedFrame),
    Rgba8(SharedRgba8, Rgba8Encoder),
}

/// One frame into a float framebuffer (see [`render_frame_to`]).
fn render_frame(
    scene: &Scene,
    frame: &mut Framebuffer,
    progress: &Progress,
    four_wide: bool,
) -> Result<()> {
    render_frame_to(scene, Out::Float(frame), progress, four_wide)
}

/// One frame: check, scene-made maps, prepare, set up and bin, walk the tiles.
fn render_frame_to(
    scene: &Scene,
    mut out: Out<'_>,
    progress: &Progress,
    four_wide: bool,
) -> Result<()> {
    // A `Progress` may watch frame after frame: each starts anew.
    progress.enter(Stage::Starting, 0);
    progress.done.store(0, Ordering::Relaxed);
    progress.total.store(0, Ordering::Relaxed);
    check(scene)?;
    // The sample positions, checked before any work is done.
    let s = &scene.settings;
    let samples = sample_positions(s)?;
    progress.check()?;
    // 0. Environment maps made from the scene, per object (conventions §10).
    let made = scene_maps(scene, four_wide, progress)?;
    progress.check()?;
    // 0′. Shadow maps, per light that casts shadows (conventions §4).
    let shadows = shadow_maps(scene, progress)?;

    let t0 = Stopwatch::start();
    // 1. Prepare: matrices, the vertex stage, per-polygon colours.
    progress.check()?;
    progress.enter(Stage::Setup, 0);
    let mut fr = prepare_frame(scene, &made, &shadows, four_wide);

    let t1 = Stopwatch::start();
    // 2. Setup and binning, in fixed chunks of each object's triangles.
    let tiles = Tiles::new(s.width, s.height);
    let chunks = setup(
        &mut fr,
        &tiles,
        &Viewport::new(s.width, s.height).with_samples(s.samples_or_one()),
    );

    progress.check()?;
    let t2 = Stopwatch::start();
    // 3. Per tile: visibility, then shading.
    progress
        .total
        .store(tiles.count() as u64, Ordering::Relaxed);
    progress.enter(Stage::Tiles, 0);
    let shared = match &mut out {
        Out::Float(frame) => SharedOut::Float(SharedFrame {
            color: frame.color.as_mut_ptr(),
            depth: frame.depth.as_mut_ptr(),
            width: s.width as usize,
        }),
        Out::Rgba8(image, encoder) => SharedOut::Rgba8(
            SharedRgba8 {
                rgba: image.rgba.as_mut_ptr(),
                width: s.width as usize,
            },
            *encoder,
        ),
    };
    // 8-bit pixels keep no depths: whether any came below 1 (what the
    // blank-frame warning asks), found by the first tile that has one.
    let drawn = AtomicBool::new(false);
    exec::for_each_with(
        tiles.count(),
        || TileScratch::new(&samples),
        |scratch, t| {
            if progress.is_cancelled() {
                return; // the frame is thrown away below
            }
            let rect = tiles.rect(t);
            raster_tile(&fr, &chunks, t, rect, &samples, scratch, Pass::Opaque);
            shade_tile(
                &fr,
                &chunks,
                rect,
                samples.len(),
                scratch,
                s.background,
                true,
            );
            if !fr.layers.is_empty() {
                // 3′. The translucent objects over the opaque ones (conventions §2).
                blend_layers(&fr, &chunks, t, rect, &samples, scratch);
            }
            match &shared {
                // SAFETY: tiles are disjoint, so this task is the only one touching `rect`.
                SharedOut::Float(f) => unsafe {
                    f.write_tile(rect, &scratch.color, &scratch.depth)
                },
                SharedOut::Rgba8(p, encoder) => {
                    if !drawn.load(Ordering::Relaxed) && tile_drawn(scratch, rect) {
                        drawn.store(true, Ordering::Relaxed);
                    }
                    // SAFETY: as above.
                    unsafe { p.write_tile(rect, &scratch.color, encoder) }
                }
            }
            progress.done.fetch_add(1, Ordering::Relaxed);
        },
    );
    let t3 = Stopwatch::start();
    progress.check()?;
    progress
        .prepare_ns
        .store(t0.ns_until(t1), Ordering::Relaxed);
    progress.setup_ns.store(t1.ns_until(t2), Ordering::Relaxed);
    progress.tiles_ns.store(t2.ns_until(t3), Ordering::Relaxed);
    progress.raster_triangles.store(
        chunks.iter().map(|c| c.tris.len() as u64).sum(),
        Ordering::Relaxed,
    );
    if let Out::Rgba8(image, _) = out {
        image.set_drawn(drawn.into_inner());
    }
    Ok(())
}

/// Whether a finished tile's pixel depths (plane 0) hold one below the far
/// clear 1. Only the tile's dirty box can: outside it the planes are as
/// cleared (`TileScratch::clear_planes`).
fn tile_drawn(sc: &TileScratch, (x0, y0, x1, y1): (u32, u32, u32, u32)) -> bool {
    let b = sc.dirty;
    let (xe, ye) = (b.x1.min(x1 - x0), b.y1.min(y1 - y0));
    (b.y0..ye).any(|y| {
        let row = (y * raster::TILE) as usize;
        (b.x0..xe).any(|x| sc.depth[row + x as usize] < 1.0)
    })
}

/// `supersample = k`: the scene rendered k×k times larger, at one
/// sample of supersampling (checked against the frame limits).
fn enlarged(scene: &Scene) -> Result<Scene> {
    let s = &scene.settings;
    let k = s.supersample;
    crate::limits::check_supersampled_size(s.width, s.height, k)?;
    let mut big = scene.clone();
    big.settings.width = s.width * k;
    big.settings.height = s.height * k;
    big.settings.supersample = 1;
    Ok(big)
}

/// The frame's sample positions: the standard pattern of `samples`
/// (conventions §2, "Multisampling").
fn sample_positions(s: &crate::model::RenderSettings) -> Result<Vec<Sample>> {
    Ok(raster::samples::pattern(s.samples_or_one())
        .ok_or_else(|| Error::Invalid {
            what: "samples",
            message: format!("{}: must be 1, 2, 4, 8 or 16", s.samples),
        })?
        .iter()
        .map(|&o| Sample::sixteenths(o))
        .collect())
}

/// What the stages need of a scene before they start: a triangle count
/// the visibility ids can hold and a material per object (a [`Mesh`](crate::geometry::Mesh) is
/// valid by construction: checked once, when it was made).
fn check(scene: &Scene) -> Result<()> {
    let total: usize = scene.objects.iter().map(|o| o.mesh.triangles.len()).sum();
    crate::limits::check_triangle_count(total)?;
    for o in &scene.objects {
        if o.materials.is_empty() {
            return Err(Error::Invalid {
                what: "object",
                message: format!("object '{}' has no material", o.name),
            });
        }
    }
    Ok(())
}

/// Sets up and bins every object's triangles in fixed chunks of
/// [`CHUNK_TRIS`] (the chunking never depends on the thread count).
fn setup(fr: &mut Frame, tiles: &Tiles, vp: &Viewport) -> Vec<Chunk> {
    let mut work: Vec<(usize, usize, usize)> = Vec::new();
    for (oi, p) in fr.objects.iter().enumerate() {
        let n = p.mesh.triangles.len();
        for start in (0..n).step_by(CHUNK_TRIS) {
            work.push((oi, start, (start + CHUNK_TRIS).min(n)));
        }
    }
    // Each vertex divided, snapped and classified once, not once per
    // triangle that uses it (a vertex of a closed mesh has about six).
    let screen: Vec<Vec<ScreenVertex>> = fr
        .objects
        .iter()
        .map(|p| {
            let v = &p.vb.vertices;
            let mut out = vec![ScreenVertex::default(); v.len()];
            exec::for_each_chunk_mut(&mut out, 16384, |c, out| {
                for (o, v) in out.iter_mut().zip(&v[c * 16384..]) {
                    *o = ScreenVertex::new(vp, v.clip);
                }
            });
            out
        })
        .collect();
    let mut chunks = exec::map(&work, |&(oi, start, end)| {
        let p = &fr.objects[oi];
        let mode = SetupMode {
            cull: p.object.cull,
            interpolation: p.object.interpolation,
        };
        let (v, sv) = (&p.vb.vertices, &screen[oi]);
        let mut out = Vec::with_capacity(end - start);
        for t in start..end {
            let [a, b, c] = p.mesh.triangles[t].map(|i| i as usize);
            let corners = [&sv[a], &sv[b], &sv[c]];
            let clip = || [v[a].clip, v[b].clip, v[c].clip];
            raster::setup_cached(vp, mode, corners, clip, oi as u32, t as u32, &mut |r| {
                out.push(r)
            });
        }
        Chunk::bin(out, tiles)
    });
    // Constant shading's colour travels with the triangle: the polygons of
    // the triangles kept are lit now.
    light_flat_polygons(fr, &mut chunks);
    chunks
}

#[cfg(test)]
mod panic_tests {
    use super::*;

    /// A panic on a worker thread, or on the calling one, comes back from
    /// the renderer's entry points as `Error::Internal`, never as a panic
    /// of the caller; the renderer still works after it.
    #[test]
    fn a_panic_in_a_render_is_an_internal_error() {
        let r = Renderer::new(2).unwrap();
        let e = r
            .run(|| {
                exec::for_each_with(
                    16,
                    || (),
                    |_, k| {
                        if k == 11 {
                            panic!("tile {k} failed");
                        }
                    },
                );
                Ok(())
            })
            .unwrap_err();
        assert_eq!(e.kind(), crate::ErrorKind::Internal);
        assert!(e.to_string().contains("tile 11 failed"), "{e}");
        let e = r
            .run(|| -> Result<()> { panic!("on the caller") })
            .unwrap_err();
        assert!(e.to_string().contains("on the caller"), "{e}");
        let scene = crate::default_scene(32, 24).unwrap();
        assert_eq!(r.render(&scene).unwrap().width(), 32);
    }
}
