//! Anisotropic and EWA minification (conventions §8, issue 3 item 5).
//!
//! **Input**: a [`Texture`], a [`Sampler`] and a [`TexCoord`] whose λ (from
//! [`super::lod`], bias included) is finite and > 0: [`Texture::sample_tc`]
//! handles magnification and non-finite λ before calling here.
//! **Output**: linear RGBA, a convex combination of texels (never outside
//! their range), deterministic, no allocation, no NaN for finite texels.
//!
//! **The footprint.** With level 0 of W × H texels, the pixel's two screen
//! steps in texels of level 0 are a = (∂u/∂x·W, ∂v/∂x·H) and
//! b = (∂u/∂y·W, ∂v/∂y·H) (v up; the sign of the v component does not
//! matter to either rule). The ratio bound r_max is
//! [`Sampler::max_anisotropy`] clamped to [1, [`Sampler::MAX_ANISOTROPY`]]
//! (NaN → 1).
//!
//! **Anisotropic** (EXT_texture_filter_anisotropic's probes, with the
//! level rule of Mesa's llvmpipe): P_x = |a|, P_y = |b| (the norm of
//! [`super::lod`]), P_max = max(P_x, P_y), d the uv step of the longer one.
//! The elongation is e = P_max²/|a × b| (length over the width across the
//! major axis of the footprint parallelogram: EXT's P_max/P_min when the
//! axes are perpendicular, larger when they are skewed), clamped to
//! [1, r_max]; area 0 (parallel or zero steps) gives r_max. N = ⌈e⌉
//! probes (an e within 1e-4 above an integer does not add one), each a
//! trilinear lookup (bilinear on the levels, λ clamped to [0, q]) at
//! λ' = log2(P_max/e) + bias, at
//! uv + ((i + ½)/N − ½)·d, i = 0 … N−1, averaged with equal weights.
//! So the probes cover the major axis evenly and each one filters the
//! footprint's width P_max/e (its true width unless e was clamped).
//! EXT itself takes λ' = log2(P_max/N): with N = ⌈e⌉ that drops a whole
//! level as soon as e exceeds 1 (a visible step on a receding plane);
//! P_max/e is continuous in the footprint, and it is EXT's level whenever
//! the axes are perpendicular and e is an integer. For an isotropic footprint (e = 1) this is trilinear at λ,
//! bit for bit; in general λ' ≤ λ, and λ' ≥ λ − log2 r_max.
//!
//! **EWA** (Heckbert 1989; pbrt-v3 `MIPMap::EWA`): the ellipse with
//! conjugate semi-axes a and b. Let a be the longer. If |b|·r_max < |a| the
//! minor axis is grown, b ← b·|a|/(|b|·r_max), so the eccentricity is at most
//! r_max (a wider, cheaper filter rather than aliasing). The level is chosen
//! from the minor axis: ℓ = max(0, log2|b| + bias), and levels ⌊ℓ⌋, ⌊ℓ⌋ + 1
//! are blended by frac(ℓ). On level k (w × h) the axes are rescaled to its
//! texels, a_k = (a.x·w/W, a.y·h/H) (likewise b_k), and the implicit ellipse
//! is A s² + B s t + C t² < F with A = a_y² + b_y² + 1, B = −2(a_x a_y +
//! b_x b_y), C = a_x² + b_x² + 1, F = AC − B²/4 (the +1 adds a one-texel
//! reconstruction disc, so even a tiny footprint covers a texel). Every texel
//! whose centre (s, t) relative to the lookup point lies inside gets the
//! weight e^(−α r²) − e^(−α), r² = (A s² + B s t + C t²)/F, α = 2, from a
//! fixed 128-entry table; wrap applies to each texel index; the result is the
//! weighted mean. A 1 × 1 level is its texel. The texel box is bounded by
//! ±[`EWA_MAX_HALF_EXTENT`] per axis, which only a footprint already at the
//! last levels of a very non-square texture can reach.

use glam::Vec2;

use super::sampler::floor_index;
use super::sampler::{lod, MinFilter};
use super::{Level, Sampler, TexCoord, Texture};

