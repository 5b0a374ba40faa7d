//! Four lookups at once: the sampler's fast path for runs of pixels.
//!
//! **Input**: four texture coordinates (u, v) with their levels of detail λ
//! ([`Texture::sample4`]), or four coordinates' screen derivatives for λ
//! ([`lod4`]). **Output**: exactly — bit for bit, lane by lane — what
//! [`Texture::sample`] and [`super::lod`] return for each lane alone; the
//! scalar functions are the reference and the tests hold the two paths
//! equal on millions of inputs (every filter, wrap and size, non-finite and
//! huge coordinates included).
//!
//! **How**: the per-lane decisions (magnification or minification, which
//! levels, the blend between them) are taken as in the scalar code; then the
//! bilinear lookups of the four lanes are done together — texel coordinates,
//! floors, fractions, wrapped indices in four-wide SSE2, the four texels of
//! each lane loaded as one 16-byte vector each and blended across RGBA at
//! once. Every arithmetic step is the scalar one (the same IEEE operations
//! in the same order, no FMA), which is why the bits agree. Lanes the fast
//! path does not cover — a nearest filter, coordinates beyond ±2²² texels or
//! not finite, indices outside the level under a wrap other than repeat on a
//! power-of-two side — take the scalar code for their group of four.
//! Anisotropic and EWA filters need the whole footprint: callers send those
//! to [`Texture::sample_tc`]; here, as in [`Texture::sample`], they are
//! trilinear at λ.
//!
//! Where [`Isa::active`] is AVX2, groups whose lanes blend two levels run
//! an AVX2 trilinear kernel: the eight bilinear lookups (level a of the four
//! lanes and their level b) have their coordinates in one eight-lane vector
//! each step, and each lane's texels of both levels are lerped in one
//! register, level a in its low half and b in its high half. Its steps are
//! the SSE2 kernel's IEEE operations in the same order (no FMA), so the
//! bits are the same; every case it does not take (no blend, out of range)
//! goes to the SSE2 or scalar code above.
//!
//! Where every level a group touches is 8-bit (its channels all exactly
//! b / 255, so the level keeps a mirror of 4-byte texels beside its floats),
//! the AVX2 trilinear kernel and the red taps read the mirror, a quarter of
//! the memory, and decode each byte to the level's own float: h = b·65793,
//! then h·2^-24 + h·2^-48, two exact products and one rounded sum, equal to
//! b / 255 for every byte (conventions §3, "8-bit texels"; tested on all
//! 256). A mixed chain (an 8-bit level 0 over filtered float levels) reads
//! the floats wherever a group touches a level without a mirror.
//!
//! On targets other than x86-64 both functions run the scalar code lane by
//! lane (same results, no speed-up).

mod eight;

use super::sampler::{self, lerp4, Sampler};
#[cfg(target_arch = "x86_64")]
use super::sampler::{MagFilter, MinFilter};
use super::{Level, Texture};
use crate::simd::isa::{Isa, Supported};
use glam::Vec2;

/// What [`Texture::sample`] does for one λ: the scalar sampler's own pick.
use super::sampler::LevelPick as Pick;

impl Texture {
    /// Whether the SSE2 trilinear kernels serve `sampler` on this texture:
    /// magnification `Linear`, a trilinear minification (`LinearMipmapLinear`,
    /// or anisotropic and EWA, trilinear at λ in these entry points), and
    /// texel offsets exact in f32 (level 0 at most 2^24 texels).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn trilinear_kernel(&self, sampler: &Sampler) -> bool {
        sampler.mag == MagFilter::Linear
            && matches!(
                sampler.min,
                MinFilter::LinearMipmapLinear | MinFilter::Anisotropic | MinFilter::Ewa
            )
            && self.width() as u64 * self.height() as u64 <= sse2::MAX_TEXELS
    }

    /// Four lookups: lane k is `self.sample(sampler, (u[k], v[k]),
    /// lambda[k])`, bit for bit.
    pub fn sample4(
        &self,
        sampler: &Sampler,
        u: [f32; 4],
        v: [f32; 4],
        lambda: [f32; 4],
    ) -> [[f32; 4]; 4] {
        self.sample4_on(Supported::active(), sampler, u, v, lambda)
    }

    /// [`Texture::sample4`] on `isa` (one the CPU has, as its type
    /// says).
    #[inline(always)]
    fn sample4_on(
        &self,
        isa: Supported,
        sampler: &Sampler,
        u: [f32; 4],
        v: [f32; 4],
        lambda: [f32; 4],
    ) -> [[f32; 4]; 4] {
        #[cfg(target_arch = "x86_64")]
        if self.trilinear_kernel(sampler) {
            if let Some(c) = trilinear4_on(isa, self, sampler, false, u, v, lambda) {
                return c;
            }
        }
        let _ = isa;
        self.sample4_general(sampler, u, v, lambda)
    }

    /// [`Texture::sample4`] where every lane's bilinear footprints lie
    /// wholly inside their levels, so that no wrap mode is involved (a cube
    /// face, whose edges continue on other faces); `None` otherwise, and
    /// for every filter but magnification `Linear` with a trilinear
    /// minification (`LinearMipmapLinear`, anisotropic or EWA at λ), or
    /// off x86-64.
    pub fn sample4_inside(
        &self,
        sampler: &Sampler,
        u: [f32; 4],
        v: [f32; 4],
        lambda: [f32; 4],
    ) -> Option<[[f32; 4]; 4]> {
        self.sample4_inside_on(Supported::active(), sampler, u, v, lambda)
    }

    /// [`Texture::sample4_inside`] on `isa` (one the CPU has, as its
    /// type says).
    #[inline(always)]
    fn sample4_inside_on(
        &self,
        isa: Supported,
        sampler: &Sampler,
        u: [f32; 4],
        v: [f32; 4],
        lambda: [f32; 4],
    ) -> Option<[[f32; 4]; 4]> {
        #[cfg(target_arch = "x86_64")]
        if self.trilinear_kernel(sampler) {
            return trilinear4_on(isa, self, sampler, true, u, v, lambda);
        }
        let _ = (isa, sampler, u, v, lambda);
        None
    }

    /// The red channel of three lookups per lane sharing its λ, the height
    /// taps of a bump map: lane k of the three results is
    /// `self.sample(sampler, uv_k + d, lambda[k])[0]` for d = (0, 0),
    /// (du, 0), (0, dv), with uv_k = (`u[k]`, `v[k]`), bit for bit. The three
    /// share their levels and weights' rows and columns, so this is cheaper
    /// than three [`Texture::sample4`].
    pub fn sample4_taps3_red(
        &self,
        sampler: &Sampler,
        u: [f32; 4],
        v: [f32; 4],
        (du, dv): (f32, f32),
        lambda: [f32; 4],
    ) -> [[f32; 4]; 3] {
        self.sample4_taps3_red_on(Supported::active(), sampler, u, v, (du, dv), lambda)
    }

    /// [`Texture::sample4_taps3_red`] with the fallback's lookups on `isa`
    /// (a `Supported` one: the CPU has it).
    #[inline(always)]
    fn sample4_taps3_red_on(
        &self,
        isa: Supported,
        sampler: &Sampler,
        u: [f32; 4],
        v: [f32; 4],
        (du, dv): (f32, f32),
        lambda: [f32; 4],
    ) -> [[f32; 4]; 3] {
        #[cfg(target_arch = "x86_64")]
        if self.trilinear_kernel(sampler) {
            // SAFETY: SSE2 is part of the x86-64 baseline; level 0 (so every
            // level) holds at most MAX_TEXELS texels. (An AVX2 version of
            // this kernel, level a and b in one eight-lane vector, measured
            // 10 % slower: its cost is the scalar loads of the red texels.
            // The bump runs pair their groups for the eight-pixel kernel,
            // `Texture::sample8_taps3_red`, which gathers 8-bit texels.)
            if let Some(h) = unsafe { sse2::taps3_red4(self, sampler, u, v, (du, dv), lambda) } {
                return h;
            }
        }
        let add = |a: [f32; 4], d: f32| a.map(|a| a + d);
        let red = |c: [[f32; 4]; 4]| c.map(|c| c[0]);
        [
            red(self.sample4_on(isa, sampler, add(u, 0.0), add(v, 0.0), lambda)),
            red(self.sample4_on(isa, sampler, add(u, du), add(v, 0.0), lambda)),
            red(self.sample4_on(isa, sampler, add(u, 0.0), add(v, dv), lambda)),
        ]
    }

    /// [`Texture::sample4`] for every filter: the lanes' decisions one by
    /// one, the bilinear lookups four at a time.
    #[inline(never)]
    fn sample4_general(
        &self,
        sampler: &Sampler,
        u: [f32; 4],
        v: [f32; 4],
        lambda: [f32; 4],
    ) -> [[f32; 4]; 4] {
        let q = self.levels.len() - 1;
        let p = lambda.map(|l| Pick::of(sampler, q, l));
        if !p.iter().all(|p| p.linear) {
            return std::array::from_fn(|k| {
                self.sample(*sampler, Vec2::new(u[k], v[k]), lambda[k])
            });
        }
        let pow2 = self.width().is_power_of_two() && self.height().is_power_of_two();
        let ca = bilinear4(p.map(|p| &self.levels[p.a]), sampler, pow2, u, v);
        if !p.iter().any(|p| p.blend) {
            return ca;
        }
        let cb = bilinear4(p.map(|p| &self.levels[p.b]), sampler, pow2, u, v);
        std::array::from_fn(|k| {
            if p[k].blend {
                lerp4(ca[k], cb[k], p[k].f)
            } else {
                ca[k]
            }
        })
    }
}

