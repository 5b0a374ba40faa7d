//! What a frame makes once before its tiles: per object the matrices, the
//! vertex stage and constant shading's colours; per material what the pixel
//! pass must do; the background's view rays; and the per-triangle views of
//! a mesh that the pixel runs read.

use std::sync::Arc;

use glam::{Mat3, Mat4, Vec2, Vec3};

use crate::exec;
use crate::geometry::Mesh;
use crate::model::{
    AlphaMode, BlendOrder, EnvSource, Material, Object, Projection, Scene, Shading,
};
use crate::raster::{Chunk, RasterTri};
use crate::shade::batch::{self, Batch};
use crate::shade::shadow::ShadowMap;
use crate::shade::{LightSet, Lit, Viewer};
use crate::simd::isa::Supported;
use crate::texture::env::Environment;
use crate::texturing::{TriVertices, WorldTri};
use crate::vertex::{self, ObjectTransforms, VertexBuffer};

/// One object made ready for the raster and shading passes.
pub(super) struct Prepared<'a> {
    pub(super) object: &'a Object,
    pub(super) mesh: &'a Mesh,
    pub(super) transforms: ObjectTransforms,
    pub(super) vb: VertexBuffer,
    /// Index of the object's first material in [`Frame::materials`].
    pub(super) material_base: u32,
    /// Constant shading: per polygon, the front and (two-sided) back lighting.
    pub(super) flat: [Vec<Lit>; 2],
    /// The viewer in object space (for two-part mappings).
    pub(super) eye: Viewer,
    /// Some material of the object is an alpha mask (its triangles' samples
    /// ask [`MaskTest`](super::alpha::MaskTest)) or blended (its triangles
    /// are drawn in the blended layers).
    pub(super) masked: bool,
}

/// Everything the shading pass reads.
pub(super) struct Frame<'a> {
    pub(super) objects: Vec<Prepared<'a>>,
    pub(super) viewer: Viewer,
    pub(super) lights: LightSet,
    /// Every object's materials, one table for the shading batch.
    pub(super) materials: Vec<&'a Material>,
    /// Per material: what the pixel pass does beyond the lighting.
    pub(super) extras: Vec<Extras>,
    /// Per material: the environment it reflects, resolved (a given map or
    /// one made from the scene).
    pub(super) envs: Vec<Option<Arc<Environment>>>,
    /// The background's view rays, when an environment is drawn behind.
    pub(super) background: Option<BackgroundRays>,
    /// [`Renderer::with_four_wide`].
    pub(super) four_wide: bool,
    /// The instruction set of the tile passes' fills (the active one when
    /// the frame was prepared, checked; any gives the same bits).
    pub(super) isa: Supported,
    /// The blended layers, back to front (conventions §2, "Blending").
    pub(super) layers: Vec<Layer>,
}

/// What a material asks of the pixel pass beyond the lighting model.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Extras {
    /// A diffuse or specular texture.
    pub(super) textured: bool,
    /// Which of the two maps it has (the other's colour is 1 and is not
    /// read: 1 · x = x, bit for bit).
    pub(super) diffuse_map: bool,
    pub(super) specular_map: bool,
    /// A bump or normal map (Phong shading only).
    pub(super) perturbed: bool,
    /// An environment reflection.
    pub(super) reflective: bool,
}

impl Extras {
    pub(super) fn of(m: &Material, shading: Shading) -> Extras {
        Extras {
            textured: m.diffuse_map.is_some() || m.specular_map.is_some(),
            diffuse_map: m.diffuse_map.is_some(),
            specular_map: m.specular_map.is_some(),
            perturbed: shading == Shading::Phong && (m.bump.is_some() || m.normal_map.is_some()),
            reflective: m.reflection.is_some(),
        }
    }

    pub(super) fn any(&self) -> bool {
        self.textured || self.perturbed || self.reflective
    }
}

/// The camera's view ray through each pixel, for an environment background.
pub(super) struct BackgroundRays {
    pub(super) env: Arc<Environment>,
    /// Ray of pixel (x, y): `origin + x·dx + y·dy` (not unit); its screen
    /// derivatives are dx and dy.
    pub(super) origin: Vec3,
    pub(super) dx: Vec3,
    pub(super) dy: Vec3,
}

