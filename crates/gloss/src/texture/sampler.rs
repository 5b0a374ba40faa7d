//! Sampling policy and lookups: wrap modes, magnification and minification
//! filters, the level of detail (conventions §6, §8; OpenGL 4.5 §8.14).
//!
//! **Input**: a [`Texture`], a `Copy` [`Sampler`] and either (u, v) with a
//! level of detail λ ([`Texture::sample`]) or a [`TexCoord`] carrying its
//! screen derivatives ([`Texture::sample_tc`], which computes λ by [`lod`]).
//! **Output**: linear RGBA, a convex combination of texels of at most two
//! levels (so never outside the range of the texels).
//!
//! **Semantics** (exactly OpenGL's, on texel indices):
//! - texel coordinates of a level of size w×h: x = u·w, y = (1 − v)·h (v is
//!   up, rows are stored top first, conventions §6);
//! - nearest: texel (⌊x⌋, ⌊y⌋); linear: i0 = ⌊x − ½⌋, α = frac(x − ½) (same
//!   for j, β), the bilinear blend of (i0, j0) … (i0+1, j0+1);
//! - wrap applies to each integer index separately, per axis ([`Wrap`]);
//! - λ ≤ 0 (or NaN) → the magnification filter on level 0; λ > 0 → the
//!   minification filter (conventions §8: the switch-over is c = 0 for every filter
//!   pair; GL's c = ½ for mag LINEAR with min NEAREST_MIPMAP_* is not used).
//!   `*_MIPMAP_NEAREST` uses level ⌈λ + ½⌉ − 1 (0 for λ ≤ ½, the last level
//!   q past q + ½); `*_MIPMAP_LINEAR` blends levels ⌊λ⌋ and ⌊λ⌋ + 1 by
//!   frac(λ), or takes level q alone when λ ≥ q.
//!
//! **Invariants**: no allocation, no panic for any input (NaN or infinite
//! coordinates give some texel of the texture; indices are clamped to ±2^40
//! before wrapping).
//!
//! **Anisotropic and EWA** ([`MinFilter::Anisotropic`], [`MinFilter::Ewa`],
//! bounded by [`Sampler::max_anisotropy`]) need the footprint's shape, not
//! only λ: they are exact only through [`Texture::sample_tc`] (see
//! [`super::aniso`] for the rules). Through [`Texture::sample`], which knows
//! λ alone, the footprint is taken as isotropic and both are trilinear at λ
//! (what the anisotropic rule gives for N = 1). In both entry points λ ≤ 0
//! (or NaN) stays the magnification filter.

use glam::Vec2;

use super::{Level, Texture};

/// Wrap mode of one axis, applied to integer texel indices (GL 4.5 table 8.20).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Wrap {
    /// i mod size.
    Repeat,
    /// Clamp to edge: clamp(i, 0, size − 1).
    Clamp,
    /// Mirrored repeat (GL MIRRORED_REPEAT): (size − 1) − mirror((i mod 2·size) − size),
    /// mirror(a) = a for a ≥ 0, −(1 + a) otherwise.
    Mirror,
}

impl Wrap {
    /// The texel index in [0, size) that integer index `i` stands for.
    #[inline]
    pub fn index(self, i: i64, size: u32) -> u32 {
        let s = size.max(1) as i64;
        // Fast paths, exactly the general rule's values: an index already in
        // range is itself in every mode (mirror: (s − 1) − (s − 1 − i) = i),
        // and repeat on a power-of-two side is a mask (two's complement
        // i & (s − 1) = i mod s, negative i included). They spare the
        // integer division, most of a bilinear lookup's time.
        if (i as u64) < s as u64 {
            return i as u32;
        }
        let r = match self {
            Wrap::Repeat if s & (s - 1) == 0 => i & (s - 1),
            Wrap::Repeat => i.rem_euclid(s),
            Wrap::Clamp => i.clamp(0, s - 1),
            Wrap::Mirror => {
                let a = i.rem_euclid(2 * s) - s;
                let m = if a >= 0 { a } else { -(1 + a) };
                (s - 1) - m
            }
        };
        r as u32
    }
}

