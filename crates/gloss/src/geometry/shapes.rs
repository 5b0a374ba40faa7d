//! Built-in shapes by name: the Utah teapot and the usual primitives.
//!
//! Input: a [`Shape`] with its parameters. Output: a [`Mesh`] centred on the
//! origin (the teapot and nothing else sits on y = 0, see [`super::teapot`]),
//! counter-clockwise seen from outside, with unit outward normals, uvs in
//! [0, 1], every triangle in a polygon (quads are one polygon of two
//! triangles; caps are one n-gon), and no materials (slot 0 everywhere).
//!
//! Conventions shared by the round shapes, chosen to agree with the sphere
//! and cylinder S-maps of conventions §7: the azimuth φ = 2π(u − 0.5) is measured so
//! that a point is (r·sin φ, y, r·cos φ) — u = 0 and u = 1 are the seam at −z,
//! u = 0.5 faces +z — and v runs up (0 at the bottom, 1 at the top). The seam
//! column is duplicated (u = 0 and u = 1) with bit-identical positions, and
//! poles get one vertex per segment (with the segment's mid u) at exactly the
//! same point, so that welding by position closes the surface.
//!
//! Parameters are clamped to sane ranges rather than rejected (this function
//! cannot fail): segments 3..=4096, rings 2..=4096, plane subdivisions
//! 1..=4096, icosphere subdivisions 0..=8, teapot level 1..=256; sizes are
//! used as their absolute values.

use std::collections::HashMap;
use std::f32::consts::{PI, TAU};

use glam::{Vec2, Vec3};

use crate::math;

use crate::geometry::{newell_normal, teapot, Mesh, MeshParts, Polygon};

const MAX_SEGMENTS: u32 = 4096;
const MAX_ICO_SUBDIVISIONS: u32 = 8;

/// A built-in shape with its parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// The Utah teapot from its 32 bicubic Bezier patches, `level` segments per patch side.
    Teapot {
        /// Segments per patch side, clamped to 1..=256 (the scene file takes 1 – 64, default 8).
        level: u32,
    },
    /// A latitude-longitude sphere, poles on ±y.
    UvSphere {
        /// Radius (its absolute value).
        radius: f32,
        /// Columns around the y axis, clamped to 3..=4096.
        segments: u32,
        /// Bands from pole to pole, clamped to 2..=4096.
        rings: u32,
    },
    /// A subdivided icosahedron, its vertices on the sphere of `radius`.
    Icosphere {
        /// Radius (its absolute value).
        radius: f32,
        /// Times each triangle is split into four, clamped to 0..=8 (0: the 20-face icosahedron).
        subdivisions: u32,
    },
    /// Axis-aligned cube with edge `size`, 6 quads (one polygon per face).
    Cube {
        /// Edge length (its absolute value): the cube spans [−size/2, size/2]³.
        size: f32,
    },
    /// Axis y, from −height/2 to +height/2.
    Cylinder {
        /// Radius (its absolute value).
        radius: f32,
        /// Length along y (its absolute value).
        height: f32,
        /// Side quads around the axis, clamped to 3..=4096.
        segments: u32,
        /// Whether both ends are closed by a flat n-gon cap.
        capped: bool,
    },
    /// Axis y, apex at +height/2.
    Cone {
        /// Radius of the base, at y = −height/2 (its absolute value).
        radius: f32,
        /// Base to apex along y (its absolute value).
        height: f32,
        /// Side triangles around the axis, clamped to 3..=4096.
        segments: u32,
        /// Whether the base is closed by a flat n-gon cap.
        capped: bool,
    },
    /// Around the y axis.
    Torus {
        /// Distance from the y axis to the centre of the tube (its absolute value).
        major: f32,
        /// Radius of the tube (its absolute value).
        minor: f32,
        /// Steps around the y axis, clamped to 3..=4096.
        segments_major: u32,
        /// Steps around the tube, clamped to 3..=4096.
        segments_minor: u32,
    },
    /// In the xz plane, normal +y, `size` × `size`, `subdivisions` quads per side.
    Plane {
        /// Edge length (its absolute value): x and z span [−size/2, size/2].
        size: f32,
        /// Quads per side, clamped to 1..=4096.
        subdivisions: u32,
    },
}

