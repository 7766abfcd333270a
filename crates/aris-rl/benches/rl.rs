//! Criterion benchmarks of learning: one SAC-PER update with the reference shapes (obs 11,
//! action 7, 256x256 actor and twin critics, batch 256, Adam) per backend; one training-loop
//! step on the ARIS environment (act + env step + store + update); PER sample + priority
//! update of 256 from a full 5e5 buffer.

use aris_env::{ArisEnv, EnvConfig};
use aris_rl::*;
use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use std::hint::black_box;

/// An agent whose buffer holds 5000 transitions of the ARIS environment under uniform random
/// actions (the data an update sees after the warm-up of a real run).
fn filled_agent(backend: Backend) -> Sac {
    let cfg = SacConfig {
        learning_starts: 0,
        buffer_size: 50_000,
        ..SacConfig::default()
    };
    let mut agent = Sac::new(11, 7, cfg, backend).unwrap();
    let mut env = ArisTask::new(ArisEnv::new(EnvConfig::default()).unwrap());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let (mut obs, mut next) = (vec![0.0f32; 11], vec![0.0f32; 11]);
    env.reset(Some(1), &mut obs);
    for _ in 0..5_000 {
        let a: Vec<f32> = (0..7).map(|_| rng.random_range(-1.0..1.0)).collect();
        let s = env.step(&a, &mut next).unwrap();
        agent.observe(Transition::new(&obs, &a, &s, &next)).unwrap();
        std::mem::swap(&mut obs, &mut next);
        if s.terminated || s.truncated {
            env.reset(None, &mut obs);
        }
    }
    agent
}

fn bench(c: &mut Criterion) {
    // As `cargo xtask train` does; docs/rl.md gives the numbers with and without.
    let flush = std::env::var_os("ARIS_KEEP_DENORMALS").is_none();
    set_flush_denormal(flush);
    eprintln!("subnormals flushed to zero: {flush} (set ARIS_KEEP_DENORMALS=1 to keep them)");
    for backend in Backend::available() {
        let mut agent = filled_agent(backend);
        c.bench_function(&format!("rl/sac_per_update/{}", backend.name()), |b| {
            b.iter(|| black_box(agent.train_step().unwrap()[0].critic_loss))
        });
    }
    for backend in Backend::available() {
        let mut agent = filled_agent(backend);
        let mut env = ArisTask::new(ArisEnv::new(EnvConfig::default()).unwrap());
        let mut obs = vec![0.0f32; 11];
        let mut next = vec![0.0f32; 11];
        let mut act = vec![0.0f32; 7];
        env.reset(Some(1), &mut obs);
        c.bench_function(&format!("rl/train_loop_step/{}", backend.name()), |b| {
            b.iter(|| {
                agent.act(&obs, false, &mut act).unwrap();
                let s = env.step(&act, &mut next).unwrap();
                agent.observe(Transition::new(&obs, &act, &s, &next)).unwrap();
                let m = agent.update().unwrap();
                std::mem::swap(&mut obs, &mut next);
                if s.truncated {
                    env.reset(None, &mut obs);
                }
                black_box(m)
            })
        });
    }
    let mut replay = Replay::prioritized(500_000, 11, 7, PerConfig::default());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    let (o, a) = ([0.1f32; 11], [0.2f32; 7]);
    for i in 0..500_000 {
        replay.push(&o, &a, i as f32, &o, false);
    }
    let mut batch = Batch::default();
    let td: Vec<f32> = (0..256).map(|i| (i as f32 * 0.1).sin().abs()).collect();
    c.bench_function("rl/per_sample_and_update/256_of_500k", |b| {
        b.iter(|| {
            replay.sample(256, &mut rng, &mut batch);
            let idx = std::mem::take(&mut batch.indices);
            replay.update_priorities(&idx, &td);
            batch.indices = idx;
            black_box(batch.rewards[0])
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
