//! Stage 3 — two-part texture mapping (conventions §7): texture coordinates for an
//! object point from an intermediate surface, as S-map × O-map.
//!
//! Contract:
//! - Input: an object point `p` with its normal `n`, the object's centroid and
//!   the eye, all in object space, and a [`TwoPart`]: an intermediate
//!   [`Surface`] in a [`Frame`] (centre c, orthonormal right-handed axes x, y,
//!   z, a size) and an [`OMapping`].
//! - Output: [`TwoPart::map`] gives `Some(MapHit)` — the point q on the
//!   intermediate surface, its (u, v) and, for the box, the face — or `None`
//!   when the O-map's ray misses the surface (the open top of a cylinder, a
//!   plane seen edge-on, a zero direction): the caller then uses the
//!   material's `miss_color`. Never NaN for finite input: every division and
//!   `asin` is guarded.
//! - Pure functions, no allocation. The arithmetic is done in f64 and the
//!   result rounded to f32 once.
//!
//! **S-maps.** In frame coordinates q = c + a·x + b·y + d·z:
//!
//! | surface | geometry | u | v |
//! |---|---|---|---|
//! | plane | the infinite plane d = 0, normal z; size.x = w, size.y = h | a/w + 0.5 | b/h + 0.5 |
//! | cylinder | a² + d² = r², \|b\| ≤ h/2, open at both ends; size.x = r, size.y = h | 0.5 + atan2(a, d)/2π | b/h + 0.5 |
//! | sphere | a² + b² + d² = r²; size.x = r | 0.5 + atan2(a, d)/2π | 0.5 + asin(b/‖q − c‖)/π |
//! | box | \|a\| ≤ size.x, \|b\| ≤ size.y, \|d\| ≤ size.z (half sizes) | see [`cube_face_uv`] | |
//!
//! So the +z direction is the middle of a sphere or cylinder texture
//! (u = 0.5), +x is u = 0.75, −z is the u seam (u = 0 ≡ 1; see [`wrap_du`]),
//! and the sphere's north pole (+y) is v = 1. The plane's (u, v) leave [0, 1]
//! outside its w × h rectangle; the texture's wrap mode decides what is seen.
//!
//! **O-maps** pick q (the lecture's four, conventions §7):
//! 1. [`OMapping::Normal`]: the ray p + t·n̂ meets the surface.
//! 2. [`OMapping::Centroid`]: the ray centroid + t·(p − centroid)/‖p − centroid‖
//!    meets the surface. It starts at the centroid, so for a closed convex
//!    surface around the centroid there is exactly one hit whether p is inside
//!    or outside the surface; p = centroid has no direction and misses.
//! 3. [`OMapping::SurfaceNormal`]: the point of the surface whose normal line
//!    passes through p. Plane: the orthogonal projection. Cylinder: radially
//!    out from the axis at p's height (a miss beyond the height). Sphere:
//!    radially out from its centre. A point on the axis or at the centre,
//!    where every direction qualifies, takes the +z direction (u = 0.5).
//!    Box: every point inside the box lies on a normal line of all six faces,
//!    so the face is chosen by the object normal's dominant axis and sign (as
//!    Blender's box projection), and q is p projected along that face's
//!    normal; a projection that falls outside the face misses.
//! 4. [`OMapping::Reflection`]: the reflected view ray p + t·r,
//!    r = I − 2(n̂·I)n̂, I = normalize(p − E). [`TwoPart::environment`] and
//!    [`environment_uv`] put the surface at infinity: only r matters.
//!
//! **Rays** (O-maps 1, 2, 4) are intersected exactly: the hit is the nearest
//! root with t ≥ −ε, ε = 10⁻⁵ × the frame's largest size, so a ray that starts
//! on the surface hits it where it starts (q = p) and a ray that starts inside
//! a closed surface hits it from inside. A ray parallel to the plane, or one
//! leaving through the open end of the cylinder, misses.
//!
//! **Box blend** ([`box_weights`], [`TwoPart::box_projections`]): the box face
//! chosen by the normal jumps at the box's edges; with blend > 0 the three
//! axis projections are mixed with weights that ramp smoothly across the
//! edges, in the spirit of Blender's box projection blend.

use glam::{DVec3, Vec2, Vec3};

use crate::error::{Error, Result};
use crate::math;

/// An intermediate surface (conventions §7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Surface {
    /// The plane through the frame's centre with normal z; size (w, h, depth).
    Plane,
    /// Radius r around the frame's y axis, height h, open at both ends; size (r, h, r).
    Cylinder,
    /// Radius size.x about the frame's centre.
    Sphere,
    /// The box of half sizes size.x, size.y, size.z along the frame's axes.
    Box,
}

