//! A texture lookup verifier in the style of dEQP's `tcuTexLookupVerifier`
//! (checks in the manner of the conformance suites, conventions §6, §8).
//!
//! For every lookup the verifier computes, independently of the library's
//! sampler, the per-channel [min, max] of everything a correct OpenGL filter
//! could return when the coordinates may be off by ±1/128 texel (of the level
//! being sampled) and λ by ±1/64:
//! - nearest: the texels whose cells meet the coordinate box (wrapped);
//! - linear: the exact range of the bilinear function over the box (the
//!   function is bilinear within each cell, so its extremes lie on the
//!   corners of the box cut at cell boundaries);
//! - mipmap nearest: the union over the levels ⌈λ + ½⌉ − 1 the λ interval can
//!   select; mipmap linear: (1 − f)·A + f·B over A, B the two levels' ranges
//!   and f the range of frac(λ) within each integer piece of the interval;
//! - λ ≤ 0 possible → the magnification filter's range joins in.
//!
//! The result must lie inside, widened by 2^-6. The self-tests at the end show
//! the verifier rejects a shifted coordinate, a flipped v, a wrong level and a
//! wrong wrap mode, so that passing means something.

use glam::Vec2;
use gloss::{Level, MagFilter, MinFilter, Sampler, Texture, Wrap};

// ------------------------------------------------------------------ inputs

/// SplitMix64, seeded.
struct Rng(u64);
impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }
}

const SIZES: [(u32, u32); 6] = [(4, 8), (32, 64), (128, 128), (3, 7), (31, 55), (127, 99)];
const LOD_CASES: [(f64, f64); 4] = [(1.6, 2.9), (-2.0, -1.35), (0.14, 0.275), (-0.92, -2.64)];
const COORD_TOL: f64 = 1.0 / 128.0; // texels
const LOD_TOL: f64 = 1.0 / 64.0;
const COLOR_TOL: f64 = 1.0 / 64.0; // 2^-6

fn wraps() -> [(Wrap, Wrap); 6] {
    use Wrap::*;
    [
        (Repeat, Repeat),
        (Clamp, Clamp),
        (Mirror, Mirror),
        (Repeat, Clamp),
        (Mirror, Repeat),
        (Clamp, Mirror),
    ]
}

/// A texture of random linear colours and the data it was made from.
fn random_texture(w: u32, h: u32, seed: u64) -> (Texture, Vec<f32>) {
    let mut rng = Rng::new(seed);
    let data: Vec<f32> = (0..w * h * 4).map(|_| rng.f64() as f32).collect();
    (Texture::from_rgba_f32(w, h, &data).unwrap(), data)
}

// ------------------------------------------------- the reference envelope

/// Per channel (lo, hi).
type Env = [(f64, f64); 4];

const EMPTY: Env = [(f64::INFINITY, f64::NEG_INFINITY); 4];

fn include(e: &mut Env, c: [f64; 4]) {
    for k in 0..4 {
        e[k].0 = e[k].0.min(c[k]);
        e[k].1 = e[k].1.max(c[k]);
    }
}

fn union(e: &mut Env, o: &Env) {
    for k in 0..4 {
        e[k].0 = e[k].0.min(o[k].0);
        e[k].1 = e[k].1.max(o[k].1);
    }
}

/// Wrap written independently of the library: mirror by folding the period 2s.
fn wrap_ref(mode: Wrap, i: i64, s: u32) -> u32 {
    let s = s as i64;
    let r = match mode {
        Wrap::Repeat => i.rem_euclid(s),
        Wrap::Clamp => i.clamp(0, s - 1),
        Wrap::Mirror => {
            let m = i.rem_euclid(2 * s);
            if m < s {
                m
            } else {
                2 * s - 1 - m
            }
        }
    };
    r as u32
}

fn texel(l: &Level, s: &Sampler, i: i64, j: i64) -> [f64; 4] {
    let t = l.texel(
        wrap_ref(s.wrap_u, i, l.width()),
        wrap_ref(s.wrap_v, j, l.height()),
    );
    t.map(|v| v as f64)
}

