//! Mip chains, level selection and loading (conventions §3, §6, §8, §11), with known
//! answers: chain sizes for any size, the box filter on even and odd sides,
//! linear-light averaging, λ from analytic plane derivatives, the bias, the
//! 1×1 texture, trilinear at λ = 0, the 1:1 mapping, sRGB decoding, and the
//! decode limits (a decompression bomb, 0×0 and truncated files).

use crate::common::png_declaring;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use glam::Vec2;
use gloss::image::load;
use gloss::testing::lod;
use gloss::testing::srgb8_to_linear;
use gloss::Error;
use gloss::{ColorSpace, Limits, MagFilter, MinFilter, Sampler, TexCoord, Texture, Wrap};

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gloss-texture-mip-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn constant(w: u32, h: u32, c: [f32; 4]) -> Vec<f32> {
    (0..w * h).flat_map(|_| c).collect()
}

fn sampler(mag: MagFilter, min: MinFilter) -> Sampler {
    Sampler {
        mag,
        min,
        wrap_u: Wrap::Repeat,
        wrap_v: Wrap::Repeat,
        lod_bias: 0.0,
        ..Sampler::default()
    }
}

// ------------------------------------------------------------ chain sizes

fn sizes(t: &Texture) -> Vec<(u32, u32)> {
    t.all_levels()
        .iter()
        .map(|l| (l.width(), l.height()))
        .collect()
}

#[test]
fn chain_sizes_for_any_size() {
    let t = Texture::from_rgba_f32(256, 256, &constant(256, 256, [0.5; 4])).unwrap();
    assert_eq!(t.levels(), 9, "conventions §11: 256, 128, …, 2, 1");
    assert_eq!(
        sizes(&t),
        (0..9).map(|k| (256 >> k, 256 >> k)).collect::<Vec<_>>()
    );
    let t = Texture::from_rgba_f32(3, 7, &constant(3, 7, [0.5; 4])).unwrap();
    assert_eq!(sizes(&t), [(3, 7), (1, 3), (1, 1)]);
    let t = Texture::from_rgba_f32(127, 99, &constant(127, 99, [0.5; 4])).unwrap();
    assert_eq!(
        sizes(&t),
        [
            (127, 99),
            (63, 49),
            (31, 24),
            (15, 12),
            (7, 6),
            (3, 3),
            (1, 1)
        ]
    );
    let t = Texture::from_rgba_f32(5, 1, &constant(5, 1, [0.5; 4])).unwrap();
    assert_eq!(sizes(&t), [(5, 1), (2, 1), (1, 1)]);
    let t = Texture::from_rgba_f32(1, 1, &[0.5; 4]).unwrap();
    assert_eq!(sizes(&t), [(1, 1)]);
    // Constructors validate.
    assert!(Texture::from_rgba_f32(0, 4, &[]).is_err());
    assert!(Texture::from_rgba_f32(2, 2, &[0.0; 15]).is_err());
    assert!(Texture::from_levels_rgba_f32(2, 2, &[vec![0.0; 16]]).is_err());
    assert!(Texture::from_levels_rgba_f32(2, 2, &[vec![0.0; 16], vec![0.0; 8]]).is_err());
}

// ------------------------------------------------------------- box filter

