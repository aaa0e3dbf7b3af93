//! Criterion benches of the Rust kernels alone, on fixed seeded inputs (`cargo bench -p
//! slerp-core --features bench`). The peers comparison is `bench/peers.py` (`make bench`).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use slerp_core::controls::Placement;
use slerp_core::track::{Extrapolate, Method, Track};
use slerp_core::{euler, interp, matrix, Path};

struct Rng(u64);

impl Rng {
    fn f(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn quat(&mut self) -> [f64; 4] {
        let v = [self.f(), self.f(), self.f(), self.f()];
        let n = (v.iter().map(|x| x * x).sum::<f64>()).sqrt();
        v.map(|x| x / n)
    }
}

fn pairs(c: &mut Criterion) {
    let n = 1 << 20;
    let mut r = Rng(0x5eed);
    let q0: Vec<[f64; 4]> = (0..n).map(|_| r.quat()).collect();
    let q1: Vec<[f64; 4]> = (0..n).map(|_| r.quat()).collect();
    let t: Vec<f64> = (0..n).map(|_| 0.5 + 0.5 * r.f()).collect();
    let mut out = vec![[0.0f64; 4]; n];
    let mut g = c.benchmark_group("pairs");
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("slerp_f64", |b| {
        b.iter(|| interp::slerp_into(&mut out, &q0, &q1, &t, Path::Short).unwrap())
    });
    g.bench_function("nlerp_f64", |b| {
        b.iter(|| interp::nlerp_into(&mut out, &q0, &q1, &t, Path::Short).unwrap())
    });
    let f0: Vec<[f32; 4]> = q0.iter().map(|q| q.map(|x| x as f32)).collect();
    let f1: Vec<[f32; 4]> = q1.iter().map(|q| q.map(|x| x as f32)).collect();
    let ft: Vec<f32> = t.iter().map(|&x| x as f32).collect();
    let mut fo = vec![[0.0f32; 4]; n];
    g.bench_function("slerp_f32", |b| {
        b.iter(|| interp::slerp_into(&mut fo, &f0, &f1, &ft, Path::Short).unwrap())
    });
    g.finish();
}

fn tracks(c: &mut Criterion) {
    let k = 1000;
    let mut r = Rng(0x7ac);
    let mut keys = vec![r.quat()];
    for _ in 1..k {
        let p = *keys.last().unwrap();
        let d = [0.1 * r.f(), 0.1 * r.f(), 0.1 * r.f(), 1.0];
        let q = slerp_core::quat::normalize(slerp_core::quat::mul(p, d));
        keys.push(q);
    }
    let times: Vec<f64> = (0..k).map(|i| i as f64 * 0.04).collect();
    let m = 1 << 20;
    let ts: Vec<f64> = (0..m).map(|i| times[k - 1] * i as f64 / m as f64).collect();
    let mut out = vec![[0.0f64; 4]; m];
    let mut g = c.benchmark_group("track_sorted");
    g.throughput(Throughput::Elements(m as u64));
    for (name, method) in [
        ("slerp", Method::Slerp),
        ("squad", Method::Squad),
        ("bezier", Method::Bezier(Placement::Third)),
    ] {
        let tr = Track::new(&times, &keys, method, Extrapolate::Clamp, None).unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(name), &tr, |b, tr| {
            b.iter(|| tr.eval_into(&mut out, &ts).unwrap())
        });
    }
    // glTF's cubic spline, tangents by central differences of the keys
    let tan: Vec<[f64; 4]> = (0..k)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(k - 1));
            let h = times[b] - times[a];
            std::array::from_fn(|c| (keys[b][c] - keys[a][c]) / h)
        })
        .collect();
    let tr = Track::with_tangents(
        &times,
        &keys,
        Method::CubicSpline,
        Extrapolate::Clamp,
        None,
        Some((&tan, &tan)),
    )
    .unwrap();
    g.bench_with_input(BenchmarkId::from_parameter("cubicspline"), &tr, |b, tr| {
        b.iter(|| tr.eval_into(&mut out, &ts).unwrap())
    });
    g.finish();
}

fn conversions(c: &mut Criterion) {
    let n = 1 << 20;
    let mut r = Rng(0xc0);
    let q: Vec<[f64; 4]> = (0..n).map(|_| r.quat()).collect();
    let seq = euler::EulerSeq::parse("ZYX").unwrap();
    let mut e = vec![[0.0f64; 3]; n];
    let mut m = vec![0.0f64; 9 * n];
    let mut qo = vec![[0.0f64; 4]; n];
    let mut g = c.benchmark_group("conversions");
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("as_euler", |b| {
        b.iter(|| euler::as_euler_into(&mut e, &q, seq, false).unwrap())
    });
    g.bench_function("from_euler", |b| {
        b.iter(|| euler::from_euler_into(&mut qo, &e, seq, false).unwrap())
    });
    g.bench_function("as_matrix", |b| {
        b.iter(|| matrix::as_matrix_into(&mut m, &q, 3).unwrap())
    });
    g.bench_function("from_matrix", |b| {
        b.iter(|| matrix::from_matrix_into(&mut qo, &m, 3).unwrap())
    });
    g.finish();
}

criterion_group!(benches, pairs, tracks, conversions);
criterion_main!(benches);