/// Magnification filter (λ ≤ 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MagFilter {
    /// The texel under the point.
    Nearest,
    /// Bilinear between the four nearest texels.
    Linear,
}

/// Minification filter (λ > 0): the six of OpenGL, then anisotropic and EWA.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MinFilter {
    /// Nearest texel of level 0.
    Nearest,
    /// Bilinear on level 0.
    Linear,
    /// Nearest texel of the nearest level.
    NearestMipmapNearest,
    /// Bilinear on the nearest level.
    LinearMipmapNearest,
    /// Nearest texel of the two nearest levels, blended by frac(λ).
    NearestMipmapLinear,
    /// Trilinear: bilinear on the two nearest levels, blended by frac(λ).
    LinearMipmapLinear,
    /// EXT_texture_filter_anisotropic: N ≤ [`Sampler::max_anisotropy`]
    /// trilinear probes along the footprint's major axis (conventions §8).
    Anisotropic,
    /// Elliptical weighted average (Heckbert 1989, pbrt's `MIPMap::EWA`):
    /// Gaussian weights over the texels of the footprint ellipse, its
    /// eccentricity clamped to [`Sampler::max_anisotropy`] (conventions §8).
    Ewa,
}

impl MinFilter {
    /// All six, in OpenGL's order.
    pub const ALL: [MinFilter; 6] = [
        MinFilter::Nearest,
        MinFilter::Linear,
        MinFilter::NearestMipmapNearest,
        MinFilter::LinearMipmapNearest,
        MinFilter::NearestMipmapLinear,
        MinFilter::LinearMipmapLinear,
    ];
    /// All eight: OpenGL's six, then [`MinFilter::Anisotropic`] and
    /// [`MinFilter::Ewa`].
    pub const EVERY: [MinFilter; 8] = [
        MinFilter::Nearest,
        MinFilter::Linear,
        MinFilter::NearestMipmapNearest,
        MinFilter::LinearMipmapNearest,
        MinFilter::NearestMipmapLinear,
        MinFilter::LinearMipmapLinear,
        MinFilter::Anisotropic,
        MinFilter::Ewa,
    ];
}

/// The sampling policy of one lookup: small and `Copy`, apart from the
/// texture storage (conventions §6, §8). The default is trilinear with
/// bilinear magnification, repeat on both axes.
///
/// ```
/// use gloss::{MagFilter, MinFilter, Sampler, TexCoord, Texture, Wrap};
/// use glam::Vec2;
///
/// // 2×1: a black texel, then a white one.
/// let tex = Texture::from_rgba_f32(2, 1, &[0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0])?;
/// let nearest = Sampler { mag: MagFilter::Nearest, min: MinFilter::Nearest, ..Sampler::default() };
/// // u = 1.25 repeats to 0.25, the black texel; clamped, it stays on the white one.
/// assert_eq!(tex.sample(nearest, Vec2::new(1.25, 0.5), 0.0)[0], 0.0);
/// let clamped = Sampler { wrap_u: Wrap::Clamp, ..nearest };
/// assert_eq!(tex.sample(clamped, Vec2::new(1.25, 0.5), 0.0)[0], 1.0);
/// // Bilinear, halfway between the two texel centres.
/// assert_eq!(tex.sample(Sampler::default(), Vec2::new(0.5, 0.5), 0.0)[0], 0.5);
/// // With derivatives: one pixel steps over both texels (ρ = 2, λ = 1), the 1×1 level.
/// let tc = TexCoord { uv: Vec2::new(0.5, 0.5), duv_dx: Vec2::new(1.0, 0.0), duv_dy: Vec2::ZERO };
/// assert_eq!(tex.sample_tc(Sampler::default(), &tc)[0], 0.5);
/// # Ok::<(), gloss::Error>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampler {
    /// The filter for λ ≤ 0.
    pub mag: MagFilter,
    /// The filter for λ > 0.
    pub min: MinFilter,
    /// Wrap mode along u (texel columns).
    pub wrap_u: Wrap,
    /// Wrap mode along v (texel rows).
    pub wrap_v: Wrap,
    /// Added to λ = log2 ρ by [`Texture::sample_tc`] and the renderer
    /// (conventions §8); [`Texture::sample`] takes λ as given.
    pub lod_bias: f32,
    /// Largest footprint elongation (major/minor axis) that
    /// [`MinFilter::Anisotropic`] and [`MinFilter::Ewa`] honour; a longer
    /// footprint is treated as this elongated (more blur, bounded cost).
    /// Values below 1 or NaN act as 1, above [`Sampler::MAX_ANISOTROPY`] as
    /// that. Ignored by the other filters.
    pub max_anisotropy: f32,
}

