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

#[cfg(target_arch = "x86_64")]
mod avx2;
pub mod samples;
pub mod setup;

use wide::f32x4;

pub use samples::{Sample, SampleSums};
pub use setup::{
    setup_cached, setup_triangle, Plane, RasterTri, ScreenVertex, SetupMode, Viewport,
    SUBPIXEL_BITS,
};

use crate::simd::isa::{Isa, Supported};
use crate::simd::lane8::Lane8;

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
/// [`depth_test_reference`]); on x86-64 four pixels go at once, eight with
/// AVX2 ([`Isa::active`]). Sample positions other than the centre go
/// through [`depth_test_samples`].
#[inline]
pub fn depth_test(
    tri: &RasterTri,
    rect: (i32, i32, i32, i32),
    depth: &mut [f32],
    ids: &mut [u32],
    id: u32,
) {
    depth_test_on(Supported::active(), tri, rect, depth, ids, id)
}

/// [`depth_test`] on the instruction set `isa` (one the CPU
/// has, as its type says); every `isa` leaves the same bits.
#[inline(always)]
pub fn depth_test_on(
    isa: Supported,
    tri: &RasterTri,
    (tx0, ty0, tx1, ty1): (i32, i32, i32, i32),
    depth: &mut [f32],
    ids: &mut [u32],
    id: u32,
) {
    let Some((x0, y0, x1, y1, row, step_x, step_y)) =
        edges(tri, tx0, ty0, tx1, ty1, Sample::CENTRE)
    else {
        return;
    };
    assert!(
        depth.len() >= (TILE * TILE) as usize + TILE_SLACK
            && ids.len() >= (TILE * TILE) as usize + TILE_SLACK
    );
    #[cfg(target_arch = "x86_64")]
    {
        let in_tile = (tx1 - tx0) as u32 <= TILE && (ty1 - ty0) as u32 <= TILE;
        let h = (y1 - y0) as i64;
        if isa == Isa::Avx2 && in_tile {
            let (xa, row_a) = avx2::aligned_start(tx0, x0, &row, &step_x);
            let w8 = (((x1 - xa) + 7) & !7) as i64;
            if fits_i32(&row_a, &step_x, &step_y, w8 - 1, h - 1) {
                let edges = (x0, y0, x1, y1, row, step_x, step_y);
                // SAFETY: the CPU has AVX2 (`isa` is a `Supported` one); the
                // edge values over the eight-wide groups fit in i32 (checked
                // at their corners; the functions are linear); the box is
                // inside the tile and the buffers hold a tile.
                unsafe {
                    avx2::depth_test_i32(tri, (tx0, ty0), edges, (xa, row_a), depth, ids, id)
                };
                return;
            }
        }
        let w4 = (((x1 - x0) + 3) & !3) as i64;
        if in_tile && fits_i32(&row, &step_x, &step_y, w4 - 1, h - 1) {
            // SAFETY: edge values fit in i32 (checked at the corners); the rectangle
            // is inside the tile and the buffers have the slack for the last group.
            unsafe {
                simd::depth_test_i32(
                    tri,
                    (tx0, ty0),
                    (x0, y0, x1, y1, row, step_x, step_y),
                    depth,
                    ids,
                    id,
                )
            };
            return;
        }
    }
    let _ = (isa, x0, y0, x1, y1, row, step_x, step_y);
    depth_test_reference(tri, (tx0, ty0, tx1, ty1), depth, ids, id);
}

/// Set in the id a multisampled plane stores where the triangle does not
/// cover the pixel's centre (conventions §2, "Multisampling"): a pixel's
/// fragments learn from their ids alone whether they are shaded at the
/// centre. The flag belongs to the pixel and the triangle, so a pixel whose
/// samples all show one triangle has one id on every plane — and never the
/// flag, since the centre lies in the hull of every pattern's samples and
/// the edge functions are linear. Visibility ids stay below 2³¹
/// (`limits::MAX_TRIANGLES`); [`NO_TRIANGLE`] has the bit set.
pub const OFF_CENTRE: u32 = 1 << 31;

/// The id a plane at sample position `at` stores for `tri` at pixel (x, y):
/// `id`, with [`OFF_CENTRE`] where `tri` misses the pixel's centre (never
/// at the centre itself).
#[inline(always)]
pub fn sample_id(tri: &RasterTri, x: i32, y: i32, at: Sample, id: u32) -> u32 {
    if at == Sample::CENTRE || covers(tri, x, y, Sample::CENTRE) {
        id
    } else {
        id | OFF_CENTRE
    }
}

