//! Stage 8 — the renderer: the stages in order, on a pool of worker threads.
//!
//! 1. prepare: per object, the matrices, the vertex stage (parallel over
//!    vertices) and, for constant shading, one colour per polygon;
//! 2. setup + binning: parallel over fixed chunks of every object's triangles;
//! 3. per tile, in parallel: rasterise into a tile-local depth + visibility
//!    buffer in primitive order, then shade each visible pixel once and write
//!    it to the framebuffer.
//!
//! A render is a function of the scene alone: no globals, no state kept
//! between frames but the thread pool.

use std::borrow::Cow;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use glam::{Mat3, Vec2, Vec3};
use wide::f32x4;

use crate::error::{Error, Result};
use crate::exec::{self, Stopwatch};
use crate::framebuffer::Framebuffer;
use crate::geometry::{normals, Mesh};
use crate::model::{
    EnvCombine, EnvSource, Material, NormalOptions, NormalSource, Object, Projection, Scene,
    Shading,
};
use crate::raster::{
    self, Chunk, RasterTri, SetupMode, Tiles, Viewport, CHUNK_TRIS, NO_TRIANGLE, TILE,
};
use crate::shade::batch::{self, Batch};
use crate::shade::{LightSet, Lit, Viewer};
use crate::texture::env::Environment;
use crate::texturing::{self, ObjectEye, PixelPlanes, TriVertices, WorldTri};
use crate::vertex::{self, ObjectTransforms, VertexBuffer};

/// Counters a caller can watch from another thread while a frame renders.
#[derive(Debug, Default)]
pub struct Progress {
    /// Tiles finished.
    pub done: AtomicU64,
    /// Tiles in the frame (0 until setup has finished).
    pub total: AtomicU64,
    /// Wall-clock nanoseconds of the last frame's stages: prepare (vertex
    /// stage), setup + binning, tiles (raster + shading + write).
    pub prepare_ns: AtomicU64,
    pub setup_ns: AtomicU64,
    pub tiles_ns: AtomicU64,
    /// Triangles that reached the tile loop (after culling and clipping).
    pub raster_triangles: AtomicU64,
}

impl Progress {
    /// (done, total) work units; total is 0 until the frame's work is known.
    pub fn get(&self) -> (u64, u64) {
        (
            self.done.load(Ordering::Relaxed),
            self.total.load(Ordering::Relaxed),
        )
    }
}

/// Renders scenes on its own pool of worker threads.
pub struct Renderer {
    pool: exec::Pool,
    four_wide: bool,
}

/// One object made ready for the raster and shading passes.
struct Prepared<'a> {
    object: &'a Object,
    mesh: Cow<'a, Mesh>,
    transforms: ObjectTransforms,
    vb: VertexBuffer,
    /// Index of the object's first material in [`Frame::materials`].
    material_base: u32,
    /// Constant shading: per polygon, the front and (two-sided) back lighting.
    flat: [Vec<Lit>; 2],
    /// The viewer in object space (for two-part mappings).
    eye: ObjectEye,
}

/// Everything the shading pass reads.
struct Frame<'a> {
    objects: Vec<Prepared<'a>>,
    viewer: Viewer,
    lights: LightSet,
    /// Every object's materials, one table for the shading batch.
    materials: Vec<&'a Material>,
    /// Per material: what the pixel pass does beyond the lighting.
    extras: Vec<Extras>,
    /// Per material: the environment it reflects, resolved (a given map or
    /// one made from the scene).
    envs: Vec<Option<Arc<Environment>>>,
    /// The background's view rays, when an environment is drawn behind.
    background: Option<BackgroundRays>,
    /// [`Renderer::with_four_wide`].
    four_wide: bool,
}

/// What a material asks of the pixel pass beyond the lighting model.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Extras {
    /// A diffuse or specular texture.
    textured: bool,
    /// Which of the two maps it has (the other's colour is 1 and is not
    /// read: 1 · x = x, bit for bit).
    diffuse_map: bool,
    specular_map: bool,
    /// A bump or normal map (Phong shading only).
    perturbed: bool,
    /// An environment reflection.
    reflective: bool,
}

impl Extras {
    fn of(m: &Material, shading: Shading) -> Extras {
        Extras {
            textured: m.diffuse_map.is_some() || m.specular_map.is_some(),
            diffuse_map: m.diffuse_map.is_some(),
            specular_map: m.specular_map.is_some(),
            perturbed: shading == Shading::Phong && (m.bump.is_some() || m.normal_map.is_some()),
            reflective: m.reflection.is_some(),
        }
    }

    fn any(&self) -> bool {
        self.textured || self.perturbed || self.reflective
    }
}

/// The camera's view ray through each pixel, for an environment background.
struct BackgroundRays {
    env: Arc<Environment>,
    /// Ray of pixel (x, y): `origin + x·dx + y·dy` (not unit); its screen
    /// derivatives are dx and dy.
    origin: Vec3,
    dx: Vec3,
    dy: Vec3,
}

impl BackgroundRays {
    fn new(scene: &Scene, env: Arc<Environment>) -> BackgroundRays {
        let cam = &scene.camera;
        let (w, h) = (scene.settings.width as f32, scene.settings.height as f32);
        let f = (cam.target - cam.eye).normalize_or_zero();
        let right = f.cross(cam.up).normalize_or_zero();
        let up = right.cross(f);
        match cam.projection {
            Projection::Perspective { fov_y_deg } => {
                let ty = (fov_y_deg.to_radians() * 0.5).tan();
                let tx = ty * w / h;
                // ndc x = 2(x + ½)/W − 1, ndc y = 1 − 2(y + ½)/H.
                BackgroundRays {
                    env,
                    origin: f + right * (tx * (1.0 / w - 1.0)) + up * (ty * (1.0 - 1.0 / h)),
                    dx: right * (2.0 * tx / w),
                    dy: -up * (2.0 * ty / h),
                }
            }
            Projection::Orthographic { .. } => BackgroundRays {
                env,
                origin: f,
                dx: Vec3::ZERO,
                dy: Vec3::ZERO,
            },
        }
    }

    #[inline]
    fn color(&self, x: u32, y: u32) -> [f32; 4] {
        let d = self.origin + self.dx * x as f32 + self.dy * y as f32;
        let s = crate::texture::Sampler {
            wrap_v: crate::texture::Wrap::Clamp,
            ..Default::default()
        };
        match self.env.sample(&s, d, self.dx, self.dy) {
            Some(c) => [c.x, c.y, c.z, 1.0],
            None => [0.0, 0.0, 0.0, 1.0],
        }
    }
}