impl Sampler {
    /// Upper bound of [`Sampler::max_anisotropy`] (the probe count and the
    /// EWA ellipse are bounded by it).
    pub const MAX_ANISOTROPY: f32 = 64.0;
}

impl Default for Sampler {
    /// Trilinear, bilinear magnification, repeat on both axes, no bias,
    /// a maximum anisotropy of 16 (used only by anisotropic and EWA).
    fn default() -> Sampler {
        Sampler {
            mag: MagFilter::Linear,
            min: MinFilter::LinearMipmapLinear,
            wrap_u: Wrap::Repeat,
            wrap_v: Wrap::Repeat,
            lod_bias: 0.0,
            max_anisotropy: 16.0,
        }
    }
}

/// A texture coordinate with its screen-space derivatives (so the level of detail is computed where the lookup happens).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TexCoord {
    /// Texture coordinates (u right, v up; conventions §6).
    pub uv: Vec2,
    /// (∂u/∂x, ∂v/∂x): change per pixel to the right.
    pub duv_dx: Vec2,
    /// (∂u/∂y, ∂v/∂y): change per pixel down.
    pub duv_dy: Vec2,
}

/// Level of detail λ = log2 ρ + bias for a `width × height` level 0, with
/// ρ = max(|(∂u/∂x·W, ∂v/∂x·H)|, |(∂u/∂y·W, ∂v/∂y·H)|) (conventions §8, GL 4.5
/// eq. 8.7 with the exact norm). Zero derivatives give −∞ (magnification).
///
/// Computed as ½·[`log2`]\(ρ²) with ρ² = max(x² + y²) in f32, no square
/// root: the rounding of ρ² moves λ by under 10⁻⁷, 1:1 and 2:1 mappings
/// still give λ = 0 and 1 exactly, and [`super::lod4`] does the same
/// operations four lanes at a time. A ρ² past f32's range (ρ above 1.8·10¹⁹
/// texels a pixel) is ∞ and λ = ∞, the last level; below it (ρ under
/// 10⁻¹⁹·⁵) λ is −∞ or far below 0, magnification — the same choices ρ
/// itself gives.
pub fn lod(tc: &TexCoord, width: u32, height: u32, bias: f32) -> f32 {
    let (rx, ry) = scale_factors_sq(tc, width, height);
    0.5 * log2(rx.max(ry)) + bias
}

/// The footprint's scale factors along screen x and y in texels of a
/// `width × height` level 0, squared: |(∂u/∂x·W, ∂v/∂x·H)|² and
/// |(∂u/∂y·W, ∂v/∂y·H)|², the ρ² candidates of [`lod`].
#[inline]
pub fn scale_factors_sq(tc: &TexCoord, width: u32, height: u32) -> (f32, f32) {
    let (w, h) = (width as f32, height as f32);
    let sq = |x: f32, y: f32| x * x + y * y;
    (
        sq(tc.duv_dx.x * w, tc.duv_dx.y * h),
        sq(tc.duv_dy.x * w, tc.duv_dy.y * h),
    )
}

/// 2/ln 2 and its quotients by 3, 5, 7, 9: the series
/// log2 m = (2/ln 2)·atanh t = (2/ln 2)(t + t³/3 + t⁵/5 + t⁷/7 + t⁹/9 + …).
pub(super) const LOG2_SERIES: [f32; 5] = {
    let c = 2.0 / std::f64::consts::LN_2;
    [
        c as f32,
        (c / 3.0) as f32,
        (c / 5.0) as f32,
        (c / 7.0) as f32,
        (c / 9.0) as f32,
    ]
};

