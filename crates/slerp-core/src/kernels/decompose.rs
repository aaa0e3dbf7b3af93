//! Rotations taken apart about an axis: the swing–twist decomposition, and the heading (the
//! rotation about an up axis that a body's forward direction shows) with its removal; and the
//! angular velocity and acceleration of a joint hierarchy composed from its joints' local
//! rates. Scalar and batch kernels (`*_into`, length-1 broadcasting, the first bad item named).

use crate::batch::{at, check_finite_n, check_len, check_unit};
use crate::error::{CoreError, Result};
use crate::quat::{self, Quat, IDENTITY};
use crate::real::{load, store, Real};
use crate::vectors::{norm3, unit3, Vec3, LOOK_MIN_SINE};

#[inline(always)]
fn dot3(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// In which order the two factors of a swing–twist decomposition compose.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TwistOrder {
    /// `q = swing ⊗ twist`: the twist about the axis acts first (in the body), then the swing
    /// tilts the axis to where `q` takes it.
    SwingTwist,
    /// `q = twist ⊗ swing`: the swing acts first, then the twist about the (fixed) axis.
    TwistSwing,
}

impl TwistOrder {
    /// The names the parser accepts (`slerp.options.TWIST_ORDERS`).
    pub const NAMES: &'static [&'static str] = &["swing_twist", "twist_swing"];

    /// Parse `"swing_twist"` or `"twist_swing"`.
    pub fn parse(s: &str) -> Result<TwistOrder> {
        match s {
            "swing_twist" => Ok(TwistOrder::SwingTwist),
            "twist_swing" => Ok(TwistOrder::TwistSwing),
            _ => Err(crate::error::one_of("order", Self::NAMES, s)),
        }
    }
}

/// The twist of the unit quaternion `q` about the unit axis `a`: the projection of `q` onto
/// the rotations about `a`, `(p a, w) / |(p, w)|` with `p = a·v` (`v` the vector part), with the
/// canonical sign (w ≥ 0; at w = 0, p > 0). The twist is the same for both orders of
/// composition. Where `(p, w) = (0, 0)` exactly — `q` a half turn about an axis perpendicular
/// to `a`, where every twist is as good as any other — the twist is the identity (then the
/// swing is `q` itself).
#[inline]
pub fn twist(q: Quat, a: Vec3) -> Quat {
    let p = dot3([q[0], q[1], q[2]], a);
    let w = q[3];
    let n = p.hypot(w);
    if !(n > 0.0) {
        return IDENTITY;
    }
    let (p, w) = if w < 0.0 || (w == 0.0 && p < 0.0) {
        (-p / n, -w / n)
    } else {
        (p / n, w / n)
    };
    [p * a[0], p * a[1], p * a[2], w]
}

/// Swing–twist decomposition of the unit quaternion `q` about the unit axis `a`:
/// `(swing, twist)` with `twist` a rotation about `a` ([`twist`]) and `swing` a rotation about
/// an axis perpendicular to `a`, such that `q = swing ⊗ twist` ([`TwistOrder::SwingTwist`]) or
/// `q = twist ⊗ swing` ([`TwistOrder::TwistSwing`]); the product gives `q` back with its sign.
#[inline]
pub fn swing_twist(q: Quat, a: Vec3, order: TwistOrder) -> (Quat, Quat) {
    let t = twist(q, a);
    let s = match order {
        TwistOrder::SwingTwist => quat::mul(q, quat::conj(t)),
        TwistOrder::TwistSwing => quat::mul(quat::conj(t), q),
    };
    (s, t)
}

fn check_axis<T: Real>(arg: &'static str, v: &[[T; 3]]) -> Result<()> {
    check_finite_n(arg, v)?;
    match v.iter().position(|x| norm3(load(x)) == 0.0) {
        None => Ok(()),
        Some(index) => Err(CoreError::Degenerate {
            arg,
            index,
            what: "is the zero vector, which has no direction".into(),
        }),
    }
}