/// How an object point picks its point on the intermediate surface (conventions §7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OMapping {
    /// 1: along the object's normal.
    Normal,
    /// 2: along the line from the object's centroid through the point.
    Centroid,
    /// 3: along the intermediate surface's own normal (a projection).
    SurfaceNormal,
    /// 4: along the reflected view ray (environment mapping at infinity).
    Reflection,
}

/// Where an intermediate surface sits in object space.
///
/// Invariants (checked by [`Frame::new`], kept by [`Frame::fit`]): finite
/// centre; x, y, z unit, mutually orthogonal and right-handed (x × y = z);
/// every size component finite and > 0. The size means, per surface:
/// plane (w, h, depth) — depth is used only by [`TwoPart::environment`], the
/// distance at which the plane at infinity is seen; cylinder (r, h, r);
/// sphere (r, r, r) — only size.x is read; box: the three half sizes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    centre: Vec3,
    x: Vec3,
    y: Vec3,
    z: Vec3,
    size: Vec3,
}

/// Tolerance of the axis checks in [`Frame::new`].
const AXIS_TOLERANCE: f32 = 1e-4;

impl Frame {
    /// A given frame, validated; the axes are re-orthonormalised (z kept,
    /// x made orthogonal to it, y = z × x) so that they are exact to f32.
    pub fn new(centre: Vec3, x: Vec3, y: Vec3, z: Vec3, size: Vec3) -> Result<Frame> {
        let invalid = |message: String| {
            Err(Error::Invalid {
                what: "mapping frame",
                message,
            })
        };
        if !centre.is_finite() || !x.is_finite() || !y.is_finite() || !z.is_finite() {
            return invalid(format!(
                "centre and axes must be finite (centre {centre}, x {x}, y {y}, z {z})"
            ));
        }
        if !size.is_finite() || size.min_element() <= 0.0 {
            return invalid(format!("every size must be finite and > 0, not {size}"));
        }
        for (name, axis) in [("x", x), ("y", y), ("z", z)] {
            if (axis.length() - 1.0).abs() > AXIS_TOLERANCE {
                return invalid(format!("axis {name} = {axis} is not of unit length"));
            }
        }
        if x.dot(y).abs() > AXIS_TOLERANCE
            || y.dot(z).abs() > AXIS_TOLERANCE
            || z.dot(x).abs() > AXIS_TOLERANCE
        {
            return invalid(format!("axes {x}, {y}, {z} are not orthogonal"));
        }
        if x.cross(y).dot(z) < 0.0 {
            return invalid(format!("axes {x}, {y}, {z} are left-handed"));
        }
        let z = z.normalize();
        let x = (x - x.dot(z) * z).normalize();
        let y = z.cross(x);
        Ok(Frame {
            centre,
            x,
            y,
            z,
            size,
        })
    }

    /// The default frame: the object axes, enclosing the bounding box
    /// `[lo, hi]` (conventions §7). With e = (hi − lo)/2 and m = (lo + hi)/2:
    /// - plane: centre (m.x, m.y, hi.z) — the +z face of the box, so that
    ///   front-facing normals (O-map 1) reach it — size (2e.x, 2e.y, e.z);
    /// - cylinder: axis y through m, r = √(e.x² + e.z²) (through the box's
    ///   vertical edges), h = 2e.y (its rims on the box's top and bottom);
    /// - sphere: centre m, r = ‖e‖ (through the box's corners);
    /// - box: centre m, half sizes e.
    ///
    /// A flat extent is padded to 10⁻³ of the largest (a point object gets a
    /// unit frame) so that the frame is never degenerate.
    pub fn fit(surface: Surface, lo: Vec3, hi: Vec3) -> Result<Frame> {
        if !lo.is_finite() || !hi.is_finite() || lo.cmpgt(hi).any() {
            return Err(Error::Invalid {
                what: "mapping bounds",
                message: format!("bounds must be finite with lo ≤ hi, not {lo} .. {hi}"),
            });
        }
        let m = (lo + hi) * 0.5;
        let e = (hi - lo) * 0.5;
        let largest = e.max_element();
        let e = if largest > 0.0 {
            e.max(Vec3::splat(largest * 1e-3))
        } else {
            Vec3::splat(0.5)
        };
        let (centre, size) = match surface {
            Surface::Plane => (
                Vec3::new(m.x, m.y, m.z + e.z),
                Vec3::new(2.0 * e.x, 2.0 * e.y, e.z),
            ),
            Surface::Cylinder => {
                let r = (e.x * e.x + e.z * e.z).sqrt();
                (m, Vec3::new(r, 2.0 * e.y, r))
            }
            Surface::Sphere => (m, Vec3::splat(e.length())),
            Surface::Box => (m, e),
        };
        Frame::new(centre, Vec3::X, Vec3::Y, Vec3::Z, size)
    }