/// `sse2::trilinear4` or, on `isa` AVX2, `avx2::trilinear4` (the same
/// bits; `isa` is one the CPU has, as its type says; the caller checked
/// `tex.trilinear_kernel(s)`).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn trilinear4_on(
    isa: Supported,
    tex: &Texture,
    s: &Sampler,
    inside_only: bool,
    u: [f32; 4],
    v: [f32; 4],
    lambda: [f32; 4],
) -> Option<[[f32; 4]; 4]> {
    if isa == Isa::Avx2 {
        // SAFETY: the CPU has AVX2 (`isa` is a `Supported` one); level 0
        // (so every level) holds at most MAX_TEXELS texels.
        return unsafe { avx2::trilinear4(tex, s, inside_only, u, v, lambda) };
    }
    // SAFETY: SSE2 is part of the x86-64 baseline; the level sizes as above.
    unsafe { sse2::trilinear4(tex, s, inside_only, u, v, lambda) }
}

/// λ of four coordinates: lane k is [`super::lod`] of the derivatives
/// (`dudx[k]`, `dvdx[k]`), (`dudy[k]`, `dvdy[k]`) on a `width × height` level 0,
/// bit for bit.
#[inline]
pub fn lod4(
    (dudx, dvdx): ([f32; 4], [f32; 4]),
    (dudy, dvdy): ([f32; 4], [f32; 4]),
    width: u32,
    height: u32,
    bias: f32,
) -> [f32; 4] {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 is part of the x86-64 baseline.
    unsafe {
        if let Some(l) = sse2::lod4(dudx, dvdx, dudy, dvdy, width, height, bias) {
            return l;
        }
    }
    std::array::from_fn(|k| {
        let tc = super::TexCoord {
            uv: Vec2::ZERO,
            duv_dx: Vec2::new(dudx[k], dvdx[k]),
            duv_dy: Vec2::new(dudy[k], dvdy[k]),
        };
        sampler::lod(&tc, width, height, bias)
    })
}

/// Four GL bilinear lookups, lane k on level `l[k]` at (u[k], v[k]): each
/// exactly `sampler::bilinear`.
#[inline(always)]
fn bilinear4(l: [&Level; 4], s: &Sampler, pow2: bool, u: [f32; 4], v: [f32; 4]) -> [[f32; 4]; 4] {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 is part of the x86-64 baseline.
    unsafe {
        if let Some(c) = sse2::bilinear4(l, s, pow2, u, v) {
            return c;
        }
    }
    let _ = pow2;
    std::array::from_fn(|k| sampler::bilinear(l[k], s, Vec2::new(u[k], v[k])))
}

/// The SSE2 kernels.
///
/// # Safety
///
/// Every `unsafe fn` here is unsafe only because the intrinsics it calls
/// are: SSE2 is part of the x86-64 baseline, so none asks anything of its
/// caller. The texel reads through raw pointers stay in bounds by the
/// invariants of [`Level`] (`texels.len()` = width · height, checked in
/// `Level::new`; the 8-bit mirror has three zero texels of slack) and the
/// indices the kernels compute (each argued at its load).
#[cfg(target_arch = "x86_64")]
mod sse2 {
    use super::super::sampler::{self, Sampler, Wrap, LOG2_SERIES, SQRT2};
    use super::super::Level;
    use std::arch::x86_64::*;

    /// Coordinates whose magnitude is below this many texels take the fast
    /// path: their floors are exact in i32 and f32, and a texel index times
    /// a side stays far from overflow.
    pub(super) const RANGE: f32 = 4_194_304.0; // 2^22

    #[inline(always)]
    unsafe fn load(a: [f32; 4]) -> __m128 {
        // SAFETY: reads the four floats of `a`.
        unsafe { _mm_loadu_ps(a.as_ptr()) }
    }

    #[inline(always)]
    unsafe fn store(v: __m128) -> [f32; 4] {
        let mut a = [0f32; 4];
        // SAFETY: writes the four floats of `a`.
        unsafe { _mm_storeu_ps(a.as_mut_ptr(), v) };
        a
    }

    #[inline(always)]
    unsafe fn store_i(v: __m128i) -> [i32; 4] {
        let mut a = [0i32; 4];
        // SAFETY: writes the four ints of `a`.
        unsafe { _mm_storeu_si128(a.as_mut_ptr() as *mut __m128i, v) };
        a
    }

    /// ⌊x⌋ as `sampler::floor_f32` for |x| < 2^23: truncate, one down where
    /// that rose, the sign of x (so ⌊−0⌋ = −0).
    #[inline(always)]
    unsafe fn floor(x: __m128) -> __m128 {
        // SAFETY: SSE2 on plain vectors (SSE2 is part of x86-64).
        unsafe {
            let t = _mm_cvtepi32_ps(_mm_cvttps_epi32(x));
            let up = _mm_cmpgt_ps(t, x);
            let f = _mm_sub_ps(t, _mm_and_ps(up, _mm_set1_ps(1.0)));
            let sign = _mm_set1_ps(-0.0);
            _mm_or_ps(_mm_andnot_ps(sign, f), _mm_and_ps(sign, x))
        }
    }

    /// All four lanes satisfy |x| < RANGE (false for NaN).
    #[inline(always)]
    unsafe fn in_range(x: __m128) -> bool {
        // SAFETY: SSE2 on plain vectors (SSE2 is part of x86-64).
        unsafe {
            let abs = _mm_andnot_ps(_mm_set1_ps(-0.0), x);
            _mm_movemask_ps(_mm_cmplt_ps(abs, _mm_set1_ps(RANGE))) == 0xf
        }
    }

    /// The wrapped pairs (i0, i0 + 1) of four lanes on sides `size`, as
    /// `sampler::pair`.
    #[inline(always)]
    unsafe fn pairs(
        w: Option<Wrap>,
        pow2: bool,
        i0: __m128i,
        size: __m128i,
    ) -> Option<([i32; 4], [i32; 4])> {
        // SAFETY: SSE2 on plain vectors (SSE2 is part of x86-64) and plain
        // stores into local arrays.
        unsafe {
            let i1 = _mm_add_epi32(i0, _mm_set1_epi32(1));
            let inside = _mm_and_si128(
                _mm_cmpgt_epi32(i0, _mm_set1_epi32(-1)),
                _mm_cmplt_epi32(i1, size),
            );
            if _mm_movemask_epi8(inside) == 0xffff {
                // Every mode returns an in-range index unchanged.
                return Some((store_i(i0), store_i(i1)));
            }
            // No wrap (a cube face): the caller takes the texels elsewhere.
            let w = w?;
            if w == Wrap::Repeat && pow2 {
                // i mod s = i & (s − 1) in two's complement; for the second,
                // (a + 1 ≥ s ? 0 : a + 1) = (i0 + 1) & (s − 1).
                let m = _mm_sub_epi32(size, _mm_set1_epi32(1));
                return Some((store_i(_mm_and_si128(i0, m)), store_i(_mm_and_si128(i1, m))));
            }
            Some(pairs_general(w, i0, size))
        }
    }

    /// `pairs` lane by lane through `sampler::pair` (indices outside the
    /// level under clamp, mirror or repeat on other sides: rare).
    #[cold]
    #[inline(never)]
    pub(super) unsafe fn pairs_general(
        w: Wrap,
        i0: __m128i,
        size: __m128i,
    ) -> ([i32; 4], [i32; 4]) {
        // SAFETY: plain stores.
        let (i0, size) = unsafe { (store_i(i0), store_i(size)) };
        let mut a = [0i32; 4];
        let mut b = [0i32; 4];
        for k in 0..4 {
            let (x, y) = sampler::pair(w, i0[k] as i64, size[k] as u32);
            a[k] = x as i32;
            b[k] = y as i32;
        }
        (a, b)
    }

    /// `super::bilinear4` by [`bilinear4_v`], or `None` where a lane's
    /// texel coordinates are out of the fast path's range (or not finite)
    /// or a level is too large for its f32 offsets.
    #[inline(always)]
    pub(super) unsafe fn bilinear4(
        l: [&Level; 4],
        s: &Sampler,
        pow2: bool,
        u: [f32; 4],
        v: [f32; 4],
    ) -> Option<[[f32; 4]; 4]> {
        // Texel offsets are computed in f32: exact up to MAX_TEXELS.
        if l.iter().any(|l| l.texels.len() as u64 > MAX_TEXELS) {
            return None;
        }
        // SAFETY: SSE2 is part of the baseline.
        unsafe {
            let c = bilinear4_v::<false>(l, s, pow2, false, load(u), load(v))?;
            Some(c.map(|c| store(c)))
        }
    }