/// Batch [`swing_twist`]: `swing[i]`, `twist[i]` of `q[i]` about `axis[i]` (any non-zero
/// length, normalised), with length-1 broadcasting of `q` and `axis`.
///
/// Errors: a quaternion that is not finite or not unit within `T::UNIT_TOL` (`q`), a
/// non-finite or zero axis (`axis`).
pub fn swing_twist_into<T: Real>(
    swing: &mut [[T; 4]],
    twist: &mut [[T; 4]],
    q: &[[T; 4]],
    axis: &[[T; 3]],
    order: TwistOrder,
) -> Result<()> {
    if twist.len() != swing.len() {
        return Err(CoreError::Length {
            arg: "twist",
            expected: swing.len().to_string(),
            got: twist.len(),
        });
    }
    check_len("q", q, swing.len())?;
    check_len("axis", axis, swing.len())?;
    check_unit("q", q)?;
    check_axis("axis", axis)?;
    for i in 0..swing.len() {
        let qi = quat::normalize(load(at(q, i)));
        let (s, t) = swing_twist(qi, unit3(load(at(axis, i))), order);
        swing[i] = store(s);
        twist[i] = store(t);
    }
    Ok(())
}

/// The ground frame of a heading: the unit up axis, and the unit directions of heading 0
/// (`forward` projected onto the plane perpendicular to up) and of heading +90° (`up × f0`).
/// `None` when `forward` is parallel to `up` (the sine of their angle below
/// [`LOOK_MIN_SINE`]).
#[inline]
pub fn ground_frame(up: Vec3, forward: Vec3) -> Option<(Vec3, Vec3, Vec3)> {
    let u = unit3(up);
    let f = unit3(forward);
    let d = dot3(f, u);
    let g = [f[0] - d * u[0], f[1] - d * u[1], f[2] - d * u[2]];
    let n = norm3(g);
    if !(n > LOOK_MIN_SINE) {
        return None;
    }
    let f0 = [g[0] / n, g[1] / n, g[2] / n];
    Some((u, f0, cross(u, f0)))
}

/// The heading of the unit quaternion `q` in the ground frame `(u, f0, l0)` of
/// [`ground_frame`]: the angle θ in (−π, π] about `u` from `f0` to the ground projection of
/// the rotated body forward `R(q) forward` (`forward` a unit vector):
/// `θ = atan2(R(q)forward · l0, R(q)forward · f0)`. `None` when the rotated forward is
/// parallel to up (its ground projection shorter than [`LOOK_MIN_SINE`]: looking straight up
/// or down, where no heading is defined).
#[inline]
pub fn heading(q: Quat, forward: Vec3, frame: (Vec3, Vec3, Vec3)) -> Option<f64> {
    let (_, f0, l0) = frame;
    let f = quat::rotate(q, forward);
    let (x, y) = (dot3(f, f0), dot3(f, l0));
    if !(x.hypot(y) > LOOK_MIN_SINE) {
        return None;
    }
    let th = y.atan2(x);
    // atan2 gives [-π, π]; −π is the same heading as π
    Some(if th == -std::f64::consts::PI {
        std::f64::consts::PI
    } else {
        th
    })
}

/// The rotation about the unit axis `u` by `theta` (radians).
#[inline]
pub fn about(u: Vec3, theta: f64) -> Quat {
    let (s, c) = (0.5 * theta).sin_cos();
    [u[0] * s, u[1] * s, u[2] * s, c]
}

fn frames<T: Real>(
    up: &[[T; 3]],
    forward: &[[T; 3]],
    n: usize,
) -> Result<Vec<(Vec3, Vec3, Vec3, Vec3)>> {
    check_len("up", up, n)?;
    check_len("forward", forward, n)?;
    check_axis("up", up)?;
    check_axis("forward", forward)?;
    let m = up.len().max(forward.len()).min(n.max(1));
    let mut out = Vec::with_capacity(m);
    for i in 0..m {
        let (u, f) = (load(at(up, i)), load(at(forward, i)));
        match ground_frame(u, f) {
            Some((u, f0, l0)) => out.push((u, f0, l0, unit3(f))),
            None => {
                return Err(CoreError::Degenerate {
                    arg: "forward",
                    index: i,
                    what: "is parallel to up, so it has no direction on the ground to measure \
                           a heading from"
                        .into(),
                })
            }
        }
    }
    Ok(out)
}

