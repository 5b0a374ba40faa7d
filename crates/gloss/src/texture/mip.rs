//! The mip chain (conventions §8): level k+1 from level k by an exact area-weighted
//! box filter, in linear light, for any size.
//!
//! **Input**: a base [`Level`] of at least 1×1 linear texels.
//! **Output**: levels 0, 1, …, n−1 with level k of size
//! max(1, ⌊W/2^k⌋) × max(1, ⌊H/2^k⌋) and the last one 1×1;
//! n = ⌊log2 max(W, H)⌋ + 1 (a 256×256 texture has 9 levels, 3×7 has 3:
//! 3×7, 1×3, 1×1).
//!
//! **The filter rule** (per axis, separable). A source side of S texels goes
//! to a destination side D = max(1, ⌊S/2⌋). Destination texel x covers the
//! source interval [x·S/D, (x+1)·S/D]; its weights are the overlaps of that
//! interval with each source texel, divided by its length S/D:
//! - S even (or S = 1 → D = 1): 2 taps (1 tap) of ½ (1) — the usual 2×2 box;
//! - S = 2D + 1 odd: 3 taps 2x, 2x+1, 2x+2 with weights
//!   (D − x)/S, D/S, (x + 1)/S (the poly-phase box of NVIDIA's NPOT
//!   mipmapping note, also what Mesa's NPOT path approximates). Every source
//!   texel then contributes D/S in total, i.e. equally: no texel is dropped or
//!   counted twice, so averages (and energy) are preserved exactly
//!   (3 → 1: ⅓, ⅓, ⅓).
//!
//! **Why**: the plain 2×2 box on an odd side drops the last row or column;
//! pbrt resamples to a power of two first, which blurs level 0. Filtering in
//! linear light (not on sRGB bytes) keeps a black/white checker's average at
//! 0.5 linear (sRGB 188), as conventions §3 requires.

use super::Level;

/// Up to three (source index, weight) taps along one axis for destination
/// texel `x`, from a source side `s` to destination side `d` (see the rule).
#[inline]
fn taps(s: u32, d: u32, x: u32) -> ([(u32, f32); 3], usize) {
    if s == 1 {
        // Side already 1: copy.
        ([(0, 1.0), (0, 0.0), (0, 0.0)], 1)
    } else if s % 2 == 0 {
        // Even: the interval [2x, 2x+2] covers two texels half each.
        ([(2 * x, 0.5), (2 * x + 1, 0.5), (0, 0.0)], 2)
    } else {
        // Odd s = 2d + 1: interval [x·s/d, (x+1)·s/d] overlaps texel 2x by
        // 1 − x/d, texel 2x+1 fully, texel 2x+2 by (x+1)/d; divide by s/d.
        let sf = s as f64;
        let (xf, df) = (x as f64, d as f64);
        (
            [
                (2 * x, ((df - xf) / sf) as f32),
                (2 * x + 1, (df / sf) as f32),
                (2 * x + 2, ((xf + 1.0) / sf) as f32),
            ],
            3,
        )
    }
}

/// The next level of `src` (which is not 1×1).
pub fn downsample(src: &Level) -> Level {
    let (sw, sh) = (src.width, src.height);
    let (dw, dh) = ((sw / 2).max(1), (sh / 2).max(1));
    let mut texels = Vec::with_capacity(dw as usize * dh as usize);
    for y in 0..dh {
        let (ty, ny) = taps(sh, dh, y);
        for x in 0..dw {
            let (tx, nx) = taps(sw, dw, x);
            // Separable: weight(i, j) = wx(i) · wy(j); accumulate in f64 so the
            // sum of up to 9 products is rounded once.
            let mut acc = [0f64; 4];
            for &(j, wy) in &ty[..ny] {
                for &(i, wx) in &tx[..nx] {
                    let w = wx as f64 * wy as f64;
                    let t = src.texel(i, j);
                    for c in 0..4 {
                        acc[c] += w * t[c] as f64;
                    }
                }
            }
            texels.push(acc.map(|v| v as f32));
        }
    }
    Level::new(dw, dh, texels)
}

/// The full chain from `base` down to 1×1.
pub fn build_chain(base: Level) -> Vec<Level> {
    let mut levels = vec![base];
    loop {
        let last = &levels[levels.len() - 1];
        if last.width == 1 && last.height == 1 {
            return levels;
        }
        let next = downsample(last);
        levels.push(next);
    }
}

/// Number of levels of a W×H chain: ⌊log2 max(W, H)⌋ + 1.
pub fn level_count(width: u32, height: u32) -> usize {
    let m = width.max(height).max(1);
    (32 - m.leading_zeros()) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn odd_taps_weigh_every_source_texel_equally() {
        for s in [3u32, 5, 7, 31, 99, 127] {
            let d = s / 2;
            let mut total = vec![0f64; s as usize];
            for x in 0..d {
                let (t, n) = taps(s, d, x);
                let sum: f64 = t[..n].iter().map(|p| p.1 as f64).sum();
                assert!((sum - 1.0).abs() < 1e-6, "s={s} x={x} sum={sum}");
                for &(i, w) in &t[..n] {
                    total[i as usize] += w as f64;
                }
            }
            // Each source texel contributes D/S in all.
            for v in total {
                assert!((v - d as f64 / s as f64).abs() < 1e-6, "s={s}: {v}");
            }
        }
    }

    #[test]
    fn level_counts() {
        assert_eq!(level_count(256, 256), 9);
        assert_eq!(level_count(3, 7), 3);
        assert_eq!(level_count(1, 1), 1);
        assert_eq!(level_count(127, 99), 7);
    }
}
