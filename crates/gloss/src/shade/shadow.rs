//! Shadow maps (conventions §4, "Shadows"): the depth of the nearest surface
//! seen from a light, texel by texel, and the test of a lit point against it.
//!
//! The renderer draws the maps (`render/shadows.rs`); this file holds them
//! and reads them, so that the vertex stage (Gouraud), the per-polygon pass
//! (constant) and the pixel pass (Phong) all test shadows by one function.

use glam::{Mat4, Vec3};

use crate::model::{Shadow, ShadowFilter};

/// How a view's texels spread from the light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ViewKind {
    /// Parallel rays along the view's z (a directional light): view x and
    /// y in `[-half, half]` cover the map.
    Orthographic {
        /// Half the side of the square the map covers, world units.
        half: f32,
    },
    /// Rays from the view's origin (a cube face of a point or spot light):
    /// `|x| ≤ z` and `|y| ≤ z` cover the map, a 90° square frustum.
    Face,
}

/// One square depth image seen from a light.
#[derive(Clone, Debug)]
pub struct ShadowView {
    /// World → the light's view frame: z the depth away from the light,
    /// x to the right and y up as the map is seen (texel rows run down y).
    pub view_from_world: Mat4,
    /// Parallel or from a point.
    pub kind: ViewKind,
    /// The depth range drawn, view z.
    pub near: f32,
    pub far: f32,
    /// Texels per side.
    pub size: u32,
    /// View z of the nearest surface per texel, rows from the top;
    /// `f32::INFINITY` where nothing was drawn.
    pub depth: Vec<f32>,
}

impl ShadowView {
    /// An empty view (every texel lit) of `size`², ready to be drawn.
    pub fn new(view_from_world: Mat4, kind: ViewKind, near: f32, far: f32, size: u32) -> Self {
        ShadowView {
            view_from_world,
            kind,
            near,
            far,
            size,
            depth: vec![f32::INFINITY; size as usize * size as usize],
        }
    }

    /// View → clip for drawing the map: x and y to [-1, 1] across the map
    /// (y up), window depth linear in z (orthographic) or as a perspective
    /// camera's (face) between `near` and `far`.
    pub fn clip_from_view(&self) -> Mat4 {
        let (n, f) = (self.near, self.far);
        match self.kind {
            ViewKind::Orthographic { half } => Mat4::from_cols(
                glam::Vec4::new(1.0 / half, 0.0, 0.0, 0.0),
                glam::Vec4::new(0.0, 1.0 / half, 0.0, 0.0),
                glam::Vec4::new(0.0, 0.0, 2.0 / (f - n), 0.0),
                glam::Vec4::new(0.0, 0.0, -(f + n) / (f - n), 1.0),
            ),
            ViewKind::Face => {
                let (a, b) = face_depth(n, f);
                Mat4::from_cols(
                    glam::Vec4::new(1.0, 0.0, 0.0, 0.0),
                    glam::Vec4::new(0.0, 1.0, 0.0, 0.0),
                    glam::Vec4::new(0.0, 0.0, a as f32, 1.0),
                    glam::Vec4::new(0.0, 0.0, b as f32, 0.0),
                )
            }
        }
    }

    /// The view z whose window depth is `zw` in a view of `kind` between
    /// `near` and `far` (the inverse of [`ShadowView::clip_from_view`]'s
    /// depth), in f64.
    pub fn depth_at(kind: ViewKind, near: f32, far: f32, zw: f32) -> f32 {
        let (n, f) = (near as f64, far as f64);
        let zw = zw as f64;
        match kind {
            ViewKind::Orthographic { .. } => (n + zw * (f - n)) as f32,
            ViewKind::Face => {
                // z_ndc = a + b / z and z_w = (z_ndc + 1) / 2.
                let (a, b) = face_depth(near, far);
                (b / (2.0 * zw - 1.0 - a)) as f32
            }
        }
    }
}

/// `(a, b)` of a face's clip depth `a·z + b` over w = z: z_ndc = a + b/z
/// runs from −1 at `near` to 1 at `far`.
fn face_depth(near: f32, far: f32) -> (f64, f64) {
    let (n, f) = (near as f64, far as f64);
    ((f + n) / (f - n), -2.0 * n * f / (f - n))
}

/// A light's shadow map: one orthographic view (directional light) or six
/// cube faces around a point (point and spot lights), and how to read it.
#[derive(Clone)]
pub struct ShadowMap {
    /// One view, or the six faces in the order of [`CUBE_FACES`].
    pub views: Vec<ShadowView>,
    /// The light's position for a cube map.
    pub centre: Option<Vec3>,
    /// Biases, filter and kernel.
    pub settings: Shadow,
}

impl std::fmt::Debug for ShadowMap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShadowMap")
            .field("views", &self.views.len())
            .field("size", &self.views.first().map(|v| v.size))
            .field("centre", &self.centre)
            .field("settings", &self.settings)
            .finish()
    }
}

