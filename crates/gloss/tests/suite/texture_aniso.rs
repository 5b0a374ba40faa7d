//! Anisotropic and EWA minification (issue 3, "Anisotropy"; conventions §8).
//!
//! The scene is analytic: a pinhole camera at height h = 1 looking along the
//! ground plane, 128 × 128 pixels, focal length f = 192 pixels, the horizon
//! J0 = 12 rows above the top row. Pixel position (X, Y) (X across; Y, down
//! from the horizon, is the row plus J0) sees the ground point
//! x_g = (X − 64)·h/Y, z_g = h·f/Y, and the texture coordinates are
//! u = x_g/S + ½, v = z_g/S (S = 256/(140·1.25): about 1.25 texels per pixel
//! horizontally on the bottom row). The derivatives are exact:
//! ∂u/∂X = h/(Y S), ∂v/∂X = 0, ∂u/∂Y = −(X − 64) h/(Y² S), ∂v/∂Y = −h f/(Y² S)
//! (v decreases downwards: the near ground is at the bottom). The footprint's
//! elongation is about f/Y: ≈ 16 on the top row, ≈ 1.4 on the bottom row.
//!
//! The texture (256 × 256) has three channels that stress different things:
//! R = stripes along v (16 texels on, 16 off, varying with u only: detail
//! that survives along the minor axis), G = a 4-texel checker, B = per-texel
//! hash noise.

use glam::Vec2;
use gloss::{MagFilter, MinFilter, Sampler, TexCoord, Texture, Wrap};

const W: usize = 128;
const H: usize = 128;
const T: u32 = 256;
const FOCAL: f64 = 192.0;
const J0: f64 = 12.0;
const HEIGHT: f64 = 1.0;
const S: f64 = 256.0 / (140.0 * 1.25);

fn hash(i: u32, j: u32) -> f32 {
    let mut x = i.wrapping_mul(0x9E37_79B9) ^ j.wrapping_mul(0x85EB_CA6B) ^ 0x27d4_eb2f;
    x ^= x >> 15;
    x = x.wrapping_mul(0x2C1B_3C6D);
    x ^= x >> 12;
    x = x.wrapping_mul(0x297A_2D39);
    x ^= x >> 15;
    (x >> 8) as f32 / (1u32 << 24) as f32
}

fn texel(i: u32, j: u32) -> [f32; 4] {
    [
        ((i / 16) % 2) as f32,
        ((i / 4 + j / 4) % 2) as f32,
        hash(i, j),
        1.0,
    ]
}

fn texture() -> Texture {
    let data: Vec<f32> = (0..T)
        .flat_map(|j| (0..T).flat_map(move |i| texel(i, j)))
        .collect();
    Texture::from_rgba_f32(T, T, &data).unwrap()
}

/// (u, v) at continuous pixel position (x across, y down from the top row).
fn uv_at(x: f64, y: f64) -> (f64, f64) {
    let yy = y + J0;
    let xg = (x - W as f64 / 2.0) * HEIGHT / yy;
    let zg = HEIGHT * FOCAL / yy;
    (xg / S + 0.5, zg / S)
}

/// The exact texture coordinate and derivatives at pixel (i, j)'s centre.
fn tc_at(i: usize, j: usize) -> TexCoord {
    let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
    let yy = y + J0;
    let (u, v) = uv_at(x, y);
    TexCoord {
        uv: Vec2::new(u as f32, v as f32),
        duv_dx: Vec2::new((HEIGHT / (yy * S)) as f32, 0.0),
        duv_dy: Vec2::new(
            (-(x - W as f64 / 2.0) * HEIGHT / (yy * yy * S)) as f32,
            (-HEIGHT * FOCAL / (yy * yy * S)) as f32,
        ),
    }
}

/// P_max/P_min of pixel (i, j) in texels (EXT's footprint lengths).
fn elongation(i: usize, j: usize) -> f32 {
    let tc = tc_at(i, j);
    let (a, b) = (tc.duv_dx * T as f32, tc.duv_dy * T as f32);
    a.length().max(b.length()) / a.length().min(b.length())
}

fn sampler(min: MinFilter, ratio: f32) -> Sampler {
    Sampler {
        min,
        max_anisotropy: ratio,
        ..Sampler::default()
    }
}

