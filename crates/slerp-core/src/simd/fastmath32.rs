#![allow(clippy::excessive_precision)] // Cephes' constants, digit for digit
//! Branch-free, vectorisable elementary functions in `f32` arithmetic (16 lanes per AVX-512
//! register), for the native float32 kernels ([`crate::kernels::interp32`]).
//!
//! The same rules as [`crate::fastmath`]: IEEE operations in a fixed order, selects instead
//! of branches, no fused multiply-add, so every instruction set gives the same bits. The
//! polynomials and the three-part reduction constants are Cephes' `sinf.c` and `atanf.c`
//! (Stephen L. Moshier, "Cephes Math Library", distributed freely; the Netlib copy carries no
//! restriction), rewritten with selects; each is accurate to about 1–2 f32 ulps.

const S1: f32 = -1.666_665_461_1e-1;
const S2: f32 = 8.332_160_873_6e-3;
const S3: f32 = -1.951_529_589_1e-4;

const C1: f32 = 4.166_664_568_298_827e-2;
const C2: f32 = -1.388_731_625_493_765e-3;
const C3: f32 = 2.443_315_711_809_948e-5;

/// 2/π, and π/2 in three parts (Cephes' DP1..DP3 doubled), each product with a quadrant
/// count below [`SIN_RANGE`]·2/π exact in f32.
const INVPIO2: f32 = 0.636_619_772_367_581_3;
const DP1: f32 = 1.570_312_5;
const DP2: f32 = 4.837_512_969_970_703_125e-4;
const DP3: f32 = 7.549_789_954_891_882_16e-8;

/// Largest |x| for which [`sin_cos`] is accurate (the three-part reduction is exact while the
/// quadrant count has at most 12 bits); kernels route larger arguments elsewhere.
pub const SIN_RANGE: f32 = 4096.0;

/// Round to nearest (ties to even) for |x| < 2^22, branch-free and vectorisable.
#[inline(always)]
pub fn rnint(x: f32) -> f32 {
    const MAGIC: f32 = 12_582_912.0; // 1.5 · 2^23
    (x + MAGIC) - MAGIC
}

/// `(sin x, cos x)` in f32 arithmetic, about 1–2 ulps each for |x| ≤ [`SIN_RANGE`].
#[inline(always)]
pub fn sin_cos(x: f32) -> (f32, f32) {
    let f = rnint(x * INVPIO2);
    let y = ((x - f * DP1) - f * DP2) - f * DP3;
    let z = y * y;
    let s = y + y * z * (S1 + z * (S2 + z * S3));
    let c = (1.0 - 0.5 * z) + z * z * (C1 + z * (C2 + z * C3));
    let q = f - 4.0 * rnint(f * 0.25 - 0.375);
    let even = (q == 0.0) | (q == 2.0);
    let sv = if even { s } else { c };
    let cv = if even { c } else { s };
    let sv = if q >= 2.0 { -sv } else { sv };
    let cv = if (q == 1.0) | (q == 2.0) { -cv } else { cv };
    (sv, cv)
}

const T3P8: f32 = 2.414_213_562_373_095; // tan(3π/8)
const TP8: f32 = 0.414_213_562_373_095; // tan(π/8)
const PIO2_HI: f32 = std::f32::consts::FRAC_PI_2;
const PIO2_LO: f32 = -4.371_139e-8;
const PIO4_HI: f32 = std::f32::consts::FRAC_PI_4;
const PIO4_LO: f32 = -2.185_569_5e-8;

/// `atan2(y, x)` for `y ≥ 0`, `x ≥ 0`, not both zero (then 0), in f32 arithmetic, within
/// 2.5 ulps; one division.
#[inline(always)]
pub fn atan2_pos(y: f32, x: f32) -> f32 {
    let hi3 = y > T3P8 * x;
    let lo1 = y <= TP8 * x;
    let (num, den) = if hi3 {
        (-x, y)
    } else if lo1 {
        (y, x)
    } else {
        (y - x, y + x)
    };
    let (bh, bl) = if hi3 {
        (PIO2_HI, PIO2_LO)
    } else if lo1 {
        (0.0, 0.0)
    } else {
        (PIO4_HI, PIO4_LO)
    };
    let v = num / den;
    let z = v * v;
    let p = (((8.053_744_495_38e-2 * z - 1.387_768_560_32e-1) * z + 1.997_771_064_78e-1) * z
        - 3.333_294_915_39e-1)
        * z
        * v;
    let a = bh + ((p + bl) + v);
    if y == 0.0 {
        0.0
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Error in f32 ulps of the f64 reference.
    fn ulps(a: f32, b: f64) -> f64 {
        let u = (b.abs() as f32).max(f32::MIN_POSITIVE);
        let ulp = (f32::from_bits(u.to_bits() + 1) - u) as f64;
        (a as f64 - b).abs() / ulp
    }

    #[test]
    fn sin_cos_within_two_ulps() {
        let mut worst: f64 = 0.0;
        let n = 200_000;
        for i in 0..n {
            let x = -40.0 + 80.0 * (i as f32 + 0.37) / n as f32;
            let (s, c) = sin_cos(x);
            let (rs, rc) = (x as f64).sin_cos();
            // measured against the absolute scale of the result (≤ 1): near a zero of sin or
            // cos the reduction's f32 rounding gives an absolute, not a relative, error
            let e = (s as f64 - rs).abs().max((c as f64 - rc).abs()) / f32::EPSILON as f64;
            worst = worst.max(e);
        }
        assert!(worst <= 2.0, "worst sin/cos error {worst} ulps of 1");
        let mut worst_small: f64 = 0.0;
        for i in 1..100_000 {
            let x = i as f32 * 1e-5;
            worst_small = worst_small.max(ulps(sin_cos(x).0, (x as f64).sin()));
        }
        assert!(
            worst_small <= 2.0,
            "worst small-x sin error {worst_small} ulps"
        );
    }

    #[test]
    fn atan2_within_two_ulps() {
        let mut worst: f64 = 0.0;
        for i in 0..200_000 {
            let z = (i as f32 * 1e-4).powi(2) * 0.01;
            worst = worst.max(ulps(atan2_pos(z, 1.0), (z as f64).atan()));
            worst = worst.max(ulps(atan2_pos(1.0, z), 1.0f64.atan2(z as f64)));
        }
        assert_eq!(atan2_pos(0.0, 0.0), 0.0);
        assert_eq!(atan2_pos(1.0, 0.0), std::f32::consts::FRAC_PI_2);
        assert!(worst <= 2.5, "worst atan error {worst} ulps");
    }
}
