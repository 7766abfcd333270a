//! Where a population's training step spends its time: S environment steps, acting, and the
//! batched update, each timed alone on the recipe's environment (SAC-PER, buffers filled with
//! 5000 random transitions each). A fixed workload for `perf record` too.
//!
//!     cargo run --release -p aris-rl --example profile_population -- 64 64 1,5,16
//!
//! Arguments: hidden width, batch size, population sizes. Prints the median of 15 batches of
//! 200 calls per phase, in µs per call.

use aris_rl::{
    ArisTask, Backend, ContinuousEnv, PerConfig, Population, ReplayKind, Sac, SacConfig, Transition, UpdateMetrics,
};
use rand::{Rng, SeedableRng};
use std::time::Instant;

// The golden test's environment (the recipe's flight settings).
#[path = "../tests/common/mod.rs"]
mod common;
use common::recipe_flight_env as recipe_env;

fn median_us(mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..15)
        .map(|_| {
            let s = Instant::now();
            for _ in 0..200 {
                f();
            }
            s.elapsed().as_secs_f64() / 200.0 * 1e6
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[7]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let hidden: usize = args.get(1).map_or(64, |s| s.parse().unwrap());
    let batch: usize = args.get(2).map_or(64, |s| s.parse().unwrap());
    let sizes: Vec<usize> = args
        .get(3)
        .map_or("1,5,16", |s| s.as_str())
        .split(',')
        .map(|s| s.parse().unwrap())
        .collect();
    aris_rl::set_flush_denormal(true);
    aris_rl::keep_freed_memory();
    println!("hidden {hidden}, batch {batch}: µs per call (median)");
    println!(
        "{:>4} {:>10} {:>10} {:>10} {:>10}",
        "S", "env", "act", "update", "per seed"
    );
    for s in sizes {
        let seeds: Vec<u64> = (1..=s as u64).collect();
        let mut tasks: Vec<ArisTask> = (0..s)
            .map(|_| ArisTask::new(aris_env::ArisEnv::new(recipe_env()).unwrap()))
            .collect();
        let (o, a) = (tasks[0].observation_dim(), tasks[0].action_dim());
        let cfg = SacConfig {
            hidden: vec![hidden, hidden],
            batch_size: batch,
            learning_starts: 0,
            buffer_size: 50_000,
            replay: ReplayKind::Prioritized(PerConfig::default()),
            ..SacConfig::default()
        };
        let mut pop = Sac::population(o, a, cfg, &seeds, Backend::default_cpu()).unwrap();
        let (mut obs, mut next, mut act) = (vec![0.0f32; s * o], vec![0.0f32; s * o], vec![0.0f32; s * a]);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for (i, t) in tasks.iter_mut().enumerate() {
            t.reset(Some(i as u64), &mut obs[i * o..(i + 1) * o]);
        }
        let mut env_step = |act: &[f32], pop: &mut Sac, obs: &mut Vec<f32>, next: &mut Vec<f32>| {
            for (i, t) in tasks.iter_mut().enumerate() {
                let (ob, nx, ac) = (
                    &obs[i * o..(i + 1) * o],
                    &mut next[i * o..(i + 1) * o],
                    &act[i * a..(i + 1) * a],
                );
                let st = t.step(ac, nx).unwrap();
                pop.observe_member(i, Transition::new(ob, ac, &st, nx)).unwrap();
                if st.truncated {
                    t.reset(None, nx);
                }
            }
            std::mem::swap(obs, next);
        };
        for _ in 0..5000 {
            act.iter_mut().for_each(|x| *x = rng.random_range(-1.0..1.0));
            env_step(&act, &mut pop, &mut obs, &mut next);
        }
        let env = median_us(|| env_step(&act, &mut pop, &mut obs, &mut next));
        let obs_now = obs.clone();
        let acting = median_us(|| pop.act_all(&obs_now, false, &mut act).unwrap());
        let mut m = vec![UpdateMetrics::default(); s];
        let update = median_us(|| {
            pop.update_all(&mut m).unwrap();
        });
        let total = env + acting + update;
        println!(
            "{s:>4} {env:>10.1} {acting:>10.1} {update:>10.1} {:>10.1}",
            total / s as f64
        );
    }
}
