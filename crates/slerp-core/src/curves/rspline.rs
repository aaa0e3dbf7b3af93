//! scipy's `RotationSpline`, solved to convergence: a C2 rotation spline.
//!
//! In segment `i` (keys `q_i → q_{i+1}`, step `h_i`, local parameter `u = (t − t_i)/h_i`)
//!
//! `q(t) = q_i exp(θ_i(u)/2)`, `θ_i(u) = (u³−2u²+u) h_i ω_i + (−2u³+3u²) v_i + (u³−u²) h_i A(v_i) ω_{i+1}`,
//!
//! a cubic rotation vector with `θ_i(0) = 0`, `θ_i(1) = v_i = log(q_i* q_{i+1})` (the step's
//! rotation vector, angle ≤ π), body-frame angular rate `ω_i` at the start and `ω_{i+1}` at the
//! end (`A(v) = J_r(v)⁻¹` maps a body rate to the rotation vector's rate). The interior rates are
//! the solution of the C2 conditions (the body-frame angular acceleration at the end of segment
//! `i−1` equals the one at the start of segment `i`), a block-tridiagonal nonlinear system solved
//! by Newton's method with an exact Jacobian (the nonlinear term is quadratic in the rate; it
//! and its derivative are written out in closed form from the step quaternion, see [`Step`])
//! and a backtracking line search, to a step below 1e-14 of the rates' scale. End conditions (scipy's): `ω_0 = v_0/h_0`,
//! `ω_{K−1} = v_{K−2}/h_{K−2}`. Cyclic (`extrapolate="cycle"`): all rates unknown with
//! `ω_{K−1} ≡ ω_0`, a cyclic block system (solved by bordering, O(K)), so the angular
//! acceleration is continuous at the seam too. If Newton does not converge in [`MAX_ITER`]
//! iterations the construction fails with a typed error (no silent fallback).
//!
//! Cost: each row of the Newton system is multiplied by `A_p` (its lower block becomes a
//! scalar); everything per segment (the steps, the end and start accelerations, the
//! preconditioned diagonal blocks) runs in structure-of-arrays lanes compiled for AVX-512 /
//! AVX2 at run time, and one pass per Newton step computes the residual and the block
//! elimination together (the last step only checks the residual).

use crate::error::{CoreError, Result};
use crate::fastmath;
use crate::jet::{gexp_pure, gmul, GQuat, Scalar};
use crate::lanes::LANES;
use crate::quat::{self, Quat};

/// Most Newton iterations before the construction gives up.
pub const MAX_ITER: usize = 100;
/// Convergence: the last Newton step is below this times the rates' scale.
pub const TOL: f64 = 1e-14;

/// One segment: `θ(u) = u (c + u (b + u a))`, stored `[a, b, c]` (in `u`, not time).
pub(crate) type Segment = [[f64; 3]; 3];

type V3 = [f64; 3];
type M3 = [[f64; 3]; 3];

#[inline(always)]
fn add(a: V3, b: V3) -> V3 {
    std::array::from_fn(|i| a[i] + b[i])
}
#[inline(always)]
fn sub(a: V3, b: V3) -> V3 {
    std::array::from_fn(|i| a[i] - b[i])
}
#[inline(always)]
fn sc(a: V3, s: f64) -> V3 {
    a.map(|x| x * s)
}
#[inline(always)]
fn mv(m: &M3, v: V3) -> V3 {
    std::array::from_fn(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2])
}
#[inline(always)]
fn mm(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|r| std::array::from_fn(|c| (0..3).map(|k| a[r][k] * b[k][c]).sum()))
}
#[inline(always)]
fn msub(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|r| std::array::from_fn(|c| a[r][c] - b[r][c]))
}
#[inline(always)]
fn madd(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|r| std::array::from_fn(|c| a[r][c] + b[r][c]))
}
#[inline(always)]
fn mscale(a: &M3, s: f64) -> M3 {
    a.map(|r| r.map(|x| x * s))
}
#[inline(always)]
fn eye(s: f64) -> M3 {
    std::array::from_fn(|r| std::array::from_fn(|c| if r == c { s } else { 0.0 }))
}
#[inline(always)]
fn norm_inf(v: V3) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The adjugate and determinant of a 3×3 matrix (`m⁻¹ = adj / det`).
#[inline(always)]
fn adjugate(m: &M3) -> (M3, f64) {
    let c = |r: usize, k: usize| {
        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
        let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
        m[r1][k1] * m[r2][k2] - m[r1][k2] * m[r2][k1]
    };
    let det = m[0][0] * c(0, 0) + m[0][1] * c(0, 1) + m[0][2] * c(0, 2);
    (
        std::array::from_fn(|r| std::array::from_fn(|k| c(k, r))),
        det,
    )
}

