//! [`F8`]: eight f32 lanes in one AVX2 register, each operation the one
//! `wide::f32x8` does on SSE2 (two registers), lane for lane, so that the
//! lighting kernel written over [`Lane8`] gives the same bits on either.
//! `pow` is `wide`'s `powf_simd` transcribed step by step, its multiply-adds
//! as a multiply and then an add (as `wide` does them without FMA), its
//! roundings with SSE2's conversions (as `wide` does them without SSE4.1).
//!
//! The methods are `#[inline(always)]` and meant only for code compiled with
//! `#[target_feature(enable = "avx2")]` on a CPU that has it (checked by
//! [`super::isa::Isa::supported`]); their intrinsics are inlined there.

use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

use super::lane8::Lane8;

/// Eight f32 lanes in a `__m256`.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub struct F8(pub __m256);

/// Eight i32 lanes in a `__m256i` (the bit tricks of `pow`).
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
struct I8(__m256i);

macro_rules! binop {
    ($t:ident, $tr:ident, $f:ident, $intr:ident) => {
        impl $tr for $t {
            type Output = $t;
            #[inline(always)]
            fn $f(self, o: $t) -> $t {
                // SAFETY: AVX2 code only (module docs).
                $t(unsafe { $intr(self.0, o.0) })
            }
        }
    };
}
binop!(F8, Add, add, _mm256_add_ps);
binop!(F8, Sub, sub, _mm256_sub_ps);
binop!(F8, Mul, mul, _mm256_mul_ps);
binop!(F8, Div, div, _mm256_div_ps);
binop!(F8, BitAnd, bitand, _mm256_and_ps);
binop!(F8, BitOr, bitor, _mm256_or_ps);
binop!(I8, Add, add, _mm256_add_epi32);
binop!(I8, BitOr, bitor, _mm256_or_si256);

impl Not for F8 {
    type Output = F8;
    #[inline(always)]
    fn not(self) -> F8 {
        // SAFETY: AVX2 code only (module docs).
        F8(unsafe { _mm256_xor_ps(self.0, _mm256_castsi256_ps(_mm256_set1_epi32(-1))) })
    }
}

impl Neg for F8 {
    type Output = F8;
    /// The sign bit flipped, as `wide`'s negation.
    #[inline(always)]
    fn neg(self) -> F8 {
        // SAFETY: AVX2 code only (module docs).
        F8(unsafe { _mm256_xor_ps(self.0, _mm256_set1_ps(-0.0)) })
    }
}