impl Renderer {
    /// A renderer with `threads` workers (0 = one per core).
    pub fn new(threads: usize) -> Result<Renderer> {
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
        self.pool
            .install(|| render_frame(scene, frame, progress, self.four_wide))
    }
}

fn render_frame(
    scene: &Scene,
    frame: &mut Framebuffer,
    progress: &Progress,
    four_wide: bool,
) -> Result<()> {
    let s = &scene.settings;
    let background = s.background;
    let total: usize = scene.objects.iter().map(|o| o.mesh.triangles.len()).sum();
    crate::limits::check_triangle_count(total)?;
    for o in &scene.objects {
        if o.materials.is_empty() {
            return Err(Error::Invalid {
                what: "object",
                message: format!("object '{}' has no material", o.name),
            });
        }
        o.mesh.validate()?;
    }

    // 0. Environment maps made from the scene, per object (conventions §10).
    let made = scene_maps(scene, four_wide)?;

    let t0 = Stopwatch::start();
    // 1. Prepare: matrices, the vertex stage, per-polygon colours.
    let cam = &scene.camera;
    let clip_from_world =
        cam.clip_from_view(s.width as f32 / s.height as f32) * cam.view_from_world();
    let viewer = match cam.projection {
        Projection::Perspective { .. } => Viewer::At(cam.eye),
        Projection::Orthographic { .. } => {
            Viewer::Towards((cam.eye - cam.target).normalize_or_zero())
        }
    };
    let lights = LightSet::new(&scene.lights);
    let objects: Vec<Prepared> = scene
        .objects
        .iter()
        .map(|object| {
            // A mesh without normals gets the lecture's averaged normals.
            let mesh = if object.mesh.normals.is_empty() && object.shading != Shading::Constant {
                Cow::Owned(normals::apply(
                    &object.mesh,
                    NormalOptions {
                        source: NormalSource::Average,
                        crease_deg: None,
                    },
                ))
            } else {
                Cow::Borrowed(&*object.mesh)
            };
            // Normal maps (and per-texel bump slopes) want smooth per-vertex
            // tangents: MikkTSpace's, made here when the mesh has none (once
            // per frame; a mesh that carries them skips this).
            let wants_tangents = object.shading == Shading::Phong
                && object.materials.iter().any(|m| {
                    m.normal_map.is_some()
                        || m.bump.as_ref().is_some_and(|b| {
                            b.space == crate::model::BumpSpace::Texel
                                && b.map.coords == crate::model::TexCoords::Uv
                        })
                });
            let mesh = if wants_tangents && mesh.tangents.is_empty() {
                match crate::geometry::tangents::mikktspace(&mesh) {
                    Some(t) => {
                        let mut m = mesh.into_owned();
                        m.tangents = t;
                        Cow::Owned(m)
                    }
                    None => mesh,
                }
            } else {
                mesh
            };
            let transforms = ObjectTransforms::new(object.world_from_object, clip_from_world);
            let vb = vertex::run_mesh(object, &mesh, &transforms, &viewer, &lights);
            let object_from_world = object.world_from_object.inverse();
            let eye = match viewer {
                Viewer::At(e) => ObjectEye::At(object_from_world.transform_point3(e)),
                Viewer::Towards(d) => {
                    ObjectEye::Towards(object_from_world.transform_vector3(d).normalize_or_zero())
                }
            };
            let mut p = Prepared {
                object,
                mesh,
                transforms,
                vb,
                material_base: 0,
                flat: [Vec::new(), Vec::new()],
                eye,
            };
            if object.shading == Shading::Constant {
                p.flat = flat_colors(&p, &viewer, &lights);
            }
            p
        })
        .collect();
    let mut objects = objects;
    let mut materials = Vec::new();
    for p in &mut objects {
        p.material_base = materials.len() as u32;
        materials.extend(p.object.materials.iter());
    }
    let mut extras = Vec::with_capacity(materials.len());
    let mut envs = Vec::with_capacity(materials.len());
    for (oi, p) in objects.iter().enumerate() {
        for m in &p.object.materials {
            extras.push(Extras::of(m, p.object.shading));
            envs.push(m.reflection.as_ref().and_then(|r| match &r.source {
                EnvSource::Map(e) => Some(e.clone()),
                EnvSource::Scene { .. } => made[oi].clone(),
            }));
        }
    }
    let fr = Frame {
        objects,
        viewer,
        lights,
        materials,
        extras,
        envs,
        background: s.environment.clone().map(|e| BackgroundRays::new(scene, e)),
        four_wide,
    };

    let t1 = Stopwatch::start();
    // 2. Setup and binning, in fixed chunks of each object's triangles.
    let tiles = Tiles::new(s.width, s.height);
    let vp = Viewport::new(s.width, s.height);
    let mut work: Vec<(usize, usize, usize)> = Vec::new();
    for (oi, p) in fr.objects.iter().enumerate() {
        let n = p.mesh.triangles.len();
        for start in (0..n).step_by(CHUNK_TRIS) {
            work.push((oi, start, (start + CHUNK_TRIS).min(n)));
        }
    }
    let chunks: Vec<Chunk> = exec::map(&work, |&(oi, start, end)| {
        let p = &fr.objects[oi];
        let mode = SetupMode {
            cull: p.object.cull,
            interpolation: p.object.interpolation,
        };
        let v = &p.vb.vertices;
        let mut out = Vec::with_capacity(end - start);
        for t in start..end {
            let [a, b, c] = p.mesh.triangles[t];
            let clip = [v[a as usize].clip, v[b as usize].clip, v[c as usize].clip];
            if p.object.shading == Shading::Constant {
                // Constant shading's colour travels with the triangle.
                let poly = p.mesh.triangle_polygon[t] as usize;
                raster::setup_triangle(&vp, mode, clip, oi as u32, t as u32, &mut |mut r| {
                    r.color = p.flat[r.back as usize][poly].total().to_array();
                    out.push(r)
                });
            } else {
                raster::setup_triangle(&vp, mode, clip, oi as u32, t as u32, &mut |r| out.push(r));
            }
        }
        Chunk::bin(out, &tiles)
    });

    let t2 = Stopwatch::start();
    // 3. Per tile: visibility, then shading.
    progress
        .total
        .store(tiles.count() as u64, Ordering::Relaxed);
    let out = SharedFrame {
        color: frame.color.as_mut_ptr(),
        depth: frame.depth.as_mut_ptr(),
        width: s.width as usize,
    };
    exec::for_each_with(tiles.count(), TileScratch::new, |scratch, t| {
        let rect = tiles.rect(t);
        raster_tile(&chunks, t, rect, scratch);
        shade_tile(&fr, &chunks, rect, scratch, background);
        // SAFETY: tiles are disjoint, so this task is the only one touching `rect`.
        unsafe { out.write_tile(rect, &scratch.color, &scratch.depth) };
        progress.done.fetch_add(1, Ordering::Relaxed);
    });
    let t3 = Stopwatch::start();
    progress
        .prepare_ns
        .store(t0.ns_until(t1), Ordering::Relaxed);
    progress.setup_ns.store(t1.ns_until(t2), Ordering::Relaxed);
    progress.tiles_ns.store(t2.ns_until(t3), Ordering::Relaxed);
    progress.raster_triangles.store(
        chunks.iter().map(|c| c.tris.len() as u64).sum(),
        Ordering::Relaxed,
    );
    Ok(())
}

