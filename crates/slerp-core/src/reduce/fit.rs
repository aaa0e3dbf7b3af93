//! Fitted key values: the end value of a segment, the least-squares refit of all keys
//! (Lawson's reweighting towards the minimax fit), and one channel's solve.

use super::*;

/// Solve the SPD tridiagonal system (diag `d`, off-diagonal `e`, right-hand sides `rhs` of
/// three components) in place (Thomas / LDLᵀ).
pub(super) fn tridiagonal(d: &mut [f64], e: &[f64], rhs: &mut [[f64; 3]]) {
    let n = d.len();
    for i in 1..n {
        let w = e[i - 1] / d[i - 1];
        d[i] -= w * e[i - 1];
        for k in 0..3 {
            rhs[i][k] -= w * rhs[i - 1][k];
        }
    }
    for k in 0..3 {
        rhs[n - 1][k] /= d[n - 1];
    }
    for i in (0..n - 1).rev() {
        for k in 0..3 {
            rhs[i][k] = (rhs[i][k] - e[i] * rhs[i + 1][k]) / d[i];
        }
    }
}

/// Weighted least squares for the hat-function coefficients: `min Σ_f w_f |Σ_k φ_k(f) c_k −
/// y_f|²` with key times fixed (φ: linear interpolation weights).
pub(super) fn lsq(times: &[f64], keys: &[usize], w: &[f64], y: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let k = keys.len();
    let mut d = vec![0.0; k];
    let mut e = vec![0.0; k.saturating_sub(1)];
    let mut rhs = vec![[0.0; 3]; k];
    for s in 0..k - 1 {
        let (a, c) = (keys[s], keys[s + 1]);
        let span = times[c] - times[a];
        let hi = if s + 1 == k - 1 { c + 1 } else { c };
        for f in a..hi {
            let u = ((times[f] - times[a]) / span).min(1.0);
            let (p, q) = (1.0 - u, u);
            d[s] += w[f] * p * p;
            d[s + 1] += w[f] * q * q;
            e[s] += w[f] * p * q;
            for m in 0..3 {
                rhs[s][m] += w[f] * p * y[f][m];
                rhs[s + 1][m] += w[f] * q * y[f][m];
            }
        }
    }
    tridiagonal(&mut d, &e, &mut rhs);
    rhs
}

/// The vector part of [`quat::log`] (`v̂ atan2(|v|, w)`), without the logarithm of the norm
/// that the fits never read, and for `w ≥ 0` (every residual: the sign is fixed first) with
/// the crate's branch-free arctangent (about 1 ulp; libm's elsewhere, the same bits as `log`).
#[inline(always)]
pub(super) fn tangent(q: [f64; 4]) -> [f64; 3] {
    let a = quat::norm([q[0], q[1], q[2], 0.0]);
    let w = q[3];
    if a > 0.0 {
        let ang = if w >= 0.0 {
            crate::fastmath::atan2_pos(a, w)
        } else {
            a.atan2(w)
        };
        let u = quat::unit3([q[0], q[1], q[2]]);
        [u[0] * ang, u[1] * ang, u[2] * ang]
    } else if w > 0.0 {
        [q[0] / w, q[1] / w, q[2] / w]
    } else {
        [std::f64::consts::PI, 0.0, 0.0]
    }
}

/// Residuals at every grid frame of the channel played through `keys` / `values`: the
/// linear difference, or the tangent vector `log(g⁻¹ x)` (half-angle, body frame) of a
/// rotation; and the local error (length, or angle).
#[cfg(test)] // the tests' measure; the solve uses `residuals_into`
pub(super) fn residuals(
    path: usize,
    lev: &Levers,
    times: &[f64],
    x: &[[f64; 4]],
    keys: &[usize],
    values: &[[f64; 4]],
) -> (Vec<[f64; 3]>, Vec<f64>) {
    let mut s = Scratch::default();
    residuals_into(path, lev, times, x, keys, values, true, &mut s);
    (s.r, s.e)
}

/// The buffers of [`residuals_into`]: the played channel, the residuals, the errors.
#[derive(Default)]
pub(super) struct Scratch {
    g: Vec<[f64; 4]>,
    r: Vec<[f64; 3]>,
    e: Vec<f64>,
}

