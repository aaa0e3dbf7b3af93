//! Storage types.
//!
//! Batch kernels read and write `f32` or `f64` storage; all arithmetic runs in `f64`. For `f32`
//! data this makes every result the correctly rounded value of an f64 computation (errors of a
//! fraction of an f32 ulp, far below what f32 arithmetic would give), at the price of f64 speed.

/// A floating-point storage type for batch kernels: `f32` or `f64`.
pub trait Real: Copy + Send + Sync + PartialEq + PartialOrd + std::fmt::Debug + 'static {
    /// Widen to the compute type.
    fn to_f64(self) -> f64;
    /// Round from the compute type.
    fn from_f64(v: f64) -> Self;
    /// Largest allowed `| |q| - 1 |` for an input that must be a unit quaternion.
    const UNIT_TOL: f64;
    /// Name used in messages.
    const NAME: &'static str;
}

impl Real for f64 {
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v
    }
    const UNIT_TOL: f64 = 1e-6;
    const NAME: &'static str = "float64";
}

impl Real for f32 {
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    const UNIT_TOL: f64 = 1e-5;
    const NAME: &'static str = "float32";
}

/// Widen a stored quaternion.
#[inline(always)]
pub fn load4<T: Real>(q: &[T; 4]) -> [f64; 4] {
    [q[0].to_f64(), q[1].to_f64(), q[2].to_f64(), q[3].to_f64()]
}

/// Round a quaternion into storage.
#[inline(always)]
pub fn store4<T: Real>(q: [f64; 4]) -> [T; 4] {
    [
        T::from_f64(q[0]),
        T::from_f64(q[1]),
        T::from_f64(q[2]),
        T::from_f64(q[3]),
    ]
}

/// Widen a stored 3-vector.
#[inline(always)]
pub fn load3<T: Real>(v: &[T; 3]) -> [f64; 3] {
    [v[0].to_f64(), v[1].to_f64(), v[2].to_f64()]
}

/// Round a 3-vector into storage.
#[inline(always)]
pub fn store3<T: Real>(v: [f64; 3]) -> [T; 3] {
    [T::from_f64(v[0]), T::from_f64(v[1]), T::from_f64(v[2])]
}

/// Widen a stored array.
#[inline(always)]
pub fn load<T: Real, const N: usize>(a: &[T; N]) -> [f64; N] {
    a.map(|v| v.to_f64())
}

/// Round an array into storage.
#[inline(always)]
pub fn store<T: Real, const N: usize>(a: [f64; N]) -> [T; N] {
    a.map(T::from_f64)
}
