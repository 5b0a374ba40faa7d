//! Triangle setup: clip, divide, snap to 8 sub-pixel bits, orient, cull, and
//! build the planes that the tile loop evaluates (conventions §2).
//!
//! Input: three clip-space positions (and which object/triangle they are),
//! or their [`ScreenVertex`]es — each vertex divided, snapped and classified
//! once for all the triangles that share it ([`setup_cached`], the frame's
//! path; the same triangles bit for bit).
//! Output: zero or more [`RasterTri`]s — one per piece left after clipping —
//! with integer vertices in 1/256 pixel, a pixel bounding box on screen, and
//! f32 planes for depth and for the perspective-correct barycentrics of the
//! original triangle. The planes are built in f64 from the SNAPPED vertices,
//! so coverage, depth and attributes all describe the same triangle.

use glam::{Vec3, Vec4};

use crate::clip::{ClipVertex, Planes};
use crate::model::{Cull, Interpolation};

/// Sub-pixel precision: vertices snap to 1/2^8 of a pixel.
pub const SUBPIXEL_BITS: u32 = 8;
const SUB: f64 = (1 << SUBPIXEL_BITS) as f64;
const HALF: i64 = 1 << (SUBPIXEL_BITS - 1);

/// A plane over the screen: `v(x, y) = c + dx·(x − x0) + dy·(y − y0)` for the
/// pixel (x, y) relative to the triangle's first bounding-box pixel (x0, y0).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Plane {
    pub c: f32,
    pub dx: f32,
    pub dy: f32,
}

impl Plane {
    #[inline(always)]
    pub fn at(&self, fx: f32, fy: f32) -> f32 {
        self.c + self.dx * fx + self.dy * fy
    }
}

/// A triangle ready for the tile loop.
#[derive(Clone, Copy, Debug, Default)]
pub struct RasterTri {
    /// Snapped vertices in 1/256 pixel, y down, ordered so that the interior
    /// is where all three edge functions are positive (front-facing order).
    pub x: [i32; 3],
    pub y: [i32; 3],
    /// Pixel bounding box on screen: columns x0..=x1, rows y0..=y1.
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
    /// Window depth in [0, 1].
    pub z: Plane,
    /// Numerators of the barycentrics β of the ORIGINAL triangle's vertices:
    /// β_j = q_j / (q_0 + q_1 + q_2), perspective-correct or screen-linear.
    pub q: [Plane; 3],
    /// Index of the object in the scene and of the triangle in its mesh.
    pub object: u32,
    pub triangle: u32,
    /// The triangle is seen from behind (only when culling lets it through).
    pub back: bool,
    /// Free for the caller of setup: the renderer keeps constant shading's
    /// polygon colour here, so the pixel pass reads nothing else.
    pub color: [f32; 3],
}

/// What setup needs to know about the frame.
#[derive(Clone, Copy, Debug)]
pub struct Viewport {
    pub width: u32,
    pub height: u32,
    pub planes: Planes,
    /// Samples away from the pixel centre are tested (multisampling): a
    /// triangle's bounding box is then every pixel its box touches, not
    /// only the pixels whose centres it spans.
    pub multisample: bool,
}

impl Viewport {
    pub fn new(width: u32, height: u32) -> Viewport {
        Viewport {
            width,
            height,
            planes: Planes::new(width, height),
            multisample: false,
        }
    }

    /// This viewport for frames of `samples` per pixel.
    pub fn with_samples(mut self, samples: u32) -> Viewport {
        self.multisample = samples > 1;
        self
    }
}

/// Per-triangle render state that setup needs.
#[derive(Clone, Copy, Debug)]
pub struct SetupMode {
    /// Which faces are dropped (conventions §2).
    pub cull: Cull,
    /// Perspective-correct or screen-linear barycentric planes.
    pub interpolation: Interpolation,
}