/// Inverse of a 3×3 matrix, NaN if singular or not finite (branch-free, for the lanes).
#[inline(always)]
fn inv_nan(m: &M3) -> M3 {
    let (adj, det) = adjugate(m);
    let id = if det.abs() > 0.0 && det.is_finite() {
        1.0 / det
    } else {
        f64::NAN
    };
    mscale(&adj, id)
}

/// Inverse of a 3×3 matrix, `None` if singular or not finite.
fn inv(m: &M3) -> Option<M3> {
    let (adj, det) = adjugate(m);
    if !(det.abs() > 0.0) || !det.is_finite() {
        return None;
    }
    Some(mscale(&adj, 1.0 / det))
}

/// The series of `k(y) = sin(√y)/√y = Σ (−y)ʲ/(2j+1)!` and of its first two derivatives, to
/// `y¹⁰`: `SINC[d][j]` is the coefficient of `yʲ` in `k⁽ᵈ⁾`.
const SINC: [[f64; 11]; 3] = {
    let mut f = [0.0; 13];
    f[0] = 1.0;
    let mut j = 1;
    while j < 13 {
        f[j] = f[j - 1] / ((2 * j) as f64 * (2 * j + 1) as f64);
        j += 1;
    }
    let mut c = [[0.0; 11]; 3];
    let mut j = 0;
    while j < 11 {
        let sg = if j % 2 == 0 { 1.0 } else { -1.0 };
        c[0][j] = sg * f[j];
        c[1][j] = -sg * (j + 1) as f64 * f[j + 1];
        c[2][j] = sg * ((j + 2) * (j + 1)) as f64 * f[j + 2];
        j += 1;
    }
    c
};

/// `k(y) = sin(√y)/√y` and its first two derivatives in `y`, from `sin(√y)/√y` and
/// `cos(√y)` already known: by their series below `y = 1/4` (to `y¹⁰`: truncation below 1e-25),
/// else `k' = (cos − k)/(2y)`, `k'' = (−k/2 − 3k')/(2y)` (cancellation below 1e-15 there).
#[inline(always)]
fn sinc_jet(y: f64, k: f64, c: f64) -> [f64; 3] {
    // both branches, then a select (branch-free, for the lanes)
    let horner = |c: &[f64; 11]| c.iter().rev().fold(0.0, |acc, &x| acc * y + x);
    let series = [horner(&SINC[0]), horner(&SINC[1]), horner(&SINC[2])];
    let yc = if y < 0.25 { 1.0 } else { y };
    let k1 = (c - k) / (2.0 * yc);
    let closed = [k, k1, (-0.5 * k - 3.0 * k1) / (2.0 * yc)];
    if y < 0.25 {
        series
    } else {
        closed
    }
}

#[inline(always)]
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline(always)]
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Per segment: the rotation vector `v`, `J = J_r(v)`, `A = J_r(v)⁻¹` and what the body-frame
/// angular acceleration's nonlinear term needs. For `q = exp(θ/2)` at `θ = v` with `θ' = d`,
/// `θ'' = s`, write `p = v/2`, `r = exp(p) = (r_v, r_w)`, `k(y) = sin(√y)/√y` and `c(y) =
/// cos(√y)` with their `y`-derivatives at `y = |p|²` (`K0, K1, K2`, `C1 = −K0/2`,
/// `C2 = −K1/2`), and `M = r_w I − [r_v]×` (so that `vec(r* b) = M b_v − b_w r_v`): the body
/// acceleration `vec(2 r* q'')` is exactly `J s + Q(d, d)` with
///
/// * `J = K0 M + y pᵀ`, `y = 2 K1 M p − 2 C1 r_v`,
/// * `Q(d, d) = G(d) d / 2`, `G(d) = 2 K1 (p·d) M + x pᵀ + y dᵀ` its derivative in `d`,
///   `x = 2 M (K1 d + 2 K2 (p·d) p) − 4 C2 (p·d) r_v`
///
/// (the jets' chain rule for `q''` written out once), so one arctangent per segment serves the
/// whole Newton solve.
struct Step {
    v: V3,
    h: f64,
    a: M3,
    j: M3,
    p: V3,
    rw: f64,
    rv: V3,
    k1: f64,
    k2: f64,
    c2: f64,
    y: V3,
}