const TILE_PIXELS: usize = (TILE * TILE) as usize;

/// A worker's buffers for one tile at a time, reused from tile to tile.
struct TileScratch {
    depth: Vec<f32>,
    ids: Vec<u32>,
    color: Vec<[f32; 4]>,
    /// Per pixel of a textured run: the diffuse and specular texture colours.
    tex_kd: Vec<Vec3>,
    tex_ks: Vec<Vec3>,
    /// Per pixel of a reflective run: the environment colour.
    env: Vec<Vec3>,
    batch: Batch,
    /// Texture lookups of Phong pixels waiting for a full group of four:
    /// the diffuse map's, then the specular map's.
    queues: [TexQueue; 2],
    /// Environment lookups of Phong pixels waiting for a full group of four.
    env_queue: EnvQueue,
}

impl TileScratch {
    fn new() -> TileScratch {
        TileScratch {
            depth: vec![1.0; TILE_PIXELS + raster::TILE_SLACK],
            ids: vec![NO_TRIANGLE; TILE_PIXELS + raster::TILE_SLACK],
            color: vec![[0.0; 4]; TILE_PIXELS],
            tex_kd: vec![Vec3::ONE; TILE_PIXELS],
            tex_ks: vec![Vec3::ONE; TILE_PIXELS],
            env: vec![Vec3::ZERO; TILE_PIXELS],
            batch: Batch::with_capacity(TILE_PIXELS + 4),
            queues: [TexQueue::new(), TexQueue::new()],
            env_queue: EnvQueue::new(),
        }
    }
}

/// Lookups of a tile's Phong pixels that wait for full groups of four (a
/// run of a 100k-triangle mesh is a few pixels long, so run by run most
/// lanes would be wasted). Phong pixels are shaded after the whole tile is
/// walked, so their texture and environment colours may wait; constant and
/// Gouraud pixels are finished in the walk and are looked up run by run.
/// Every lookup's bits are those of the pixel alone: lanes do not interact.
///
/// Entries `0..n`: tile pixel `target[e]`, its inputs in `cols[c][e]`. Each
/// push stores four lanes at `n` and advances `n` by the valid ones; the
/// columns have three lanes of slack past a full tile, and what lies past
/// `n` (lanes of other pixels, or zeros) is looked up with the last group
/// and not written.
struct LaneQueue<const N: usize> {
    /// What is queued: the material, and whether it is its specular map.
    key: Option<(u32, bool)>,
    n: usize,
    target: Vec<u32>,
    cols: [Vec<f32>; N],
}

/// The uv lookups ([`texturing::sample_lanes`]): u, v, ∂u/∂x, ∂v/∂x,
/// ∂u/∂y, ∂v/∂y.
type TexQueue = LaneQueue<6>;

/// The environment lookups of reflections ([`Environment::sample4`]): the
/// mirror direction r₀ and its derivatives ∂r/∂x, ∂r/∂y, x, y and z of
/// each, computed per run.
type EnvQueue = LaneQueue<9>;

impl<const N: usize> LaneQueue<N> {
    fn new() -> Self {
        let len = TILE_PIXELS + 4;
        LaneQueue {
            key: None,
            n: 0,
            target: vec![0; len],
            cols: std::array::from_fn(|_| vec![0.0; len]),
        }
    }

    /// Queues lanes `0..count` (count ≤ 4) of `lanes`, the tile pixels
    /// `first, first + 1, …`.
    #[inline(always)]
    fn push(&mut self, lanes: [[f32; 4]; N], count: usize, first: u32) {
        let n = self.n;
        for (dst, src) in self.cols.iter_mut().zip(lanes) {
            dst[n..n + 4].copy_from_slice(&src);
        }
        self.target[n..n + 4].copy_from_slice(&[first, first + 1, first + 2, first + 3]);
        self.n = n + count;
    }

    /// Lanes `g..g + 4` of column `c`.
    #[inline(always)]
    fn lanes(&self, c: usize, g: usize) -> [f32; 4] {
        self.cols[c][g..g + 4].try_into().expect("four lanes")
    }

    /// Writes group `g`'s results into `out` at the queued pixels (the valid
    /// lanes only).
    #[inline(always)]
    fn write<R>(&self, g: usize, results: [R; 4], out: &mut [Vec3], f: impl Fn(&R) -> Vec3) {
        for (l, r) in results.iter().enumerate().take(self.n - g) {
            out[self.target[g + l] as usize] = f(r);
        }
    }
}

impl TexQueue {
    /// Looks up every queued pixel into `kd` or `ks` and empties the queue.
    fn flush(&mut self, materials: &[&Material], kd: &mut [Vec3], ks: &mut [Vec3]) {
        let Some((material, specular)) = self.key.take() else {
            return;
        };
        let m = materials[material as usize];
        let (map, out) = if specular {
            (m.specular_map.as_ref(), ks)
        } else {
            (m.diffuse_map.as_ref(), kd)
        };
        let map = map.expect("queued map");
        // λ of every group first, into the ∂u/∂x column (read before it is
        // overwritten): the level-of-detail arithmetic is a long chain, and
        // a loop of it alone overlaps the groups.
        let tex = &map.texture;
        for g in (0..self.n).step_by(4) {
            let l = crate::texture::lod4(
                (self.lanes(2, g), self.lanes(3, g)),
                (self.lanes(4, g), self.lanes(5, g)),
                tex.width(),
                tex.height(),
                map.sampler.lod_bias,
            );
            self.cols[2][g..g + 4].copy_from_slice(&l);
        }
        for g in (0..self.n).step_by(4) {
            let c = tex.sample4(
                &map.sampler,
                self.lanes(0, g),
                self.lanes(1, g),
                self.lanes(2, g),
            );
            self.write(g, c, out, |c| Vec3::new(c[0], c[1], c[2]));
        }
        self.n = 0;
    }
}