/// Entries of one sample's plane in the buffers of [`depth_test_samples`]:
/// a tile and the slack of its last four-wide store.
pub const PLANE: usize = (TILE * TILE) as usize + TILE_SLACK;

/// [`depth_test`] at every sample position of `samples` at once: sample
/// k's depth and visibility plane is `depth[k·PLANE..(k + 1)·PLANE]` (and
/// the same of `ids`), its ids flagged [`OFF_CENTRE`] where the triangle
/// misses the pixel centre ([`sample_id`]). The same buffers as
/// [`depth_test_samples_reference`], one scalar depth test per sample; on
/// x86-64 the edge functions are walked once, over the triangle's pixel
/// box, and each sample's edge values are the centre's plus a constant
/// (conventions §2, "Multisampling").
#[inline]
pub fn depth_test_samples(
    tri: &RasterTri,
    rect: (i32, i32, i32, i32),
    samples: &[Sample],
    depth: &mut [f32],
    ids: &mut [u32],
    id: u32,
) {
    assert!(depth.len() >= samples.len() * PLANE && ids.len() >= samples.len() * PLANE);
    if samples == [Sample::CENTRE] {
        return depth_test(tri, rect, depth, ids, id);
    }
    #[cfg(target_arch = "x86_64")]
    {
        let (tx0, ty0, tx1, ty1) = rect;
        let Some((x0, y0, x1, y1, row, step_x, step_y)) =
            edges(tri, tx0, ty0, tx1, ty1, Sample::CENTRE)
        else {
            return;
        };
        let (w4, h) = ((((x1 - x0) + 3) & !3) as i64, (y1 - y0) as i64);
        // Every sample lies within a pixel of its centre, so its edge values
        // over the box lie between the centres' over the box grown by a
        // pixel on every side (the functions are linear): one check at that
        // box's corners covers them all.
        let grown = [0, 1, 2].map(|k| row[k] - step_x[k] - step_y[k]);
        let fits = fits_i32(&grown, &step_x, &step_y, w4 + 1, h + 1);
        if (tx1 - tx0) as u32 <= TILE && (ty1 - ty0) as u32 <= TILE && fits {
            let mut at = [(0.0f32, 0.0f32); 16];
            let mut off = [[0i32; 3]; 16];
            let m = samples.len().min(16);
            for (k, s) in samples[..m].iter().enumerate() {
                at[k] = s.px;
                // Fits: the centre's value plus it is a sample's value.
                off[k] = sample_offsets(&step_x, &step_y, *s).map(|v| v as i32);
            }
            let edges = (x0, y0, x1, y1, row, step_x, step_y);
            macro_rules! go {
                ($n:literal) => {
                    // SAFETY: every sample's edge values over the box (its
                    // width rounded up to four) fit in i32 (checked at the
                    // corners; the functions are linear); the rectangle is
                    // inside the tile and each plane has the slack for the
                    // last group (asserted above).
                    unsafe {
                        simd::depth_test_samples_i32::<$n>(
                            tri,
                            (tx0, ty0),
                            &at,
                            &off,
                            edges,
                            depth,
                            ids,
                            id,
                        )
                    }
                };
            }
            match samples.len() {
                2 => return go!(2),
                4 => return go!(4),
                8 => return go!(8),
                16 => return go!(16),
                _ => {} // one sample (or another count): per sample below
            }
        }
    }
    // Triangles too large for i32 edge values (or a count without a fused
    // body): one scalar pass per sample.
    depth_test_samples_reference(tri, rect, samples, depth, ids, id);
}

/// Calls `f(at, depth, ids)` with each sample position of `samples` and its
/// depth and visibility planes (`PLANE` entries each), in sample order.
#[inline(always)]
pub fn for_each_plane(
    samples: &[Sample],
    depth: &mut [f32],
    ids: &mut [u32],
    mut f: impl FnMut(Sample, &mut [f32], &mut [u32]),
) {
    for (k, &at) in samples.iter().enumerate() {
        let plane = k * PLANE..(k + 1) * PLANE;
        f(at, &mut depth[plane.clone()], &mut ids[plane]);
    }
}