    /// The centre c, object space.
    pub fn centre(&self) -> Vec3 {
        self.centre
    }
    /// The axes x, y, z.
    pub fn axes(&self) -> [Vec3; 3] {
        [self.x, self.y, self.z]
    }
    /// The size, read per surface as in the type's doc.
    pub fn size(&self) -> Vec3 {
        self.size
    }

    /// Object space → frame coordinates (a, b, d) of a point.
    pub fn to_local(&self, p: Vec3) -> Vec3 {
        self.local_dir(p.as_dvec3() - self.centre.as_dvec3())
            .as_vec3()
    }

    /// Frame coordinates → object space of a point.
    pub fn to_object(&self, l: Vec3) -> Vec3 {
        self.object_point(l.as_dvec3()).as_vec3()
    }

    fn local_dir(&self, v: DVec3) -> DVec3 {
        DVec3::new(
            v.dot(self.x.as_dvec3()),
            v.dot(self.y.as_dvec3()),
            v.dot(self.z.as_dvec3()),
        )
    }

    fn object_point(&self, l: DVec3) -> DVec3 {
        self.centre.as_dvec3()
            + l.x * self.x.as_dvec3()
            + l.y * self.y.as_dvec3()
            + l.z * self.z.as_dvec3()
    }
}

/// The result of a two-part mapping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapHit {
    /// Texture coordinates (the S-map of `q`).
    pub uv: Vec2,
    /// The point on the intermediate surface, object space.
    pub q: Vec3,
    /// For the box: the face, in OpenGL cube-map order
    /// 0 +x, 1 −x, 2 +y, 3 −y, 4 +z, 5 −z. `None` for the other surfaces.
    pub face: Option<u8>,
}

/// A two-part mapping: S-surface, O-map, frame and box blend.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoPart {
    /// The intermediate surface; its S-map gives (u, v).
    pub surface: Surface,
    /// The O-map: how an object point picks its point on the surface.
    pub via: OMapping,
    /// Where the surface sits, object space.
    pub frame: Frame,
    /// Box blend width in [0, 1]; 0 (or NaN) is none. Read by
    /// [`TwoPart::box_projections`]; values outside are clamped.
    pub box_blend: f32,
}

impl TwoPart {
    /// The mapping with the default frame fitted to the bounds `[lo, hi]`.
    pub fn fit(surface: Surface, via: OMapping, lo: Vec3, hi: Vec3) -> Result<TwoPart> {
        Ok(TwoPart {
            surface,
            via,
            frame: Frame::fit(surface, lo, hi)?,
            box_blend: 0.0,
        })
    }

    /// Texture coordinates for the object point `p` with normal `n` (need
    /// not be unit), the object's `centroid` and the `eye` (object space);
    /// `None` when the O-map finds no point of the surface. `n` is read by
    /// O-maps 1 and 4 and by the box's O-map 3 (a zero or non-finite `n`
    /// there is a miss), `centroid` by O-map 2, `eye` by O-map 4.
    ///
    /// ```
    /// use gloss::{OMapping, Surface, TwoPart};
    /// use glam::Vec3;
    /// // A unit sphere's bounding box, mapped through the fitted sphere.
    /// let m = TwoPart::fit(Surface::Sphere, OMapping::Centroid, -Vec3::ONE, Vec3::ONE)?;
    /// let hit = m.map(Vec3::X, Vec3::X, Vec3::ZERO, Vec3::Z * 5.0).unwrap();
    /// assert!((hit.uv.x - 0.75).abs() < 1e-6 && (hit.uv.y - 0.5).abs() < 1e-6);
    /// # Ok::<(), gloss::Error>(())
    /// ```
    pub fn map(&self, p: Vec3, n: Vec3, centroid: Vec3, eye: Vec3) -> Option<MapHit> {
        let f = &self.frame;
        let o = f.local_dir(p.as_dvec3() - f.centre.as_dvec3());
        let nl = || unit(f.local_dir(n.as_dvec3()));
        let (hit, face) = match self.via {
            OMapping::Normal => (self.intersect(o, nl()?)?, None),
            OMapping::Centroid => {
                let from = f.local_dir(centroid.as_dvec3() - f.centre.as_dvec3());
                (self.intersect(from, unit(o - from)?)?, None)
            }
            OMapping::SurfaceNormal if self.surface == Surface::Box => {
                let nl = nl()?;
                (self.project(o, nl)?, Some(normal_face(nl)))
            }
            // The other surfaces project by position alone.
            OMapping::SurfaceNormal => (self.project(o, DVec3::Z)?, None),
            OMapping::Reflection => (self.intersect(o, self.reflect(o, nl()?, eye)?)?, None),
        };
        self.finish(hit, face)
    }