impl EnvQueue {
    /// Looks up every queued pixel into `out` and empties the queue.
    fn flush(&mut self, fr: &Frame, out: &mut [Vec3]) {
        let Some((material, _)) = self.key.take() else {
            return;
        };
        let m = fr.materials[material as usize];
        let (Some(r), Some(env)) = (m.reflection.as_ref(), fr.envs[material as usize].as_deref())
        else {
            // Not queued by `reflect_run`, which needs both.
            self.n = 0;
            return;
        };
        for g in (0..self.n).step_by(4) {
            let v = |c: usize| [self.lanes(c, g), self.lanes(c + 1, g), self.lanes(c + 2, g)];
            let c = env.sample4(&r.sampler, &v(0), &v(3), &v(6));
            self.write(g, c, out, |c| c.unwrap_or(m.miss_color));
        }
        self.n = 0;
    }
}

/// Rasterises every triangle binned to tile `t`, in primitive order, into the
/// tile's depth and visibility buffers (row stride [`TILE`]).
#[inline(never)]
fn raster_tile(
    chunks: &[Chunk],
    t: usize,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    sc: &mut TileScratch,
) {
    sc.depth.fill(1.0);
    sc.ids.fill(NO_TRIANGLE);
    let (depth, ids) = (&mut sc.depth[..], &mut sc.ids[..]);
    let rect = (x0 as i32, y0 as i32, x1 as i32, y1 as i32);
    for (c, chunk) in chunks.iter().enumerate() {
        for &l in chunk.in_tile(t) {
            raster::depth_test(
                &chunk.tris[l as usize],
                rect,
                depth,
                ids,
                raster::vis_id(c, l),
            );
        }
    }
}

/// Turns the tile's visibility buffer into colour: constant and Gouraud
/// pixels directly, Phong pixels through the eight-wide batch.
#[inline(never)]
fn shade_tile(
    fr: &Frame,
    chunks: &[Chunk],
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    sc: &mut TileScratch,
    background: [f32; 4],
) {
    sc.batch.clear();
    // Whether any pixel of the tile has texture or environment colours.
    let mut tile_extras = false;
    for y in y0..y1 {
        let row = ((y - y0) * TILE) as usize;
        let mut x = x0;
        while x < x1 {
            let i = row + (x - x0) as usize;
            let id = sc.ids[i];
            // The run of pixels showing the same triangle.
            let run = i..run_end(&sc.ids[..row + (x1 - x0) as usize], i);
            let end = x + run.len() as u32;
            if id == NO_TRIANGLE {
                match &fr.background {
                    None => sc.color[run].fill(background),
                    Some(b) => {
                        for (k, i) in run.enumerate() {
                            sc.color[i] = b.color(x + k as u32, y);
                        }
                    }
                }
                x = end;
                continue;
            }
            let tri = raster::lookup(chunks, id);
            let p = &fr.objects[tri.object as usize];
            let fy = (y as i32 - tri.y0) as f32;
            let fx0 = (x as i32 - tri.x0) as f32;
            let vi = p.mesh.triangles[tri.triangle as usize];
            let slot = p.mesh.triangle_material[tri.triangle as usize] as usize;
            let material = p.material_base + slot.min(p.object.materials.len() - 1) as u32;
            let extras = fr.extras[material as usize];
            tile_extras |= extras.any();
            let m = fr.materials[material as usize];
            if extras.textured {
                texture_run(
                    fr.four_wide,
                    &fr.materials,
                    p,
                    material,
                    tri,
                    vi,
                    (fx0, fy),
                    run.clone(),
                    sc,
                );
            }
            if extras.perturbed || extras.reflective {
                // Per pixel: the (perturbed) normal, the environment, and
                // for Phong the batch entry.
                surface_run(fr, p, m, material, tri, vi, (fx0, fy), run.clone(), sc);
                if p.object.shading == Shading::Phong {
                    x = end;
                    continue;
                }
            }
            match p.object.shading {
                Shading::Constant if extras.any() => {
                    let lit = p.flat[tri.back as usize]
                        [p.mesh.triangle_polygon[tri.triangle as usize] as usize];
                    for i in run {
                        let c = finish(m, extras, &sc.maps(), i, lit);
                        sc.color[i] = [c.x, c.y, c.z, 1.0];
                    }
                }
                Shading::Constant => {
                    let [r, g, b] = tri.color;
                    sc.color[run].fill([r, g, b, 1.0]);
                }
                Shading::Gouraud => {
                    let lit = if tri.back {
                        &p.vb.lit_back
                    } else {
                        &p.vb.lit_front
                    };
                    let start = run.start;
                    let len = run.len();
                    if extras.any() {
                        let d = vi.map(|i| lit[i as usize].diffuse);
                        let s = vi.map(|i| lit[i as usize].specular);
                        let mut halves = [Lit::default(); 4];
                        for_run(tri, fx0, fy, len, |k, b| {
                            let d = interpolate4(&d, &b);
                            let s = interpolate4(&s, &b);
                            for (l, h) in halves.iter_mut().enumerate() {
                                h.diffuse = Vec3::new(d[0][l], d[1][l], d[2][l]);
                                h.specular = Vec3::new(s[0][l], s[1][l], s[2][l]);
                            }
                            for (l, h) in halves.iter().enumerate().take(len - k) {
                                let i = start + k + l;
                                let c = finish(m, extras, &sc.maps(), i, *h);
                                sc.color[i] = [c.x, c.y, c.z, 1.0];
                            }
                        });
                    } else {
                        let out = &mut sc.color[run];
                        let c = vi.map(|i| lit[i as usize].total());
                        for_run(tri, fx0, fy, len, |k, b| {
                            let rgb = interpolate4(&c, &b);
                            for (l, px) in out[k..].iter_mut().take(4).enumerate() {
                                *px = [rgb[0][l], rgb[1][l], rgb[2][l], 1.0];
                            }
                        });
                    }
                }
                Shading::Phong => {
                    let v = &p.vb.vertices;
                    let flip = if tri.back { -1.0 } else { 1.0 };
                    let pos = vi.map(|i| v[i as usize].world);
                    let nrm = vi.map(|i| v[i as usize].normal * flip);
                    let first = run.start as u32;
                    let len = run.len();
                    let batch = &mut sc.batch;
                    for_run(tri, fx0, fy, len, |k, b| {
                        let wp = interpolate4(&pos, &b);
                        let n = interpolate4(&nrm, &b);
                        batch.push4(&wp, &n, (len - k).min(4), material, first + k as u32);
                    });
                }
            }
            x = end;
        }
    }
    for q in &mut sc.queues {
        q.flush(&fr.materials, &mut sc.tex_kd, &mut sc.tex_ks);
    }
    sc.env_queue.flush(fr, &mut sc.env);
    if !sc.batch.is_empty() && !tile_extras {
        let color = &mut sc.color;
        batch::shade(
            &sc.batch,
            &fr.materials,
            &fr.viewer,
            &fr.lights,
            |target, _, lit| {
                let rgb = lit.total();
                color[target as usize] = [rgb.x, rgb.y, rgb.z, 1.0];
            },
        );
    } else if !sc.batch.is_empty() {
        // Disjoint borrows: the closure writes `color` and reads the rest.
        let (batch, color) = (&sc.batch, &mut sc.color);
        let maps = Maps {
            kd: &sc.tex_kd,
            ks: &sc.tex_ks,
            env: &sc.env,
        };
        batch::shade(
            batch,
            &fr.materials,
            &fr.viewer,
            &fr.lights,
            |target, material, lit| {
                let t = target as usize;
                let extras = fr.extras[material as usize];
                let rgb = if extras.any() {
                    finish(fr.materials[material as usize], extras, &maps, t, lit)
                } else {
                    lit.total()
                };
                color[t] = [rgb.x, rgb.y, rgb.z, 1.0];
            },
        );
    }
}