impl Texture {
    /// One lookup with λ from the coordinate's derivatives: λ = log2 ρ +
    /// `sampler.lod_bias`, ρ the longer screen step in texels of level 0
    /// (conventions §8). λ ≤ 0 (or NaN) is the magnification filter; above
    /// it, anisotropic and EWA use the whole footprint, the others λ alone.
    pub fn sample_tc(&self, sampler: Sampler, tc: &TexCoord) -> [f32; 4] {
        let lambda = lod(tc, self.width(), self.height(), sampler.lod_bias);
        if lambda.is_nan() || lambda <= 0.0 || lambda == f32::INFINITY {
            // Magnification, or an unbounded footprint (the last level).
            return self.sample_inline(&sampler, tc.uv, lambda);
        }
        match sampler.min {
            MinFilter::Anisotropic => anisotropic(self, &sampler, tc),
            MinFilter::Ewa => ewa(self, &sampler, tc),
            _ => self.sample_inline(&sampler, tc.uv, lambda),
        }
    }
}

/// Largest half-extent in texels (per axis) of the texel box EWA visits.
pub const EWA_MAX_HALF_EXTENT: f32 = 128.0;

/// Size of the Gaussian weight table.
const LUT_SIZE: usize = 128;
/// Gaussian falloff α of the EWA weights (pbrt's value).
const ALPHA: f32 = 2.0;

/// weight[i] = e^(−α r²) − e^(−α) at r² = i/(LUT_SIZE − 1), built at compile
/// time (e^(−x) by its Taylor series in f64, far below f32 rounding).
static WEIGHTS: [f32; LUT_SIZE] = build_weights();

const fn exp_neg(x: f64) -> f64 {
    // e^(−x) for x in [0, 2] by its Taylor series (40 terms: error < 1e-30).
    let mut sum = 1.0;
    let mut term = 1.0;
    let mut n = 1;
    while n < 40 {
        term = term * (-x) / n as f64;
        sum += term;
        n += 1;
    }
    sum
}

const fn build_weights() -> [f32; LUT_SIZE] {
    let mut w = [0f32; LUT_SIZE];
    let tail = exp_neg(ALPHA as f64);
    let mut i = 0;
    while i < LUT_SIZE {
        let r2 = i as f64 / (LUT_SIZE - 1) as f64;
        w[i] = (exp_neg(ALPHA as f64 * r2) - tail) as f32;
        i += 1;
    }
    w
}

/// r_max: the sampler's bound, clamped to [1, MAX_ANISOTROPY], NaN → 1.
#[inline]
fn max_ratio(s: &Sampler) -> f32 {
    let r = s.max_anisotropy;
    if r.is_nan() {
        1.0
    } else {
        r.clamp(1.0, Sampler::MAX_ANISOTROPY)
    }
}

/// The two screen steps in texels of level 0: (a, b).
#[inline]
fn axes_texels(t: &Texture, tc: &TexCoord) -> (Vec2, Vec2) {
    let scale = Vec2::new(t.width() as f32, t.height() as f32);
    (tc.duv_dx * scale, tc.duv_dy * scale)
}

/// What [`anisotropic`] does with a footprint: `count` trilinear probes
/// at `lambda`, spaced along `major` (the longer screen step in (u, v));
/// `None` where the footprint is unbounded (the last level alone).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnisoPlan {
    /// The probes, ⌈ratio⌉ (1: one trilinear lookup at the centre).
    pub count: u32,
    /// The footprint's elongation, clamped to the sampler's bound.
    pub ratio: f32,
    /// λ′ of each probe.
    pub lambda: f32,
    /// The major axis in (u, v) per pixel.
    pub major: Vec2,
}

impl AnisoPlan {
    /// Where probe `i` looks: uv + major·((i + ½)/n − ½).
    #[inline]
    pub fn probe(&self, uv: Vec2, i: u32) -> Vec2 {
        let n = self.count as f32;
        uv + self.major * ((i as f32 + 0.5) / n - 0.5)
    }
}