    /// Level 0 at most this many texels for [`trilinear4`]: texel offsets
    /// j·w + i are then exact in f32 arithmetic.
    pub(super) const MAX_TEXELS: u64 = 1 << 24;

    /// The four lanes' bilinear lookups on levels `l[k]` (each at most
    /// MAX_TEXELS texels) as vectors, or `None` where a lane's texel
    /// coordinates are out of the fast path's range (or not finite), and
    /// with `inside_only` also where a footprint is not wholly inside its
    /// level (no wrap is applied).
    #[inline(always)]
    unsafe fn bilinear4_v<const UNIFORM: bool>(
        l: [&Level; 4],
        s: &Sampler,
        pow2: bool,
        inside_only: bool,
        u: __m128,
        v: __m128,
    ) -> Option<[__m128; 4]> {
        // With UNIFORM every lane is on level l[0] (the caller checked): its
        // size and texels are read once.
        let l = if UNIFORM { [l[0]; 4] } else { l };
        // SAFETY: (the whole body) SSE2 intrinsics on the baseline; the texel
        // reads are in bounds as argued at the loads.
        unsafe {
            let (wi, hi) = sizes::<UNIFORM>(&l);
            let wf = _mm_cvtepi32_ps(wi);
            let half = _mm_set1_ps(0.5);
            let x = _mm_sub_ps(_mm_mul_ps(u, wf), half);
            let y = _mm_sub_ps(
                _mm_mul_ps(_mm_sub_ps(_mm_set1_ps(1.0), v), _mm_cvtepi32_ps(hi)),
                half,
            );
            if !(in_range(x) && in_range(y)) {
                return None;
            }
            let (fx, fy) = (floor(x), floor(y));
            let zero = _mm_setzero_ps();
            let one = _mm_set1_ps(1.0);
            let a = _mm_min_ps(_mm_max_ps(_mm_sub_ps(x, fx), zero), one);
            let b = _mm_min_ps(_mm_max_ps(_mm_sub_ps(y, fy), zero), one);
            let (wu, wv) = if inside_only {
                (None, None)
            } else {
                (Some(s.wrap_u), Some(s.wrap_v))
            };
            let (i0, i1) = pairs(wu, pow2, _mm_cvttps_epi32(fx), wi)?;
            let (j0, j1) = pairs(wv, pow2, _mm_cvttps_epi32(fy), hi)?;
            // Byte offsets of the four texels: rows j·w in f32 (exact below
            // 2^24), then + i, times 16 bytes a texel.
            let row = |j: [i32; 4]| _mm_cvttps_epi32(_mm_mul_ps(_mm_cvtepi32_ps(load_i(j)), wf));
            let (r0, r1) = (row(j0), row(j1));
            let (i0, i1) = (load_i(i0), load_i(i1));
            let off = |r: __m128i, i: __m128i| store_i(_mm_slli_epi32(_mm_add_epi32(r, i), 4));
            let (o00, o10, o01, o11) = (off(r0, i0), off(r0, i1), off(r1, i0), off(r1, i1));
            // Lane k: its four texels, α and β broadcast from lane k.
            macro_rules! lane {
                ($k:literal, $m:literal) => {{
                    let t = l[$k].texels.as_ptr() as *const u8;
                    // SAFETY: the wrapped indices are in [0, width) ×
                    // [0, height) (in range as checked, masked by a
                    // power-of-two side, or `Wrap::index`), and the level
                    // holds width · height texels of 16 bytes.
                    let at = |o: i32| {
                        debug_assert!((o as usize) < 16 * l[$k].texels.len());
                        _mm_loadu_ps(t.add(o as usize) as *const f32)
                    };
                    let (t00, t10) = (at(o00[$k]), at(o10[$k]));
                    let (t01, t11) = (at(o01[$k]), at(o11[$k]));
                    let (ak, bk) = (_mm_shuffle_ps::<$m>(a, a), _mm_shuffle_ps::<$m>(b, b));
                    let top = _mm_add_ps(t00, _mm_mul_ps(ak, _mm_sub_ps(t10, t00)));
                    let bottom = _mm_add_ps(t01, _mm_mul_ps(ak, _mm_sub_ps(t11, t01)));
                    _mm_add_ps(top, _mm_mul_ps(bk, _mm_sub_ps(bottom, top)))
                }};
            }
            Some([
                lane!(0, 0x00),
                lane!(1, 0x55),
                lane!(2, 0xaa),
                lane!(3, 0xff),
            ])
        }
    }

    /// 2^-24 and 2^-48: b / 255 = h·2^-24·(1 + 2^-24 + 2^-48 + …) for
    /// h = b·65793 = b·(2^24 − 1)/255 (conventions §3).
    pub(super) const DECODE_HI: f32 = 1.0 / 16_777_216.0;
    pub(super) const DECODE_LO: f32 = DECODE_HI * DECODE_HI;

    #[inline(always)]
    unsafe fn load_i(a: [i32; 4]) -> __m128i {
        // SAFETY: reads the four ints of `a`.
        unsafe { _mm_loadu_si128(a.as_ptr() as *const __m128i) }
    }

    /// The widths and heights of the lanes' levels (of `l[0]` alone when
    /// UNIFORM).
    #[inline(always)]
    unsafe fn sizes<const UNIFORM: bool>(l: &[&Level; 4]) -> (__m128i, __m128i) {
        // SAFETY: plain SSE2 set operations.
        unsafe {
            if UNIFORM {
                (
                    _mm_set1_epi32(l[0].width as i32),
                    _mm_set1_epi32(l[0].height as i32),
                )
            } else {
                let w = l.map(|l| l.width as i32);
                let h = l.map(|l| l.height as i32);
                (load_i(w), load_i(h))
            }
        }
    }

    /// The trilinear decisions of four lanes (`Pick::of`'s rules for a
    /// trilinear filter with linear magnification): λ ≤ 0 or NaN → level 0;
    /// λ ≥ q → level q; else ⌊λ⌋ and ⌊λ⌋ + 1 blended by λ − ⌊λ⌋.
    pub(super) struct Picks {
        /// The first level of each lane.
        pub(super) d1: [i32; 4],
        /// The blend factor (meaningful where `blend`).
        pub(super) f: __m128,
        /// All ones in the lanes that blend two levels; `blend` as bits.
        pub(super) bmask: __m128,
        pub(super) blend: i32,
        /// All four lanes on the same first level.
        pub(super) same: bool,
    }

    #[inline(always)]
    pub(super) unsafe fn picks(levels: usize, lambda: [f32; 4]) -> Picks {
        // SAFETY: plain SSE2 arithmetic.
        unsafe {
            let qf = _mm_set1_ps((levels - 1) as f32);
            let l = load(lambda);
            // λ > 0 (false for NaN): minification.
            let minify = _mm_cmpgt_ps(l, _mm_setzero_ps());
            let last = _mm_cmpge_ps(l, qf);
            let bmask = _mm_andnot_ps(last, minify);
            // ⌊λ⌋ for 0 < λ < q (truncation is the floor there), q past q,
            // 0 for magnification.
            let d1 = _mm_cvttps_epi32(_mm_and_ps(minify, _mm_min_ps(l, qf)));
            let f = _mm_sub_ps(l, _mm_cvtepi32_ps(d1));
            let d1 = store_i(d1);
            Picks {
                d1,
                f,
                bmask,
                blend: _mm_movemask_ps(bmask),
                same: d1[1] == d1[0] && d1[2] == d1[0] && d1[3] == d1[0],
            }
        }
    }