/// The per-pixel texture and environment colours of a tile.
struct Maps<'a> {
    kd: &'a [Vec3],
    ks: &'a [Vec3],
    env: &'a [Vec3],
}

impl TileScratch {
    fn maps(&self) -> Maps<'_> {
        Maps {
            kd: &self.tex_kd,
            ks: &self.tex_ks,
            env: &self.env,
        }
    }
}

/// Largest face side of an environment map made from the scene: six
/// 2048² faces with their mip chains hold about 540 MB of f32 texels.
pub const MAX_SCENE_MAP_FACE: u32 = 2048;

/// Environment maps made from the scene (conventions §10), one per object whose
/// materials reflect [`EnvSource::Scene`]: six 90° square views from the
/// centre of the object's bounds, without the object, into a cube map.
/// With `bounces` = b > 1 this repeats b times, each round's views seeing
/// the other objects' maps of the round before (the first round sees them
/// without reflections).
fn scene_maps(scene: &Scene, four_wide: bool) -> Result<Vec<Option<Arc<Environment>>>> {
    let n = scene.objects.len();
    let wants: Vec<Option<u32>> = scene
        .objects
        .iter()
        .map(|o| {
            o.materials
                .iter()
                .find_map(|m| match m.reflection.as_ref()?.source {
                    EnvSource::Scene { face_size } => Some(face_size),
                    EnvSource::Map(_) => None,
                })
        })
        .collect();
    let mut maps: Vec<Option<Arc<Environment>>> = vec![None; n];
    if wants.iter().all(Option::is_none) {
        return Ok(maps);
    }
    for (o, w) in scene.objects.iter().zip(&wants) {
        if let Some(size) = *w {
            if size == 0 || size > MAX_SCENE_MAP_FACE {
                return Err(Error::Invalid {
                    what: "environment",
                    message: format!(
                        "object '{}': a scene-made environment map's face size must be 1 to {MAX_SCENE_MAP_FACE}, not {size}",
                        o.name
                    ),
                });
            }
        }
    }
    for _ in 0..scene.settings.bounces.max(1) {
        let mut next: Vec<Option<Arc<Environment>>> = vec![None; n];
        for (i, want) in wants.iter().enumerate() {
            let Some(size) = *want else { continue };
            // The scene without object i; the others reflect last round's maps.
            let objects: Vec<Object> = scene
                .objects
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(j, o)| {
                    let mut o = o.clone();
                    for m in &mut o.materials {
                        if let Some(r) = &mut m.reflection {
                            if let EnvSource::Scene { .. } = r.source {
                                match &maps[j] {
                                    Some(e) => r.source = EnvSource::Map(e.clone()),
                                    None => m.reflection = None,
                                }
                            }
                        }
                    }
                    o
                })
                .collect();
            let o = &scene.objects[i];
            let (lo, hi) = o.mesh.bounds().unwrap_or((Vec3::ZERO, Vec3::ZERO));
            let centre = o.world_from_object.transform_point3((lo + hi) * 0.5);
            let sub = Scene {
                settings: crate::model::RenderSettings {
                    width: size,
                    height: size,
                    bounces: 1,
                    ..scene.settings.clone()
                },
                camera: scene.camera,
                lights: scene.lights.clone(),
                objects,
            };
            next[i] = Some(Arc::new(Environment::Cube(cube_of(
                &sub, centre, four_wide,
            )?)));
        }
        maps = next;
    }
    Ok(maps)
}

/// The six faces of a cube map seen from `centre` in `scene` (its camera's
/// near and far planes, its size as the face size), in OpenGL order and
/// orientation.
#[cfg(any(test, feature = "testing"))]
pub fn render_cube(scene: &Scene, centre: Vec3) -> Result<crate::texture::env::CubeMap> {
    cube_of(scene, centre, true)
}

/// [`render_cube`] with the four-pixel paths on or off.
fn cube_of(scene: &Scene, centre: Vec3, four_wide: bool) -> Result<crate::texture::env::CubeMap> {
    use crate::texture::env::{face_direction, CubeMap};
    let size = scene.settings.width;
    let mut faces = Vec::with_capacity(6);
    for f in 0..6 {
        // A face looks at its centre; texel columns run along ∂dir/∂sc and
        // rows down along ∂dir/∂tc. A right-handed camera with up = −∂dir/∂tc
        // sees the face mirrored left to right (the GL cube-map frame is
        // left-handed), so the columns are flipped after rendering.
        let forward = face_direction(f, 0.0, 0.0).as_vec3();
        let down = (face_direction(f, 0.0, 1.0) - face_direction(f, 0.0, 0.0)).as_vec3();
        let mut sub = scene.clone();
        sub.camera = crate::model::Camera {
            eye: centre,
            target: centre + forward,
            up: -down,
            projection: Projection::Perspective { fov_y_deg: 90.0 },
            near: (scene.camera.near * 0.1).max(1e-5),
            far: scene.camera.far,
        };
        let mut fb = Framebuffer::new(size, size, scene.settings.background)?;
        render_frame(&sub, &mut fb, &Progress::default(), four_wide)?;
        let n = size as usize;
        let mut data = Vec::with_capacity(n * n * 4);
        for j in 0..n {
            for i in 0..n {
                let [r, g, b, _] = fb.color[j * n + (n - 1 - i)];
                data.extend_from_slice(&[r, g, b, 1.0]);
            }
        }
        faces.push(crate::texture::Texture::from_rgba_f32(size, size, &data)?);
    }
    CubeMap::new(faces.try_into().expect("six faces"))
}