/// √2 in f32: [`log2`] halves mantissas above it.
pub(super) const SQRT2: f32 = std::f32::consts::SQRT_2;

/// log₂ x for the level of detail, in plain f32 operations (no libm, no
/// FMA), so that the four-lane path ([`super::quad`]) computes the same bits
/// for every lane on every machine: x = 2^e · m with m in [√½, √2),
/// t = (m − 1)/(m + 1) (|t| ≤ 0.172), log₂ x = e + t·(c₁ + t²(c₃ + t²(c₅ +
/// t²(c₇ + t² c₉)))) with cₖ = 2/(k ln 2). Powers of two are exact (t = 0),
/// so a 1:1 mapping is λ = 0 and 2:1 is λ = 1 exactly; elsewhere within
/// 1.11 units in the last place of max(|log₂ x|, 1) (measured on 10⁶ random
/// floats: below 1.4·10⁻⁷ for |λ| < 1, 2.2·10⁻⁶ at λ = 16; far inside the
/// 1/64 a conformance check allows).
/// Subnormals are scaled first; 0 → −∞, ∞ → ∞, negative or NaN → NaN.
#[inline]
pub fn log2(x: f32) -> f32 {
    if x.is_nan() || x <= 0.0 {
        return if x == 0.0 {
            f32::NEG_INFINITY
        } else {
            f32::NAN
        };
    }
    if x == f32::INFINITY {
        return x;
    }
    let (x, bias) = if x < f32::MIN_POSITIVE {
        (x * 8_388_608.0, -23)
    } else {
        (x, 0)
    };
    let bits = x.to_bits();
    let e = ((bits >> 23) as i32) - 127 + bias;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    let (m, e) = if m > SQRT2 { (m * 0.5, e + 1) } else { (m, e) };
    e as f32 + log2_series(m)
}

/// log₂ m for m in [√½, √2] by the series of [`log2`].
#[inline(always)]
pub(super) fn log2_series(m: f32) -> f32 {
    let [c1, c3, c5, c7, c9] = LOG2_SERIES;
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    t * (c1 + t2 * (c3 + t2 * (c5 + t2 * (c7 + t2 * c9))))
}

/// ⌊x⌋ exactly as `f32::floor`, without its libm call (the x86-64
/// baseline has no `roundss`): below 2^23 in magnitude through a truncating
/// integer conversion, then one step down for negative non-integers; the
/// sign of zero is x's (⌊−0⌋ = −0, and ⌊x⌋ for x in [0, 1) is +0, that of
/// negative x is ≤ −1). Larger, infinite and NaN x are their own floor.
#[inline]
pub(super) fn floor_f32(x: f32) -> f32 {
    const BIG: f32 = 8_388_608.0; // 2^23: every f32 at or above it is an integer
    if x.abs() < BIG {
        let t = x as i32 as f32;
        let f = if t > x { t - 1.0 } else { t };
        f.copysign(x)
    } else {
        x
    }
}

/// The index of an already floored x, clamped to ±2^40 (NaN → 0).
#[inline]
fn floored_index(fl: f32) -> i64 {
    const LIM: f32 = (1u64 << 40) as f32;
    if fl.is_nan() {
        0
    } else {
        fl.clamp(-LIM, LIM) as i64
    }
}

/// ⌊x⌋ as an integer index, clamped to ±2^40 (NaN → 0) so wrapping is defined.
#[inline]
pub(super) fn floor_index(x: f32) -> i64 {
    floored_index(floor_f32(x))
}

/// GL nearest on one level: texel (⌊u·w⌋, ⌊(1 − v)·h⌋), wrapped.
#[inline]
pub(super) fn nearest(l: &Level, s: &Sampler, uv: Vec2) -> [f32; 4] {
    let (i, j) = nearest_index(l, s, uv);
    l.texel(i, j)
}

