//! The vectorised half of [`super`]: branch-free per-item lanes of `from_euler` and
//! `as_euler` (fastmath sin/cos/atan2) and the batch kernels built on them.

use super::*;
use crate::fastmath;
use crate::interp::{rsqrt_near_one, unit_bounds};
use crate::lanes::{map_blocks, MapLane};

/// One-hot masks of an axis index, so that lanes pick components without indexing.
#[inline(always)]
fn onehot(a: usize) -> [f64; 3] {
    [
        (a == 0) as u8 as f64,
        (a == 1) as u8 as f64,
        (a == 2) as u8 as f64,
    ]
}

#[derive(Clone, Copy)]
struct FromEulerLane {
    m: [[f64; 3]; 3],
    intrinsic: bool,
    scale: f64,
}

#[inline(always)]
fn qmul(p: Quat, q: Quat) -> Quat {
    crate::quat::mul(p, q)
}

impl MapLane<3, 4> for FromEulerLane {
    #[inline(always)]
    fn lane(self, a: [f64; 3]) -> ([f64; 4], bool) {
        let mut e = [[0.0; 4]; 3];
        let mut far = false;
        for k in 0..3 {
            let h = 0.5 * self.scale * a[k];
            far |= !(h.abs() <= fastmath::SIN_RANGE);
            let (s, c) = fastmath::sin_cos(h);
            e[k] = [s * self.m[k][0], s * self.m[k][1], s * self.m[k][2], c];
        }
        let q = if self.intrinsic {
            qmul(qmul(e[0], e[1]), e[2])
        } else {
            qmul(qmul(e[2], e[1]), e[0])
        };
        (q, far)
    }
}

crate::dispatch! {
    fn from_euler_chunk<T: Real>(out: &mut [[T; 4]], angles: &[[T; 3]], start: usize, lane: FromEulerLane, flagged: &mut Vec<usize>) -> () {
        map_blocks(out, angles, start, lane, |i| flagged.push(i))
    }
}

/// Batch [`from_euler`]; `degrees` selects the unit of `angles`. Vectorised; angles whose
/// half exceeds the fast sine's range (and non-finite ones, which are an error) take the
/// libm path.
pub fn from_euler_into<T: Real>(
    out: &mut [[T; 4]],
    angles: &[[T; 3]],
    seq: EulerSeq,
    degrees: bool,
) -> Result<()> {
    check_len("angles", angles, out.len())?;
    let lane = FromEulerLane {
        m: [
            onehot(seq.axes[0]),
            onehot(seq.axes[1]),
            onehot(seq.axes[2]),
        ],
        intrinsic: seq.intrinsic,
        scale: if degrees {
            std::f64::consts::PI / 180.0
        } else {
            1.0
        },
    };
    crate::par::run(out, |start, chunk| {
        let mut flagged = Vec::new();
        from_euler_chunk(chunk, angles, start, lane, &mut flagged);
        for i in flagged {
            let mut a = load(at(angles, i));
            if !a.iter().all(|v| v.is_finite()) {
                return Err(CoreError::NonFinite {
                    arg: "angles",
                    index: i,
                });
            }
            if degrees {
                a = a.map(f64::to_radians);
            }
            chunk[i - start] = store(from_euler(seq, a));
        }
        Ok(())
    })
}

#[derive(Clone, Copy)]
struct AsEulerLane {
    i: usize,
    j: usize,
    k: usize,
    sign: f64,
    symmetric: bool,
    extrinsic: bool,
    first0: bool,
    scale: f64,
    lo: f64,
    hi: f64,
}

/// `atan2(y, x)` for all signs, branch-free (about 1 ulp), with libm's signed-zero rules
/// (`atan2(±0, −0) = ±π`, `atan2(±0, +0) = ±0`).
#[inline(always)]
fn atan2_any(y: f64, x: f64) -> f64 {
    let a = fastmath::atan2_pos(y.abs(), x.abs());
    let a = if x.is_sign_negative() {
        (std::f64::consts::PI - a) + 1.224_646_799_147_353_2e-16
    } else {
        a
    };
    a.copysign(y)
}