impl Step {
    /// From the keys `q0 → q1` (sign-aligned: the step quaternion `r = q0* q1` has `w ≥ 0`);
    /// `r` itself is `exp(v/2)`, so its half angle (one arctangent) is the only transcendental.
    #[inline(always)]
    fn new(q0: Quat, q1: Quat, h: f64) -> Step {
        // r = q0* q1 as (w0 v1 − w1 v0 − v0 × v1, w0 w1 + v0·v1): each pair of terms cancels
        // exactly when q0 == q1, so equal keys give the identity step (zero rates) exactly
        let (v0, v1) = ([q0[0], q0[1], q0[2]], [q1[0], q1[1], q1[2]]);
        let c = [
            v0[1] * v1[2] - v0[2] * v1[1],
            v0[2] * v1[0] - v0[0] * v1[2],
            v0[0] * v1[1] - v0[1] * v1[0],
        ];
        let r = [
            (q0[3] * v1[0] - q1[3] * v0[0]) - c[0],
            (q0[3] * v1[1] - q1[3] * v0[1]) - c[1],
            (q0[3] * v1[2] - q1[3] * v0[2]) - c[2],
            q0[3] * q1[3] + dot(v0, v1),
        ];
        let rv = [r[0], r[1], r[2]];
        let s2 = dot(rv, rv);
        let s = s2.sqrt();
        let rw = r[3];
        // half angle n = atan2(s, w) ∈ [0, π/2]; k = sin(n)/n = s/n
        let n = fastmath::atan2_pos(s, rw.max(0.0));
        let k = if s2 > 1e-300 { s / n.max(1e-300) } else { 1.0 };
        let p = sc(rv, 1.0 / k);
        let [k0, k1, k2] = sinc_jet(n * n, k, rw);
        let c1 = -0.5 * k0;
        let mp = sub(sc(p, rw), cross(rv, p));
        let y = sub(sc(mp, 2.0 * k1), sc(rv, 2.0 * c1));
        let j: M3 = std::array::from_fn(|row| {
            std::array::from_fn(|col| k0 * skew_m(rw, rv, row, col) + y[row] * p[col])
        });
        let a = inv_nan(&j);
        Step {
            v: sc(p, 2.0),
            h,
            a,
            j,
            p,
            rw,
            rv,
            k1,
            k2,
            c2: -0.5 * k1,
            y,
        }
    }

    /// `G(d)` (see [`Step`]): the derivative of the quadratic term `Q(d, d) = G(d) d / 2`.
    #[inline(always)]
    fn grad(&self, d: V3) -> M3 {
        let pd = dot(self.p, d);
        let u = add(sc(d, self.k1), sc(self.p, 2.0 * self.k2 * pd));
        let mu = sub(sc(u, self.rw), cross(self.rv, u));
        let x = sub(sc(mu, 2.0), sc(self.rv, 4.0 * self.c2 * pd));
        let s = 2.0 * self.k1 * pd;
        std::array::from_fn(|row| {
            std::array::from_fn(|col| {
                s * skew_m(self.rw, self.rv, row, col) + x[row] * self.p[col] + self.y[row] * d[col]
            })
        })
    }
}

/// Entry `(row, col)` of `M = r_w I − [r_v]×`.
#[inline(always)]
fn skew_m(rw: f64, rv: V3, row: usize, col: usize) -> f64 {
    match (row, col) {
        (0, 0) | (1, 1) | (2, 2) => rw,
        (0, 1) => rv[2],
        (0, 2) => -rv[1],
        (1, 0) => -rv[2],
        (1, 2) => rv[0],
        (2, 0) => rv[1],
        _ => -rv[0],
    }
}

type L = [f64; LANES];

/// [`Step`]s of [`LANES`] consecutive segments in structure-of-arrays form, so that the
/// per-segment work runs vectorised (the lanes past the last segment repeat it).
#[derive(Clone, Copy, Default)]
struct StepBlk {
    v: [L; 3],
    h: L,
    a: [[L; 3]; 3],
    j: [[L; 3]; 3],
    p: [L; 3],
    rw: L,
    rv: [L; 3],
    k1: L,
    k2: L,
    c2: L,
    y: [L; 3],
}

#[inline(always)]
fn get3(x: &[L; 3], l: usize) -> V3 {
    [x[0][l], x[1][l], x[2][l]]
}
#[inline(always)]
fn get33(x: &[[L; 3]; 3], l: usize) -> M3 {
    std::array::from_fn(|r| get3(&x[r], l))
}
#[inline(always)]
fn set3(x: &mut [L; 3], l: usize, v: V3) {
    for c in 0..3 {
        x[c][l] = v[c];
    }
}
#[inline(always)]
fn set33(x: &mut [[L; 3]; 3], l: usize, m: &M3) {
    for r in 0..3 {
        set3(&mut x[r], l, m[r]);
    }
}

impl StepBlk {
    #[inline(always)]
    fn get(&self, l: usize) -> Step {
        Step {
            v: get3(&self.v, l),
            h: self.h[l],
            a: get33(&self.a, l),
            j: get33(&self.j, l),
            p: get3(&self.p, l),
            rw: self.rw[l],
            rv: get3(&self.rv, l),
            k1: self.k1[l],
            k2: self.k2[l],
            c2: self.c2[l],
            y: get3(&self.y, l),
        }
    }
    #[inline(always)]
    fn set(&mut self, l: usize, s: &Step) {
        set3(&mut self.v, l, s.v);
        self.h[l] = s.h;
        set33(&mut self.a, l, &s.a);
        set33(&mut self.j, l, &s.j);
        set3(&mut self.p, l, s.p);
        self.rw[l] = s.rw;
        set3(&mut self.rv, l, s.rv);
        self.k1[l] = s.k1;
        self.k2[l] = s.k2;
        self.c2[l] = s.c2;
        set3(&mut self.y, l, s.y);
    }
}

