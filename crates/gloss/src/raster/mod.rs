//! Stage 5 — rasterisation: setup, binning into tiles, and the tile loop.
//!
//! Input: clip-space triangles in scene order. Output, per tile: for every
//! pixel the depth and the id of the visible [`RasterTri`] (a visibility
//! buffer), which the shading pass then turns into colour — so each pixel is
//! shaded once, whatever the overdraw.
//!
//! Determinism: triangles are set up in fixed-size chunks of the input (the
//! chunking does not depend on the thread count), each chunk bins its
//! triangles per tile in input order, and a tile walks the chunks in order.
//! Every pixel is written by one tile task, in primitive order, so the bytes
//! never depend on the number of threads.
//!
//! Coverage (conventions §2): a pixel centre is inside when all three integer edge
//! functions are positive, or zero on a top or left edge (the top-left rule),
//! on vertices snapped to 1/256 pixel. The products need 50 bits at most
//! (coordinates stay within the guard band), so i64 is exact.

pub mod samples;
pub mod setup;

use wide::f32x4;

pub use samples::Sample;
pub use setup::{setup_triangle, Plane, RasterTri, SetupMode, Viewport, SUBPIXEL_BITS};

/// Tile side in pixels.
pub const TILE: u32 = 64;
/// Bits of a visibility id that index a triangle inside its chunk. A chunk's
/// 2048 input triangles make at most 7 pieces each after clipping: < 2^15.
use crate::limits::CHUNK_LOCAL_BITS as LOCAL_BITS;
/// Input triangles per setup chunk (fixed, so results are thread-count independent).
pub use crate::limits::CHUNK_TRIS;
const _: () = assert!(CHUNK_TRIS * 7 < 1 << LOCAL_BITS);
#[cfg(any(test, feature = "testing"))]
mod standalone;
#[cfg(any(test, feature = "testing"))]
pub use standalone::{rasterize, sample_coverage, RasterOutput};

/// No triangle covers this pixel.
pub const NO_TRIANGLE: u32 = u32::MAX;

/// The output of setup for one chunk of input triangles, binned by tile.
#[derive(Debug, Default)]
pub struct Chunk {
    pub tris: Vec<RasterTri>,
    /// `tile_tris[tile_start[t]..tile_start[t + 1]]` are the chunk's triangles touching tile t.
    tile_start: Vec<u32>,
    tile_tris: Vec<u32>,
}

/// The tile grid of a frame.
#[derive(Clone, Copy, Debug)]
pub struct Tiles {
    pub width: u32,
    pub height: u32,
    pub cols: u32,
    pub rows: u32,
}

impl Tiles {
    pub fn new(width: u32, height: u32) -> Tiles {
        Tiles {
            width,
            height,
            cols: width.div_ceil(TILE),
            rows: height.div_ceil(TILE),
        }
    }
    pub fn count(&self) -> usize {
        (self.cols * self.rows) as usize
    }
    /// Pixel rectangle of tile t: (x0, y0, x1, y1), exclusive ends.
    pub fn rect(&self, t: usize) -> (u32, u32, u32, u32) {
        let (tx, ty) = (t as u32 % self.cols, t as u32 / self.cols);
        let (x0, y0) = (tx * TILE, ty * TILE);
        (
            x0,
            y0,
            (x0 + TILE).min(self.width),
            (y0 + TILE).min(self.height),
        )
    }
}

