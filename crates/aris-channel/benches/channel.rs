//! Criterion benchmarks of one slot's channel: the draw and V alone, and the whole slot
//! (draw + V + zero forcing + water-filling) as the environment runs it.

use aris_beamforming::{ZfOptions, ZfWorkspace};
use aris_channel::{ArisPose, ChannelModel, ChannelParams, ChannelWorkspace, RisMount, channel_rng};
use aris_dynamics::{EulerAngles, Vec3};
use criterion::{Criterion, criterion_group, criterion_main};
use rand::Rng;
use std::hint::black_box;

fn scenario(n: usize, k: usize) -> (ChannelModel, Vec<Vec3>, [ArisPose; 1], Vec<f64>) {
    let model = ChannelModel::new(ChannelParams {
        n_elements: n,
        ..Default::default()
    })
    .unwrap();
    let mut rng = channel_rng(2019);
    let users = (0..k)
        .map(|_| Vec3::new(rng.random_range(0.0..150.0), rng.random_range(0.0..150.0), 0.0))
        .collect();
    let pose = [ArisPose {
        position_m: Vec3::new(60.0, 70.0, 100.0),
        attitude: EulerAngles::new(0.1, -0.15, 0.8),
    }];
    let phases = (0..model.params().n_subsurfaces()).map(|i| i as f64 * 0.7).collect();
    (model, users, pose, phases)
}

fn bench(c: &mut Criterion) {
    for n in [40, 200] {
        let (model, users, pose, phases) = scenario(n, 8);
        let mut ws = ChannelWorkspace::new(&model, users.len(), 1);
        let mut rng = channel_rng(1);
        c.bench_function(&format!("channel/draw_v/N{n}_M8_K8"), |b| {
            b.iter(|| {
                let ch = ws
                    .draw(&model, &pose, &users, &phases, RisMount::Tilted, &mut rng)
                    .unwrap();
                black_box(ch.v[(0, 0)]);
            })
        });
    }
    let (model, users, pose, phases) = scenario(40, 8);
    let mut ws = ChannelWorkspace::new(&model, users.len(), 1);
    ws.realize(&model, &pose, &users, RisMount::Tilted, &mut channel_rng(1))
        .unwrap();
    c.bench_function("channel/cascade_only/N40_M8_K8", |b| {
        b.iter(|| black_box(ws.cascade(&model, &phases).unwrap().v[(0, 0)]))
    });

    // Where the draw's time goes: the ~1300 normals of one slot's fading (N = 40, M = K = 8).
    let mut buf = vec![aris_channel::Complex64::default(); 640];
    let mut rng = channel_rng(3);
    c.bench_function("channel/normals_1280/ziggurat", |b| {
        b.iter(|| {
            aris_channel::fill_complex_normal(&mut rng, &mut buf);
            black_box(buf[0])
        })
    });
    c.bench_function("channel/next_u64_1280", |b| {
        b.iter(|| {
            let mut acc = 0u64;
            for _ in 0..1280 {
                acc ^= rand::RngCore::next_u64(&mut rng);
            }
            black_box(acc)
        })
    });

    let mut words = vec![0u64; 1280];
    c.bench_function("channel/fill_u64_1280", |b| {
        b.iter(|| {
            rand::Rng::fill(&mut rng, &mut words[..]);
            black_box(words[0])
        })
    });

    c.bench_function("channel/normals_1280/rand_distr", |b| {
        b.iter(|| {
            for z in buf.iter_mut() {
                let re: f64 = rng.sample(rand_distr::StandardNormal);
                let im: f64 = rng.sample(rand_distr::StandardNormal);
                *z = aris_channel::Complex64::new(re, im);
            }
            black_box(buf[0])
        })
    });

    let mut zf = ZfWorkspace::new(ZfOptions::default());
    let ch = ws
        .draw(&model, &pose, &users, &phases, RisMount::Tilted, &mut channel_rng(9))
        .unwrap()
        .clone();
    c.bench_function("slot/zf_wf_only/N40_M8_K8", |b| {
        b.iter(|| black_box(zf.solve(&ch.v, &ch.covered, 1e-12, 20.0).unwrap().sum_rate))
    });
    let mut rng = channel_rng(1);
    c.bench_function("slot/draw_v_zf_wf/N40_M8_K8", |b| {
        b.iter(|| {
            let ch = ws
                .draw(&model, &pose, &users, &phases, RisMount::Tilted, &mut rng)
                .unwrap();
            let sol = zf.solve(&ch.v, &ch.covered, 1e-12, 20.0).unwrap();
            black_box(sol.sum_rate)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