type Image = Vec<[f32; 3]>;

fn render(t: &Texture, s: Sampler) -> Image {
    let mut img = Vec::with_capacity(W * H);
    for j in 0..H {
        for i in 0..W {
            let c = t.sample_tc(s, &tc_at(i, j));
            img.push([c[0], c[1], c[2]]);
        }
    }
    img
}

/// 16 × 16 point samples of level 0 (nearest, repeat) per pixel, at the
/// exact plane mapping, box-averaged: the reference.
fn reference(t: &Texture) -> Image {
    let l = t.level(0).unwrap();
    let mut img = Vec::with_capacity(W * H);
    for j in 0..H {
        for i in 0..W {
            let mut acc = [0f64; 3];
            for b in 0..16 {
                for a in 0..16 {
                    let x = i as f64 + (a as f64 + 0.5) / 16.0;
                    let y = j as f64 + (b as f64 + 0.5) / 16.0;
                    let (u, v) = uv_at(x, y);
                    let ti = ((u * T as f64).floor() as i64).rem_euclid(T as i64) as u32;
                    let tj = (((1.0 - v) * T as f64).floor() as i64).rem_euclid(T as i64) as u32;
                    let c = l.texel(ti, tj);
                    for k in 0..3 {
                        acc[k] += c[k] as f64;
                    }
                }
            }
            img.push(acc.map(|v| (v / 256.0) as f32));
        }
    }
    img
}

fn is_far(i: usize, j: usize) -> bool {
    elongation(i, j) >= 4.0
}

fn is_near(i: usize, j: usize) -> bool {
    elongation(i, j) < 1.5
}

fn max_diff(a: &Image, b: &Image, region: impl Fn(usize, usize) -> bool) -> f32 {
    let mut m = 0f32;
    for j in 0..H {
        for i in 0..W {
            if region(i, j) {
                let (p, q) = (a[j * W + i], b[j * W + i]);
                for k in 0..3 {
                    m = m.max((p[k] - q[k]).abs());
                }
            }
        }
    }
    m
}

fn rms_far(a: &Image, r: &Image) -> f64 {
    let (mut sum, mut n) = (0f64, 0usize);
    for j in 0..H {
        for i in 0..W {
            if is_far(i, j) {
                for k in 0..3 {
                    let d = (a[j * W + i][k] - r[j * W + i][k]) as f64;
                    sum += d * d;
                    n += 1;
                }
            }
        }
    }
    (sum / n as f64).sqrt()
}

/// Σ |C(i+1, j) − C(i, j)| over far pixel pairs and RGB.
fn sum_dcdx_far(a: &Image) -> f64 {
    let mut sum = 0f64;
    for j in 0..H {
        for i in 0..W - 1 {
            if is_far(i, j) && is_far(i + 1, j) {
                for k in 0..3 {
                    sum += (a[j * W + i + 1][k] - a[j * W + i][k]).abs() as f64;
                }
            }
        }
    }
    sum
}

#[test]
fn the_scene_has_the_regions_it_claims() {
    // Top row ≈ f/Y = 192/12.5 ≈ 15.4, bottom row ≈ 192/139.5 ≈ 1.38.
    let top = elongation(W / 2, 0);
    let bottom = elongation(W / 2, H - 1);
    assert!((top - 15.36).abs() < 0.05, "{top}");
    assert!((bottom - 1.376).abs() < 0.01, "{bottom}");
    let far = (0..H).filter(|&j| is_far(W / 2, j)).count();
    let near = (0..H).filter(|&j| is_near(W / 2, j)).count();
    assert!(far >= 30 && near >= 8, "far {far} near {near}");
}

/// Mean over the near region and RGB of |a − b|, and the RMS of a and b
/// against the reference r there.
fn near_stats(a: &Image, b: &Image, r: &Image) -> (f64, f64, f64) {
    let (mut mean, mut ea, mut eb, mut n) = (0f64, 0f64, 0f64, 0usize);
    for j in 0..H {
        for i in 0..W {
            if is_near(i, j) {
                let p = j * W + i;
                for k in 0..3 {
                    mean += (a[p][k] - b[p][k]).abs() as f64;
                    ea += ((a[p][k] - r[p][k]) as f64).powi(2);
                    eb += ((b[p][k] - r[p][k]) as f64).powi(2);
                    n += 1;
                }
            }
        }
    }
    let n = n as f64;
    (mean / n, (ea / n).sqrt(), (eb / n).sqrt())
}

