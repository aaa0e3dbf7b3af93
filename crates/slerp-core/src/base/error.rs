//! The one error type of the core.
//!
//! Every fallible function returns [`CoreError`]. Each variant names the argument that is at
//! fault (`arg`) and, for batch inputs, the flat index of the first offending item (`index`,
//! counted in items — quaternions, matrices, times — not in scalars). Bindings map each kind to
//! one exception class; see `crates/slerp-python/src/errors.rs`.

use std::fmt;

/// What went wrong, where.
#[derive(Clone, Debug, PartialEq)]
pub enum CoreError {
    /// A value is NaN or infinite.
    NonFinite { arg: &'static str, index: usize },
    /// A quaternion that must be unit is not, within the storage type's tolerance.
    NotUnit {
        arg: &'static str,
        index: usize,
        norm: f64,
        tol: f64,
        of: &'static str,
    },
    /// The input has no unique answer (antipodal ends, zero quaternion, a matrix with no unique
    /// nearest rotation, a reflection, a zero axis).
    Degenerate {
        arg: &'static str,
        index: usize,
        what: String,
    },
    /// An argument's value is not one of the valid ones (Euler sequence, path, method, ...).
    InvalidArgument { arg: &'static str, what: String },
    /// Slice lengths that do not agree (a binding bug or a misuse of the Rust API).
    Length {
        arg: &'static str,
        expected: String,
        got: usize,
    },
    /// Key times are not strictly increasing, or a query lies outside the track.
    Times {
        arg: &'static str,
        index: usize,
        what: String,
    },
    /// Memory the input asks for cannot be allocated (bindings raise their out-of-memory
    /// error, Python's `MemoryError`): see [`try_vec`].
    OutOfMemory { arg: &'static str, bytes: usize },
}

/// Result alias.
pub type Result<T> = std::result::Result<T, CoreError>;

impl CoreError {
    /// The argument at fault.
    pub fn arg(&self) -> &'static str {
        match self {
            CoreError::NonFinite { arg, .. }
            | CoreError::NotUnit { arg, .. }
            | CoreError::Degenerate { arg, .. }
            | CoreError::InvalidArgument { arg, .. }
            | CoreError::Length { arg, .. }
            | CoreError::Times { arg, .. }
            | CoreError::OutOfMemory { arg, .. } => arg,
        }
    }

    /// Flat item index of the first offending item, when the error is about one item.
    pub fn index(&self) -> Option<usize> {
        match self {
            CoreError::NonFinite { index, .. }
            | CoreError::NotUnit { index, .. }
            | CoreError::Degenerate { index, .. }
            | CoreError::Times { index, .. } => Some(*index),
            CoreError::InvalidArgument { .. }
            | CoreError::Length { .. }
            | CoreError::OutOfMemory { .. } => None,
        }
    }

    /// The message without the location prefix.
    pub fn detail(&self) -> String {
        match self {
            CoreError::NonFinite { .. } => "contains NaN or infinity".to_string(),
            CoreError::NotUnit { norm, tol, of, .. } => format!(
                "is not a unit {of} (norm {norm}; allowed |norm - 1| <= {tol:e}); \
                 normalize it first"
            ),
            CoreError::Degenerate { what, .. } => what.clone(),
            CoreError::InvalidArgument { what, .. } => what.clone(),
            CoreError::Length { expected, got, .. } => {
                format!("has {got} items, expected {expected}")
            }
            CoreError::Times { what, .. } => what.clone(),
            CoreError::OutOfMemory { bytes, .. } => {
                format!("needs {bytes} bytes of memory, which cannot be allocated")
            }
        }
    }
}

impl fmt::Display for CoreError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.index() {
            Some(i) => write!(f, "{}[{}] {}", self.arg(), i, self.detail()),
            None => write!(f, "{} {}", self.arg(), self.detail()),
        }
    }
}

impl std::error::Error for CoreError {}

/// `n` copies of `value` in a new vector, or [`CoreError::OutOfMemory`] naming `arg` when it
/// cannot be allocated — where `vec![value; n]` would abort the process (and a size that
/// overflows would panic).
pub fn try_vec<T: Clone>(arg: &'static str, n: usize, value: T) -> Result<Vec<T>> {
    let oom = || CoreError::OutOfMemory {
        arg,
        bytes: n.saturating_mul(std::mem::size_of::<T>()),
    };
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| oom())?;
    v.resize(n, value);
    Ok(v)
}

/// The error for a name that is not one of `names` (the enums' `NAMES`, so that the message
/// lists exactly what the parser accepts).
pub(crate) fn one_of(arg: &'static str, names: &[&str], got: &str) -> CoreError {
    let list: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
    CoreError::InvalidArgument {
        arg,
        what: format!("must be one of {}, got {got:?}", list.join(", ")),
    }
}

/// A number for a message: plain when short, in exponent form when huge or tiny (so that
/// `1e300` does not print as 301 digits).
pub(crate) fn num(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e16).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn try_vec_reports_what_cannot_be_allocated() {
        assert_eq!(try_vec("t", 3, 1.5f64).unwrap(), vec![1.5; 3]);
        let e = try_vec("t", usize::MAX / 4, [0.0f64; 4]).unwrap_err();
        assert_eq!(
            e,
            CoreError::OutOfMemory {
                arg: "t",
                bytes: usize::MAX
            }
        );
        assert_eq!(e.index(), None);
        assert!(e.to_string().starts_with("t needs "), "{e}");
        let e = try_vec("keys", 1usize << 60, 0u8).unwrap_err(); // an exabyte: refused
        assert_eq!(e.arg(), "keys");
    }
}
