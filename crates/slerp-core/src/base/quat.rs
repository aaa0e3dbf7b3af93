//! Quaternion algebra on `[f64; 4]` in **(x, y, z, w)** order, Hamilton product.
//!
//! A unit quaternion `q = (sin(θ/2)·n, cos(θ/2))` is the active rotation by angle θ about the
//! unit axis n; `q` and `-q` are the same rotation (the double cover).

/// A quaternion `[x, y, z, w]`.
pub type Quat = [f64; 4];

/// The identity rotation `[0, 0, 0, 1]`.
pub const IDENTITY: Quat = [0.0, 0.0, 0.0, 1.0];

/// Hamilton product `p q` (apply `q` first, then `p`).
#[inline(always)]
pub fn mul(p: Quat, q: Quat) -> Quat {
    let [px, py, pz, pw] = p;
    let [qx, qy, qz, qw] = q;
    [
        pw * qx + px * qw + py * qz - pz * qy,
        pw * qy - px * qz + py * qw + pz * qx,
        pw * qz + px * qy - py * qx + pz * qw,
        pw * qw - px * qx - py * qy - pz * qz,
    ]
}

/// Conjugate `(-x, -y, -z, w)`.
#[inline(always)]
pub fn conj(q: Quat) -> Quat {
    [-q[0], -q[1], -q[2], q[3]]
}

/// Euclidean dot product in R^4.
#[inline(always)]
pub fn dot(p: Quat, q: Quat) -> f64 {
    p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3]
}

/// Euclidean norm, without overflow or underflow for any finite input.
#[inline(always)]
pub fn norm(q: Quat) -> f64 {
    let s = dot(q, q);
    if plain_norm_ok(s) {
        s.sqrt()
    } else {
        scaled_norm(q)
    }
}

/// Whether [`norm`] of a quaternion whose squares sum to `s` is `s.sqrt()` (the squares
/// neither overflowed nor lost bits to underflow); else it rescales first. Batch kernels that
/// take `s.sqrt()` for a whole block where this holds give [`norm`]'s bits.
#[inline(always)]
pub fn plain_norm_ok(s: f64) -> bool {
    s.is_finite() && s > 1e-280
}

#[cold]
fn scaled_norm(q: Quat) -> f64 {
    let m = q.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if m == 0.0 || !m.is_finite() {
        return m;
    }
    // rescale by an exact power of two so that the squares neither overflow nor underflow
    // (1/m itself overflows for subnormal m)
    let (up, down) = if m < 1e-150 {
        (2f64.powi(600), 2f64.powi(-600))
    } else if m > 1e150 {
        (2f64.powi(-600), 2f64.powi(600))
    } else {
        (1.0, 1.0)
    };
    let r = scale(q, up);
    down * dot(r, r).sqrt()
}

/// `s q`.
#[inline(always)]
pub fn scale(q: Quat, s: f64) -> Quat {
    [q[0] * s, q[1] * s, q[2] * s, q[3] * s]
}

/// `p + q`.
#[inline(always)]
pub fn add(p: Quat, q: Quat) -> Quat {
    [p[0] + q[0], p[1] + q[1], p[2] + q[2], p[3] + q[3]]
}

/// `p - q`.
#[inline(always)]
pub fn sub(p: Quat, q: Quat) -> Quat {
    [p[0] - q[0], p[1] - q[1], p[2] - q[2], p[3] - q[3]]
}

/// `-q`.
#[inline(always)]
pub fn neg(q: Quat) -> Quat {
    [-q[0], -q[1], -q[2], -q[3]]
}

/// `q / |q|`. The zero quaternion gives NaN; batch callers validate first.
#[inline(always)]
pub fn normalize(q: Quat) -> Quat {
    let n = norm(q);
    [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
}

/// `conj(q) / |q|^2`, the multiplicative inverse.
#[inline(always)]
pub fn inverse(q: Quat) -> Quat {
    let n = norm(q);
    let c = conj(q);
    // divide twice by the norm to stay clear of overflow in |q|^2
    [c[0] / n / n, c[1] / n / n, c[2] / n / n, c[3] / n / n]
}

/// `sin(x)/x`, exact to rounding for every x (1 − x²/6 where that already rounds to 1).
#[inline(always)]
pub fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-8 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}

/// Norm of the vector part.
#[inline(always)]
fn vnorm(q: Quat) -> f64 {
    norm([q[0], q[1], q[2], 0.0])
}

