//! One channel's segments: interpolation between two keys, the local error against the
//! samples, and the greedy search for the farthest next key.

use super::*;

#[inline(always)]
pub(super) fn v3(x: [f64; 4]) -> [f64; 3] {
    [x[0], x[1], x[2]]
}

pub(super) fn interp_at(path: usize, a: [f64; 4], b: [f64; 4], u: f64) -> [f64; 4] {
    Seg::new(path, a, b).at(u)
}

/// One segment's interpolant with what depends on its two ends alone computed once: the
/// short-path end, the normalised ends, `|a − b|`, `|a + b|` and the arc `Ω` of a slerp
/// (per frame then one sine/cosine pair and a normalisation). The same arithmetic as
/// [`interp::slerp`] on the short path, in the same order: the values are bit for bit
/// those of `interp::slerp(a, b, u, Path::Short)` (or the linear blend of a translation /
/// scale).
#[derive(Clone, Copy)]
pub(super) struct Seg {
    path: usize,
    q0: [f64; 4],
    e1: [f64; 4],
    a: [f64; 4],
    b: [f64; 4],
    dn: f64,
    sn: f64,
    om: f64,
}

impl Seg {
    #[inline(always)]
    pub(super) fn new(path: usize, q0: [f64; 4], q1: [f64; 4]) -> Seg {
        if path != 0 {
            return Seg {
                path,
                q0,
                e1: q1,
                a: q0,
                b: q1,
                dn: 0.0,
                sn: 0.0,
                om: 0.0,
            };
        }
        let x0 = quat::dot(q0, q0);
        let x1 = quat::dot(q1, q1);
        let sgn = if quat::dot(q0, q1) < 0.0 { -1.0 } else { 1.0 };
        let e1 = quat::scale(q1, sgn);
        let a = quat::scale(q0, interp::rsqrt_near_one(x0));
        let b = quat::scale(e1, interp::rsqrt_near_one(x1));
        let dd = quat::sub(a, b);
        let ss = quat::add(a, b);
        let dn = quat::dot(dd, dd).sqrt();
        let sn = quat::dot(ss, ss).sqrt();
        let om = 2.0 * crate::fastmath::atan2_pos(dn, sn);
        Seg {
            path,
            q0,
            e1,
            a,
            b,
            dn,
            sn,
            om,
        }
    }

    /// The value at `u` (0: the first end, 1: the second, as given).
    #[inline(always)]
    pub(super) fn at(&self, u: f64) -> [f64; 4] {
        let (a, b) = (self.a, self.b);
        if self.path != 0 {
            return std::array::from_fn(|k| {
                if k < 3 {
                    (1.0 - u) * a[k] + u * b[k]
                } else {
                    0.0
                }
            });
        }
        let t = u;
        let om = self.om;
        if !((t - 0.5).abs() * om <= crate::fastmath::SIN_RANGE) && t.is_finite() {
            return interp::slerp_libm(self.q0, self.e1, t, Path::Short);
        }
        let (sp, cp) = crate::fastmath::sin_cos((t - 0.5) * om);
        let hc = cp / self.sn;
        let hs = sp / self.dn;
        let small = om < 1e-8;
        let ca = if small { 1.0 - t } else { hc - hs };
        let cb = if small { t } else { hc + hs };
        let r = quat::add(quat::scale(a, ca), quat::scale(b, cb));
        let k = 1.0 / quat::dot(r, r).sqrt();
        let r = quat::scale(r, k);
        if t == 0.0 {
            self.q0
        } else if t == 1.0 {
            self.e1
        } else {
            r
        }
    }
}