/// Sets up one triangle, calling `emit` for every piece to rasterise.
#[inline]
pub fn setup_triangle(
    vp: &Viewport,
    mode: SetupMode,
    clip: [Vec4; 3],
    object: u32,
    triangle: u32,
    emit: &mut impl FnMut(RasterTri),
) {
    if !clip.iter().all(|p| p.is_finite()) {
        return; // NaN or infinite vertices: nothing sensible to draw.
    }
    let codes = [
        vp.planes.outcode(clip[0]),
        vp.planes.outcode(clip[1]),
        vp.planes.outcode(clip[2]),
    ];
    if codes[0] & codes[1] & codes[2] != 0 {
        return; // All three outside one plane.
    }
    let mask = codes[0] | codes[1] | codes[2];
    let id = |i: usize| {
        let mut b = Vec3::ZERO;
        b[i] = 1.0;
        ClipVertex {
            clip: clip[i],
            bary: b,
        }
    };
    if mask == 0 {
        setup_piece(vp, mode, [id(0), id(1), id(2)], object, triangle, emit);
        return;
    }
    let poly = vp.planes.clip(clip, mask);
    // The clipped polygon is convex: a fan from its first vertex.
    for i in 1..poly.len().saturating_sub(1) {
        setup_piece(
            vp,
            mode,
            [poly[0], poly[i], poly[i + 1]],
            object,
            triangle,
            emit,
        );
    }
}

/// Sets up one unclipped (or already clipped) triangle.
#[inline]
fn setup_piece(
    vp: &Viewport,
    mode: SetupMode,
    v: [ClipVertex; 3],
    object: u32,
    triangle: u32,
    emit: &mut impl FnMut(RasterTri),
) {
    if !(v[0].clip.w > 0.0 && v[1].clip.w > 0.0 && v[2].clip.w > 0.0) {
        return;
    }
    let snapped = [
        snap(vp, v[0].clip),
        snap(vp, v[1].clip),
        snap(vp, v[2].clip),
    ];
    let bary = [v[0].bary, v[1].bary, v[2].bary];
    setup_snapped(vp, mode, snapped, bary, object, triangle, emit);
}

/// A vertex divided by w, mapped to pixels (y down) and snapped to 1/256
/// pixel: what setup needs of it (conventions §2).
#[derive(Clone, Copy, Debug, Default)]
pub struct Snapped {
    /// Snapped x and y in 1/256 pixel (within ±2^24).
    pub x: i32,
    pub y: i32,
    /// 1/w.
    pub iw: f64,
    /// Window depth z/w · ½ + ½.
    pub depth: f64,
}

/// [`Snapped`] of clip-space `c`.
#[inline(always)]
pub fn snap(vp: &Viewport, c: Vec4) -> Snapped {
    let (hw, hh) = (vp.width as f64 * 0.5, vp.height as f64 * 0.5);
    let iw = 1.0 / c.w as f64;
    Snapped {
        x: round_to_i64((c.x as f64 * iw + 1.0) * hw * SUB) as i32,
        y: round_to_i64((1.0 - c.y as f64 * iw) * hh * SUB) as i32,
        iw,
        depth: c.z as f64 * iw * 0.5 + 0.5,
    }
}

/// What [`setup_triangle`] asks of one vertex, computed once per vertex
/// rather than once per triangle that uses it ([`setup_cached`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct ScreenVertex {
    /// The vertex snapped (meaningful where `code` is 0 and `w_positive`).
    pub snapped: Snapped,
    /// The clip planes it is outside ([`Planes::outcode`]).
    pub code: u8,
    /// All four clip coordinates finite.
    pub finite: bool,
    /// w > 0.
    pub w_positive: bool,
}

impl ScreenVertex {
    /// Clip-space `c` on viewport `vp`.
    #[inline]
    pub fn new(vp: &Viewport, c: Vec4) -> ScreenVertex {
        ScreenVertex {
            snapped: snap(vp, c),
            code: vp.planes.outcode(c),
            finite: c.is_finite(),
            w_positive: c.w > 0.0,
        }
    }
}

/// [`setup_triangle`] from its vertices' [`ScreenVertex`]es: the same
/// triangles, bit for bit (the same functions of the same inputs, taken
/// once per vertex). A triangle that needs clipping goes through
/// [`setup_triangle`] with its clip-space corners `clip()`.
#[inline]
pub fn setup_cached(
    vp: &Viewport,
    mode: SetupMode,
    v: [&ScreenVertex; 3],
    clip: impl FnOnce() -> [Vec4; 3],
    object: u32,
    triangle: u32,
    emit: &mut impl FnMut(RasterTri),
) {
    if !(v[0].finite && v[1].finite && v[2].finite) {
        return; // as setup_triangle
    }
    if v[0].code & v[1].code & v[2].code != 0 {
        return;
    }
    if v[0].code | v[1].code | v[2].code != 0 {
        setup_triangle(vp, mode, clip(), object, triangle, emit);
        return;
    }
    if !(v[0].w_positive && v[1].w_positive && v[2].w_positive) {
        return; // as setup_piece
    }
    let snapped = [v[0].snapped, v[1].snapped, v[2].snapped];
    setup_snapped(vp, mode, snapped, IDENTITY, object, triangle, emit);
}