impl MapLane<4, 3> for AsEulerLane {
    #[inline(always)]
    fn lane(self, q: [f64; 4]) -> ([f64; 3], bool) {
        let x2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
        let r = rsqrt_near_one(x2);
        let q = [q[0] * r, q[1] * r, q[2] * r, q[3] * r];
        // a select on a lane-invariant index (not a one-hot sum, which loses the sign of -0)
        let pick = |a: usize| {
            if a == 0 {
                q[0]
            } else if a == 1 {
                q[1]
            } else {
                q[2]
            }
        };
        let (qi, qj, qk) = (pick(self.i), pick(self.j), pick(self.k) * self.sign);
        let w = q[3];
        let (a, b, c, d) = if self.symmetric {
            (w, qi, qj, qk)
        } else {
            (w - qj, qi + qk, qj + w, qk - qi)
        };
        let hab = (a * a + b * b).sqrt();
        let hcd = (c * c + d * d).sqrt();
        let mid = 2.0 * fastmath::atan2_pos(hcd, hab);
        let hs = atan2_any(b, a);
        let hd = atan2_any(d, c);
        let (g0, g2) = if self.first0 {
            (hs - hd, hs + hd)
        } else {
            (hs + hd, hs - hd)
        };
        let lock0 = hcd == 0.0;
        let lockpi = hab == 0.0;
        let e_sign = if self.extrinsic { -1.0 } else { 1.0 };
        let v0 = if lock0 {
            2.0 * hs
        } else if lockpi {
            2.0 * hd * e_sign
        } else {
            g0
        };
        let v2 = if lock0 | lockpi { 0.0 } else { g2 };
        // Tait–Bryan: the third angle's sign, the middle angle's offset
        let (v0, v2, v1) = if self.symmetric {
            (v0, v2, mid)
        } else if self.first0 {
            (v0, v2 * self.sign, mid - std::f64::consts::FRAC_PI_2)
        } else {
            (v0 * self.sign, v2, mid - std::f64::consts::FRAC_PI_2)
        };
        let wrap = |v: f64| {
            let pi = std::f64::consts::PI;
            if v < -pi {
                v + 2.0 * pi
            } else if v > pi {
                v - 2.0 * pi
            } else {
                v
            }
        };
        (
            [
                wrap(v0) * self.scale,
                wrap(v1) * self.scale,
                wrap(v2) * self.scale,
            ],
            !((x2 >= self.lo) & (x2 <= self.hi)),
        )
    }
}

crate::dispatch! {
    fn as_euler_chunk<T: Real>(out: &mut [[T; 3]], q: &[[T; 4]], start: usize, lane: AsEulerLane, flagged: &mut Vec<usize>) -> () {
        map_blocks(out, q, start, lane, |i| flagged.push(i))
    }
}

/// Batch [`as_euler`]; `degrees` selects the unit of the output. Vectorised.
pub fn as_euler_into<T: Real>(
    out: &mut [[T; 3]],
    q: &[[T; 4]],
    seq: EulerSeq,
    degrees: bool,
) -> Result<()> {
    check_len("q", q, out.len())?;
    let extrinsic = !seq.intrinsic;
    let ax = if extrinsic {
        seq.axes
    } else {
        [seq.axes[2], seq.axes[1], seq.axes[0]]
    };
    let (i, j) = (ax[0], ax[1]);
    let symmetric = ax[0] == ax[2];
    let k = if symmetric { 3 - i - j } else { ax[2] };
    let sign = ((i as i64 - j as i64) * (j as i64 - k as i64) * (k as i64 - i as i64) / 2) as f64;
    let (lo, hi) = unit_bounds(T::UNIT_TOL);
    let lane = AsEulerLane {
        i,
        j,
        k,
        sign,
        symmetric,
        extrinsic,
        first0: extrinsic,
        scale: if degrees {
            180.0 / std::f64::consts::PI
        } else {
            1.0
        },
        lo,
        hi,
    };
    crate::par::run(out, |start, chunk| {
        let mut flagged = Vec::new();
        as_euler_chunk(chunk, q, start, lane, &mut flagged);
        if let Some(&i) = flagged.first() {
            crate::batch::check_unit_item("q", q, i)?;
        }
        Ok(())
    })
}
