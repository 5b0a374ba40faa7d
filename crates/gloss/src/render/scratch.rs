//! A worker's buffers for one tile at a time (depth, visibility, colour,
//! texture and environment colours, the shading batch and the lane queues),
//! and the four-pixel walks along a run that the pixel runs share.

use glam::Vec3;
use wide::f32x4;

use crate::raster::{self, for_run_planes, RasterTri, Sample, SampleSums, NO_TRIANGLE, TILE};
use crate::shade::batch::Batch;
use crate::simd::isa::{Isa, Supported};
use crate::simd::lane8::Lane8;

use super::queue::*;

/// Entries of one sample's depth or visibility plane of a tile.
pub(super) use raster::PLANE;
const _: () = assert!(PLANE == TILE_PIXELS + raster::TILE_SLACK);

/// A pixel's id when its samples show more than one triangle (or a triangle
/// and the background) and none of its fragments is shaded in place: its
/// fragments are in [`TileScratch::frags`]. No stored id reaches it: ids
/// stay below 2³¹ (`limits::MAX_TRIANGLES`), and with the
/// [`raster::OFF_CENTRE`] flag below `MIXED`.
pub(super) const MIXED: u32 = NO_TRIANGLE - 1;
const _: () = {
    use crate::limits::{CHUNK_LOCAL_BITS, CHUNK_TRIS, MAX_TRIANGLES};
    // The last chunk's index and the most pieces a chunk can make.
    let largest = (MAX_TRIANGLES / CHUNK_TRIS) << CHUNK_LOCAL_BITS | (CHUNK_TRIS * 7);
    assert!(largest < 1 << 31 && (largest as u64 | raster::OFF_CENTRE as u64) < MIXED as u64);
};

/// What one triangle (or the background, [`NO_TRIANGLE`]) shows of a mixed
/// pixel: shaded once, weighted by its sample count.
#[derive(Clone, Copy, Debug)]
pub(super) struct Fragment {
    /// The pixel's index in the tile's buffers, and its frame position.
    pub(super) pixel: u32,
    pub(super) x: u32,
    pub(super) y: u32,
    pub(super) id: u32,
    /// Covered samples, and the sum of their offsets (1/256 pixel).
    pub(super) count: u32,
    pub(super) sum: (i32, i32),
    /// Its triangle covers the pixel centre (so it is shaded there).
    pub(super) centre: bool,
    /// Shaded in the pixel's own place by the tile's runs (its triangle
    /// covers the pixel centre, or it is the background where no
    /// fragment's triangle does), not in a slot of its own.
    pub(super) in_place: bool,
}

/// A worker's buffers for one tile at a time, reused from tile to tile.
pub(super) struct TileScratch {
    /// One plane of [`PLANE`] entries per sample; plane 0 is the pixels'.
    pub(super) depth: Vec<f32>,
    pub(super) ids: Vec<u32>,
    /// The tile's pixels, then one slot per fragment of a mixed pixel.
    pub(super) color: Vec<[f32; 4]>,
    /// Per pixel of a textured run: the diffuse and specular texture colours.
    pub(super) tex_kd: Vec<Vec3>,
    pub(super) tex_ks: Vec<Vec3>,
    /// Per pixel of a reflective run: the environment colour.
    pub(super) env: Vec<Vec3>,
    pub(super) batch: Batch,
    /// Texture lookups of Phong pixels waiting for a full group of four:
    /// the diffuse map's, then the specular map's.
    pub(super) queues: [TexQueue; 2],
    /// Environment lookups of Phong pixels waiting for a full group of four.
    pub(super) env_queue: EnvQueue,
    /// The fragments of the tile's mixed pixels, pixel after pixel.
    pub(super) frags: Vec<Fragment>,
    /// Fragments shaded four at a time, as (visibility id, fragment index).
    pub(super) points: Vec<(u32, u32)>,
    /// With blended layers: every sample's opaque depth (all planes, before
    /// the pixels' view is gathered into plane 0) and the opaque colours.
    pub(super) opaque_depth: Vec<f32>,
    pub(super) under: Vec<[f32; 4]>,
    /// The frame's sample offsets summed by subset, for the fragments.
    pub(super) sums: SampleSums,
    /// Where the depth and visibility planes may differ from cleared (depth
    /// 1, no triangle): what the tiles since the last clear drew.
    pub(super) dirty: TileBox,
}