/// Texel-space box of `uv` on level `l`: x = u·w, y = (1 − v)·h, ± COORD_TOL.
fn texel_box(l: &Level, uv: [f64; 2]) -> (f64, f64, f64, f64) {
    let x = uv[0] * l.width() as f64;
    let y = (1.0 - uv[1]) * l.height() as f64;
    (x - COORD_TOL, x + COORD_TOL, y - COORD_TOL, y + COORD_TOL)
}

fn nearest_env(l: &Level, s: &Sampler, uv: [f64; 2]) -> Env {
    let (x0, x1, y0, y1) = texel_box(l, uv);
    let mut e = EMPTY;
    for j in y0.floor() as i64..=y1.floor() as i64 {
        for i in x0.floor() as i64..=x1.floor() as i64 {
            include(&mut e, texel(l, s, i, j));
        }
    }
    e
}

/// [a, b] cut at the integers inside it.
fn pieces(a: f64, b: f64) -> Vec<(f64, f64)> {
    let mut cuts = vec![a];
    let mut k = a.floor() + 1.0;
    while k < b {
        cuts.push(k);
        k += 1.0;
    }
    cuts.push(b);
    cuts.windows(2).map(|w| (w[0], w[1])).collect()
}

fn linear_env(l: &Level, s: &Sampler, uv: [f64; 2]) -> Env {
    let (x0, x1, y0, y1) = texel_box(l, uv);
    let mut e = EMPTY;
    // Sample points sit at texel centres: shift by ½ so cells are [i, i+1].
    for (xa, xb) in pieces(x0 - 0.5, x1 - 0.5) {
        let i0 = ((xa + xb) / 2.0).floor();
        for (ya, yb) in pieces(y0 - 0.5, y1 - 0.5) {
            let j0 = ((ya + yb) / 2.0).floor();
            let (i, j) = (i0 as i64, j0 as i64);
            let (t00, t10) = (texel(l, s, i, j), texel(l, s, i + 1, j));
            let (t01, t11) = (texel(l, s, i, j + 1), texel(l, s, i + 1, j + 1));
            for x in [xa, xb] {
                for y in [ya, yb] {
                    let a = (x - i0).clamp(0.0, 1.0);
                    let b = (y - j0).clamp(0.0, 1.0);
                    let mut c = [0f64; 4];
                    for k in 0..4 {
                        c[k] = (1.0 - a) * (1.0 - b) * t00[k]
                            + a * (1.0 - b) * t10[k]
                            + (1.0 - a) * b * t01[k]
                            + a * b * t11[k];
                    }
                    include(&mut e, c);
                }
            }
        }
    }
    e
}

fn level_env(t: &Texture, k: usize, linear: bool, s: &Sampler, uv: [f64; 2]) -> Env {
    let l = t.level(k).unwrap();
    if linear {
        linear_env(l, s, uv)
    } else {
        nearest_env(l, s, uv)
    }
}

/// GL's level for *_MIPMAP_NEAREST, written from the formula.
fn nearest_level_ref(lambda: f64, q: usize) -> usize {
    if lambda <= 0.5 {
        0
    } else if lambda <= q as f64 + 0.5 {
        ((lambda + 0.5).ceil() - 1.0) as usize
    } else {
        q
    }
}

