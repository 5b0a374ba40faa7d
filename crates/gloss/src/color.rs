//! Colour encodings: linear light ↔ sRGB and 8-bit codes (conventions §3).
//!
//! A leaf module: it imports nothing of the crate. Everything Gloss stores
//! and computes is linear light; sRGB appears only where bytes come in (an
//! 8-bit colour texture) or go out (an 8-bit picture). The sRGB curve
//! (IEC 61966-2-1) is written once, in [`srgb_decode`], for f32 and f64
//! alike; encoding to 8 bits goes through one [`SrgbEncoder`], exact
//! round-to-nearest of the curve without a `powf` per value.
//!
//! Before the encoding, a [`DisplayTransform`] may expose and tone-map the
//! linear values (conventions §3, "Exposure and tone mapping"): each
//! operator takes linear Rec. 709 RGB (after the exposure scale 2^stops)
//! and returns linear RGB in [0, 1]; alpha is never touched. With exposure
//! 0 and [`ToneMap::None`] the transform is the identity and the bytes are
//! those of a frame without one.

use std::sync::OnceLock;

/// How the linear framebuffer is written to 8-bit output (conventions §3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Encoding {
    /// sRGB transfer function after clamping to [0, 1].
    #[default]
    Srgb,
    /// The linear values, clamped and rounded (what OpenGL without sRGB does).
    Linear,
}

/// How the stored values of an image are to be read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ColorSpace {
    /// Colour textures (diffuse, specular, environment): sRGB-encoded.
    Srgb,
    /// Data textures (height, normal): the values as stored.
    Linear,
}

/// The two precisions the sRGB curve is evaluated in: f32 for texels, f64
/// for the encoder's decision thresholds. One formula serves both.
pub trait Real: Copy + PartialOrd {
    #[doc(hidden)]
    fn c(x: f64) -> Self;
    #[doc(hidden)]
    fn pow(self, e: Self) -> Self;
    #[doc(hidden)]
    fn add(self, o: Self) -> Self;
    #[doc(hidden)]
    fn div(self, o: Self) -> Self;
}

macro_rules! real {
    ($t:ty) => {
        impl Real for $t {
            #[inline(always)]
            fn c(x: f64) -> $t {
                x as $t
            }
            #[inline(always)]
            fn pow(self, e: $t) -> $t {
                crate::math::powf(self, e)
            }
            #[inline(always)]
            fn add(self, o: $t) -> $t {
                self + o
            }
            #[inline(always)]
            fn div(self, o: $t) -> $t {
                self / o
            }
        }
    };
}
real!(f32);
real!(f64);

/// The sRGB decoding curve: an encoded value in [0, 1] to linear light,
/// `e / 12.92` up to 0.04045, `((e + 0.055) / 1.055)^2.4` above.
#[inline]
pub fn srgb_decode<F: Real>(e: F) -> F {
    if e <= F::c(0.040_45) {
        e.div(F::c(12.92))
    } else {
        e.add(F::c(0.055)).div(F::c(1.055)).pow(F::c(2.4))
    }
}

/// The sRGB decoding curve in f32 (see [`srgb_decode`]).
#[inline]
pub fn srgb_to_linear(v: f32) -> f32 {
    srgb_decode(v)
}

/// round(255 · clamp(v, 0, 1)); NaN gives 0.
#[inline(always)]
pub fn linear_to_u8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// The 256 linear values of the 8-bit sRGB codes.
fn srgb8_table() -> &'static [f32; 256] {
    static TABLE: OnceLock<[f32; 256]> = OnceLock::new();
    TABLE.get_or_init(|| std::array::from_fn(|k| srgb_to_linear(k as f32 / 255.0)))
}

/// The linear value of the 8-bit sRGB code `k` (e.g. 128 → 0.2158605).
#[inline]
pub fn srgb8_to_linear(k: u8) -> f32 {
    srgb8_table()[k as usize]
}

/// The linear RGBA texel of the 8-bit RGBA pixel `p`: the colour channels
/// decoded by `space`, alpha always linear (k / 255). How every 8-bit image
/// becomes texels, from a file or from an array.
#[inline]
pub fn rgba8_to_linear(p: [u8; 4], space: ColorSpace) -> [f32; 4] {
    let c = |k: u8| match space {
        ColorSpace::Srgb => srgb8_to_linear(k),
        ColorSpace::Linear => k as f32 / 255.0,
    };
    [c(p[0]), c(p[1]), c(p[2]), p[3] as f32 / 255.0]
}