/// The texel (column, row) [`nearest`] reads.
#[inline(always)]
pub(super) fn nearest_index(l: &Level, s: &Sampler, uv: Vec2) -> (u32, u32) {
    let x = uv.x * l.width as f32;
    let y = (1.0 - uv.y) * l.height as f32;
    (
        s.wrap_u.index(floor_index(x), l.width),
        s.wrap_v.index(floor_index(y), l.height),
    )
}

/// The four texels [`bilinear`] reads and its two blend weights:
/// columns (i0, i1), rows (j0, j1), wrapped, and α, β.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct BilinearTaps {
    pub(super) i: (u32, u32),
    pub(super) j: (u32, u32),
    pub(super) a: f32,
    pub(super) b: f32,
}

/// [`BilinearTaps`] of `uv` on level `l`: around (x − ½, y − ½).
#[inline(always)]
pub(super) fn bilinear_taps(l: &Level, s: &Sampler, uv: Vec2) -> BilinearTaps {
    let x = uv.x * l.width as f32 - 0.5;
    let y = (1.0 - uv.y) * l.height as f32 - 0.5;
    let (fx, fy) = (floor_f32(x), floor_f32(y));
    let (i0, j0) = (floored_index(fx), floored_index(fy));
    // α, β = frac of the texel coordinates (0 for non-finite input).
    BilinearTaps {
        i: pair(s.wrap_u, i0, l.width),
        j: pair(s.wrap_v, j0, l.height),
        a: frac_of(x, fx),
        b: frac_of(y, fy),
    }
}

/// GL linear on one level: the bilinear blend around (x − ½, y − ½).
/// Always inlined: the trilinear path schedules its two levels together.
#[inline(always)]
pub(super) fn bilinear(l: &Level, s: &Sampler, uv: Vec2) -> [f32; 4] {
    let BilinearTaps {
        i: (i0w, i1w),
        j: (j0w, j1w),
        a,
        b,
    } = bilinear_taps(l, s, uv);
    let (t00, t10) = (texel(l, i0w, j0w), texel(l, i1w, j0w));
    let (t01, t11) = (texel(l, i0w, j1w), texel(l, i1w, j1w));
    let mut out = [0f32; 4];
    for c in 0..4 {
        // τ = (1−α)(1−β)τ00 + α(1−β)τ10 + (1−α)βτ01 + αβτ11, evaluated as
        // two lerps along u then one along v (equal texels give that texel
        // exactly, and the result never leaves their range).
        let top = lerp(t00[c], t10[c], a);
        let bottom = lerp(t01[c], t11[c], a);
        out[c] = lerp(top, bottom, b);
    }
    out
}

/// Texel (i, j) of a level, for indices that a [`Wrap`] returned for its
/// sides (so in range).
#[inline(always)]
fn texel(l: &Level, i: u32, j: u32) -> [f32; 4] {
    debug_assert!(i < l.width && j < l.height);
    let k = j as usize * l.width as usize + i as usize;
    // SAFETY: Wrap::index returns values in [0, size) for size ≥ 1 (every
    // arm: the in-range fast path, the mask of a power of two, rem_euclid,
    // clamp to [0, size − 1], mirror in [0, size − 1]); i < width, j < height
    // and the level holds width · height texels (Level's invariant), so
    // k < texels.len().
    unsafe { *l.texels.get_unchecked(k) }
}

/// The wrapped indices of i0 and i0 + 1. For repeat the second follows from
/// the first ((i0 + 1) mod s = (i0 mod s + 1) mod s; i0 is within ±2^40, so
/// i0 + 1 never saturates), sparing a second wrap.
#[inline]
pub(super) fn pair(w: Wrap, i0: i64, size: u32) -> (u32, u32) {
    let a = w.index(i0, size);
    let b = match w {
        Wrap::Repeat => {
            if a + 1 >= size.max(1) {
                0
            } else {
                a + 1
            }
        }
        _ => w.index(i0.saturating_add(1), size),
    };
    (a, b)
}

/// x + f·(y − x): (1 − f)·x + f·y, exact when x = y.
#[inline]
fn lerp(x: f32, y: f32, f: f32) -> f32 {
    x + f * (y - x)
}