/// [`residuals`] into `s.r` (only `with_r`; otherwise left empty) and `s.e`, the same values.
#[allow(clippy::too_many_arguments)]
pub(super) fn residuals_into(
    path: usize,
    lev: &Levers,
    times: &[f64],
    x: &[[f64; 4]],
    keys: &[usize],
    values: &[[f64; 4]],
    with_r: bool,
    s: &mut Scratch,
) {
    play_into(path, times, keys, values, &mut s.g);
    s.r.clear();
    s.e.clear();
    for (f, (g, x)) in s.g.iter().zip(x).enumerate() {
        if path == 0 {
            if with_r {
                let mut d = quat::mul(quat::conj(*g), *x);
                if d[3] < 0.0 {
                    d = quat::neg(d);
                }
                s.r.push(tangent(d));
            }
            s.e.push(local_error(path, lev, f, *g, *x));
        } else {
            let d = [x[0] - g[0], x[1] - g[1], x[2] - g[2]];
            if with_r {
                s.r.push(d);
            }
            s.e.push((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt());
        }
    }
}

/// Refit key values (key times fixed) to the samples: weighted least squares, reweighted
/// towards the frames nearest their budget (Lawson's iteration towards the minimax fit);
/// for rotations each step is a Gauss–Newton step in the tangent space. Returns the values
/// with the smallest largest error/budget ratio met, the local errors of `start` and those of
/// the values returned (as [`residuals`] gives them).
#[allow(clippy::too_many_arguments)]
pub(super) fn refit(
    path: usize,
    lev: &Levers,
    times: &[f64],
    x: &[[f64; 4]],
    keys: &[usize],
    budget: &[f64],
    iso: &[f64],
    start: Vec<[f64; 4]>,
) -> (Vec<[f64; 4]>, Vec<f64>, Vec<f64>) {
    let inv: Vec<f64> = budget.iter().map(|&b| 1.0 / b.max(1e-12)).collect();
    let mut w: Vec<f64> = iso.iter().map(|&b| 1.0 / b.max(1e-12).powi(2)).collect();
    let mut q = start;
    // the sign of a key changes neither the channel played (up to its sign) nor any error
    if path == 0 {
        for s in 1..q.len() {
            if quat::dot(q[s - 1], q[s]) < 0.0 {
                q[s] = quat::neg(q[s]);
            }
        }
    }
    let mut s = Scratch::default();
    let mut best: Option<(f64, Vec<[f64; 4]>, Vec<f64>)> = None;
    let mut first: Vec<f64> = Vec::new();
    for it in 0..REFIT_ITERS {
        residuals_into(path, lev, times, x, keys, &q, true, &mut s);
        let e = &s.e;
        if it == 0 {
            first = e.clone();
        }
        let worst = e.iter().zip(&inv).map(|(e, i)| e * i).fold(0.0, f64::max);
        if best.as_ref().is_none_or(|(b, _, _)| worst < *b) {
            best = Some((worst, q.clone(), e.clone()));
        }
        if it > 0 {
            // Lawson: weights grow where the error is near or over its budget
            let total: f64 = w.iter().sum();
            for ((w, e), i) in w.iter_mut().zip(e).zip(&inv) {
                *w *= (e * i / worst.max(1e-300)).max(1e-3);
            }
            let now: f64 = w.iter().sum();
            if now > 0.0 {
                for w in w.iter_mut() {
                    *w *= total / now;
                }
            }
        }
        let delta = lsq(times, keys, &w, &s.r);
        for (q, d) in q.iter_mut().zip(&delta) {
            *q = if path == 0 {
                quat::normalize(quat::mul(*q, quat::exp([d[0], d[1], d[2], 0.0])))
            } else {
                [q[0] + d[0], q[1] + d[1], q[2] + d[2], 0.0]
            };
        }
    }
    residuals_into(path, lev, times, x, keys, &q, false, &mut s);
    let worst = s.e.iter().zip(&inv).map(|(e, i)| e * i).fold(0.0, f64::max);
    match best {
        Some((b, v, e)) if b <= worst => (v, first, e),
        _ => (q, first, s.e),
    }
}

/// The end value `v_c` of a segment from `(a, v_a)` to frame `c` that fits the frames
/// `a < f ≤ c` best (weighted least squares, `v_a` fixed; for a rotation, two Gauss–Newton
/// steps in the tangent space of `x_c`), stored as `quant` stores it; and whether the
/// segment is then within `budget` at every frame it spans.
#[allow(clippy::too_many_arguments)]
pub(super) fn fit_end(
    path: usize,
    lev: &Levers,
    times: &[f64],
    x: &[[f64; 4]],
    w: &[f64],
    budget: &[f64],
    a: usize,
    va: [f64; 4],
    c: usize,
    quant: Quantize,
) -> ([f64; 4], bool) {
    let span = times[c] - times[a];
    let mut vc = x[c];
    if path == 0 && quat::dot(va, vc) < 0.0 {
        vc = quat::neg(vc);
    }
    if c > a + 1 {
        let steps = 1;
        for _ in 0..steps {
            let (mut num, mut den) = ([0.0; 3], 0.0);
            let seg = Seg::new(path, va, vc);
            for f in a + 1..=c {
                let u = (times[f] - times[a]) / span;
                let g = seg.at(u);
                let r = if path == 0 {
                    let mut d = quat::mul(quat::conj(g), x[f]);
                    if d[3] < 0.0 {
                        d = quat::neg(d);
                    }
                    tangent(d)
                } else {
                    [x[f][0] - g[0], x[f][1] - g[1], x[f][2] - g[2]]
                };
                for k in 0..3 {
                    num[k] += w[f] * u * r[k];
                }
                den += w[f] * u * u;
            }
            if den > 0.0 {
                let d = num.map(|v| v / den);
                vc = if path == 0 {
                    quat::normalize(quat::mul(vc, quat::exp([d[0], d[1], d[2], 0.0])))
                } else {
                    [vc[0] + d[0], vc[1] + d[1], vc[2] + d[2], 0.0]
                };
            }
        }
    }
    if path == 0 {
        vc = quant.apply(vc);
    }
    let seg = Seg::new(path, va, vc);
    let ok = (a + 1..=c).rev().all(|f| {
        let u = (times[f] - times[a]) / span;
        within(path, lev, f, seg.at(u), x[f], budget[f])
    });
    (vc, ok)
}

/// Greedy with fitted key values: from each kept key (its value fixed), the farthest next key
/// whose fitted end value ([`fit_end`]) keeps the segment within the budget.
pub(super) fn greedy_fit(
    path: usize,
    lev: &Levers,
    times: &[f64],
    x: &[[f64; 4]],
    budget: &[f64],
    iso: &[f64],
    quant: Quantize,
) -> (Vec<usize>, Vec<[f64; 4]>) {
    let n = times.len();
    let w: Vec<f64> = iso.iter().map(|&b| 1.0 / b.max(1e-12).powi(2)).collect();
    let first = if path == 0 { quant.apply(x[0]) } else { x[0] };
    let mut keys = vec![0];
    let mut vals = vec![first];
    let mut a = 0;
    // the search starts from the last segment's length (neighbouring segments are alike)
    let mut guess = 2;
    while a < n - 1 {
        let va = *vals.last().unwrap_or(&first);
        let try_end = |c: usize| fit_end(path, lev, times, x, &w, budget, a, va, c, quant);
        let first_end = try_end(a + 1).0;
        let (ok, okv) = farthest(a, n, guess, first_end, |j| {
            let (v, good) = try_end(j);
            good.then_some(v)
        });
        keys.push(ok);
        vals.push(okv);
        guess = ok - a;
        a = ok;
    }
    (keys, vals)
}

/// Keys and values of one channel within `budget` (per frame) of its samples: greedy key
/// selection (with `refit`, of fitted values, then refitted all together by [`refit`] where
/// that lowers the largest error/budget ratio without passing any budget).
pub(super) fn solve(
    path: usize,
    lev: &Levers,
    times: &[f64],
    x: &[[f64; 4]],
    budget: &[f64],
    do_refit: bool,
    quant: Quantize,
) -> (Vec<usize>, Vec<[f64; 4]>) {
    let n = times.len();
    let qz = |v: Vec<[f64; 4]>| -> Vec<[f64; 4]> {
        if path == 0 {
            v.into_iter().map(|q| quant.apply(q)).collect()
        } else {
            v
        }
    };
    if n <= 2 || !do_refit {
        let keys = greedy(path, lev, times, x, budget);
        let values = qz(keys.iter().map(|&k| x[k]).collect());
        return (keys, values);
    }
    // the weights of the fits: an isotropic budget
    let iso = iso_budget(lev, budget);
    let (keys, values) = greedy_fit(path, lev, times, x, budget, &iso, quant);
    let ratio_of = |e: &[f64]| -> f64 {
        e.iter()
            .zip(budget)
            .map(|(e, b)| if *e == 0.0 { 0.0 } else { e / b })
            .fold(0.0, f64::max)
    };
    let (refitted, e0, e1) = refit(path, lev, times, x, &keys, budget, &iso, values.clone());
    let r0 = ratio_of(&e0);
    // rotations quantised after the refit are measured again
    let (better, r1) = if path == 0 && quant != Quantize::None {
        let better = qz(refitted);
        let mut s = Scratch::default();
        residuals_into(path, lev, times, x, &keys, &better, false, &mut s);
        let r1 = ratio_of(&s.e);
        (better, r1)
    } else {
        (refitted, ratio_of(&e1))
    };
    if r1 <= 1.0 && r1 < r0 {
        (keys, better)
    } else {
        (keys, values)
    }
}

/// The angle-like budget that weights the fits: with levers, the angle that moves the
/// longest lever by its budget.
pub(super) fn iso_budget(lev: &Levers, budget: &[f64]) -> Vec<f64> {
    match lev {
        Some(l) => l
            .longest_squared()
            .zip(budget)
            .map(|(r2, b)| {
                let r = r2.sqrt();
                if r > 0.0 {
                    b / r
                } else {
                    f64::INFINITY
                }
            })
            .collect(),
        None => budget.to_vec(),
    }
}

#[cfg(test)]
mod refit_tests {
    use super::*;

    #[test]
    fn tangent_is_the_log_vector() {
        for q in [
            quat::normalize([0.3, -0.2, 0.7, 0.5]),
            [0.0, 0.0, 0.0, 1.0],
            [1e-300, 0.0, 0.0, 1.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, -1.0],
        ] {
            let l = quat::log(q);
            assert_eq!(
                tangent(q).map(f64::to_bits),
                [l[0], l[1], l[2]].map(f64::to_bits)
            );
        }
    }

    fn wave(n: usize) -> (Vec<f64>, Vec<[f64; 4]>) {
        let times: Vec<f64> = (0..n).map(|f| f as f64 / 120.0).collect();
        let x = times
            .iter()
            .map(|t| {
                [
                    (3.0 * t).sin() + 0.3 * (7.1 * t).cos(),
                    (2.0 * t).cos(),
                    0.0,
                    0.0,
                ]
            })
            .collect();
        (times, x)
    }

    fn max_error(path: usize, t: &[f64], x: &[[f64; 4]], k: &[usize], v: &[[f64; 4]]) -> f64 {
        residuals(path, &None, t, x, k, v)
            .1
            .into_iter()
            .fold(0.0, f64::max)
    }

    #[test]
    fn refit_keeps_fewer_keys_within_the_budget() {
        let (times, x) = wave(600);
        let b = vec![0.01; 600];
        let (k0, _) = solve(1, &None, &times, &x, &b, false, Quantize::None);
        let (k1, v1) = solve(1, &None, &times, &x, &b, true, Quantize::None);
        assert!(k1.len() < k0.len(), "{} vs {}", k1.len(), k0.len());
        assert!(max_error(1, &times, &x, &k1, &v1) <= 0.01);
        let q: Vec<[f64; 4]> = x
            .iter()
            .map(|v| quat::exp([v[0] * 0.5, v[1] * 0.5, 0.1, 0.0]))
            .collect();
        let b = vec![0.002; 600];
        let (k0, _) = solve(0, &None, &times, &q, &b, false, Quantize::None);
        let (k1, v1) = solve(0, &None, &times, &q, &b, true, Quantize::None);
        assert!(k1.len() < k0.len(), "{} vs {}", k1.len(), k0.len());
        assert!(max_error(0, &times, &q, &k1, &v1) <= 0.002);
        // quantised keys: still within the budget, at the quantiser's fixed points
        let (k2, v2) = solve(0, &None, &times, &q, &b, true, Quantize::Bits(16));
        assert!(max_error(0, &times, &q, &k2, &v2) <= 0.002);
        assert!(v2.iter().all(|v| Quantize::Bits(16).apply(*v) == *v));
    }

    #[test]
    fn zero_budget_keeps_every_frame_exactly() {
        let (times, x) = wave(50);
        let b = vec![0.0; 50];
        for refit in [false, true] {
            let (k, v) = solve(1, &None, &times, &x, &b, refit, Quantize::None);
            assert_eq!(max_error(1, &times, &x, &k, &v), 0.0);
        }
    }
}