#[test]
fn box_filter_known_answers() {
    // 2×2 → 1×1: the plain average.
    let t = Texture::from_rgba_f32(
        2,
        2,
        &[
            0.0, 0.2, 1.0, 1.0, //
            1.0, 0.4, 1.0, 1.0, //
            0.5, 0.6, 0.0, 1.0, //
            0.5, 0.8, 0.0, 0.0,
        ],
    )
    .unwrap();
    let c = t.level(1).unwrap().texel(0, 0);
    let want = [0.5, 0.5, 0.5, 0.75];
    for k in 0..4 {
        assert!((c[k] - want[k]).abs() < 1e-6, "{c:?}");
    }
    // Odd 3×1 → 1×1: each texel ⅓.
    let t = Texture::from_rgba_f32(
        3,
        1,
        &[0.3, 0.0, 0.0, 1.0, 0.6, 0.0, 0.0, 1.0, 0.9, 0.0, 0.0, 1.0],
    )
    .unwrap();
    assert!((t.level(1).unwrap().texel(0, 0)[0] - 0.6).abs() < 1e-6);
    // Odd 5×1 → 2×1: weights (2/5, 2/5, 1/5) and (1/5, 2/5, 2/5).
    let v = [1.0f32, 2.0, 3.0, 4.0, 5.0];
    let data: Vec<f32> = v.iter().flat_map(|&x| [x, 0.0, 0.0, 1.0]).collect();
    let t = Texture::from_rgba_f32(5, 1, &data).unwrap();
    let l1 = t.level(1).unwrap();
    assert!((l1.texel(0, 0)[0] - (0.4 * 1.0 + 0.4 * 2.0 + 0.2 * 3.0)).abs() < 1e-6);
    assert!((l1.texel(1, 0)[0] - (0.2 * 3.0 + 0.4 * 4.0 + 0.4 * 5.0)).abs() < 1e-6);
    // 3×3 → 1×1: the mean of the nine.
    let data: Vec<f32> = (0..9).flat_map(|k| [k as f32, 0.0, 0.0, 1.0]).collect();
    let t = Texture::from_rgba_f32(3, 3, &data).unwrap();
    assert!((t.level(1).unwrap().texel(0, 0)[0] - 4.0).abs() < 1e-5);
}

#[test]
fn every_level_keeps_the_mean_for_odd_sizes() {
    // Every source texel contributes equally, so each level's mean is the
    // base mean (a dropped row or column would change it).
    let mut seed = 12345u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 40) as f32 / (1u64 << 24) as f32
    };
    for (w, h) in [(31u32, 55u32), (127, 99), (3, 7), (5, 9)] {
        let data: Vec<f32> = (0..w * h * 4).map(|_| next()).collect();
        let t = Texture::from_rgba_f32(w, h, &data).unwrap();
        let mean = |l: &gloss::Level| {
            let n = l.texels().len() as f64;
            l.texels().iter().map(|c| c[0] as f64).sum::<f64>() / n
        };
        let m0 = mean(t.level(0).unwrap());
        for l in t.all_levels() {
            assert!(
                (mean(l) - m0).abs() < 1e-5,
                "{w}x{h} level {}x{}",
                l.width(),
                l.height()
            );
        }
    }
}

#[test]
fn mip_levels_are_computed_in_linear_light() {
    // A black/white checker: its 1×1 level is 0.5 linear, sRGB 188, not 128.
    let (w, h) = (64u32, 64u32);
    let data: Vec<f32> = (0..w * h)
        .flat_map(|p| {
            let v = ((p % w + p / w) % 2) as f32;
            [v, v, v, 1.0]
        })
        .collect();
    let t = Texture::from_rgba_f32(w, h, &data).unwrap();
    let last = t.levels() - 1;
    assert_eq!(t.level(last).unwrap().texel(0, 0), [0.5, 0.5, 0.5, 1.0]);
    let (lw, lh, px) = t.level_rgba8_srgb(last).unwrap();
    assert_eq!((lw, lh), (1, 1));
    assert_eq!(px, [188, 188, 188, 255]);
    // The same from a PNG decoded as sRGB (0 and 255 are exact).
    let dir = tmp_dir("checker");
    let path = dir.join("checker.png");
    let rgba: Vec<u8> = data.iter().map(|&v| (v * 255.0) as u8).collect();
    gloss::output::save_rgba8(&path, w, h, &rgba).unwrap();
    let t = load(&path, ColorSpace::Srgb, &Limits::default()).unwrap();
    assert_eq!(t.level(last).unwrap().texel(0, 0), [0.5, 0.5, 0.5, 1.0]);
    assert_eq!(t.level_rgba8_srgb(last).unwrap().2, [188, 188, 188, 255]);
    assert!(t.level_rgba8_srgb(last + 1).is_none());
}

// ---------------------------------------------------- level of detail