/// A rectangle of a tile's pixels, [x0, x1) × [y0, y1) from the tile's
/// corner; empty when x0 ≥ x1 or y0 ≥ y1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct TileBox {
    pub(super) x0: u32,
    pub(super) y0: u32,
    pub(super) x1: u32,
    pub(super) y1: u32,
}

impl TileBox {
    pub(super) const EMPTY: TileBox = TileBox {
        x0: TILE,
        y0: TILE,
        x1: 0,
        y1: 0,
    };

    pub(super) fn is_empty(&self) -> bool {
        self.x0 >= self.x1 || self.y0 >= self.y1
    }

    /// The smallest box holding both.
    #[inline(always)]
    pub(super) fn union(self, o: TileBox) -> TileBox {
        TileBox {
            x0: self.x0.min(o.x0),
            y0: self.y0.min(o.y0),
            x1: self.x1.max(o.x1),
            y1: self.y1.max(o.y1),
        }
    }
}

impl TileScratch {
    /// Buffers for tiles sampled at the positions `samples`.
    pub(super) fn new(positions: &[Sample]) -> TileScratch {
        let samples = positions.len();
        // Pure pixels and fragments together: at most one entry per sample.
        let entries = TILE_PIXELS * samples.max(1);
        TileScratch {
            depth: vec![1.0; PLANE * samples.max(1)],
            ids: vec![NO_TRIANGLE; PLANE * samples.max(1)],
            color: vec![[0.0; 4]; TILE_PIXELS],
            tex_kd: vec![Vec3::ONE; TILE_PIXELS],
            tex_ks: vec![Vec3::ONE; TILE_PIXELS],
            env: vec![Vec3::ZERO; TILE_PIXELS],
            batch: Batch::with_capacity(entries + 4),
            queues: [TexQueue::new(entries), TexQueue::new(entries)],
            env_queue: EnvQueue::new(entries),
            frags: Vec::new(),
            points: Vec::new(),
            opaque_depth: Vec::new(),
            under: Vec::new(),
            sums: SampleSums::new(positions),
            dirty: TileBox::EMPTY,
        }
    }

    /// Clears the depth (to 1) and visibility planes where a tile drew
    /// since the last clear: the rows of the dirty box, plane by plane
    /// (whole rows at once when it spans the tile's width).
    pub(super) fn clear_planes(&mut self) {
        let b = std::mem::replace(&mut self.dirty, TileBox::EMPTY);
        if b.is_empty() {
            return;
        }
        let row = |y: u32| (y * TILE) as usize;
        for k in 0..self.ids.len() / PLANE {
            let plane = k * PLANE;
            if b.x0 == 0 && b.x1 == TILE {
                let r = plane + row(b.y0)..plane + row(b.y1);
                self.depth[r.clone()].fill(1.0);
                self.ids[r].fill(NO_TRIANGLE);
                continue;
            }
            for y in b.y0..b.y1 {
                let r = plane + row(y) + b.x0 as usize..plane + row(y) + b.x1 as usize;
                self.depth[r.clone()].fill(1.0);
                self.ids[r].fill(NO_TRIANGLE);
            }
        }
    }

    /// Grows the per-pixel buffers to `len` entries (the tile's pixels and
    /// its fragments' slots).
    pub(super) fn make_room(&mut self, len: usize) {
        if self.color.len() < len {
            self.color.resize(len, [0.0; 4]);
            self.tex_kd.resize(len, Vec3::ONE);
            self.tex_ks.resize(len, Vec3::ONE);
            self.env.resize(len, Vec3::ZERO);
        }
    }
}

/// The per-pixel texture and environment colours of a tile.
pub(super) struct Maps<'a> {
    pub(super) kd: &'a [Vec3],
    pub(super) ks: &'a [Vec3],
    pub(super) env: &'a [Vec3],
}

impl TileScratch {
    pub(super) fn maps(&self) -> Maps<'_> {
        Maps {
            kd: &self.tex_kd,
            ks: &self.tex_ks,
            env: &self.env,
        }
    }
}

