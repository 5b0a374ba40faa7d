//! Eight f32 lanes as one type the lighting kernel is written over
//! ([`Lane8`]), so that one source gives the baseline kernel (`wide::f32x8`:
//! two SSE2 registers on x86-64) and the AVX2 one ([`super::avx2::F8`]),
//! with the same bits lane by lane. Each operation is one IEEE operation per
//! lane (or a mask; negation flips the sign bit), and `pow` is `wide`'s `powf_simd` step for step, with
//! its multiply-adds unfused as `wide` does them without FMA.

use std::ops::{Add, BitAnd, Div, Mul, Neg, Sub};

/// Eight f32 lanes, with the operations of the lighting kernel.
pub trait Lane8:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + BitAnd<Output = Self>
    + Neg<Output = Self>
{
    /// Every lane `x`.
    fn splat(x: f32) -> Self;
    /// The lanes of `a`.
    fn from_array(a: [f32; 8]) -> Self;
    /// The lanes as an array.
    fn to_array(self) -> [f32; 8];
    /// The square root of each lane.
    fn sqrt(self) -> Self;
    /// All ones where `self > o` (false for NaN), else zero.
    fn gt(self, o: Self) -> Self;
    /// `t` where `self` (a mask) is all ones, `f` where zero.
    fn select(self, t: Self, f: Self) -> Self;
    /// As `f32x8::max`: the larger, and `self` where `o` is NaN.
    fn max(self, o: Self) -> Self;
    /// As `f32x8::min` (`self` where `o` is NaN).
    fn min(self, o: Self) -> Self;
    /// `wide`'s `powf_simd`, bit for bit.
    fn pow(self, n: Self) -> Self;
    /// The eight pixels `[c[0][l], c[1][l], c[2][l], 1.0]`, l = 0 … 7 (a
    /// transpose: the values are moved, not computed).
    #[inline(always)]
    fn rgb1(c: [Self; 3]) -> [[f32; 4]; 8] {
        let [r, g, b] = c.map(Self::to_array);
        std::array::from_fn(|l| [r[l], g[l], b[l], 1.0])
    }
}

impl Lane8 for wide::f32x8 {
    #[inline(always)]
    fn splat(x: f32) -> Self {
        wide::f32x8::splat(x)
    }
    #[inline(always)]
    fn from_array(a: [f32; 8]) -> Self {
        wide::f32x8::from(a)
    }
    #[inline(always)]
    fn to_array(self) -> [f32; 8] {
        wide::f32x8::to_array(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        wide::f32x8::sqrt(self)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Self {
        wide::f32x8::simd_gt(self, o)
    }
    #[inline(always)]
    fn select(self, t: Self, f: Self) -> Self {
        wide::f32x8::select(self, t, f)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        wide::f32x8::max(self, o)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        wide::f32x8::min(self, o)
    }
    #[inline(always)]
    fn pow(self, n: Self) -> Self {
        self.powf_simd(n)
    }
}
