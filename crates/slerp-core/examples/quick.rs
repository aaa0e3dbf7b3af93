//! Quick single-thread timing of the batch kernels (development aid; the real benchmark is
//! bench/peers.py and the criterion benches).
use std::time::Instant;

fn main() {
    if std::env::var("MICRO").is_ok() {
        micro();
    }
    slerp_core::par::set_threads(Some(1));
    let n: usize = std::env::var("N")
        .map(|s| s.parse().unwrap())
        .unwrap_or(1_000_000);
    let mut s: u64 = 12345;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut q = |_: usize| {
        let v = [rnd(), rnd(), rnd(), rnd()];
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]).sqrt();
        v.map(|x| x / n)
    };
    let q0: Vec<[f64; 4]> = (0..n).map(&mut q).collect();
    let q1: Vec<[f64; 4]> = (0..n).map(&mut q).collect();
    let t: Vec<f64> = (0..n).map(|i| (i as f64) / n as f64).collect();
    let mut out = vec![[0.0f64; 4]; n];
    for name in ["slerp", "nlerp"] {
        let mut best = f64::INFINITY;
        for _ in 0..7 {
            let t0 = Instant::now();
            match name {
                "slerp" => {
                    slerp_core::interp::slerp_into(&mut out, &q0, &q1, &t, slerp_core::Path::Short)
                        .unwrap()
                }
                _ => {
                    slerp_core::interp::nlerp_into(&mut out, &q0, &q1, &t, slerp_core::Path::Short)
                        .unwrap()
                }
            }
            best = best.min(t0.elapsed().as_secs_f64());
        }
        println!(
            "{name}: {:.1} M/s (1 thread, {})",
            n as f64 / best / 1e6,
            slerp_core::par::simd_level()
        );
    }
}

#[allow(dead_code)]
#[inline(never)]
fn sin_loop(x: &[f64], y: &mut [f64]) {
    for (a, b) in x.iter().zip(y.iter_mut()) {
        *b = slerp_core::fastmath::sin(*a);
    }
}

#[allow(dead_code)]
#[inline(never)]
fn atan_loop(x: &[f64], y: &mut [f64]) {
    for (a, b) in x.iter().zip(y.iter_mut()) {
        *b = slerp_core::fastmath::atan2_pos(*a, 1.0 - *a);
    }
}

#[allow(dead_code)]
pub fn micro() {
    let n = 1 << 20;
    let x: Vec<f64> = (0..n).map(|i| i as f64 / n as f64).collect();
    let mut y = vec![0.0; n];
    for (name, f) in [
        ("sin", sin_loop as fn(&[f64], &mut [f64])),
        ("atan2", atan_loop),
    ] {
        let mut best = f64::INFINITY;
        for _ in 0..9 {
            let t0 = Instant::now();
            f(&x, &mut y);
            best = best.min(t0.elapsed().as_secs_f64());
        }
        println!("{name}: {:.2} ns/elem", best / n as f64 * 1e9);
    }
}
