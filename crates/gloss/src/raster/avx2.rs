//! The depth test eight pixels at a time (AVX2), for triangles whose edge
//! values fit in i32 over the rectangle: the same integer edge values and
//! sign test as the scalar reference (conventions §2), the same f32 depth
//! plane arithmetic in the same order (`(c + dx·fx) + dy·fy`, no fused
//! multiply-add), so the buffers get the bits of
//! [`super::depth_test_reference`].
//!
//! Groups of eight start at multiples of eight columns from the tile's left
//! edge, so a group never leaves its tile row (the tile is a multiple of
//! eight wide) and the buffers need no slack past the four-wide path's.

use std::arch::x86_64::*;

use super::{Edges, RasterTri, TILE};

const _: () = assert!(TILE % 8 == 0);

/// Where the eight-wide walk of [`depth_test_i32`] starts: the first
/// column `xa` (x0 rounded down to a group of eight from tx0) and the edge
/// functions there, for the caller's i32 check.
#[inline(always)]
pub(super) fn aligned_start(
    tx0: i32,
    x0: i32,
    row: &[i64; 3],
    step_x: &[i64; 3],
) -> (i32, [i64; 3]) {
    let xa = tx0 + ((x0 - tx0) & !7);
    let back = (x0 - xa) as i64;
    (xa, [0, 1, 2].map(|k| row[k] - step_x[k] * back))
}

/// The eight-wide body of [`super::depth_test`]: `edges` as
/// [`super::edges`] gives them, `(xa, row_a)` from [`aligned_start`].
///
/// # Safety
/// The CPU has AVX2. Every edge value `row_a + i·step_x + j·step_y` for
/// the columns xa ≤ x < xa + ⌈(x1 − xa) / 8⌉·8 and the rows of the box fits
/// in i32; the box lies in the tile at (tx0, ty0) of a tile at most
/// [`TILE`] square; the buffers hold `TILE × TILE` entries.
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
pub(super) unsafe fn depth_test_i32(
    tri: &RasterTri,
    (tx0, ty0): (i32, i32),
    (x0, y0, x1, y1, _, step_x, step_y): Edges,
    (xa, row_a): (i32, [i64; 3]),
    depth: &mut [f32],
    ids: &mut [u32],
    id: u32,
) {
    // The first group's lanes, exact in i64 and fitting i32 by the
    // caller's promise; the steps wrap as the lanes' additions do, which
    // keeps every value reached inside the box exact.
    let lanes8 = |k: usize| {
        let v: [i32; 8] = std::array::from_fn(|l| (row_a[k] + l as i64 * step_x[k]) as i32);
        v
    };
    let first = [lanes8(0), lanes8(1), lanes8(2)];
    // SAFETY: AVX2 (the caller's promise) on plain vectors; every load and
    // store reads or writes indices base + (x − tx0) .. + 8 with
    // x − tx0 a multiple of 8 below TILE, so inside the row of the tile.
    unsafe {
        let load = |v: &[i32; 8]| _mm256_loadu_si256(v.as_ptr() as *const __m256i);
        let mut r = [load(&first[0]), load(&first[1]), load(&first[2])];
        let sx8 = [0, 1, 2].map(|k| _mm256_set1_epi32((step_x[k] * 8) as i32));
        let sy = [0, 1, 2].map(|k| _mm256_set1_epi32(step_y[k] as i32));
        let lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let (eight, eight_f) = (_mm256_set1_epi32(8), _mm256_set1_ps(8.0));
        let idv = _mm256_castsi256_ps(_mm256_set1_epi32(id as i32));
        let (zc, zdx) = (_mm256_set1_ps(tri.z.c), _mm256_set1_ps(tri.z.dx));
        // Inside the box, x0 ≤ x < x1, as the unsigned x − x0 < x1 − x0:
        // both sides offset by 2³¹ for the signed compare.
        let bias = |v: i32| v ^ i32::MIN;
        let limit = _mm256_set1_epi32(bias(x1 - x0));
        let rel0 = _mm256_add_epi32(_mm256_set1_epi32(bias(xa - x0)), lanes);
        // The columns from the triangle's origin, exact in f32 (below 2¹⁷:
        // vertices are clamped to ±65536 pixels, frames to 16384),
        // so adding 8 gives the bits of converting the next group's.
        let fx0 = _mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_set1_epi32(xa - tri.x0), lanes));
        let d = depth.as_mut_ptr();
        let p = ids.as_mut_ptr() as *mut f32;
        for y in y0..y1 {
            let mut e = r;
            // z = (c + dx·fx) + dy·fy, in the order of Plane::at.
            let zdy = _mm256_set1_ps(tri.z.dy * (y - tri.y0) as f32);
            let mut i = ((y - ty0) as u32 * TILE) as usize + (xa - tx0) as usize;
            let (mut rel, mut fx) = (rel0, fx0);
            let mut x = xa;
            while x < x1 {
                let all = _mm256_or_si256(_mm256_or_si256(e[0], e[1]), e[2]);
                // The sign bit set where covered (all edges ≥ 0) and inside.
                let cov =
                    _mm256_castsi256_ps(_mm256_andnot_si256(all, _mm256_cmpgt_epi32(limit, rel)));
                if _mm256_testz_ps(cov, cov) == 0 {
                    let z = _mm256_add_ps(_mm256_add_ps(zc, _mm256_mul_ps(zdx, fx)), zdy);
                    let old = _mm256_loadu_ps(d.add(i));
                    // Nearer ("less", false on NaN as SSE2's cmplt).
                    let m = _mm256_and_ps(cov, _mm256_cmp_ps::<_CMP_LT_OQ>(z, old));
                    let mut nd = _mm256_blendv_ps(old, z, m);
                    let mut ni = _mm256_blendv_ps(_mm256_loadu_ps(p.add(i)), idv, m);
                    // Opaque to the optimiser, so that the load, blend and
                    // store stay three instructions and do not become a
                    // masked store (vmaskmovps, slow on AMD's cores). An
                    // empty asm, left out under Miri, which runs no asm.
                    #[cfg(not(miri))]
                    std::arch::asm!(
                        "/* {0} {1} */",
                        inout(ymm_reg) nd,
                        inout(ymm_reg) ni,
                        options(pure, nomem, nostack, preserves_flags)
                    );
                    _mm256_storeu_ps(d.add(i), nd);
                    _mm256_storeu_ps(p.add(i), ni);
                }
                e = [
                    _mm256_add_epi32(e[0], sx8[0]),
                    _mm256_add_epi32(e[1], sx8[1]),
                    _mm256_add_epi32(e[2], sx8[2]),
                ];
                rel = _mm256_add_epi32(rel, eight);
                fx = _mm256_add_ps(fx, eight_f);
                i += 8;
                x += 8;
            }
            r = [
                _mm256_add_epi32(r[0], sy[0]),
                _mm256_add_epi32(r[1], sy[1]),
                _mm256_add_epi32(r[2], sy[2]),
            ];
        }
    }
}
