//! Quick single-thread timing of track evaluation (development aid).
use std::time::Instant;

use slerp_core::track::{Extrapolate, Method, Track};

fn main() {
    slerp_core::par::set_threads(Some(1));
    let k = 1000;
    let keys: Vec<[f64; 4]> = (0..k)
        .map(|i| {
            let a = i as f64 * 0.3;
            let v = [a.sin() * 0.3, (a * 0.7).cos() * 0.2, 0.1, 1.0];
            let n = (v.iter().map(|x| x * x).sum::<f64>()).sqrt();
            v.map(|x| x / n)
        })
        .collect();
    let times: Vec<f64> = (0..k).map(|i| i as f64 + 0.3 * (i as f64).sin()).collect();
    let m = 1_000_000;
    let ts: Vec<f64> = (0..m)
        .map(|i| times[0] + (times[k - 1] - times[0]) * i as f64 / m as f64)
        .collect();
    let mut out = vec![[0.0f64; 4]; m];
    for (name, method) in [
        ("slerp", Method::Slerp),
        ("squad", Method::Squad),
        (
            "bezier",
            Method::Bezier(slerp_core::controls::Placement::Third),
        ),
    ] {
        let tr = Track::new(&times, &keys, method, Extrapolate::Clamp, None).unwrap();
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let t0 = Instant::now();
            tr.eval_into(&mut out, &ts).unwrap();
            best = best.min(t0.elapsed().as_secs_f64());
        }
        println!("{name}: {:.1} M/s sorted, 1 thread", m as f64 / best / 1e6);
    }
}
