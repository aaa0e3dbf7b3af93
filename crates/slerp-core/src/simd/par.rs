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
    run_from(out, MIN_PARALLEL, f)
}

/// [`run`] with its own threshold: in parallel from `min` items of `out` on (for outputs of
/// which each item is much work, such as one block of a reduction).
pub fn run_from<O: Send, F>(out: &mut [O], min: usize, f: F) -> Result<()>
where
    F: Fn(usize, &mut [O]) -> Result<()> + Sync,
{
    let n = out.len();
    if n < min.max(2) {
        return f(0, out);
    }
    let th = threads();
    if th <= 1 {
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

/// The environment variable that forces a narrower SIMD path than the CPU's widest (read
/// once, at the first kernel call): `avx512`, `avx2` or `sse2` on x86_64 (`portable`
/// elsewhere), the names [`simd_level`] reports. Unset or empty: the widest the CPU has.
/// Every path gives the same bits (no FMA anywhere), so this changes only the speed: it lets
/// one machine measure the AVX2 and the baseline kernels beside the AVX-512 ones.
pub const SIMD_ENV: &str = "SLERP_SIMD";

/// The SIMD code paths of the `dispatch!`ed kernels, widest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Simd {
    /// AVX-512 F + DQ + VL (x86_64).
    Avx512,
    /// AVX2 (x86_64).
    Avx2,
    /// The target's baseline: SSE2 on x86_64, the portable code elsewhere.
    Baseline,
}

impl Simd {
    /// The level's name (what [`simd_level`] returns and [`SIMD_ENV`] accepts).
    pub fn name(self) -> &'static str {
        match self {
            Simd::Avx512 => "avx512",
            Simd::Avx2 => "avx2",
            Simd::Baseline if cfg!(target_arch = "x86_64") => "sse2",
            Simd::Baseline => "portable",
        }
    }

    /// The widest level this CPU runs.
    pub fn detected() -> Simd {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx512f")
                && std::is_x86_feature_detected!("avx512dq")
                && std::is_x86_feature_detected!("avx512vl")
            {
                return Simd::Avx512;
            }
            if std::is_x86_feature_detected!("avx2") {
                return Simd::Avx2;
            }
        }
        Simd::Baseline
    }

    /// The level a [`SIMD_ENV`] value asks for on a CPU whose widest level is `cpu`: unset
    /// or empty is `cpu`; a known name at most `cpu` is that level; anything else is an
    /// error saying what was asked and what this CPU runs (the kernels then take `cpu`).
    pub fn requested(value: Option<&str>, cpu: Simd) -> std::result::Result<Simd, String> {
        let v = match value {
            None => return Ok(cpu),
            Some("") => return Ok(cpu),
            Some(v) => v,
        };
        let all: &[Simd] = if cfg!(target_arch = "x86_64") {
            &[Simd::Avx512, Simd::Avx2, Simd::Baseline]
        } else {
            &[Simd::Baseline]
        };
        // the levels this CPU runs: its widest and every narrower one
        let runs: Vec<&str> = all
            .iter()
            .filter(|l| **l as u8 >= cpu as u8)
            .map(|l| l.name())
            .collect();
        match all.iter().find(|l| l.name() == v) {
            Some(&l) if runs.contains(&l.name()) => Ok(l),
            Some(_) => Err(format!(
                "{SIMD_ENV}={v:?} asks for a SIMD path this CPU does not have; it runs {}",
                runs.join(", ")
            )),
            None => Err(format!(
                "{SIMD_ENV}={v:?} is not a SIMD path; use one of {} (or leave it unset)",
                runs.join(", ")
            )),
        }
    }
}

/// The level the kernels take and, when [`SIMD_ENV`] could not be honoured, why.
fn chosen() -> &'static (Simd, Option<String>) {
    static CHOSEN: std::sync::OnceLock<(Simd, Option<String>)> = std::sync::OnceLock::new();
    CHOSEN.get_or_init(|| {
        let cpu = Simd::detected();
        let env = std::env::var_os(SIMD_ENV);
        let value = env.as_ref().map(|v| v.to_string_lossy());
        match Simd::requested(value.as_deref(), cpu) {
            Ok(l) => (l, None),
            Err(e) => (cpu, Some(e)),
        }
    })
}