impl F8 {
    #[inline(always)]
    fn bits(self) -> I8 {
        // SAFETY: AVX2 code only (module docs).
        I8(unsafe { _mm256_castps_si256(self.0) })
    }
    #[inline(always)]
    fn cmp<const OP: i32>(self, o: F8) -> F8 {
        // SAFETY: AVX2 code only (module docs).
        F8(unsafe { _mm256_cmp_ps::<OP>(self.0, o.0) })
    }
    #[inline(always)]
    fn lt(self, o: F8) -> F8 {
        self.cmp::<_CMP_LT_OQ>(o)
    }
    #[inline(always)]
    fn ge(self, o: F8) -> F8 {
        self.cmp::<_CMP_GE_OQ>(o)
    }
    #[inline(always)]
    fn eq(self, o: F8) -> F8 {
        self.cmp::<_CMP_EQ_OQ>(o)
    }
    #[inline(always)]
    fn is_nan(self) -> F8 {
        self.cmp::<_CMP_UNORD_Q>(self)
    }
    #[inline(always)]
    fn movemask(self) -> i32 {
        // SAFETY: AVX2 code only (module docs).
        unsafe { _mm256_movemask_ps(self.0) }
    }
    #[inline(always)]
    fn any(self) -> bool {
        self.movemask() != 0
    }
    #[inline(always)]
    fn all(self) -> bool {
        self.movemask() == 0xff
    }
    #[inline(always)]
    fn abs(self) -> F8 {
        self & I8::splat(i32::MAX).float()
    }
    /// cvtps2dq: round to nearest even (the default MXCSR), 0x8000_0000
    /// where out of range or NaN.
    #[inline(always)]
    fn cvt(self) -> I8 {
        // SAFETY: AVX2 code only (module docs).
        I8(unsafe { _mm256_cvtps_epi32(self.0) })
    }
    /// `wide`'s SSE2 `round_ties_even`: through i32, `self` where that
    /// overflows.
    #[inline(always)]
    fn round_ties_even(self) -> F8 {
        let mi = self.cvt();
        let f = mi.float_value();
        let mask = mi.eq(I8::splat(i32::MIN)).float();
        mask.select(self, f)
    }
    /// `wide`'s SSE2 `round_int`.
    #[inline(always)]
    fn round_int(self) -> I8 {
        let non_nan = self & self.eq(self);
        let flip = self.ge(F8::splat(2147483648.0)).bits();
        flip.xor(non_nan.cvt())
    }
    #[inline(always)]
    fn exponent(self) -> F8 {
        let pow2_23 = F8::splat(8388608.0);
        let bias = F8::splat(127.0);
        let c = self.bits().shr_logical::<23>() | pow2_23.bits();
        c.float() - (pow2_23 + bias)
    }
    #[inline(always)]
    fn fraction_2(self) -> F8 {
        let t = self.bits().and(I8::splat(0x007F_FFFF)) | I8::splat(0x3F00_0000);
        t.float()
    }
    #[inline(always)]
    fn is_zero_or_subnormal(self) -> F8 {
        self.bits()
            .and(I8::splat(0x7F80_0000))
            .eq(I8::splat(0))
            .float()
    }
    #[inline(always)]
    fn is_sign_negative(self) -> F8 {
        let sign = I8::splat(i32::MIN);
        self.bits().and(sign).eq(sign).float()
    }
    #[inline(always)]
    fn is_finite(self) -> F8 {
        let m = I8::splat(0xFF00_0000u32 as i32);
        !self.bits().shl::<1>().and(m).eq(m).float()
    }
    #[inline(always)]
    fn infinity() -> F8 {
        I8::splat(0x7F80_0000).float()
    }
    #[inline(always)]
    fn nan_pow() -> F8 {
        I8::splat(0x7FC0_0000 | 0x101 & 0x003F_FFFF).float()
    }
}

impl I8 {
    #[inline(always)]
    fn splat(x: i32) -> I8 {
        // SAFETY: AVX2 code only (module docs).
        I8(unsafe { _mm256_set1_epi32(x) })
    }
    #[inline(always)]
    fn float(self) -> F8 {
        // SAFETY: AVX2 code only (module docs).
        F8(unsafe { _mm256_castsi256_ps(self.0) })
    }
    /// The lanes converted to f32 (cvtdq2ps).
    #[inline(always)]
    fn float_value(self) -> F8 {
        // SAFETY: AVX2 code only (module docs).
        F8(unsafe { _mm256_cvtepi32_ps(self.0) })
    }
    #[inline(always)]
    fn and(self, o: I8) -> I8 {
        // SAFETY: AVX2 code only (module docs).
        I8(unsafe { _mm256_and_si256(self.0, o.0) })
    }
    #[inline(always)]
    fn xor(self, o: I8) -> I8 {
        // SAFETY: AVX2 code only (module docs).
        I8(unsafe { _mm256_xor_si256(self.0, o.0) })
    }
    #[inline(always)]
    fn eq(self, o: I8) -> I8 {
        // SAFETY: AVX2 code only (module docs).
        I8(unsafe { _mm256_cmpeq_epi32(self.0, o.0) })
    }
    #[inline(always)]
    fn gt(self, o: I8) -> I8 {
        // SAFETY: AVX2 code only (module docs).
        I8(unsafe { _mm256_cmpgt_epi32(self.0, o.0) })
    }
    #[inline(always)]
    fn shl<const N: i32>(self) -> I8 {
        // SAFETY: AVX2 code only (module docs).
        I8(unsafe { _mm256_slli_epi32::<N>(self.0) })
    }
    #[inline(always)]
    fn shr_logical<const N: i32>(self) -> I8 {
        // SAFETY: AVX2 code only (module docs).
        I8(unsafe { _mm256_srli_epi32::<N>(self.0) })
    }
    #[inline(always)]
    fn shr_arith<const N: i32>(self) -> I8 {
        // SAFETY: AVX2 code only (module docs).
        I8(unsafe { _mm256_srai_epi32::<N>(self.0) })
    }
}