/// Calls `f(k, β)` for the pixels k, k+1, k+2, k+3 of a run of `len` pixels
/// of `tri` that starts at (fx0, fy) relative to the triangle's origin, with
/// the four pixels' barycentrics (lanes past the run are computed and ignored).
/// Lane arithmetic is plain IEEE f32 in the order of [`barycentrics`], so each
/// pixel gets the same bits as the scalar formula would give it.
#[inline(always)]
pub(super) fn for_run(
    tri: &RasterTri,
    fx0: f32,
    fy: f32,
    len: usize,
    mut f: impl FnMut(usize, [f32x4; 3]),
) {
    for_run_planes(tri, fx0, fy, len, |k, q, s| {
        f(k, [q[0] * s, q[1] * s, q[2] * s])
    });
}

/// [`for_run`] eight pixels a step, in lanes `F`: lanes 0–3 and 4–7 have
/// the bits `for_run` gives the groups at k and k + 4
/// ([`crate::raster::for_run_planes8`]).
#[inline(always)]
pub(super) fn for_run8<F: Lane8>(
    tri: &RasterTri,
    fx0: f32,
    fy: f32,
    len: usize,
    mut f: impl FnMut(usize, [F; 3]),
) {
    crate::raster::for_run_planes8::<F>(tri, fx0, fy, len, |k, q, s| {
        f(k, [q[0] * s, q[1] * s, q[2] * s])
    });
}

/// [`interpolate4`] for eight pixels: the same operations per lane.
#[inline(always)]
pub(super) fn interpolate8<F: Lane8>(a: &[Vec3; 3], b: &[F; 3]) -> [F; 3] {
    let c =
        |k: usize| F::splat(a[0][k]) * b[0] + F::splat(a[1][k]) * b[1] + F::splat(a[2][k]) * b[2];
    [c(0), c(1), c(2)]
}

/// Σ_j β_j · a_j for four pixels, per component.
#[inline(always)]
pub(super) fn interpolate4(a: &[Vec3; 3], b: &[f32x4; 3]) -> [[f32; 4]; 3] {
    let c = |k: usize| {
        (f32x4::splat(a[0][k]) * b[0] + f32x4::splat(a[1][k]) * b[1] + f32x4::splat(a[2][k]) * b[2])
            .to_array()
    };
    [c(0), c(1), c(2)]
}

/// Fills `out` with the colour `v`, on the instruction set `isa` (one the
/// CPU has, as its type says): one 16-byte store a pixel on
/// x86-64, two pixels a store with AVX2. The same as `out.fill(v)`.
#[inline(always)]
pub(super) fn fill_pixels_on(isa: Supported, out: &mut [[f32; 4]], v: [f32; 4]) {
    #[cfg(target_arch = "x86_64")]
    {
        if isa == Isa::Avx2 {
            /// [`fill_pixels_on`] with 32-byte stores.
            ///
            /// # Safety
            /// The CPU has AVX2.
            #[target_feature(enable = "avx2")]
            unsafe fn avx2(out: &mut [[f32; 4]], v: [f32; 4]) {
                use std::arch::x86_64::*;
                let n = out.len();
                let p = out.as_mut_ptr() as *mut f32;
                // SAFETY: AVX2 (the caller's promise); every store writes
                // pixels below n.
                unsafe {
                    let one = _mm_loadu_ps(v.as_ptr());
                    let two = _mm256_set_m128(one, one);
                    let mut i = 0;
                    while i + 2 <= n {
                        _mm256_storeu_ps(p.add(4 * i), two);
                        i += 2;
                    }
                    if i < n {
                        _mm_storeu_ps(p.add(4 * i), one);
                    }
                }
            }
            // SAFETY: `isa` is AVX2 and a `Supported` one: the CPU has it.
            return unsafe { avx2(out, v) };
        }
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of x86-64; each store writes one pixel of `out`.
        unsafe {
            let one = _mm_loadu_ps(v.as_ptr());
            for px in out.iter_mut() {
                _mm_storeu_ps(px.as_mut_ptr(), one);
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = isa;
        out.fill(v);
    }
}