/// The rest of [`setup_piece`], from the snapped corners and their
/// barycentrics in the original triangle.
#[inline(always)]
fn setup_snapped(
    vp: &Viewport,
    mode: SetupMode,
    snapped: [Snapped; 3],
    bary: [Vec3; 3],
    object: u32,
    triangle: u32,
    emit: &mut impl FnMut(RasterTri),
) {
    let [s0, mut s1, mut s2] = snapped;
    let (x0s, y0s) = (s0.x as i64, s0.y as i64);
    let (mut x1s, mut y1s) = (s1.x as i64, s1.y as i64);
    let (mut x2s, mut y2s) = (s2.x as i64, s2.y as i64);
    // Twice the signed area in 1/65536 pixel²: positive for front faces
    // (counter-clockwise on screen, as the picture is seen).
    let area = (y1s - y0s) * (x2s - x0s) - (x1s - x0s) * (y2s - y0s);
    if area == 0 {
        return;
    }
    let back = area < 0;
    match mode.cull {
        Cull::Back if back => return,
        Cull::Front if !back => return,
        _ => {}
    }
    // Pixel bounding box of the covered centres (centre of pixel i is i·256 + 128).
    let min_x = x0s.min(x1s).min(x2s);
    let max_x = x0s.max(x1s).max(x2s);
    let min_y = y0s.min(y1s).min(y2s);
    let max_y = y0s.max(y1s).max(y2s);
    // With multisampling, the pixels the box touches at all (every sample
    // lies within half a pixel of its centre).
    let reach = if vp.multisample { HALF } else { 0 };
    let bx0 = ((min_x - HALF - reach + (1 << SUBPIXEL_BITS) - 1) >> SUBPIXEL_BITS).max(0);
    let by0 = ((min_y - HALF - reach + (1 << SUBPIXEL_BITS) - 1) >> SUBPIXEL_BITS).max(0);
    let bx1 = ((max_x - HALF + reach) >> SUBPIXEL_BITS).min(vp.width as i64 - 1);
    let by1 = ((max_y - HALF + reach) >> SUBPIXEL_BITS).min(vp.height as i64 - 1);
    if bx0 > bx1 || by0 > by1 {
        return;
    }
    // Order the vertices so the interior is positive for every edge.
    let [b0, mut b1, mut b2] = bary;
    if back {
        std::mem::swap(&mut x1s, &mut x2s);
        std::mem::swap(&mut y1s, &mut y2s);
        std::mem::swap(&mut s1, &mut s2);
        std::mem::swap(&mut b1, &mut b2);
    }
    let area = area.abs();

    // Barycentric planes b_k of the piece, from the edge opposite vertex k,
    // relative to the centre of pixel (bx0, by0), in pixel units:
    // b_k(p) = (ey·(p.x − a.x) − ex·(p.y − a.y)) / A over edge a→b opposite k.
    let inv_a = (SUB * SUB) / area as f64;
    let (ox, oy) = ((bx0 as f64 + 0.5) * SUB, (by0 as f64 + 0.5) * SUB);
    let edge = |ax: i64, ay: i64, bx: i64, by: i64| -> [f64; 3] {
        let (dy, dx) = ((by - ay) as f64, (bx - ax) as f64);
        [
            (dy * (ox - ax as f64) - dx * (oy - ay as f64)) * inv_a / (SUB * SUB),
            dy * inv_a / SUB,
            -dx * inv_a / SUB,
        ]
    };
    let b = [
        edge(x1s, y1s, x2s, y2s),
        edge(x2s, y2s, x0s, y0s),
        edge(x0s, y0s, x1s, y1s),
    ];
    let depth = [s0.depth, s1.depth, s2.depth];
    let z = combine(&b, depth);
    // q_j = Σ_k b_k·s_k·bary_k[j], with s_k = 1/w_k (perspective) or 1 (screen).
    let s = if mode.interpolation == Interpolation::Perspective {
        [s0.iw, s1.iw, s2.iw]
    } else {
        [1.0; 3]
    };
    let bary = [b0, b1, b2];
    let q = if bary == IDENTITY {
        [
            combine1(&b[0], s[0]),
            combine1(&b[1], s[1]),
            combine1(&b[2], s[2]),
        ]
    } else {
        let w = |j: usize| {
            [
                bary[0][j] as f64 * s[0],
                bary[1][j] as f64 * s[1],
                bary[2][j] as f64 * s[2],
            ]
        };
        [combine(&b, w(0)), combine(&b, w(1)), combine(&b, w(2))]
    };
    emit(RasterTri {
        x: [x0s as i32, x1s as i32, x2s as i32],
        y: [y0s as i32, y1s as i32, y2s as i32],
        x0: bx0 as i32,
        y0: by0 as i32,
        x1: bx1 as i32,
        y1: by1 as i32,
        z,
        q,
        object,
        triangle,
        back,
        color: [0.0; 3],
    });
}