    /// [`super::Texture::sample4`] for magnification `Linear` and a
    /// trilinear minification (`LinearMipmapLinear`, or anisotropic and EWA,
    /// which are trilinear at λ there): the lanes' levels and blends in SIMD
    /// (`Pick::of`'s rules: λ ≤ 0 or NaN → level 0; λ ≥ q → level q; else
    /// ⌊λ⌋ and ⌊λ⌋ + 1 blended by λ − ⌊λ⌋), then two [`bilinear4_v`].
    /// `None` where a lane's coordinates leave the fast path's range.
    #[inline(never)]
    pub(super) unsafe fn trilinear4(
        tex: &super::super::Texture,
        s: &Sampler,
        inside_only: bool,
        u: [f32; 4],
        v: [f32; 4],
        lambda: [f32; 4],
    ) -> Option<[[f32; 4]; 4]> {
        // SAFETY: (the whole body) SSE2 intrinsics on the baseline; level
        // indices are at most q (checked in debug builds).
        unsafe {
            let levels = &tex.levels;
            let q = levels.len() - 1;
            let Picks {
                d1,
                f,
                bmask: _,
                blend,
                same,
            } = picks(levels.len(), lambda);
            let f = store(f);
            let pow2 = tex.width().is_power_of_two() && tex.height().is_power_of_two();
            let level = |d: i32| {
                debug_assert!(d as usize <= q);
                levels.get_unchecked(d as usize)
            };
            let (u, v) = (load(u), load(v));
            let la = [level(d1[0]), level(d1[1]), level(d1[2]), level(d1[3])];
            // Neighbouring pixels mostly share their levels.
            let ca = if same {
                bilinear4_v::<true>(la, s, pow2, inside_only, u, v)?
            } else {
                bilinear4_v::<false>(la, s, pow2, inside_only, u, v)?
            };
            let mut out = [[0f32; 4]; 4];
            if blend == 0 {
                for k in 0..4 {
                    out[k] = store(ca[k]);
                }
                return Some(out);
            }
            let lb = |k: usize| level(d1[k] + (blend >> k & 1));
            let lbs = [lb(0), lb(1), lb(2), lb(3)];
            let cb = if same && blend == 0xf {
                bilinear4_v::<true>(lbs, s, pow2, inside_only, u, v)?
            } else {
                bilinear4_v::<false>(lbs, s, pow2, inside_only, u, v)?
            };
            let fv = load(f);
            let fk = [
                _mm_shuffle_ps::<0x00>(fv, fv),
                _mm_shuffle_ps::<0x55>(fv, fv),
                _mm_shuffle_ps::<0xaa>(fv, fv),
                _mm_shuffle_ps::<0xff>(fv, fv),
            ];
            for k in 0..4 {
                out[k] = if blend >> k & 1 != 0 {
                    store(_mm_add_ps(
                        ca[k],
                        _mm_mul_ps(fk[k], _mm_sub_ps(cb[k], ca[k])),
                    ))
                } else {
                    store(ca[k])
                };
            }
            Some(out)
        }
    }

    /// The red channel of three bilinear lookups per lane on levels `l[k]`:
    /// at (u0, v0), (uu, v0) and (u0, vv), structure of arrays (one vector
    /// per tap, lane k in lane k); each exactly `sampler::bilinear`'s red.
    /// The taps share their rows or columns, so four coordinate vectors
    /// serve all three. The floats are read even where the levels have an
    /// 8-bit mirror: reading red from the mirror's bytes measured 6–9 %
    /// slower on the 100k bump scene. `None` as [`bilinear4_v`].
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    unsafe fn taps3_red<const UNIFORM: bool>(
        l: [&Level; 4],
        s: &Sampler,
        pow2: bool,
        (u0, uu): (__m128, __m128),
        (v0, vv): (__m128, __m128),
    ) -> Option<[__m128; 3]> {
        let l = if UNIFORM { [l[0]; 4] } else { l };
        // SAFETY: (the whole body) SSE2 intrinsics on the baseline; the texel
        // reads are in bounds as argued at the loads.
        unsafe {
            let (wi, hi) = sizes::<UNIFORM>(&l);
            let (wf, hf) = (_mm_cvtepi32_ps(wi), _mm_cvtepi32_ps(hi));
            let (half, one, zero) = (_mm_set1_ps(0.5), _mm_set1_ps(1.0), _mm_setzero_ps());
            let xs = |u: __m128| _mm_sub_ps(_mm_mul_ps(u, wf), half);
            let ys = |v: __m128| _mm_sub_ps(_mm_mul_ps(_mm_sub_ps(one, v), hf), half);
            let (x0, xu, y0, yv) = (xs(u0), xs(uu), ys(v0), ys(vv));
            if !(in_range(x0) && in_range(xu) && in_range(y0) && in_range(yv)) {
                return None;
            }
            let frac = |x: __m128, f: __m128| _mm_min_ps(_mm_max_ps(_mm_sub_ps(x, f), zero), one);
            let (f0, fu, g0, gv) = (floor(x0), floor(xu), floor(y0), floor(yv));
            let (a0, au, b0, bv) = (frac(x0, f0), frac(xu, fu), frac(y0, g0), frac(yv, gv));
            let (i0, i1) = pairs(Some(s.wrap_u), pow2, _mm_cvttps_epi32(f0), wi)?;
            let (k0, k1) = pairs(Some(s.wrap_u), pow2, _mm_cvttps_epi32(fu), wi)?;
            let (j0, j1) = pairs(Some(s.wrap_v), pow2, _mm_cvttps_epi32(g0), hi)?;
            let (m0, m1) = pairs(Some(s.wrap_v), pow2, _mm_cvttps_epi32(gv), hi)?;
            // Texel offsets j·w + i (exact in f32 below 2^24), then 16 bytes a
            // texel; red is the texel's first float.
            let row = |j: [i32; 4]| _mm_cvttps_epi32(_mm_mul_ps(_mm_cvtepi32_ps(load_i(j)), wf));
            let (r0, r1, q0, q1) = (row(j0), row(j1), row(m0), row(m1));
            let (i0, i1, k0, k1) = (load_i(i0), load_i(i1), load_i(k0), load_i(k1));
            let base = l.map(|l| l.texels.as_ptr() as *const u8);
            macro_rules! red {
                ($r:expr, $i:expr) => {{
                    let o = store_i(_mm_add_epi32($r, $i));
                    // SAFETY: the wrapped indices are in [0, width) ×
                    // [0, height) (in range as checked, masked by a
                    // power-of-two side, or `Wrap::index`), and each level
                    // holds width · height texels of 16 bytes.
                    let at = |k: usize| {
                        debug_assert!((o[k] as usize) < l[k].texels.len());
                        *(base[k].add(16 * o[k] as usize) as *const f32)
                    };
                    _mm_setr_ps(at(0), at(1), at(2), at(3))
                }};
            }
            let bil = |t: [__m128; 4], a: __m128, b: __m128| {
                let top = _mm_add_ps(t[0], _mm_mul_ps(a, _mm_sub_ps(t[1], t[0])));
                let bottom = _mm_add_ps(t[2], _mm_mul_ps(a, _mm_sub_ps(t[3], t[2])));
                _mm_add_ps(top, _mm_mul_ps(b, _mm_sub_ps(bottom, top)))
            };
            let h0 = bil(
                [red!(r0, i0), red!(r0, i1), red!(r1, i0), red!(r1, i1)],
                a0,
                b0,
            );
            let hu = bil(
                [red!(r0, k0), red!(r0, k1), red!(r1, k0), red!(r1, k1)],
                au,
                b0,
            );
            let hv = bil(
                [red!(q0, i0), red!(q0, i1), red!(q1, i0), red!(q1, i1)],
                a0,
                bv,
            );
            Some([h0, hu, hv])
        }
    }

    /// The red channel of `tex.sample4` at the three taps (u + 0, v + 0),
    /// (u + du, v + 0), (u + 0, v + dv) of each lane, all at the lane's λ,
    /// for the filters of [`trilinear4`]: levels and blends picked once for
    /// the three, the taps' lookups by [`taps3_red`]. `None` where a lane's
    /// coordinates leave the fast path's range. (Its first lines repeat
    /// [`trilinear4`]'s: moving the level lookups into [`picks`] measured
    /// 5 % slower in both kernels, so each looks its levels up itself.)
    #[inline(never)]
    pub(super) unsafe fn taps3_red4(
        tex: &super::super::Texture,
        s: &Sampler,
        u: [f32; 4],
        v: [f32; 4],
        (du, dv): (f32, f32),
        lambda: [f32; 4],
    ) -> Option<[[f32; 4]; 3]> {
        // SAFETY: (the whole body) SSE2 intrinsics on the baseline; level
        // indices are at most q (checked in debug builds).
        unsafe {
            let levels = &tex.levels;
            let q = levels.len() - 1;
            let Picks {
                d1,
                f,
                bmask,
                blend,
                same,
            } = picks(levels.len(), lambda);
            let pow2 = tex.width().is_power_of_two() && tex.height().is_power_of_two();
            let level = |d: i32| {
                debug_assert!(d as usize <= q);
                levels.get_unchecked(d as usize)
            };
            let zero = _mm_setzero_ps();
            let (u, v) = (load(u), load(v));
            let us = (_mm_add_ps(u, zero), _mm_add_ps(u, _mm_set1_ps(du)));
            let vs = (_mm_add_ps(v, zero), _mm_add_ps(v, _mm_set1_ps(dv)));
            let la = [level(d1[0]), level(d1[1]), level(d1[2]), level(d1[3])];
            let lb = |k: usize| level(d1[k] + (blend >> k & 1));
            let lbs = [lb(0), lb(1), lb(2), lb(3)];
            macro_rules! taps {
                ($l:expr, $uniform:expr) => {
                    if $uniform {
                        taps3_red::<true>($l, s, pow2, us, vs)?
                    } else {
                        taps3_red::<false>($l, s, pow2, us, vs)?
                    }
                };
            }
            let ca = taps!(la, same);
            if blend == 0 {
                return Some(ca.map(|c| store(c)));
            }
            let cb = taps!(lbs, same && blend == 0xf);
            // Blend lanes a + f·(b − a), the others a, bit for bit.
            Some([0, 1, 2].map(|t| {
                let mixed = _mm_add_ps(ca[t], _mm_mul_ps(f, _mm_sub_ps(cb[t], ca[t])));
                store(_mm_or_ps(
                    _mm_and_ps(bmask, mixed),
                    _mm_andnot_ps(bmask, ca[t]),
                ))
            }))
        }
    }

