//! Stage 2 — geometry: meshes as indexed triangles that remember their polygons.
//!
//! Input: an OBJ/MTL file ([`obj`]), a built-in shape ([`shapes`]) or code.
//! Output: a [`Mesh`] whose triangles index one shared vertex array (position,
//! optional normal, optional uv per vertex) and whose every triangle knows the
//! polygon it came from, so that constant shading can light the polygon with
//! its Newell normal rather than one of its triangles (conventions §5).
//! Invariants (checked once, by [`Mesh::new`] / [`MeshParts::validate`]): every index is in range, the
//! per-vertex arrays have one entry per position, every triangle has a polygon
//! and a material slot.

pub mod normals;
pub mod shapes;
pub mod tangents;
pub mod teapot;

use glam::{Vec2, Vec3};

use crate::error::Error;

/// A polygon of the source mesh, kept for constant shading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Polygon {
    /// Unit Newell normal (object space); zero for a degenerate polygon.
    pub normal: Vec3,
    /// Average of the polygon's vertices (object space).
    pub centroid: Vec3,
}

/// Texture and surface values parsed from an MTL file. Map paths are as
/// written in the file (relative to [`MtlMaterial::dir`], the MTL's folder,
/// unless absolute), with `\` turned into `/` and the texture options
/// (`-s 1 1 1`, `-bm 0.2`, …) moved out into the matching `*_options` field,
/// as whitespace-separated tokens in file order (empty when there are none).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MtlMaterial {
    /// The `newmtl` name; `""` for the default slot of faces without a
    /// material.
    pub name: String,
    /// The folder of the MTL file the material was read from: map paths
    /// are relative to it (the scene loader joins them). Empty for a
    /// material that did not come from a file.
    pub dir: std::path::PathBuf,
    /// `Ka`, the ambient colour (the scene's `ka`); `None` when not given.
    pub ka: Option<Vec3>,
    /// `Kd`, the diffuse colour (the scene's `kd`); `None` when not given.
    pub kd: Option<Vec3>,
    /// `Ks`, the specular colour (the scene's `ks`); `None` when not given.
    pub ks: Option<Vec3>,
    /// `Ke`, the emitted colour (the scene's `emission`); `None` when not given.
    pub ke: Option<Vec3>,
    /// `Ns`, the specular exponent (the scene's `shininess`); `None` when not given.
    pub ns: Option<f32>,
    /// `d` (dissolve, 1 = opaque; also `d -halo`), as read: the material's
    /// alpha ([`Material::alpha`](crate::Material::alpha)).
    pub d: Option<f32>,
    /// `Tr` (transparency, 1 − d), as read; `d` wins where both are given.
    pub tr: Option<f32>,
    /// From `map_Kd` (the diffuse map).
    pub map_kd: Option<String>,
    /// From `map_Ks` (the specular map).
    pub map_ks: Option<String>,
    /// From `bump`, `map_Bump` or `map_bump` (a height map).
    pub map_bump: Option<String>,
    /// From `norm` or `map_norm` (a tangent-space normal map).
    pub map_norm: Option<String>,
    /// The texture options of `map_Kd`.
    pub map_kd_options: String,
    /// The texture options of `map_Ks`.
    pub map_ks_options: String,
    /// The texture options of the bump map (`-bm` is its strength).
    pub map_bump_options: String,
    /// The texture options of `norm`.
    pub map_norm_options: String,
}