impl Lane8 for F8 {
    #[inline(always)]
    fn splat(x: f32) -> F8 {
        // SAFETY: AVX2 code only (module docs).
        F8(unsafe { _mm256_set1_ps(x) })
    }
    #[inline(always)]
    fn from_array(a: [f32; 8]) -> F8 {
        // SAFETY: reads the eight floats of `a`.
        F8(unsafe { _mm256_loadu_ps(a.as_ptr()) })
    }
    #[inline(always)]
    fn to_array(self) -> [f32; 8] {
        let mut a = [0f32; 8];
        // SAFETY: writes the eight floats of `a`.
        unsafe { _mm256_storeu_ps(a.as_mut_ptr(), self.0) };
        a
    }
    #[inline(always)]
    fn rgb1(c: [F8; 3]) -> [[f32; 4]; 8] {
        // SAFETY: AVX2 code only (module docs); the stores write the 32
        // floats of `out`.
        unsafe {
            let [r, g, b] = c.map(|v| v.0);
            let one = _mm256_set1_ps(1.0);
            // Per 128-bit half: rg = r0 g0 r1 g1 | …, b1 = b0 1 b1 1 | …
            let (rg_lo, rg_hi) = (_mm256_unpacklo_ps(r, g), _mm256_unpackhi_ps(r, g));
            let (b1_lo, b1_hi) = (_mm256_unpacklo_ps(b, one), _mm256_unpackhi_ps(b, one));
            // Pixels 0, 1 | 4, 5; 2, 3 | 6, 7 (pairs of floats moved whole).
            let p01 = _mm256_shuffle_ps::<0x44>(rg_lo, b1_lo);
            let p11 = _mm256_shuffle_ps::<0xee>(rg_lo, b1_lo);
            let p23 = _mm256_shuffle_ps::<0x44>(rg_hi, b1_hi);
            let p33 = _mm256_shuffle_ps::<0xee>(rg_hi, b1_hi);
            let mut out = [[0f32; 4]; 8];
            let o = out.as_mut_ptr() as *mut f32;
            // p01 = pixel 0 | pixel 4, p11 = pixel 1 | pixel 5, p23 = 2 | 6, p33 = 3 | 7.
            _mm256_storeu_ps(o, _mm256_permute2f128_ps::<0x20>(p01, p11));
            _mm256_storeu_ps(o.add(8), _mm256_permute2f128_ps::<0x20>(p23, p33));
            _mm256_storeu_ps(o.add(16), _mm256_permute2f128_ps::<0x31>(p01, p11));
            _mm256_storeu_ps(o.add(24), _mm256_permute2f128_ps::<0x31>(p23, p33));
            out
        }
    }
    #[inline(always)]
    fn sqrt(self) -> F8 {
        // SAFETY: AVX2 code only (module docs).
        F8(unsafe { _mm256_sqrt_ps(self.0) })
    }
    #[inline(always)]
    fn gt(self, o: F8) -> F8 {
        self.cmp::<_CMP_GT_OQ>(o)
    }
    #[inline(always)]
    fn select(self, t: F8, f: F8) -> F8 {
        // SAFETY: AVX2 code only (module docs).
        F8(unsafe { _mm256_blendv_ps(f.0, t.0, self.0) })
    }
    /// maxps returns its second operand where either is NaN; `wide` keeps
    /// `self` where `o` is NaN.
    #[inline(always)]
    fn max(self, o: F8) -> F8 {
        // SAFETY: AVX2 code only (module docs).
        o.is_nan()
            .select(self, F8(unsafe { _mm256_max_ps(self.0, o.0) }))
    }
    #[inline(always)]
    fn min(self, o: F8) -> F8 {
        // SAFETY: AVX2 code only (module docs).
        o.is_nan()
            .select(self, F8(unsafe { _mm256_min_ps(self.0, o.0) }))
    }