fn looking_up(i: usize) -> CoreError {
    CoreError::Degenerate {
        arg: "q",
        index: i,
        what: "turns forward parallel to up (looking straight up or down), where no heading \
               is defined"
            .into(),
    }
}

/// Batch [`heading`]: `out[i]`, radians in (−π, π], of `q[i]` about `up[i]` with the body
/// forward axis `forward[i]` (any non-zero lengths), with length-1 broadcasting.
///
/// Errors: bad quaternions (`q`), non-finite or zero vectors (`up`, `forward`), `forward`
/// parallel to `up` (`forward`), a rotation that turns forward parallel to up (`q`).
pub fn heading_into<T: Real>(
    out: &mut [T],
    q: &[[T; 4]],
    up: &[[T; 3]],
    forward: &[[T; 3]],
) -> Result<()> {
    check_len("q", q, out.len())?;
    check_unit("q", q)?;
    let fr = frames(up, forward, out.len())?;
    for (i, o) in out.iter_mut().enumerate() {
        let (u, f0, l0, f) = *at(&fr, i);
        let qi = quat::normalize(load(at(q, i)));
        *o = T::from_f64(heading(qi, f, (u, f0, l0)).ok_or_else(|| looking_up(i))?);
    }
    Ok(())
}

/// Batch heading removal: `out[i] = h⁻¹ ⊗ q[i]` with `h` the rotation about `up[i]` by the
/// heading of `q[i]` ([`heading_into`]'s arguments and errors): the rotation whose forward
/// projects onto the ground along the reference forward (heading 0), with `q`'s tilt and roll.
pub fn remove_heading_into<T: Real>(
    out: &mut [[T; 4]],
    q: &[[T; 4]],
    up: &[[T; 3]],
    forward: &[[T; 3]],
) -> Result<()> {
    check_len("q", q, out.len())?;
    check_unit("q", q)?;
    let fr = frames(up, forward, out.len())?;
    for (i, o) in out.iter_mut().enumerate() {
        let (u, f0, l0, f) = *at(&fr, i);
        let qi = quat::normalize(load(at(q, i)));
        let th = heading(qi, f, (u, f0, l0)).ok_or_else(|| looking_up(i))?;
        *o = store(quat::mul(quat::conj(about(u, th)), qi));
    }
    Ok(())
}

/// Which frame [`angular_chain_into`] expresses the joints' rates in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RateFrame {
    /// World coordinates: `ω_j = ω_p + R_p ω_local` (space frame of the world rotation).
    World,
    /// Each joint's own coordinates: `R_jᵀ ω_j` (body frame of the world rotation, scipy's).
    Body,
}

impl RateFrame {
    /// The names the parser accepts.
    pub const NAMES: &'static [&'static str] = &["world", "body"];

    /// Parse `"world"` or `"body"`.
    pub fn parse(s: &str) -> Result<RateFrame> {
        match s {
            "world" => Ok(RateFrame::World),
            "body" => Ok(RateFrame::Body),
            _ => Err(crate::error::one_of("frame", Self::NAMES, s)),
        }
    }
}