impl BackgroundRays {
    pub(super) fn new(scene: &Scene, env: Arc<Environment>) -> BackgroundRays {
        let cam = &scene.camera;
        let (w, h) = (scene.settings.width as f32, scene.settings.height as f32);
        let f = (cam.target - cam.eye).normalize_or_zero();
        let right = f.cross(cam.up).normalize_or_zero();
        let up = right.cross(f);
        match cam.projection {
            Projection::Perspective { fov_y_deg } => {
                let ty = crate::math::tan(fov_y_deg.to_radians() * 0.5);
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
    pub(super) fn color(&self, x: u32, y: u32) -> [f32; 4] {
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

/// The triangle in world space for per-pixel normals and reflections.
pub(super) fn world_tri(p: &Prepared, tri: &RasterTri, vi: [u32; 3]) -> WorldTri {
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
pub(super) fn mesh_uvs(mesh: &Mesh, vi: [u32; 3]) -> [Vec2; 3] {
    if mesh.uvs.is_empty() {
        [Vec2::ZERO; 3]
    } else {
        vi.map(|i| mesh.uvs[i as usize])
    }
}

/// The object-space vertices of a triangle for texture coordinates.
pub(super) fn tri_vertices(mesh: &Mesh, vi: [u32; 3]) -> TriVertices {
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

/// Constant shading: the model once per polygon, at its centroid, with its
/// own normal (conventions §5), eight at a time — the front colours
/// (`needed[0]`), then the back colours (`needed[1]`, lit with the normal
/// flipped). A polygon takes the material of its first triangle.
///
/// Only the groups of eight polygons (polygon index / 8) that `needed` marks
/// are lit, the others left black: the frame lights those of the triangles
/// setup kept, a small part of a fine mesh. A group is lit in the batch
/// position it has when every polygon is lit (chunks of 4096, each group at
/// a multiple of eight, the last partial group at the end), so its colours
/// are those bits, whichever other groups are lit.
pub(super) fn flat_colors(
    p: &Prepared,
    viewer: &Viewer,
    lights: &LightSet,
    needed: &[Vec<bool>; 2],
) -> [Vec<Lit>; 2] {
    let mesh = &*p.mesh;
    let mut poly_material = vec![0u32; mesh.polygons.len()];
    // With one material every slot is 0 (`slot_of`): no pass over the triangles.
    if p.object.materials.len() > 1 {
        let mut seen = vec![false; mesh.polygons.len()];
        for (t, &poly) in mesh.triangle_polygon.iter().enumerate() {
            if !std::mem::replace(&mut seen[poly as usize], true) {
                poly_material[poly as usize] = slot_of(p.object, mesh, t) as u32;
            }
        }
    }
    let materials: Vec<&Material> = p.object.materials.iter().collect();
    let pass = |flip: f32, needed: &[bool]| -> Vec<Lit> {
        if !needed.contains(&true) {
            return Vec::new();
        }
        let mut out = vec![Lit::default(); mesh.polygons.len()];
        exec::for_each_chunk_mut(&mut out, 4096, |c, out| {
            let base = c * 4096;
            let mut batch = Batch::with_capacity(out.len());
            for g in (0..out.len()).step_by(8) {
                if !needed[(base + g) / 8] {
                    continue;
                }
                for i in g..(g + 8).min(out.len()) {
                    let poly = &mesh.polygons[base + i];
                    let centre = p
                        .transforms
                        .world_from_object
                        .transform_point3(poly.centroid);
                    let n = p.transforms.world_from_object_normal * poly.normal * flip;
                    batch.push(centre, n, poly_material[base + i], i as u32);
                }
            }
            batch::shade(&batch, &materials, viewer, lights, |i, _, lit| {
                out[i as usize] = lit
            });
        });
        out
    };
    [pass(1.0, &needed[0]), pass(-1.0, &needed[1])]
}

/// The frame's shared data: every object prepared, one material table,
/// each material's extras and environment, the background's rays.
pub(super) fn prepare_frame<'a>(
    scene: &'a Scene,
    made: &[Option<Arc<Environment>>],
    shadows: &[Option<Arc<ShadowMap>>],
    four_wide: bool,
) -> Frame<'a> {
    let s = &scene.settings;
    let cam = &scene.camera;
    let clip_from_world =
        cam.clip_from_view(s.width as f32 / s.height as f32) * cam.view_from_world();
    let viewer = match cam.projection {
        Projection::Perspective { .. } => Viewer::At(cam.eye),
        Projection::Orthographic { .. } => {
            Viewer::Towards((cam.eye - cam.target).normalize_or_zero())
        }
    };
    let lights = LightSet::with_shadows(&scene.lights, shadows);
    let objects: Vec<Prepared> = scene
        .objects
        .iter()
        .map(|object| prepare_object(object, clip_from_world, &viewer, &lights))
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
    Frame {
        objects,
        viewer,
        lights,
        materials,
        extras,
        envs,
        background: s.environment.clone().map(|e| BackgroundRays::new(scene, e)),
        four_wide,
        isa: Supported::active(),
        layers: layers(scene),
    }
}

/// One blended layer: an object's blended triangles, or one triangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(super) enum Layer {
    Object(u32),
    /// (object, triangle).
    Triangle(u32, u32),
}

/// The blended layers, back to front along the camera's view (farthest
/// first; equal depths in scene order): the objects with a blended material
/// by their world bounds' centre, or with `blend_order = triangles` every
/// blended triangle by its centroid.
fn layers(scene: &Scene) -> Vec<Layer> {
    let cam = &scene.camera;
    let forward = (cam.target - cam.eye).normalize_or_zero();
    let depth = |p: Vec3| (p - cam.eye).dot(forward);
    let mut out: Vec<(f32, Layer)> = Vec::new();
    for (i, o) in scene.objects.iter().enumerate() {
        if !o.materials.iter().any(|m| m.alpha_mode == AlphaMode::Blend) {
            continue;
        }
        match scene.settings.blend_order {
            BlendOrder::Objects => {
                let (lo, hi) = o.mesh.bounds().unwrap_or((Vec3::ZERO, Vec3::ZERO));
                let centre = o.world_from_object.transform_point3((lo + hi) * 0.5);
                out.push((depth(centre), Layer::Object(i as u32)));
            }
            BlendOrder::Triangles => {
                let m = &*o.mesh;
                for (t, tri) in m.triangles.iter().enumerate() {
                    if !blended(o, m, t) {
                        continue;
                    }
                    let c = tri.iter().map(|&v| m.positions[v as usize]).sum::<Vec3>() / 3.0;
                    let c = o.world_from_object.transform_point3(c);
                    out.push((depth(c), Layer::Triangle(i as u32, t as u32)));
                }
            }
        }
    }
    out.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    out.into_iter().map(|(_, l)| l).collect()
}

/// One object: the mesh it is drawn with, its transforms, the vertex stage,
/// the viewer in object space and, for constant shading, its polygons' colours.
fn prepare_object<'a>(
    object: &'a Object,
    clip_from_world: Mat4,
    viewer: &Viewer,
    lights: &LightSet,
) -> Prepared<'a> {
    let mesh = mesh_for_drawing(object);
    let transforms = ObjectTransforms::new(object.world_from_object, clip_from_world);
    let vb = vertex::run_mesh(object, &mesh, &transforms, viewer, lights);
    let object_from_world = object.world_from_object.inverse();
    let eye = viewer.transformed(object_from_world);
    let p = Prepared {
        object,
        mesh,
        transforms,
        vb,
        material_base: 0,
        flat: [Vec::new(), Vec::new()],
        eye,
        masked: object
            .materials
            .iter()
            .any(|m| m.alpha_mode != AlphaMode::Opaque),
    };
    // Constant shading's colours wait for setup, which says which polygons
    // show (`light_flat_polygons`).
    p
}

/// Lights the constant-shaded polygons of the triangles setup kept
/// ([`flat_colors`]) and gives each such triangle its colour.
pub(super) fn light_flat_polygons(fr: &mut Frame, chunks: &mut [Chunk]) {
    for (oi, p) in fr.objects.iter_mut().enumerate() {
        if p.object.shading != Shading::Constant {
            continue;
        }
        let groups = p.mesh.polygons.len().div_ceil(8);
        let mut needed = [vec![false; groups], vec![false; groups]];
        let polygon = |t: &RasterTri| p.mesh.triangle_polygon[t.triangle as usize] as usize;
        // Which groups show, chunk by chunk on the workers; marked here.
        let shown = exec::map(chunks, |c| {
            let mine = c.tris.iter().filter(|t| t.object as usize == oi);
            mine.map(|t| (t.back, polygon(t) / 8)).collect::<Vec<_>>()
        });
        for (back, g) in shown.into_iter().flatten() {
            needed[back as usize][g] = true;
        }
        let flat = flat_colors(p, &fr.viewer, &fr.lights, &needed);
        exec::for_each_chunk_mut(chunks, 1, |_, cs| {
            for t in cs.iter_mut().flat_map(|c| &mut c.tris) {
                if t.object as usize == oi {
                    t.color = flat[t.back as usize][polygon(t)].total().to_array();
                }
            }
        });
        p.flat = flat;
    }
}

/// The mesh an object is drawn with: its own, or a version with the
/// lecture's averaged normals (when it has none and is not constant-shaded)
/// and MikkTSpace tangents (when a normal map or per-texel bump wants them),
/// each made once per mesh and kept with it ([`Mesh::with_normals`],
/// [`Mesh::with_tangents`]), not once per frame.
fn mesh_for_drawing(object: &Object) -> &Mesh {
    let mut mesh: &Mesh = &object.mesh;
    if object.shading != Shading::Constant {
        mesh = mesh.with_normals();
    }
    let wants_tangents = object.shading == Shading::Phong
        && object.materials.iter().any(|m| {
            m.normal_map.is_some()
                || m.bump.as_ref().is_some_and(|b| {
                    b.space == crate::model::BumpSpace::Texel
                        && b.map.coords == crate::model::TexCoords::Uv
                })
        });
    if wants_tangents {
        mesh = mesh.with_tangents();
    }
    mesh
}

/// The material slot of triangle `t` of `mesh` drawn as `object`: its
/// mesh's, capped at the object's last material (conventions §5).
pub(super) fn slot_of(object: &Object, mesh: &Mesh, t: usize) -> usize {
    (mesh.triangle_material[t] as usize).min(object.materials.len().saturating_sub(1))
}

/// The material of triangle `t` of `mesh` drawn as `object`.
pub(super) fn material_of<'a>(object: &'a Object, mesh: &Mesh, t: usize) -> Option<&'a Material> {
    object.materials.get(slot_of(object, mesh, t))
}

/// Whether triangle `t` is translucent (drawn in the blended layers).
pub(super) fn blended(object: &Object, mesh: &Mesh, t: usize) -> bool {
    material_of(object, mesh, t).is_some_and(|m| m.alpha_mode == AlphaMode::Blend)
}