/// A texture of `w × h` whose level k is the constant colour
/// (k/16, 1 − k/16, k mod 2, 1): trilinear then returns R = λ/16.
fn level_coded(w: u32, h: u32) -> Texture {
    let n = gloss::testing::level_count(w, h);
    let levels: Vec<Vec<f32>> = (0..n)
        .map(|k| {
            let (lw, lh) = ((w >> k).max(1), (h >> k).max(1));
            let kf = k as f32;
            constant(lw, lh, [kf / 16.0, 1.0 - kf / 16.0, (k % 2) as f32, 1.0])
        })
        .collect();
    Texture::from_levels_rgba_f32(w, h, &levels).unwrap()
}

/// (u, v) and its screen derivatives at pixel (x, y) (from the image centre,
/// y down) of a pinhole camera with focal length `f` pixels at the origin
/// looking down −z, for a plane through (0, 0, −d) tilted by `theta` about
/// the x axis, whose texture spans `size` world units. Exact, in f64:
/// the ray r = (x/f, −y/f, −1) meets the plane at p = t·r, t = (n·p0)/(n·r);
/// ∂p/∂x = t′·r + t·∂r/∂x with t′ = −(n·p0)(n·∂r/∂x)/(n·r)².
fn plane_tc(
    f: f64,
    d: f64,
    theta: f64,
    size: f64,
    x: f64,
    y: f64,
) -> Option<([f64; 2], [f64; 2], [f64; 2])> {
    let n = [0.0, theta.sin(), theta.cos()];
    let p0 = [0.0, 0.0, -d];
    let eu = [1.0, 0.0, 0.0];
    let ev = [0.0, theta.cos(), -theta.sin()];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let r = [x / f, -y / f, -1.0];
    let (rx, ry) = ([1.0 / f, 0.0, 0.0], [0.0, -1.0 / f, 0.0]);
    let np0 = dot(n, p0);
    let nr = dot(n, r);
    let t = np0 / nr;
    if t.is_nan() || t <= 0.0 {
        return None; // the plane is behind the eye at this pixel
    }
    let p = r.map(|c| c * t);
    let dp = |dr: [f64; 3]| {
        let dt = -np0 * dot(n, dr) / (nr * nr);
        [0, 1, 2].map(|k| dt * r[k] + t * dr[k])
    };
    let (px, py) = (dp(rx), dp(ry));
    let q = [p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]];
    let uv = [dot(q, eu) / size + 0.5, dot(q, ev) / size + 0.5];
    Some((
        uv,
        [dot(px, eu) / size, dot(px, ev) / size],
        [dot(py, eu) / size, dot(py, ev) / size],
    ))
}

