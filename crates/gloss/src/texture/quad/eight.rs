//! Eight lookups at once, structure of arrays: the queued uv lookups of a
//! tile's Phong pixels ([`Texture::sample8_rgb`]), on AVX2.
//!
//! **Input**: eight texture coordinates (u, v) with their levels of detail
//! λ. **Output**: the red, green and blue planes of the eight lookups, lane
//! k of plane c exactly (bit for bit) `self.sample(sampler, (u[k], v[k]),
//! lambda[k])[c]` — or `None`, and the caller takes [`Texture::sample4`]
//! for the group.
//!
//! **How**: the case the tile queues fill almost always — every lane's
//! first level the same (neighbouring pixels mostly share ⌊λ⌋), every level
//! touched 8-bit (`Level::bytes`), magnification `Linear` with a trilinear
//! minification — one lane per pixel: the coordinates, floors, fractions
//! and wrapped indices of all eight in one register each, the texels
//! gathered four bytes a lane from the mirror, each channel decoded to the
//! level's float as [`super::avx2::decode8x2`] does (h = b·65793, then
//! h·2^-24 + h·2^-48, conventions §3 "8-bit texels") and blended across the
//! eight lanes; alpha is not computed. Each step is the scalar sampler's
//! IEEE operation in its order (no FMA), as in the four-pixel kernels of
//! `super`, so the bits are the same; everything else returns `None`.

use super::super::sampler::Sampler;
use super::super::Texture;
use crate::simd::isa::{Isa, Supported};

impl Texture {
    /// The red, green and blue of eight lookups: lane k of plane c is
    /// `self.sample(sampler, (u[k], v[k]), lambda[k])[c]`, bit for bit; `None`
    /// where the eight-lane kernel does not serve the group (see the module
    /// docs), and always off AVX2.
    #[inline(always)]
    pub(crate) fn sample8_rgb(
        &self,
        sampler: &Sampler,
        u: &[f32; 8],
        v: &[f32; 8],
        lambda: &[f32; 8],
    ) -> Option<[[f32; 8]; 3]> {
        self.sample8_rgb_on(Supported::active(), sampler, false, [u, v, lambda])
    }

    /// [`Texture::sample8_rgb`] where every lane's bilinear footprints lie
    /// wholly inside their levels, so that no wrap mode is involved (a cube
    /// face, as [`Texture::sample4_inside`]); `None` otherwise too.
    #[inline(always)]
    pub(crate) fn sample8_rgb_inside(
        &self,
        sampler: &Sampler,
        u: &[f32; 8],
        v: &[f32; 8],
        lambda: &[f32; 8],
    ) -> Option<[[f32; 8]; 3]> {
        self.sample8_rgb_on(Supported::active(), sampler, true, [u, v, lambda])
    }

    /// The red channel of three lookups per lane sharing its λ, eight
    /// lanes (the height taps of a bump map): lane k of the three results
    /// is `self.sample(sampler, uv_k + d, lambda[k])[0]` for d = (0, 0),
    /// (du, 0), (0, dv), bit for bit, as [`Texture::sample4_taps3_red`];
    /// `None` where the eight-lane kernel does not serve the group (the
    /// module docs' case), and always off AVX2.
    #[inline(always)]
    pub(crate) fn sample8_taps3_red(
        &self,
        sampler: &Sampler,
        lanes: [&[f32; 8]; 3],
        d: (f32, f32),
    ) -> Option<[[f32; 8]; 3]> {
        self.sample8_taps3_red_on(Supported::active(), sampler, lanes, d)
    }

    /// [`Texture::sample8_taps3_red`] of the lanes `[u, v, λ]` on `isa` (one the
    /// CPU has, as its type says).
    #[inline(always)]
    pub(crate) fn sample8_taps3_red_on(
        &self,
        isa: Supported,
        sampler: &Sampler,
        lanes: [&[f32; 8]; 3],
        d: (f32, f32),
    ) -> Option<[[f32; 8]; 3]> {
        #[cfg(target_arch = "x86_64")]
        if isa == Isa::Avx2 && self.trilinear_kernel(sampler) {
            // SAFETY: as in `sample8_rgb_on`.
            return unsafe { avx2::taps3_red8_group(self, sampler, lanes, d) };
        }
        let _ = (isa, sampler, lanes, d);
        None
    }