/// [`depth_test_samples`] as one scalar depth test per sample
/// ([`depth_test_where`] keeping every sample).
pub fn depth_test_samples_reference(
    tri: &RasterTri,
    rect: (i32, i32, i32, i32),
    samples: &[Sample],
    depth: &mut [f32],
    ids: &mut [u32],
    id: u32,
) {
    for_each_plane(samples, depth, ids, |at, depth, ids| {
        depth_test_where(tri, rect, at, depth, ids, id, |_, _| true)
    });
}

/// What the sample position `at` adds to each edge function of the pixel
/// centre: E(p + o) = E(p) + dy·o.x − dx·o.y, with step_x = dy·256 and
/// step_y = −dx·256 (exact: the offsets are whole sub-pixel units).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn sample_offsets(step_x: &[i64; 3], step_y: &[i64; 3], at: Sample) -> [i64; 3] {
    let sub = 1i64 << SUBPIXEL_BITS;
    [0, 1, 2].map(|k| (step_x[k] * at.sub.0 + step_y[k] * at.sub.1) / sub)
}

/// [`depth_test`] one pixel at a time through [`traverse_reference`].
pub fn depth_test_reference(
    tri: &RasterTri,
    rect: (i32, i32, i32, i32),
    depth: &mut [f32],
    ids: &mut [u32],
    id: u32,
) {
    depth_test_where(tri, rect, Sample::CENTRE, depth, ids, id, |_, _| true);
}

/// [`depth_test_reference`] for a cut-out surface (conventions §2, "Alpha
/// masks"): a sample that passes the depth test is written only where
/// `keep(x, y)` says the surface is there (its alpha at that sample reaches
/// the cutoff). `keep` runs after the depth test, so hidden samples cost no
/// texture lookup. Away from the centre the stored id is [`sample_id`]'s.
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
            ids[i] = sample_id(tri, x, y, at, id);
        }
    });
}

/// The part of `tri`'s bounding box inside the rectangle, and the three edge
/// functions at its first pixel centre with their steps per column and row.
pub(crate) type Edges = (i32, i32, i32, i32, [i64; 3], [i64; 3], [i64; 3]);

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
/// functions and top-left rule as the traversal: the three edge functions
/// at that one point, without the traversal's box set-up (a covered
/// sample's pixel is always in the triangle's box, which reaches every
/// sample). The same answers as [`covers_reference`].
#[inline]
pub fn covers(tri: &RasterTri, x: i32, y: i32, at: Sample) -> bool {
    if x < tri.x0 || x > tri.x1 || y < tri.y0 || y > tri.y1 {
        return false;
    }
    let sub = 1i64 << SUBPIXEL_BITS;
    let (px, py) = (
        x as i64 * sub + sub / 2 + at.sub.0,
        y as i64 * sub + sub / 2 + at.sub.1,
    );
    (0..3).all(|k| {
        let (ax, ay) = (tri.x[k] as i64, tri.y[k] as i64);
        let (bx, by) = (tri.x[(k + 1) % 3] as i64, tri.y[(k + 1) % 3] as i64);
        let (dx, dy) = (bx - ax, by - ay);
        let top_left = dy > 0 || (dy == 0 && dx < 0);
        dy * (px - ax) - dx * (py - ay) - if top_left { 0 } else { 1 } >= 0
    })
}

