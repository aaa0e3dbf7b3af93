//! Exact angular velocity and acceleration of a track: the segment curves evaluated on jets,
//! and lin_mat's eigenvector perturbation.

use super::{At, Extrapolate, Method, Track};
use crate::batch::check_finite;
use crate::error::{CoreError, Result};
use crate::jet::{angular, GQuat, Jet};
use crate::quat::{self, Quat};
use crate::real::{store, Real};

impl Track {
    /// Exact jet of the lin_mat curve: eigenvector perturbation of the blended K matrix,
    /// `x' = −(K−λ)⁺ K' x`, `x'' = −2 (K−λ)⁺ (K' − λ') x' − |x'|² x` (K'' = 0).
    fn lin_mat_jet(&self, i: usize, u: f64, dudt: f64, index: usize) -> Result<GQuat<Jet>> {
        // vals are those of the scaled blend: scale dK/dt alike (the jet is homogeneous)
        let (vals, v, c, scale) = self.lin_mat_eig(i, u, index)?;
        let col = |j: usize| [v[0][j], v[1][j], v[2][j], v[3][j]];
        let mut x = quat::normalize(col(c));
        if quat::dot(x, self.keys[i]) < 0.0 {
            x = quat::neg(x);
        }
        let km = self.kmat();
        let (a, b) = (&km[i], &km[i + 1]);
        let kd: [[f64; 4]; 4] =
            std::array::from_fn(|r| std::array::from_fn(|cc| (b[r][cc] - a[r][cc]) * dudt * scale));
        let mv = |m: &[[f64; 4]; 4], y: Quat| -> Quat {
            std::array::from_fn(|r| (0..4).map(|k| m[r][k] * y[k]).sum())
        };
        let lam = vals[c];
        let pinv = |y: Quat| -> Quat {
            let mut o = [0.0; 4];
            for j in (0..4).filter(|&j| j != c) {
                let vj = col(j);
                let s = quat::dot(vj, y) / (vals[j] - lam);
                for k in 0..4 {
                    o[k] += s * vj[k];
                }
            }
            o
        };
        let kx = mv(&kd, x);
        let dl = quat::dot(x, kx);
        let x1 = quat::scale(pinv(kx), -1.0);
        let kx1 = mv(&kd, x1);
        let y: Quat = std::array::from_fn(|k| kx1[k] - dl * x1[k]);
        let p = pinv(y);
        let n1 = quat::dot(x1, x1);
        let x2: Quat = std::array::from_fn(|k| -2.0 * p[k] - n1 * x[k]);
        Ok(std::array::from_fn(|k| Jet::new(x[k], x1[k], x2[k])))
    }

    /// World-frame angular velocity (rad per time unit) and, if asked, acceleration (rad per
    /// time unit²) at every `t`: exact derivatives of the curve that [`Track::eval_into`]
    /// evaluates. At a key time the derivative is the one of the segment that starts there
    /// (right-sided), except at the last key (left-sided). Clamped regions and `Step` have
    /// zero velocity. Where the curve has no rotation (a cubic spline through zero, an
    /// `extend` so far that the angle overflows) the error says so.
    pub fn angular_into<T: Real>(
        &self,
        omega: &mut [[T; 3]],
        mut alpha: Option<&mut [[T; 3]]>,
        t: &[T],
    ) -> Result<()> {
        if t.len() != omega.len() || alpha.as_ref().is_some_and(|a| a.len() != t.len()) {
            return Err(CoreError::Length {
                arg: "t",
                expected: omega.len().to_string(),
                got: t.len(),
            });
        }
        check_finite("t", t)?;
        let mut cur = 0usize;
        let last = self.times.len() - 1;
        for i in 0..t.len() {
            let tv = t[i].to_f64();
            let at = self.locate(tv, &mut cur, i)?;
            let seg = match at {
                At::Seg(s, u) => Some((s, u)),
                At::Key(_) if self.method == Method::Step => None,
                At::Key(k) => {
                    let clamped = (tv < self.times[0] || tv > self.times[last])
                        && self.extrapolate == Extrapolate::Clamp;
                    if clamped {
                        None
                    } else if k == last {
                        Some((last - 1, 1.0))
                    } else {
                        Some((k, 0.0))
                    }
                }
            };
            let (w, a) = match seg {
                None => ([0.0; 3], [0.0; 3]),
                Some((s, u)) => {
                    let h = self.times[s + 1] - self.times[s];
                    let q = if self.method == Method::LinMat {
                        self.lin_mat_jet(s, u, 1.0 / h, i)?
                    } else {
                        self.segment(s, Jet::new(u, 1.0 / h, 0.0))
                    };
                    let (w, a) = angular(q);
                    if !w.iter().chain(&a).all(|x| x.is_finite()) {
                        return Err(self.no_rotation(tv, i));
                    }
                    (w, a)
                }
            };
            omega[i] = store(w);
            if let Some(al) = alpha.as_deref_mut() {
                al[i] = store(a);
            }
        }
        Ok(())
    }
}