/// The six faces of a cube shadow map: (forward, right, up), world axes.
/// A direction d from the light falls on the face of its largest |component|
/// (x before y before z on ties), so the faces tile every direction.
pub const CUBE_FACES: [(Vec3, Vec3, Vec3); 6] = [
    (Vec3::X, Vec3::NEG_Z, Vec3::Y),
    (Vec3::NEG_X, Vec3::Z, Vec3::Y),
    (Vec3::Y, Vec3::X, Vec3::NEG_Z),
    (Vec3::NEG_Y, Vec3::X, Vec3::Z),
    (Vec3::Z, Vec3::X, Vec3::Y),
    (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
];

/// A rigid world → view matrix with the view's axes `right`, `up`,
/// `forward` (z, the depth) and origin `eye`.
pub fn view_from_world(eye: Vec3, right: Vec3, up: Vec3, forward: Vec3) -> Mat4 {
    use glam::Vec4;
    Mat4::from_cols(
        Vec4::new(right.x, up.x, forward.x, 0.0),
        Vec4::new(right.y, up.y, forward.y, 0.0),
        Vec4::new(right.z, up.z, forward.z, 0.0),
        Vec4::new(-right.dot(eye), -up.dot(eye), -forward.dot(eye), 1.0),
    )
}

/// The face of [`CUBE_FACES`] that direction `d` falls on.
#[inline]
pub fn cube_face(d: Vec3) -> usize {
    let a = d.abs();
    if a.x >= a.y && a.x >= a.z {
        if d.x >= 0.0 {
            0
        } else {
            1
        }
    } else if a.y >= a.z {
        if d.y >= 0.0 {
            2
        } else {
            3
        }
    } else if d.z >= 0.0 {
        4
    } else {
        5
    }
}

impl ShadowMap {
    /// The fraction of the light that reaches world point `p` with unit
    /// normal `n`, in [0, 1] (conventions §4, "Shadows"): 1 where no texel
    /// of the map holds a surface nearer to the light than `p`'s surface.
    ///
    /// Each texel the filter reads is compared with the receiver's depth at
    /// that texel's centre — the plane through `p` perpendicular to `n`,
    /// met by the texel's ray — less the bias `texel × (bias + slope_bias ×
    /// tan θ)`, so that a flat receiver never shadows itself, however
    /// wide the filter.
    pub fn visibility(&self, p: Vec3, n: Vec3) -> f32 {
        let view = match self.centre {
            Some(c) => &self.views[cube_face(p - c)],
            None => &self.views[0],
        };
        let Some(r) = Receiver::new(view, self.centre.is_some(), p, n, &self.settings) else {
            return 1.0;
        };
        // The texels read, per axis: a start, a count and weights. Hard: the
        // texel under the point. PCF with kernel k: a k-texel box of
        // bilinear lookups, (k + 1)² texels, the outer rows and columns
        // weighted by the fraction inside.
        let (i0, j0, n, wx, wy) = match self.settings.filter {
            ShadowFilter::Hard => (r.tx.floor(), r.ty.floor(), 1, [1.0; 16], [1.0; 16]),
            ShadowFilter::Pcf => {
                let k = self.settings.kernel.clamp(1, Shadow::MAX_KERNEL) as usize;
                let half = ((k - 1) / 2) as f32;
                let (u, v) = (r.tx - 0.5, r.ty - 0.5);
                let (i0, j0) = (u.floor(), v.floor());
                let weights = |f: f32| {
                    let mut w = [1.0f32; 16];
                    w[0] = 1.0 - f;
                    w[k] = f;
                    w
                };
                (
                    i0 - half,
                    j0 - half,
                    k + 1,
                    weights(u - i0),
                    weights(v - j0),
                )
            }
        };
        let total: f32 = wx[..n].iter().sum::<f32>() * wy[..n].iter().sum::<f32>();
        (r.lit_sum(i0 as i64, j0 as i64, n, &wx, &wy) / total).clamp(0.0, 1.0)
    }
}

/// A point being tested against one view: where it falls on the map, and
/// its surface's plane as a depth over the map.
struct Receiver<'a> {
    view: &'a ShadowView,
    /// Edge texels stand in for texels past the edge (cube faces); else
    /// past the edge is lit.
    clamp: bool,
    /// Texel coordinates of the point (x right, y down).
    tx: f32,
    ty: f32,
    /// The point's view depth.
    z: f32,
    plane: Plane,
    /// `texel × (bias + slope_bias × tan θ)`.
    bias: f32,
    /// How far the plane may stray from `z` per texel of the filter:
    /// `MAX_SLOPE × texel`.
    reach: f32,
}

/// The receiver plane's view depth at a texel centre (u, v) in [-1, 1]².
#[derive(Clone, Copy)]
enum Plane {
    /// Parallel rays: `c + gu·u + gv·v`.
    Linear { c: f32, gu: f32, gv: f32 },
    /// Rays (u, v, 1) from the light: `nq / (nu·u + nv·v + nz)`.
    Rays { nq: f32, nu: f32, nv: f32, nz: f32 },
}