#[test]
fn planes_at_known_distances_and_angles_pick_the_expected_level() {
    let (w, h) = (256u32, 256u32);
    let tex = level_coded(w, h);
    let q = (tex.levels() - 1) as f64;
    let tri = sampler(MagFilter::Linear, MinFilter::LinearMipmapLinear);
    let nmn = sampler(MagFilter::Nearest, MinFilter::NearestMipmapNearest);
    let mut checked = 0;
    for d in [1.0, 1.5, 2.0, 3.7, 8.0, 16.0, 30.0] {
        for deg in [0.0f64, 30.0, 60.0, 75.0] {
            for (x, y) in [(0.0, 0.0), (100.0, 0.0), (-60.0, 40.0), (20.0, 90.0)] {
                let Some((uv, dx, dy)) = plane_tc(256.0, d, deg.to_radians(), 1.0, x, y) else {
                    continue;
                };
                // ρ = max(|(u_x W, v_x H)|, |(u_y W, v_y H)|), in f64.
                let rho = (dx[0] * w as f64)
                    .hypot(dx[1] * h as f64)
                    .max((dy[0] * w as f64).hypot(dy[1] * h as f64));
                let want = rho.log2();
                let tc = TexCoord {
                    uv: Vec2::new(uv[0] as f32, uv[1] as f32),
                    duv_dx: Vec2::new(dx[0] as f32, dx[1] as f32),
                    duv_dy: Vec2::new(dy[0] as f32, dy[1] as f32),
                };
                let got = lod(&tc, w, h, 0.0) as f64;
                assert!(
                    (got - want).abs() < 1.0 / 64.0,
                    "d={d} θ={deg}: λ {got} vs {want}"
                );
                // Trilinear returns R = λ/16 for 0 < λ ≤ q.
                let c = tex.sample_tc(tri, &tc);
                let expect = want.clamp(0.0, q);
                assert!(
                    (c[0] as f64 * 16.0 - expect).abs() < 1.0 / 64.0,
                    "d={d} θ={deg} ({x},{y}): trilinear level {} vs λ {want}",
                    c[0] * 16.0
                );
                // Nearest-mipmap-nearest returns level ⌈λ + ½⌉ − 1 (away from a switch).
                let frac = (want - want.floor() - 0.5).abs();
                if want > 0.0 && frac > 1.0 / 64.0 {
                    let k = if want <= 0.5 {
                        0.0
                    } else {
                        ((want + 0.5).ceil() - 1.0).min(q)
                    };
                    let c = tex.sample_tc(nmn, &tc);
                    assert_eq!(c[0] as f64 * 16.0, k, "d={d} θ={deg}: level for λ {want}");
                }
                checked += 1;
            }
        }
    }
    assert!(checked >= 100, "{checked}");
    // The head-on plane at distance d: ρ = W·d/(f·size) exactly, λ = log2 d here.
    let (_, dx, dy) = plane_tc(256.0, 8.0, 0.0, 1.0, 0.0, 0.0).unwrap();
    assert!((dx[0] - 8.0 / 256.0).abs() < 1e-12 && dx[1] == 0.0);
    assert!((dy[1] + 8.0 / 256.0).abs() < 1e-12 && dy[0] == 0.0);
    // Tilted 60°: v is stretched by 1/cos 60° = 2 at the centre: one level more.
    let (_, _, dy) = plane_tc(256.0, 8.0, 60f64.to_radians(), 1.0, 0.0, 0.0).unwrap();
    assert!((dy[1].abs() - 16.0 / 256.0).abs() < 1e-12, "{dy:?}");
}

#[test]
fn the_bias_shifts_lambda_by_exactly_its_value() {
    let (w, h) = (256u32, 256u32);
    let tex = level_coded(w, h);
    let tc = TexCoord {
        uv: Vec2::new(0.3, 0.6),
        duv_dx: Vec2::new(6.0 / 256.0, 1.0 / 256.0),
        duv_dy: Vec2::new(-0.5 / 256.0, 3.0 / 256.0),
    };
    let base = lod(&tc, w, h, 0.0);
    for bias in [-1.5f32, -0.25, 0.5, 1.0, 2.75] {
        assert_eq!(lod(&tc, w, h, bias), base + bias);
        let s = Sampler {
            lod_bias: bias,
            ..sampler(MagFilter::Linear, MinFilter::LinearMipmapLinear)
        };
        let r = tex.sample_tc(s, &tc)[0] * 16.0;
        assert!(
            (r - (base + bias)).abs() < 1e-5,
            "bias {bias}: {r} vs {}",
            base + bias
        );
    }
}

#[test]
fn a_one_by_one_texture_always_gives_its_texel() {
    let texel = [0.1f32, 0.7, 0.33, 0.9];
    let t = Texture::from_rgba_f32(1, 1, &texel).unwrap();
    for mag in [MagFilter::Nearest, MagFilter::Linear] {
        for min in MinFilter::ALL {
            for wrap in [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror] {
                let s = Sampler {
                    mag,
                    min,
                    wrap_u: wrap,
                    wrap_v: wrap,
                    lod_bias: 0.0,
                    ..Sampler::default()
                };
                for uv in [
                    [0.5, 0.5],
                    [0.0, 0.0],
                    [1.0, 1.0],
                    [-3.7, 12.25],
                    [0.999, 0.001],
                ] {
                    for l in [-5.0, 0.0, 0.3, 0.5, 1.0, 7.0, f32::INFINITY, f32::NAN] {
                        assert_eq!(t.sample(s, Vec2::from(uv), l), texel, "{s:?} {uv:?} {l}");
                    }
                }
            }
        }
    }
}