/// The SIMD path the kernels take: the CPU's widest, or the narrower one [`SIMD_ENV`] asks
/// for (read once).
#[inline]
pub fn simd() -> Simd {
    chosen().0
}

/// Why [`SIMD_ENV`] was not honoured (an unknown name, or a path this CPU lacks), if it was
/// not; the kernels then take the CPU's widest path. The Python package raises this at import.
pub fn simd_env_error() -> Option<&'static str> {
    chosen().1.as_deref()
}

/// Which SIMD code path the kernels take: `"avx512"`, `"avx2"`, `"sse2"` (x86_64's
/// baseline) or `"portable"` (other targets).
pub fn simd_level() -> &'static str {
    simd().name()
}

/// The kernels take the AVX-512 path (the CPU has AVX-512 F + DQ + VL and [`SIMD_ENV`] does
/// not ask for less).
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn avx512() -> bool {
    simd() == Simd::Avx512
}

/// The kernels take the AVX2 path.
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn avx2() -> bool {
    simd() == Simd::Avx2
}

/// Define `$name(args) -> ret` dispatching at run time to copies of `$body` compiled for
/// AVX-512, AVX2 or the baseline (SSE2), as [`simd`] says: the body is the same source, so results are identical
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
                if $crate::par::avx2() {
                    // SAFETY: as above (the AVX2 path is only taken on a CPU that has it).
                    return unsafe { v256($($a),*) };
                }
            }
            body($($a),*)
        }
    };
    // the same for a function that is not generic (a kernel of one storage type)
    ($(#[$m:meta])* $vis:vis fn $name:ident($($a:ident: $ty:ty),* $(,)?) $body:block) => {
        $(#[$m])* #[allow(clippy::too_many_arguments)]
        $vis fn $name($($a: $ty),*) {
            #[inline(always)]
            #[allow(clippy::too_many_arguments)]
            fn body($($a: $ty),*) $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f,avx512dq,avx512vl")]
                #[allow(clippy::too_many_arguments)]
                unsafe fn v512($($a: $ty),*) { body($($a),*) }
                #[target_feature(enable = "avx2")]
                #[allow(clippy::too_many_arguments)]
                unsafe fn v256($($a: $ty),*) { body($($a),*) }
                if $crate::par::avx512() {
                    // SAFETY: the CPU has these features (checked at run time).
                    return unsafe { v512($($a),*) };
                }
                if $crate::par::avx2() {
                    // SAFETY: as above (the AVX2 path is only taken on a CPU that has it).
                    return unsafe { v256($($a),*) };
                }
            }
            body($($a),*)
        }
    };
}

#[cfg(test)]
mod tests {
    use super::Simd;

    #[test]
    fn simd_env_values() {
        let x86 = cfg!(target_arch = "x86_64");
        let top = if x86 { Simd::Avx512 } else { Simd::Baseline };
        assert_eq!(Simd::requested(None, top), Ok(top));
        assert_eq!(Simd::requested(Some(""), top), Ok(top));
        let base = Simd::Baseline.name();
        assert_eq!(Simd::requested(Some(base), top), Ok(Simd::Baseline));
        let e = Simd::requested(Some("avx-2"), top).unwrap_err();
        assert!(e.contains("\"avx-2\" is not a SIMD path"), "{e}");
        if x86 {
            assert_eq!(Simd::requested(Some("avx2"), Simd::Avx512), Ok(Simd::Avx2));
            assert_eq!(
                Simd::requested(Some("avx512"), Simd::Avx512),
                Ok(Simd::Avx512)
            );
            let e = Simd::requested(Some("avx512"), Simd::Avx2).unwrap_err();
            assert!(
                e.contains("this CPU does not have; it runs avx2, sse2"),
                "{e}"
            );
            let e = Simd::requested(Some("avx2"), Simd::Baseline).unwrap_err();
            assert!(e.ends_with("it runs sse2"), "{e}");
            // the portable name is not x86_64's baseline
            assert!(Simd::requested(Some("portable"), Simd::Avx2).is_err());
        }
    }
}