/// The [`AnisoPlan`] of `tc` on `t` (module docs). λ of the caller is
/// finite and > 0, so P_max is finite and > 0.
#[inline]
pub fn aniso_plan(t: &Texture, s: &Sampler, tc: &TexCoord) -> Option<AnisoPlan> {
    let (a, b) = axes_texels(t, tc);
    let (px, py) = (crate::math::hypot(a.x, a.y), crate::math::hypot(b.x, b.y));
    // Lengths may overflow to ∞ on huge finite derivatives: then the last level.
    if !(px.is_finite() && py.is_finite()) {
        return None;
    }
    let (p_max, major) = if px >= py {
        (px, tc.duv_dx)
    } else {
        (py, tc.duv_dy)
    };
    // Elongation P_max²/|a × b| (the footprint parallelogram's length over its
    // width across the major axis), clamped to r_max; parallel or zero steps
    // (area 0) give r_max.
    let area = a.perp_dot(b).abs();
    let r_max = max_ratio(s);
    let ratio = if area > 0.0 {
        (p_max * (p_max / area)).clamp(1.0, r_max)
    } else {
        r_max
    };
    let ratio = if ratio.is_nan() { r_max } else { ratio };
    // ⌈ratio⌉ probes; a ratio within 1e-4 above an integer (rounding noise
    // on an isotropic footprint) does not add a probe.
    let n = (ratio - 1e-4).ceil().clamp(1.0, r_max.ceil());
    // Each probe filters the footprint's width P_max/ratio (≥ P_min).
    // λ' = log2(P_max/ratio) + bias as (½·log2 P_max² + bias) − log2 ratio,
    // P_max² exactly as [`super::lod`] computes ρ² (so ratio 1 is lod's λ).
    let sq = |v: Vec2| v.x * v.x + v.y * v.y;
    let lambda =
        (0.5 * super::sampler::log2(sq(a).max(sq(b))) + s.lod_bias) - super::sampler::log2(ratio);
    Some(AnisoPlan {
        count: n as u32,
        ratio,
        lambda,
        major,
    })
}

/// EXT_texture_filter_anisotropic (module docs): the probes of
/// [`aniso_plan`], averaged. λ of the caller is finite and > 0.
pub fn anisotropic(t: &Texture, s: &Sampler, tc: &TexCoord) -> [f32; 4] {
    let Some(plan) = aniso_plan(t, s, tc) else {
        return t.trilinear(s, tc.uv, f32::INFINITY);
    };
    if plan.count <= 1 {
        return t.trilinear(s, tc.uv, plan.lambda);
    }
    let mut acc = [0f32; 4];
    for i in 0..plan.count {
        let c = t.trilinear(s, plan.probe(tc.uv, i), plan.lambda);
        for k in 0..4 {
            acc[k] += c[k];
        }
    }
    let inv = 1.0 / plan.count as f32;
    acc.map(|v| v * inv)
}

/// What [`ewa`] does with a footprint: the ellipse of level-0 texel axes
/// `a` (major) and `b` (minor, grown to |a|/r_max at most that thin), on
/// level ⌊ℓ⌋ and the next, blended by frac(ℓ) (ℓ = log2 |b| + bias ≥ 0);
/// `None` where the footprint is unbounded (the last level alone).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EwaPlan {
    /// The ellipse's axes in level-0 texels.
    pub a: Vec2,
    pub b: Vec2,
    /// ℓ, the level of the minor axis.
    pub ell: f32,
}

/// The [`EwaPlan`] of `tc` on `t`.
#[inline]
pub fn ewa_plan(t: &Texture, s: &Sampler, tc: &TexCoord) -> Option<EwaPlan> {
    let (a0, b0) = axes_texels(t, tc);
    let (a, mut b) = if a0.length_squared() >= b0.length_squared() {
        (a0, b0)
    } else {
        (b0, a0)
    };
    let major = a.length();
    let mut minor = b.length();
    if !(major.is_finite() && minor.is_finite()) {
        return None;
    }
    let r_max = max_ratio(s);
    if minor * r_max < major {
        // Grow the minor axis to |a|/r_max. A zero minor axis (parallel or
        // zero screen step) has no direction: take a's perpendicular.
        let want = major / r_max;
        b = if minor > 0.0 {
            b * (want / minor)
        } else {
            a.perp() * (1.0 / r_max)
        };
        minor = want;
    }
    // The two axes may still be parallel (b along a): the +1 disc keeps the
    // ellipse non-degenerate. Swap a/b no further: the form below is symmetric.
    let ell = (super::sampler::log2(minor) + s.lod_bias).max(0.0);
    Some(EwaPlan { a, b, ell })
}

/// The levels an [`EwaPlan`] reads on a chain whose last level is `q`:
/// (first, second, blend f); f = 0 reads the first alone.
#[inline]
pub fn ewa_levels(ell: f32, q: usize) -> (usize, usize, f32) {
    if ell >= q as f32 {
        return (q, q, 0.0);
    }
    let k0 = ell.floor() as usize;
    (k0, (k0 + 1).min(q), ell - k0 as f32)
}