#[test]
fn trilinear_at_lambda_zero_equals_bilinear() {
    let mut seed = 7u64;
    let mut next = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 40) as f32 / (1u64 << 24) as f32
    };
    for (w, h) in [(64u32, 32u32), (31, 55)] {
        let data: Vec<f32> = (0..w * h * 4).map(|_| next()).collect();
        let t = Texture::from_rgba_f32(w, h, &data).unwrap();
        let tri = sampler(MagFilter::Linear, MinFilter::LinearMipmapLinear);
        let bil = sampler(MagFilter::Linear, MinFilter::Linear);
        for _ in 0..200 {
            let uv = Vec2::new(next() * 3.0 - 1.0, next() * 3.0 - 1.0);
            assert_eq!(t.sample(tri, uv, 0.0), t.sample(bil, uv, 0.0));
            // Just above 0 the minification path blends in a vanishing part of level 1.
            let a = t.sample(tri, uv, 1e-6);
            let b = t.sample(bil, uv, 1e-6);
            for k in 0..4 {
                assert!((a[k] - b[k]).abs() < 1e-5, "{a:?} vs {b:?}");
            }
        }
    }
}

#[test]
fn a_texture_mapped_one_to_one_selects_level_zero() {
    for (w, h) in [(256u32, 256u32), (127, 99), (3, 7)] {
        let tex = level_coded(w, h);
        let tc = TexCoord {
            uv: Vec2::new(0.25, 0.75),
            duv_dx: Vec2::new(1.0 / w as f32, 0.0),
            duv_dy: Vec2::new(0.0, -1.0 / h as f32),
        };
        let l = lod(&tc, w, h, 0.0);
        assert!(l.abs() < 1e-6, "{w}x{h}: λ = {l}");
        for min in MinFilter::ALL {
            let s = sampler(MagFilter::Nearest, min);
            assert_eq!(tex.sample_tc(s, &tc)[0], 0.0, "{w}x{h} {min:?}");
        }
    }
}

// ---------------------------------------------------------------- loading

#[test]
fn srgb_decode_known_values() {
    assert_eq!(srgb8_to_linear(0), 0.0);
    assert_eq!(srgb8_to_linear(255), 1.0);
    assert!((srgb8_to_linear(128) - 0.215_860_5).abs() < 1e-6);
    assert!((srgb8_to_linear(188) - 0.502_886_5).abs() < 1e-6);
    assert!((srgb8_to_linear(10) - 10.0 / 255.0 / 12.92).abs() < 1e-7);
    // Through a file: colour decoded, alpha and data textures linear.
    let dir = tmp_dir("srgb");
    let path = dir.join("grey.png");
    gloss::output::save_rgba8(&path, 2, 1, &[128, 128, 128, 128, 0, 255, 64, 255]).unwrap();
    let t = load(&path, ColorSpace::Srgb, &Limits::default()).unwrap();
    let c = t.level(0).unwrap().texel(0, 0);
    assert!((c[0] - 0.215_860_5).abs() < 1e-6, "{c:?}");
    assert!(
        (c[3] - 128.0 / 255.0).abs() < 1e-6,
        "alpha stays linear: {c:?}"
    );
    let c = t.level(0).unwrap().texel(1, 0);
    assert_eq!([c[0], c[1], c[3]], [0.0, 1.0, 1.0]);
    let t = load(&path, ColorSpace::Linear, &Limits::default()).unwrap();
    assert!((t.level(0).unwrap().texel(0, 0)[0] - 128.0 / 255.0).abs() < 1e-6);
}

fn names_file(e: &Error, path: &Path) -> bool {
    eprintln!("{e}");
    e.to_string().contains(&path.display().to_string())
}