/// Everything a correct filter could return for `uv` and λ ± LOD_TOL.
fn envelope(t: &Texture, s: &Sampler, uv: [f64; 2], lambda: f64) -> Env {
    let (l0, l1) = (lambda - LOD_TOL, lambda + LOD_TOL);
    let q = t.levels() - 1;
    let mut e = EMPTY;
    if l0 <= 0.0 {
        let m = level_env(t, 0, s.mag == MagFilter::Linear, s, uv);
        union(&mut e, &m);
    }
    if l1 > 0.0 {
        let lo = l0.max(0.0);
        let lin = matches!(
            s.min,
            MinFilter::Linear | MinFilter::LinearMipmapNearest | MinFilter::LinearMipmapLinear
        );
        match s.min {
            MinFilter::Nearest | MinFilter::Linear => union(&mut e, &level_env(t, 0, lin, s, uv)),
            MinFilter::NearestMipmapNearest | MinFilter::LinearMipmapNearest => {
                for k in nearest_level_ref(lo, q)..=nearest_level_ref(l1, q) {
                    union(&mut e, &level_env(t, k, lin, s, uv));
                }
            }
            // Anisotropic and EWA are not in MinFilter::ALL; through `sample`
            // (λ only) they are trilinear.
            MinFilter::NearestMipmapLinear
            | MinFilter::LinearMipmapLinear
            | MinFilter::Anisotropic
            | MinFilter::Ewa => {
                for (a, b) in pieces(lo, l1) {
                    let n = a.floor();
                    if n as usize >= q {
                        union(&mut e, &level_env(t, q, lin, s, uv));
                        continue;
                    }
                    let n = n as usize;
                    let ea = level_env(t, n, lin, s, uv);
                    let eb = level_env(t, n + 1, lin, s, uv);
                    // (1 − f)·A + f·B is linear in f, A, B: extremes at the ends.
                    for f in [
                        (a - n as f64).clamp(0.0, 1.0),
                        (b - n as f64).clamp(0.0, 1.0),
                    ] {
                        let mut c = EMPTY;
                        for k in 0..4 {
                            c[k] = (
                                (1.0 - f) * ea[k].0 + f * eb[k].0,
                                (1.0 - f) * ea[k].1 + f * eb[k].1,
                            );
                        }
                        union(&mut e, &c);
                    }
                }
            }
        }
    }
    e
}

fn inside(c: [f32; 4], e: &Env) -> bool {
    (0..4).all(|k| {
        let v = c[k] as f64;
        v >= e[k].0 - COLOR_TOL && v <= e[k].1 + COLOR_TOL
    })
}

/// A random coordinate on one axis of a level of `n` texels: uniform in
/// [−1.5, 2.5], a texel centre, or a texel edge (both shifted by a whole
/// number of periods, so wrapping is exercised).
fn coord(rng: &mut Rng, n: u32) -> f64 {
    let shift = rng.below(5) as f64 - 2.0;
    match rng.below(3) {
        0 => rng.range(-1.5, 2.5),
        1 => (rng.below(n as u64) as f64 + 0.5) / n as f64 + shift,
        _ => rng.below(n as u64 + 1) as f64 / n as f64 + shift,
    }
}

/// λ across the case's range and just outside it: its ends, ±1/64 and ±0.2
/// beyond them, three interior points and four random ones (so the level
/// switch points λ = n + ½ and the integers are crossed too).
fn lambdas(case: (f64, f64), rng: &mut Rng) -> Vec<f64> {
    let (lo, hi) = (case.0.min(case.1), case.0.max(case.1));
    let mut v = vec![lo - 0.2, lo - LOD_TOL, lo, hi, hi + LOD_TOL, hi + 0.2];
    for k in 1..4 {
        v.push(lo + (hi - lo) * k as f64 / 4.0);
    }
    for _ in 0..4 {
        v.push(rng.range(lo - 0.2, hi + 0.2));
    }
    v
}

// ------------------------------------------------------------------ tests