impl Chunk {
    /// Bins `tris` into the tiles their bounding boxes touch, keeping input order.
    pub fn bin(tris: Vec<RasterTri>, tiles: &Tiles) -> Chunk {
        let n = tiles.count();
        let mut start = vec![0u32; n + 1];
        let span = |t: &RasterTri| {
            let s = TILE.trailing_zeros();
            (
                (t.x0 as u32) >> s,
                (t.y0 as u32) >> s,
                (t.x1 as u32) >> s,
                (t.y1 as u32) >> s,
            )
        };
        for t in &tris {
            let (bx0, by0, bx1, by1) = span(t);
            for by in by0..=by1 {
                for bx in bx0..=bx1 {
                    start[(by * tiles.cols + bx) as usize + 1] += 1;
                }
            }
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut list = vec![0u32; start[n] as usize];
        for (i, t) in tris.iter().enumerate() {
            let (bx0, by0, bx1, by1) = span(t);
            for by in by0..=by1 {
                for bx in bx0..=bx1 {
                    let slot = &mut fill[(by * tiles.cols + bx) as usize];
                    list[*slot as usize] = i as u32;
                    *slot += 1;
                }
            }
        }
        Chunk {
            tris,
            tile_start: start,
            tile_tris: list,
        }
    }

    /// The chunk's triangles (local indices) that touch tile `t`, in input order.
    #[inline]
    pub fn in_tile(&self, t: usize) -> &[u32] {
        &self.tile_tris[self.tile_start[t] as usize..self.tile_start[t + 1] as usize]
    }
}

/// Visibility id of local triangle `local` of chunk `chunk`.
#[inline(always)]
pub fn vis_id(chunk: usize, local: u32) -> u32 {
    ((chunk as u32) << LOCAL_BITS) | local
}

/// The raster triangle behind a visibility id.
#[inline(always)]
pub fn lookup(chunks: &[Chunk], id: u32) -> &RasterTri {
    &chunks[(id >> LOCAL_BITS) as usize].tris[(id & ((1 << LOCAL_BITS) - 1)) as usize]
}

/// Calls `visit(x, y)` for every pixel centre of `tri` inside the pixel
/// rectangle [rx0, rx1) × [ry0, ry1), row by row, left to right.
#[cfg(any(test, feature = "testing"))]
#[inline(always)]
pub fn traverse(
    tri: &RasterTri,
    rx0: i32,
    ry0: i32,
    rx1: i32,
    ry1: i32,
    mut visit: impl FnMut(i32, i32),
) {
    let Some((x0, y0, x1, y1, row, step_x, step_y)) =
        edges(tri, rx0, ry0, rx1, ry1, Sample::CENTRE)
    else {
        return;
    };
    #[cfg(target_arch = "x86_64")]
    {
        // The rectangle rounded up to whole groups of four columns.
        let (w4, h) = ((((x1 - x0) + 3) & !3) as i64, (y1 - y0) as i64);
        if fits_i32(&row, &step_x, &step_y, w4 - 1, h - 1) {
            // SAFETY: every edge value over the rectangle fits in i32 (checked at
            // its corners; the functions are linear); SSE2 is part of x86-64.
            unsafe { simd::traverse_i32(x0, y0, x1, y1, row, step_x, step_y, &mut visit) };
            return;
        }
    }
    traverse_scalar(x0, y0, x1, y1, row, step_x, step_y, &mut visit);
}

/// Extra entries a tile buffer needs past `TILE × TILE` for [`depth_test`]'s
/// four-wide stores at a row's end.
pub const TILE_SLACK: usize = 4;

/// Rasterises `tri` into one tile's depth and visibility buffers: for each
/// covered pixel centre of the tile rectangle [tx0, tx1) × [ty0, ty1) whose
/// depth is less than the stored one, stores the depth and `id`. The buffers
/// are row-major with stride [`TILE`], origin (tx0, ty0), and hold
/// `TILE × TILE + TILE_SLACK` entries.
///
/// The same as calling [`traverse`] with a scalar depth test (the reference,
/// [`depth_test_reference`]); on x86-64 four pixels go at once. With a
/// multisample position `at` (not the centre), coverage and depth are those
/// at that position of each pixel: the buffers are that sample's.
#[inline]
pub fn depth_test(
    tri: &RasterTri,
    (tx0, ty0, tx1, ty1): (i32, i32, i32, i32),
    at: Sample,
    depth: &mut [f32],
    ids: &mut [u32],
    id: u32,
) {
    let Some((x0, y0, x1, y1, row, step_x, step_y)) = edges(tri, tx0, ty0, tx1, ty1, at) else {
        return;
    };
    assert!(
        depth.len() >= (TILE * TILE) as usize + TILE_SLACK
            && ids.len() >= (TILE * TILE) as usize + TILE_SLACK
    );
    #[cfg(target_arch = "x86_64")]
    {
        let (w4, h) = ((((x1 - x0) + 3) & !3) as i64, (y1 - y0) as i64);
        if (tx1 - tx0) as u32 <= TILE
            && (ty1 - ty0) as u32 <= TILE
            && fits_i32(&row, &step_x, &step_y, w4 - 1, h - 1)
        {
            // SAFETY: edge values fit in i32 (checked at the corners); the rectangle
            // is inside the tile and the buffers have the slack for the last group.
            unsafe {
                simd::depth_test_i32(
                    tri,
                    (tx0, ty0),
                    at.px,
                    (x0, y0, x1, y1),
                    row,
                    step_x,
                    step_y,
                    depth,
                    ids,
                    id,
                )
            };
            return;
        }
    }
    let _ = (x0, y0, x1, y1, row, step_x, step_y);
    depth_test_reference(tri, (tx0, ty0, tx1, ty1), at, depth, ids, id);
}

/// [`depth_test`] one pixel at a time through [`traverse_reference`].
pub fn depth_test_reference(
    tri: &RasterTri,
    rect: (i32, i32, i32, i32),
    at: Sample,
    depth: &mut [f32],
    ids: &mut [u32],
    id: u32,
) {
    depth_test_where(tri, rect, at, depth, ids, id, |_, _| true);
}

/// [`depth_test_reference`] for a cut-out surface (conventions §2, "Alpha
/// masks"): a sample that passes the depth test is written only where
/// `keep(x, y)` says the surface is there (its alpha at that sample reaches
/// the cutoff). `keep` runs after the depth test, so hidden samples cost no
/// texture lookup.
pub fn depth_test_where(
    tri: &RasterTri,
    (tx0, ty0, tx1, ty1): (i32, i32, i32, i32),
    at: Sample,
    depth: &mut [f32],
    ids: &mut [u32],
    id: u32,
    mut keep: impl FnMut(i32, i32) -> bool,
) {
    traverse_sample_reference(tri, (tx0, ty0, tx1, ty1), at, |x, y| {
        let i = ((y - ty0) as u32 * TILE + (x - tx0) as u32) as usize;
        // The centre's offsets are 0.0: the same bits as without samples.
        let z = tri
            .z
            .at((x - tri.x0) as f32 + at.px.0, (y - tri.y0) as f32 + at.px.1);
        // Depth test "less" before shading.
        if z < depth[i] && keep(x, y) {
            depth[i] = z;
            ids[i] = id;
        }
    });
}

/// The part of `tri`'s bounding box inside the rectangle, and the three edge
/// functions at its first pixel centre with their steps per column and row.
type Edges = (i32, i32, i32, i32, [i64; 3], [i64; 3], [i64; 3]);

#[inline(always)]
fn edges(tri: &RasterTri, rx0: i32, ry0: i32, rx1: i32, ry1: i32, at: Sample) -> Option<Edges> {
    let sub = 1i64 << SUBPIXEL_BITS;
    let half = sub / 2;
    let (mut x0, mut y0) = (tri.x0.max(rx0), tri.y0.max(ry0));
    let (mut x1, mut y1) = ((tri.x1 + 1).min(rx1), (tri.y1 + 1).min(ry1));
    if at != Sample::CENTRE {
        // The pixels whose sample `at` lies within the vertices' extent: no
        // wider than the centres' box (the triangle's box reaches every sample).
        let span = |v: &[i32; 3], o: i64| {
            let (lo, hi) = (
                *v.iter().min().unwrap() as i64,
                *v.iter().max().unwrap() as i64,
            );
            (
                (lo - half - o + sub - 1).div_euclid(sub) as i32,
                (hi - half - o).div_euclid(sub) as i32 + 1,
            )
        };
        let (sx0, sx1) = span(&tri.x, at.sub.0);
        let (sy0, sy1) = span(&tri.y, at.sub.1);
        (x0, x1, y0, y1) = (x0.max(sx0), x1.min(sx1), y0.max(sy0), y1.min(sy1));
    }
    if x0 >= x1 || y0 >= y1 {
        return None;
    }
    // Edge k runs from vertex k to vertex k+1: E(p) = dy·(p.x − a.x) − dx·(p.y − a.y).
    let mut row = [0i64; 3];
    let mut step_x = [0i64; 3];
    let mut step_y = [0i64; 3];
    let (px, py) = (
        x0 as i64 * sub + half + at.sub.0,
        y0 as i64 * sub + half + at.sub.1,
    );
    for k in 0..3 {
        let (ax, ay) = (tri.x[k] as i64, tri.y[k] as i64);
        let (bx, by) = (tri.x[(k + 1) % 3] as i64, tri.y[(k + 1) % 3] as i64);
        let (dx, dy) = (bx - ax, by - ay);
        // Top-left rule: a left edge goes down (dy > 0), a top edge goes left
        // (dy = 0, dx < 0); elsewhere a centre exactly on the edge is outside.
        let top_left = dy > 0 || (dy == 0 && dx < 0);
        row[k] = dy * (px - ax) - dx * (py - ay) - if top_left { 0 } else { 1 };
        step_x[k] = dy * sub;
        step_y[k] = -dx * sub;
    }
    Some((x0, y0, x1, y1, row, step_x, step_y))
}

/// [`traverse`] without the SIMD path: one pixel at a time, i64 edge
/// functions — the reference the fast path is tested against.
#[cfg(test)]
pub fn traverse_reference(
    tri: &RasterTri,
    rx0: i32,
    ry0: i32,
    rx1: i32,
    ry1: i32,
    visit: impl FnMut(i32, i32),
) {
    traverse_sample_reference(tri, (rx0, ry0, rx1, ry1), Sample::CENTRE, visit);
}

/// [`traverse_reference`] at the sample position `at` of each pixel: the
/// pixels of the rectangle whose sample `at` the triangle covers.
pub fn traverse_sample_reference(
    tri: &RasterTri,
    (rx0, ry0, rx1, ry1): (i32, i32, i32, i32),
    at: Sample,
    mut visit: impl FnMut(i32, i32),
) {
    let Some((x0, y0, x1, y1, row, step_x, step_y)) = edges(tri, rx0, ry0, rx1, ry1, at) else {
        return;
    };
    traverse_scalar(x0, y0, x1, y1, row, step_x, step_y, &mut visit);
}

/// Whether `tri` covers the sample `at` of pixel (x, y), by the same edge
/// functions and top-left rule as the traversal.
pub fn covers(tri: &RasterTri, x: i32, y: i32, at: Sample) -> bool {
    edges(tri, x, y, x + 1, y + 1, at)
        .is_some_and(|(_, _, _, _, row, _, _)| row.iter().all(|&e| e >= 0))
}

/// The reference loop: one pixel at a time, i64 edge functions.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn traverse_scalar(
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
    mut row: [i64; 3],
    step_x: [i64; 3],
    step_y: [i64; 3],
    visit: &mut impl FnMut(i32, i32),
) {
    for y in y0..y1 {
        let mut e = row;
        for x in x0..x1 {
            if (e[0] | e[1] | e[2]) >= 0 {
                visit(x, y);
            }
            e[0] += step_x[0];
            e[1] += step_x[1];
            e[2] += step_x[2];
        }
        row[0] += step_y[0];
        row[1] += step_y[1];
        row[2] += step_y[2];
    }
}

