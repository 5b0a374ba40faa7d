//! Triangle setup: clip, divide, snap to 8 sub-pixel bits, orient, cull, and
//! build the planes that the tile loop evaluates (SPEC §2).
//!
//! Input: three clip-space positions (and which object/triangle they are).
//! Output: zero or more [`RasterTri`]s — one per piece left after clipping —
//! with integer vertices in 1/256 pixel, a pixel bounding box on screen, and
//! f32 planes for depth and for the perspective-correct barycentrics of the
//! original triangle. The planes are built in f64 from the SNAPPED vertices,
//! so coverage, depth and attributes all describe the same triangle.

use glam::{Vec3, Vec4};

use crate::clip::{ClipVertex, Planes};
use crate::scene::{Cull, Interpolation};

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
#[derive(Clone, Copy, Debug)]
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
}

/// What setup needs to know about the frame.
#[derive(Clone, Copy, Debug)]
pub struct Viewport {
    pub width: u32,
    pub height: u32,
    pub planes: Planes,
}

impl Viewport {
    pub fn new(width: u32, height: u32) -> Viewport {
        Viewport {
            width,
            height,
            planes: Planes::new(width, height),
        }
    }
}

/// Per-triangle render state that setup needs.
#[derive(Clone, Copy, Debug)]
pub struct SetupMode {
    pub cull: Cull,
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
    let codes = clip.map(|p| vp.planes.outcode(p));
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
    let (w, h) = (vp.width as f64, vp.height as f64);
    // Divide by w, map NDC to pixels (y down) and snap to 1/256 pixel.
    let mut sx = [0i64; 3];
    let mut sy = [0i64; 3];
    let mut inv_w = [0f64; 3];
    let mut depth = [0f64; 3];
    for k in 0..3 {
        let c = v[k].clip;
        let iw = 1.0 / c.w as f64;
        inv_w[k] = iw;
        let px = (c.x as f64 * iw + 1.0) * 0.5 * w;
        let py = (1.0 - c.y as f64 * iw) * 0.5 * h;
        sx[k] = (px * SUB).round() as i64;
        sy[k] = (py * SUB).round() as i64;
        depth[k] = c.z as f64 * iw * 0.5 + 0.5;
    }
    // Twice the signed area in 1/65536 pixel²: positive for front faces
    // (counter-clockwise on screen, as the picture is seen).
    let area = (sy[1] - sy[0]) * (sx[2] - sx[0]) - (sx[1] - sx[0]) * (sy[2] - sy[0]);
    if area == 0 {
        return;
    }
    let back = area < 0;
    match mode.cull {
        Cull::Back if back => return,
        Cull::Front if !back => return,
        _ => {}
    }
    // Order the vertices so the interior is positive for every edge.
    let order = if back { [0, 2, 1] } else { [0, 1, 2] };
    let sx = order.map(|k| sx[k]);
    let sy = order.map(|k| sy[k]);
    let inv_w = order.map(|k| inv_w[k]);
    let depth = order.map(|k| depth[k]);
    let bary = order.map(|k| v[k].bary);
    let area = area.abs();

    // Pixel bounding box of the covered centres (centre of pixel i is i·256 + 128).
    let min_x = sx.iter().min().copied().unwrap_or(0);
    let max_x = sx.iter().max().copied().unwrap_or(0);
    let min_y = sy.iter().min().copied().unwrap_or(0);
    let max_y = sy.iter().max().copied().unwrap_or(0);
    let x0 = ((min_x - HALF + (1 << SUBPIXEL_BITS) - 1) >> SUBPIXEL_BITS).max(0);
    let y0 = ((min_y - HALF + (1 << SUBPIXEL_BITS) - 1) >> SUBPIXEL_BITS).max(0);
    let x1 = ((max_x - HALF) >> SUBPIXEL_BITS).min(vp.width as i64 - 1);
    let y1 = ((max_y - HALF) >> SUBPIXEL_BITS).min(vp.height as i64 - 1);
    if x0 > x1 || y0 > y1 {
        return;
    }

    // Barycentric planes b_k of the piece, from the edge opposite vertex k,
    // evaluated relative to the centre of pixel (x0, y0), in pixel units.
    let a = area as f64 / (SUB * SUB);
    let (ox, oy) = (x0 as f64 + 0.5, y0 as f64 + 0.5);
    let mut b = [[0f64; 3]; 3]; // [k] = (value at origin, d/dx, d/dy)
    for k in 0..3 {
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let (ax, ay) = (sx[i] as f64 / SUB, sy[i] as f64 / SUB);
        let (bx, by) = (sx[j] as f64 / SUB, sy[j] as f64 / SUB);
        let (ex, ey) = (by - ay, -(bx - ax));
        b[k] = [(ex * (ox - ax) + ey * (oy - ay)) / a, ex / a, ey / a];
    }
    let z = combine(&b, depth);
    // q_j = Σ_k b_k·s_k·bary_k[j], with s_k = 1/w_k (perspective) or 1 (screen).
    let s = if mode.interpolation == Interpolation::Perspective {
        inv_w
    } else {
        [1.0; 3]
    };
    let q = [0, 1, 2].map(|j| combine(&b, [0, 1, 2].map(|k| bary[k][j] as f64 * s[k])));
    emit(RasterTri {
        x: sx.map(|c| c as i32),
        y: sy.map(|c| c as i32),
        x0: x0 as i32,
        y0: y0 as i32,
        x1: x1 as i32,
        y1: y1 as i32,
        z,
        q,
        object,
        triangle,
        back,
    });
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