/// Per segment `i` at the rates `w`, with `d = A_i ω_{i+1}`: the body-frame angular
/// acceleration at its end (`ae`, `J s_end + Q(d, d)`) and at its start (`as`), and (full
/// sweeps) `e = (4/h) A + A G(d) A`, segment `i`'s part of the preconditioned diagonal block of
/// key `i+1`'s row.
#[derive(Clone, Copy, Default)]
struct SegBlk {
    ae: [L; 3],
    st: [L; 3],
    e: [[L; 3]; 3],
}

/// The segments' [`Step`]s (lanes), from sign-aligned keys.
#[inline(always)]
fn fill_body(blk: &mut [StepBlk], times: &[f64], keys: &[Quat]) {
    let ns = keys.len() - 1;
    for (b, out) in blk.iter_mut().enumerate() {
        let mut q0 = [[0.0; LANES]; 4];
        let mut q1 = [[0.0; LANES]; 4];
        let mut h = [0.0; LANES];
        for l in 0..LANES {
            let i = (b * LANES + l).min(ns - 1);
            for c in 0..4 {
                q0[c][l] = keys[i][c];
                q1[c][l] = keys[i + 1][c];
            }
            h[l] = times[i + 1] - times[i];
        }
        for l in 0..LANES {
            let s = Step::new(
                std::array::from_fn(|c| q0[c][l]),
                std::array::from_fn(|c| q1[c][l]),
                h[l],
            );
            out.set(l, &s);
        }
    }
}

/// [`SegBlk`] of every segment at the rates `w` (`FULL`: with `e`).
#[inline(always)]
fn seg_body<const FULL: bool>(blk: &[StepBlk], w: &[V3], out: &mut [SegBlk]) {
    let ns = w.len() - 1;
    for (b, (sb, ob)) in blk.iter().zip(out.iter_mut()).enumerate() {
        let mut w0 = [[0.0; LANES]; 3];
        let mut w1 = [[0.0; LANES]; 3];
        for l in 0..LANES {
            let i = (b * LANES + l).min(ns - 1);
            set3(&mut w0, l, w[i]);
            set3(&mut w1, l, w[i + 1]);
        }
        for l in 0..LANES {
            let s = sb.get(l);
            let (wa, wb) = (get3(&w0, l), get3(&w1, l));
            let d = mv(&s.a, wb);
            let g = s.grad(d);
            let ih = 1.0 / s.h;
            let s_end = add(
                sc(s.v, -6.0 * ih * ih),
                sc(add(sc(wa, 2.0), sc(d, 4.0)), ih),
            );
            set3(&mut ob.ae, l, add(mv(&s.j, s_end), sc(mv(&g, d), 0.5)));
            let st = sub(sc(s.v, 6.0 * ih * ih), sc(add(sc(wa, 4.0), sc(d, 2.0)), ih));
            set3(&mut ob.st, l, st);
            if FULL {
                let aga = mm(&s.a, &mm(&g, &s.a));
                let e: M3 = std::array::from_fn(|r| {
                    std::array::from_fn(|c| 4.0 * ih * s.a[r][c] + aga[r][c])
                });
                set33(&mut ob.e, l, &e);
            }
        }
    }
}

/// Define `$name(args)` running `$body(args)` compiled for AVX-512, AVX2 or the baseline,
/// chosen at run time (the same source: results are identical, no FMA is used; only the
/// vector width changes).
macro_rules! widen {
    ($name:ident, $body:ident $(::<$g:tt>)?, ($($a:ident: $t:ty),*)) => {
        fn $name($($a: $t),*) {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
                unsafe fn v512($($a: $t),*) {
                    $body$(::<$g>)?($($a),*)
                }
                #[target_feature(enable = "avx2")]
                unsafe fn v256($($a: $t),*) {
                    $body$(::<$g>)?($($a),*)
                }
                if crate::par::avx512() {
                    // SAFETY: the CPU has these features (checked at run time).
                    return unsafe { v512($($a),*) };
                }
                if crate::par::avx2() {
                    // SAFETY: as above.
                    return unsafe { v256($($a),*) };
                }
            }
            $body$(::<$g>)?($($a),*)
        }
    };
}

