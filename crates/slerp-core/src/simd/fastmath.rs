#![allow(clippy::approx_constant, clippy::excessive_precision)] // fdlibm's split constants, digit for digit
//! Branch-free, vectorisable elementary functions accurate to about 1 ulp.
//!
//! The batch kernels evaluate these on small arrays of lanes so that the compiler turns them
//! into SIMD code; libm's `sin`/`atan2` are opaque calls that block vectorisation. No
//! fast-math: every operation is an IEEE operation in a fixed order, no fused multiply-add, so
//! results are identical whatever the instruction set the kernel was compiled for.
//!
//! The polynomials and reduction constants are those of the FreeBSD / Sun fdlibm `k_sin.c`,
//! `k_cos.c`, `e_rem_pio2.c` and `s_atan.c` (© 1993 Sun Microsystems: "Permission to use,
//! copy, modify, and distribute this software is freely granted, provided that this notice is
//! preserved."), rewritten with selects instead of branches.

const S1: f64 = -1.666_666_666_666_663_243_48e-01;
const S2: f64 = 8.333_333_333_322_489_461_24e-03;
const S3: f64 = -1.984_126_982_985_794_931_34e-04;
const S4: f64 = 2.755_731_370_707_006_767_89e-06;
const S5: f64 = -2.505_076_025_340_686_341_95e-08;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

const C1: f64 = 4.166_666_666_666_660_190_37e-02;
const C2: f64 = -1.388_888_888_887_410_957_49e-03;
const C3: f64 = 2.480_158_728_947_672_941_78e-05;
const C4: f64 = -2.755_731_435_139_066_330_35e-07;
const C5: f64 = 2.087_572_321_298_174_827_90e-09;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

const INVPIO2: f64 = 6.366_197_723_675_813_824_33e-01;
const PIO2_1: f64 = 1.570_796_326_734_125_614_17e+00;
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;

/// Round to nearest (ties to even) for |x| < 2^51, branch-free and vectorisable.
#[inline(always)]
pub fn rnint(x: f64) -> f64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5 · 2^52
    (x + MAGIC) - MAGIC
}