    /// `super::lod4`, or `None` where a lane's derivatives are not finite or
    /// its ρ is not a normal float (the scalar code handles those).
    #[inline(always)]
    pub(super) unsafe fn lod4(
        dudx: [f32; 4],
        dvdx: [f32; 4],
        dudy: [f32; 4],
        dvdy: [f32; 4],
        width: u32,
        height: u32,
        bias: f32,
    ) -> Option<[f32; 4]> {
        // SAFETY: (the whole body) SSE2 intrinsics on the baseline.
        unsafe {
            let (w, h) = (_mm_set1_ps(width as f32), _mm_set1_ps(height as f32));
            let xu = _mm_mul_ps(load(dudx), w);
            let xv = _mm_mul_ps(load(dvdx), h);
            let yu = _mm_mul_ps(load(dudy), w);
            let yv = _mm_mul_ps(load(dvdy), h);
            // Finite: x − x is 0 (not NaN) for all four of each.
            let fin = |a: __m128| _mm_movemask_ps(_mm_cmpeq_ps(_mm_sub_ps(a, a), _mm_setzero_ps()));
            if fin(xu) & fin(xv) & fin(yu) & fin(yv) != 0xf {
                return None;
            }
            // ρ² = max(x² + y²) in f32, as `sampler::lod` (f32::max and
            // maxps agree: nothing here is NaN, the squares of finite values
            // being finite or +∞).
            let sq = |a: __m128, b: __m128| _mm_add_ps(_mm_mul_ps(a, a), _mm_mul_ps(b, b));
            let rho = _mm_max_ps(sq(xu, xv), sq(yu, yv));
            // log2 as `sampler::log2` on normal floats.
            let bits = _mm_castps_si128(rho);
            let ex = _mm_srli_epi32(bits, 23);
            let normal = _mm_and_si128(
                _mm_cmpgt_epi32(ex, _mm_setzero_si128()),
                _mm_cmplt_epi32(ex, _mm_set1_epi32(255)),
            );
            if _mm_movemask_epi8(normal) != 0xffff {
                return None;
            }
            let m = _mm_castsi128_ps(_mm_or_si128(
                _mm_and_si128(bits, _mm_set1_epi32(0x007f_ffff)),
                _mm_set1_epi32(0x3f80_0000),
            ));
            let big = _mm_cmpgt_ps(m, _mm_set1_ps(SQRT2));
            // m · ½ where m > √2 (exact), and e + 1 there.
            let m = _mm_or_ps(
                _mm_and_ps(big, _mm_mul_ps(m, _mm_set1_ps(0.5))),
                _mm_andnot_ps(big, m),
            );
            let e = _mm_sub_epi32(
                _mm_sub_epi32(ex, _mm_set1_epi32(127)),
                _mm_castps_si128(big), // all ones = −1
            );
            let [c1, c3, c5, c7, c9] = LOG2_SERIES.map(|c| _mm_set1_ps(c));
            let one = _mm_set1_ps(1.0);
            let t = _mm_div_ps(_mm_sub_ps(m, one), _mm_add_ps(m, one));
            let t2 = _mm_mul_ps(t, t);
            let p = _mm_add_ps(c7, _mm_mul_ps(t2, c9));
            let p = _mm_add_ps(c5, _mm_mul_ps(t2, p));
            let p = _mm_add_ps(c3, _mm_mul_ps(t2, p));
            let p = _mm_mul_ps(t, _mm_add_ps(c1, _mm_mul_ps(t2, p)));
            let l = _mm_mul_ps(_mm_set1_ps(0.5), _mm_add_ps(_mm_cvtepi32_ps(e), p));
            let l = _mm_add_ps(l, _mm_set1_ps(bias));
            Some(store(l))
        }
    }
}