widen!(fill_wide, fill_body, (blk: &mut [StepBlk], times: &[f64], keys: &[Quat]));
widen!(seg_full, seg_body::<true>, (blk: &[StepBlk], w: &[V3], out: &mut [SegBlk]));
widen!(seg_res, seg_body::<false>, (blk: &[StepBlk], w: &[V3], out: &mut [SegBlk]));

fn fill_steps(blk: &mut Vec<StepBlk>, times: &[f64], keys: &[Quat]) {
    let ns = keys.len() - 1;
    // every lane is written below: no clearing pass over the kept scratch
    blk.resize(ns.div_ceil(LANES), StepBlk::default());
    fill_wide(blk, times, keys)
}

fn seg_pass(blk: &[StepBlk], w: &[V3], full: bool, out: &mut Vec<SegBlk>) {
    out.resize(blk.len(), SegBlk::default());
    if full {
        seg_full(blk, w, out)
    } else {
        seg_res(blk, w, out)
    }
}

/// Scratch of [`build`], kept per thread between constructions (up to [`KEEP_BYTES`]) so that a
/// construction neither allocates nor touches fresh pages.
///
/// The Newton system's row `j` (the C2 condition at key `k`, between segments `p` and `n`) is
/// `L x_{j−1} + D x_j + U x_{j+1} = −r` with `L = 2 J_p / h_p`, `D = (4/h_p + 4/h_n) I + G A_p`,
/// `U = 2 A_n / h_n`. Each row is multiplied by `A_p` (`A_p J_p = I`), so that `L` becomes the
/// scalar `2/h_p`: the block elimination then needs no matrix product with `L`, and the
/// right-hand sides of the cyclic border stay cheap.
#[derive(Default)]
struct Work {
    steps: Vec<StepBlk>,
    seg: Vec<SegBlk>,
    w: Vec<V3>,
    wn: Vec<V3>,
    /// `A_p U` per row (constant).
    up: Vec<M3>,
    /// Forward elimination: `C_j = m_j⁻¹ U'_j`, `y_j`, and (cyclic) the border columns `Z_j`.
    c: Vec<M3>,
    y: Vec<V3>,
    z: Vec<M3>,
    dx: Vec<V3>,
    /// Cyclic: the border row's (key 0's) diagonal block and right-hand side.
    bd: M3,
    brhs: V3,
}

/// The most scratch memory a thread keeps between constructions (about 6,000 keys).
const KEEP_BYTES: usize = 4 << 20;

/// Segment `i`'s `A`, `h` and `v`.
#[inline(always)]
fn seg_a(st: &[StepBlk], i: usize) -> M3 {
    get33(&st[i / LANES].a, i % LANES)
}
#[inline(always)]
fn seg_h(st: &[StepBlk], i: usize) -> f64 {
    st[i / LANES].h[i % LANES]
}
#[inline(always)]
fn seg_v(st: &[StepBlk], i: usize) -> V3 {
    get3(&st[i / LANES].v, i % LANES)
}

impl Work {
    fn bytes(&self) -> usize {
        use std::mem::size_of;
        self.steps.capacity() * size_of::<StepBlk>()
            + self.seg.capacity() * size_of::<SegBlk>()
            + (self.w.capacity() + self.wn.capacity() + self.y.capacity() + self.dx.capacity())
                * size_of::<V3>()
            + (self.up.capacity() + self.c.capacity() + self.z.capacity()) * size_of::<M3>()
    }
}

thread_local! {
    static WORK: std::cell::RefCell<Work> = std::cell::RefCell::new(Work::default());
}

/// The layout of the unknowns: rows `0..n`, row `j` the key `j + off` (open: the interior keys
/// `1..K−1`; cyclic: keys `0..K−1`, with `ω_{K−1} ≡ ω_0`).
#[derive(Clone, Copy)]
struct Layout {
    n: usize,
    off: usize,
    ns: usize,
    cyclic: bool,
}

impl Layout {
    fn prev(&self, k: usize) -> usize {
        if k == 0 {
            self.ns - 1
        } else {
            k - 1
        }
    }
}