/// [`covers`] through the traversal's own set-up: the pixel's one-pixel
/// rectangle, its sample's box and edge functions.
#[cfg(test)]
pub fn covers_reference(tri: &RasterTri, x: i32, y: i32, at: Sample) -> bool {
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
#[cfg(target_arch = "x86_64")]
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

    /// The depth test "less" of four pixels at `depth` and `ids`: where
    /// `cov` is set and z is nearer, the depth becomes z and the id `idv`.
    ///
    /// # Safety
    /// Four f32 at `depth` and four u32 at `ids` are readable and writable.
    #[inline(always)]
    unsafe fn store_nearer(depth: *mut f32, ids: *mut u32, cov: __m128i, z: __m128, idv: __m128i) {
        // SAFETY: the caller's four-entry ranges; SSE2 on plain vectors.
        unsafe {
            let ip = ids as *mut __m128i;
            let d = _mm_loadu_ps(depth);
            let m = _mm_and_ps(_mm_castsi128_ps(cov), _mm_cmplt_ps(z, d));
            _mm_storeu_ps(depth, _mm_or_ps(_mm_and_ps(m, z), _mm_andnot_ps(m, d)));
            let mi = _mm_castps_si128(m);
            let old = _mm_loadu_si128(ip);
            _mm_storeu_si128(
                ip,
                _mm_or_si128(_mm_and_si128(mi, idv), _mm_andnot_si128(mi, old)),
            );
        }
    }

    /// The four-wide body of [`super::depth_test`].
    ///
    /// # Safety
    /// Every edge value over the rectangle (width rounded up to a multiple of
    /// 4) fits in i32; the rectangle lies in the tile at (tx0, ty0); the
    /// buffers hold `TILE × TILE + TILE_SLACK` entries.
    #[inline(always)]
    pub(super) unsafe fn depth_test_i32(
        tri: &crate::raster::RasterTri,
        (tx0, ty0): (i32, i32),
        (x0, y0, x1, y1, row, step_x, step_y): crate::raster::Edges,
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
                let zdy = _mm_set1_ps(tri.z.dy * (y - tri.y0) as f32);
                let base = ((y - ty0) as u32 * crate::raster::TILE) as usize;
                let mut x = x0;
                while x < x1 {
                    let all = _mm_or_si128(_mm_or_si128(e[0], e[1]), e[2]);
                    let xs = _mm_add_epi32(_mm_set1_epi32(x), lanes);
                    // Covered (all edges ≥ 0) and inside the rectangle.
                    let cov =
                        _mm_and_si128(_mm_cmpgt_epi32(all, minus_one), _mm_cmplt_epi32(xs, xend));
                    if _mm_movemask_epi8(cov) != 0 {
                        let fx = _mm_cvtepi32_ps(_mm_sub_epi32(xs, _mm_set1_epi32(tri.x0)));
                        let z = _mm_add_ps(_mm_add_ps(zc, _mm_mul_ps(zdx, fx)), zdy);
                        let i = base + (x - tx0) as usize;
                        store_nearer(
                            depth.as_mut_ptr().add(i),
                            ids.as_mut_ptr().add(i),
                            cov,
                            z,
                            idv,
                        );
                    }
                    e = add3(e, &sx4);
                    x += 4;
                }
                r = add3(r, &sy);
            }
        }
    }

    /// The four-wide body of [`super::depth_test_samples`] for `N`
    /// samples: `at[k]` sample k's offset in pixels, `off[k]` what it adds
    /// to the centre's three edge functions; `edges` the centre's box and
    /// edge functions.
    ///
    /// # Safety
    /// Every sample's edge values over the box (width rounded up to a
    /// multiple of 4) fit in i32; the box lies in the tile at (tx0, ty0); the
    /// buffers hold `N` planes of [`crate::raster::PLANE`] entries.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    pub(super) unsafe fn depth_test_samples_i32<const N: usize>(
        tri: &crate::raster::RasterTri,
        (tx0, ty0): (i32, i32),
        at: &[(f32, f32); 16],
        off: &[[i32; 3]; 16],
        (x0, y0, x1, y1, row, step_x, step_y): crate::raster::Edges,
        depth: &mut [f32],
        ids: &mut [u32],
        id: u32,
    ) {
        // SAFETY: SSE2 on plain vectors; every load/store index is below
        // k·PLANE + TILE·TILE + 4 because x − tx0 < TILE and y − ty0 < TILE.
        unsafe {
            let (mut r, sx4, sy) = lanes4(row, step_x, step_y);
            let lanes = _mm_set_epi32(3, 2, 1, 0);
            let minus_one = _mm_set1_epi32(-1);
            let idv = _mm_set1_epi32(id as i32);
            let (zc, zdx) = (_mm_set1_ps(tri.z.c), _mm_set1_ps(tri.z.dx));
            let xend = _mm_set1_epi32(x1);
            let off_centre = _mm_set1_epi32(crate::raster::OFF_CENTRE as i32);
            let offs: [[__m128i; 3]; N] =
                std::array::from_fn(|k| off[k].map(|v| _mm_set1_epi32(v)));
            let oxs: [__m128; N] = std::array::from_fn(|k| _mm_set1_ps(at[k].0));
            for y in y0..y1 {
                let mut e = r;
                // z = (c + dx·fx) + dy·fy, in the order of Plane::at.
                let zdy: [__m128; N] = std::array::from_fn(|k| {
                    _mm_set1_ps(tri.z.dy * ((y - tri.y0) as f32 + at[k].1))
                });
                let base = ((y - ty0) as u32 * crate::raster::TILE) as usize;
                let mut x = x0;
                while x < x1 {
                    let xs = _mm_add_epi32(_mm_set1_epi32(x), lanes);
                    let inside = _mm_cmplt_epi32(xs, xend);
                    let fx0 = _mm_cvtepi32_ps(_mm_sub_epi32(xs, _mm_set1_epi32(tri.x0)));
                    let i = base + (x - tx0) as usize;
                    // The id with OFF_CENTRE where the centre is missed.
                    let centre =
                        _mm_cmpgt_epi32(_mm_or_si128(_mm_or_si128(e[0], e[1]), e[2]), minus_one);
                    let idg = _mm_or_si128(idv, _mm_andnot_si128(centre, off_centre));
                    for k in 0..N {
                        let o = &offs[k];
                        let all = _mm_or_si128(
                            _mm_or_si128(_mm_add_epi32(e[0], o[0]), _mm_add_epi32(e[1], o[1])),
                            _mm_add_epi32(e[2], o[2]),
                        );
                        // Covered (all edges ≥ 0) and inside the rectangle.
                        let cov = _mm_and_si128(_mm_cmpgt_epi32(all, minus_one), inside);
                        if _mm_movemask_epi8(cov) == 0 {
                            continue;
                        }
                        let fx = _mm_add_ps(fx0, oxs[k]);
                        let z = _mm_add_ps(_mm_add_ps(zc, _mm_mul_ps(zdx, fx)), zdy[k]);
                        let j = k * crate::raster::PLANE + i;
                        store_nearer(
                            depth.as_mut_ptr().add(j),
                            ids.as_mut_ptr().add(j),
                            cov,
                            z,
                            idg,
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

/// [`for_run_planes`] eight pixels a step, in lanes `F` ([`Lane8`]): calls
/// `f(k, q, s)` for the pixels k … k+7. Lanes 0–3 and 4–7 get exactly the
/// operations `for_run_planes` gives the groups at k and k + 4 (the pixel
/// offset is `(fx0 + k) + l` and `(fx0 + (k + 4)) + l`, l < 4, as there), so
/// every pixel has the same bits on either walk (conventions §3).
#[inline(always)]
pub fn for_run_planes8<F: Lane8>(
    tri: &RasterTri,
    fx0: f32,
    fy: f32,
    len: usize,
    mut f: impl FnMut(usize, [F; 3], F),
) {
    let lanes = F::from_array([0.0, 1.0, 2.0, 3.0, 0.0, 1.0, 2.0, 3.0]);
    let plane = |p: &Plane, fx: F| F::splat(p.c) + F::splat(p.dx) * fx + F::splat(p.dy * fy);
    let mut k = 0;
    while k < len {
        let (a, b) = (fx0 + k as f32, fx0 + (k + 4) as f32);
        let fx = F::from_array([a, a, a, a, b, b, b, b]) + lanes;
        let q = [
            plane(&tri.q[0], fx),
            plane(&tri.q[1], fx),
            plane(&tri.q[2], fx),
        ];
        let s = F::splat(1.0) / (q[0] + q[1] + q[2]);
        f(k, q, s);
        k += 8;
    }
}

/// The perspective-correct barycentrics β_j = q_j / Σq of four arbitrary
/// points (fx[l], fy[l]) relative to the triangle's origin: lane l has
/// the bits [`for_run_planes`] gives the first pixel of a run starting at
/// (fx[l], fy[l]) — the same operations in the same order.
#[inline(always)]
pub fn point_barycentrics(tri: &RasterTri, fx: [f32; 4], fy: [f32; 4]) -> [f32x4; 3] {
    // A run's first lane: (fx0 + 0) + 0 (this keeps a −0 the run turns to +0).
    let x = (f32x4::from(fx) + f32x4::ZERO) + f32x4::ZERO;
    let y = f32x4::from(fy);
    let plane = |p: &Plane| f32x4::splat(p.c) + f32x4::splat(p.dx) * x + f32x4::splat(p.dy) * y;
    let q = [plane(&tri.q[0]), plane(&tri.q[1]), plane(&tri.q[2])];
    let s = f32x4::ONE / (q[0] + q[1] + q[2]);
    [q[0] * s, q[1] * s, q[2] * s]
}

#[cfg(test)]
mod tests;