/// The colour of pixel `i` of the tile from its lighting halves and the
/// run's texture and environment colours (conventions §5, §10).
#[inline]
fn finish(m: &Material, extras: Extras, sc: &Maps, i: usize, lit: Lit) -> Vec3 {
    let c = if extras.textured {
        let d = if extras.diffuse_map {
            sc.kd[i] * lit.diffuse
        } else {
            lit.diffuse
        };
        let s = if extras.specular_map {
            sc.ks[i] * lit.specular
        } else {
            lit.specular
        };
        d + s
    } else {
        lit.total()
    };
    match (&m.reflection, extras.reflective) {
        (Some(r), true) => {
            let (e, rho) = (sc.env[i], r.reflectivity);
            match r.combine {
                EnvCombine::Add => c + rho * e,
                EnvCombine::Mix => (Vec3::ONE - rho) * c + rho * e,
                EnvCombine::Multiply => c * ((Vec3::ONE - rho) + rho * e),
            }
        }
        _ => c,
    }
}

/// The triangle in world space for per-pixel normals and reflections.
fn world_tri(p: &Prepared, tri: &RasterTri, vi: [u32; 3]) -> WorldTri {
    let v = &p.vb.vertices;
    let flip = if tri.back { -1.0 } else { 1.0 };
    let linear = Mat3::from_mat4(p.transforms.world_from_object);
    let t = (!p.mesh.tangents.is_empty()).then(|| {
        let hand = if linear.determinant() < 0.0 {
            -1.0
        } else {
            1.0
        };
        vi.map(|i| {
            let t = p.mesh.tangents[i as usize];
            (linear * t.truncate()).extend(t.w * hand)
        })
    });
    WorldTri {
        p: vi.map(|i| v[i as usize].world),
        n: vi.map(|i| v[i as usize].normal * flip),
        t,
        linear,
    }
}

/// The texture coordinates of a triangle's vertices (zero without any).
#[inline]
fn mesh_uvs(mesh: &Mesh, vi: [u32; 3]) -> [Vec2; 3] {
    if mesh.uvs.is_empty() {
        [Vec2::ZERO; 3]
    } else {
        vi.map(|i| mesh.uvs[i as usize])
    }
}

/// The object-space vertices of a triangle for texture coordinates.
fn tri_vertices(mesh: &Mesh, vi: [u32; 3]) -> TriVertices {
    let pos = vi.map(|i| mesh.positions[i as usize]);
    let n = if mesh.normals.is_empty() {
        [(pos[1] - pos[0]).cross(pos[2] - pos[0]).normalize_or_zero(); 3]
    } else {
        vi.map(|i| mesh.normals[i as usize])
    };
    TriVertices {
        p: pos,
        n,
        uv: mesh_uvs(mesh, vi),
    }
}

/// Per pixel of a run whose material perturbs the normal or reflects:
/// the shading normal (bump and normal maps, Phong only), the environment
/// colour into `sc.env`, and for Phong the pixel's entry in the batch.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn surface_run(
    fr: &Frame,
    p: &Prepared,
    m: &Material,
    material: u32,
    tri: &RasterTri,
    vi: [u32; 3],
    (fx0, fy): (f32, f32),
    run: std::ops::Range<usize>,
    sc: &mut TileScratch,
) {
    let extras = fr.extras[material as usize];
    let w = world_tri(p, tri, vi);
    if fr.four_wide
        && p.object.shading == Shading::Phong
        && !extras.reflective
        && m.normal_map.is_none()
    {
        if let Some(b) = m.bump.as_ref().filter(|b| texturing::four_wide(&b.map)) {
            bump_run(p, b, material, tri, vi, &w, (fx0, fy), run, sc);
            return;
        }
    }
    if fr.four_wide
        && p.object.shading == Shading::Phong
        && extras.reflective
        && !extras.perturbed
        && m.reflection.is_some()
        && fr.envs[material as usize].is_some()
    {
        reflect_run(fr, material, tri, &w, (fx0, fy), run, sc);
        return;
    }
    let obj = tri_vertices(&p.mesh, vi);
    let env = fr.envs[material as usize].as_deref();
    // Constant shading reflects in the polygon's own normal.
    let face_normal = (p.object.shading == Shading::Constant).then(|| {
        let poly = p.mesh.polygons[p.mesh.triangle_polygon[tri.triangle as usize] as usize];
        let flip = if tri.back { -1.0 } else { 1.0 };
        p.transforms.world_from_object_normal * poly.normal * flip
    });
    let first = run.start;
    for (k, i) in run.enumerate() {
        let px = PixelPlanes::at(tri, fx0 + k as f32, fy);
        let pos = texturing::interpolate_exact(&w.p, &px);
        let mut n = face_normal.unwrap_or_else(|| texturing::interpolate_exact(&w.n, &px));
        if extras.perturbed {
            n = texturing::perturbed_normal(
                m.bump.as_ref(),
                m.normal_map.as_ref(),
                &obj,
                &w,
                &px,
                p.eye,
                n,
            );
        }
        if extras.reflective {
            let r = m.reflection.as_ref().expect("reflective");
            let (dp, dn) = texturing::world_derivatives(&w, &px);
            let dn = if face_normal.is_some() {
                (Vec3::ZERO, Vec3::ZERO)
            } else {
                dn
            };
            sc.env[i] = env
                .and_then(|e| texturing::reflected(e, &r.sampler, &fr.viewer, pos, n, dp, dn))
                .unwrap_or(m.miss_color);
        }
        if p.object.shading == Shading::Phong {
            sc.batch.push(pos, n, material, (first + k) as u32);
        }
    }
}

