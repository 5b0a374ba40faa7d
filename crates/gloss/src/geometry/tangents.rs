//! Per-vertex tangents by MikkTSpace (Mikkelsen 2008), the frame that
//! tangent-space normal maps are baked in by Blender, Substance, xNormal and
//! glTF's exporters (glTF 2.0 §3.7.2.1: "client implementations SHOULD
//! calculate tangents using default MikkTSpace algorithms").
//!
//! **Input**: a [`Mesh`] with one unit normal and one uv per vertex, in
//! Gloss's uv space (v up, conventions §6). **Output**: one tangent per vertex,
//! `xyz` a unit vector along ∂P/∂u (orthogonal to the vertex normal) and
//! `w = ±1` the handedness, so that the bitangent — the direction of
//! increasing v, which is where a normal map's green channel points — is
//! `w · (normal × tangent)`. `w = −1` where the uvs are mirrored.
//!
//! The algorithm is the reference one, through the `bevy_mikktspace` crate
//! (safe Rust, byte-identical to the C code on x86). MikkTSpace answers per
//! triangle corner; a [`Mesh`] has one tangent per vertex, so a vertex whose
//! corners get different frames (one shared across a uv mirror seam without
//! being split) keeps the frame of its first corner in triangle order.
//! Vertices no triangle uses, and corners MikkTSpace leaves without a frame
//! (isolated degenerate triangles), get a unit vector orthogonal to the
//! normal with `w = +1`. Never NaN.
//!
//! Why the v-up space matters: glTF stores uvs with v down, and the glTF
//! files' tangents have their bitangent along −v of the glTF uvs (image up);
//! computed here on the converted uvs (u, 1 − v), the bitangent is along +v
//! (image up) too — the same frame and the same `w` as the file's
//! (checked on NormalTangentMirrorTest).

use bevy_mikktspace::{Geometry, TangentSpace};
use glam::{Vec3, Vec4};

use crate::geometry::Mesh;

struct Adapter<'a> {
    mesh: &'a Mesh,
    out: Vec<Option<Vec4>>,
}

impl Adapter<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.mesh.triangles[face][vert] as usize
    }
}

impl Geometry for Adapter<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.triangles.len()
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.positions[self.vertex(face, vert)].to_array()
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.normals[self.vertex(face, vert)].to_array()
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.mesh.uvs[self.vertex(face, vert)].to_array()
    }

    fn set_tangent(&mut self, tangent_space: Option<TangentSpace>, face: usize, vert: usize) {
        let v = self.vertex(face, vert);
        if self.out[v].is_some() {
            return;
        }
        if let Some(ts) = tangent_space {
            let t = Vec3::from_array(ts.tangent());
            if t.is_finite() && t.length_squared() > 0.0 {
                let w = if ts.is_orientation_preserving() {
                    1.0
                } else {
                    -1.0
                };
                self.out[v] = Some(t.normalize().extend(w));
            }
        }
    }
}

/// A unit vector orthogonal to `n` (x, or y when n is near x), `w = +1`.
fn fallback(n: Vec3) -> Vec4 {
    let n = n.normalize_or(Vec3::Z);
    let a = if n.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    (a - n * n.dot(a)).normalize_or(Vec3::X).extend(1.0)
}

/// MikkTSpace tangents of `mesh`, one per vertex (see the module doc);
/// `None` when the mesh has no uvs or no normals (or they do not have one
/// entry per vertex, or an index is out of range).
pub fn mikktspace(mesh: &Mesh) -> Option<Vec<Vec4>> {
    let n = mesh.positions.len();
    if mesh.uvs.len() != n || mesh.normals.len() != n || n == 0 {
        return None;
    }
    if mesh
        .triangles
        .iter()
        .any(|t| t.iter().any(|&i| i as usize >= n))
    {
        return None;
    }
    let mut adapter = Adapter {
        mesh,
        out: vec![None; n],
    };
    // The crate's error type has no variants: generation cannot fail.
    let _ = bevy_mikktspace::generate_tangents(&mut adapter);
    Some(
        adapter
            .out
            .iter()
            .zip(&mesh.normals)
            .map(|(t, &nrm)| t.unwrap_or_else(|| fallback(nrm)))
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    fn quad(uvs: Vec<Vec2>) -> Mesh {
        let p = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 2.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
        ];
        Mesh::from_triangles("quad", p, vec![Vec3::Z; 4], uvs, vec![[0, 1, 2], [0, 2, 3]]).unwrap()
    }

    #[test]
    fn quad_gets_the_analytic_frame() {
        let m = quad(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ]);
        for t in mikktspace(&m).unwrap() {
            assert!(
                (t - Vec4::new(1.0, 0.0, 0.0, 1.0)).abs().max_element() < 1e-6,
                "{t}"
            );
        }
    }

    #[test]
    fn mirrored_u_gives_handedness_minus_one() {
        let m = quad(vec![
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 0.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
        ]);
        for t in mikktspace(&m).unwrap() {
            assert!(
                (t - Vec4::new(-1.0, 0.0, 0.0, -1.0)).abs().max_element() < 1e-6,
                "{t}"
            );
            // The bitangent w·(N × T) is still +y: the direction of increasing v.
            let b = t.w * Vec3::Z.cross(t.truncate());
            assert!((b - Vec3::Y).length() < 1e-6);
        }
    }

    #[test]
    fn none_without_uvs_or_normals() {
        let mut m = quad(vec![Vec2::ZERO; 4]);
        m.parts_mut().uvs.clear();
        assert!(mikktspace(&m).is_none());
        let mut m = quad(vec![Vec2::ZERO; 4]);
        m.parts_mut().normals.clear();
        assert!(mikktspace(&m).is_none());
    }

    #[test]
    fn degenerate_uvs_never_nan() {
        let m = quad(vec![Vec2::ZERO; 4]);
        for t in mikktspace(&m).unwrap() {
            assert!(t.is_finite());
            assert!((t.truncate().length() - 1.0).abs() < 1e-5);
            assert!(t.truncate().dot(Vec3::Z).abs() < 1e-5);
        }
    }
}

impl Mesh {
    /// This mesh, or — when it has no tangents — a copy with MikkTSpace
    /// tangents, made on first use and kept with the mesh (itself when no
    /// tangents can be made: no normals or no uvs).
    pub(crate) fn with_tangents(&self) -> &Mesh {
        if !self.tangents.is_empty() {
            return self;
        }
        self.derived
            .with_tangents
            .get_or_init(|| {
                mikktspace(self).map(|t| {
                    let mut m = self.clone();
                    m.parts_mut().tangents = t;
                    Box::new(m)
                })
            })
            .as_deref()
            .unwrap_or(self)
    }
}
