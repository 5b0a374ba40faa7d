//! Vertex normals (conventions §5): the lecture's average of unit face normals, area
//! or angle weighting, and a crease angle that splits vertices.
//!
//! Input: a mesh and [`NormalOptions`]. Output: the same mesh with one unit
//! normal per vertex; with a crease angle some vertices are duplicated (with
//! their uv) and the triangles re-indexed, everything else is unchanged.
//!
//! Rules, in the order they apply:
//! - `File` keeps the mesh's normals when it has a full set; otherwise it is
//!   `Average` with the crease angle given, else [`DEFAULT_CREASE_DEG`], so
//!   that a box from a file without normals looks like a box. (A crease
//!   angle does not split file normals.) `Average` itself, the lecture's
//!   rule, has no crease unless one is given.
//! - The faces are the mesh's *polygons*: a quad split into two triangles
//!   counts once at each of its corners, not twice, as the lecture's rule is
//!   about the polygons meeting at a vertex. A polygon's normal is its vector
//!   area Σ (b − a) × (c − a) over its triangles — for a planar polygon the
//!   direction of Newell's normal — so it is computed from the geometry, not
//!   trusted from `Polygon::normal`. (If `triangle_polygon` is inconsistent,
//!   each triangle is its own face.)
//! - Faces meet at a vertex when they touch the same *position*: vertices with
//!   bit-identical positions (−0 = +0) are one point, so seams duplicated for
//!   uvs stay smooth.
//! - Weights: `Average` sums unit face normals; `Area` sums the vector areas
//!   (un-normalised cross products); `Angle` sums unit normals times the
//!   polygon's interior angle at the vertex (the sum of its triangles' angles
//!   there).
//! - Crease angle `a`: at each point the faces are grouped greedily in face
//!   order — a face joins the first group whose first face's normal is within
//!   `a` of its own, else it starts a new group — and each group gets its own
//!   normal; a vertex whose corners fall in several groups is duplicated.
//!   A cube with 30° stays flat, a fine sphere stays smooth.
//! - Degenerate (zero-area or non-finite) faces contribute nothing. If a sum
//!   vanishes, the normal is that of the group's first face; a vertex with no
//!   usable face gets (0, 0, 1). Never NaN.
//!
//! Deterministic: the grouping is by sorting integer keys, every sum runs in a
//! fixed order, so the same input gives the same bits on any thread count.

use std::collections::HashMap;

use glam::Vec3;

use crate::exec;
use crate::geometry::Mesh;
use crate::math;

/// Where vertex normals come from (conventions §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum NormalSource {
    /// The file's normals where it has them, else [`NormalSource::Average`].
    #[default]
    File,
    /// The lecture's rule: normalised sum of the unit face normals.
    Average,
    /// Sum of the un-normalised face normals (weighted by area).
    Area,
    /// Unit face normals weighted by the face's angle at the vertex.
    Angle,
}

/// How vertex normals are made for an object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalOptions {
    /// Where the normals come from (the scene file's `normals` key).
    pub source: NormalSource,
    /// Faces whose normals differ by more than this (degrees; the scene
    /// file's `crease_angle`) do not share a vertex normal. `None`: no
    /// crease, every vertex is smooth.
    pub crease_deg: Option<f32>,
}

impl Default for NormalOptions {
    fn default() -> Self {
        NormalOptions {
            source: NormalSource::File,
            crease_deg: None,
        }
    }
}

/// The crease angle (degrees) of a mesh whose file has no normals, when
/// none is given: 60°, so faces meeting at 90° (a box, a cylinder's caps)
/// stay flat while the teapot, a 12-sided cylinder's sides (30° apart) and
/// an icosphere of one subdivision (≈ 42°) stay smooth.
pub const DEFAULT_CREASE_DEG: f32 = 60.0;

/// Normal of a vertex that no usable face touches.
pub const FALLBACK_NORMAL: Vec3 = Vec3::Z;

/// How each face's normal is weighted in a vertex's sum.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Weighting {
    Unit,
    Area,
    Angle,
}

/// Returns `mesh` with final per-vertex normals as `opts` asks.
pub fn apply(mesh: &Mesh, opts: NormalOptions) -> Mesh {
    let weighting = match opts.source {
        NormalSource::File if has_full_normals(mesh) => return mesh.clone(),
        NormalSource::File | NormalSource::Average => Weighting::Unit,
        NormalSource::Area => Weighting::Area,
        NormalSource::Angle => Weighting::Angle,
    };
    let crease = match opts.source {
        NormalSource::File => opts.crease_deg.or(Some(DEFAULT_CREASE_DEG)),
        _ => opts.crease_deg,
    };
    // cos of the crease angle; `None` (or a non-finite angle): one group per point.
    let crease_cos = crease
        .filter(|a| a.is_finite())
        .map(|a| math::cos(a.clamp(0.0, 180.0).to_radians()));
    compute(mesh, weighting, crease_cos)
}