impl Shape {
    /// Tessellates the shape.
    ///
    /// ```
    /// use gloss::Shape;
    /// use glam::Vec3;
    /// let cube = Shape::Cube { size: 2.0 }.mesh();
    /// assert_eq!(cube.triangles.len(), 12);
    /// assert_eq!(cube.polygons.len(), 6); // one polygon per face
    /// assert_eq!(cube.bounds(), Some((Vec3::splat(-1.0), Vec3::splat(1.0))));
    /// assert_eq!(cube.normals.len(), cube.positions.len()); // unit outward normals
    /// ```
    pub fn mesh(&self) -> Mesh {
        let seg = |s: u32| s.clamp(3, MAX_SEGMENTS) as usize;
        match *self {
            Shape::Teapot { level } => teapot::mesh(level),
            Shape::UvSphere {
                radius,
                segments,
                rings,
            } => uv_sphere(
                radius.abs(),
                seg(segments),
                rings.clamp(2, MAX_SEGMENTS) as usize,
            ),
            Shape::Icosphere {
                radius,
                subdivisions,
            } => icosphere(radius.abs(), subdivisions.min(MAX_ICO_SUBDIVISIONS)),
            Shape::Cube { size } => cube(size.abs()),
            Shape::Cylinder {
                radius,
                height,
                segments,
                capped,
            } => cylinder(radius.abs(), height.abs(), seg(segments), capped),
            Shape::Cone {
                radius,
                height,
                segments,
                capped,
            } => cone(radius.abs(), height.abs(), seg(segments), capped),
            Shape::Torus {
                major,
                minor,
                segments_major,
                segments_minor,
            } => torus(
                major.abs(),
                minor.abs(),
                seg(segments_major),
                seg(segments_minor),
            ),
            Shape::Plane { size, subdivisions } => {
                plane(size.abs(), subdivisions.clamp(1, MAX_SEGMENTS) as usize)
            }
        }
    }
}

impl Shape {
    /// At least the vertices, triangles and polygons [`Shape::mesh`] makes,
    /// from the parameters alone: what a memory budget counts before the
    /// mesh is built (docs/robustness.md, "Budgets").
    ///
    /// ```
    /// use gloss::Shape;
    /// let plane = Shape::Plane { size: 1.0, subdivisions: 4096 };
    /// assert_eq!(plane.counts(), (4097 * 4097, 2 * 4096 * 4096, 4096 * 4096));
    /// let m = Shape::UvSphere { radius: 1.0, segments: 7, rings: 5 }.mesh();
    /// let (v, t, p) = Shape::UvSphere { radius: 1.0, segments: 7, rings: 5 }.counts();
    /// assert!(m.positions.len() as u64 <= v && m.triangles.len() as u64 <= t);
    /// assert!(m.polygons.len() as u64 <= p);
    /// ```
    pub fn counts(&self) -> (u64, u64, u64) {
        let seg = |s: u32| s.clamp(3, MAX_SEGMENTS) as u64;
        match *self {
            Shape::Teapot { level } => {
                let n = level.clamp(1, teapot::MAX_LEVEL) as u64;
                (32 * (n + 1) * (n + 1), 64 * n * n, 32 * n * n)
            }
            Shape::UvSphere {
                segments, rings, ..
            } => {
                let (s, r) = (seg(segments), rings.clamp(2, MAX_SEGMENTS) as u64);
                ((r + 1) * (s + 1) + 2 * s, 2 * s * r, s * r)
            }
            Shape::Icosphere { subdivisions, .. } => {
                let f = 20u64 << (2 * subdivisions.min(MAX_ICO_SUBDIVISIONS));
                (f / 2 + 2, f, f)
            }
            Shape::Cube { .. } => (24, 12, 6),
            Shape::Cylinder { segments, .. } | Shape::Cone { segments, .. } => {
                let s = seg(segments);
                (4 * s + 2, 4 * s, s + 2)
            }
            Shape::Torus {
                segments_major,
                segments_minor,
                ..
            } => {
                let (a, b) = (seg(segments_major), seg(segments_minor));
                ((a + 1) * (b + 1), 2 * a * b, a * b)
            }
            Shape::Plane { subdivisions, .. } => {
                let n = subdivisions.clamp(1, MAX_SEGMENTS) as u64;
                ((n + 1) * (n + 1), 2 * n * n, n * n)
            }
        }
    }
}

