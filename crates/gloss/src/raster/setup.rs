//! Triangle setup: clip, divide, snap to 8 sub-pixel bits, orient, cull, and
//! build the planes that the tile loop evaluates (conventions §2).
//!
//! Input: three clip-space positions (and which object/triangle they are).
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
    // Clipping leaves w > 0; rounding in extreme cases may not, and such a
    // piece has no place on screen.
    if !(v[0].clip.w > 0.0 && v[1].clip.w > 0.0 && v[2].clip.w > 0.0) {
        return;
    }
    let (hw, hh) = (vp.width as f64 * 0.5, vp.height as f64 * 0.5);
    // Divide by w, map NDC to pixels (y down) and snap to 1/256 pixel.
    let iw0 = 1.0 / v[0].clip.w as f64;
    let iw1 = 1.0 / v[1].clip.w as f64;
    let iw2 = 1.0 / v[2].clip.w as f64;
    let snap_x = |c: Vec4, iw: f64| round_to_i64((c.x as f64 * iw + 1.0) * hw * SUB);
    let snap_y = |c: Vec4, iw: f64| round_to_i64((1.0 - c.y as f64 * iw) * hh * SUB);
    let (x0s, y0s) = (snap_x(v[0].clip, iw0), snap_y(v[0].clip, iw0));
    let (mut x1s, mut y1s) = (snap_x(v[1].clip, iw1), snap_y(v[1].clip, iw1));
    let (mut x2s, mut y2s) = (snap_x(v[2].clip, iw2), snap_y(v[2].clip, iw2));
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
    let (mut iw1, mut iw2) = (iw1, iw2);
    let (mut v1, mut v2) = (v[1], v[2]);
    if back {
        std::mem::swap(&mut x1s, &mut x2s);
        std::mem::swap(&mut y1s, &mut y2s);
        std::mem::swap(&mut iw1, &mut iw2);
        std::mem::swap(&mut v1, &mut v2);
    }
    let v0 = v[0];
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
    let depth = [
        v0.clip.z as f64 * iw0 * 0.5 + 0.5,
        v1.clip.z as f64 * iw1 * 0.5 + 0.5,
        v2.clip.z as f64 * iw2 * 0.5 + 0.5,
    ];
    let z = combine(&b, depth);
    // q_j = Σ_k b_k·s_k·bary_k[j], with s_k = 1/w_k (perspective) or 1 (screen).
    let s = if mode.interpolation == Interpolation::Perspective {
        [iw0, iw1, iw2]
    } else {
        [1.0; 3]
    };
    let bary = [v0.bary, v1.bary, v2.bary];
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