    /// Environment mapping (O-map 4 with the surface at infinity): the
    /// reflected view direction r, in frame coordinates divided by the
    /// surface's proportions (plane (w/2, h/2, depth), cylinder (r, h/2, r),
    /// sphere r, box half sizes), through the surface's S-map at infinity
    /// (conventions §7, O-map 4; §10). This is the
    /// limit of [`TwoPart::map`] as the frame is scaled about its centre
    /// (by s → ∞, with the plane moved to the distance s·depth along +z).
    pub fn environment(&self, p: Vec3, n: Vec3, eye: Vec3) -> Option<Vec2> {
        let f = &self.frame;
        let o = f.local_dir(p.as_dvec3() - f.centre.as_dvec3());
        let nl = unit(f.local_dir(n.as_dvec3()))?;
        let r = self.reflect(o, nl, eye)?;
        let s = f.size.as_dvec3();
        let scale = match self.surface {
            Surface::Plane => DVec3::new(s.x * 0.5, s.y * 0.5, s.z),
            Surface::Cylinder => DVec3::new(s.x, s.y * 0.5, s.x),
            Surface::Sphere => DVec3::splat(s.x),
            Surface::Box => s,
        };
        environment_uv(self.surface, (r / scale).as_vec3())
    }

    /// Box projection with blending (O-map 3 on the box, for every axis):
    /// for the x, y and z axes, the box-blend weight of conventions §7 (normal
    /// in frame coordinates, `self.box_blend`) and p projected onto the face of
    /// that axis on the side of the normal (`None` when the projection falls
    /// outside that face). The weights sum to 1; with blend 0 one is 1.
    /// For the other surfaces there is nothing to blend: their O-map-3
    /// projection with weight 1, then two empty entries.
    pub fn box_projections(&self, p: Vec3, n: Vec3) -> [(f32, Option<MapHit>); 3] {
        let f = &self.frame;
        let o = f.local_dir(p.as_dvec3() - f.centre.as_dvec3());
        if self.surface != Surface::Box {
            let single = self.project(o, DVec3::Z).and_then(|q| self.finish(q, None));
            return [(1.0, single), (0.0, None), (0.0, None)];
        }
        let nl = f.local_dir(n.as_dvec3());
        let w = box_weights(nl.as_vec3(), self.box_blend);
        let e = f.size.as_dvec3();
        let eps = self.epsilon();
        let face = |axis: usize| {
            let negative = nl[axis] < 0.0;
            let mut q = o;
            q[axis] = if negative { -e[axis] } else { e[axis] };
            let inside = (0..3).all(|i| i == axis || q[i].abs() <= e[i] + eps);
            if inside && o.is_finite() {
                self.finish(q, Some(2 * axis as u8 + negative as u8))
            } else {
                None
            }
        };
        [(w[0], face(0)), (w[1], face(1)), (w[2], face(2))]
    }

    /// The reflected view ray's direction in frame coordinates.
    fn reflect(&self, o: DVec3, nl: DVec3, eye: Vec3) -> Option<DVec3> {
        let f = &self.frame;
        let e = f.local_dir(eye.as_dvec3() - f.centre.as_dvec3());
        let i = unit(o - e)?;
        unit(i - 2.0 * nl.dot(i) * nl)
    }

    /// ε of the module doc.
    fn epsilon(&self) -> f64 {
        1e-5 * self.frame.size.max_element() as f64
    }