/// Collects vertices and convex polygons (fan-triangulated).
#[derive(Default)]
struct Builder {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    triangles: Vec<[u32; 3]>,
    triangle_polygon: Vec<u32>,
    polygons: Vec<Polygon>,
}

impl Builder {
    fn vertex(&mut self, p: Vec3, n: Vec3, uv: Vec2) -> u32 {
        self.positions.push(p);
        self.normals.push(n.normalize_or(Vec3::Y));
        self.uvs.push(uv.clamp(Vec2::ZERO, Vec2::ONE));
        (self.positions.len() - 1) as u32
    }

    /// A convex polygon, corners counter-clockwise from outside.
    fn polygon(&mut self, ring: &[u32]) {
        let pts: Vec<Vec3> = ring.iter().map(|&i| self.positions[i as usize]).collect();
        let id = self.polygons.len() as u32;
        self.polygons.push(Polygon {
            normal: newell_normal(&pts),
            centroid: pts.iter().copied().sum::<Vec3>() / pts.len() as f32,
        });
        for k in 1..ring.len().saturating_sub(1) {
            self.triangles.push([ring[0], ring[k], ring[k + 1]]);
            self.triangle_polygon.push(id);
        }
    }

    fn finish(self, name: &str) -> Mesh {
        let t = self.triangles.len();
        Mesh::from_parts_unchecked(MeshParts {
            name: name.into(),
            positions: self.positions,
            normals: self.normals,
            uvs: self.uvs,
            tangents: Vec::new(),
            triangles: self.triangles,
            triangle_polygon: self.triangle_polygon,
            polygons: self.polygons,
            triangle_material: vec![0; t],
            materials: Vec::new(),
        })
    }
}

/// Azimuth of column `s` of `n`: φ = 2π(s/n − 0.5), as (sin φ, cos φ); the last
/// column repeats the first bit for bit (the seam).
fn azimuth(s: usize, n: usize) -> (f32, f32) {
    let phi = TAU * ((s % n) as f32 / n as f32 - 0.5);
    math::sin_cos(phi)
}

fn uv_sphere(radius: f32, segments: usize, rings: usize) -> Mesh {
    let mut b = Builder::default();
    // Ring r (1..rings) at polar angle θ = πr/rings from +y; column s at azimuth φ.
    let cols = segments + 1;
    let first = b.positions.len() as u32;
    for r in 1..rings {
        let (st, ct) = math::sin_cos(PI * r as f32 / rings as f32);
        for s in 0..=segments {
            let (sp, cp) = azimuth(s, segments);
            let n = Vec3::new(st * sp, ct, st * cp);
            b.vertex(
                n * radius,
                n,
                Vec2::new(s as f32 / segments as f32, 1.0 - r as f32 / rings as f32),
            );
        }
    }
    let ring = |r: usize, s: usize| first + ((r - 1) * cols + s) as u32;
    let top: Vec<u32> = (0..segments)
        .map(|s| {
            b.vertex(
                Vec3::Y * radius,
                Vec3::Y,
                Vec2::new((s as f32 + 0.5) / segments as f32, 1.0),
            )
        })
        .collect();
    let bottom: Vec<u32> = (0..segments)
        .map(|s| {
            b.vertex(
                -Vec3::Y * radius,
                -Vec3::Y,
                Vec2::new((s as f32 + 0.5) / segments as f32, 0.0),
            )
        })
        .collect();
    // Going down a meridian then along +φ turns counter-clockwise about the
    // outward normal: (r, s) → (r+1, s) → (r+1, s+1) → (r, s+1).
    for s in 0..segments {
        b.polygon(&[top[s], ring(1, s), ring(1, s + 1)]);
    }
    for r in 1..rings - 1 {
        for s in 0..segments {
            b.polygon(&[
                ring(r, s),
                ring(r + 1, s),
                ring(r + 1, s + 1),
                ring(r, s + 1),
            ]);
        }
    }
    for s in 0..segments {
        b.polygon(&[ring(rings - 1, s), bottom[s], ring(rings - 1, s + 1)]);
    }
    b.finish("uv_sphere")
}