/// The error of `got` against `want` at frame `f`: a length (translation, scale), an angle
/// (rotation without levers), or, with levers, the largest displacement of a subtree vertex
/// divided by its tolerance, `max_p |(E − I) w_p|` with `E = got · want⁻¹`.
#[inline(always)]
pub(super) fn local_error(
    path: usize,
    lev: &Levers,
    f: usize,
    got: [f64; 4],
    want: [f64; 4],
) -> f64 {
    if path != 0 {
        return dist(v3(got), v3(want));
    }
    let Some(l) = lev else {
        return quat::angle_between(got, want);
    };
    let mut e = quat::mul(got, quat::conj(want));
    if e[3] < 0.0 {
        e = quat::neg(e);
    }
    let (v, w) = ([e[0], e[1], e[2]], e[3]);
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    // an arm `o` moves by `2|v × o|·|e|` (c = v × o is orthogonal to v and to v × c), at most
    // `2|v||o|` (`|v|` = sin(a/2)): an arm that cannot pass the largest displacement found so
    // far by either bound is skipped (the margin covers rounding), so the result is the same,
    // bit for bit, in fewer steps; the arms are longest first (see `Levers`), so once the
    // first bound fails for one, it fails for every arm after it
    let vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let e4 = 4.0 * (vv + w * w) * (1.0 + 1e-9);
    let s4 = vv * e4;
    let mut worst: f64 = 0.0;
    for o in &l[f] {
        if s4 * (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]) < worst {
            break;
        }
        let c = cross(v, *o);
        if e4 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) < worst {
            continue;
        }
        let cc = cross(v, c);
        let d = [
            2.0 * (w * c[0] + cc[0]),
            2.0 * (w * c[1] + cc[1]),
            2.0 * (w * c[2] + cc[2]),
        ];
        worst = worst.max(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    }
    worst.sqrt()
}

/// Whether `local_error(path, lev, f, got, want) <= budget`, the same answer, sooner: with
/// levers, an error rotation of half-angle sine `s` moves no arm `w` by more than `2 s |w|`
/// (the longest arm is first), so a frame clearly within the budget by that bound skips the
/// arms.
#[inline(always)]
pub(super) fn within(
    path: usize,
    lev: &Levers,
    f: usize,
    got: [f64; 4],
    want: [f64; 4],
    budget: f64,
) -> bool {
    let Some(l) = lev else {
        return local_error(path, lev, f, got, want) <= budget;
    };
    if path != 0 {
        return local_error(path, lev, f, got, want) <= budget;
    }
    let arms = &l[f];
    let Some(o) = arms.first() else {
        return 0.0 <= budget;
    };
    let e = quat::mul(got, quat::conj(want));
    let s2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    let n2 = s2 + e[3] * e[3];
    let r2 = o[0] * o[0] + o[1] * o[1] + o[2] * o[2];
    let bb = budget * budget;
    // `|(E − I) o| ≤ 2|v||o||E|`; the margins cover the rounding of the bound and of the
    // arms' own arithmetic
    if 4.0 * s2 * n2 * r2 <= bb * (1.0 - 1e-9) {
        return true;
    }
    local_error(path, lev, f, got, want) <= budget
}

/// Keys a and c alone within `budget` at every frame strictly between them (the frames
/// nearest `c` first: a longer segment that fails usually fails in what it adds).
pub(super) fn segment_ok(
    path: usize,
    lev: &Levers,
    times: &[f64],
    x: &[[f64; 4]],
    budget: &[f64],
    a: usize,
    c: usize,
) -> bool {
    if c <= a + 1 {
        return true;
    }
    let span = times[c] - times[a];
    let seg = Seg::new(path, x[a], x[c]);
    (a + 1..c).rev().all(|f| {
        let u = (times[f] - times[a]) / span;
        within(path, lev, f, seg.at(u), x[f], budget[f])
    })
}

/// The farthest end `c` in `a + 1 .. n` that `try_end` accepts (`Some(value)`), with its
/// value (`at_next`: the value of `a + 1`, always accepted): doubling steps from `guess`
/// until one fails, then bisection between the last success and that failure.
pub(super) fn farthest<V>(
    a: usize,
    n: usize,
    guess: usize,
    at_next: V,
    mut try_end: impl FnMut(usize) -> Option<V>,
) -> (usize, V) {
    let (mut ok, mut okv) = (a + 1, at_next);
    let mut s = guess.max(2);
    let bad = loop {
        let j = (a + s).min(n - 1);
        match try_end(j) {
            Some(v) => {
                ok = j;
                okv = v;
                if j == n - 1 {
                    return (ok, okv);
                }
                s *= 2;
            }
            None => break j,
        }
    };
    let (mut lo, mut hi) = (ok, bad);
    while hi - lo > 1 {
        let m = (lo + hi) / 2;
        match try_end(m) {
            Some(v) => {
                lo = m;
                okv = v;
            }
            None => hi = m,
        }
    }
    (lo, okv)
}