/// The arrays of an indexed triangle mesh as plain data, unchecked: what
/// [`Mesh::new`] checks once and [`Mesh::into_parts`] gives back to edit.
/// A [`Mesh`] reads as its parts (`mesh.positions`, …) but cannot be
/// changed in place, so a mesh that was valid once stays valid.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshParts {
    /// A name for messages (the file stem of an OBJ, the shape's name).
    pub name: String,
    /// Vertex positions (object space).
    pub positions: Vec<Vec3>,
    /// One unit normal per vertex, or empty when the mesh has none yet.
    pub normals: Vec<Vec3>,
    /// One uv per vertex, or empty.
    pub uvs: Vec<Vec2>,
    /// One tangent per vertex (xyz unit, along increasing u; w = ±1 the
    /// handedness: the bitangent w · (normal × tangent) points along
    /// increasing v — Gloss's v, up in the image (conventions §6) — which is the
    /// direction a normal map's green channel means), or empty: normal
    /// mapping then makes MikkTSpace tangents. Dropped whenever normals are
    /// recomputed.
    pub tangents: Vec<glam::Vec4>,
    /// Counter-clockwise (seen from outside) vertex triples.
    pub triangles: Vec<[u32; 3]>,
    /// For each triangle, the index of its polygon in `polygons`.
    pub triangle_polygon: Vec<u32>,
    /// The source polygons (constant shading lights each once).
    pub polygons: Vec<Polygon>,
    /// For each triangle, the index of its material slot (into `materials`
    /// when it came from an MTL file; 0 for meshes without materials).
    pub triangle_material: Vec<u32>,
    /// Materials from the MTL file, in slot order (may be empty).
    pub materials: Vec<MtlMaterial>,
}

/// An indexed triangle mesh whose arrays agree (every index in range, one
/// normal / uv / tangent per vertex or none, a polygon and a material slot
/// per triangle): checked once when it is made, so no later stage checks it
/// again. Its arrays read through [`MeshParts`] (`mesh.triangles.len()`).
///
/// ```
/// use gloss::{Mesh, MeshParts};
/// use glam::{Vec2, Vec3};
/// // A unit square in the xy plane, facing +z, as two triangles.
/// let quad = Mesh::from_triangles(
///     "quad",
///     vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
///     vec![Vec3::Z; 4],
///     vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
///     vec![[0, 1, 2], [0, 2, 3]],
/// )?;
/// assert_eq!(quad.polygons.len(), 2); // each triangle is its own polygon
/// assert_eq!(quad.polygons[0].normal, Vec3::Z); // counter-clockwise seen from +z
/// // To change a mesh, take its parts and make a new one (checked again).
/// let mut parts = quad.into_parts();
/// parts.triangles[1] = [0, 2, 9];
/// assert!(Mesh::new(parts).is_err()); // vertex 9 does not exist
/// # Ok::<(), gloss::Error>(())
/// ```
#[derive(Debug, Default)]
pub struct Mesh {
    pub(crate) parts: MeshParts,
    /// Meshes derived from this one for drawing, made on first use.
    pub(crate) derived: Derived,
}

/// What the renderer derives from a mesh, made once per mesh rather than
/// per frame: the lecture's averaged normals for a mesh that has none, and
/// MikkTSpace tangents for one a normal map is drawn on.
#[derive(Debug, Default)]
pub(crate) struct Derived {
    pub(crate) with_normals: std::sync::OnceLock<Box<Mesh>>,
    pub(crate) with_tangents: std::sync::OnceLock<Option<Box<Mesh>>>,
}

impl Clone for Mesh {
    /// The same arrays; what was derived is made again on use.
    fn clone(&self) -> Mesh {
        Mesh {
            parts: self.parts.clone(),
            derived: Derived::default(),
        }
    }
}

impl std::ops::Deref for Mesh {
    type Target = MeshParts;
    fn deref(&self) -> &MeshParts {
        &self.parts
    }
}

impl Mesh {
    /// A mesh from its parts, checked ([`MeshParts::validate`]).
    pub fn new(parts: MeshParts) -> Result<Mesh, Error> {
        parts.validate()?;
        Ok(Mesh {
            parts,
            derived: Derived::default(),
        })
    }

    /// A mesh from parts that the crate's own builders made consistent
    /// (checked in debug builds).
    pub(crate) fn from_parts_unchecked(parts: MeshParts) -> Mesh {
        debug_assert!(parts.validate().is_ok(), "{:?}", parts.validate());
        Mesh {
            parts,
            derived: Derived::default(),
        }
    }

    /// The parts, to edit and make a new mesh of.
    pub fn into_parts(self) -> MeshParts {
        self.parts
    }

    /// The parts, for the crate's own edits that keep the invariants
    /// (new normals of the same length, tangents, materials); what was
    /// derived is dropped.
    pub(crate) fn parts_mut(&mut self) -> &mut MeshParts {
        self.derived = Derived::default();
        &mut self.parts
    }
}