/// `v / |v|` for any finite non-zero 3-vector: scaled first by an exact power of two, so that
/// subnormal and huge vectors give a unit result too (`[5e-324, 0, 0]` gives `[1, 0, 0]`;
/// dividing subnormal components by their rounded, subnormal norm can be ~10 % off unit).
#[inline]
pub fn unit3(v: [f64; 3]) -> [f64; 3] {
    let m = v[0].abs().max(v[1].abs()).max(v[2].abs());
    let s = if m < 1e-150 {
        2f64.powi(600)
    } else if m > 1e150 {
        2f64.powi(-600)
    } else {
        1.0
    };
    let w = [v[0] * s, v[1] * s, v[2] * s];
    let n = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    [w[0] / n, w[1] / n, w[2] / n]
}

/// Quaternion exponential `e^w (cos|v| + v̂ sin|v|)` of any quaternion `(v, w)`.
#[inline]
pub fn exp(q: Quat) -> Quat {
    let a = vnorm(q);
    let ew = q[3].exp();
    let s = ew * sinc(a);
    [q[0] * s, q[1] * s, q[2] * s, ew * a.cos()]
}

/// Quaternion logarithm `ln|q| + v̂ atan2(|v|, w)` of a non-zero quaternion.
///
/// Principal branch: the vector part has length in [0, π]. For a negative real `q = (0, w<0)`
/// every unit axis is a logarithm; the x axis is returned, `(π, 0, 0, ln|w|)`.
#[inline]
pub fn log(q: Quat) -> Quat {
    let n = norm(q);
    let a = vnorm(q);
    let w = q[3];
    if a > 0.0 {
        // unit axis first, then the angle: (angle / |v|) overflows for subnormal |v|
        let ang = a.atan2(w);
        let u = unit3([q[0], q[1], q[2]]);
        [u[0] * ang, u[1] * ang, u[2] * ang, n.ln()]
    } else if w > 0.0 {
        [q[0] / w, q[1] / w, q[2] / w, n.ln()]
    } else {
        // q = (0, 0, 0, w < 0): choose the x axis
        [std::f64::consts::PI, 0.0, 0.0, n.ln()]
    }
}

/// `q^t = exp(t log q)` for a non-zero quaternion; for unit `q = cos Ω + v̂ sin Ω` this is
/// `cos tΩ + v̂ sin tΩ`.
#[inline]
pub fn power(q: Quat, t: f64) -> Quat {
    let l = log(q);
    exp(scale(l, t))
}

/// Rotation angle between unit quaternions `p` and `q`, in [0, π], the same for `q` and `-q`.
///
/// `4·atan2(min(|p−q|, |p+q|), max(|p−q|, |p+q|))`: accurate to a few ulps at every angle,
/// unlike `2·acos(|p·q|)`, which loses half the digits near 0 and near π.
#[inline]
pub fn angle_between(p: Quat, q: Quat) -> f64 {
    let d = norm(sub(p, q));
    let s = norm(add(p, q));
    4.0 * d.min(s).atan2(d.max(s))
}

/// Half-arc angle Ω in [0, π] between unit 4-vectors (cos Ω = p·q), via
/// `2·atan2(|p−q|, |p+q|)`: well conditioned at both ends.
#[inline(always)]
pub fn arc(p: Quat, q: Quat) -> f64 {
    let d = norm(sub(p, q));
    let s = norm(add(p, q));
    2.0 * d.atan2(s)
}

/// The sign of `q` with `w > 0`; when `w == 0`, the first non-zero of x, y, z is made positive
/// (scipy's rule). Zero components of either sign count as zero.
#[inline]
pub fn canonical(q: Quat) -> Quat {
    let key = if q[3] != 0.0 {
        q[3]
    } else if q[0] != 0.0 {
        q[0]
    } else if q[1] != 0.0 {
        q[1]
    } else {
        q[2]
    };
    if key < 0.0 {
        neg(q)
    } else {
        q
    }
}

/// Rotate the vector `v` by the unit quaternion `q` (`q v q*`).
#[inline]
pub fn rotate(q: Quat, v: [f64; 3]) -> [f64; 3] {
    let r = mul(mul(q, [v[0], v[1], v[2], 0.0]), conj(q));
    [r[0], r[1], r[2]]
}