/// Elliptical weighted average (module docs) by its [`EwaPlan`]. λ of the
/// caller is finite and > 0.
pub fn ewa(t: &Texture, s: &Sampler, tc: &TexCoord) -> [f32; 4] {
    let Some(EwaPlan { a, b, ell }) = ewa_plan(t, s, tc) else {
        return t.trilinear(s, tc.uv, f32::INFINITY);
    };
    let (k0, k1, f) = ewa_levels(ell, t.levels() - 1);
    let c0 = ewa_level(t, k0, s, tc.uv, a, b);
    if f <= 0.0 {
        return c0;
    }
    let c1 = ewa_level(t, k1, s, tc.uv, a, b);
    let mut out = [0f32; 4];
    for k in 0..4 {
        out[k] = c0[k] + f * (c1[k] - c0[k]);
    }
    out
}

/// EWA on level k with level-0 texel axes a, b (module docs).
fn ewa_level(t: &Texture, k: usize, s: &Sampler, uv: Vec2, a: Vec2, b: Vec2) -> [f32; 4] {
    let l: &Level = &t.all_levels()[k];
    if l.width() == 1 && l.height() == 1 {
        return l.texel(0, 0);
    }
    let (w, h) = (l.width() as f32, l.height() as f32);
    // Level-k texel axes; t (rows) grows downwards, so v flips sign.
    let sc = Vec2::new(w / t.width() as f32, -h / t.height() as f32);
    let (a, b) = (a * sc, b * sc);
    // Lookup point in texel coordinates of level k (texel centres at +½).
    let cx = uv.x * w - 0.5;
    let cy = (1.0 - uv.y) * h - 0.5;
    let mut ca = a.y * a.y + b.y * b.y + 1.0;
    let mut cb = -2.0 * (a.x * a.y + b.x * b.y);
    let mut cc = a.x * a.x + b.x * b.x + 1.0;
    let f = ca * cc - cb * cb * 0.25;
    if !(f.is_finite() && f > 0.0 && cx.is_finite() && cy.is_finite()) {
        return super::sampler::bilinear(l, s, uv);
    }
    let inv_f = 1.0 / f;
    ca *= inv_f;
    cb *= inv_f;
    cc *= inv_f;
    // Bounding box of the ellipse A s² + B s t + C t² = 1: half-extents
    // √(4C/det) and √(4A/det), det = 4AC − B² (> 0 since F > 0).
    let det = 4.0 * ca * cc - cb * cb;
    let hx = (4.0 * cc / det).sqrt().min(EWA_MAX_HALF_EXTENT);
    let hy = (4.0 * ca / det).sqrt().min(EWA_MAX_HALF_EXTENT);
    if !(hx.is_finite() && hy.is_finite()) {
        return super::sampler::bilinear(l, s, uv);
    }
    let (s0, s1) = (floor_index((cx - hx).ceil()), floor_index(cx + hx));
    let (t0, t1) = (floor_index((cy - hy).ceil()), floor_index(cy + hy));
    let mut acc = [0f32; 4];
    let mut wsum = 0f32;
    for it in t0..=t1 {
        let tt = it as f32 - cy;
        let j = s.wrap_v.index(it, l.height());
        for is in s0..=s1 {
            let ss = is as f32 - cx;
            let r2 = ca * ss * ss + cb * ss * tt + cc * tt * tt;
            if r2 < 1.0 {
                let idx = ((r2.max(0.0) * (LUT_SIZE - 1) as f32) as usize).min(LUT_SIZE - 1);
                let wgt = WEIGHTS[idx];
                let texel = l.texel(s.wrap_u.index(is, l.width()), j);
                for c in 0..4 {
                    acc[c] += wgt * texel[c];
                }
                wsum += wgt;
            }
        }
    }
    if wsum > 0.0 {
        let inv = 1.0 / wsum;
        acc.map(|v| v * inv)
    } else {
        super::sampler::bilinear(l, s, uv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weight_table_falls_from_one_minus_tail_to_zero() {
        let tail = (-2.0f64).exp();
        assert!((WEIGHTS[0] as f64 - (1.0 - tail)).abs() < 1e-6);
        assert!(WEIGHTS[LUT_SIZE - 1].abs() < 1e-6);
        // r² = ½ lies between entries 63 and 64.
        let mid = (-1.0f64).exp() - tail;
        assert!(WEIGHTS[63] as f64 > mid && (WEIGHTS[64] as f64) < mid);
        assert!(WEIGHTS.windows(2).all(|p| p[0] > p[1]));
    }
}