impl MeshParts {
    /// Checks the invariants listed in the module doc.
    pub fn validate(&self) -> Result<(), Error> {
        let n = self.positions.len();
        let bad = |what: String| {
            Err(Error::InvalidMesh {
                mesh: self.name.clone(),
                what,
            })
        };
        if !self.normals.is_empty() && self.normals.len() != n {
            return bad(format!("{} normals for {} vertices", self.normals.len(), n));
        }
        if !self.uvs.is_empty() && self.uvs.len() != n {
            return bad(format!("{} uvs for {} vertices", self.uvs.len(), n));
        }
        if !self.tangents.is_empty() && self.tangents.len() != n {
            return bad(format!(
                "{} tangents for {} vertices",
                self.tangents.len(),
                n
            ));
        }
        if self.triangle_polygon.len() != self.triangles.len()
            || self.triangle_material.len() != self.triangles.len()
        {
            return bad("per-triangle arrays differ in length from the triangle list".into());
        }
        for (t, tri) in self.triangles.iter().enumerate() {
            if tri.iter().any(|&i| i as usize >= n) {
                return bad(format!(
                    "triangle {t} has an index out of range ({tri:?}, {n} vertices)"
                ));
            }
            if self.triangle_polygon[t] as usize >= self.polygons.len() {
                return bad(format!("triangle {t} has no polygon"));
            }
        }
        Ok(())
    }

    /// Axis-aligned bounds of the positions, `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut it = self.positions.iter().filter(|p| p.is_finite());
        let first = *it.next()?;
        Some(it.fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p))))
    }

    /// The area-weighted centroid of the surface (f64 sums, so it does not
    /// depend on the tessellation's density or the triangle order beyond
    /// rounding); the mean of the vertices when the total area is zero,
    /// `None` for a mesh with no finite vertex.
    pub fn centroid(&self) -> Option<Vec3> {
        let mut sum = glam::DVec3::ZERO;
        let mut area = 0.0f64;
        for t in &self.triangles {
            let p = t.map(|i| {
                self.positions
                    .get(i as usize)
                    .map_or(glam::DVec3::NAN, |p| p.as_dvec3())
            });
            let a = (p[1] - p[0]).cross(p[2] - p[0]).length();
            if a.is_finite() && a > 0.0 {
                sum += a * (p[0] + p[1] + p[2]) / 3.0;
                area += a;
            }
        }
        if area > 0.0 {
            return Some((sum / area).as_vec3());
        }
        let finite: Vec<_> = self.positions.iter().filter(|p| p.is_finite()).collect();
        if finite.is_empty() {
            return None;
        }
        let mean = finite
            .iter()
            .fold(glam::DVec3::ZERO, |s, p| s + p.as_dvec3());
        Some((mean / finite.len() as f64).as_vec3())
    }
}

impl Mesh {
    /// Builds a mesh from triangles only: each triangle is its own polygon.
    /// An index out of range, or normals or uvs not one per vertex, is an
    /// [`Error::InvalidMesh`].
    pub fn from_triangles(
        name: &str,
        positions: Vec<Vec3>,
        normals: Vec<Vec3>,
        uvs: Vec<Vec2>,
        triangles: Vec<[u32; 3]>,
    ) -> Result<Mesh, Error> {
        let polygons = triangles
            .iter()
            .map(|t| {
                let p = t.map(|i| positions.get(i as usize).copied().unwrap_or(Vec3::ZERO));
                Polygon {
                    normal: (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero(),
                    centroid: (p[0] + p[1] + p[2]) / 3.0,
                }
            })
            .collect();
        let n = triangles.len();
        Mesh::new(MeshParts {
            name: name.into(),
            positions,
            normals,
            uvs,
            tangents: Vec::new(),
            triangle_polygon: (0..n as u32).collect(),
            polygons,
            triangle_material: vec![0; n],
            triangles,
            materials: Vec::new(),
        })
    }
}

/// Newell's normal of a polygon (unit, or zero when degenerate): robust for
/// non-planar and concave polygons, unlike the normal of any one triangle.
pub fn newell_normal(points: &[Vec3]) -> Vec3 {
    let mut n = Vec3::ZERO;
    for (i, a) in points.iter().enumerate() {
        let b = points[(i + 1) % points.len()];
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    n.normalize_or_zero()
}
