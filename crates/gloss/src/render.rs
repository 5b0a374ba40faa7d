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

use glam::Vec3;
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::framebuffer::Framebuffer;
use crate::geometry::{normals, Mesh};
use crate::raster::{
    self, Chunk, RasterTri, SetupMode, Tiles, Viewport, CHUNK_TRIS, NO_TRIANGLE, TILE,
};
use crate::scene::{Material, NormalOptions, NormalSource, Object, Projection, Scene, Shading};
use crate::shade::{lighting, LightSet, Viewer};
use crate::vertex::{self, ObjectTransforms, VertexBuffer};

/// Counters a caller can watch from another thread while a frame renders.
#[derive(Debug, Default)]
pub struct Progress {
    pub done: AtomicU64,
    pub total: AtomicU64,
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
    pool: rayon::ThreadPool,
}

/// One object made ready for the raster and shading passes.
struct Prepared<'a> {
    object: &'a Object,
    mesh: Cow<'a, Mesh>,
    transforms: ObjectTransforms,
    vb: VertexBuffer,
    /// Constant shading: per polygon, the front and back colour.
    flat: Vec<[Vec3; 2]>,
}

impl Prepared<'_> {
    #[inline(always)]
    fn material(&self, triangle: u32) -> &Material {
        let slot = self.mesh.triangle_material[triangle as usize] as usize;
        &self.object.materials[slot.min(self.object.materials.len() - 1)]
    }
}

/// Everything the shading pass reads.
struct Frame<'a> {
    objects: Vec<Prepared<'a>>,
    viewer: Viewer,
    lights: LightSet,
}

impl Renderer {
    /// A renderer with `threads` workers (0 = one per core).
    pub fn new(threads: usize) -> Result<Renderer> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::Invalid {
                what: "threads",
                message: e.to_string(),
            })?;
        Ok(Renderer { pool })
    }

    /// Number of worker threads.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Renders one frame.
    pub fn render(&self, scene: &Scene) -> Result<Framebuffer> {
        self.render_with_progress(scene, &Progress::default())
    }

    /// Renders one frame, counting finished tiles in `progress`.
    pub fn render_with_progress(&self, scene: &Scene, progress: &Progress) -> Result<Framebuffer> {
        self.pool.install(|| render_frame(scene, progress))
    }
}

fn render_frame(scene: &Scene, progress: &Progress) -> Result<Framebuffer> {
    let s = &scene.settings;
    let mut frame = Framebuffer::new(s.width, s.height, s.background)?;
    let total: usize = scene.objects.iter().map(|o| o.mesh.triangles.len()).sum();
    raster::check_triangle_count(total)?;
    for o in &scene.objects {
        if o.materials.is_empty() {
            return Err(Error::Invalid {
                what: "object",
                message: format!("object '{}' has no material", o.name),
            });
        }
        o.mesh.validate()?;
    }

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
            let transforms = ObjectTransforms::new(object.world_from_object, clip_from_world);
            let vb = vertex::run_mesh(object, &mesh, &transforms, &viewer, &lights);
            let mut p = Prepared {
                object,
                mesh,
                transforms,
                vb,
                flat: Vec::new(),
            };
            if object.shading == Shading::Constant {
                p.flat = flat_colors(&p, &viewer, &lights);
            }
            p
        })
        .collect();
    let fr = Frame {
        objects,
        viewer,
        lights,
    };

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
    let chunks: Vec<Chunk> = work
        .par_iter()
        .map(|&(oi, start, end)| {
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
                raster::setup_triangle(&vp, mode, clip, oi as u32, t as u32, &mut |r| out.push(r));
            }
            Chunk::bin(out, &tiles)
        })
        .collect();

    // 3. Per tile: visibility, then shading.
    progress
        .total
        .store(tiles.count() as u64, Ordering::Relaxed);
    let width = s.width as usize;
    let out = SharedFrame {
        color: frame.color.as_mut_ptr(),
        depth: frame.depth.as_mut_ptr(),
    };
    (0..tiles.count()).into_par_iter().for_each_init(
        || {
            (
                vec![1.0f32; (TILE * TILE) as usize],
                vec![NO_TRIANGLE; (TILE * TILE) as usize],
            )
        },
        |(depth, ids), t| {
            let (x0, y0, x1, y1) = tiles.rect(t);
            depth.fill(1.0);
            ids.fill(NO_TRIANGLE);
            let tw = TILE as usize;
            for (c, chunk) in chunks.iter().enumerate() {
                for &l in chunk.in_tile(t) {
                    let tri = &chunk.tris[l as usize];
                    let id = raster::vis_id(c, l);
                    raster::traverse(tri, x0 as i32, y0 as i32, x1 as i32, y1 as i32, |x, y| {
                        let i = (y as u32 - y0) as usize * tw + (x as u32 - x0) as usize;
                        let z = tri.z.at((x - tri.x0) as f32, (y - tri.y0) as f32);
                        if z < depth[i] {
                            depth[i] = z;
                            ids[i] = id;
                        }
                    });
                }
            }
            for y in y0..y1 {
                for x in x0..x1 {
                    let i = (y - y0) as usize * tw + (x - x0) as usize;
                    let id = ids[i];
                    if id == NO_TRIANGLE {
                        continue;
                    }
                    let tri = raster::lookup(&chunks, id);
                    let rgb = shade_pixel(&fr, tri, x as i32, y as i32);
                    let o = y as usize * width + x as usize;
                    // SAFETY: tiles are disjoint, so pixel o is written by this task only.
                    unsafe { out.write(o, [rgb.x, rgb.y, rgb.z, 1.0], depth[i]) };
                }
            }
            progress.done.fetch_add(1, Ordering::Relaxed);
        },
    );
    Ok(frame)
}

