//! Euler sequences of 1, 2 or 3 axes (scipy's `from_euler` accepts all three).
//!
//! A sequence of fewer than three axes is the three-axis sequence completed with axes whose
//! angles are 0: their elementary rotations are exactly the identity (sin 0 = 0, cos 0 = 1), so
//! the product is exactly that of the given axes.

use crate::error::{CoreError, Result};
use crate::euler::{from_euler_into, EulerSeq};
use crate::real::Real;

/// A parsed sequence of 1 to 3 axes: the completed three-axis sequence and the axes given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AxesSeq {
    /// The sequence completed to three axes (the added angles are 0).
    pub seq: EulerSeq,
    /// How many axes were given (1, 2 or 3).
    pub len: usize,
}

impl AxesSeq {
    /// Parse 1 to 3 letters from x, y, z, all upper case (intrinsic) or all lower case
    /// (extrinsic), no axis next to itself: `"z"`, `"XY"`, `"zyx"`, `"ZXZ"`.
    pub fn parse(seq: &str) -> Result<AxesSeq> {
        let n = seq.chars().count();
        let bad = |why: &str| CoreError::InvalidArgument {
            arg: "seq",
            what: format!(
                "must be 1 to 3 letters from x, y, z, all upper case (intrinsic, e.g. 'XYZ') \
                 or all lower case (extrinsic, e.g. 'xyz'), with no axis repeated next to \
                 itself; got {seq:?} ({why})"
            ),
        };
        if n == 0 || n > 3 {
            return Err(bad("not 1 to 3 letters"));
        }
        let upper = seq.chars().all(|c| matches!(c, 'X' | 'Y' | 'Z'));
        let lower = seq.chars().all(|c| matches!(c, 'x' | 'y' | 'z'));
        if !upper && !lower {
            return Err(bad("letters outside x, y, z or mixed case"));
        }
        let idx = |c: char| match c.to_ascii_lowercase() {
            'x' => 0usize,
            'y' => 1,
            _ => 2,
        };
        let given: Vec<usize> = seq.chars().map(idx).collect();
        if given.windows(2).any(|w| w[0] == w[1]) {
            return Err(bad("an axis repeated next to itself"));
        }
        // complete with the next axes in cyclic order (each differs from its neighbour)
        let mut axes = [0usize; 3];
        axes[..n].copy_from_slice(&given);
        for k in n..3 {
            axes[k] = (axes[k - 1] + 1) % 3;
        }
        Ok(AxesSeq {
            seq: EulerSeq {
                axes,
                intrinsic: upper,
            },
            len: n,
        })
    }
}

/// Batch Euler angles → quaternions for a sequence of 1 to 3 axes: `angles` holds
/// `seq.len` angles per item (`out.len()` items, or one item for all). See
/// [`crate::euler::from_euler_into`] for the formulas and errors.
pub fn from_euler_axes_into<T: Real>(
    out: &mut [[T; 4]],
    angles: &[T],
    seq: AxesSeq,
    degrees: bool,
) -> Result<()> {
    let n = seq.len;
    if !angles.len().is_multiple_of(n) {
        return Err(CoreError::Length {
            arg: "angles",
            expected: format!("a multiple of {n}"),
            got: angles.len(),
        });
    }
    if n == 3 {
        return from_euler_into(out, angles.as_chunks::<3>().0, seq.seq, degrees);
    }
    let zero = T::from_f64(0.0);
    let padded: Vec<[T; 3]> = angles
        .chunks_exact(n)
        .map(|a| {
            let mut p = [zero; 3];
            p[..n].copy_from_slice(a);
            p
        })
        .collect();
    from_euler_into(out, &padded, seq.seq, degrees)
}