    /// The nearest point o + t·d (d unit, frame coordinates) on the surface
    /// with t ≥ −ε.
    fn intersect(&self, o: DVec3, d: DVec3) -> Option<DVec3> {
        if !o.is_finite() {
            return None;
        }
        let eps = self.epsilon();
        let s = self.frame.size.as_dvec3();
        match self.surface {
            Surface::Plane => {
                // d·z = 0: parallel to the plane, no (single) hit.
                if d.z.abs() < 1e-12 {
                    return None;
                }
                let t = -o.z / d.z;
                (t >= -eps).then(|| o + t * d)
            }
            Surface::Cylinder => {
                // (o + t d) projected on the xz plane at distance r from the
                // axis: A t² + B t + C = 0 with A = dx² + dz². A = 0 is a
                // ray along the axis: it never meets the side.
                let a = d.x * d.x + d.z * d.z;
                let b = 2.0 * (o.x * d.x + o.z * d.z);
                let c = on_surface(o.x * o.x + o.z * o.z, s.x, eps);
                let (t0, t1) = quadratic(a, b, c)?;
                let half = 0.5 * s.y + eps;
                [t0, t1]
                    .into_iter()
                    .filter(|&t| t >= -eps)
                    .map(|t| o + t * d)
                    .find(|q| q.y.abs() <= half)
            }
            Surface::Sphere => {
                let c = on_surface(o.dot(o), s.x, eps);
                let (t0, t1) = quadratic(1.0, 2.0 * o.dot(d), c)?;
                [t0, t1].into_iter().find(|&t| t >= -eps).map(|t| o + t * d)
            }
            Surface::Box => {
                // An origin within ε outside the box is taken onto it, so
                // that a ray grazing a face from there still finds it.
                let mut o = o;
                for i in 0..3 {
                    if o[i].abs() > s[i] && o[i].abs() <= s[i] + eps {
                        o[i] = o[i].signum() * s[i];
                    }
                }
                // Slabs: the ray is inside the box for t in [near, far].
                let (mut near, mut far) = (f64::NEG_INFINITY, f64::INFINITY);
                for i in 0..3 {
                    if d[i].abs() < 1e-300 {
                        if o[i].abs() > s[i] + eps {
                            return None;
                        }
                        continue;
                    }
                    let (ta, tb) = ((-s[i] - o[i]) / d[i], (s[i] - o[i]) / d[i]);
                    near = near.max(ta.min(tb));
                    far = far.min(ta.max(tb));
                }
                if near > far + eps {
                    return None;
                }
                let t = if near >= -eps {
                    near
                } else if far >= -eps {
                    far
                } else {
                    return None;
                };
                Some(o + t * d)
            }
        }
    }

    /// O-map 3 (module doc) in frame coordinates.
    fn project(&self, o: DVec3, nl: DVec3) -> Option<DVec3> {
        if !o.is_finite() {
            return None;
        }
        let s = self.frame.size.as_dvec3();
        match self.surface {
            Surface::Plane => Some(DVec3::new(o.x, o.y, 0.0)),
            Surface::Cylinder => {
                if o.y.abs() > 0.5 * s.y + self.epsilon() {
                    return None;
                }
                let rho = (o.x * o.x + o.z * o.z).sqrt();
                let (a, d) = if rho > 0.0 {
                    (o.x / rho, o.z / rho)
                } else {
                    (0.0, 1.0)
                };
                Some(DVec3::new(a * s.x, o.y, d * s.x))
            }
            Surface::Sphere => Some(unit(o).unwrap_or(DVec3::Z) * s.x),
            Surface::Box => {
                let face = normal_face(nl);
                let axis = (face / 2) as usize;
                let mut q = o;
                q[axis] = if face % 2 == 1 { -s[axis] } else { s[axis] };
                let inside = (0..3).all(|i| i == axis || q[i].abs() <= s[i] + self.epsilon());
                inside.then_some(q)
            }
        }
    }

    /// S-map of the surface point q (frame coordinates); `face` is the box
    /// face when the O-map chose it (else the dominant axis of q decides).
    fn finish(&self, q: DVec3, face: Option<u8>) -> Option<MapHit> {
        if !q.is_finite() {
            return None;
        }
        let s = self.frame.size.as_dvec3();
        let tau = std::f64::consts::TAU;
        let (u, v, face) = match self.surface {
            Surface::Plane => (q.x / s.x + 0.5, q.y / s.y + 0.5, None),
            Surface::Cylinder => (0.5 + math::atan2(q.x, q.z) / tau, q.y / s.y + 0.5, None),
            Surface::Sphere => {
                let len = q.length();
                let sin = if len > 0.0 {
                    (q.y / len).clamp(-1.0, 1.0)
                } else {
                    0.0
                };
                (
                    0.5 + math::atan2(q.x, q.z) / tau,
                    0.5 + math::asin(sin) / std::f64::consts::PI,
                    None,
                )
            }
            Surface::Box => {
                let r = q / s;
                let face = face.unwrap_or_else(|| dominant_face(r));
                let uv = face_uv(face, r);
                (uv[0], uv[1], Some(face))
            }
        };
        Some(MapHit {
            uv: Vec2::new(u as f32, v as f32),
            q: self.frame.object_point(q).as_vec3(),
            face,
        })
    }
}