fn icosphere(radius: f32, subdivisions: u32) -> Mesh {
    let t = (1.0 + 5.0f32.sqrt()) / 2.0;
    let mut dirs: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    // Make every face counter-clockwise from outside: its normal along its centroid.
    for f in &mut faces {
        let [a, b, c] = f.map(|i| dirs[i as usize]);
        if (b - a).cross(c - a).dot(a + b + c) < 0.0 {
            f.swap(1, 2);
        }
    }
    // Each step splits a triangle into four at its edge midpoints, pushed out
    // to the sphere; a midpoint is shared by the two faces of its edge.
    for _ in 0..subdivisions {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::with_capacity(faces.len() * 4);
        for f in &faces {
            let mut m = [0u32; 3];
            for k in 0..3 {
                let (a, c) = (f[k], f[(k + 1) % 3]);
                let key = (a.min(c), a.max(c));
                m[k] = *mid.entry(key).or_insert_with(|| {
                    dirs.push((dirs[a as usize] + dirs[c as usize]).normalize());
                    (dirs.len() - 1) as u32
                });
            }
            next.push([f[0], m[0], m[2]]);
            next.push([m[0], f[1], m[1]]);
            next.push([m[2], m[1], f[2]]);
            next.push([m[0], m[1], m[2]]);
        }
        faces = next;
    }
    let mut b = Builder::default();
    for d in &dirs {
        // The sphere S-map of conventions §7: u = 0.5 + atan2(x, z)/2π, v = 0.5 + asin(y)/π.
        // (Triangles across the u seam wrap; use a two-part mapping for textures.)
        let uv = Vec2::new(
            0.5 + math::atan2(d.x, d.z) / TAU,
            0.5 + math::asin(d.y.clamp(-1.0, 1.0)) / PI,
        );
        b.vertex(*d * radius, *d, uv);
    }
    for f in &faces {
        b.polygon(f);
    }
    b.finish("icosphere")
}