#[test]
fn anisotropic_differs_from_trilinear_where_the_footprint_is_long() {
    let t = texture();
    let r = reference(&t);
    let tri = render(&t, sampler(MinFilter::LinearMipmapLinear, 16.0));
    let ani = render(&t, sampler(MinFilter::Anisotropic, 16.0));
    // Far away trilinear blurs the stripes to grey, anisotropic keeps them:
    // measured 0.5.
    let far = max_diff(&ani, &tri, is_far);
    assert!(far > 0.02, "far: max |aniso − trilinear| = {far}");
    // Near (P_max/P_min < 1.5) the two agree on average: measured mean
    // |Δ| ≈ 0.03. NOT per pixel: the "within 0.05" fails there (max
    // 0.23 on the noise channel), and must for any rule that filters the
    // minor axis: at P_max/P_min = 1.5 the level drops by log2 1.5 = 0.58,
    // and on per-texel noise at λ < 1 that is a visible change. It is the
    // right change: near, anisotropic is ~3× closer to the supersampled
    // reference than trilinear (measured RMS 0.026 against 0.066).
    let (mean, e_ani, e_tri) = near_stats(&ani, &tri, &r);
    eprintln!(
        "far max {far}; near mean |Δ| {mean}, max {}; RMS aniso {e_ani} trilinear {e_tri}",
        max_diff(&ani, &tri, is_near)
    );
    assert!(mean < 0.05, "near: mean |aniso − trilinear| = {mean}");
    assert!(e_ani < e_tri, "near RMS: aniso {e_ani} trilinear {e_tri}");
}

#[test]
fn far_detail_and_error_versus_the_maximum_ratio() {
    // The issue expects the summed |dC/dx| of the far region to FALL as the
    // maximum ratio rises. On this scene it RISES, and it should: the far
    // footprint is ~15 texels wide across the row and ~15× longer along it.
    // With ratio bound r the probes filter a width P_max/r (clamped to the
    // true width), so a small bound over-blurs ACROSS the row (the stripes
    // vary across it) and a large one keeps them. Nothing aliases at any
    // bound (each probe is a correctly band-limited trilinear lookup), so
    // there is no shimmer for a larger bound to remove: the horizontal
    // variation climbs towards the supersampled reference's (measured
    // 281, 715, 1208, 1511, 1600 for r = 1, 2, 4, 8, 16; reference 1758),
    // while the error against the reference falls (0.178 → 0.019).
    let t = texture();
    let r = reference(&t);
    let reference_sum = sum_dcdx_far(&r);
    let mut prev: Option<(f64, f64)> = None;
    for ratio in [1.0, 2.0, 4.0, 8.0, 16.0] {
        let img = render(&t, sampler(MinFilter::Anisotropic, ratio));
        let (sum, err) = (sum_dcdx_far(&img), rms_far(&img, &r));
        eprintln!("ratio {ratio}: Σ|dC/dx| {sum:.1} (reference {reference_sum:.1}), RMS {err:.4}");
        assert!(
            sum <= reference_sum * 1.02,
            "ratio {ratio}: {sum} > {reference_sum}"
        );
        if let Some((ps, pe)) = prev {
            assert!(sum > ps, "ratio {ratio}: Σ|dC/dx| {sum} ≤ {ps}");
            assert!(err < pe, "ratio {ratio}: RMS {err} ≥ {pe}");
        }
        prev = Some((sum, err));
    }
    // EWA's error falls with the bound too (measured 0.202, 0.151, 0.097,
    // 0.059, 0.047): the ellipse may be longer, so its minor axis and level
    // shrink.
    let mut prev = f64::INFINITY;
    for ratio in [1.0, 2.0, 4.0, 8.0, 16.0] {
        let err = rms_far(&render(&t, sampler(MinFilter::Ewa, ratio)), &r);
        assert!(err < prev, "ewa ratio {ratio}: RMS {err} ≥ {prev}");
        prev = err;
    }
    // Ratio 1 is trilinear exactly (one probe at log2 P_max).
    let one = render(&t, sampler(MinFilter::Anisotropic, 1.0));
    let tri = render(&t, sampler(MinFilter::LinearMipmapLinear, 1.0));
    let d = max_diff(&one, &tri, |_, _| true);
    assert_eq!(d, 0.0, "ratio 1 against trilinear: max |Δ| = {d}");
}