/// Raw pointers to the framebuffer, shared by the tile tasks, which write
/// disjoint pixels.
#[derive(Clone, Copy)]
struct SharedFrame {
    color: *mut [f32; 4],
    depth: *mut f32,
}
impl SharedFrame {
    /// Writes pixel `o`.
    ///
    /// # Safety
    /// `o` is inside the frame, which outlives the call, and no other thread
    /// writes or reads pixel `o` meanwhile.
    #[inline(always)]
    unsafe fn write(&self, o: usize, color: [f32; 4], depth: f32) {
        // SAFETY: as the caller promises.
        unsafe {
            *self.color.add(o) = color;
            *self.depth.add(o) = depth;
        }
    }
}

// SAFETY: every tile task writes only the pixels of its own tile.
unsafe impl Send for SharedFrame {}
unsafe impl Sync for SharedFrame {}

/// Constant shading: the model once per polygon, at its centroid, with its own normal.
fn flat_colors(p: &Prepared, viewer: &Viewer, lights: &LightSet) -> Vec<[Vec3; 2]> {
    // The material of a polygon is that of its first triangle.
    let mut poly_tri = vec![u32::MAX; p.mesh.polygons.len()];
    for (t, &poly) in p.mesh.triangle_polygon.iter().enumerate().rev() {
        poly_tri[poly as usize] = t as u32;
    }
    let two_sided = p.object.cull == crate::scene::Cull::None;
    p.mesh
        .polygons
        .par_iter()
        .zip(poly_tri.par_iter())
        .map(|(poly, &t)| {
            if t == u32::MAX {
                return [Vec3::ZERO; 2];
            }
            let m = p.material(t);
            let c = p
                .transforms
                .world_from_object
                .transform_point3(poly.centroid);
            let n = (p.transforms.world_from_object_normal * poly.normal).normalize_or_zero();
            let front = lighting(c, n, viewer, m, lights).total();
            let back = if two_sided {
                lighting(c, -n, viewer, m, lights).total()
            } else {
                front
            };
            [front, back]
        })
        .collect()
}

/// Shades the visible pixel (x, y) of `tri` (SPEC §5).
#[inline]
fn shade_pixel(fr: &Frame, tri: &RasterTri, x: i32, y: i32) -> Vec3 {
    let p = &fr.objects[tri.object as usize];
    let (fx, fy) = ((x - tri.x0) as f32, (y - tri.y0) as f32);
    match p.object.shading {
        Shading::Constant => {
            let poly = p.mesh.triangle_polygon[tri.triangle as usize] as usize;
            p.flat[poly][tri.back as usize]
        }
        Shading::Gouraud => {
            let b = barycentrics(tri, fx, fy);
            let [i0, i1, i2] = p.mesh.triangles[tri.triangle as usize];
            let lit = if tri.back {
                &p.vb.lit_back
            } else {
                &p.vb.lit_front
            };
            lit[i0 as usize].total() * b[0]
                + lit[i1 as usize].total() * b[1]
                + lit[i2 as usize].total() * b[2]
        }
        Shading::Phong => {
            let b = barycentrics(tri, fx, fy);
            let [i0, i1, i2] = p.mesh.triangles[tri.triangle as usize];
            let v = &p.vb.vertices;
            let (v0, v1, v2) = (&v[i0 as usize], &v[i1 as usize], &v[i2 as usize]);
            let pos = v0.world * b[0] + v1.world * b[1] + v2.world * b[2];
            let mut n =
                (v0.normal * b[0] + v1.normal * b[1] + v2.normal * b[2]).normalize_or_zero();
            if tri.back {
                n = -n;
            }
            lighting(pos, n, &fr.viewer, p.material(tri.triangle), &fr.lights).total()
        }
    }
}

/// β of the original triangle at a pixel: q_j / Σ q.
#[inline(always)]
fn barycentrics(tri: &RasterTri, fx: f32, fy: f32) -> [f32; 3] {
    let q = [
        tri.q[0].at(fx, fy),
        tri.q[1].at(fx, fy),
        tri.q[2].at(fx, fy),
    ];
    let s = 1.0 / (q[0] + q[1] + q[2]);
    [q[0] * s, q[1] * s, q[2] * s]
}