/// [`surface_run`] for a Phong run whose only per-pixel normal change is a
/// uv-mapped bump map: four pixels at a time ([`texturing::bumped_lanes`],
/// the same bits as the pixel-by-pixel path), into the batch.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn bump_run(
    p: &Prepared,
    b: &crate::model::BumpMap,
    material: u32,
    tri: &RasterTri,
    vi: [u32; 3],
    w: &WorldTri,
    (fx0, fy): (f32, f32),
    run: std::ops::Range<usize>,
    sc: &mut TileScratch,
) {
    // A uv-mapped bump map reads the uvs alone (and P_u, P_v per triangle).
    let obj = TriVertices {
        p: [Vec3::ZERO; 3],
        n: [Vec3::ZERO; 3],
        uv: mesh_uvs(&p.mesh, vi),
    };
    // P_u, P_v: for Blinn's displacement, or as the tangent without mesh
    // tangents (`bumped_lanes` reads it in no other case).
    let frame = if b.space == crate::model::BumpSpace::Surface || w.t.is_none() {
        texturing::uv_frame(&b.map, &obj, w)
    } else {
        None
    };
    let rot = texturing::rotation(&b.map);
    let (first, len) = (run.start as u32, run.len());
    let batch = &mut sc.batch;
    for_run_planes(tri, fx0, fy, len, |k, q, s| {
        let beta = [q[0] * s, q[1] * s, q[2] * s];
        let pos = interpolate4(&w.p, &beta);
        let n = interpolate4(&w.n, &beta);
        let n = texturing::bumped_lanes(b, rot, &obj, w, tri, frame, (q, s), n);
        batch.push4(&pos, &n, (len - k).min(4), material, first + k as u32);
    });
}

/// [`surface_run`] for a Phong run that reflects its environment with the
/// interpolated normal: four pixels at a time
/// ([`texturing::reflected_lanes`]), the mirror directions into the tile's
/// [`EnvQueue`] (looked up by [`Environment::sample4`] in full groups when
/// the tile is walked; the same bits as the pixel-by-pixel path), the
/// pixels into the batch.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn reflect_run(
    fr: &Frame,
    material: u32,
    tri: &RasterTri,
    w: &WorldTri,
    (fx0, fy): (f32, f32),
    run: std::ops::Range<usize>,
    sc: &mut TileScratch,
) {
    let (first, len) = (run.start, run.len());
    if sc.env_queue.key != Some((material, false)) {
        sc.env_queue.flush(fr, &mut sc.env);
        sc.env_queue.key = Some((material, false));
    }
    let (batch, queue) = (&mut sc.batch, &mut sc.env_queue);
    let sums = texturing::MirrorSums::new(w, tri);
    for_run_planes(tri, fx0, fy, len, |k, q, s| {
        let beta = [q[0] * s, q[1] * s, q[2] * s];
        let pos = interpolate4(&w.p, &beta);
        let n = interpolate4(&w.n, &beta);
        let [r, rx, ry] = texturing::reflected_lanes(&fr.viewer, &sums, s, pos, n);
        let count = (len - k).min(4);
        let lanes = [r[0], r[1], r[2], rx[0], rx[1], rx[2], ry[0], ry[1], ry[2]];
        queue.push(lanes, count, (first + k) as u32);
        batch.push4(&pos, &n, count, material, (first + k) as u32);
    });
}

/// The texture colours of the run `run` of tile pixels showing `tri`,
/// starting at offset `(fx0, fy)` from its origin: the diffuse map into
/// `sc.tex_kd`, the specular map into `sc.tex_ks` (nothing where the material has
/// no such map). Uv-mapped maps go four pixels at a time — for Phong
/// objects through the tile's queue, so the lookups fill whole groups —
/// others pixel by pixel; every pixel gets the bits of
/// [`texturing::sample`].
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn texture_run(
    four_wide: bool,
    materials: &[&Material],
    p: &Prepared,
    material: u32,
    tri: &RasterTri,
    vi: [u32; 3],
    (fx0, fy): (f32, f32),
    run: std::ops::Range<usize>,
    sc: &mut TileScratch,
) {
    let m = materials[material as usize];
    // Positions and normals only for two-part maps (made on first use).
    let uv_only = TriVertices {
        p: [Vec3::ZERO; 3],
        n: [Vec3::ZERO; 3],
        uv: mesh_uvs(&p.mesh, vi),
    };
    let mut full = None;
    let queued = p.object.shading == Shading::Phong;
    for specular in [false, true] {
        let map = if specular {
            &m.specular_map
        } else {
            &m.diffuse_map
        };
        let Some(map) = map else {
            // `finish` does not read the colour of a missing map.
            continue;
        };
        if four_wide && queued && texturing::four_wide(map) {
            let key = Some((material, specular));
            let queue = &mut sc.queues[specular as usize];
            if queue.key != key {
                queue.flush(materials, &mut sc.tex_kd, &mut sc.tex_ks);
                queue.key = key;
            }
            let (len, first) = (run.len(), run.start as u32);
            texturing::uv_lanes_run(map, &uv_only, tri, (fx0, fy), len, |k, c| {
                let lanes = [c.u, c.v, c.dx.0, c.dx.1, c.dy.0, c.dy.1];
                queue.push(lanes, (len - k).min(4), first + k as u32);
            });
            continue;
        }
        let out = if specular {
            &mut sc.tex_ks[run.clone()]
        } else {
            &mut sc.tex_kd[run.clone()]
        };
        if four_wide && texturing::uv_run(map, &uv_only, tri, (fx0, fy), out) {
            continue;
        }
        let tv = full.get_or_insert_with(|| tri_vertices(&p.mesh, vi));
        for (k, o) in out.iter_mut().enumerate() {
            let px = PixelPlanes::at(tri, fx0 + k as f32, fy);
            *o = texturing::sample(map, m.miss_color, tv, &px, p.eye);
        }
    }
}

/// Raw pointers to the framebuffer, shared by the tile tasks, which write
/// disjoint pixels.
#[derive(Clone, Copy)]
struct SharedFrame {
    color: *mut [f32; 4],
    depth: *mut f32,
    width: usize,
}

impl SharedFrame {
    /// Copies a tile's colour and depth (row stride [`TILE`]) into the frame.
    ///
    /// # Safety
    /// `rect` is inside the frame, which outlives the call, and no other
    /// thread touches those pixels meanwhile.
    #[inline]
    unsafe fn write_tile(
        &self,
        (x0, y0, x1, y1): (u32, u32, u32, u32),
        color: &[[f32; 4]],
        depth: &[f32],
    ) {
        let w = (x1 - x0) as usize;
        for y in y0..y1 {
            let src = ((y - y0) * TILE) as usize;
            let dst = y as usize * self.width + x0 as usize;
            // SAFETY: as the caller promises; the source rows hold `w` pixels.
            unsafe {
                stream_copy(color.as_ptr().add(src), self.color.add(dst), w);
                std::ptr::copy_nonoverlapping(depth.as_ptr().add(src), self.depth.add(dst), w);
            }
        }
        #[cfg(target_arch = "x86_64")]
        // SAFETY: SSE2 is part of x86-64; the fence orders the streaming stores
        // before the task ends (and the pool's join publishes them).
        unsafe {
            std::arch::x86_64::_mm_sfence()
        };
    }
}

