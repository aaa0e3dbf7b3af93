//! One channel's segments: interpolation between two keys, the local error against the
//! samples, and the greedy search for the farthest next key.

use super::*;

#[inline(always)]
pub(super) fn v3(x: [f64; 4]) -> [f64; 3] {
    [x[0], x[1], x[2]]
}

pub(super) fn interp_at(path: usize, a: [f64; 4], b: [f64; 4], u: f64) -> [f64; 4] {
    if path == 0 {
        interp::slerp(a, b, u, Path::Short)
    } else {
        std::array::from_fn(|k| {
            if k < 3 {
                (1.0 - u) * a[k] + u * b[k]
            } else {
                0.0
            }
        })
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
    let mut worst: f64 = 0.0;
    for o in &l[f] {
        let c = cross(v, *o);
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

/// Keys a and c alone within `budget` at every frame strictly between them.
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
    (a + 1..c).all(|f| {
        let u = (times[f] - times[a]) / span;
        local_error(path, lev, f, interp_at(path, x[a], x[c], u), x[f]) <= budget[f]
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
    for s in 0..keys.len() - 1 {
        let (a, c) = (keys[s], keys[s + 1]);
        out.push(values[s]);
        let span = times[c] - times[a];
        for f in a + 1..c {
            out.push(interp_at(
                path,
                values[s],
                values[s + 1],
                (times[f] - times[a]) / span,
            ));
        }
    }
    out.push(values[keys.len() - 1]);
    out
}
