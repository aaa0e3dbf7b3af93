//! Parallel execution of batch kernels: a process-wide thread limit and chunked runs on
//! rayon's global pool, only above a size where threads pay for themselves.

use std::sync::atomic::{AtomicUsize, Ordering};

use crate::error::{CoreError, Result};

/// 0 = not set: use every core rayon sees.
static THREADS: AtomicUsize = AtomicUsize::new(0);

/// Below this many items a kernel runs on the calling thread (no thread start-up cost).
pub const MIN_PARALLEL: usize = 32 * 1024;

/// Limit the threads batch kernels use (`None`: all cores).
pub fn set_threads(n: Option<usize>) {
    THREADS.store(n.unwrap_or(0), Ordering::Relaxed);
}

/// Threads batch kernels use.
pub fn threads() -> usize {
    match THREADS.load(Ordering::Relaxed) {
        0 => rayon::current_num_threads().max(1),
        n => n,
    }
}

/// Run `f(start, chunk)` over `out` split into one contiguous chunk per thread (or one chunk
/// for small inputs), and return the error of the lowest-index item if any chunk fails, so
/// that the reported item does not depend on the number of threads.
pub fn run<O: Send, F>(out: &mut [O], f: F) -> Result<()>
where
    F: Fn(usize, &mut [O]) -> Result<()> + Sync,
{
    let n = out.len();
    let th = threads();
    if th <= 1 || n < MIN_PARALLEL {
        return f(0, out);
    }
    let per = n.div_ceil(th);
    let mut errs: Vec<Option<CoreError>> = Vec::new();
    rayon::scope(|s| {
        let mut slots: Vec<&mut Option<CoreError>> = Vec::new();
        errs.resize_with(n.div_ceil(per), || None);
        for e in errs.iter_mut() {
            slots.push(e);
        }
        for ((k, chunk), slot) in out.chunks_mut(per).enumerate().zip(slots) {
            let f = &f;
            s.spawn(move |_| {
                if let Err(e) = f(k * per, chunk) {
                    *slot = Some(e);
                }
            });
        }
    });
    match errs
        .into_iter()
        .flatten()
        .min_by_key(|e| e.index().unwrap_or(0))
    {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// Which SIMD code path the kernels take on this machine.
pub fn simd_level() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if avx512() {
            return "avx512";
        }
        if std::is_x86_feature_detected!("avx2") {
            return "avx2";
        }
        "sse2"
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        "portable"
    }
}

/// AVX-512 F + DQ + VL present (the kernels' widest path).
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn avx512() -> bool {
    std::is_x86_feature_detected!("avx512f")
        && std::is_x86_feature_detected!("avx512dq")
        && std::is_x86_feature_detected!("avx512vl")
}

/// Define `$name(args) -> ret` dispatching at run time to copies of `$body` compiled for
/// AVX-512, AVX2 or the baseline (SSE2): the body is the same source, so results are identical
/// (no FMA is ever used), only the vector width changes.
#[macro_export]
#[doc(hidden)]
macro_rules! dispatch {
    ($(#[$m:meta])* $vis:vis fn $name:ident<$T:ident: Real>($($a:ident: $ty:ty),* $(,)?) -> $ret:ty $body:block) => {
        $(#[$m])* #[allow(clippy::too_many_arguments)]
        $vis fn $name<$T: $crate::real::Real>($($a: $ty),*) -> $ret {
            #[inline(always)]
            #[allow(clippy::too_many_arguments)]
            fn body<$T: $crate::real::Real>($($a: $ty),*) -> $ret $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
                #[allow(clippy::too_many_arguments)]
                unsafe fn v512<$T: $crate::real::Real>($($a: $ty),*) -> $ret { body($($a),*) }
                #[target_feature(enable = "avx2")]
                #[allow(clippy::too_many_arguments)]
                unsafe fn v256<$T: $crate::real::Real>($($a: $ty),*) -> $ret { body($($a),*) }
                if $crate::par::avx512() {
                    // SAFETY: the CPU has these features (checked at run time).
                    return unsafe { v512($($a),*) };
                }
                if std::is_x86_feature_detected!("avx2") {
                    // SAFETY: as above.
                    return unsafe { v256($($a),*) };
                }
            }
            body($($a),*)
        }
    };
}