/// Whether every edge value `row + i·step_x + j·step_y` for 0 ≤ i ≤ di,
/// 0 ≤ j ≤ dj fits in i32 (linear, so the corners decide).
#[inline(always)]
fn fits_i32(row: &[i64; 3], step_x: &[i64; 3], step_y: &[i64; 3], di: i64, dj: i64) -> bool {
    let ok = |v: i64| v >= i32::MIN as i64 && v <= i32::MAX as i64;
    (0..3).all(|k| {
        let (a, b) = (row[k], row[k] + step_x[k] * di);
        ok(a) && ok(b) && ok(a + step_y[k] * dj) && ok(b + step_y[k] * dj)
    })
}

/// Traversal four pixels at a time (SSE2), for triangles whose edge values
/// fit in i32 over the rectangle — nearly all of them. Bit-for-bit the same
/// coverage as [`traverse_scalar`]: the same integer edge values, compared
/// with the same sign test.
#[cfg(target_arch = "x86_64")]
mod simd {
    use std::arch::x86_64::*;

    /// The three edge functions for the four columns x0..x0+3 of the first
    /// row (lane l starts at row + l·step_x), and their steps for four
    /// columns and for one row, as i32 lanes.
    ///
    /// # Safety
    /// The values fit in i32 (the callers' promise).
    #[inline(always)]
    unsafe fn lanes4(
        row: [i64; 3],
        step_x: [i64; 3],
        step_y: [i64; 3],
    ) -> ([__m128i; 3], [__m128i; 3], [__m128i; 3]) {
        // SAFETY: plain SSE2 sets.
        unsafe {
            let edge = |k: usize| {
                let s = step_x[k] as i32;
                _mm_add_epi32(
                    _mm_set1_epi32(row[k] as i32),
                    _mm_set_epi32(3 * s, 2 * s, s, 0),
                )
            };
            (
                [edge(0), edge(1), edge(2)],
                [0, 1, 2].map(|k| _mm_set1_epi32((step_x[k] * 4) as i32)),
                [0, 1, 2].map(|k| _mm_set1_epi32(step_y[k] as i32)),
            )
        }
    }