/// Cube-map face and (u, v) of a direction (not necessarily unit), as the
/// OpenGL cube map (major axis ma; ties go to z, then y, then x), with
/// s = (sc/|ma| + 1)/2, t = (tc/|ma| + 1)/2 and, since Gloss counts v from the
/// bottom of the image (conventions §6) and OpenGL's t from the first (top) row of a
/// face image, v = 1 − t:
///
/// | face | ma | sc | tc | u | v |
/// |---|---|---|---|---|---|
/// | 0 +x | x | −z | −y | (1 − z/\|x\|)/2 | (1 + y/\|x\|)/2 |
/// | 1 −x | x | +z | −y | (1 + z/\|x\|)/2 | (1 + y/\|x\|)/2 |
/// | 2 +y | y | +x | +z | (1 + x/\|y\|)/2 | (1 − z/\|y\|)/2 |
/// | 3 −y | y | +x | −z | (1 + x/\|y\|)/2 | (1 + z/\|y\|)/2 |
/// | 4 +z | z | +x | −y | (1 + x/\|z\|)/2 | (1 + y/\|z\|)/2 |
/// | 5 −z | z | −x | −y | (1 − x/\|z\|)/2 | (1 + y/\|z\|)/2 |
///
/// So every side face is upright (+y up, v = 1 at the top) and seen from
/// outside the box, u runs left to right; the +y face has −z at its top
/// (v = 1), the −y face +z. The zero vector gives face 4 at (0.5, 0.5).
pub fn cube_face_uv(dir: Vec3) -> (u8, Vec2) {
    let (face, uv) = cube_face_uv_f64(dir.as_dvec3());
    (face, Vec2::new(uv[0] as f32, uv[1] as f32))
}

/// (u, v) of `dir` on the given face (0..6, the table of [`cube_face_uv`])
/// whether or not that face is the dominant one — the face's plane seen
/// along `dir` — in f64, for differences on a chosen face. (0.5, 0.5) when
/// `dir` has no component along the face's axis.
#[cfg(test)]
pub fn cube_face_uv_on(face: u8, dir: DVec3) -> glam::DVec2 {
    let [u, v] = face_uv(face.min(5), dir);
    glam::DVec2::new(u, v)
}

fn cube_face_uv_f64(r: DVec3) -> (u8, [f64; 2]) {
    if r == DVec3::ZERO {
        return (4, [0.5, 0.5]);
    }
    let face = dominant_face(r);
    (face, face_uv(face, r))
}

/// The face of the dominant axis of r (ties to z, then y, then x, the rule
/// of every cube-face choice in Gloss; the sign of that
/// component, +0 counting as +).
fn dominant_face(r: DVec3) -> u8 {
    let m = r.abs();
    let axis = if m.z >= m.x && m.z >= m.y {
        2
    } else if m.y >= m.x {
        1
    } else {
        0
    };
    2 * axis + (r[axis as usize] < 0.0) as u8
}

/// The face a normal chooses for the box projection (O-map 3, module doc).
fn normal_face(n: DVec3) -> u8 {
    dominant_face(n)
}

/// The table of [`cube_face_uv`] as data: per face, the axis of sc and
/// whether it is negated, then the same for tc (ma is the face's own axis,
/// `face / 2`).
pub(crate) const CUBE_FACE_AXES: [(usize, bool, usize, bool); 6] = [
    (2, true, 1, true),
    (2, false, 1, true),
    (0, false, 2, false),
    (0, false, 2, true),
    (0, false, 1, true),
    (0, true, 1, true),
];

/// The cube face of a direction: the dominant axis (ties to z, then y,
/// then x) and its sign, +0 counting as + — the face of [`cube_face_uv`].
pub(crate) fn cube_face(dir: Vec3) -> u8 {
    dominant_face(dir.as_dvec3())
}

/// (u, v) of r on the given face, by the table of [`cube_face_uv`].
fn face_uv(face: u8, r: DVec3) -> [f64; 2] {
    let (s_axis, s_neg, t_axis, t_neg) = CUBE_FACE_AXES[face as usize];
    let pick = |axis: usize, neg: bool| if neg { -r[axis] } else { r[axis] };
    let (sc, tc, ma) = (
        pick(s_axis, s_neg),
        pick(t_axis, t_neg),
        r[face as usize / 2].abs(),
    );
    if ma <= 0.0 {
        return [0.5, 0.5];
    }
    let s = (sc / ma + 1.0) * 0.5;
    let t = (tc / ma + 1.0) * 0.5;
    [s, 1.0 - t]
}