/// One pass over the rows at the rates `w`: the residual's largest entry and, when `full`, the
/// forward elimination of the (preconditioned) Newton system at `w` into `ws.c`, `ws.y` (and
/// `ws.z`, `ws.bd`, `ws.brhs` when cyclic). The second value is false where a pivot block is
/// singular or not finite (the factors are then unusable).
fn sweep(lay: Layout, steps: &[StepBlk], w: &[V3], full: bool, ws: &mut Work) -> (f64, bool) {
    let Layout { n, off, cyclic, .. } = lay;
    let Work {
        seg,
        up,
        c,
        y,
        z,
        bd,
        brhs,
        ..
    } = ws;
    seg_pass(steps, w, full, seg);
    let seg = &*seg;
    if full {
        c.resize(n, [[0.0; 3]; 3]);
        y.resize(n, [0.0; 3]);
        if cyclic {
            z.resize(n, [[0.0; 3]; 3]);
        }
    }
    let mut rmax = 0.0f64;
    let mut ok = true;
    for j in 0..n {
        let k = j + off;
        let p = lay.prev(k);
        let (bp, lp) = (&seg[p / LANES], p % LANES);
        let (bk, lk) = (&seg[k / LANES], k % LANES);
        let r = sub(get3(&bp.ae, lp), get3(&bk.st, lk));
        rmax = rmax.max(norm_inf(r));
        if !full {
            continue;
        }
        // A_p D = E_p + (4/h_n) A_p; right-hand side −A_p r
        let ap = seg_a(steps, p);
        let cn = 4.0 / seg_h(steps, k);
        let ep = get33(&bp.e, lp);
        let dp: M3 = std::array::from_fn(|a| std::array::from_fn(|b| ep[a][b] + cn * ap[a][b]));
        let rhs = sc(mv(&ap, r), -1.0);
        let l = 2.0 / seg_h(steps, p);
        if cyclic && j == 0 {
            *bd = dp;
            *brhs = rhs;
            continue;
        }
        // cyclic: rows 1..n form the inner system (its first row has no inner predecessor)
        let first = if cyclic { j == 1 } else { j == 0 };
        let m = if first {
            dp
        } else {
            msub(&dp, &mscale(&c[j - 1], l))
        };
        // m⁻¹ = adj(m) / det: the products with the adjugate run while the division is
        // under way (it is on the rows' dependency chain); a singular or non-finite pivot
        // leaves the flag false, checked once after the pass
        let (adj, det) = adjugate(&m);
        let id = 1.0 / det;
        ok &= det.abs() > 0.0 && det.is_finite() && id.is_finite();
        c[j] = if j + 1 < n {
            mscale(&mm(&adj, &up[j]), id)
        } else {
            [[0.0; 3]; 3]
        };
        let b = if first {
            rhs
        } else {
            sub(rhs, sc(y[j - 1], l))
        };
        y[j] = sc(mv(&adj, b), id);
        if cyclic {
            // the border columns: row 1 couples to x_0 through L' = l I, row n−1 through U'
            let mut b = if first { eye(l) } else { mscale(&z[j - 1], -l) };
            if j == n - 1 {
                b = madd(&b, &up[j]);
            }
            z[j] = mscale(&mm(&adj, &b), id);
        }
    }
    (rmax, ok)
}

/// Back substitution after a full [`sweep`]: the Newton step into `ws.y`; `None` where the
/// cyclic border's block is singular.
fn back(lay: Layout, steps: &[StepBlk], ws: &mut Work) -> Option<()> {
    let Layout { n, cyclic, ns, .. } = lay;
    let Work {
        up,
        c,
        y,
        z,
        bd,
        brhs,
        ..
    } = ws;
    if !cyclic {
        for j in (0..n - 1).rev() {
            y[j] = sub(y[j], mv(&c[j], y[j + 1]));
        }
        return Some(());
    }
    let l0 = 2.0 / seg_h(steps, ns - 1);
    if n == 1 {
        // one segment whose ends are the same key: L, D and U all act on x_0
        let m = madd(&madd(bd, &eye(l0)), &up[0]);
        y[0] = mv(&inv(&m)?, *brhs);
        return Some(());
    }
    for j in (1..n - 1).rev() {
        y[j] = sub(y[j], mv(&c[j], y[j + 1]));
        z[j] = msub(&z[j], &mm(&c[j], &z[j + 1]));
    }
    // row 0: l0 x_{n−1} + D'_0 x_0 + U'_0 x_1 = rhs_0, with x_j = y_j − Z_j x_0
    let s = msub(&msub(bd, &mm(&up[0], &z[1])), &mscale(&z[n - 1], l0));
    let rhs = sub(sub(*brhs, mv(&up[0], y[1])), sc(y[n - 1], l0));
    let x0 = mv(&inv(&s)?, rhs);
    y[0] = x0;
    for j in 1..n {
        y[j] = sub(y[j], mv(&z[j], x0));
    }
    Some(())
}

fn not_converged(what: String) -> CoreError {
    CoreError::Degenerate {
        arg: "rotations",
        index: 0,
        what,
    }
}

/// Build the segments of the C2 spline through sign-aligned keys (see the module doc).
pub(crate) fn build(times: &[f64], keys: &[Quat], cyclic: bool) -> Result<Vec<Segment>> {
    let mut ws = WORK.with(|c| c.take());
    let out = build_in(times, keys, cyclic, &mut ws);
    if ws.bytes() <= KEEP_BYTES {
        WORK.with(|c| c.replace(ws));
    }
    out
}