    /// Lane-wise a + b for the three edge functions.
    #[inline(always)]
    fn add3(a: [__m128i; 3], b: &[__m128i; 3]) -> [__m128i; 3] {
        // SAFETY: SSE2 is part of x86-64.
        unsafe {
            [
                _mm_add_epi32(a[0], b[0]),
                _mm_add_epi32(a[1], b[1]),
                _mm_add_epi32(a[2], b[2]),
            ]
        }
    }

    /// The four-wide body of [`super::depth_test`].
    ///
    /// # Safety
    /// Every edge value over the rectangle (width rounded up to a multiple of
    /// 4) fits in i32; the rectangle lies in the tile at (tx0, ty0); the
    /// buffers hold `TILE × TILE + TILE_SLACK` entries.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn depth_test_i32(
        tri: &crate::raster::RasterTri,
        (tx0, ty0): (i32, i32),
        (ox, oy): (f32, f32),
        (x0, y0, x1, y1): (i32, i32, i32, i32),
        row: [i64; 3],
        step_x: [i64; 3],
        step_y: [i64; 3],
        depth: &mut [f32],
        ids: &mut [u32],
        id: u32,
    ) {
        // SAFETY: SSE2 on plain vectors; every load/store index is below
        // TILE·TILE + 4 because x − tx0 < TILE and y − ty0 < TILE.
        unsafe {
            let (mut r, sx4, sy) = lanes4(row, step_x, step_y);
            let lanes = _mm_set_epi32(3, 2, 1, 0);
            let minus_one = _mm_set1_epi32(-1);
            let idv = _mm_set1_epi32(id as i32);
            let (zc, zdx) = (_mm_set1_ps(tri.z.c), _mm_set1_ps(tri.z.dx));
            let xend = _mm_set1_epi32(x1);
            for y in y0..y1 {
                let mut e = r;
                // z = (c + dx·fx) + dy·fy, in the order of Plane::at.
                let zdy = _mm_set1_ps(tri.z.dy * ((y - tri.y0) as f32 + oy));
                let base = ((y - ty0) as u32 * crate::raster::TILE) as usize;
                let mut x = x0;
                while x < x1 {
                    let all = _mm_or_si128(_mm_or_si128(e[0], e[1]), e[2]);
                    let xs = _mm_add_epi32(_mm_set1_epi32(x), lanes);
                    // Covered (all edges ≥ 0) and inside the rectangle.
                    let cov =
                        _mm_and_si128(_mm_cmpgt_epi32(all, minus_one), _mm_cmplt_epi32(xs, xend));
                    if _mm_movemask_epi8(cov) != 0 {
                        let fx = _mm_add_ps(
                            _mm_cvtepi32_ps(_mm_sub_epi32(xs, _mm_set1_epi32(tri.x0))),
                            _mm_set1_ps(ox),
                        );
                        let z = _mm_add_ps(_mm_add_ps(zc, _mm_mul_ps(zdx, fx)), zdy);
                        let i = base + (x - tx0) as usize;
                        let dp = depth.as_mut_ptr().add(i);
                        let ip = ids.as_mut_ptr().add(i) as *mut __m128i;
                        let d = _mm_loadu_ps(dp);
                        let m = _mm_and_ps(_mm_castsi128_ps(cov), _mm_cmplt_ps(z, d));
                        _mm_storeu_ps(dp, _mm_or_ps(_mm_and_ps(m, z), _mm_andnot_ps(m, d)));
                        let mi = _mm_castps_si128(m);
                        let old = _mm_loadu_si128(ip);
                        _mm_storeu_si128(
                            ip,
                            _mm_or_si128(_mm_and_si128(mi, idv), _mm_andnot_si128(mi, old)),
                        );
                    }
                    e = add3(e, &sx4);
                    x += 4;
                }
                r = add3(r, &sy);
            }
        }
    }

    /// # Safety
    /// Every edge value over the rectangle (its width rounded up to a
    /// multiple of 4) fits in i32.
    #[cfg(any(test, feature = "testing"))]
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn traverse_i32(
        x0: i32,
        y0: i32,
        x1: i32,
        y1: i32,
        row: [i64; 3],
        step_x: [i64; 3],
        step_y: [i64; 3],
        visit: &mut impl FnMut(i32, i32),
    ) {
        // SAFETY: SSE2 intrinsics on plain integer vectors; values fit by the caller's promise.
        unsafe {
            let (mut r, sx4, sy) = lanes4(row, step_x, step_y);
            for y in y0..y1 {
                let mut e = r;
                let mut x = x0;
                while x < x1 {
                    let all = _mm_or_si128(_mm_or_si128(e[0], e[1]), e[2]);
                    // Bit l set when lane l has a negative edge value (outside).
                    let outside = _mm_movemask_ps(_mm_castsi128_ps(all)) as u32;
                    let mut inside = !outside & 0xf;
                    // Lanes past the rectangle's right end are not pixels of it.
                    let valid = x1 - x;
                    if valid < 4 {
                        inside &= (1 << valid) - 1;
                    }
                    while inside != 0 {
                        let l = inside.trailing_zeros() as i32;
                        visit(x + l, y);
                        inside &= inside - 1;
                    }
                    e = add3(e, &sx4);
                    x += 4;
                }
                r = add3(r, &sy);
            }
        }
    }
}