/// The AVX2 kernels: the SSE2 ones' operations, eight lanes a register.
///
/// # Safety
///
/// Every `unsafe fn` here asks one thing of its caller: the CPU has AVX2
/// (the callers are `#[target_feature(enable = "avx2")]` code reached only
/// on an [`Isa::Avx2`](crate::simd::isa::Isa) that was checked). Their
/// texel reads are in bounds as the SSE2 kernels' (see `sse2`).
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::super::sampler::{Sampler, Wrap};
    use super::super::{Level, Texture};
    use super::sse2::{self, Picks, RANGE};
    use std::arch::x86_64::*;

    #[inline(always)]
    unsafe fn store_i(v: __m256i) -> [i32; 8] {
        let mut a = [0i32; 8];
        // SAFETY: writes the eight ints of `a`.
        unsafe { _mm256_storeu_si256(a.as_mut_ptr() as *mut __m256i, v) };
        a
    }

    /// Two 8-bit texels as floats: the first four bytes of each half of
    /// `x` (a texel of a level's mirror, `Level::bytes`) as the eight
    /// channels b / 255, bit for bit `super::super::decode8`: h = b·65793
    /// (b in bytes 0–2 of its lane, one shuffle), exact in f32, then
    /// h·2^-24 + h·2^-48, two products exact and one rounded sum, no FMA
    /// (conventions §3).
    /// (With T = 1 the texel is the second four bytes of each half.)
    #[inline(always)]
    pub(super) unsafe fn decode8x2<const T: i8>(x: __m256i) -> __m256 {
        // SAFETY: AVX2 operations (the callers are AVX2 code).
        unsafe { decode_bytes(x, [4 * T, 4 * T + 1, 4 * T + 2, 4 * T + 3]) }
    }

    /// The 8-bit decode of conventions §3 of bytes `at[k]` of each 128-bit
    /// half of `x` into lane k of that half: byte b thrice and a zero in a
    /// 32-bit lane, so h = b·65793 (one shuffle); h in f32 (exact), then
    /// h·2^-24 + h·2^-48, two exact products and one rounded sum, no FMA —
    /// b / 255 bit for bit.
    #[inline(always)]
    pub(super) unsafe fn decode_bytes(x: __m256i, at: [i8; 4]) -> __m256 {
        // SAFETY: AVX2 operations (the callers are AVX2 code).
        unsafe {
            let z = -128i8; // 0x80: a zero byte
            let [a, b, c, d] = at;
            #[rustfmt::skip]
            let spread = _mm256_setr_epi8(
                a, a, a, z, b, b, b, z, c, c, c, z, d, d, d, z,
                a, a, a, z, b, b, b, z, c, c, c, z, d, d, d, z,
            );
            let h = _mm256_cvtepi32_ps(_mm256_shuffle_epi8(x, spread));
            _mm256_add_ps(
                _mm256_mul_ps(h, _mm256_set1_ps(sse2::DECODE_HI)),
                _mm256_mul_ps(h, _mm256_set1_ps(sse2::DECODE_LO)),
            )
        }
    }

    /// `sse2::floor`, eight lanes.
    #[inline(always)]
    pub(super) unsafe fn floor(x: __m256) -> __m256 {
        // SAFETY: AVX arithmetic (the callers are AVX2 code).
        unsafe {
            let t = _mm256_cvtepi32_ps(_mm256_cvttps_epi32(x));
            let up = _mm256_cmp_ps::<_CMP_GT_OQ>(t, x);
            let f = _mm256_sub_ps(t, _mm256_and_ps(up, _mm256_set1_ps(1.0)));
            let sign = _mm256_set1_ps(-0.0);
            _mm256_or_ps(_mm256_andnot_ps(sign, f), _mm256_and_ps(sign, x))
        }
    }

    /// `sse2::in_range`, eight lanes.
    #[inline(always)]
    pub(super) unsafe fn in_range(x: __m256) -> bool {
        // SAFETY: AVX arithmetic (the callers are AVX2 code).
        unsafe {
            let abs = _mm256_andnot_ps(_mm256_set1_ps(-0.0), x);
            _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(abs, _mm256_set1_ps(RANGE))) == 0xff
        }
    }

    /// `sse2::pairs`, eight lanes (sides `size`, a power of two each when
    /// `pow2`).
    #[inline(always)]
    pub(super) unsafe fn pairs(
        w: Option<Wrap>,
        pow2: bool,
        i0: __m256i,
        size: __m256i,
    ) -> Option<(__m256i, __m256i)> {
        // SAFETY: AVX2 integer operations (the callers are AVX2 code).
        unsafe {
            let i1 = _mm256_add_epi32(i0, _mm256_set1_epi32(1));
            let inside = _mm256_and_si256(
                _mm256_cmpgt_epi32(i0, _mm256_set1_epi32(-1)),
                _mm256_cmpgt_epi32(size, i1),
            );
            if _mm256_movemask_epi8(inside) == -1 {
                // Every mode returns an in-range index unchanged.
                return Some((i0, i1));
            }
            // No wrap (a cube face): the caller takes the texels elsewhere.
            let w = w?;
            if w == Wrap::Repeat && pow2 {
                let m = _mm256_sub_epi32(size, _mm256_set1_epi32(1));
                return Some((_mm256_and_si256(i0, m), _mm256_and_si256(i1, m)));
            }
            let half = |v: __m256i| (_mm256_castsi256_si128(v), _mm256_extracti128_si256::<1>(v));
            let ((i0l, i0h), (sl, sh)) = (half(i0), half(size));
            let (al, bl) = sse2::pairs_general(w, i0l, sl);
            let (ah, bh) = sse2::pairs_general(w, i0h, sh);
            let join = |l: [i32; 4], h: [i32; 4]| {
                _mm256_setr_epi32(l[0], l[1], l[2], l[3], h[0], h[1], h[2], h[3])
            };
            Some((join(al, ah), join(bl, bh)))
        }
    }

    /// The sides of the eight lookups' levels: lookup k on `la[k]`, k + 4
    /// on `lb[k]` (`la[0]` and `lb[0]` alone when `uniform`).
    #[inline(always)]
    unsafe fn sides(la: &[&Level; 4], lb: &[&Level; 4], uniform: bool) -> (__m256i, __m256i) {
        // SAFETY: AVX2 set operations (the callers are AVX2 code).
        unsafe {
            if uniform {
                let (a, b) = (la[0], lb[0]);
                (
                    _mm256_setr_m128i(
                        _mm_set1_epi32(a.width as i32),
                        _mm_set1_epi32(b.width as i32),
                    ),
                    _mm256_setr_m128i(
                        _mm_set1_epi32(a.height as i32),
                        _mm_set1_epi32(b.height as i32),
                    ),
                )
            } else {
                let side = |f: fn(&Level) -> u32| {
                    let g = |l: &Level| f(l) as i32;
                    _mm256_setr_epi32(
                        g(la[0]),
                        g(la[1]),
                        g(la[2]),
                        g(la[3]),
                        g(lb[0]),
                        g(lb[1]),
                        g(lb[2]),
                        g(lb[3]),
                    )
                };
                (side(|l| l.width), side(|l| l.height))
            }
        }
    }

    /// `sse2::trilinear4` in AVX2: where a lane blends two levels, the
    /// eight bilinear lookups (level a of the four lanes, then their level
    /// b) are computed as one eight-lane vector each step, and lane k's
    /// texels of both levels are lerped together in one register (level a
    /// in the low half, b in the high half) — the SSE2 code's operations,
    /// so the same bits. Groups without a blend take the SSE2 kernel.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn trilinear4(
        tex: &Texture,
        s: &Sampler,
        inside_only: bool,
        u: [f32; 4],
        v: [f32; 4],
        lambda: [f32; 4],
    ) -> Option<[[f32; 4]; 4]> {
        // SAFETY: (the whole body) AVX2 intrinsics in AVX2 code; level indices
        // are at most q (checked in debug builds); the texel reads are in
        // bounds as argued at the loads.
        unsafe {
            let levels = &tex.levels;
            let q = levels.len() - 1;
            let Picks {
                d1, f, blend, same, ..
            } = sse2::picks(levels.len(), lambda);
            if blend == 0 {
                return sse2::trilinear4(tex, s, inside_only, u, v, lambda);
            }
            let pow2 = tex.width().is_power_of_two() && tex.height().is_power_of_two();
            let level = |d: i32| -> &Level {
                debug_assert!(d as usize <= q);
                levels.get_unchecked(d as usize)
            };
            let la = [level(d1[0]), level(d1[1]), level(d1[2]), level(d1[3])];
            let lb = |k: usize| level(d1[k] + (blend >> k & 1));
            let lb = [lb(0), lb(1), lb(2), lb(3)];
            let (wi, hi) = sides(&la, &lb, same && blend == 0xf);
            let u = _mm_loadu_ps(u.as_ptr());
            let v = _mm_loadu_ps(v.as_ptr());
            let (u, v) = (_mm256_setr_m128(u, u), _mm256_setr_m128(v, v));
            let wf = _mm256_cvtepi32_ps(wi);
            let half = _mm256_set1_ps(0.5);
            let x = _mm256_sub_ps(_mm256_mul_ps(u, wf), half);
            let y = _mm256_sub_ps(
                _mm256_mul_ps(
                    _mm256_sub_ps(_mm256_set1_ps(1.0), v),
                    _mm256_cvtepi32_ps(hi),
                ),
                half,
            );
            if !(in_range(x) && in_range(y)) {
                return None;
            }
            let (fx, fy) = (floor(x), floor(y));
            let zero = _mm256_setzero_ps();
            let one = _mm256_set1_ps(1.0);
            let a = _mm256_min_ps(_mm256_max_ps(_mm256_sub_ps(x, fx), zero), one);
            let b = _mm256_min_ps(_mm256_max_ps(_mm256_sub_ps(y, fy), zero), one);
            let (wu, wv) = if inside_only {
                (None, None)
            } else {
                (Some(s.wrap_u), Some(s.wrap_v))
            };
            let (i0, i1) = pairs(wu, pow2, _mm256_cvttps_epi32(fx), wi)?;
            let (j0, j1) = pairs(wv, pow2, _mm256_cvttps_epi32(fy), hi)?;
            let row = |j: __m256i| _mm256_cvttps_epi32(_mm256_mul_ps(_mm256_cvtepi32_ps(j), wf));
            let (r0, r1) = (row(j0), row(j1));
            // Both levels of every lane 8-bit: read the mirrors, 4 bytes a
            // texel, decoded to the same floats (conventions §3).
            let bytes = la.iter().chain(&lb).all(|l| l.bytes.is_some());
            // Every i1 = i0 + 1 (no wrap between them): a row's two texels
            // are adjacent, and one 16-byte read of the mirror holds both.
            let one_i = _mm256_set1_epi32(1);
            let adjacent =
                _mm256_movemask_epi8(_mm256_cmpeq_epi32(i1, _mm256_add_epi32(i0, one_i))) == -1;
            let idx = |r: __m256i, i: __m256i| _mm256_add_epi32(r, i);
            let (o00, o10, o01, o11) = (idx(r0, i0), idx(r0, i1), idx(r1, i0), idx(r1, i1));
            let fv = f;
            // One lane's four texels of both levels (`$bytes`: from the
            // mirrors; `$adj`: a row's two from one read), then its lerps.
            macro_rules! lane {
                ($k:literal, $m:literal, $bytes:literal, $adj:literal, $o:expr, $p:expr) => {{
                    let (o00, o10, o01, o11) = $o;
                    let (ta, tb): (*const u8, *const u8) = ($p.0[$k], $p.1[$k]);
                    // SAFETY: the wrapped indices of lookups k (level a)
                    // and k + 4 (level b) are in [0, width) × [0, height)
                    // of their levels (in range as checked, masked by a
                    // power-of-two side, or `Wrap::index`), and each level
                    // holds width · height texels of 16 bytes, or with
                    // `$bytes` a mirror of width · height + 3 texels of 4
                    // bytes (so 16 bytes from any of its texels).
                    let at = |o: &[i32; 8]| {
                        if $bytes {
                            debug_assert!((o[$k] as usize) < 4 * la[$k].texels.len());
                            debug_assert!((o[$k + 4] as usize) < 4 * lb[$k].texels.len());
                            _mm256_loadu2_m128i(
                                tb.add(o[$k + 4] as usize) as *const __m128i,
                                ta.add(o[$k] as usize) as *const __m128i,
                            )
                        } else {
                            debug_assert!((o[$k] as usize) < 16 * la[$k].texels.len());
                            debug_assert!((o[$k + 4] as usize) < 16 * lb[$k].texels.len());
                            _mm256_castps_si256(_mm256_loadu2_m128(
                                tb.add(o[$k + 4] as usize) as *const f32,
                                ta.add(o[$k] as usize) as *const f32,
                            ))
                        }
                    };
                    let (t00, t10, t01, t11) = if !$bytes {
                        let f = |o: &[i32; 8]| _mm256_castsi256_ps(at(o));
                        (f(&o00), f(&o10), f(&o01), f(&o11))
                    } else if $adj {
                        let (x0, x1) = (at(&o00), at(&o01));
                        (
                            decode8x2::<0>(x0),
                            decode8x2::<1>(x0),
                            decode8x2::<0>(x1),
                            decode8x2::<1>(x1),
                        )
                    } else {
                        let f = |o: &[i32; 8]| decode8x2::<0>(at(o));
                        (f(&o00), f(&o10), f(&o01), f(&o11))
                    };
                    let (ak, bk) = (_mm256_shuffle_ps::<$m>(a, a), _mm256_shuffle_ps::<$m>(b, b));
                    let top = _mm256_add_ps(t00, _mm256_mul_ps(ak, _mm256_sub_ps(t10, t00)));
                    let bottom = _mm256_add_ps(t01, _mm256_mul_ps(ak, _mm256_sub_ps(t11, t01)));
                    let c = _mm256_add_ps(top, _mm256_mul_ps(bk, _mm256_sub_ps(bottom, top)));
                    let (ca, cb) = (_mm256_castps256_ps128(c), _mm256_extractf128_ps::<1>(c));
                    let c = if blend >> $k & 1 != 0 {
                        let fk = _mm_shuffle_ps::<$m>(fv, fv);
                        _mm_add_ps(ca, _mm_mul_ps(fk, _mm_sub_ps(cb, ca)))
                    } else {
                        ca
                    };
                    let mut out = [0f32; 4];
                    _mm_storeu_ps(out.as_mut_ptr(), c);
                    out
                }};
            }
            // Byte offsets: 4 bytes a texel in a mirror, 16 in the floats.
            macro_rules! lanes {
                ($bytes:literal, $adj:literal) => {{
                    let off = |o: __m256i| {
                        if $bytes {
                            store_i(_mm256_slli_epi32::<2>(o))
                        } else {
                            store_i(_mm256_slli_epi32::<4>(o))
                        }
                    };
                    let o = (off(o00), off(o10), off(o01), off(o11));
                    macro_rules! base {
                        ($l:expr) => {
                            match &$l.bytes {
                                Some(b) if $bytes => b.as_ptr() as *const u8,
                                _ => $l.texels.as_ptr() as *const u8,
                            }
                        };
                    }
                    let p = (
                        [base!(la[0]), base!(la[1]), base!(la[2]), base!(la[3])],
                        [base!(lb[0]), base!(lb[1]), base!(lb[2]), base!(lb[3])],
                    );
                    Some([
                        lane!(0, 0x00, $bytes, $adj, o, p),
                        lane!(1, 0x55, $bytes, $adj, o, p),
                        lane!(2, 0xaa, $bytes, $adj, o, p),
                        lane!(3, 0xff, $bytes, $adj, o, p),
                    ])
                }};
            }
            match (bytes, adjacent) {
                (true, true) => lanes!(true, true),
                (true, false) => lanes!(true, false),
                (false, _) => lanes!(false, false),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::ColorSpace;
    use crate::texture::{TexCoord, Wrap};

    /// A small xorshift generator: the tests need many inputs, not quality.
    pub(super) struct Rng(pub(super) u64);
    impl Rng {
        pub(super) fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
        pub(super) fn unit(&mut self) -> f32 {
            (self.next() >> 40) as f32 / (1u64 << 24) as f32
        }
        /// Mostly ordinary values, sometimes the awkward ones.
        pub(super) fn coord(&mut self, span: f32) -> f32 {
            match self.next() % 64 {
                0 => f32::NAN,
                1 => f32::INFINITY,
                2 => -1e30,
                3 => 0.0,
                4 => -0.0,
                5 => 1.0,
                6 => 3e6,
                _ => (self.unit() - 0.5) * span,
            }
        }
    }

    fn texture(w: u32, h: u32, rng: &mut Rng) -> Texture {
        let data: Vec<f32> = (0..w * h * 4).map(|_| rng.unit()).collect();
        Texture::from_rgba_f32(w, h, &data).unwrap()
    }

    /// A random chain whose level k is 8-bit (every channel b / 255, so
    /// with a mirror, `Level::bytes`) where `eight(k)`, else random floats.
    pub(super) fn texture8(
        w: u32,
        h: u32,
        rng: &mut Rng,
        eight: impl Fn(usize) -> bool,
    ) -> Texture {
        let levels: Vec<Vec<f32>> = (0..crate::texture::mip::level_count(w, h))
            .map(|k| {
                let n = (w >> k).max(1) * (h >> k).max(1) * 4;
                (0..n)
                    .map(|_| {
                        if eight(k) {
                            (rng.next() >> 56) as u8 as f32 / 255.0
                        } else {
                            rng.unit()
                        }
                    })
                    .collect()
            })
            .collect();
        let t = Texture::from_levels_rgba_f32(w, h, &levels).unwrap();
        for (k, l) in t.all_levels().iter().enumerate() {
            assert_eq!(l.bytes().is_some(), eight(k), "level {k} of {w}x{h}");
        }
        t
    }

    /// The textures the lookups are tested on: random floats, all levels
    /// 8-bit, and mixed chains (8-bit level 0 over float levels; every
    /// other level 8-bit).
    fn textures(w: u32, h: u32, rng: &mut Rng) -> Vec<Texture> {
        vec![
            texture(w, h, rng),
            texture8(w, h, rng, |_| true),
            texture8(w, h, rng, |k| k == 0),
            texture8(w, h, rng, |k| k % 2 == 1),
        ]
    }

    /// The mirror's decode, b·65793 then h·2^-24 + h·2^-48, is b / 255
    /// for all 256 bytes, in scalar f32 and in the AVX2 kernel's
    /// `decode8x2`; and a level has a mirror exactly when it is 8-bit.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_8_bit_decode_is_b_over_255_for_every_byte() {
        use crate::texture::decode8;
        for b in 0..=255u8 {
            let h = (b as u32 * 65793) as f32;
            assert_eq!(h as u32, b as u32 | (b as u32) << 8 | (b as u32) << 16);
            let d = h * sse2::DECODE_HI + h * sse2::DECODE_LO;
            assert_eq!(d.to_bits(), (b as f32 / 255.0).to_bits(), "byte {b}");
            assert_eq!(decode8(b).to_bits(), d.to_bits());
        }
        if Isa::Avx2.supported() {
            for b in (0..256).step_by(8) {
                let x: [u8; 32] = std::array::from_fn(|i| (b + i % 4 + 4 * (i / 16)) as u8);
                let mut out = [0f32; 8];
                // SAFETY: the CPU has AVX2 (checked); reads and writes
                // local arrays.
                unsafe { avx2_decode(&x, &mut out) };
                for (i, o) in out.iter().enumerate() {
                    let byte = (b + i) as u8;
                    assert_eq!(o.to_bits(), decode8(byte).to_bits(), "byte {byte}");
                }
            }
        } else {
            eprintln!("skipped: no AVX2");
        }
        let one = |c: f32| Texture::from_rgba_f32(1, 1, &[c, 0.0, 0.0, 1.0]).unwrap();
        let has = |c: f32| one(c).level(0).unwrap().bytes().is_some();
        assert!(has(0.0) && has(1.0) && has(128.0 / 255.0));
        for c in [-0.0, 0.5, 1.0 + f32::EPSILON, -1.0 / 255.0, f32::NAN, 2.0] {
            assert!(!has(c), "{c}");
        }
        let next = f32::from_bits((100.0f32 / 255.0).to_bits() + 1);
        assert!(!has(next));
        // Level 1 of an 8-bit image under the box filter is 8-bit only
        // where the averages are: here 0 and 2/255 average to 1/255.
        let t = Texture::from_rgba8(2, 1, &[0, 0, 0, 255, 2, 2, 2, 255], ColorSpace::Linear);
        let t = t.unwrap();
        assert!(t.level(0).unwrap().bytes().is_some());
        assert!(t.level(1).unwrap().bytes().is_some());
        assert_eq!(
            t.level(0).unwrap().bytes().unwrap(),
            &[[0, 0, 0, 255], [2, 2, 2, 255]]
        );
    }

    /// `avx2::decode8x2` of the 32 bytes of `x` into `out`.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn avx2_decode(x: &[u8; 32], out: &mut [f32; 8]) {
        // SAFETY: the caller checked AVX2; 32 bytes read, 8 floats written.
        unsafe {
            let v = std::arch::x86_64::_mm256_loadu_si256(x.as_ptr() as *const _);
            std::arch::x86_64::_mm256_storeu_ps(out.as_mut_ptr(), avx2::decode8x2::<0>(v));
            let mut second = [0f32; 8];
            let w = std::arch::x86_64::_mm256_bslli_epi128::<4>(v);
            std::arch::x86_64::_mm256_storeu_ps(second.as_mut_ptr(), avx2::decode8x2::<1>(w));
            assert_eq!(out.map(f32::to_bits), second.map(f32::to_bits));
        }
    }

    /// Every instruction set of [`Isa::available`] (says so where the CPU
    /// lacks AVX2, whose kernels then go untested).
    pub(super) fn every_isa() -> Vec<Supported> {
        if !Isa::Avx2.supported() {
            eprintln!("skipped: no AVX2");
        }
        Supported::available()
    }

    fn bits(c: [[f32; 4]; 4]) -> [[u32; 4]; 4] {
        c.map(|c| c.map(f32::to_bits))
    }

    #[test]
    fn sample4_is_the_scalar_lookup_bit_for_bit() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let wraps = [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror];
        let isas = every_isa();
        let (mut lanes, mut inside) = (0, 0);
        for (w, h) in [(64, 64), (32, 64), (3, 7), (31, 55), (1, 1), (128, 2)] {
            for tex in textures(w, h, &mut rng) {
                for min in MinFilter::EVERY {
                    for mag in [MagFilter::Nearest, MagFilter::Linear] {
                        for (wu, wv) in [(0, 0), (1, 1), (2, 2), (0, 1), (2, 0)] {
                            let s = Sampler {
                                mag,
                                min,
                                wrap_u: wraps[wu],
                                wrap_v: wraps[wv],
                                ..Sampler::default()
                            };
                            for _ in 0..300 {
                                // Nearby coordinates (as in a run) or scattered.
                                let span = if rng.next() % 2 == 0 { 1.0 } else { 40.0 };
                                let u = std::array::from_fn(|_| rng.coord(span));
                                let v = std::array::from_fn(|_| rng.coord(span));
                                let lambda = std::array::from_fn(|_| match rng.next() % 16 {
                                    0 => f32::NAN,
                                    1 => f32::INFINITY,
                                    2 => f32::NEG_INFINITY,
                                    3 => 0.0,
                                    _ => (rng.unit() - 0.3) * 12.0,
                                });
                                let slow: [[f32; 4]; 4] = std::array::from_fn(|k| {
                                    tex.sample(s, Vec2::new(u[k], v[k]), lambda[k])
                                });
                                for &isa in &isas {
                                    let fast = tex.sample4_on(isa, &s, u, v, lambda);
                                    assert_eq!(
                                        bits(fast),
                                        bits(slow),
                                        "{isa} {w}x{h} {s:?} u {u:?} v {v:?} λ {lambda:?}"
                                    );
                                    // A cube face's lookups: the same where
                                    // every footprint is inside its levels.
                                    if let Some(c) = tex.sample4_inside_on(isa, &s, u, v, lambda) {
                                        assert_eq!(
                                        bits(c),
                                        bits(slow),
                                        "inside {isa} {w}x{h} {s:?} u {u:?} v {v:?} λ {lambda:?}"
                                    );
                                        inside += 1;
                                    }
                                }
                                lanes += 4;
                            }
                        }
                    }
                }
            }
        }
        assert_eq!(lanes, 6 * 4 * 8 * 2 * 5 * 300 * 4);
        assert!(inside > 0, "{inside} inside groups");
    }

    /// [`Texture::sample4_inside`] (cube faces) where it answers: the
    /// scalar lookups; and it answers where every footprint is inside.
    #[test]
    fn inside_lookups_are_the_scalar_lookup_bit_for_bit() {
        let mut rng = Rng(0x5151_2727_abab_0303);
        let isas = every_isa();
        let (mut groups, mut inside) = (0, 0);
        for (w, h) in [(64, 64), (32, 64), (31, 55), (128, 2)] {
            for tex in textures(w, h, &mut rng) {
                for min in [
                    MinFilter::LinearMipmapLinear,
                    MinFilter::Anisotropic,
                    MinFilter::Linear,
                ] {
                    let s = Sampler {
                        min,
                        ..Sampler::default()
                    };
                    for _ in 0..3000 {
                        let c = rng.unit();
                        let u = std::array::from_fn(|_| c * 0.9 + 0.05 + (rng.unit() - 0.5) * 0.1);
                        let c = rng.unit();
                        let v = std::array::from_fn(|_| c * 0.9 + 0.05 + (rng.unit() - 0.5) * 0.1);
                        let l0 = (rng.unit() - 0.3) * 6.0;
                        let lambda = std::array::from_fn(|_| match rng.next() % 8 {
                            0 => (rng.unit() - 0.3) * 6.0,
                            1 => f32::NAN,
                            _ => l0,
                        });
                        let slow: [[f32; 4]; 4] = std::array::from_fn(|k| {
                            tex.sample(s, Vec2::new(u[k], v[k]), lambda[k])
                        });
                        for &isa in &isas {
                            if let Some(c) = tex.sample4_inside_on(isa, &s, u, v, lambda) {
                                assert_eq!(
                                    bits(c),
                                    bits(slow),
                                    "{isa} {w}x{h} {s:?} u {u:?} v {v:?} λ {lambda:?}"
                                );
                                inside += 1;
                            }
                        }
                        groups += isas.len();
                    }
                }
            }
        }
        assert!(inside * 4 > groups, "{inside} of {groups} groups inside");
    }

    #[test]
    fn three_red_taps_are_three_scalar_lookups_bit_for_bit() {
        let mut rng = Rng(0x7a95_0000_1111_2222);
        let isas = every_isa();
        let mut groups = 0;
        for (w, h) in [(64, 64), (32, 16), (3, 7), (1, 1)] {
            for tex in textures(w, h, &mut rng) {
                let (du, dv) = (1.0 / w as f32, 1.0 / h as f32);
                for (wu, wv) in [(Wrap::Repeat, Wrap::Repeat), (Wrap::Clamp, Wrap::Mirror)] {
                    for min in [MinFilter::LinearMipmapLinear, MinFilter::Linear] {
                        let s = Sampler {
                            min,
                            wrap_u: wu,
                            wrap_v: wv,
                            ..Sampler::default()
                        };
                        for _ in 0..2000 {
                            let span = if rng.next() % 2 == 0 { 1.0 } else { 40.0 };
                            let u = std::array::from_fn(|_| rng.coord(span));
                            let v = std::array::from_fn(|_| rng.coord(span));
                            // Mostly one λ for the group (neighbouring pixels).
                            let l0 = (rng.unit() - 0.3) * 10.0;
                            let lambda = std::array::from_fn(|_| match rng.next() % 8 {
                                0 => (rng.unit() - 0.3) * 10.0,
                                1 => f32::NAN,
                                _ => l0,
                            });
                            for &isa in &isas {
                                let fast =
                                    tex.sample4_taps3_red_on(isa, &s, u, v, (du, dv), lambda);
                                for k in 0..4 {
                                    let uv = Vec2::new(u[k], v[k]);
                                    let d = [Vec2::ZERO, Vec2::new(du, 0.0), Vec2::new(0.0, dv)];
                                    for t in 0..3 {
                                        let slow = tex.sample(s, uv + d[t], lambda[k])[0];
                                        assert_eq!(
                                            fast[t][k].to_bits(),
                                            slow.to_bits(),
                                            "{isa} {w}x{h} {s:?} tap {t} lane {k}: {} vs {slow}",
                                            fast[t][k]
                                        );
                                    }
                                }
                            }
                            groups += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(groups, 4 * 4 * 2 * 2 * 2000);
    }

    #[test]
    fn lod4_is_the_scalar_lod_bit_for_bit() {
        let mut rng = Rng(0x1234_5678_9abc_def1);
        for (w, h) in [(1024, 1024), (3, 7), (1, 1), (4096, 16)] {
            for _ in 0..20_000 {
                let d = |rng: &mut Rng| -> [f32; 4] {
                    std::array::from_fn(|_| match rng.next() % 40 {
                        0 => f32::NAN,
                        1 => f32::INFINITY,
                        2 => 0.0,
                        3 => 1e-30,
                        4 => 1e30,
                        _ => (rng.unit() - 0.5) * 2f32.powi((rng.next() % 24) as i32 - 16),
                    })
                };
                let (a, b, c, e) = (d(&mut rng), d(&mut rng), d(&mut rng), d(&mut rng));
                let bias = (rng.unit() - 0.5) * 4.0;
                let fast = lod4((a, b), (c, e), w, h, bias);
                for k in 0..4 {
                    let tc = TexCoord {
                        uv: Vec2::ZERO,
                        duv_dx: Vec2::new(a[k], b[k]),
                        duv_dy: Vec2::new(c[k], e[k]),
                    };
                    let slow = sampler::lod(&tc, w, h, bias);
                    assert!(
                        fast[k].to_bits() == slow.to_bits() || (fast[k].is_nan() && slow.is_nan()),
                        "{w}x{h} lane {k}: {} vs {slow}",
                        fast[k]
                    );
                }
            }
        }
    }

    #[test]
    fn log2_is_close_and_exact_on_powers_of_two() {
        for e in -149..128 {
            let x = if e >= -126 {
                f32::from_bits(((e + 127) as u32) << 23)
            } else {
                f32::from_bits(1 << (e + 149))
            };
            assert_eq!(sampler::log2(x), e as f32, "2^{e}");
        }
        let mut rng = Rng(42);
        let mut worst = 0f64; // in ulps
        for _ in 0..1_000_000 {
            let x = f32::from_bits((rng.next() as u32) & 0x7fff_ffff);
            if !x.is_finite() || x == 0.0 {
                continue;
            }
            // In units of the last place of the result (at least 2^-24,
            // the ulp of 1: near x = 1 the result is tiny).
            let exact = (x as f64).log2();
            let ulp = (exact.abs().max(1.0) as f32).to_bits();
            let ulp = (f32::from_bits(ulp + 1) - f32::from_bits(ulp)) as f64;
            worst = worst.max((sampler::log2(x) as f64 - exact).abs() / ulp);
        }
        assert!(worst <= 1.25, "worst error {worst} ulp");
        assert_eq!(sampler::log2(0.0), f32::NEG_INFINITY);
        assert_eq!(sampler::log2(f32::INFINITY), f32::INFINITY);
        assert!(sampler::log2(-1.0).is_nan() && sampler::log2(f32::NAN).is_nan());
    }
}