fn build_in(times: &[f64], keys: &[Quat], cyclic: bool, ws: &mut Work) -> Result<Vec<Segment>> {
    let ns = keys.len() - 1;
    let mut steps = std::mem::take(&mut ws.steps);
    fill_steps(&mut steps, times, keys);
    let mut w = std::mem::take(&mut ws.w);
    let mut wn = std::mem::take(&mut ws.wn);
    let mut dx = std::mem::take(&mut ws.dx);
    let out = solve_rates(&steps, ns, cyclic, ws, &mut w, &mut wn, &mut dx).map(|()| {
        (0..ns)
            .map(|i| {
                let (h, v) = (seg_h(&steps, i), seg_v(&steps, i));
                let m0 = sc(w[i], h);
                let m1 = sc(mv(&seg_a(&steps, i), w[i + 1]), h);
                let a = sub(add(m0, m1), sc(v, 2.0));
                let b = sub(sub(sc(v, 3.0), sc(m0, 2.0)), m1);
                [a, b, m0]
            })
            .collect()
    });
    ws.steps = steps;
    ws.w = w;
    ws.wn = wn;
    ws.dx = dx;
    out
}

/// The rates at every key (into `w`): initial guess, then Newton with a backtracking line
/// search (see the module doc).
fn solve_rates(
    steps: &[StepBlk],
    ns: usize,
    cyclic: bool,
    ws: &mut Work,
    w: &mut Vec<V3>,
    wn: &mut Vec<V3>,
    dx: &mut Vec<V3>,
) -> Result<()> {
    let nk = ns + 1;
    let chord = |i: usize| sc(seg_v(steps, i), 1.0 / seg_h(steps, i));
    w.clear();
    w.resize(nk, [0.0; 3]);
    w[0] = chord(0);
    w[nk - 1] = chord(ns - 1);
    for k in 1..nk - 1 {
        w[k] = sc(add(chord(k - 1), chord(k)), 0.5);
    }
    // unknown keys: interior (1..K−1) or, cyclic, 0..K−1 with ω_{K−1} ≡ ω_0
    let lay = Layout {
        n: if cyclic { nk - 1 } else { nk - 2 },
        off: if cyclic { 0 } else { 1 },
        ns,
        cyclic,
    };
    if cyclic {
        w[0] = sc(add(w[0], w[nk - 1]), 0.5);
        w[nk - 1] = w[0];
    }
    if lay.n == 0 {
        return Ok(());
    }
    let scale = (0..ns)
        .map(|i| norm_inf(seg_v(steps, i)) / seg_h(steps, i))
        .fold(0.0f64, f64::max)
        .max(f64::MIN_POSITIVE);
    // U' = A_p U = (2/h_n) A_p A_n does not depend on the rates: built once
    ws.up.clear();
    ws.up.extend((0..lay.n).map(|j| {
        let k = j + lay.off;
        let p = lay.prev(k);
        mscale(
            &mm(&seg_a(steps, p), &seg_a(steps, k)),
            2.0 / seg_h(steps, k),
        )
    }));
    wn.clear();
    wn.extend_from_slice(w);
    let (mut r0, mut ok) = sweep(lay, steps, w, true, ws);
    let mut last_full: Option<f64> = None;
    for _ in 0..MAX_ITER {
        if !ok || back(lay, steps, ws).is_none() {
            break;
        }
        std::mem::swap(dx, &mut ws.y);
        let dmax = dx.iter().map(|&x| norm_inf(x)).fold(0.0f64, f64::max);
        let mut t = 1.0;
        let (step, converged) = loop {
            for (j, dk) in dx.iter().enumerate() {
                let k = j + lay.off;
                wn[k] = add(w[k], sc(*dk, t));
            }
            if cyclic {
                wn[nk - 1] = wn[0];
            }
            let step = dmax * t;
            let wmax = wn.iter().map(|&x| norm_inf(x)).fold(0.0f64, f64::max);
            let tol = TOL * (scale + wmax);
            // converged: this step is below the tolerance, or two full Newton steps in a row
            // contract quadratically so far that the next one (≈ step³/previous², the
            // quadratic model's prediction) is ten times below it; then the residual at the
            // new rates is only checked (no factors needed)
            let predicted = last_full.map_or(f64::INFINITY, |s0| step * (step / s0) * (step / s0));
            let conv = step <= tol
                || (t == 1.0 && step < 1e-3 * scale.max(wmax) && predicted <= 0.1 * tol);
            let (n1, ok1) = sweep(lay, steps, wn, !conv, ws);
            if n1.is_finite() && (n1 <= r0 * (1.0 - 1e-4 * t) || n1 <= 1e-13 * scale || t < 1e-3) {
                r0 = n1;
                ok = ok1;
                break (step, conv);
            }
            t *= 0.5;
        };
        std::mem::swap(w, wn);
        if !(step.is_finite()) {
            break;
        }
        if converged {
            return Ok(());
        }
        last_full = (t == 1.0).then_some(step);
    }
    Err(not_converged(format!(
        "give a rotation_spline whose C2 system did not converge in {MAX_ITER} Newton \
         iterations (residual {r0:.3e}); the keys or their times are too irregular for it"
    )))
}

