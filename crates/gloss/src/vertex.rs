//! Stage 3 — the vertex stage: object → world → clip for every vertex, and
//! Gouraud's per-vertex lighting.
//!
//! Input: an [`Object`] and the frame's matrices and lights. Output: a
//! [`VertexBuffer`] of structure-of-arrays attributes, one entry per mesh
//! vertex. Pure per vertex, so it runs in parallel over fixed-size chunks and
//! the result never depends on the number of threads.

use glam::{Mat3, Mat4, Vec3, Vec4};

use crate::exec;
use crate::geometry::Mesh;
use crate::model::{Cull, Object, Shading};
use crate::shade::batch::{self, Batch};
use crate::shade::{LightSet, Lit, Viewer};

/// Vertices per parallel work item.
const CHUNK: usize = 4096;

/// One vertex after the vertex stage.
#[derive(Clone, Copy, Debug, Default)]
pub struct VertexOut {
    pub clip: Vec4,
    pub world: Vec3,
    /// Unit world-space normal (zero if the mesh has none).
    pub normal: Vec3,
}

/// The vertex stage's output for one object.
#[derive(Clone, Debug, Default)]
pub struct VertexBuffer {
    pub vertices: Vec<VertexOut>,
    /// Gouraud only: the lit colour with the normal as given (front faces).
    pub lit_front: Vec<Lit>,
    /// Gouraud when back faces are drawn (`cull = none | front`): lit with the normal flipped.
    pub lit_back: Vec<Lit>,
    /// Gouraud only: the material slot each vertex was lit with ([`vertex_materials`]).
    pub lit_material: Vec<u32>,
}

/// The matrices of one object, named by their frames.
#[derive(Clone, Copy, Debug)]
pub struct ObjectTransforms {
    pub world_from_object: Mat4,
    /// Inverse transpose of the upper 3×3: carries normals.
    pub world_from_object_normal: Mat3,
    pub clip_from_object: Mat4,
}

impl ObjectTransforms {
    pub fn new(world_from_object: Mat4, clip_from_world: Mat4) -> ObjectTransforms {
        let m3 = Mat3::from_mat4(world_from_object);
        ObjectTransforms {
            world_from_object,
            world_from_object_normal: m3.inverse().transpose(),
            clip_from_object: clip_from_world * world_from_object,
        }
    }
}

/// The material slot each vertex is lit with under Gouraud shading: a
/// vertex shared by triangles of several materials takes the material of
/// the first triangle that uses it, capped at the object's last material.
fn vertex_materials(object: &Object, mesh: &Mesh) -> Vec<u32> {
    let n = mesh.positions.len();
    let mut vertex_material = vec![0u32; n];
    if object.materials.len() > 1 {
        let mut seen = vec![false; n];
        for (tri, &slot) in mesh.triangles.iter().zip(&mesh.triangle_material) {
            for &i in tri {
                if !std::mem::replace(&mut seen[i as usize], true) {
                    vertex_material[i as usize] = slot;
                }
            }
        }
    }
    let last = object.materials.len().saturating_sub(1) as u32;
    vertex_material.iter_mut().for_each(|m| *m = (*m).min(last));
    vertex_material
}

/// Runs the vertex stage for `object` drawn with `mesh` (its mesh, or a copy with normals made).
pub fn run_mesh(
    object: &Object,
    mesh: &Mesh,
    t: &ObjectTransforms,
    viewer: &Viewer,
    lights: &LightSet,
) -> VertexBuffer {
    let n = mesh.positions.len();
    let has_normals = !mesh.normals.is_empty();
    let mut vertices = vec![VertexOut::default(); n];
    exec::for_each_chunk_mut(&mut vertices, CHUNK, |c, out| {
        let base = c * CHUNK;
        for (i, v) in out.iter_mut().enumerate() {
            let p = mesh.positions[base + i];
            v.clip = t.clip_from_object * p.extend(1.0);
            v.world = t.world_from_object.transform_point3(p);
            if has_normals {
                v.normal =
                    (t.world_from_object_normal * mesh.normals[base + i]).normalize_or_zero();
            }
        }
    });
    let mut vb = VertexBuffer {
        vertices,
        lit_front: Vec::new(),
        lit_material: Vec::new(),
        lit_back: Vec::new(),
    };
    if object.shading != Shading::Gouraud {
        return vb;
    }
    let vertex_material = vertex_materials(object, mesh);
    let materials: Vec<&crate::model::Material> = object.materials.iter().collect();
    // Lit eight vertices at a time by the same kernel as Phong's pixels.
    let light_pass = |flip: f32| -> Vec<Lit> {
        let mut lit = vec![Lit::default(); n];
        exec::for_each_chunk_mut(&mut lit, CHUNK, |c, out| {
            let base = c * CHUNK;
            let mut batch = Batch::with_capacity(out.len());
            for i in 0..out.len() {
                let v = &vb.vertices[base + i];
                let m = vertex_material[base + i];
                batch.push(v.world, v.normal * flip, m, i as u32);
            }
            batch::shade(&batch, &materials, viewer, lights, |i, _, l| {
                out[i as usize] = l
            });
        });
        lit
    };
    let front = light_pass(1.0);
    let back = if object.cull != Cull::Back {
        light_pass(-1.0)
    } else {
        Vec::new()
    };
    vb.lit_front = front;
    vb.lit_back = back;
    vb.lit_material = vertex_material;
    vb
}