#[test]
fn every_lookup_lies_in_the_set_a_correct_filter_can_produce() {
    let mut rng = Rng::new(2026);
    let mut checked = 0usize;
    let mut failures = Vec::new();
    for (si, &(w, h)) in SIZES.iter().enumerate() {
        let (tex, _) = random_texture(w, h, 100 + si as u64);
        for mag in [MagFilter::Nearest, MagFilter::Linear] {
            for min in MinFilter::ALL {
                for (wrap_u, wrap_v) in wraps() {
                    let s = Sampler {
                        mag,
                        min,
                        wrap_u,
                        wrap_v,
                        lod_bias: 0.0,
                        ..Sampler::default()
                    };
                    for case in LOD_CASES {
                        for lambda in lambdas(case, &mut rng) {
                            // Coordinates on texel centres/edges of the level
                            // the λ points at, or of level 0.
                            let k = if rng.below(2) == 0 {
                                0
                            } else {
                                (lambda.max(0.0).round() as usize).min(tex.levels() - 1)
                            };
                            let l = tex.level(k).unwrap();
                            for _ in 0..12 {
                                let uv = [coord(&mut rng, l.width()), coord(&mut rng, l.height())];
                                let c = tex.sample(
                                    s,
                                    Vec2::new(uv[0] as f32, uv[1] as f32),
                                    lambda as f32,
                                );
                                // The f32 coordinates are what was sampled.
                                let uv32 = [uv[0] as f32 as f64, uv[1] as f32 as f64];
                                let e = envelope(&tex, &s, uv32, lambda as f32 as f64);
                                checked += 1;
                                if !inside(c, &e) && failures.len() < 10 {
                                    failures.push(format!(
                                        "{w}x{h} {s:?} uv={uv32:?} λ={lambda}: {c:?} not in {e:?}"
                                    ));
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // 6 sizes × 2 × 6 filters × 6 wraps × 4 LOD cases × 13 λ × 12 points.
    assert_eq!(checked, 6 * 2 * 6 * 6 * 4 * 13 * 12);
}

#[test]
fn nearest_of_a_texel_centre_is_exactly_that_texel() {
    // v is up and row 0 is the top of the file: texel (i, j) sits at
    // u = (i + ½)/W, v = 1 − (j + ½)/H (conventions §6).
    for (si, &(w, h)) in SIZES.iter().enumerate() {
        let (tex, data) = random_texture(w, h, 7 + si as u64);
        let s = Sampler {
            mag: MagFilter::Nearest,
            min: MinFilter::Nearest,
            wrap_u: Wrap::Clamp,
            wrap_v: Wrap::Clamp,
            lod_bias: 0.0,
            ..Sampler::default()
        };
        for j in 0..h {
            for i in 0..w {
                let uv = Vec2::new(
                    (i as f32 + 0.5) / w as f32,
                    1.0 - (j as f32 + 0.5) / h as f32,
                );
                let n = ((j * w + i) * 4) as usize;
                let want = [data[n], data[n + 1], data[n + 2], data[n + 3]];
                assert_eq!(tex.sample(s, uv, 0.0), want, "{w}x{h} texel ({i},{j})");
                assert_eq!(
                    tex.sample(s, uv, 3.0),
                    want,
                    "{w}x{h} min nearest ({i},{j})"
                );
                // Bilinear at a texel centre is that texel too (within rounding).
                let b = tex.sample(
                    Sampler {
                        mag: MagFilter::Linear,
                        ..s
                    },
                    uv,
                    -1.0,
                );
                for c in 0..4 {
                    assert!((b[c] - want[c]).abs() < 1e-5, "{b:?} vs {want:?}");
                }
            }
        }
    }
}

#[test]
fn bilinear_known_answers() {
    // Two texels 0 and 1 in a row, clamp: the ramp between their centres.
    let t = Texture::from_rgba_f32(2, 1, &[0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0]).unwrap();
    let s = Sampler {
        mag: MagFilter::Linear,
        min: MinFilter::Linear,
        wrap_u: Wrap::Clamp,
        wrap_v: Wrap::Clamp,
        lod_bias: 0.0,
        ..Sampler::default()
    };
    let at = |u: f32| t.sample(s, Vec2::new(u, 0.5), 0.0)[0];
    assert_eq!(at(0.25), 0.0);
    assert_eq!(at(0.375), 0.25);
    assert_eq!(at(0.5), 0.5);
    assert_eq!(at(0.75), 1.0);
    assert_eq!(at(0.1), 0.0); // clamp to edge
    assert_eq!(at(0.95), 1.0);
    // Repeat: at u = 0 the blend is between texel 1 (wrapped) and texel 0.
    let r = Sampler {
        wrap_u: Wrap::Repeat,
        ..s
    };
    assert_eq!(t.sample(r, Vec2::new(0.0, 0.5), 0.0)[0], 0.5);
    // Mirror: u slightly below 0 reflects onto texel 0 (value 0).
    let m = Sampler {
        wrap_u: Wrap::Mirror,
        ..s
    };
    assert_eq!(t.sample(m, Vec2::new(-0.25, 0.5), 0.0)[0], 0.0);
    assert_eq!(t.sample(m, Vec2::new(-0.75, 0.5), 0.0)[0], 1.0);
}

/// Fraction of random lookups at `uv` that the verifier rejects when asked
/// about `wrong(uv)`, λ `vl` instead, or another sampler `vs`.
fn rejection_rate(
    s: Sampler,
    vs: Sampler,
    lambda: f64,
    vl: f64,
    wrong: impl Fn([f64; 2], u32, u32) -> [f64; 2],
) -> f64 {
    let (tex, _) = random_texture(31, 55, 99);
    let mut rng = Rng::new(5);
    let n = 400;
    let mut rejected = 0;
    for _ in 0..n {
        let uv = [rng.range(-1.0, 2.0), rng.range(-1.0, 2.0)];
        let uv32 = [uv[0] as f32 as f64, uv[1] as f32 as f64];
        let c = tex.sample(s, Vec2::new(uv[0] as f32, uv[1] as f32), lambda as f32);
        assert!(inside(c, &envelope(&tex, &s, uv32, lambda)));
        if !inside(c, &envelope(&tex, &vs, wrong(uv32, 31, 55), vl)) {
            rejected += 1;
        }
    }
    rejected as f64 / n as f64
}

fn nearest_sampler() -> Sampler {
    Sampler {
        mag: MagFilter::Nearest,
        min: MinFilter::NearestMipmapNearest,
        wrap_u: Wrap::Repeat,
        wrap_v: Wrap::Repeat,
        lod_bias: 0.0,
        ..Sampler::default()
    }
}

#[test]
fn verifier_rejects_a_coordinate_shifted_by_one_texel() {
    let shift = |uv: [f64; 2], w: u32, _h: u32| [uv[0] + 1.0 / w as f64, uv[1]];
    let n = nearest_sampler();
    let rate = rejection_rate(n, n, -1.0, -1.0, shift);
    assert!(rate > 0.95, "nearest: only {rate} rejected");
    let l = Sampler {
        mag: MagFilter::Linear,
        ..n
    };
    let rate = rejection_rate(l, l, -1.0, -1.0, shift);
    assert!(rate > 0.9, "linear: only {rate} rejected");
}

#[test]
fn verifier_rejects_a_flipped_v() {
    let flip = |uv: [f64; 2], _w: u32, _h: u32| [uv[0], 1.0 - uv[1]];
    let n = nearest_sampler();
    let rate = rejection_rate(n, n, -1.0, -1.0, flip);
    assert!(rate > 0.9, "only {rate} rejected");
}

#[test]
fn verifier_rejects_a_wrong_level_and_a_wrong_wrap() {
    let same = |uv: [f64; 2], _w: u32, _h: u32| uv;
    let n = nearest_sampler();
    // Sampled at λ = 2 (level 2), verified as if λ were 0.2 (level 0).
    let rate = rejection_rate(n, n, 2.0, 0.2, same);
    assert!(rate > 0.9, "level: only {rate} rejected");
    // Sampled with repeat, verified as clamp (coordinates reach outside [0, 1]).
    let c = Sampler {
        wrap_u: Wrap::Clamp,
        wrap_v: Wrap::Clamp,
        ..n
    };
    let rate = rejection_rate(n, c, -1.0, -1.0, same);
    assert!(rate > 0.5, "wrap: only {rate} rejected");
    // Trilinear at λ = 1.5 is not bilinear of level 1 alone.
    let t = Sampler {
        mag: MagFilter::Linear,
        min: MinFilter::LinearMipmapLinear,
        ..n
    };
    let ln = Sampler {
        min: MinFilter::LinearMipmapNearest,
        ..t
    };
    let rate = rejection_rate(t, ln, 1.5, 1.1, same);
    assert!(rate > 0.5, "trilinear: only {rate} rejected");
}