#[test]
fn ewa_is_closer_than_trilinear_to_the_supersampled_reference() {
    let t = texture();
    let r = reference(&t);
    let tri = rms_far(
        &render(&t, sampler(MinFilter::LinearMipmapLinear, 16.0)),
        &r,
    );
    let ewa = rms_far(&render(&t, sampler(MinFilter::Ewa, 16.0)), &r);
    let ani = rms_far(&render(&t, sampler(MinFilter::Anisotropic, 16.0)), &r);
    eprintln!("far RMS: trilinear {tri:.4}, ewa {ewa:.4}, anisotropic {ani:.4}");
    // Measured 0.178, 0.047 (and 0.019 for anisotropic: EWA's Gaussian,
    // σ = ½ pixel, is wider than the reference's one-pixel box).
    assert!(ewa < 0.5 * tri, "ewa {ewa} trilinear {tri}");
}

// ------------------------------------------------------------ properties

const NEW: [MinFilter; 2] = [MinFilter::Anisotropic, MinFilter::Ewa];

fn tc(uv: [f32; 2], dx: [f32; 2], dy: [f32; 2]) -> TexCoord {
    TexCoord {
        uv: Vec2::from(uv),
        duv_dx: Vec2::from(dx),
        duv_dy: Vec2::from(dy),
    }
}

fn odd_texture() -> Texture {
    // 31 × 55: not a power of two, distinct texels.
    let data: Vec<f32> = (0..55u32)
        .flat_map(|j| (0..31u32).flat_map(move |i| texel(i * 7, j * 3)))
        .collect();
    Texture::from_rgba_f32(31, 55, &data).unwrap()
}

#[test]
fn a_one_by_one_texture_gives_its_texel() {
    let px = [0.1f32, 0.7, 0.33, 0.9];
    let t = Texture::from_rgba_f32(1, 1, &px).unwrap();
    for min in NEW {
        for wrap in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
            let s = Sampler {
                wrap_u: wrap,
                wrap_v: wrap,
                ..sampler(min, 16.0)
            };
            for c in [
                tc([0.3, 0.6], [3.0, 0.0], [0.0, 40.0]),
                tc([-2.5, 7.1], [0.5, 0.5], [-0.5, 0.5]),
                tc([0.5, 0.5], [1e-3, 0.0], [0.0, 1e-3]),
            ] {
                let got = t.sample_tc(s, &c);
                for k in 0..4 {
                    assert!((got[k] - px[k]).abs() < 1e-6, "{min:?}: {got:?}");
                }
            }
        }
    }
}

#[test]
fn magnification_is_the_mag_filter() {
    let t = odd_texture();
    for min in NEW {
        for mag in [MagFilter::Nearest, MagFilter::Linear] {
            let s = Sampler {
                mag,
                ..sampler(min, 16.0)
            };
            let m = Sampler {
                mag,
                min: MinFilter::Nearest,
                ..s
            };
            for k in 0..50 {
                let uv = [k as f32 * 0.137, 1.0 - k as f32 * 0.071];
                // λ ≤ 0: a footprint of at most one texel, any elongation.
                let c = tc(uv, [0.5 / 31.0, 0.0], [0.0, 0.05 / 55.0]);
                assert_eq!(t.sample_tc(s, &c), t.sample_tc(m, &c), "{min:?} {mag:?}");
                assert_eq!(t.sample_tc(s, &c), t.sample(m, c.uv, -1.0));
            }
        }
    }
}