#[test]
fn a_png_declaring_100000_squared_is_refused_before_allocation() {
    let dir = tmp_dir("bomb");
    let path = dir.join("bomb.png");
    png_declaring(&path, 100_000, 100_000);
    assert!(std::fs::metadata(&path).unwrap().len() < 200);
    let start = Instant::now();
    let e = load(&path, ColorSpace::Srgb, &Limits::default()).unwrap_err();
    assert!(
        start.elapsed() < Duration::from_secs(1),
        "{:?}",
        start.elapsed()
    );
    assert!(matches!(e, Error::Limit(_)), "{e:?}");
    assert!(names_file(&e, &path), "{e}");
    // Within the side limits but over the byte limit: still refused, still fast.
    let wide = Limits {
        max_width: 60_000,
        max_height: 60_000,
        ..Limits::default()
    };
    let big = dir.join("big.png");
    png_declaring(&big, 60_000, 60_000);
    let start = Instant::now();
    let e = load(&big, ColorSpace::Srgb, &wide).unwrap_err();
    assert!(e.to_string().contains("bytes"), "{e}");
    assert!(start.elapsed() < Duration::from_secs(1));
    assert!(matches!(e, Error::Limit(_)), "{e:?}");
    assert!(names_file(&e, &big), "{e}");
    // Sides over Texture::MAX_SIDE are refused whatever the limits say.
    let huge = Limits {
        max_width: u32::MAX,
        max_height: u32::MAX,
        max_bytes: u64::MAX,
        headers_only: false,
        memory_left: None,
    };
    let e = load(&path, ColorSpace::Srgb, &huge).unwrap_err();
    assert!(
        matches!(e, Error::Limit(_)) && names_file(&e, &path),
        "{e:?}"
    );
    // A caller's lower limit refuses an ordinary image.
    let ok = dir.join("ok.png");
    gloss::output::save_rgba8(&ok, 40, 30, &vec![90; 40 * 30 * 4]).unwrap();
    assert!(load(&ok, ColorSpace::Srgb, &Limits::default()).is_ok());
    let small = Limits {
        max_width: 32,
        ..Limits::default()
    };
    let e = load(&ok, ColorSpace::Srgb, &small).unwrap_err();
    assert!(matches!(e, Error::Limit(_)) && names_file(&e, &ok), "{e:?}");
    let tiny_bytes = Limits {
        max_bytes: 4096,
        ..Limits::default()
    };
    let e = load(&ok, ColorSpace::Srgb, &tiny_bytes).unwrap_err();
    assert!(matches!(e, Error::Limit(_)) && names_file(&e, &ok), "{e:?}");
}

#[test]
fn empty_truncated_and_missing_images_give_an_error_naming_the_file() {
    let dir = tmp_dir("bad");
    // 0×0 declared in the header.
    let empty = dir.join("empty.png");
    png_declaring(&empty, 0, 0);
    let e = load(&empty, ColorSpace::Srgb, &Limits::default()).unwrap_err();
    assert!(names_file(&e, &empty), "{e}");
    // A valid PNG cut in half.
    let full = dir.join("full.png");
    let noise: Vec<u8> = (0..64 * 64 * 4u32)
        .map(|k| (k.wrapping_mul(2654435761) >> 13) as u8)
        .collect();
    gloss::output::save_rgba8(&full, 64, 64, &noise).unwrap();
    let bytes = std::fs::read(&full).unwrap();
    let cut = dir.join("cut.png");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let e = load(&cut, ColorSpace::Srgb, &Limits::default()).unwrap_err();
    assert!(matches!(e, Error::Image { .. }), "{e:?}");
    assert!(names_file(&e, &cut), "{e}");
    // Only the signature and part of the header.
    let stub = dir.join("stub.png");
    std::fs::write(&stub, &bytes[..20]).unwrap();
    let e = load(&stub, ColorSpace::Srgb, &Limits::default()).unwrap_err();
    assert!(names_file(&e, &stub), "{e}");
    // Not an image at all, and a missing file.
    let junk = dir.join("junk.png");
    std::fs::write(&junk, b"this is not a png").unwrap();
    let e = load(&junk, ColorSpace::Srgb, &Limits::default()).unwrap_err();
    assert!(names_file(&e, &junk), "{e}");
    let missing = dir.join("missing.png");
    let e = load(&missing, ColorSpace::Srgb, &Limits::default()).unwrap_err();
    assert!(
        matches!(e, Error::Io { .. }) && names_file(&e, &missing),
        "{e:?}"
    );
}

