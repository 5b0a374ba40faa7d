//! The transcendental functions of every stage — sines, tangents, arc
//! functions, powers, exponentials and logarithms — from one pure-Rust
//! implementation, the `libm` crate, on every target (conventions §3,
//! "The same bytes everywhere"). The platform's own differ in the last bit
//! for some arguments (glibc's on Linux, the compiler's builtins in
//! WebAssembly, Apple's libm), so frames made with them would differ
//! between the command line and the browser lab. `sqrt`, `floor`, `round`,
//! `abs`, `min`, `max` and `mul_add` are exactly rounded by IEEE 754 on
//! every target and stay the standard library's. `tests/layers.rs` checks
//! that no other module calls the standard library's versions. A leaf
//! module.

/// f32 or f64, with libm's functions for each.
pub trait Real: Copy {
    #[doc(hidden)]
    fn sin_(self) -> Self;
    #[doc(hidden)]
    fn cos_(self) -> Self;
    #[doc(hidden)]
    fn tan_(self) -> Self;
    #[doc(hidden)]
    fn asin_(self) -> Self;
    #[doc(hidden)]
    fn atan2_(self, x: Self) -> Self;
    #[doc(hidden)]
    fn pow_(self, e: Self) -> Self;
    #[doc(hidden)]
    fn exp2_(self) -> Self;
    #[doc(hidden)]
    fn log2_(self) -> Self;
    #[doc(hidden)]
    fn log10_(self) -> Self;
    #[doc(hidden)]
    fn hypot_(self, y: Self) -> Self;
    #[doc(hidden)]
    fn one() -> Self;
    #[doc(hidden)]
    fn mul_(self, o: Self) -> Self;
    #[doc(hidden)]
    fn recip_(self) -> Self;
}

macro_rules! real {
    ($t:ty, $sin:ident, $cos:ident, $tan:ident, $asin:ident, $atan2:ident,
     $pow:ident, $exp2:ident, $log2:ident, $log10:ident, $hypot:ident) => {
        impl Real for $t {
            #[inline(always)]
            fn sin_(self) -> $t {
                libm::$sin(self)
            }
            #[inline(always)]
            fn cos_(self) -> $t {
                libm::$cos(self)
            }
            #[inline(always)]
            fn tan_(self) -> $t {
                libm::$tan(self)
            }
            #[inline(always)]
            fn asin_(self) -> $t {
                libm::$asin(self)
            }
            #[inline(always)]
            fn atan2_(self, x: $t) -> $t {
                libm::$atan2(self, x)
            }
            #[inline(always)]
            fn pow_(self, e: $t) -> $t {
                libm::$pow(self, e)
            }
            #[inline(always)]
            fn exp2_(self) -> $t {
                libm::$exp2(self)
            }
            #[inline(always)]
            fn log2_(self) -> $t {
                libm::$log2(self)
            }
            #[inline(always)]
            fn log10_(self) -> $t {
                libm::$log10(self)
            }
            #[inline(always)]
            fn hypot_(self, y: $t) -> $t {
                libm::$hypot(self, y)
            }
            #[inline(always)]
            fn one() -> $t {
                1.0
            }
            #[inline(always)]
            fn mul_(self, o: $t) -> $t {
                self * o
            }
            #[inline(always)]
            fn recip_(self) -> $t {
                1.0 / self
            }
        }
    };
}
real!(f32, sinf, cosf, tanf, asinf, atan2f, powf, exp2f, log2f, log10f, hypotf);
real!(f64, sin, cos, tan, asin, atan2, pow, exp2, log2, log10, hypot);

/// sin x (x in radians).
#[inline(always)]
pub fn sin<T: Real>(x: T) -> T {
    x.sin_()
}
/// cos x (x in radians).
#[inline(always)]
pub fn cos<T: Real>(x: T) -> T {
    x.cos_()
}
/// (sin x, cos x), each as [`sin`] and [`cos`] give it.
#[inline(always)]
pub fn sin_cos<T: Real>(x: T) -> (T, T) {
    (x.sin_(), x.cos_())
}
/// tan x (x in radians).
#[inline(always)]
pub fn tan<T: Real>(x: T) -> T {
    x.tan_()
}
/// arcsin x in [−π/2, π/2].
#[inline(always)]
pub fn asin<T: Real>(x: T) -> T {
    x.asin_()
}
/// The angle of (x, y) from the +x axis, in (−π, π] (std's `y.atan2(x)`).
#[inline(always)]
pub fn atan2<T: Real>(y: T, x: T) -> T {
    y.atan2_(x)
}
/// x^e.
#[inline(always)]
pub fn powf<T: Real>(x: T, e: T) -> T {
    x.pow_(e)
}
/// x^n by repeated squaring (LLVM's `powi` is the platform's, and may
/// differ): exact for powers of two that stay normal.
#[inline(always)]
pub fn powi<T: Real>(x: T, n: i32) -> T {
    let mut base = x;
    let mut m = n.unsigned_abs();
    let mut r = if m & 1 == 1 { x } else { T::one() };
    while {
        m >>= 1;
        m != 0
    } {
        base = base.mul_(base);
        if m & 1 == 1 {
            r = r.mul_(base);
        }
    }
    if n < 0 {
        r.recip_()
    } else {
        r
    }
}
/// 2^x.
#[inline(always)]
pub fn exp2<T: Real>(x: T) -> T {
    x.exp2_()
}
/// log₂ x.
#[inline(always)]
pub fn log2<T: Real>(x: T) -> T {
    x.log2_()
}
/// log₁₀ x.
#[inline(always)]
pub fn log10<T: Real>(x: T) -> T {
    x.log10_()
}
/// √(x² + y²) without overflow.
#[inline(always)]
pub fn hypot<T: Real>(x: T, y: T) -> T {
    x.hypot_(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A few known answers, and powi against exact powers.
    #[test]
    fn known_answers() {
        assert_eq!(sin(0.0f32), 0.0);
        assert_eq!(cos(0.0f64), 1.0);
        assert_eq!(atan2(1.0f64, 1.0), std::f64::consts::FRAC_PI_4);
        assert_eq!(powi(2.0f32, -24), 1.0 / 16_777_216.0);
        assert_eq!(powi(3.0f32, 4), 81.0);
        assert_eq!(powi(1.5f64, 0), 1.0);
        assert_eq!(powi(-2.0f32, 3), -8.0);
        assert_eq!(exp2(10.0f64), 1024.0);
        assert_eq!(log2(1024.0f32), 10.0);
        assert_eq!(log10(1000.0f64), 3.0);
        assert_eq!(hypot(3.0f32, 4.0), 5.0);
        assert!((powf(2.0f32, 0.5) - std::f32::consts::SQRT_2).abs() <= f32::EPSILON);
        assert!((asin(1.0f32) - std::f32::consts::FRAC_PI_2).abs() <= f32::EPSILON);
    }
}