impl<'a> Receiver<'a> {
    fn new(view: &'a ShadowView, clamp: bool, p: Vec3, n: Vec3, s: &Shadow) -> Option<Self> {
        let q = view.view_from_world.transform_point3(p);
        let nv = view.view_from_world.transform_vector3(n);
        let size = view.size as f32;
        // cos θ between the normal and the ray is kept ≥ cos(atan MAX_SLOPE).
        let min_cos = 1.0 / (1.0 + Shadow::MAX_SLOPE * Shadow::MAX_SLOPE).sqrt();
        let (tx, ty, texel, cos, plane) = match view.kind {
            ViewKind::Orthographic { half } => {
                let nz = if nv.z.abs() < min_cos {
                    min_cos.copysign(nv.z)
                } else {
                    nv.z
                };
                // z(x, y) = q.z − (n.x (x − q.x) + n.y (y − q.y)) / n.z, x = u·half.
                let plane = Plane::Linear {
                    c: q.z + (nv.x * q.x + nv.y * q.y) / nz,
                    gu: -nv.x * half / nz,
                    gv: -nv.y * half / nz,
                };
                let tx = (q.x / half * 0.5 + 0.5) * size;
                let ty = (0.5 - q.y / half * 0.5) * size;
                (tx, ty, 2.0 * half / size, nv.z.abs(), plane)
            }
            ViewKind::Face => {
                if q.z.is_nan() || q.z <= 0.0 {
                    return None; // the light's own position
                }
                // λ (u, v, 1) on the plane n·(x − q) = 0: λ = n·q / n·(u, v, 1).
                let plane = Plane::Rays {
                    nq: nv.dot(q),
                    nu: nv.x,
                    nv: nv.y,
                    nz: nv.z,
                };
                let tx = (q.x / q.z * 0.5 + 0.5) * size;
                let ty = (0.5 - q.y / q.z * 0.5) * size;
                let cos = nv.dot(q).abs() / q.length();
                (tx, ty, 2.0 * q.z / size, cos, plane)
            }
        };
        if !(tx.is_finite() && ty.is_finite()) {
            return None;
        }
        let cos = cos.max(min_cos);
        let tan = (1.0 - cos * cos).max(0.0).sqrt() / cos;
        Some(Receiver {
            view,
            clamp,
            tx,
            ty,
            z: q.z,
            plane,
            bias: texel * (s.bias + s.slope_bias * tan),
            reach: Shadow::MAX_SLOPE * texel,
        })
    }

    /// Σ w_x[a]·w_y[b]·lit(i0 + a, j0 + b) over the n × n texels from
    /// (i0, j0), lit = 1 where the texel lets the light through to the
    /// receiver's plane (conventions §4, "Shadows").
    #[inline]
    fn lit_sum(&self, i0: i64, j0: i64, n: usize, wx: &[f32; 16], wy: &[f32; 16]) -> f32 {
        let size = self.view.size as i64;
        let inv = 2.0 / self.view.size as f32;
        // Per column: the texel (None past an orthographic map's edge: lit)
        // and its centre's u.
        let mut cols = [(None::<usize>, 0.0f32); 16];
        for (a, c) in cols[..n].iter_mut().enumerate() {
            let i = i0 + a as i64;
            let i = if self.clamp {
                Some(i.clamp(0, size - 1))
            } else {
                (0..size).contains(&i).then_some(i)
            };
            *c = (
                i.map(|i| i as usize),
                i.map_or(0.0, |i| (i as f32 + 0.5) * inv - 1.0),
            );
        }
        // The receiver stays within MAX_SLOPE texels of depth per texel of
        // the kernel from z (a NaN, from a ray along the plane, takes the
        // near bound).
        let reach = self.reach * (n as f32 + 1.0);
        let (lo, hi) = (self.z - reach, self.z + reach);
        let mut sum = 0.0;
        for (b, &w_row) in wy[..n].iter().enumerate() {
            let j = j0 + b as i64;
            let j = if self.clamp {
                Some(j.clamp(0, size - 1))
            } else {
                (0..size).contains(&j).then_some(j)
            };
            let Some(j) = j else {
                sum += w_row * wx[..n].iter().sum::<f32>();
                continue;
            };
            let row = &self.view.depth[(j * size) as usize..((j + 1) * size) as usize];
            let v = 1.0 - (j as f32 + 0.5) * inv;
            // The receiver's depth at (u, v), kept within [lo, hi] (a NaN
            // takes lo), less the bias: what the texel must reach.
            let limit = |along: f32| {
                let a = if along >= lo { along } else { lo };
                (if a > hi { hi } else { a }) - self.bias
            };
            let mut lit = 0.0;
            match self.plane {
                Plane::Linear { c, gu, gv } => {
                    let c = c + gv * v;
                    for (&(i, u), &w) in cols[..n].iter().zip(&wx[..n]) {
                        match i {
                            Some(i) if row[i] < limit(c + gu * u) => {}
                            _ => lit += w,
                        }
                    }
                }
                Plane::Rays { nq, nu, nv, nz } => {
                    let d = nv * v + nz;
                    for (&(i, u), &w) in cols[..n].iter().zip(&wx[..n]) {
                        match i {
                            Some(i) if row[i] < limit(nq / (nu * u + d)) => {}
                            _ => lit += w,
                        }
                    }
                }
            }
            sum += w_row * lit;
        }
        sum
    }
}
