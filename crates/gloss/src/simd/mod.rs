//! The lane vocabulary of the wide paths: [`Vec3x4`], four 3-vectors as
//! three `f32x4` (x, y, z), with glam's formulas for dot and cross written
//! lane-wise in glam's order, so each lane gets the bits of the scalar
//! `Vec3` expression; [`lane8::Lane8`], eight lanes as one type over which a
//! kernel is written once for every instruction set; and [`isa`], which
//! instruction set runs (chosen once per process). It uses nothing of the
//! crate but its error type.

pub mod isa;
pub mod lane8;
#[cfg(target_arch = "x86_64")]
pub mod avx2;

use glam::Vec3;
pub use wide::f32x4;

/// Four 3-vectors, one per lane: `[x, y, z]`, each four lanes wide.
pub type Vec3x4 = [f32x4; 3];

/// glam's `Vec3::dot`, four lanes: x·x′ + y·y′ + z·z′.
#[inline(always)]
pub fn dot(a: &Vec3x4, b: &Vec3x4) -> f32x4 {
    (a[0] * b[0]) + (a[1] * b[1]) + (a[2] * b[2])
}

/// glam's `Vec3::cross`, four lanes.
#[inline(always)]
pub fn cross(a: &Vec3x4, b: &Vec3x4) -> Vec3x4 {
    [
        a[1] * b[2] - b[1] * a[2],
        a[2] * b[0] - b[2] * a[0],
        a[0] * b[1] - b[0] * a[1],
    ]
}

/// Four vectors from their lanes as plain arrays (`[x, y, z]`, four each).
#[inline(always)]
pub fn from_arrays(v: [[f32; 4]; 3]) -> Vec3x4 {
    v.map(f32x4::from)
}

/// Lane `k` as a `Vec3`.
#[inline(always)]
pub fn lane(v: &Vec3x4, k: usize) -> Vec3 {
    Vec3::new(v[0].to_array()[k], v[1].to_array()[k], v[2].to_array()[k])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each lane of dot and cross is glam's scalar result, bit for bit.
    #[test]
    fn lanes_are_glam_bit_for_bit() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut r = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            ((seed >> 40) as f32 / (1u64 << 24) as f32 - 0.5) * 2e3
        };
        for _ in 0..1000 {
            let a: [Vec3; 4] = std::array::from_fn(|_| Vec3::new(r(), r(), r()));
            let b: [Vec3; 4] = std::array::from_fn(|_| Vec3::new(r(), r(), r()));
            let pack = |v: &[Vec3; 4]| {
                from_arrays(std::array::from_fn(|c| std::array::from_fn(|k| v[k][c])))
            };
            let (pa, pb) = (pack(&a), pack(&b));
            let d = dot(&pa, &pb).to_array();
            let c = cross(&pa, &pb);
            for k in 0..4 {
                assert_eq!(lane(&pa, k), a[k]);
                assert_eq!(d[k].to_bits(), a[k].dot(b[k]).to_bits());
                assert_eq!(
                    lane(&c, k).to_array().map(f32::to_bits),
                    a[k].cross(b[k]).to_array().map(f32::to_bits)
                );
            }
        }
    }
}