/// World-space angular velocity (and acceleration) of every joint of a hierarchy from the
/// joints' local rotations and their local rates.
///
/// `q` holds `frames × J` local rotations (frame major: item `f·J + j`), `w` and `a` the local
/// angular velocities and accelerations in the parent's coordinates (the space frame of each
/// local rotation: what a track's `angular_into` gives), `parents` each joint's parent (−1 for
/// a root, otherwise an earlier joint). With `Q_j = Q_p ⊗ q_j` (world rotations, roots: `q_j`):
///
/// ```text
/// ω_j = ω_p + R(Q_p) w_j
/// α_j = α_p + R(Q_p) a_j + ω_p × (R(Q_p) w_j)
/// ```
///
/// written as is ([`RateFrame::World`]) or in the joint's own coordinates, `R(Q_j)ᵀ ω_j`,
/// `R(Q_j)ᵀ α_j` ([`RateFrame::Body`]; the body frame's acceleration is the derivative of the
/// body rate, since `d/dt (Rᵀ ω) = Rᵀ α`). `a` and `out_a` together: given or not.
///
/// Errors: lengths (`q`, `w`, `a`, `out_w`, `out_a`), a parent that is not an earlier joint
/// (`parents`), bad quaternions (`q`), non-finite rates (`w`, `a`).
pub fn angular_chain_into<T: Real>(
    out_w: &mut [[T; 3]],
    mut out_a: Option<&mut [[T; 3]]>,
    q: &[[T; 4]],
    w: &[[T; 3]],
    a: Option<&[[T; 3]]>,
    parents: &[i64],
    frame: RateFrame,
) -> Result<()> {
    let nj = parents.len();
    let n = out_w.len();
    for (arg, got) in [("q", q.len()), ("w", w.len())] {
        if got != n {
            return Err(CoreError::Length {
                arg,
                expected: n.to_string(),
                got,
            });
        }
    }
    match (&out_a, a) {
        (Some(o), Some(x)) => {
            for (arg, got) in [("out_a", o.len()), ("a", x.len())] {
                if got != n {
                    return Err(CoreError::Length {
                        arg,
                        expected: n.to_string(),
                        got,
                    });
                }
            }
        }
        (None, None) => {}
        _ => {
            return Err(CoreError::InvalidArgument {
                arg: "a",
                what: "and out_a must be given together".into(),
            })
        }
    }
    if nj == 0 {
        return if n == 0 {
            Ok(())
        } else {
            Err(CoreError::Length {
                arg: "q",
                expected: "0 (no joints)".into(),
                got: n,
            })
        };
    }
    if !n.is_multiple_of(nj) {
        return Err(CoreError::Length {
            arg: "q",
            expected: format!("a multiple of {nj} (one per joint and frame)"),
            got: n,
        });
    }
    for (j, &p) in parents.iter().enumerate() {
        if !(p == -1 || (p >= 0 && (p as usize) < j)) {
            return Err(CoreError::InvalidArgument {
                arg: "parents",
                what: format!("[{j}] is {p}: a parent is -1 or an earlier joint"),
            });
        }
    }
    check_unit("q", q)?;
    check_finite_n("w", w)?;
    if let Some(x) = a {
        check_finite_n("a", x)?;
    }
    let mut wq = vec![IDENTITY; nj];
    let mut ww = vec![[0.0f64; 3]; nj];
    let mut wa = vec![[0.0f64; 3]; nj];
    for f in 0..n / nj {
        for j in 0..nj {
            let i = f * nj + j;
            let ql = quat::normalize(load(&q[i]));
            let (pq, pw, pa) = match parents[j] {
                -1 => (IDENTITY, [0.0; 3], [0.0; 3]),
                p => (wq[p as usize], ww[p as usize], wa[p as usize]),
            };
            let rw = quat::rotate(pq, load(&w[i]));
            let om = [pw[0] + rw[0], pw[1] + rw[1], pw[2] + rw[2]];
            let qj = quat::normalize(quat::mul(pq, ql));
            let al = match a {
                Some(x) => {
                    let ra = quat::rotate(pq, load(&x[i]));
                    let c = cross(pw, rw);
                    [
                        pa[0] + ra[0] + c[0],
                        pa[1] + ra[1] + c[1],
                        pa[2] + ra[2] + c[2],
                    ]
                }
                None => [0.0; 3],
            };
            wq[j] = qj;
            ww[j] = om;
            wa[j] = al;
            let (ow, oa) = match frame {
                RateFrame::World => (om, al),
                RateFrame::Body => {
                    let c = quat::conj(qj);
                    (quat::rotate(c, om), quat::rotate(c, al))
                }
            };
            out_w[i] = store(ow);
            if let Some(o) = out_a.as_deref_mut() {
                o[i] = store(oa);
            }
        }
    }
    Ok(())
}