fn cube(size: f32) -> Mesh {
    let h = size * 0.5;
    let mut b = Builder::default();
    // (normal, u axis, v axis) with u × v = normal, so the corners
    // (−u−v, +u−v, +u+v, −u+v) run counter-clockwise about the normal.
    let faces = [
        (Vec3::X, -Vec3::Z, Vec3::Y),
        (-Vec3::X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::X, -Vec3::Z),
        (-Vec3::Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (-Vec3::Z, -Vec3::X, Vec3::Y),
    ];
    for (n, u, v) in faces {
        let ring: Vec<u32> = [(-1.0f32, -1.0f32), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .iter()
            .map(|&(a, c)| {
                b.vertex(
                    (n + u * a + v * c) * h,
                    n,
                    Vec2::new((a + 1.0) * 0.5, (c + 1.0) * 0.5),
                )
            })
            .collect();
        b.polygon(&ring);
    }
    b.finish("cube")
}

/// A flat cap at height y, normal ±y, as one n-gon polygon with its own vertices.
fn cap(b: &mut Builder, radius: f32, y: f32, segments: usize, up: bool) {
    let n = if up { Vec3::Y } else { -Vec3::Y };
    let mut ring: Vec<u32> = (0..segments)
        .map(|s| {
            let (sp, cp) = azimuth(s, segments);
            // Planar uvs seen from outside: u along +x, v along −z (top) or +z (bottom).
            let v = if up { 0.5 - cp * 0.5 } else { 0.5 + cp * 0.5 };
            b.vertex(
                Vec3::new(radius * sp, y, radius * cp),
                n,
                Vec2::new(0.5 + sp * 0.5, v),
            )
        })
        .collect();
    // Increasing φ is counter-clockwise about +y; the bottom cap runs backwards.
    if !up {
        ring.reverse();
    }
    b.polygon(&ring);
}

fn cylinder(radius: f32, height: f32, segments: usize, capped: bool) -> Mesh {
    let mut b = Builder::default();
    let h = height * 0.5;
    let col = |b: &mut Builder, y: f32, v: f32| -> Vec<u32> {
        (0..=segments)
            .map(|s| {
                let (sp, cp) = azimuth(s, segments);
                b.vertex(
                    Vec3::new(radius * sp, y, radius * cp),
                    Vec3::new(sp, 0.0, cp),
                    Vec2::new(s as f32 / segments as f32, v),
                )
            })
            .collect()
    };
    let lo = col(&mut b, -h, 0.0);
    let hi = col(&mut b, h, 1.0);
    // Along +φ then up is counter-clockwise about the outward radial normal.
    for s in 0..segments {
        b.polygon(&[lo[s], lo[s + 1], hi[s + 1], hi[s]]);
    }
    if capped {
        cap(&mut b, radius, h, segments, true);
        cap(&mut b, radius, -h, segments, false);
    }
    b.finish("cylinder")
}

fn cone(radius: f32, height: f32, segments: usize, capped: bool) -> Mesh {
    let mut b = Builder::default();
    let h = height * 0.5;
    // The side's outward normal at azimuth φ is ∝ (height·sin φ, radius, height·cos φ).
    let side_normal =
        |sp: f32, cp: f32| Vec3::new(height * sp, radius, height * cp).normalize_or(Vec3::Y);
    let base: Vec<u32> = (0..=segments)
        .map(|s| {
            let (sp, cp) = azimuth(s, segments);
            b.vertex(
                Vec3::new(radius * sp, -h, radius * cp),
                side_normal(sp, cp),
                Vec2::new(s as f32 / segments as f32, 0.0),
            )
        })
        .collect();
    for s in 0..segments {
        let phi = TAU * ((s as f32 + 0.5) / segments as f32 - 0.5);
        let (sp, cp) = math::sin_cos(phi);
        let apex = b.vertex(
            Vec3::new(0.0, h, 0.0),
            side_normal(sp, cp),
            Vec2::new((s as f32 + 0.5) / segments as f32, 1.0),
        );
        b.polygon(&[base[s], base[s + 1], apex]);
    }
    if capped {
        cap(&mut b, radius, -h, segments, false);
    }
    b.finish("cone")
}

fn torus(major: f32, minor: f32, seg_major: usize, seg_minor: usize) -> Mesh {
    let mut b = Builder::default();
    let cols = seg_minor + 1;
    // φ around the y axis (as the sphere), θ around the tube from its outer equator:
    // P = ((R + r cos θ) sin φ, r sin θ, (R + r cos θ) cos φ), N = (cos θ sin φ, sin θ, cos θ cos φ).
    for i in 0..=seg_major {
        let (sp, cp) = azimuth(i, seg_major);
        for j in 0..=seg_minor {
            let (st, ct) = math::sin_cos(TAU * ((j % seg_minor) as f32 / seg_minor as f32));
            let rho = major + minor * ct;
            b.vertex(
                Vec3::new(rho * sp, minor * st, rho * cp),
                Vec3::new(ct * sp, st, ct * cp),
                Vec2::new(i as f32 / seg_major as f32, j as f32 / seg_minor as f32),
            );
        }
    }
    let at = |i: usize, j: usize| (i * cols + j) as u32;
    // Along +φ then along +θ is counter-clockwise about the outward normal.
    for i in 0..seg_major {
        for j in 0..seg_minor {
            b.polygon(&[at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    b.finish("torus")
}

fn plane(size: f32, n: usize) -> Mesh {
    let mut b = Builder::default();
    for i in 0..=n {
        for j in 0..=n {
            let (fx, fz) = (i as f32 / n as f32, j as f32 / n as f32);
            // u along +x, v along −z (so v is "up" seen from above with −z ahead).
            b.vertex(
                Vec3::new(size * (fx - 0.5), 0.0, size * (fz - 0.5)),
                Vec3::Y,
                Vec2::new(fx, 1.0 - fz),
            );
        }
    }
    let at = |i: usize, j: usize| (i * (n + 1) + j) as u32;
    // +z then +x turns counter-clockwise about +y.
    for i in 0..n {
        for j in 0..n {
            b.polygon(&[at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j)]);
        }
    }
    b.finish("plane")
}