fn has_full_normals(mesh: &Mesh) -> bool {
    !mesh.normals.is_empty() && mesh.normals.len() == mesh.positions.len()
}

/// Position bits as an integer key, with −0 folded onto +0.
fn position_key(p: Vec3) -> [u32; 3] {
    [
        (p.x + 0.0).to_bits(),
        (p.y + 0.0).to_bits(),
        (p.z + 0.0).to_bits(),
    ]
}

/// Interior angle at `a` of the triangle (a, b, c), 0 when undefined.
fn corner_angle(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let (e1, e2) = (b - a, c - a);
    // atan2(|e1 × e2|, e1 · e2) is accurate for tiny and near-straight angles.
    let angle = math::atan2(e1.cross(e2).length(), e1.dot(e2));
    if angle.is_finite() {
        angle
    } else {
        0.0
    }
}

fn compute(mesh: &Mesh, weighting: Weighting, crease_cos: Option<f32>) -> Mesh {
    let n = mesh.positions.len();
    let tris = &mesh.triangles;
    let valid_tri = |t: &[u32; 3]| t.iter().all(|&i| (i as usize) < n);

    // 1. Points: vertices grouped by position bits (sort, then number the runs).
    let mut order: Vec<(u32, u32, u32, u32)> = mesh
        .positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let [x, y, z] = position_key(*p);
            (x, y, z, i as u32)
        })
        .collect();
    exec::sort_unstable(&mut order);
    let mut point = vec![0u32; n];
    let mut points = 0u32;
    for (k, e) in order.iter().enumerate() {
        if k > 0 && (order[k - 1].0, order[k - 1].1, order[k - 1].2) != (e.0, e.1, e.2) {
            points += 1;
        }
        point[e.3 as usize] = points;
    }
    drop(order);

    // 2. Faces: the polygons, or each triangle if the polygon table is unusable.
    let by_polygon = mesh.triangle_polygon.len() == tris.len()
        && mesh
            .triangle_polygon
            .iter()
            .all(|&p| (p as usize) < mesh.polygons.len());
    let face_of = |t: usize| {
        if by_polygon {
            mesh.triangle_polygon[t] as usize
        } else {
            t
        }
    };
    let faces = if by_polygon {
        mesh.polygons.len()
    } else {
        tris.len()
    };
    // Vector area (×2) of each face: Σ (b − a) × (c − a) over its triangles.
    let mut area = vec![Vec3::ZERO; faces];
    for (t, tri) in tris.iter().enumerate() {
        if !valid_tri(tri) {
            continue;
        }
        let [a, b, c] = tri.map(|i| mesh.positions[i as usize]);
        let cross = (b - a).cross(c - a);
        if cross.is_finite() {
            area[face_of(t)] += cross;
        }
    }
    let unit: Vec<Vec3> = area.iter().map(|a| a.normalize_or_zero()).collect();

    // 3. Corners sorted by (point, face): each run of one face at one point is
    //    that face's single contribution there.
    let mut corners: Vec<(u64, u64)> = Vec::with_capacity(tris.len() * 3);
    for (t, tri) in tris.iter().enumerate() {
        if !valid_tri(tri) {
            continue;
        }
        for (k, &v) in tri.iter().enumerate() {
            let key = ((point[v as usize] as u64) << 32) | face_of(t) as u64;
            corners.push((key, (t * 3 + k) as u64));
        }
    }
    exec::sort_unstable(&mut corners);

    // 4. Per point: group its faces (crease), sum each group's weighted normals.
    let mut corner_group = vec![u32::MAX; tris.len() * 3];
    let mut group_normal: Vec<Vec3> = Vec::new();
    let mut i = 0;
    while i < corners.len() {
        let pt = corners[i].0 >> 32;
        let mut j = i;
        while j < corners.len() && corners[j].0 >> 32 == pt {
            j += 1;
        }
        // (seed unit normal, weighted sum) per group of this point.
        let mut groups: Vec<(Vec3, Vec3)> = Vec::new();
        let first_group = group_normal.len() as u32;
        let mut f0 = i;
        while f0 < j {
            let face = (corners[f0].0 & 0xffff_ffff) as usize;
            let mut f1 = f0;
            while f1 < j && (corners[f1].0 & 0xffff_ffff) as usize == face {
                f1 += 1;
            }
            let u = unit[face];
            let weight = match weighting {
                Weighting::Unit => u,
                Weighting::Area => area[face] * 0.5,
                Weighting::Angle => {
                    // The polygon's interior angle: its triangles' angles at this point.
                    let angle: f32 = corners[f0..f1]
                        .iter()
                        .map(|&(_, c)| {
                            let (t, k) = ((c / 3) as usize, (c % 3) as usize);
                            let tri = tris[t];
                            let p = |m: usize| mesh.positions[tri[(k + m) % 3] as usize];
                            corner_angle(p(0), p(1), p(2))
                        })
                        .sum();
                    u * angle
                }
            };
            let g = if u == Vec3::ZERO {
                // A degenerate face adds nothing; its corners join the first group.
                if groups.is_empty() {
                    groups.push((Vec3::ZERO, Vec3::ZERO));
                }
                0
            } else {
                let found = match crease_cos {
                    None => (!groups.is_empty()).then_some(0),
                    Some(c) => groups
                        .iter()
                        .position(|(seed, _)| *seed == Vec3::ZERO || seed.dot(u) >= c),
                };
                match found {
                    Some(g) => {
                        if groups[g].0 == Vec3::ZERO {
                            groups[g].0 = u;
                        }
                        groups[g].1 += weight;
                        g
                    }
                    None => {
                        groups.push((u, weight));
                        groups.len() - 1
                    }
                }
            };
            for &(_, c) in &corners[f0..f1] {
                corner_group[c as usize] = first_group + g as u32;
            }
            f0 = f1;
        }
        for (seed, sum) in groups {
            let fallback = if seed == Vec3::ZERO {
                FALLBACK_NORMAL
            } else {
                seed
            };
            group_normal.push(sum.normalize_or(fallback));
        }
        i = j;
    }

    // 5. Vertices: the first group seen at a vertex keeps its index, any other
    //    group gets a copy of the vertex (appended in corner order).
    let mut out = mesh.parts.clone();
    out.normals = vec![FALLBACK_NORMAL; n];
    // Tangents belong to the old normals.
    out.tangents.clear();
    let mut primary = vec![u32::MAX; n];
    let mut copies: HashMap<(u32, u32), u32> = HashMap::new();
    let has_uvs = mesh.uvs.len() == n;
    for (t, tri) in out.triangles.iter_mut().enumerate() {
        for (k, v) in tri.iter_mut().enumerate() {
            let g = corner_group[t * 3 + k];
            if g == u32::MAX {
                continue; // a triangle with an index out of range
            }
            let vi = *v as usize;
            if primary[vi] == u32::MAX {
                primary[vi] = g;
                out.normals[vi] = group_normal[g as usize];
            } else if primary[vi] != g {
                *v = *copies.entry((*v, g)).or_insert_with(|| {
                    out.positions.push(mesh.positions[vi]);
                    out.normals.push(group_normal[g as usize]);
                    if has_uvs {
                        out.uvs.push(mesh.uvs[vi]);
                    }
                    (out.positions.len() - 1) as u32
                });
            }
        }
    }
    if !has_uvs {
        out.uvs.clear();
    }
    Mesh::from_parts_unchecked(out)
}