/// (u, v) of a direction for the surface at infinity, with canonical
/// proportions (see [`TwoPart::environment`] for a frame's own):
/// - sphere: the sphere S-map of the direction (never misses);
/// - cylinder (r = 1, h = 2): u as the S-map, v = 0.5 + 0.5·b/√(a² + d²);
///   a miss beyond its rims (|v − 0.5| > 0.5) or straight along the axis;
/// - plane (2 × 2 at distance 1 along +z): u = 0.5 + 0.5·a/d,
///   v = 0.5 + 0.5·b/d, seen only in the half space d > 0 (else a miss);
/// - box (a cube): [`cube_face_uv`] (never misses).
///
/// Every surface is scale-invariant at infinity, so only the direction
/// matters; `None` also for a zero or non-finite direction.
pub fn environment_uv(surface: Surface, dir: Vec3) -> Option<Vec2> {
    let r = unit(dir.as_dvec3())?;
    let tau = std::f64::consts::TAU;
    let (u, v) = match surface {
        Surface::Sphere => (
            0.5 + math::atan2(r.x, r.z) / tau,
            0.5 + math::asin(r.y.clamp(-1.0, 1.0)) / std::f64::consts::PI,
        ),
        Surface::Cylinder => {
            let rho = (r.x * r.x + r.z * r.z).sqrt();
            if rho <= 0.0 {
                return None;
            }
            let v = 0.5 + 0.5 * r.y / rho;
            if !(0.0..=1.0).contains(&v) {
                return None;
            }
            (0.5 + math::atan2(r.x, r.z) / tau, v)
        }
        Surface::Plane => {
            if r.z <= 0.0 {
                return None;
            }
            (0.5 + 0.5 * r.x / r.z, 0.5 + 0.5 * r.y / r.z)
        }
        Surface::Box => {
            let (_, uv) = cube_face_uv_f64(r);
            (uv[0], uv[1])
        }
    };
    Some(Vec2::new(u as f32, v as f32))
}

/// A difference of u taken modulo 1 into [−0.5, 0.5): the u of cylinder and
/// sphere maps jumps by 1 at the seam (atan2's branch cut, −z), so screen
/// derivatives of u are taken through this (conventions §8): 0.99 − 0.01 = 0.98
/// → −0.02 and 0.01 − 0.99 = −0.98 → +0.02. Non-finite input is returned unchanged.
pub fn wrap_du(du: f32) -> f32 {
    if !du.is_finite() {
        return du;
    }
    let w = du - (du + 0.5).floor();
    // Rounding can land exactly on 0.5 for du just below a half integer.
    if w >= 0.5 {
        w - 1.0
    } else {
        w
    }
}

/// Weights of the x, y and z box projections for the normal `n` (frame
/// coordinates, need not be unit) and the blend width `blend` ∈ [0, 1]
/// (clamped; NaN is 0). With m = max|nᵢ|:
/// wᵢ = clamp((|nᵢ| − (1 − blend)·m) / (blend·m), 0, 1), then normalised to
/// sum 1. The dominant axis always has raw weight 1; another axis joins once
/// its |nᵢ| exceeds (1 − blend)·m and ramps linearly to 1 as it becomes equal
/// — so the weights are continuous in n across a box edge. blend = 0 is the
/// bare dominant axis (ties to z, then y, then x); blend = 1 gives wᵢ ∝ |nᵢ|. A zero
/// or non-finite normal gives [1, 0, 0].
pub fn box_weights(n: Vec3, blend: f32) -> [f32; 3] {
    let a = n.abs();
    let m = a.max_element();
    if !a.is_finite() || m <= 0.0 {
        return [1.0, 0.0, 0.0];
    }
    let blend = if blend.is_nan() {
        0.0
    } else {
        blend.clamp(0.0, 1.0)
    };
    if blend == 0.0 {
        return if a.z >= a.x && a.z >= a.y {
            [0.0, 0.0, 1.0]
        } else if a.y >= a.x {
            [0.0, 1.0, 0.0]
        } else {
            [1.0, 0.0, 0.0]
        };
    }
    let w = ((a - Vec3::splat((1.0 - blend) * m)) / (blend * m)).clamp(Vec3::ZERO, Vec3::ONE);
    let sum = w.x + w.y + w.z;
    if sum > 0.0 {
        (w / sum).to_array()
    } else {
        [1.0, 0.0, 0.0]
    }
}

/// The constant term ρ² − r² of a sphere's or cylinder's quadratic for an
/// origin at (squared) distance ρ² from the centre or axis: 0 when the origin
/// is outside by at most ε, which puts it on the surface — so that a ray
/// starting there (q = p, t = 0) is not lost to rounding when it leaves
/// tangentially.
fn on_surface(rho2: f64, r: f64, eps: f64) -> f64 {
    let c = rho2 - r * r;
    if c > 0.0 && rho2.sqrt() - r <= eps {
        0.0
    } else {
        c
    }
}

/// The unit vector of v, `None` when it has no direction.
fn unit(v: DVec3) -> Option<DVec3> {
    let len = v.length();
    (len > 0.0 && len.is_finite()).then(|| v / len)
}