/// frac(x) = x − ⌊x⌋ given fl = ⌊x⌋, in [0, 1]; 0 for non-finite x.
#[inline]
pub(super) fn frac_of(x: f32, fl: f32) -> f32 {
    if x.is_finite() {
        // In [0, 1); a huge x has no fraction left.
        (x - fl).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// x + f·(y − x) per channel ([`lerp`] four times).
#[inline(always)]
pub(super) fn lerp4(a: [f32; 4], b: [f32; 4], f: f32) -> [f32; 4] {
    let mut out = [0f32; 4];
    for c in 0..4 {
        out[c] = lerp(a[c], b[c], f);
    }
    out
}

/// The two levels a λ in (0, q) falls between and their blend:
/// d1 = ⌊λ⌋, d2 = min(d1 + 1, q), f = λ − d1 (conventions §8). ⌊λ⌋ < q ≤ 16
/// fits a u32 exactly.
#[inline(always)]
pub(super) fn level_blend(lambda: f32, q: usize) -> (usize, usize, f32) {
    let d1 = (floor_f32(lambda) as u32 as usize).min(q);
    (d1, (d1 + 1).min(q), lambda - d1 as f32)
}

/// What one lookup at λ reads (conventions §8): level `a` alone, or levels
/// `a` and `b` blended by `f`; `linear` for bilinear texels, else nearest.
/// The one statement of the mip rule: the scalar lookup, the four-lane
/// kernels and the cube maps all take their levels from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct LevelPick {
    pub(super) a: usize,
    pub(super) b: usize,
    pub(super) f: f32,
    pub(super) blend: bool,
    pub(super) linear: bool,
}

impl LevelPick {
    /// The pick of sampler `s` at `lambda` on a chain whose last level is
    /// `q`: λ ≤ 0 (or NaN) the magnification filter on level 0; above, the
    /// minification filter (anisotropic and EWA as trilinear).
    #[inline(always)]
    pub(super) fn of(s: &Sampler, q: usize, lambda: f32) -> LevelPick {
        let one = |a: usize, linear: bool| LevelPick {
            a,
            b: a,
            f: 0.0,
            blend: false,
            linear,
        };
        if lambda.is_nan() || lambda <= 0.0 {
            return one(0, s.mag == MagFilter::Linear);
        }
        match s.min {
            MinFilter::Nearest => one(0, false),
            MinFilter::Linear => one(0, true),
            MinFilter::NearestMipmapNearest => one(nearest_level(lambda, q), false),
            MinFilter::LinearMipmapNearest => one(nearest_level(lambda, q), true),
            MinFilter::NearestMipmapLinear
            | MinFilter::LinearMipmapLinear
            | MinFilter::Anisotropic
            | MinFilter::Ewa => {
                let linear = s.min != MinFilter::NearestMipmapLinear;
                if lambda >= q as f32 {
                    // Past the last level: level q alone.
                    one(q, linear)
                } else {
                    let (a, b, f) = level_blend(lambda, q);
                    LevelPick {
                        a,
                        b,
                        f,
                        blend: true,
                        linear,
                    }
                }
            }
        }
    }
}

/// Level for `*_MIPMAP_NEAREST`: 0 for λ ≤ ½, ⌈λ + ½⌉ − 1 up to q + ½, then q.
#[inline]
pub fn nearest_level(lambda: f32, q: usize) -> usize {
    if lambda.is_nan() || lambda <= 0.5 {
        0
    } else if lambda <= q as f32 + 0.5 {
        ((lambda + 0.5).ceil() as usize).saturating_sub(1).min(q)
    } else {
        q
    }
}

impl Texture {
    /// One lookup at `uv` with level of detail `lambda` (already including
    /// any bias: the sampler's `lod_bias` is applied by
    /// [`Texture::sample_tc`], not here).
    pub fn sample(&self, sampler: Sampler, uv: Vec2, lambda: f32) -> [f32; 4] {
        self.sample_inline(&sampler, uv, lambda)
    }

    /// [`Texture::sample`], inlined into [`Texture::sample_tc`].
    #[inline(always)]
    pub(super) fn sample_inline(&self, s: &Sampler, uv: Vec2, lambda: f32) -> [f32; 4] {
        let p = LevelPick::of(s, self.levels.len() - 1, lambda);
        let one = |k: usize| {
            if p.linear {
                bilinear(&self.levels[k], s, uv)
            } else {
                nearest(&self.levels[k], s, uv)
            }
        };
        if p.blend {
            lerp4(one(p.a), one(p.b), p.f)
        } else {
            one(p.a)
        }
    }

    /// Trilinear at `lambda` clamped to [0, q] (no magnification switch):
    /// the probe of the anisotropic filter.
    #[inline]
    pub(super) fn trilinear(&self, s: &Sampler, uv: Vec2, lambda: f32) -> [f32; 4] {
        let q = self.levels.len() - 1;
        if lambda.is_nan() || lambda <= 0.0 {
            bilinear(&self.levels[0], s, uv)
        } else if lambda >= q as f32 {
            bilinear(&self.levels[q], s, uv)
        } else {
            let (d1, d2, f) = level_blend(lambda, q);
            lerp4(
                bilinear(&self.levels[d1], s, uv),
                bilinear(&self.levels[d2], s, uv),
                f,
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_modes_on_indices() {
        // size 4: repeat, clamp-to-edge and GL mirrored repeat.
        let idx = [-5i64, -4, -1, 0, 3, 4, 7, 8];
        let rep: Vec<u32> = idx.iter().map(|&i| Wrap::Repeat.index(i, 4)).collect();
        let cla: Vec<u32> = idx.iter().map(|&i| Wrap::Clamp.index(i, 4)).collect();
        let mir: Vec<u32> = idx.iter().map(|&i| Wrap::Mirror.index(i, 4)).collect();
        assert_eq!(rep, [3, 0, 3, 0, 3, 0, 3, 0]);
        assert_eq!(cla, [0, 0, 0, 0, 3, 3, 3, 3]);
        // … 3 2 1 0 | 0 1 2 3 | 3 2 1 0 | 0 …
        assert_eq!(mir, [3, 3, 0, 0, 3, 3, 0, 0]);
        assert_eq!(Wrap::Mirror.index(-2, 4), 1);
        assert_eq!(Wrap::Mirror.index(5, 4), 2);
    }

    #[test]
    fn nearest_level_rule() {
        // ⌈λ + ½⌉ − 1 for λ > ½, clamped to q.
        assert_eq!(nearest_level(0.3, 5), 0);
        assert_eq!(nearest_level(0.5, 5), 0);
        assert_eq!(nearest_level(0.51, 5), 1);
        assert_eq!(nearest_level(1.5, 5), 1);
        assert_eq!(nearest_level(1.51, 5), 2);
        assert_eq!(nearest_level(9.0, 5), 5);
        assert_eq!(nearest_level(f32::NAN, 5), 0);
    }

    #[test]
    fn lod_of_known_derivatives() {
        let tc = TexCoord {
            uv: Vec2::ZERO,
            duv_dx: Vec2::new(4.0 / 64.0, 0.0),
            duv_dy: Vec2::new(0.0, 2.0 / 64.0),
        };
        assert_eq!(lod(&tc, 64, 64, 0.0), 2.0);
        assert_eq!(lod(&tc, 64, 64, -0.5), 1.5);
        assert_eq!(lod(&TexCoord::default(), 64, 64, 0.0), f32::NEG_INFINITY);
    }

    #[test]
    fn no_panic_on_non_finite_input() {
        let t = Texture::from_rgba_f32(3, 2, &[0.5; 24]).unwrap();
        for min in MinFilter::ALL {
            let s = Sampler {
                min,
                ..Sampler::default()
            };
            for uv in [
                Vec2::splat(f32::NAN),
                Vec2::splat(f32::INFINITY),
                Vec2::splat(-1e30),
            ] {
                for l in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 3.0, 0.7] {
                    let c = t.sample(s, uv, l);
                    assert!(c.iter().all(|v| (*v - 0.5).abs() < 1e-6), "{c:?}");
                }
            }
        }
    }
}