/// The rotation of segment `seg` starting at key `q` at local parameter `u`, on any scalar.
#[inline(always)]
pub(crate) fn eval<S: Scalar>(q: GQuat<S>, seg: &Segment, u: S) -> GQuat<S> {
    let half = S::c(0.5);
    let th: [S; 3] = std::array::from_fn(|k| {
        u * (S::c(seg[2][k]) + u * (S::c(seg[1][k]) + u * S::c(seg[0][k]))) * half
    });
    gmul(q, gexp_pure(th))
}

/// Structure-of-arrays copy of a block of lanes' segments (start key and cubic) for the SIMD
/// path: one fast sine/cosine per query.
#[derive(Clone, Copy)]
pub(crate) struct RsLanes {
    key: [[f64; LANES]; 4],
    seg: [[[f64; LANES]; 3]; 3],
}

impl Default for RsLanes {
    fn default() -> Self {
        RsLanes {
            key: [[0.0; LANES]; 4],
            seg: [[[0.0; LANES]; 3]; 3],
        }
    }
}

impl RsLanes {
    #[inline(always)]
    pub fn set(&mut self, l: usize, key: &Quat, seg: &Segment) {
        for c in 0..4 {
            self.key[c][l] = key[c];
        }
        for j in 0..3 {
            for c in 0..3 {
                self.seg[j][c][l] = seg[j][c];
            }
        }
    }

    /// Evaluate every lane; `bad[l]` where the half angle is beyond the fast sine's range or
    /// not finite (the caller takes the scalar path there).
    #[inline(always)]
    pub fn eval(&self, u: &[f64; LANES], out: &mut [[f64; LANES]; 4], bad: &mut [bool; LANES]) {
        for l in 0..LANES {
            let uu = u[l];
            let p: [f64; 3] = std::array::from_fn(|k| {
                0.5 * uu * (self.seg[2][k][l] + uu * (self.seg[1][k][l] + uu * self.seg[0][k][l]))
            });
            let y = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
            let n = y.sqrt();
            let ok = n <= fastmath::SIN_RANGE;
            let (s, c) = fastmath::sin_cos(if ok { n } else { 0.0 });
            let small = y <= 1e-8;
            let k = if small {
                1.0 - y / 6.0 + y * y / 120.0
            } else {
                s / n
            };
            let c = if small {
                1.0 - y / 2.0 + y * y / 24.0
            } else {
                c
            };
            let e = [p[0] * k, p[1] * k, p[2] * k, c];
            let q: Quat = std::array::from_fn(|cc| self.key[cc][l]);
            let r = quat::mul(q, e);
            for cc in 0..4 {
                out[cc][l] = r[cc];
            }
            bad[l] = !ok;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn jet(y: f64) -> [f64; 3] {
        let n = y.sqrt();
        sinc_jet(y, if n > 0.0 { n.sin() / n } else { 1.0 }, n.cos())
    }

    /// The series and the closed forms of `sinc_jet` agree where they meet (y = 1/4) and
    /// below it; the derivatives match central differences.
    #[test]
    fn sinc_jet_series_meets_closed_form() {
        let closed = |y: f64| {
            let n = y.sqrt();
            let k = n.sin() / n;
            let k1 = (n.cos() - k) / (2.0 * y);
            [k, k1, (-0.5 * k - 3.0 * k1) / (2.0 * y)]
        };
        for (a, b, tol) in [
            (jet(0.25 - 1e-15), closed(0.25), 1e-13),
            (jet(0.2), closed(0.2), 1e-12),
        ] {
            for d in 0..3 {
                assert!((a[d] - b[d]).abs() <= tol * b[d].abs(), "{d}: {a:?} {b:?}");
            }
        }
        // y → 0: 1, −1/6, 1/60
        let z = jet(0.0);
        assert_eq!(z[0], 1.0);
        assert!((z[1] + 1.0 / 6.0).abs() < 1e-17 && (z[2] - 1.0 / 60.0).abs() < 1e-17);
        for y in [1e-3, 0.1, 0.2, 0.3, 1.0, 2.4] {
            let e = 1e-5;
            let j = jet(y);
            let fd1 = (jet(y + e)[0] - jet(y - e)[0]) / (2.0 * e);
            let fd2 = (jet(y + e)[1] - jet(y - e)[1]) / (2.0 * e);
            assert!((fd1 - j[1]).abs() < 1e-9, "k' at {y}");
            assert!((fd2 - j[2]).abs() < 1e-9, "k'' at {y}");
        }
    }
}
