//! Block mapping of branch-free per-item functions: items are gathered into
//! structure-of-arrays blocks of [`LANES`] so that the compiler vectorises the per-lane body.

use crate::real::Real;

/// Lanes per block.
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