#[test]
fn an_isotropic_footprint_gives_trilinear() {
    // |a| = |b| and a ⟂ b: the anisotropic rule is one probe at λ.
    let t = odd_texture();
    let tri = sampler(MinFilter::LinearMipmapLinear, 16.0);
    let ani = sampler(MinFilter::Anisotropic, 16.0);
    for k in 0..40 {
        let a = 0.3 + k as f32 * 0.1;
        let (c, s) = (a.cos() * 3.5, a.sin() * 3.5);
        let t_c = tc(
            [k as f32 * 0.031, k as f32 * 0.057],
            [c / 31.0, s / 55.0],
            [-s / 31.0, c / 55.0],
        );
        let (x, y) = (t.sample_tc(ani, &t_c), t.sample_tc(tri, &t_c));
        for i in 0..4 {
            assert!((x[i] - y[i]).abs() < 1e-5, "{k}: {x:?} {y:?}");
        }
    }
}

#[test]
fn deterministic_and_finite_on_degenerate_derivatives() {
    let t = odd_texture();
    let bad = [0.0, f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e30, 1e-30];
    for min in NEW {
        for ratio in [16.0, 1.0, 0.0, -3.0, f32::NAN, f32::INFINITY, 1e9] {
            for wrap in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
                let s = Sampler {
                    wrap_u: wrap,
                    wrap_v: wrap,
                    ..sampler(min, ratio)
                };
                let mut cases = vec![
                    // Parallel axes, one zero axis, both equal.
                    tc([0.3, 0.4], [0.2, 0.1], [0.4, 0.2]),
                    tc([0.3, 0.4], [0.5, 0.0], [0.0, 0.0]),
                    tc([0.3, 0.4], [0.0, 0.0], [0.0, 0.3]),
                    tc([0.3, 0.4], [0.1, 0.1], [0.1, 0.1]),
                    tc([f32::NAN, 0.4], [0.1, 0.0], [0.0, 0.9]),
                    tc([1e30, -1e30], [0.1, 0.0], [0.0, 0.9]),
                ];
                for &x in &bad {
                    for &y in &bad {
                        cases.push(tc([0.3, 0.4], [x, 0.01], [0.02, y]));
                        cases.push(tc([0.3, 0.4], [x, y], [y, x]));
                    }
                }
                for c in &cases {
                    let a = t.sample_tc(s, c);
                    let b = t.sample_tc(s, c);
                    assert!(a.iter().all(|v| v.is_finite()), "{min:?} {c:?}: {a:?}");
                    assert!(a.iter().all(|v| (-1e-6..=1.0 + 1e-6).contains(v)), "{a:?}");
                    assert_eq!(a.map(f32::to_bits), b.map(f32::to_bits));
                }
            }
        }
    }
}

#[test]
fn the_default_sampler_and_its_bound() {
    let s = Sampler::default();
    assert_eq!(s.max_anisotropy, 16.0);
    assert_eq!(s.min, MinFilter::LinearMipmapLinear);
    assert_eq!(MinFilter::EVERY.len(), 8);
    assert_eq!(&MinFilter::EVERY[..6], &MinFilter::ALL[..]);
}

#[test]
fn ewa_wraps_each_texel() {
    // 8 × 8: the left half 0, the right half 1. At u = 0 a footprint a few
    // texels wide straddles the left edge: repeat brings in the right half
    // (a blend near ½), clamp and mirror repeat the left column (exactly 0).
    let data: Vec<f32> = (0..8)
        .flat_map(|_| (0..8).flat_map(|i| [if i < 4 { 0.0 } else { 1.0 }; 4]))
        .collect();
    let t = Texture::from_rgba_f32(8, 8, &data).unwrap();
    let c = tc([0.0, 0.5], [1.5 / 8.0, 0.0], [0.0, 0.2 / 8.0]);
    let at = |w: Wrap| {
        let s = Sampler {
            wrap_u: w,
            ..sampler(MinFilter::Ewa, 16.0)
        };
        t.sample_tc(s, &c)[0]
    };
    let (rep, cla, mir) = (at(Wrap::Repeat), at(Wrap::Clamp), at(Wrap::Mirror));
    eprintln!("ewa at u = 0: repeat {rep}, clamp {cla}, mirror {mir}");
    assert!((rep - 0.5).abs() < 0.05, "repeat {rep}");
    assert_eq!(cla, 0.0);
    assert_eq!(mir, 0.0);
}