/// Exact 8-bit sRGB encoding without a `powf` per value: code k is chosen
/// when the linear value lies between the decoded midpoints of k−1/k and
/// k/k+1, i.e. the code is round(255 · encode(v)) with the curve in f64.
pub struct SrgbEncoder {
    /// thresholds[k] = linear value of the sRGB code k + 0.5 (in f64, then f32).
    thresholds: [f32; 255],
}

impl SrgbEncoder {
    /// The one encoder, built on first use.
    pub fn get() -> &'static SrgbEncoder {
        static ENCODER: OnceLock<SrgbEncoder> = OnceLock::new();
        ENCODER.get_or_init(|| SrgbEncoder {
            thresholds: std::array::from_fn(|k| srgb_decode((k as f64 + 0.5) / 255.0) as f32),
        })
    }

    /// The code whose interval holds `v`: 0 for v ≤ 0 and NaN, 255 for v ≥ 1.
    #[inline(always)]
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(v > 0)` is true for NaN, on purpose.
    pub fn encode(&self, v: f32) -> u8 {
        if !(v > 0.0) {
            return 0;
        }
        // Number of thresholds ≤ v.
        self.thresholds.partition_point(|&t| t <= v) as u8
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The encoder against the curve evaluated in f64 for every f16-spaced
    /// value in [0, 1] (all 2^16 bit patterns that land there), and every
    /// 8-bit code decoded and encoded again.
    #[test]
    fn encoder_matches_f64_curve_and_round_trips() {
        let enc = SrgbEncoder::get();
        let encode_f64 = |v: f64| -> u8 {
            let e = if v <= 0.003_130_8 {
                12.92 * v
            } else {
                1.055 * v.powf(1.0 / 2.4) - 0.055
            };
            (e.clamp(0.0, 1.0) * 255.0).round() as u8
        };
        let mut checked = 0;
        for bits in 0u16..=u16::MAX {
            let v = f16_to_f32(bits);
            if !(0.0..=1.0).contains(&v) {
                continue;
            }
            assert_eq!(
                enc.encode(v),
                encode_f64(v as f64),
                "v = {v:e} (f16 {bits:#06x})"
            );
            checked += 1;
        }
        // 0 and 15360 (= 1.0) and every positive pattern between; -0 too.
        assert_eq!(checked, 15361 + 1);
        for k in 0..=255u8 {
            assert_eq!(enc.encode(srgb8_to_linear(k)), k, "code {k}");
        }
        assert_eq!(enc.encode(f32::NAN), 0);
        assert_eq!(enc.encode(-1.0), 0);
        assert_eq!(enc.encode(7.0), 255);
    }

    /// The f32 and f64 curves are one formula: they agree to f32 rounding.
    #[test]
    fn decode_precisions_agree() {
        for k in 0..=1000 {
            let e = k as f64 / 1000.0;
            let a = srgb_decode(e as f32) as f64;
            let b = srgb_decode(e);
            assert!((a - b).abs() <= 1e-6 * b.max(1e-3), "e = {e}: {a} vs {b}");
        }
        assert_eq!(srgb8_to_linear(0), 0.0);
        assert_eq!(srgb8_to_linear(255), 1.0);
        // The constants reach f32 as the f32 literals would (no double
        // rounding through f64), so the f32 curve is the one it always was.
        for (c64, c32) in [
            (0.040_45, 0.040_45f32),
            (12.92, 12.92),
            (0.055, 0.055),
            (1.055, 1.055),
            (2.4, 2.4),
        ] {
            assert_eq!(f32::c(c64), c32);
        }
    }

    /// `encode_row` (four pixels a step where it can) gives `encode`'s
    /// bytes, pixel by pixel, for every transform kind and row length,
    /// special values (NaN, ±0, ±∞, the rounding edges) included.
    #[test]
    fn encode_row_equals_encode() {
        let specials = [
            f32::NAN,
            -0.0,
            0.0,
            -1.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            0.5 / 255.0,
            0.5f32.next_down() / 255.0,
            1.0,
            1.0f32.next_up(),
            254.5 / 255.0,
            f32::MIN_POSITIVE,
            0.25,
            0.5,
            7.0,
        ];
        let mut values: Vec<f32> = specials.to_vec();
        let mut x = 0x1234_5678u32;
        for _ in 0..4000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            values.push((x % 1_300_000) as f32 / 1_000_000.0 - 0.1);
        }
        let pixels: Vec<[f32; 4]> = values
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect();
        let shifted: Vec<[f32; 4]> = pixels.iter().map(|p| [p[1], p[2], p[3], p[0]]).collect();
        for t in [
            DisplayTransform::from(Encoding::Linear),
            DisplayTransform::from(Encoding::Srgb),
            DisplayTransform {
                exposure: 1.0,
                tone_map: ToneMap::Aces,
                encoding: Encoding::Linear,
                floats_too: false,
            },
        ] {
            let enc = Rgba8Encoder::new(&t);
            for src in [&pixels, &shifted] {
                for len in [0, 1, 3, 4, 5, 7, 8, 9, src.len()] {
                    let mut got = vec![7u8; 4 * len];
                    enc.encode_row(&src[..len], &mut got);
                    let want: Vec<u8> = src[..len].iter().flat_map(|c| enc.encode(*c)).collect();
                    assert_eq!(got, want, "{t:?}, {len} pixels");
                }
            }
        }
    }

    /// IEEE half to single, exact (subnormals included).
    fn f16_to_f32(h: u16) -> f32 {
        let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
        let exp = ((h >> 10) & 0x1f) as i32;
        let man = (h & 0x3ff) as f32;
        sign * match exp {
            0 => man * crate::math::powi(2f32, -24),
            31 if man == 0.0 => f32::INFINITY,
            31 => f32::NAN,
            e => (1.0 + man / 1024.0) * crate::math::powi(2f32, e - 15),
        }
    }
}

// ------------------------------------------------ exposure and tone mapping

/// The tone curve of [`DisplayTransform`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum ToneMap {
    /// No curve: values are clamped to [0, 1] by the encoding.
    #[default]
    None,
    /// Reinhard's global operator per channel, c / (1 + c) (Reinhard et al.
    /// 2002, eq. 3, applied to R, G and B as three.js does).
    Reinhard,
    /// The ACES filmic fit of Stephen Hill (the RRT + sRGB ODT fitted with
    /// two 3×3 matrices and a rational curve; three.js's `ACESFilmic`
    /// without its 1/0.6 exposure bias).
    Aces,
    /// AgX (Troy Sobotka), the "minimal" fit of Benjamin Wrensch: an inset
    /// matrix, log2 encoding over [−12.47393, 4.026069] EV, a 6th-order
    /// polynomial of the default contrast, the outset matrix, then a 2.2
    /// power back to linear.
    Agx,
}

impl ToneMap {
    /// The curve applied to one linear RGB value (already exposed).
    pub fn apply(self, c: [f32; 3]) -> [f32; 3] {
        match self {
            ToneMap::None => c,
            ToneMap::Reinhard => c.map(|v| {
                let v = v.max(0.0);
                v / (1.0 + v)
            }),
            ToneMap::Aces => aces(c),
            ToneMap::Agx => agx(c),
        }
    }
}

/// How the linear frame becomes display values: `2^exposure`, then the
/// tone curve, then the transfer function of `encoding`. What
/// [`Framebuffer::to_rgba8`](crate::Framebuffer::to_rgba8) and
/// [`output::save`](crate::output::save) take; an [`Encoding`] alone is
/// the transform with no exposure and no curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisplayTransform {
    /// Stops: linear values are multiplied by 2^exposure first.
    pub exposure: f32,
    /// The tone curve.
    pub tone_map: ToneMap,
    /// The transfer function of 8-bit output.
    pub encoding: Encoding,
    /// Whether float output (EXR, HDR) gets the exposure and the curve too;
    /// by default it is the linear frame as rendered.
    pub floats_too: bool,
}

impl From<Encoding> for DisplayTransform {
    fn from(encoding: Encoding) -> Self {
        DisplayTransform {
            exposure: 0.0,
            tone_map: ToneMap::None,
            encoding,
            floats_too: false,
        }
    }
}

impl DisplayTransform {
    /// True when the transform leaves every value as it is (before encoding).
    pub fn is_identity(&self) -> bool {
        self.exposure == 0.0 && self.tone_map == ToneMap::None
    }

    /// The exposed, tone-mapped linear RGB of `c` (alpha kept).
    #[inline]
    pub fn apply(&self, c: [f32; 4]) -> [f32; 4] {
        self.mapper()(c)
    }

    /// [`DisplayTransform::apply`] with 2^exposure worked out once, for a
    /// whole frame's pixels.
    pub fn mapper(&self) -> impl Fn([f32; 4]) -> [f32; 4] + Copy + Send + Sync {
        let m = Mapper::of(self);
        move |c: [f32; 4]| m.apply(c)
    }

    /// 2^exposure (exact for whole stops).
    pub fn scale(&self) -> f32 {
        crate::math::exp2(self.exposure as f64) as f32
    }
}

/// A [`DisplayTransform`]'s exposure and curve with 2^exposure worked out
/// once: what [`DisplayTransform::mapper`] and [`Rgba8Encoder`] apply.
#[derive(Clone, Copy, Debug)]
struct Mapper {
    identity: bool,
    scale: f32,
    curve: ToneMap,
}

impl Mapper {
    fn of(t: &DisplayTransform) -> Mapper {
        Mapper {
            identity: t.is_identity(),
            scale: t.scale(),
            curve: t.tone_map,
        }
    }

    /// The exposed, tone-mapped linear RGB of `c` (alpha kept).
    #[inline(always)]
    fn apply(&self, c: [f32; 4]) -> [f32; 4] {
        if self.identity {
            return c;
        }
        let s = self.scale;
        let [r, g, b] = self.curve.apply([c[0] * s, c[1] * s, c[2] * s]);
        [r, g, b, c[3]]
    }
}

/// The one 8-bit encoding of a linear RGBA pixel (conventions §3): the
/// [`DisplayTransform`]'s exposure and tone curve, then each colour channel
/// through the transfer function of its [`Encoding`] ([`SrgbEncoder`] or
/// [`linear_to_u8`]), alpha always linearly. `Framebuffer::to_rgba8` and the
/// tile pass's fused resolve (`Renderer::render_rgba8`) both encode every
/// pixel with [`Rgba8Encoder::encode`], so their bytes are one.
#[derive(Clone, Copy)]
pub struct Rgba8Encoder {
    map: Mapper,
    encoding: Encoding,
    srgb: &'static SrgbEncoder,
}

impl Rgba8Encoder {
    /// The encoder of `transform`.
    pub fn new(transform: &DisplayTransform) -> Rgba8Encoder {
        Rgba8Encoder {
            map: Mapper::of(transform),
            encoding: transform.encoding,
            srgb: SrgbEncoder::get(),
        }
    }

    /// The 8-bit RGBA of the linear RGBA pixel `c`.
    #[inline(always)]
    pub fn encode(&self, c: [f32; 4]) -> [u8; 4] {
        let c = self.map.apply(c);
        let e = |v: f32| match self.encoding {
            Encoding::Srgb => self.srgb.encode(v),
            Encoding::Linear => linear_to_u8(v),
        };
        [e(c[0]), e(c[1]), e(c[2]), linear_to_u8(c[3])]
    }

    /// Encodes the pixels `src` into `dst` (4 bytes a pixel, as many
    /// pixels): [`Rgba8Encoder::encode`] pixel by pixel, except that
    /// without exposure and curve, linearly encoded, all four channels are
    /// [`linear_to_u8`] and go four pixels at a time through SSE2 (part of
    /// x86-64), the same IEEE operations and bytes (tested against
    /// `encode`, special values included).
    #[inline]
    pub fn encode_row(&self, src: &[[f32; 4]], dst: &mut [u8]) {
        let n = src.len().min(dst.len() / 4);
        let (src, dst) = (&src[..n], &mut dst[..4 * n]);
        #[cfg(target_arch = "x86_64")]
        if self.map.identity && self.encoding == Encoding::Linear {
            return linear_row_sse2(src, dst);
        }
        for (o, c) in dst.chunks_exact_mut(4).zip(src) {
            o.copy_from_slice(&self.encode(*c));
        }
    }
}

/// [`linear_to_u8`] of every channel of `src` into `dst` (4 bytes a
/// pixel, `dst.len() == 4 · src.len()`), four pixels a step: `max(v, 0)`
/// (0 for NaN, as `clamp`'s NaN gives 0 below), `min(·, 1)`, × 255, + ½,
/// truncated (`cvttps2dq`), as `linear_to_u8`'s `as u8` of a value in
/// [½, 255.5]. Never a fused multiply-add (conventions §3).
#[cfg(target_arch = "x86_64")]
fn linear_row_sse2(src: &[[f32; 4]], dst: &mut [u8]) {
    use std::arch::x86_64::*;
    // The stores below rely on it (once a row: checked in every build).
    assert_eq!(dst.len(), 4 * src.len());
    let quads = src.len() / 4;
    // SAFETY: SSE2 is part of x86-64; every load reads 4 floats of one
    // pixel of `src` and every store writes 16 (or 4) bytes inside `dst`.
    unsafe {
        let (zero, one) = (_mm_setzero_ps(), _mm_set1_ps(1.0));
        let (scale, half) = (_mm_set1_ps(255.0), _mm_set1_ps(0.5));
        let code = |p: *const [f32; 4]| {
            let v = _mm_min_ps(_mm_max_ps(_mm_loadu_ps(p as *const f32), zero), one);
            _mm_cvttps_epi32(_mm_add_ps(_mm_mul_ps(v, scale), half))
        };
        let (s, d) = (src.as_ptr(), dst.as_mut_ptr());
        for q in 0..quads {
            let p = s.add(4 * q);
            let lo = _mm_packs_epi32(code(p), code(p.add(1)));
            let hi = _mm_packs_epi32(code(p.add(2)), code(p.add(3)));
            _mm_storeu_si128(d.add(16 * q) as *mut __m128i, _mm_packus_epi16(lo, hi));
        }
        for i in 4 * quads..src.len() {
            let c = code(s.add(i));
            let b = _mm_packus_epi16(_mm_packs_epi32(c, c), _mm_packs_epi32(c, c));
            let word = _mm_cvtsi128_si32(b);
            std::ptr::copy_nonoverlapping(&word as *const i32 as *const u8, d.add(4 * i), 4);
        }
    }
}

/// 3×3 matrix (rows) times a column vector, in f32, in a fixed order.
#[inline]
fn mul(m: &[[f32; 3]; 3], c: [f32; 3]) -> [f32; 3] {
    m.map(|row| row[0] * c[0] + row[1] * c[1] + row[2] * c[2])
}

/// Hill's ACES fit: sRGB → ACES AP1-ish (input matrix), the RRT + ODT
/// rational fit, back to sRGB (output matrix), clamped to [0, 1].
fn aces(c: [f32; 3]) -> [f32; 3] {
    const INPUT: [[f32; 3]; 3] = [
        [0.597_19, 0.354_58, 0.048_23],
        [0.076_00, 0.908_34, 0.015_66],
        [0.028_40, 0.133_83, 0.837_77],
    ];
    const OUTPUT: [[f32; 3]; 3] = [
        [1.604_75, -0.531_08, -0.073_67],
        [-0.102_08, 1.108_13, -0.006_05],
        [-0.003_27, -0.072_76, 1.076_02],
    ];
    let v = mul(&INPUT, c.map(|x| x.max(0.0))).map(|v| {
        let a = v * (v + 0.024_578_6) - 0.000_090_537;
        let b = v * (0.983_729 * v + 0.432_951) + 0.238_081;
        a / b
    });
    mul(&OUTPUT, v).map(|x| x.clamp(0.0, 1.0))
}

/// Wrensch's minimal AgX, default look (see [`ToneMap::Agx`]).
fn agx(c: [f32; 3]) -> [f32; 3] {
    // Rows of the GLSL column-major matrices.
    const INSET: [[f32; 3]; 3] = [
        [0.842_479_06, 0.078_433_6, 0.079_223_745],
        [0.042_328_242, 0.878_468_6, 0.079_166_13],
        [0.042_375_655, 0.078_433_6, 0.879_143],
    ];
    const OUTSET: [[f32; 3]; 3] = [
        [1.196_879, -0.098_020_88, -0.099_029_74],
        [-0.052_896_85, 1.151_903_1, -0.098_961_18],
        [-0.052_971_635, -0.098_043_45, 1.151_073_7],
    ];
    const MIN_EV: f32 = -12.473_93;
    const MAX_EV: f32 = 4.026_069;
    let v = mul(&INSET, c.map(|x| x.max(0.0))).map(|v| {
        // log2(0) = −∞ clamps to MIN_EV: black stays black.
        let e = crate::math::log2(v).clamp(MIN_EV, MAX_EV);
        let x = (e - MIN_EV) / (MAX_EV - MIN_EV);
        let x2 = x * x;
        let x4 = x2 * x2;
        15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2 + 0.1191 * x
            - 0.002_32
    });
    mul(&OUTSET, v).map(|x| crate::math::powf(x.max(0.0), 2.2).min(1.0))
}