/// Real roots t0 ≤ t1 of a t² + b t + c = 0 (a > 0), computed without
/// cancellation; `None` when there are none or a is 0.
fn quadratic(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    if a <= 1e-300 {
        return None;
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 || !disc.is_finite() {
        return None;
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, c / q) };
    Some((t0.min(t1), t0.max(t1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_roots_without_cancellation() {
        // (t − 1)(t − 1e8): the small root survives b ≫ c.
        let (t0, t1) = quadratic(1.0, -(1e8 + 1.0), 1e8).unwrap();
        assert!((t0 - 1.0).abs() < 1e-12 && (t1 - 1e8).abs() < 1e-4);
        assert_eq!(quadratic(1.0, 0.0, 1.0), None);
        assert_eq!(quadratic(0.0, 1.0, 1.0), None);
        assert_eq!(quadratic(1.0, 0.0, 0.0), Some((0.0, 0.0)));
    }

    #[test]
    fn on_surface_snaps_only_within_epsilon() {
        assert_eq!(on_surface(4.0 + 1e-9, 2.0, 1e-6), 0.0);
        assert!(on_surface(4.1, 2.0, 1e-6) > 0.0);
        assert!(on_surface(3.9, 2.0, 1e-6) < 0.0);
    }

    #[test]
    fn face_table_agrees_with_the_dominant_face() {
        for face in 0..6u8 {
            let axis = (face / 2) as usize;
            let mut r = DVec3::new(0.3, -0.2, 0.1);
            r[axis] = if face % 2 == 1 { -1.0 } else { 1.0 };
            assert_eq!(dominant_face(r), face);
            assert_eq!(cube_face_uv_f64(r), (face, face_uv(face, r)));
            // Scale-invariant: a direction, not a point.
            let [u, v] = face_uv(face, r * 7.0);
            let [u1, v1] = face_uv(face, r);
            assert!((u - u1).abs() < 1e-12 && (v - v1).abs() < 1e-12);
        }
        // Ties go to z, then y, then x; +0 counts as +.
        assert_eq!(dominant_face(DVec3::new(1.0, 1.0, 1.0)), 4);
        assert_eq!(dominant_face(DVec3::new(0.0, -1.0, 1.0)), 4);
        assert_eq!(dominant_face(DVec3::new(1.0, -1.0, 0.5)), 3);
        assert_eq!(dominant_face(DVec3::new(-1.0, 0.5, -1.0)), 5);
        assert_eq!(dominant_face(DVec3::new(-1.0, 0.5, 0.25)), 1);
        assert_eq!(cube_face_uv_f64(DVec3::ZERO), (4, [0.5, 0.5]));
    }

    #[test]
    fn box_projections_of_other_surfaces_are_their_projection() {
        let f = Frame::fit(Surface::Sphere, Vec3::splat(-1.0), Vec3::ONE).unwrap();
        let m = TwoPart {
            surface: Surface::Sphere,
            via: OMapping::Normal,
            frame: f,
            box_blend: 0.5,
        };
        let [(w0, h0), (w1, h1), (w2, h2)] = m.box_projections(Vec3::X * 0.5, Vec3::Y);
        let by_projection = TwoPart {
            via: OMapping::SurfaceNormal,
            ..m
        };
        assert_eq!((w0, w1, w2), (1.0, 0.0, 0.0));
        assert_eq!(
            h0,
            by_projection.map(Vec3::X * 0.5, Vec3::Y, Vec3::ZERO, Vec3::Z)
        );
        assert_eq!((h1, h2), (None, None));
    }

    #[test]
    fn surface_normal_needs_no_normal_except_on_the_box() {
        let f = Frame::fit(Surface::Sphere, Vec3::splat(-1.0), Vec3::ONE).unwrap();
        for surface in [Surface::Plane, Surface::Cylinder, Surface::Sphere] {
            let m = TwoPart {
                surface,
                via: OMapping::SurfaceNormal,
                frame: f,
                box_blend: 0.0,
            };
            assert!(m
                .map(Vec3::X * 0.5, Vec3::ZERO, Vec3::ZERO, Vec3::Z)
                .is_some());
        }
        let m = TwoPart {
            surface: Surface::Box,
            via: OMapping::SurfaceNormal,
            frame: f,
            box_blend: 0.0,
        };
        assert_eq!(m.map(Vec3::X * 0.5, Vec3::ZERO, Vec3::ZERO, Vec3::Z), None);
        assert_eq!(m.map(Vec3::X * 0.5, Vec3::NAN, Vec3::ZERO, Vec3::Z), None);
    }
}