impl Mesh {
    /// This mesh, or — when it has no normals — a copy with the lecture's
    /// averaged normals, made on first use and kept with the mesh, so a
    /// scene rendered many times makes it once.
    pub(crate) fn with_normals(&self) -> &Mesh {
        if !self.normals.is_empty() {
            return self;
        }
        self.derived.with_normals.get_or_init(|| {
            Box::new(apply(
                self,
                NormalOptions {
                    source: NormalSource::Average,
                    crease_deg: None,
                },
            ))
        })
    }
}

#[cfg(test)]
mod derived_tests {
    use super::*;
    use glam::Vec2;

    /// The averaged normals and the tangents a mesh is drawn with are made
    /// once and kept with it: asking again gives the same mesh, not a new one.
    #[test]
    fn drawing_normals_and_tangents_are_made_once_per_mesh() {
        let m = Mesh::from_triangles(
            "quad",
            vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            vec![],
            vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
            vec![[0, 1, 2], [0, 2, 3]],
        )
        .unwrap();
        let a = m.with_normals();
        assert!(std::ptr::eq(a, m.with_normals()));
        assert_eq!(a.normals, vec![Vec3::Z; 4]);
        let t = a.with_tangents();
        assert!(std::ptr::eq(t, a.with_tangents()));
        assert_eq!(t.tangents.len(), 4);
        assert!((t.tangents[0].truncate() - Vec3::X).length() < 1e-6);
        // A mesh that has what is asked for is its own drawing mesh.
        assert!(std::ptr::eq(t, t.with_normals()) && std::ptr::eq(t, t.with_tangents()));
        // A clone starts afresh (its parts may be edited into another mesh).
        let c = m.clone();
        assert!(!std::ptr::eq(c.with_normals(), a));
        assert_eq!(c.with_normals().normals, a.normals);
    }
}