#[test]
fn float_and_16_bit_images_load() {
    let dir = tmp_dir("float");
    // EXR: linear float kept as stored, even when read as "sRGB".
    let path = dir.join("f.exr");
    let img =
        image::Rgba32FImage::from_raw(2, 1, vec![2.5, 0.25, 0.0, 1.0, 0.5, 0.5, 0.5, 1.0]).unwrap();
    image::DynamicImage::ImageRgba32F(img).save(&path).unwrap();
    let t = load(&path, ColorSpace::Srgb, &Limits::default()).unwrap();
    assert_eq!(t.level(0).unwrap().texel(0, 0), [2.5, 0.25, 0.0, 1.0]);
    assert_eq!(t.level(1).unwrap().texel(0, 0), [1.5, 0.375, 0.25, 1.0]);
    // 16-bit PNG: decoded by the formula.
    let path = dir.join("g16.png");
    let img = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(1, 1, vec![32896u16]).unwrap();
    image::DynamicImage::ImageLuma16(img).save(&path).unwrap();
    let t = load(&path, ColorSpace::Srgb, &Limits::default()).unwrap();
    let c = t.level(0).unwrap().texel(0, 0);
    // 32896/65535 = 128/255 exactly.
    assert!(
        (c[0] - 0.215_860_5).abs() < 1e-6 && c[0] == c[2] && c[3] == 1.0,
        "{c:?}"
    );
}

#[test]
fn bmp_tga_jpeg_and_hdr_load_as_linear() {
    let dir = tmp_dir("formats");
    let px: Vec<u8> = (0..4 * 4).flat_map(|_| [128u8, 0, 255]).collect();
    let rgb = image::RgbImage::from_raw(4, 4, px).unwrap();
    for ext in ["bmp", "tga", "png", "jpg"] {
        let path = dir.join(format!("c.{ext}"));
        image::DynamicImage::ImageRgb8(rgb.clone())
            .save(&path)
            .unwrap();
        let t = load(&path, ColorSpace::Srgb, &Limits::default()).unwrap();
        let c = t.level(0).unwrap().texel(1, 2);
        // Lossless formats exactly; JPEG within its quantisation.
        let tol = if ext == "jpg" { 0.03 } else { 1e-6 };
        assert!((c[0] - 0.215_860_5).abs() < tol, "{ext}: {c:?}");
        assert!(
            c[1].abs() < tol && (c[2] - 1.0).abs() < tol && c[3] == 1.0,
            "{ext}: {c:?}"
        );
        assert_eq!((t.width(), t.height(), t.levels()), (4, 4, 3));
    }
    let path = dir.join("h.hdr");
    let img = image::Rgb32FImage::from_raw(
        2,
        2,
        vec![
            4.0, 0.5, 0.25, 4.0, 0.5, 0.25, 4.0, 0.5, 0.25, 4.0, 0.5, 0.25,
        ],
    )
    .unwrap();
    image::DynamicImage::ImageRgb32F(img).save(&path).unwrap();
    let t = load(&path, ColorSpace::Srgb, &Limits::default()).unwrap();
    // RGBE keeps 8 bits of mantissa: within 1 %.
    let c = t.level(1).unwrap().texel(0, 0);
    assert!(
        (c[0] - 4.0).abs() < 0.04 && (c[1] - 0.5).abs() < 0.005 && (c[2] - 0.25).abs() < 0.003,
        "{c:?}"
    );
}