/// Calls `f(k, q, s)` for the pixels k, k+1, k+2, k+3 of a run of `len`
/// pixels of `tri` that starts at (fx0, fy) relative to the triangle's
/// origin: q the planes q_j at the four pixels (`c + dx·fx + dy·fy`, as
/// the scalar [`Plane::at`] evaluates them), s = 1/Σq (lanes past the run
/// are computed and meant to be ignored). The one four-lane walk of a run:
/// the renderer's Phong interpolation and texturing's uv lanes both take
/// their planes from it.
#[inline(always)]
pub fn for_run_planes(
    tri: &RasterTri,
    fx0: f32,
    fy: f32,
    len: usize,
    mut f: impl FnMut(usize, [f32x4; 3], f32x4),
) {
    let lanes = f32x4::from([0.0, 1.0, 2.0, 3.0]);
    let plane = |p: &Plane, fx: f32x4| {
        f32x4::splat(p.c) + f32x4::splat(p.dx) * fx + f32x4::splat(p.dy * fy)
    };
    let mut k = 0;
    while k < len {
        let fx = f32x4::splat(fx0 + k as f32) + lanes;
        let q = [
            plane(&tri.q[0], fx),
            plane(&tri.q[1], fx),
            plane(&tri.q[2], fx),
        ];
        let s = f32x4::ONE / (q[0] + q[1] + q[2]);
        f(k, q, s);
        k += 4;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Cull, Interpolation};
    use glam::Vec4;

    /// A small seeded generator (xorshift), so the test needs no dependency.
    fn rng(state: &mut u64) -> f32 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 40) as f32 / (1u64 << 24) as f32
    }

    /// The SIMD traversal visits exactly the pixels of the scalar reference,
    /// in the same order, for small, large and sliver triangles.
    #[test]
    fn simd_traversal_equals_reference() {
        let vp = Viewport::new(97, 61);
        let mode = SetupMode {
            cull: Cull::None,
            interpolation: Interpolation::Perspective,
        };
        let mut s = 0x9e3779b97f4a7c15u64;
        let mut checked = 0;
        for i in 0..3000 {
            let scale = [0.05, 0.5, 3.0, 40.0][i % 4];
            let c = (rng(&mut s) * 2.0 - 1.0, rng(&mut s) * 2.0 - 1.0);
            let v = [0, 1, 2].map(|_| {
                let w = 0.2 + rng(&mut s) * 3.0;
                Vec4::new(
                    (c.0 + (rng(&mut s) - 0.5) * scale) * w,
                    (c.1 + (rng(&mut s) - 0.5) * scale) * w,
                    0.0,
                    w,
                )
            });
            let mut tris = Vec::new();
            setup_triangle(&vp, mode, v, 0, 0, &mut |t| tris.push(t));
            for t in &tris {
                for (rx0, ry0, rx1, ry1) in [(0, 0, 97, 61), (5, 3, 38, 20), (64, 0, 97, 61)] {
                    let (mut a, mut b) = (Vec::new(), Vec::new());
                    traverse(t, rx0, ry0, rx1, ry1, |x, y| a.push((x, y)));
                    traverse_reference(t, rx0, ry0, rx1, ry1, |x, y| b.push((x, y)));
                    assert_eq!(
                        a,
                        b,
                        "triangle {i}: {t:?} in rect {:?}",
                        (rx0, ry0, rx1, ry1)
                    );
                    checked += a.len();
                }
            }
        }
        assert!(checked > 100_000, "only {checked} pixels compared");
    }

    /// The four-wide depth test leaves exactly the buffers of the reference,
    /// over sequences of overlapping triangles in full and partial tiles, at
    /// the pixel centre and at every sample position of the 4 and 16 patterns.
    #[test]
    fn simd_depth_test_equals_reference() {
        let mut positions = vec![Sample::CENTRE];
        positions.extend(
            samples::pattern(4)
                .unwrap()
                .iter()
                .map(|&o| Sample::sixteenths(o)),
        );
        positions.extend(
            samples::pattern(16)
                .unwrap()
                .iter()
                .map(|&o| Sample::sixteenths(o)),
        );
        for at in positions {
            simd_depth_test_equals_reference_at(at);
        }
    }

    fn simd_depth_test_equals_reference_at(at: Sample) {
        let vp = Viewport::new(150, 90).with_samples(if at == Sample::CENTRE { 1 } else { 4 });
        let mode = SetupMode {
            cull: Cull::None,
            interpolation: Interpolation::Perspective,
        };
        let mut s = 0x853c49e6748fea9bu64;
        let n = (TILE * TILE) as usize + TILE_SLACK;
        for rect in [(0, 0, 64, 64), (64, 0, 128, 64), (128, 64, 150, 90)] {
            let (mut da, mut ia) = (vec![1.0f32; n], vec![NO_TRIANGLE; n]);
            let (mut db, mut ib) = (da.clone(), ia.clone());
            for i in 0..2000u32 {
                let scale = [0.05, 0.3, 2.0][i as usize % 3];
                let c = (rng(&mut s) * 2.0 - 1.0, rng(&mut s) * 2.0 - 1.0);
                let v = [0, 1, 2].map(|_| {
                    let w = 0.5 + rng(&mut s) * 2.0;
                    let z = rng(&mut s) * 2.0 - 1.0;
                    Vec4::new(
                        (c.0 + (rng(&mut s) - 0.5) * scale) * w,
                        (c.1 + (rng(&mut s) - 0.5) * scale) * w,
                        z * w,
                        w,
                    )
                });
                setup_triangle(&vp, mode, v, 0, i, &mut |t| {
                    depth_test(&t, rect, at, &mut da, &mut ia, i);
                    depth_test_reference(&t, rect, at, &mut db, &mut ib, i);
                });
            }
            assert_eq!(ia, ib, "ids differ in tile {rect:?} at {at:?}");
            assert!(
                da.iter().zip(&db).all(|(a, b)| a.to_bits() == b.to_bits()),
                "depths differ in tile {rect:?}"
            );
            assert!(
                ia.iter().filter(|&&i| i != NO_TRIANGLE).count() > 500,
                "too few pixels drawn in {rect:?}"
            );
        }
    }
}
