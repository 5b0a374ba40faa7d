//! Criterion benches of texture lookups: nanoseconds per sample
//! (`Texture::sample_tc`, the renderer's one lookup entry) for every filter
//! on a 1024×1024 texture (11 levels).
//!
//! Each benchmark looks up a fixed set of [`SAMPLES`] pseudo-random
//! coordinates (SplitMix64, fixed seed: the same set on every run) whose
//! derivatives describe one footprint, rotated by a random angle per sample:
//! - `mag`: ρ = 0.5 texel per pixel (λ = −1), for the two magnification filters;
//! - `lambda0.5`: isotropic, ρ = √2 texels (λ = 0.5);
//! - `lambda2.5`: isotropic, ρ = 4√2 texels (λ = 2.5);
//! - `aniso8`: elongated 8:1, 16 × 2 texels (λ = 4 for the GL filters,
//!   which see only the longer axis; anisotropic probes at λ' = 1).
//!
//! The GL filters (the six minification filters of OpenGL) run on the three
//! minification footprints, anisotropic with `max_anisotropy` 4 and 16, EWA
//! with 16. Reported per sample (`Throughput::Elements`), so criterion's
//! "thrpt" is samples per second and the time ÷ [`SAMPLES`] is ns per sample.
//! The coordinates are scattered over the whole texture (a cold-ish cache per
//! lookup: level 0 is 16 MiB of f32 RGBA), the pessimistic case; a renderer's
//! neighbouring pixels read neighbouring texels. A second, `coherent`, set
//! walks the coordinates in scanline order (one texel-footprint step per
//! sample), for the trilinear filter only, to show the cache's share.
//!
//! Quick run (about a minute): `cargo bench -p gloss --bench texture -- --quick`;
//! one filter: `cargo bench -p gloss --bench texture -- trilinear`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use glam::Vec2;
use gloss::{MagFilter, MinFilter, Sampler, TexCoord, Texture, Wrap};

/// Lookups per benchmark iteration.
const SAMPLES: usize = 4096;
/// Side of the texture (level 0).
const SIDE: u32 = 1024;

/// SplitMix64, seeded (the same generator as the texture tests).
struct Rng(u64);
impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u32 << 24) as f32
    }
}

/// A 1024² texture of pseudo-random texels in [0, 1] (full mip chain).
fn texture() -> Texture {
    let mut rng = Rng(0x7E57_0001);
    let n = (SIDE * SIDE) as usize;
    let mut data = Vec::with_capacity(n * 4);
    for _ in 0..n {
        data.extend_from_slice(&[rng.f32(), rng.f32(), rng.f32(), 1.0]);
    }
    Texture::from_rgba_f32(SIDE, SIDE, &data).expect("a valid texture")
}

/// A footprint: its two screen steps in texels of level 0 before rotation.
#[derive(Clone, Copy)]
struct Footprint {
    name: &'static str,
    major: f32,
    minor: f32,
}

const MAG: Footprint = Footprint {
    name: "mag",
    major: 0.5,
    minor: 0.5,
};
const MIN_FOOTPRINTS: [Footprint; 3] = [
    Footprint {
        name: "lambda0.5",
        major: std::f32::consts::SQRT_2,
        minor: std::f32::consts::SQRT_2,
    },
    Footprint {
        name: "lambda2.5",
        major: 4.0 * std::f32::consts::SQRT_2,
        minor: 4.0 * std::f32::consts::SQRT_2,
    },
    Footprint {
        name: "aniso8",
        major: 16.0,
        minor: 2.0,
    },
];

/// [`SAMPLES`] coordinates scattered uniformly over [−2, 2)² (so REPEAT
/// wraps), each with the footprint's axes rotated by a random angle.
fn scattered(fp: Footprint, seed: u64) -> Vec<TexCoord> {
    let mut rng = Rng(seed);
    let texel = 1.0 / SIDE as f32;
    (0..SAMPLES)
        .map(|_| {
            let uv = Vec2::new(rng.f32() * 4.0 - 2.0, rng.f32() * 4.0 - 2.0);
            let (s, c) = (rng.f32() * std::f32::consts::TAU).sin_cos();
            TexCoord {
                uv,
                duv_dx: Vec2::new(c, s) * (fp.major * texel),
                duv_dy: Vec2::new(-s, c) * (fp.minor * texel),
            }
        })
        .collect()
}

