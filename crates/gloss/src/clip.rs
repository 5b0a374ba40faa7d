//! Stage 4 — clipping in homogeneous clip space (conventions §2).
//!
//! Input: a triangle's three clip-space positions. Output: a convex polygon
//! (0 or 3–9 vertices) of the part inside the near and far planes and the
//! x/y guard band, each vertex carrying its barycentric coordinates with
//! respect to the ORIGINAL triangle, so that every attribute can still be
//! interpolated from the original three vertices.
//!
//! Clipping happens before the divide by w, so a triangle that crosses the
//! eye plane (w ≤ 0) is cut at the near plane and never wraps around. The
//! guard band is wide, so ordinary geometry is never clipped in x/y; it only
//! keeps snapped coordinates inside the integer range of the rasteriser.
//! Each intersection is computed from the inside vertex towards the outside
//! one, so two triangles sharing an edge get bit-identical new vertices.

use glam::{Vec3, Vec4};

/// Pixels of guard band beyond each side of the image.
pub const GUARD_BAND_PX: f32 = 4096.0;

/// A polygon vertex: clip position and barycentrics in the original triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipVertex {
    pub clip: Vec4,
    pub bary: Vec3,
}

/// The six clip planes as signed distances (inside ≥ 0).
#[derive(Clone, Copy, Debug)]
pub struct Planes {
    /// Guard-band limits on x/w and y/w.
    gx: f32,
    gy: f32,
}

/// Polygon with up to 9 vertices (3 + one per plane crossed).
pub type ClipPolygon = arrayvec_lite::ArrayVec<ClipVertex, 9>;

impl Planes {
    pub fn new(width: u32, height: u32) -> Planes {
        // Screen x = (x/w + 1)·W/2 lies in [−G, W + G]  ⇔  |x/w| ≤ 1 + 2G/W.
        Planes {
            gx: 1.0 + 2.0 * GUARD_BAND_PX / width as f32,
            gy: 1.0 + 2.0 * GUARD_BAND_PX / height as f32,
        }
    }

    /// Signed distances of `p` to the six planes: near, far, −x, +x, −y, +y.
    #[inline(always)]
    fn distances(&self, p: Vec4) -> [f32; 6] {
        [
            p.z + p.w,
            p.w - p.z,
            self.gx * p.w + p.x,
            self.gx * p.w - p.x,
            self.gy * p.w + p.y,
            self.gy * p.w - p.y,
        ]
    }

    /// Bit k set when the point is outside plane k (NaN counts as outside).
    #[inline(always)]
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(d >= 0)` is true for NaN, on purpose.
    pub fn outcode(&self, p: Vec4) -> u8 {
        let d = self.distances(p);
        let out = |k: usize| (!(d[k] >= 0.0) as u8) << k;
        out(0) | out(1) | out(2) | out(3) | out(4) | out(5)
    }

    /// Clips triangle `tri` against the planes in `mask` (the union of the
    /// vertices' outcodes). Returns the inside polygon, empty when nothing is left.
    pub fn clip(&self, tri: [Vec4; 3], mask: u8) -> ClipPolygon {
        let mut poly = ClipPolygon::new();
        for (i, &p) in tri.iter().enumerate() {
            let mut bary = Vec3::ZERO;
            bary[i] = 1.0;
            poly.push(ClipVertex { clip: p, bary });
        }
        for plane in 0..6 {
            if mask & (1 << plane) == 0 {
                continue;
            }
            let mut out = ClipPolygon::new();
            let n = poly.len();
            for i in 0..n {
                let a = poly[i];
                let b = poly[(i + 1) % n];
                let da = self.distances(a.clip)[plane];
                let db = self.distances(b.clip)[plane];
                let (a_in, b_in) = (da >= 0.0, db >= 0.0);
                if a_in {
                    out.push(a);
                }
                if a_in != b_in {
                    // From the inside vertex towards the outside one, t = d_in / (d_in − d_out).
                    let (p, q, dp, dq) = if a_in { (a, b, da, db) } else { (b, a, db, da) };
                    // Two weights in f64, not p + (q − p)·t: with a far inside
                    // vertex and a near outside one, t ≈ 1 and q − p cancels.
                    let (dp, dq) = (dp as f64, dq as f64);
                    let (wp, wq) = (-dq / (dp - dq), dp / (dp - dq));
                    let mix = |a: f32, b: f32| (a as f64 * wp + b as f64 * wq) as f32;
                    out.push(ClipVertex {
                        clip: Vec4::new(
                            mix(p.clip.x, q.clip.x),
                            mix(p.clip.y, q.clip.y),
                            mix(p.clip.z, q.clip.z),
                            mix(p.clip.w, q.clip.w),
                        ),
                        bary: Vec3::new(
                            mix(p.bary.x, q.bary.x),
                            mix(p.bary.y, q.bary.y),
                            mix(p.bary.z, q.bary.z),
                        ),
                    });
                }
            }
            poly = out;
            if poly.len() < 3 {
                poly.clear();
                return poly;
            }
        }
        poly
    }
}

/// A tiny fixed-capacity vector, so clipping allocates nothing.
pub mod arrayvec_lite {
    use std::ops::{Deref, DerefMut};

    #[derive(Clone, Copy, Debug)]
    pub struct ArrayVec<T: Copy + Default, const N: usize> {
        items: [T; N],
        len: usize,
    }

    impl<T: Copy + Default, const N: usize> ArrayVec<T, N> {
        pub fn new() -> Self {
            ArrayVec {
                items: [T::default(); N],
                len: 0,
            }
        }
        /// Pushes `v`; beyond the capacity the value is dropped (clipping a
        /// triangle by six planes cannot exceed 9 vertices).
        #[inline]
        pub fn push(&mut self, v: T) {
            if self.len < N {
                self.items[self.len] = v;
                self.len += 1;
            }
        }
        pub fn clear(&mut self) {
            self.len = 0;
        }
    }

    impl<T: Copy + Default, const N: usize> Default for ArrayVec<T, N> {
        fn default() -> Self {
            Self::new()
        }
    }

    impl<T: Copy + Default, const N: usize> Deref for ArrayVec<T, N> {
        type Target = [T];
        fn deref(&self) -> &[T] {
            &self.items[..self.len]
        }
    }

    impl<T: Copy + Default, const N: usize> DerefMut for ArrayVec<T, N> {
        fn deref_mut(&mut self) -> &mut [T] {
            &mut self.items[..self.len]
        }
    }
}

impl Default for ClipVertex {
    fn default() -> Self {
        ClipVertex {
            clip: Vec4::ZERO,
            bary: Vec3::ZERO,
        }
    }
}