/// Barycentrics of an unclipped triangle's own vertices.
const IDENTITY: [Vec3; 3] = [Vec3::X, Vec3::Y, Vec3::Z];

/// The plane weight · b, rounded to f32.
#[inline(always)]
fn combine1(b: &[f64; 3], weight: f64) -> Plane {
    Plane {
        c: (b[0] * weight) as f32,
        dx: (b[1] * weight) as f32,
        dy: (b[2] * weight) as f32,
    }
}

/// The plane Σ_k weight_k · b_k, rounded to f32.
#[inline(always)]
fn combine(b: &[[f64; 3]; 3], weight: [f64; 3]) -> Plane {
    let mut p = [0f64; 3];
    for k in 0..3 {
        for c in 0..3 {
            p[c] += b[k][c] * weight[k];
        }
    }
    Plane {
        c: p[0] as f32,
        dx: p[1] as f32,
        dy: p[2] as f32,
    }
}

/// Snapped coordinates are clamped to ±2^24 sub-pixels (±65536 pixels, past
/// the guard band), so the edge products stay below 2^52 and i64 is exact
/// even for a vertex that rounding pushed a little outside the clip planes.
const SNAP_LIMIT: f64 = (1 << 24) as f64;

/// Round to nearest (ties to even) without a libm call: adding 1.5·2^52 leaves
/// no fraction bits. The clamp keeps it exact (and NaN maps to 0).
#[inline(always)]
fn round_to_i64(v: f64) -> i64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0;
    ((v.clamp(-SNAP_LIMIT, SNAP_LIMIT) + MAGIC) - MAGIC) as i64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `setup_cached` emits what `setup_triangle` emits, field for field, on
    /// random triangles: on screen, across the guard band and the near
    /// plane (clipped), behind the eye, degenerate, with NaN and infinite
    /// corners, both cull modes and both interpolations, with and without
    /// multisampling.
    #[test]
    fn cached_setup_is_setup_triangle() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut r = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 40) as f32 / (1u64 << 24) as f32
        };
        let specials = [f32::NAN, f32::INFINITY, 0.0, -0.0];
        let (mut emitted, mut clipped) = (0, 0);
        for round in 0..60_000 {
            let vp = Viewport::new(320, 200).with_samples(if round % 3 == 0 { 4 } else { 1 });
            let mode = SetupMode {
                cull: [Cull::Back, Cull::None, Cull::Front][round % 3],
                interpolation: if round % 2 == 0 {
                    Interpolation::Perspective
                } else {
                    Interpolation::Screen
                },
            };
            let spread = [1.2, 3.0, 40.0][round % 3];
            let mut corner = || {
                let w = 0.2 + r() * 4.0 - if round % 7 == 0 { 2.0 } else { 0.0 };
                Vec4::new(
                    (r() - 0.5) * 2.0 * spread * w,
                    (r() - 0.5) * 2.0 * spread * w,
                    (r() * 2.2 - 1.1) * w,
                    w,
                )
            };
            let mut clip = [corner(), corner(), corner()];
            if round % 11 == 0 {
                clip[1] = clip[0]; // degenerate
            }
            if round % 13 == 0 {
                clip[2][round % 4] = specials[round / 13 % 4];
            }
            let mut want = Vec::new();
            setup_triangle(&vp, mode, clip, 1, round as u32, &mut |t| want.push(t));
            let sv = clip.map(|c| ScreenVertex::new(&vp, c));
            let mut got = Vec::new();
            setup_cached(
                &vp,
                mode,
                [&sv[0], &sv[1], &sv[2]],
                || clip,
                1,
                round as u32,
                &mut |t| got.push(t),
            );
            assert_eq!(
                format!("{got:?}"),
                format!("{want:?}"),
                "round {round}: {clip:?}"
            );
            emitted += want.len();
            clipped += usize::from(sv.iter().any(|v| v.code != 0) && !want.is_empty());
        }
        // The random triangles reach every branch.
        assert!(
            emitted > 10_000 && clipped > 1_000,
            "{emitted} emitted, {clipped} clipped"
        );
    }
}