/// Copies `n` pixels, with streaming (non-temporal) stores where the target
/// is 16-byte aligned: the frame is written once and not read back during
/// the frame, so it need not pass through the cache.
///
/// # Safety
/// `src` and `dst` are valid for `n` pixels and do not overlap.
#[inline]
unsafe fn stream_copy(src: *const [f32; 4], dst: *mut [f32; 4], n: usize) {
    #[cfg(target_arch = "x86_64")]
    if (dst as usize) % 16 == 0 {
        use std::arch::x86_64::{_mm_loadu_ps, _mm_stream_ps};
        for i in 0..n {
            // SAFETY: in bounds by the caller's promise; dst + i is 16-byte aligned
            // because dst is and a pixel is 16 bytes; SSE2 is part of x86-64.
            unsafe {
                _mm_stream_ps(
                    dst.add(i) as *mut f32,
                    _mm_loadu_ps(src.add(i) as *const f32),
                )
            };
        }
        return;
    }
    // SAFETY: as the caller promises.
    unsafe { std::ptr::copy_nonoverlapping(src, dst, n) };
}

// SAFETY: every tile task writes only the pixels of its own tile.
unsafe impl Send for SharedFrame {}
unsafe impl Sync for SharedFrame {}

/// Constant shading: the model once per polygon, at its centroid, with its
/// own normal (conventions §5), for every polygon of the object, eight at a time —
/// the front colours, then (unless back faces are culled) the back colours. A polygon
/// takes the material of its first triangle.
fn flat_colors(p: &Prepared, viewer: &Viewer, lights: &LightSet) -> [Vec<Lit>; 2] {
    let mesh = &*p.mesh;
    let mut poly_material = vec![0u32; mesh.polygons.len()];
    let mut seen = vec![false; mesh.polygons.len()];
    let last = p.object.materials.len() - 1;
    for (t, &poly) in mesh.triangle_polygon.iter().enumerate() {
        if !std::mem::replace(&mut seen[poly as usize], true) {
            poly_material[poly as usize] = (mesh.triangle_material[t] as usize).min(last) as u32;
        }
    }
    let materials: Vec<&Material> = p.object.materials.iter().collect();
    let pass = |flip: f32| -> Vec<Lit> {
        let mut out = vec![Lit::default(); mesh.polygons.len()];
        exec::for_each_chunk_mut(&mut out, 4096, |c, out| {
            let base = c * 4096;
            let mut batch = Batch::with_capacity(out.len());
            for (i, poly) in mesh.polygons[base..base + out.len()].iter().enumerate() {
                let centre = p
                    .transforms
                    .world_from_object
                    .transform_point3(poly.centroid);
                let n = p.transforms.world_from_object_normal * poly.normal * flip;
                batch.push(centre, n, poly_material[base + i], i as u32);
            }
            batch::shade(&batch, &materials, viewer, lights, |i, _, lit| {
                out[i as usize] = lit
            });
        });
        out
    };
    let front = pass(1.0);
    // Back faces are drawn unless culled, and lit with the normal flipped.
    let back = if p.object.cull != crate::model::Cull::Back {
        pass(-1.0)
    } else {
        Vec::new()
    };
    [front, back]
}

/// The end of the run of equal ids that starts at `start` (exclusive).
#[inline(always)]
fn run_end(ids: &[u32], start: usize) -> usize {
    let id = ids[start];
    let mut k = start + 1;
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of x86-64; each load reads ids[k..k + 4], in bounds.
        unsafe {
            let v = _mm_set1_epi32(id as i32);
            while k + 4 <= ids.len() {
                let eq = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(
                    _mm_loadu_si128(ids.as_ptr().add(k) as *const __m128i),
                    v,
                ))) as u32;
                if eq != 0xf {
                    return k + (!eq & 0xf).trailing_zeros() as usize;
                }
                k += 4;
            }
        }
    }
    while k < ids.len() && ids[k] == id {
        k += 1;
    }
    k
}

/// Calls `f(k, β)` for the pixels k, k+1, k+2, k+3 of a run of `len` pixels
/// of `tri` that starts at (fx0, fy) relative to the triangle's origin, with
/// the four pixels' barycentrics (lanes past the run are computed and ignored).
/// Lane arithmetic is plain IEEE f32 in the order of [`barycentrics`], so each
/// pixel gets the same bits as the scalar formula would give it.
#[inline(always)]
fn for_run(tri: &RasterTri, fx0: f32, fy: f32, len: usize, mut f: impl FnMut(usize, [f32x4; 3])) {
    for_run_planes(tri, fx0, fy, len, |k, q, s| {
        f(k, [q[0] * s, q[1] * s, q[2] * s])
    });
}

/// [`for_run`] with the planes q_j at the four pixels and s = 1/Σq
/// instead of β_j = q_j · s.
#[inline(always)]
fn for_run_planes(
    tri: &RasterTri,
    fx0: f32,
    fy: f32,
    len: usize,
    mut f: impl FnMut(usize, [f32x4; 3], f32x4),
) {
    let lanes = f32x4::from([0.0, 1.0, 2.0, 3.0]);
    let plane = |p: &raster::Plane, fx: f32x4| {
        f32x4::splat(p.c) + f32x4::splat(p.dx) * fx + f32x4::splat(p.dy * fy)
    };
    let mut k = 0;
    while k < len {
        let fx = f32x4::splat(fx0 + k as f32) + lanes;
        let q = [
            plane(&tri.q[0], fx),
            plane(&tri.q[1], fx),
            plane(&tri.q[2], fx),
        ];
        let s = f32x4::ONE / (q[0] + q[1] + q[2]);
        f(k, q, s);
        k += 4;
    }
}

/// Σ_j β_j · a_j for four pixels, per component.
#[inline(always)]
fn interpolate4(a: &[Vec3; 3], b: &[f32x4; 3]) -> [[f32; 4]; 3] {
    let c = |k: usize| {
        (f32x4::splat(a[0][k]) * b[0] + f32x4::splat(a[1][k]) * b[1] + f32x4::splat(a[2][k]) * b[2])
            .to_array()
    };
    [c(0), c(1), c(2)]
}