    /// [`Texture::sample8_rgb`] (with `inside_only`,
    /// [`Texture::sample8_rgb_inside`]) of the lanes `[u, v, λ]` on `isa`
    /// (a `Supported` one: the CPU has it).
    #[inline(always)]
    pub(crate) fn sample8_rgb_on(
        &self,
        isa: Supported,
        sampler: &Sampler,
        inside_only: bool,
        lanes: [&[f32; 8]; 3],
    ) -> Option<[[f32; 8]; 3]> {
        #[cfg(target_arch = "x86_64")]
        if isa == Isa::Avx2 && self.trilinear_kernel(sampler) {
            // SAFETY: the CPU has AVX2 (`isa` is a `Supported` one); level
            // 0 (so every level) holds
            // at most MAX_TEXELS texels (`trilinear_kernel`).
            return unsafe {
                if inside_only {
                    avx2::trilinear8_rgb::<true>(self, sampler, lanes)
                } else {
                    avx2::trilinear8_rgb::<false>(self, sampler, lanes)
                }
            };
        }
        let _ = (isa, sampler, inside_only, lanes);
        None
    }
}

/// The eight-lane AVX2 kernels.
///
/// # Safety
///
/// Every `unsafe fn` here asks one thing of its caller: the CPU has AVX2
/// (they are reached only from `Texture::sample8_*_on` on an
/// [`Isa::Avx2`](crate::simd::isa::Isa) that was checked). The gathers
/// read the 8-bit mirror of a [`Level`] at indices j · width + i with
/// 0 ≤ i < width and 0 ≤ j < height (wrapped first), inside the mirror by
/// `Level`'s invariant.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::super::super::sampler::{Sampler, Wrap};
    use super::super::super::{Level, Texture};
    use super::super::avx2::{decode_bytes, floor, in_range, pairs};
    use std::arch::x86_64::*;

    /// Channel `C` (0 red, 1 green, 2 blue) of eight 8-bit texels, one a
    /// lane, as floats: the decode of `decode8x2` (`decode_bytes`) of byte
    /// C of each lane.
    #[inline(always)]
    unsafe fn channel<const C: i8>(t: __m256i) -> __m256 {
        // SAFETY: AVX2 operations (the callers are AVX2 code).
        unsafe { decode_bytes(t, [C, C + 4, C + 8, C + 12]) }
    }

    /// The eight lanes of `c`.
    #[inline(always)]
    unsafe fn store(c: __m256) -> [f32; 8] {
        let mut a = [0f32; 8];
        // SAFETY: writes the eight floats of `a`.
        unsafe { _mm256_storeu_ps(a.as_mut_ptr(), c) };
        a
    }

    /// a + t·(b − a) in eight lanes: `sampler::lerp`'s operations.
    #[inline(always)]
    unsafe fn lerp(a: __m256, b: __m256, t: __m256) -> __m256 {
        // SAFETY: AVX arithmetic (the callers are AVX2 code).
        unsafe { _mm256_add_ps(a, _mm256_mul_ps(t, _mm256_sub_ps(b, a))) }
    }

    /// One axis of eight bilinear footprints: the wrapped pairs (i0,
    /// i0 + 1) and the blend weight α.
    struct Axis {
        i0: __m256i,
        i1: __m256i,
        a: __m256,
    }

    /// The [`Axis`] of texel coordinates `x` on sides `size` (a power of
    /// two each when `pow2`) under `wrap`: `sampler::bilinear_taps`' floor,
    /// fraction clamped to [0, 1] and `pair`; `None` where a lane is out of
    /// the fast path's range (or not finite), and without `wrap` where a
    /// footprint leaves the level.
    #[inline(always)]
    unsafe fn axis(x: __m256, size: __m256i, wrap: Option<Wrap>, pow2: bool) -> Option<Axis> {
        // SAFETY: AVX2 operations (the callers are AVX2 code).
        unsafe {
            if !in_range(x) {
                return None;
            }
            let f = floor(x);
            let (zero, one) = (_mm256_setzero_ps(), _mm256_set1_ps(1.0));
            let a = _mm256_min_ps(_mm256_max_ps(_mm256_sub_ps(x, f), zero), one);
            let (i0, i1) = pairs(wrap, pow2, _mm256_cvttps_epi32(f), size)?;
            Some(Axis { i0, i1, a })
        }
    }

    /// u·w − ½ and (1 − v)·h − ½: the texel coordinates of `bilinear_taps`.
    #[inline(always)]
    unsafe fn texel_x(u: __m256, w: __m256) -> __m256 {
        // SAFETY: AVX arithmetic (the callers are AVX2 code).
        unsafe { _mm256_sub_ps(_mm256_mul_ps(u, w), _mm256_set1_ps(0.5)) }
    }

    /// See [`texel_x`].
    #[inline(always)]
    unsafe fn texel_y(v: __m256, h: __m256) -> __m256 {
        // SAFETY: AVX arithmetic (the callers are AVX2 code).
        unsafe { texel_x(_mm256_sub_ps(_mm256_set1_ps(1.0), v), h) }
    }

    /// An 8-bit level's sides as lanes, and its mirror's texels as i32s
    /// for the gathers.
    struct Level8 {
        w: __m256i,
        h: __m256i,
        base: *const i32,
    }

    impl Level8 {
        #[inline(always)]
        unsafe fn new(l: &Level, bytes: &[[u8; 4]]) -> Level8 {
            // SAFETY: AVX set operations (the callers are AVX2 code).
            unsafe {
                Level8 {
                    w: _mm256_set1_epi32(l.width as i32),
                    h: _mm256_set1_epi32(l.height as i32),
                    base: bytes.as_ptr() as *const i32,
                }
            }
        }

        /// The texels at rows `j` and columns `i` (wrapped, so in range).
        #[inline(always)]
        unsafe fn at(&self, j: __m256i, i: __m256i) -> __m256i {
            // SAFETY: the wrapped indices are in [0, width) × [0, height) (in
            // range as checked, masked by a power-of-two side, or
            // `Wrap::index`), so j·w + i (exact in i32 below MAX_TEXELS) <
            // width · height ≤ the mirror's length, four bytes a texel.
            unsafe {
                let k = _mm256_add_epi32(_mm256_mullo_epi32(j, self.w), i);
                _mm256_i32gather_epi32::<4>(self.base, k)
            }
        }
    }

    /// The bilinear blend of four corners: two lerps along u by `a`, one
    /// along v by `b` (`sampler::bilinear`'s order).
    #[inline(always)]
    unsafe fn bilerp(t: [__m256; 4], a: __m256, b: __m256) -> __m256 {
        // SAFETY: AVX arithmetic (the callers are AVX2 code).
        unsafe { lerp(lerp(t[0], t[1], a), lerp(t[2], t[3], a), b) }
    }

    /// The RGB of eight GL bilinear lookups on an 8-bit level, each exactly
    /// `sampler::bilinear`'s under the wrap modes `wrap` (u, v); `None` as
    /// [`axis`].
    #[inline(always)]
    unsafe fn bilinear8_rgb(
        l: &Level8,
        wrap: Option<(Wrap, Wrap)>,
        pow2: bool,
        (u, v): (__m256, __m256),
    ) -> Option<[__m256; 3]> {
        // SAFETY: (the whole body) AVX2 intrinsics in AVX2 code.
        unsafe {
            let x = texel_x(u, _mm256_cvtepi32_ps(l.w));
            let y = texel_y(v, _mm256_cvtepi32_ps(l.h));
            let i = axis(x, l.w, wrap.map(|w| w.0), pow2)?;
            let j = axis(y, l.h, wrap.map(|w| w.1), pow2)?;
            let t = [
                l.at(j.i0, i.i0),
                l.at(j.i0, i.i1),
                l.at(j.i1, i.i0),
                l.at(j.i1, i.i1),
            ];
            // Macros, not closures, here and below: a closure is not AVX2
            // code and was called, not inlined.
            macro_rules! rgb {
                ($c:literal) => {
                    bilerp(
                        [
                            channel::<$c>(t[0]),
                            channel::<$c>(t[1]),
                            channel::<$c>(t[2]),
                            channel::<$c>(t[3]),
                        ],
                        i.a,
                        j.a,
                    )
                };
            }
            Some([rgb!(0), rgb!(1), rgb!(2)])
        }
    }

    /// The red of three bilinear lookups per lane on an 8-bit level, at
    /// (u0, v0), (uu, v0) and (u0, vv): each exactly `sampler::bilinear`'s
    /// red under the sampler's wrap modes. The taps share their rows or
    /// columns, as in `sse2::taps3_red`. `None` as [`axis`].
    #[inline(always)]
    unsafe fn taps3_red8(
        l: &Level8,
        s: &Sampler,
        pow2: bool,
        (u0, uu): (__m256, __m256),
        (v0, vv): (__m256, __m256),
    ) -> Option<[__m256; 3]> {
        // SAFETY: (the whole body) AVX2 intrinsics in AVX2 code.
        unsafe {
            let (wf, hf) = (_mm256_cvtepi32_ps(l.w), _mm256_cvtepi32_ps(l.h));
            let (wu, wv) = (Some(s.wrap_u), Some(s.wrap_v));
            let i = axis(texel_x(u0, wf), l.w, wu, pow2)?;
            let k = axis(texel_x(uu, wf), l.w, wu, pow2)?;
            let j = axis(texel_y(v0, hf), l.h, wv, pow2)?;
            let m = axis(texel_y(vv, hf), l.h, wv, pow2)?;
            macro_rules! red {
                ($j:expr, $i:expr) => {
                    [
                        channel::<0>(l.at($j.i0, $i.i0)),
                        channel::<0>(l.at($j.i0, $i.i1)),
                        channel::<0>(l.at($j.i1, $i.i0)),
                        channel::<0>(l.at($j.i1, $i.i1)),
                    ]
                };
            }
            Some([
                bilerp(red!(j, i), i.a, j.a),
                bilerp(red!(j, k), k.a, j.a),
                bilerp(red!(m, i), i.a, m.a),
            ])
        }
    }

    /// The trilinear decisions of eight lanes that share their first level
    /// (`sse2::picks`' rules in eight lanes): the first level, the second
    /// where a lane blends, the blend factors and the mask of the blending
    /// lanes; `None` where the lanes' first levels differ or a level touched
    /// has no 8-bit mirror.
    struct Picks8 {
        a: Level8,
        b: Option<Level8>,
        f: __m256,
        bmask: __m256,
    }

    #[inline(always)]
    unsafe fn picks8(tex: &Texture, lambda: &[f32; 8]) -> Option<Picks8> {
        // SAFETY: (the whole body) AVX2 intrinsics (the callers are AVX2 code);
        // the level indices are at most q, as argued at `d`.
        unsafe {
            let levels = &tex.levels;
            let q = levels.len() - 1;
            let qf = _mm256_set1_ps(q as f32);
            let l = _mm256_loadu_ps(lambda.as_ptr());
            // λ > 0 (false for NaN): minification; λ ≥ q: the last level.
            let minify = _mm256_cmp_ps::<_CMP_GT_OQ>(l, _mm256_setzero_ps());
            let last = _mm256_cmp_ps::<_CMP_GE_OQ>(l, qf);
            let bmask = _mm256_andnot_ps(last, minify);
            // ⌊λ⌋ for 0 < λ < q, q past q, 0 for magnification (and NaN:
            // minps gives qf there, masked to 0).
            let d1 = _mm256_cvttps_epi32(_mm256_and_ps(minify, _mm256_min_ps(l, qf)));
            let d = _mm256_cvtsi256_si32(d1);
            let same = _mm256_cmpeq_epi32(d1, _mm256_set1_epi32(d));
            if _mm256_movemask_epi8(same) != -1 {
                return None;
            }
            // d is in [0, q]; a blending lane has λ < q, so d + 1 ≤ q there.
            debug_assert!(d as usize <= q);
            let la = levels.get_unchecked(d as usize);
            let a = Level8::new(la, la.bytes.as_deref()?);
            let b = if _mm256_movemask_ps(bmask) != 0 {
                debug_assert!((d as usize) < q);
                let lb = levels.get_unchecked(d as usize + 1);
                Some(Level8::new(lb, lb.bytes.as_deref()?))
            } else {
                None
            };
            let f = _mm256_sub_ps(l, _mm256_cvtepi32_ps(d1));
            Some(Picks8 { a, b, f, bmask })
        }
    }

    /// The blending lanes' a + f·(b − a), the others' a, bit for bit, as
    /// arrays.
    #[inline(always)]
    unsafe fn mix3(p: &Picks8, ca: [__m256; 3], cb: Option<[__m256; 3]>) -> [[f32; 8]; 3] {
        // SAFETY: AVX operations (the callers are AVX2 code).
        unsafe {
            let Some(cb) = cb else {
                return [store(ca[0]), store(ca[1]), store(ca[2])];
            };
            macro_rules! mix {
                ($c:literal) => {
                    store(_mm256_blendv_ps(ca[$c], lerp(ca[$c], cb[$c], p.f), p.bmask))
                };
            }
            [mix!(0), mix!(1), mix!(2)]
        }
    }

    /// `super::Texture::sample8_rgb` (with INSIDE,
    /// `super::Texture::sample8_rgb_inside`) for a group whose lanes share
    /// their first level, every level it touches 8-bit (`None` otherwise,
    /// or where a lane's coordinates leave the fast path's range):
    /// [`picks8`], then one or two [`bilinear8_rgb`] and [`mix3`].
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn trilinear8_rgb<const INSIDE: bool>(
        tex: &Texture,
        s: &Sampler,
        [u, v, lambda]: [&[f32; 8]; 3],
    ) -> Option<[[f32; 8]; 3]> {
        // SAFETY: (the whole body) AVX2 intrinsics in AVX2 code.
        unsafe {
            // With INSIDE no wrap mode: footprints must lie inside the levels.
            let wrap = (!INSIDE).then_some((s.wrap_u, s.wrap_v));
            let p = picks8(tex, lambda)?;
            let pow2 = tex.width().is_power_of_two() && tex.height().is_power_of_two();
            let uv = (_mm256_loadu_ps(u.as_ptr()), _mm256_loadu_ps(v.as_ptr()));
            let ca = bilinear8_rgb(&p.a, wrap, pow2, uv)?;
            let cb = match &p.b {
                Some(b) => Some(bilinear8_rgb(b, wrap, pow2, uv)?),
                None => None,
            };
            Some(mix3(&p, ca, cb))
        }
    }

    /// `super::Texture::sample8_taps3_red`: [`picks8`] once for the three
    /// taps, then one or two [`taps3_red8`] and [`mix3`].
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn taps3_red8_group(
        tex: &Texture,
        s: &Sampler,
        [u, v, lambda]: [&[f32; 8]; 3],
        (du, dv): (f32, f32),
    ) -> Option<[[f32; 8]; 3]> {
        // SAFETY: (the whole body) AVX2 intrinsics in AVX2 code.
        unsafe {
            let p = picks8(tex, lambda)?;
            let pow2 = tex.width().is_power_of_two() && tex.height().is_power_of_two();
            let zero = _mm256_setzero_ps();
            let (u, v) = (_mm256_loadu_ps(u.as_ptr()), _mm256_loadu_ps(v.as_ptr()));
            // The taps uv + (0, 0), uv + (du, 0), uv + (0, dv), as Vec2 sums.
            let us = (_mm256_add_ps(u, zero), _mm256_add_ps(u, _mm256_set1_ps(du)));
            let vs = (_mm256_add_ps(v, zero), _mm256_add_ps(v, _mm256_set1_ps(dv)));
            let ca = taps3_red8(&p.a, s, pow2, us, vs)?;
            let cb = match &p.b {
                Some(b) => Some(taps3_red8(b, s, pow2, us, vs)?),
                None => None,
            };
            Some(mix3(&p, ca, cb))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::{every_isa, texture8, Rng};
    use super::*;
    use crate::texture::{MagFilter, MinFilter, Wrap};
    use glam::Vec2;

    /// Lane k of plane c is the scalar lookup's channel c, on every wrap,
    /// size and chain (8-bit, float and mixed levels), with λ spread over a
    /// level or two (most groups on one first level, so the kernel
    /// answers) and awkward values; and on AVX2 it answers most groups.
    #[test]
    fn sample8_rgb_is_the_scalar_lookup_bit_for_bit() {
        let mut rng = Rng(0x0123_4567_89ab_cdef);
        let wraps = [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror];
        let (mut groups, mut eligible, mut answered, mut taps) = (0, 0, 0, 0);
        for (w, h) in [(64, 64), (32, 64), (3, 7), (31, 55), (1, 1), (128, 2)] {
            let chains = [
                texture8(w, h, &mut rng, |_| true),
                texture8(w, h, &mut rng, |k| k == 0),
                texture8(w, h, &mut rng, |k| k % 2 == 1),
            ];
            for (chain, tex) in chains.iter().enumerate() {
                for min in [MinFilter::LinearMipmapLinear, MinFilter::Linear] {
                    for (wu, wv) in [(0, 0), (1, 1), (2, 2), (0, 1), (2, 0)] {
                        let s = Sampler {
                            mag: MagFilter::Linear,
                            min,
                            wrap_u: wraps[wu],
                            wrap_v: wraps[wv],
                            ..Sampler::default()
                        };
                        for _ in 0..300 {
                            let span = if rng.next() % 2 == 0 { 1.0 } else { 40.0 };
                            let base = (rng.unit() - 0.2) * 8.0;
                            let width = if rng.next() % 4 == 0 { 2.0 } else { 0.5 };
                            // Mostly a run's neighbours, sometimes scattered
                            // and awkward values.
                            let near = rng.next() % 4 != 0;
                            let (u0, v0) = (rng.coord(span), rng.coord(span));
                            let mut coord = |c0: f32| {
                                if near && c0.is_finite() {
                                    c0 + rng.unit() * 0.05
                                } else {
                                    rng.coord(span)
                                }
                            };
                            let u: [f32; 8] = std::array::from_fn(|_| coord(u0));
                            let v: [f32; 8] = std::array::from_fn(|_| coord(v0));
                            let lambda: [f32; 8] = std::array::from_fn(|_| match rng.next() % 32 {
                                0 => f32::NAN,
                                1 => f32::INFINITY,
                                2 => 0.0,
                                _ => base + rng.unit() * width,
                            });
                            let slow: [[f32; 4]; 8] = std::array::from_fn(|k| {
                                tex.sample(s, Vec2::new(u[k], v[k]), lambda[k])
                            });
                            for isa in every_isa() {
                                let lanes = [&u, &v, &lambda];
                                let inside = tex.sample8_rgb_on(isa, &s, true, lanes);
                                let Some(fast) = tex.sample8_rgb_on(isa, &s, false, lanes) else {
                                    assert!(inside.is_none());
                                    continue;
                                };
                                // A cube face's lookups: the same where every
                                // footprint is inside its levels.
                                if let Some(inside) = inside {
                                    assert_eq!(
                                        inside.map(|c| c.map(f32::to_bits)),
                                        fast.map(|c| c.map(f32::to_bits))
                                    );
                                }
                                for (k, slow) in slow.iter().enumerate() {
                                    for c in 0..3 {
                                        assert_eq!(
                                            fast[c][k].to_bits(),
                                            slow[c].to_bits(),
                                            "{isa} {w}x{h} {s:?} lane {k} channel {c}: u {u:?} \
                                             v {v:?} λ {lambda:?}"
                                        );
                                    }
                                }
                                answered += 1;
                                // The three red taps of a bump map.
                                let d = (1.0 / w as f32, 1.0 / h as f32);
                                let Some(t) = tex.sample8_taps3_red_on(isa, &s, lanes, d) else {
                                    continue;
                                };
                                let offsets =
                                    [Vec2::ZERO, Vec2::new(d.0, 0.0), Vec2::new(0.0, d.1)];
                                for k in 0..8 {
                                    for (tap, o) in offsets.iter().enumerate() {
                                        let uv = Vec2::new(u[k], v[k]) + *o;
                                        let slow = tex.sample(s, uv, lambda[k])[0];
                                        assert_eq!(
                                            t[tap][k].to_bits(),
                                            slow.to_bits(),
                                            "{isa} {w}x{h} {s:?} tap {tap} lane {k}: u {u:?} \
                                             v {v:?} λ {lambda:?}"
                                        );
                                    }
                                }
                                taps += 1;
                            }
                            groups += 1;
                            if chain == 0 && min == MinFilter::LinearMipmapLinear {
                                eligible += 1;
                            }
                        }
                    }
                }
            }
        }
        assert_eq!(groups, 6 * 3 * 2 * 5 * 300);
        assert!(taps > 0 || !Isa::Avx2.supported());
        // The all-8-bit chains under a trilinear filter: most groups share
        // their first level and stay in range.
        if Isa::Avx2.supported() {
            assert!(answered > eligible / 3, "{answered} of {eligible} groups");
        }
    }
}