/// [`SAMPLES`] coordinates in scanline order: 64 rows of 64 pixels, each
/// pixel one footprint step from the last (axis-aligned footprint).
fn coherent(fp: Footprint) -> Vec<TexCoord> {
    let texel = 1.0 / SIDE as f32;
    let (dx, dy) = (fp.major * texel, fp.minor * texel);
    (0..SAMPLES)
        .map(|k| {
            let (x, y) = ((k % 64) as f32, (k / 64) as f32);
            TexCoord {
                uv: Vec2::new(0.1 + x * dx, 0.9 - y * dy),
                duv_dx: Vec2::new(dx, 0.0),
                duv_dy: Vec2::new(0.0, -dy),
            }
        })
        .collect()
}

fn sampler(mag: MagFilter, min: MinFilter, max_anisotropy: f32) -> Sampler {
    Sampler {
        mag,
        min,
        wrap_u: Wrap::Repeat,
        wrap_v: Wrap::Repeat,
        lod_bias: 0.0,
        max_anisotropy,
    }
}

fn min_name(f: MinFilter) -> &'static str {
    match f {
        MinFilter::Nearest => "nearest",
        MinFilter::Linear => "linear",
        MinFilter::NearestMipmapNearest => "nearest_mipmap_nearest",
        MinFilter::LinearMipmapNearest => "linear_mipmap_nearest",
        MinFilter::NearestMipmapLinear => "nearest_mipmap_linear",
        MinFilter::LinearMipmapLinear => "trilinear",
        MinFilter::Anisotropic => "anisotropic",
        MinFilter::Ewa => "ewa",
    }
}

fn run_set(b: &mut criterion::Bencher<'_>, tex: &Texture, s: Sampler, set: &[TexCoord]) {
    b.iter(|| {
        let mut acc = 0.0f32;
        for tc in set {
            let c = tex.sample_tc(s, black_box(tc));
            acc += c[0] + c[1] + c[2] + c[3];
        }
        black_box(acc)
    })
}

fn lookups(c: &mut Criterion) {
    let tex = texture();
    let configure = |g: &mut criterion::BenchmarkGroup<'_, _>| {
        g.sample_size(20)
            .warm_up_time(Duration::from_millis(300))
            .measurement_time(Duration::from_secs(1))
            .throughput(Throughput::Elements(SAMPLES as u64));
    };

    // Magnification: λ = −1, the mag filter decides.
    {
        let set = scattered(MAG, 0x5EED_0000);
        let mut g = c.benchmark_group("texture_mag");
        configure(&mut g);
        for (name, mag) in [
            ("nearest", MagFilter::Nearest),
            ("linear", MagFilter::Linear),
        ] {
            let s = sampler(mag, MinFilter::LinearMipmapLinear, 1.0);
            g.bench_with_input(BenchmarkId::new(name, MAG.name), &set, |b, set| {
                run_set(b, &tex, s, set)
            });
        }
        g.finish();
    }

    // Minification: every filter on each footprint.
    for (k, fp) in MIN_FOOTPRINTS.into_iter().enumerate() {
        let set = scattered(fp, 0x5EED_0001 + k as u64);
        let mut g = c.benchmark_group(format!("texture_{}", fp.name));
        configure(&mut g);
        let mut filters: Vec<(String, Sampler)> = MinFilter::ALL
            .into_iter()
            .map(|f| (min_name(f).to_string(), sampler(MagFilter::Linear, f, 1.0)))
            .collect();
        for r in [4.0f32, 16.0] {
            filters.push((
                format!("anisotropic_x{r}"),
                sampler(MagFilter::Linear, MinFilter::Anisotropic, r),
            ));
        }
        filters.push((
            "ewa_x16".into(),
            sampler(MagFilter::Linear, MinFilter::Ewa, 16.0),
        ));
        for (name, s) in filters {
            g.bench_with_input(BenchmarkId::new(name, fp.name), &set, |b, set| {
                run_set(b, &tex, s, set)
            });
        }
        g.finish();
    }

    // Cache effect: trilinear on a scanline walk.
    {
        let mut g = c.benchmark_group("texture_coherent");
        configure(&mut g);
        let s = sampler(MagFilter::Linear, MinFilter::LinearMipmapLinear, 1.0);
        for fp in MIN_FOOTPRINTS {
            let set = coherent(fp);
            g.bench_with_input(BenchmarkId::new("trilinear", fp.name), &set, |b, set| {
                run_set(b, &tex, s, set)
            });
        }
        g.finish();
    }
}

criterion_group!(benches, lookups);
criterion_main!(benches);