/// Every PNG and JPEG under the shared assets (five progressive JPEGs among
/// them) loads, with the header's size, values in [0, 1], and a 1×1 level
/// equal to the linear mean of level 0 (the box filter keeps the mean).
#[test]
fn real_textures_load_progressive_jpeg_included() {
    let dir = assets_or_skip!("real_textures_load_progressive_jpeg_included");
    let mut files = Vec::new();
    let mut stack = vec![dir];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if let Some(ext) = p.extension().and_then(|x| x.to_str()) {
                if ["png", "jpg", "jpeg"].contains(&ext.to_ascii_lowercase().as_str()) {
                    files.push(p);
                }
            }
        }
    }
    files.sort();
    let mut progressive = 0;
    for f in &files {
        let bytes = std::fs::read(f).unwrap();
        // SOF2 marker: a progressive JPEG.
        if bytes.windows(2).any(|w| w == [0xFF, 0xC2]) && !f.to_string_lossy().ends_with(".png") {
            progressive += 1;
        }
        let (w, h) = image::image_dimensions(f).unwrap();
        let t = load(f, ColorSpace::Srgb, &Limits::default())
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert_eq!((t.width(), t.height()), (w, h), "{}", f.display());
        assert_eq!(t.levels(), gloss::testing::level_count(w, h));
        let base = t.level(0).unwrap().texels();
        assert!(
            base.iter().flatten().all(|v| (0.0..=1.0).contains(v)),
            "{}",
            f.display()
        );
        let mean = base.iter().map(|c| c[1] as f64).sum::<f64>() / base.len() as f64;
        let top = t.level(t.levels() - 1).unwrap().texel(0, 0)[1] as f64;
        assert!(
            (top - mean).abs() < 1e-4,
            "{}: {top} vs {mean}",
            f.display()
        );
    }
    assert!(files.len() >= 20, "{} files", files.len());
    assert!(progressive >= 5, "{progressive} progressive JPEGs");
}

/// `Limits::headers_only`: an image is read to its header, checked against
/// the limits, and stood in for by a 1×1 texture that knows its size; a
/// cube of stand-ins is checked by the faces' image sizes, a cross is cut
/// into stand-ins of its faces' size.
#[test]
fn headers_only_makes_stand_ins_of_the_images_size() {
    let png = |w: u32, h: u32| {
        let mut bytes = Vec::new();
        image::RgbImage::new(w, h)
            .write_to(
                &mut std::io::Cursor::new(&mut bytes),
                image::ImageFormat::Png,
            )
            .unwrap();
        bytes
    };
    let headers = Limits {
        headers_only: true,
        ..Limits::default()
    };
    let path = std::path::Path::new("wide.png");
    let t =
        gloss::image::load_from_memory(&png(300, 20), path, ColorSpace::Srgb, &headers).unwrap();
    assert_eq!((t.width(), t.height()), (1, 1));
    assert_eq!(
        (t.stands_in_for(), t.image_size()),
        (Some((300, 20)), (300, 20))
    );
    // Decoded, the same file is the real thing.
    let real =
        gloss::image::load_from_memory(&png(300, 20), path, ColorSpace::Srgb, &Limits::default())
            .unwrap();
    assert_eq!((real.stands_in_for(), real.image_size()), (None, (300, 20)));
    // The limits still hold, from the header.
    let narrow = Limits {
        max_width: 256,
        ..headers
    };
    let e = gloss::image::load_from_memory(&png(300, 20), path, ColorSpace::Srgb, &narrow)
        .unwrap_err()
        .to_string();
    assert!(e.contains("300x20 exceeds the limit 256x16384"), "{e}");
    // Six stand-ins of different sizes are no cube; a cross is cut by its size.
    let faces = [8, 8, 8, 8, 8, 16].map(|n| gloss::Texture::stand_in(n, n));
    let e = gloss::CubeMap::new(faces).unwrap_err().to_string();
    assert!(e.contains("face nz is 16x16"), "{e}");
    let cube = gloss::CubeMap::from_cross(&gloss::Texture::stand_in(64, 48)).unwrap();
    assert_eq!(cube.face(5).image_size(), (16, 16));
    assert!(gloss::CubeMap::from_cross(&gloss::Texture::stand_in(64, 40)).is_err());
}