    /// `wide::f32x8::powf_simd`, step by step (see the module docs).
    #[inline(always)]
    // The constants are `wide`'s as written there; they round to the same f32s.
    #[allow(clippy::excessive_precision)]
    fn pow(self, n: F8) -> F8 {
        let c = F8::splat;
        // (a * b) + c, a − (b * c) and (a * b) − c: `wide`'s mul_add,
        // mul_neg_add and mul_sub without FMA.
        let mul_add = |a: F8, b: F8, d: F8| a * b + d;
        let mul_neg_add = |a: F8, b: F8, d: F8| d - a * b;
        let mul_sub = |a: F8, b: F8, d: F8| a * b - d;
        let (ln2f_hi, ln2f_lo) = (c(0.693359375), c(-2.12194440e-4));
        let p = [
            c(3.3333331174E-1),
            c(-2.4999993993E-1),
            c(2.0000714765E-1),
            c(-1.6668057665E-1),
            c(1.4249322787E-1),
            c(-1.2420140846E-1),
            c(1.1676998740E-1),
            c(-1.1514610310E-1),
            c(7.0376836292E-2),
        ];
        let e = [
            c(1.0 / 2.0),
            c(1.0 / 6.0),
            c(1.0 / 24.0),
            c(1.0 / 120.0),
            c(1.0 / 720.0),
            c(1.0 / 5040.0),
        ];
        let (one, half) = (c(1.0), c(0.5));
        let (ln_2, log2_e) = (c(std::f32::consts::LN_2), c(std::f32::consts::LOG2_E));

        let x1 = self.abs();
        let x = x1.fraction_2();
        let mask = x.gt(c(std::f32::consts::SQRT_2) * half);
        let x = (!mask).select(x + x, x);
        let x = x - one;
        let x2 = x * x;
        // polynomial_8!
        let lg1 = {
            let x4 = x2 * x2;
            let x8 = x4 * x4;
            mul_add(
                x4,
                mul_add(x2, mul_add(p[7], x, p[6]), mul_add(x, p[5], p[4])),
                mul_add(
                    x8,
                    p[8],
                    mul_add(x2, mul_add(x, p[3], p[2]), mul_add(x, p[1], p[0])),
                ),
            )
        };
        let lg1 = lg1 * x2 * x;

        let ef = x1.exponent();
        let ef = mask.select(ef + one, ef);
        let e1 = (ef * n).round_ties_even();
        let yr = mul_sub(ef, n, e1);

        let lg = mul_neg_add(half, x2, x) + lg1;
        let x2_err = mul_sub(half * x, x, half * x2);
        let lg_err = mul_add(half, x2, lg - x) - lg1;

        let e2 = (lg * n * log2_e).round_ties_even();
        let v = mul_sub(lg, n, e2 * ln2f_hi);
        let v = mul_neg_add(e2, ln2f_lo, v);
        let v = v - mul_sub(lg_err + x2_err, n, yr * ln_2);

        let x = v;
        let e3 = (x * log2_e).round_ties_even();
        let x = mul_neg_add(e3, ln_2, x);
        let x2 = x * x;
        // polynomial_5!(x, p2expf … p7expf)
        let poly = {
            let x4 = x2 * x2;
            mul_add(
                mul_add(e[3], x, e[2]),
                x2,
                mul_add(mul_add(e[5], x, e[4]), x4, mul_add(e[1], x, e[0])),
            )
        };
        let z = mul_add(x2, poly, x + one);

        let ee = e1 + e2 + e3;
        let ei = ee.round_int();
        let ej = ei + z.bits().shr_arith::<23>();

        let overflow = ej.gt(I8::splat(0x0FF)).float() | ee.gt(c(300.0));
        let underflow = I8::splat(0).gt(ej).float() | ee.lt(c(-300.0));

        let z = (z.bits() + ei.shl::<23>()).float();
        let z = underflow.select(c(0.0), z);
        let z = overflow.select(F8::infinity(), z);

        let x_zero = self.is_zero_or_subnormal();
        let z = x_zero.select(
            n.lt(c(0.0))
                .select(F8::infinity(), n.eq(c(0.0)).select(one, c(0.0))),
            z,
        );

        let x_sign = self.is_sign_negative();
        let z = if x_sign.any() {
            let yi = n.eq(n.round_ties_even());
            let y_odd = n.round_int().shl::<31>().float();
            let z1 = yi.select(z | y_odd, self.eq(c(0.0)).select(z, F8::nan_pow()));
            x_sign.select(z1, z)
        } else {
            z
        };

        let e_finite = ee.is_finite();
        if (self.is_finite() & n.is_finite() & (e_finite | x_zero)).all() {
            return z;
        }
        (self.is_nan() | n.is_nan()).select(self + n, z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simd::isa::Isa;

    /// `pow` against `wide`'s `powf_simd` on the baseline, bit for bit, over
    /// random bases and exponents of every magnitude and the special values
    /// (zeros, subnormals, infinities, NaN, negative bases, integer
    /// exponents).
    #[test]
    fn pow_is_wides_bit_for_bit() {
        if !Isa::Avx2.supported() {
            eprintln!("skipped: this CPU has no AVX2, so the AVX2 lanes cannot run here");
            return;
        }
        let special = [
            0.0f32,
            -0.0,
            1e-40,
            -1e-40,
            1.0,
            -1.0,
            2.0,
            -2.0,
            0.5,
            3.0,
            -3.0,
            1e-30,
            1e30,
            f32::MAX,
            f32::MIN_POSITIVE,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            200.0,
            1e-5,
        ];
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut bits = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let mut checked = 0;
        for round in 0..200_000 {
            let pick = |r: u64, k: usize| -> f32 {
                match r % 4 {
                    0 => special[(r >> 8) as usize % special.len()],
                    1 => f32::from_bits((r >> 16) as u32),
                    // Shading's range: s in (0, 1], shininess 1 … 1000.
                    2 => ((r >> 20) as u32 as f32 / u32::MAX as f32).max(1e-30),
                    _ => ((r >> 24) % 1000) as f32 + k as f32 * 0.25,
                }
            };
            let x: [f32; 8] = std::array::from_fn(|k| pick(bits(), k));
            let n: [f32; 8] = std::array::from_fn(|k| {
                if round % 3 == 0 {
                    pick(bits(), k)
                } else {
                    1.0 + ((bits() >> 30) % 500) as f32
                }
            });
            let want = wide::f32x8::from(x)
                .powf_simd(wide::f32x8::from(n))
                .to_array();
            let got = F8::from_array(x).pow(F8::from_array(n)).to_array();
            for k in 0..8 {
                let same =
                    want[k].to_bits() == got[k].to_bits() || (want[k].is_nan() && got[k].is_nan());
                assert!(
                    same,
                    "pow({}, {}): wide {} avx2 {}",
                    x[k], n[k], want[k], got[k]
                );
                checked += 1;
            }
        }
        assert_eq!(checked, 1_600_000);
    }

    /// max, min and select as `wide`'s, NaN and signed zeros included.
    #[test]
    fn max_min_select_are_wides() {
        if !Isa::Avx2.supported() {
            eprintln!("skipped: this CPU has no AVX2, so the AVX2 lanes cannot run here");
            return;
        }
        let v = [0.0f32, -0.0, 1.0, -1.0, f32::NAN, f32::INFINITY, -5.0, 3.5];
        for r in 0..8 {
            let a: [f32; 8] = std::array::from_fn(|k| v[(k + r) % 8]);
            let b: [f32; 8] = std::array::from_fn(|k| v[(3 * k + r) % 8]);
            let (wa, wb) = (wide::f32x8::from(a), wide::f32x8::from(b));
            let (fa, fb) = (F8::from_array(a), F8::from_array(b));
            let same = |w: wide::f32x8, f: F8| {
                let (w, f) = (w.to_array(), f.to_array());
                (0..8).all(|k| w[k].to_bits() == f[k].to_bits())
            };
            assert!(same(Lane8::max(wa, wb), fa.max(fb)));
            assert!(same(Lane8::min(wa, wb), fa.min(fb)));
            assert!(same(Lane8::gt(wa, wb), fa.gt(fb)));
            assert!(same(
                Lane8::gt(wa, wb).select(wa, wb),
                fa.gt(fb).select(fa, fb)
            ));
            assert!(same(-wa, -fa));
            assert!(same(Lane8::sqrt(wa), fa.sqrt()));
        }
    }

    /// The transpose to pixels moves every lane to its place, on both lane types.
    #[test]
    fn rgb1_puts_each_lane_in_its_pixel() {
        if !Isa::Avx2.supported() {
            eprintln!("skipped: this CPU has no AVX2, so the AVX2 lanes cannot run here");
            return;
        }
        let c: [[f32; 8]; 3] =
            std::array::from_fn(|k| std::array::from_fn(|l| (10 * k + l) as f32 + 0.5));
        let want: [[f32; 4]; 8] = std::array::from_fn(|l| [c[0][l], c[1][l], c[2][l], 1.0]);
        assert_eq!(F8::rgb1(c.map(F8::from_array)), want);
        assert_eq!(<wide::f32x8 as Lane8>::rgb1(c.map(wide::f32x8::from)), want);
    }
}