#[inline(always)]
fn ksin(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

#[inline(always)]
fn kcos(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// Largest |x| for which [`sin`] and [`sin_cos`] are accurate (their two-step Cody–Waite
/// reduction is exact up to about 5e5); kernels route larger arguments to libm.
pub const SIN_RANGE: f64 = 1e5;

/// `sin(x)` to about 1 ulp for |x| ≤ [`SIN_RANGE`].
#[inline(always)]
pub fn sin(x: f64) -> f64 {
    sin_cos(x).0
}

/// `(sin x, cos x)` to about 1 ulp each, one reduction for both.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let f = rnint(x * INVPIO2);
    let t = x - f * PIO2_1;
    let w = f * PIO2_2;
    let r = t - w;
    let w = f * PIO2_2T - ((t - r) - w);
    let y0 = r - w;
    let y1 = (r - y0) - w;
    let q = f - 4.0 * rnint(f * 0.25 - 0.375);
    let s = ksin(y0, y1);
    let c = kcos(y0, y1);
    let even = (q == 0.0) | (q == 2.0);
    let sv = if even { s } else { c };
    let cv = if even { c } else { s };
    let sv = if q >= 2.0 { -sv } else { sv };
    let cv = if (q == 1.0) | (q == 2.0) { -cv } else { cv };
    (sv, cv)
}

/// `sin(x)/x`, with the series `1 − x²/6` below 1e-8 (where it equals the ratio to rounding).
#[inline(always)]
pub fn sinc(x: f64) -> f64 {
    let small = x.abs() < 1e-8;
    let big = sin(x) / x;
    if small {
        1.0 - x * x / 6.0
    } else {
        big
    }
}

const ATANHI: [f64; 4] = [
    4.636_476_090_008_060_935_15e-01,
    7.853_981_633_974_482_789_99e-01,
    9.827_937_232_473_290_540_82e-01,
    1.570_796_326_794_896_558_00e+00,
];
const ATANLO: [f64; 4] = [
    2.269_877_745_296_168_709_24e-17,
    3.061_616_997_868_383_017_93e-17,
    1.390_331_103_123_099_845_16e-17,
    6.123_233_995_736_766_035_87e-17,
];
const AT: [f64; 11] = [
    3.333_333_333_333_293_180_27e-01,
    -1.999_999_999_987_648_324_76e-01,
    1.428_571_427_250_346_637_11e-01,
    -1.111_111_040_546_235_578_80e-01,
    9.090_887_133_436_506_561_96e-02,
    -7.691_876_205_044_829_994_95e-02,
    6.661_073_137_387_531_206_69e-02,
    -5.833_570_133_790_573_486_45e-02,
    4.976_877_994_615_932_360_17e-02,
    -3.653_157_274_421_691_552_70e-02,
    1.628_582_011_536_578_236_23e-02,
];

/// `atan(z)` for `z ≥ 0` (including +∞), about 1 ulp.
#[inline(always)]
pub fn atan_pos(z: f64) -> f64 {
    atan2_pos(z, 1.0)
}

/// `atan2(y, x)` for `y ≥ 0`, `x ≥ 0`, not both zero (then 0); one division: the reduced
/// argument of each range is formed from `y` and `x` directly.
#[inline(always)]
pub fn atan2_pos(y: f64, x: f64) -> f64 {
    let r0 = y < 0.4375 * x;
    let r1 = y < 0.6875 * x;
    let r2 = y < 1.1875 * x;
    let r3 = y < 2.4375 * x;
    let (num, den) = if r0 {
        (y, x)
    } else if r1 {
        (2.0 * y - x, 2.0 * x + y)
    } else if r2 {
        (y - x, y + x)
    } else if r3 {
        (y - 1.5 * x, x + 1.5 * y)
    } else {
        (-x, y)
    };
    let (hi, lo) = if r0 {
        (0.0, 0.0)
    } else if r1 {
        (ATANHI[0], ATANLO[0])
    } else if r2 {
        (ATANHI[1], ATANLO[1])
    } else if r3 {
        (ATANHI[2], ATANLO[2])
    } else {
        (ATANHI[3], ATANLO[3])
    };
    let v = num / den;
    let zz = v * v;
    let w = zz * zz;
    let s1 = zz * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    let a = hi - ((v * (s1 + s2) - lo) - v);
    if y == 0.0 {
        0.0
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        (a - b).abs() / (f64::EPSILON * b.abs().max(f64::MIN_POSITIVE))
    }

    #[test]
    fn sin_matches_libm_to_about_one_ulp() {
        let mut worst: f64 = 0.0;
        let n = 200_000;
        for i in 0..n {
            let x = -40.0 + 80.0 * (i as f64 + 0.37) / n as f64;
            worst = worst.max(ulps(sin(x), x.sin()));
        }
        for k in -12..=12 {
            // near multiples of π/2, where the reduction matters
            let c = k as f64 * std::f64::consts::FRAC_PI_2;
            for d in [-1e-9, -1e-12, 0.0, 1e-12, 1e-9] {
                let x = c + d;
                if x.sin().abs() > 1e-300 {
                    worst = worst.max(ulps(sin(x), x.sin()));
                }
            }
        }
        assert!(worst <= 2.0, "worst sin error {worst} ulps");
    }

    #[test]
    fn atan_matches_libm_to_about_one_ulp() {
        let mut worst: f64 = 0.0;
        for i in 0..200_000 {
            let z = (i as f64 * 1e-4).powi(2) * 0.01;
            worst = worst.max(ulps(atan_pos(z), z.atan()));
            let y = 1e-300 * (i as f64 + 1.0);
            worst = worst.max(ulps(atan2_pos(y, 1.0), y.atan2(1.0)));
        }
        assert_eq!(atan_pos(f64::INFINITY), std::f64::consts::FRAC_PI_2);
        assert_eq!(atan2_pos(0.0, 0.0), 0.0);
        assert_eq!(atan2_pos(1.0, 0.0), std::f64::consts::FRAC_PI_2);
        assert!(worst <= 2.0, "worst atan error {worst} ulps");
    }

    #[test]
    fn rnint_rounds_half_to_even() {
        assert_eq!(rnint(2.5), 2.0);
        assert_eq!(rnint(3.5), 4.0);
        assert_eq!(rnint(-2.5), -2.0);
        assert_eq!(rnint(-0.4), 0.0);
    }
}
