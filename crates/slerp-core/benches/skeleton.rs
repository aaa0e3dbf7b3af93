//! Criterion benches of skeleton sampling and forward kinematics on a CMU-like clip
//! (`cargo bench -p slerp-core --features bench --bench skeleton`): 38 joints, 31 slerp
//! rotation channels of 2,751 keys at 120 fps, a linear root translation; one pose at one time
//! (playback, cursors kept), the whole clip on a 480 fps grid (11,005 frames), and FK of those
//! poses. The Python rows with peers are `bench/skeleton.py`.

use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use slerp_core::clip::{Clip, Cursors, JointChannels, RotChannel};
use slerp_core::fk::forward_kinematics_into;
use slerp_core::skeleton::Skeleton;
use slerp_core::track::{Extrapolate, Method, Track};
use slerp_core::vtrack::{VecInterp, VecTrack};

struct Rng(u64);

impl Rng {
    fn f(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

const JOINTS: usize = 38;
const KEYS: usize = 2751;

fn cmu_like() -> Clip {
    let mut r = Rng(0xc1f);
    // a chain-ish tree: joints 0..31 animated, 31..38 end sites
    let parents: Vec<i64> = (0..JOINTS as i64)
        .map(|j| if j == 0 { -1 } else { (j - 1) / 2 * 2 })
        .collect();
    let names: Vec<String> = (0..JOINTS).map(|j| format!("j{j}")).collect();
    let offsets: Vec<[f64; 3]> = (0..JOINTS).map(|_| [r.f(), r.f(), r.f()]).collect();
    let sk = Arc::new(Skeleton::new(names, &parents, Some(&offsets), None, None).unwrap());
    let times: Vec<f64> = (0..KEYS).map(|i| i as f64 / 120.0).collect();
    let mut channels = vec![JointChannels::default(); JOINTS];
    for (j, ch) in channels.iter_mut().enumerate().take(31) {
        let mut keys = vec![slerp_core::quat::normalize([r.f(), r.f(), r.f(), 2.0])];
        for _ in 1..KEYS {
            let p = *keys.last().unwrap();
            let d = [0.02 * r.f(), 0.02 * r.f(), 0.02 * r.f(), 1.0];
            keys.push(slerp_core::quat::normalize(slerp_core::quat::mul(p, d)));
        }
        let tr = Track::new(&times, &keys, Method::Slerp, Extrapolate::Clamp, None).unwrap();
        ch.rotation = Some(RotChannel::Track(Arc::new(tr)));
        if j == 0 {
            let v: Vec<[f64; 3]> = (0..KEYS).map(|_| [r.f(), r.f(), r.f()]).collect();
            ch.translation = Some(VecTrack::new(&times, &v, VecInterp::Linear, None).unwrap());
        }
    }
    Clip::new(sk, "cmu-like".into(), channels).unwrap()
}

fn skeleton(c: &mut Criterion) {
    slerp_core::par::set_threads(Some(2));
    let clip = cmu_like();
    let sm = clip.sampler(None, Extrapolate::Clamp).unwrap();
    let mut g = c.benchmark_group("skeleton");
    // playback: one pose per call, times 1/60 s apart
    let (mut r1, mut t1, mut s1) = (
        vec![[0.0; 4]; JOINTS],
        vec![[0.0; 3]; JOINTS],
        vec![[0.0; 3]; JOINTS],
    );
    let mut cur = Cursors::new(JOINTS);
    let mut k = 0usize;
    g.bench_function("one_pose_38_joints", |b| {
        b.iter(|| {
            k = (k + 1) % (KEYS / 2);
            let t = k as f64 / 60.0;
            clip.sample_at(&sm, t, &mut cur, &mut r1, &mut t1, &mut s1)
                .unwrap()
        })
    });
    let grid: Vec<f64> = (0..(KEYS - 1) * 4 + 1).map(|i| i as f64 / 480.0).collect();
    let n = grid.len() * JOINTS;
    let (mut r, mut t, mut s) = (vec![[0.0; 4]; n], vec![[0.0; 3]; n], vec![[0.0; 3]; n]);
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("sample_38x11005", |b| {
        b.iter(|| {
            clip.sample_into(&sm, &grid, &mut r, &mut t, &mut s)
                .unwrap()
        })
    });
    let (mut wr, mut wp) = (vec![[0.0; 4]; n], vec![[0.0; 3]; n]);
    let sk = clip.skeleton().clone();
    g.bench_function("fk_38x11005", |b| {
        b.iter(|| forward_kinematics_into(&sk, &r, &t, &s, &mut wr, &mut wp, None).unwrap())
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2))
        .sample_size(20);
    targets = skeleton
}
criterion_main!(benches);