/// From each kept key, the farthest next one whose segment is within the budget.
pub(super) fn greedy(
    path: usize,
    lev: &Levers,
    times: &[f64],
    x: &[[f64; 4]],
    budget: &[f64],
) -> Vec<usize> {
    let n = times.len();
    let mut keep = vec![0];
    let mut a = 0;
    let mut guess = 2;
    while a < n - 1 {
        let (ok, ()) = farthest(a, n, guess, (), |j| {
            segment_ok(path, lev, times, x, budget, a, j).then_some(())
        });
        keep.push(ok);
        guess = ok - a;
        a = ok;
    }
    keep
}

/// The channel played through `keys` / `values` at every grid frame.
pub(super) fn play(
    path: usize,
    times: &[f64],
    keys: &[usize],
    values: &[[f64; 4]],
) -> Vec<[f64; 4]> {
    let mut out = Vec::with_capacity(times.len());
    play_into(path, times, keys, values, &mut out);
    out
}

/// [`play`] into `out` (cleared first).
pub(super) fn play_into(
    path: usize,
    times: &[f64],
    keys: &[usize],
    values: &[[f64; 4]],
    out: &mut Vec<[f64; 4]>,
) {
    out.clear();
    for s in 0..keys.len() - 1 {
        let (a, c) = (keys[s], keys[s + 1]);
        out.push(values[s]);
        let span = times[c] - times[a];
        let seg = Seg::new(path, values[s], values[s + 1]);
        for f in a + 1..c {
            out.push(seg.at((times[f] - times[a]) / span));
        }
    }
    out.push(values[keys.len() - 1]);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(i: usize) -> [f64; 4] {
        let a = i as f64;
        quat::normalize([(0.7 * a).sin(), (1.3 * a).cos(), 0.4 * (0.2 * a).sin(), 0.9])
    }

    #[test]
    fn seg_is_slerp_bit_for_bit() {
        // near and far pairs, q vs -q, equal ends, and the ends themselves
        let pairs = [
            (q(1), q(2)),
            (q(1), quat::neg(q(9))),
            (q(3), q(3)),
            (
                q(4),
                quat::normalize(quat::add(q(4), [1e-10, 0.0, 0.0, 0.0])),
            ),
        ];
        for (a, b) in pairs {
            let seg = Seg::new(0, a, b);
            for k in 0..=64 {
                let u = k as f64 / 64.0;
                let want = interp::slerp(a, b, u, Path::Short);
                assert_eq!(
                    seg.at(u).map(f64::to_bits),
                    want.map(f64::to_bits),
                    "u = {u}"
                );
            }
            let lin = Seg::new(1, a, b);
            assert_eq!(lin.at(0.25)[3], 0.0);
            assert_eq!(lin.at(0.25)[0], 0.75 * a[0] + 0.25 * b[0]);
        }
    }

    #[test]
    fn within_agrees_with_local_error() {
        // one frame, arms of several lengths (longest first, as levers_at keeps them)
        let arms = vec![vec![[3.0, 0.5, 0.0], [0.0, 2.0, 1.0], [0.1, 0.0, 0.2]]];
        let lev: Levers = Some(Arms::from_frames(arms));
        let want = q(5);
        for k in 0..200 {
            let e = quat::exp([1e-4 * k as f64, -3e-5 * k as f64, 2e-5, 0.0]);
            let got = quat::mul(e, want);
            let err = local_error(0, &lev, 0, got, want);
            for b in [0.0, 0.5 * err, err, err * (1.0 + 1e-15), 2.0 * err, 1.0] {
                assert_eq!(within(0, &lev, 0, got, want, b), err <= b, "k {k} b {b}");
            }
        }
    }
}
