//! The lanes every vectorised kernel runs in: items are gathered into structure-of-arrays
//! blocks of [`LANES`] so that the compiler vectorises the branch-free per-item body
//! (`MapLane`: one item of `I` scalars to `O` scalars; `PairLane`: the pair kernels
//! slerp / nlerp / lerp). The track curves gather their segments into the same lanes.

use crate::batch::at;
use crate::quat::Quat;
use crate::real::Real;

/// Lanes per block (every vectorised kernel of the crate).
pub const LANES: usize = 8;

/// A branch-free function of one item of `I` scalars to `O` scalars, with a "needs attention"
/// flag (bad input, or an item the fast formula does not cover).
pub trait MapLane<const I: usize, const O: usize>: Copy {
    /// The per-item function.
    fn lane(self, x: [f64; I]) -> ([f64; O], bool);
}

/// Apply `f` to every item (length-1 broadcasting of `inp`), writing `out`; returns the
/// flags per item through `flag(index)` for those flagged (the caller decides what to do).
#[inline(always)]
pub fn map_blocks<T: Real, const I: usize, const O: usize, F: MapLane<I, O>>(
    out: &mut [[T; O]],
    inp: &[[T; I]],
    start: usize,
    f: F,
    mut flag: impl FnMut(usize),
) {
    let n = out.len();
    let mut k = 0;
    let mut x = [[0.0f64; LANES]; I];
    let mut y = [[0.0f64; LANES]; O];
    let mut fl = [false; LANES];
    while k < n {
        let m = LANES.min(n - k);
        for l in 0..LANES {
            let i = start + k + l.min(m - 1);
            let src = if inp.len() == 1 { &inp[0] } else { &inp[i] };
            for c in 0..I {
                x[c][l] = src[c].to_f64();
            }
        }
        for l in 0..LANES {
            let xi: [f64; I] = std::array::from_fn(|c| x[c][l]);
            let (yi, b) = f.lane(xi);
            for c in 0..O {
                y[c][l] = yi[c];
            }
            fl[l] = b;
        }
        for l in 0..m {
            out[k + l] = std::array::from_fn(|c| T::from_f64(y[c][l]));
            if fl[l] {
                flag(start + k + l);
            }
        }
        k += LANES;
    }
}

/// A branch-free per-item function of a pair kernel (monomorphised and inlined into
/// [`pair_blocks`], which a closure would not reliably be).
pub(crate) trait PairLane: Copy {
    fn lane(self, q0: Quat, q1: Quat, t: f64) -> (Quat, bool);
}

/// Run a branch-free per-item function over blocks of [`LANES`] items in structure-of-arrays
/// form, so that the compiler vectorises it; pushes the index
/// of every flagged item onto `flagged`, in order.
#[inline(always)]
pub(crate) fn pair_blocks<T: Real, F: PairLane>(
    out: &mut [[T; 4]],
    q0: &[[T; 4]],
    q1: &[[T; 4]],
    t: &[T],
    start: usize,
    f: F,
    flagged: &mut Vec<usize>,
) {
    let n = out.len();
    if n <= 2 {
        // one or two items (a one-pair call): the lane function on each, without the block's
        // gather, padding and scatter. The same operations on the same values as a lane of a
        // block (the block is this function vectorised), so the same bits.
        for (l, o) in out.iter_mut().enumerate() {
            let i = start + l;
            let (x, y) = (at(q0, i), at(q1, i));
            let (q, e) = f.lane(
                [x[0].to_f64(), x[1].to_f64(), x[2].to_f64(), x[3].to_f64()],
                [y[0].to_f64(), y[1].to_f64(), y[2].to_f64(), y[3].to_f64()],
                at(t, i).to_f64(),
            );
            *o = [
                T::from_f64(q[0]),
                T::from_f64(q[1]),
                T::from_f64(q[2]),
                T::from_f64(q[3]),
            ];
            if e {
                flagged.push(i);
            }
        }
        return;
    }
    let mut k = 0;
    while k < n {
        let m = LANES.min(n - k);
        // gather a block into structure-of-arrays form (the last item repeats as padding)
        let mut a = [[0.0f64; LANES]; 4];
        let mut b = [[0.0f64; LANES]; 4];
        let mut tt = [0.0f64; LANES];
        if m == LANES && q0.len() > 1 && q1.len() > 1 && t.len() > 1 {
            let i = start + k;
            let (x, y, z) = (&q0[i..i + LANES], &q1[i..i + LANES], &t[i..i + LANES]);
            for l in 0..LANES {
                for c in 0..4 {
                    a[c][l] = x[l][c].to_f64();
                    b[c][l] = y[l][c].to_f64();
                }
                tt[l] = z[l].to_f64();
            }
        } else {
            for l in 0..LANES {
                let i = start + k + l.min(m - 1);
                let (x, y) = (at(q0, i), at(q1, i));
                for c in 0..4 {
                    a[c][l] = x[c].to_f64();
                    b[c][l] = y[c].to_f64();
                }
                tt[l] = at(t, i).to_f64();
            }
        }
        let mut r = [[0.0f64; LANES]; 4];
        let mut bl = [false; LANES];
        for l in 0..LANES {
            let (q, e) = f.lane(
                [a[0][l], a[1][l], a[2][l], a[3][l]],
                [b[0][l], b[1][l], b[2][l], b[3][l]],
                tt[l],
            );
            for c in 0..4 {
                r[c][l] = q[c];
            }
            bl[l] = e;
        }
        if m == LANES {
            let o = &mut out[k..k + LANES];
            for l in 0..LANES {
                o[l] = [
                    T::from_f64(r[0][l]),
                    T::from_f64(r[1][l]),
                    T::from_f64(r[2][l]),
                    T::from_f64(r[3][l]),
                ];
            }
        } else {
            for l in 0..m {
                out[k + l] = [
                    T::from_f64(r[0][l]),
                    T::from_f64(r[1][l]),
                    T::from_f64(r[2][l]),
                    T::from_f64(r[3][l]),
                ];
            }
        }
        if bl.iter().fold(false, |x, y| x | *y) {
            for (l, &b) in bl.iter().enumerate().take(m) {
                if b {
                    flagged.push(start + k + l);
                }
            }
        }
        k += LANES;
    }
}
