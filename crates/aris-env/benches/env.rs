//! Criterion benchmark of one environment step (paper defaults, and N = 200), and of a step
//! with every slot's phases searched (the `optimized` design).

use aris_env::{ArisEnv, EnvConfig, PhaseDesign};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench_step(c: &mut Criterion, name: &str, config: EnvConfig) {
    let mut env = ArisEnv::new(config).expect("valid config");
    env.reset(Some(1));
    let dim = env.action_dim();
    let action: Vec<f64> = (0..dim).map(|i| ((i as f64) * 0.7).sin() * 0.3).collect();
    c.bench_function(name, |b| {
        b.iter(|| {
            if env.slot() == env.episode_slots() {
                env.reset(None);
            }
            black_box(env.step(&action).expect("valid action").reward)
        })
    });
}

fn bench(c: &mut Criterion) {
    bench_step(c, "env/step/N40_M8_K8", EnvConfig::default());
    let mut big = EnvConfig::default();
    big.scenario.n_elements = 200;
    bench_step(c, "env/step/N200_M8_K8", big);
    let mut optimized = EnvConfig::default();
    optimized.mdp.phases = PhaseDesign::Optimized;
    bench_step(c, "env/step/optimized-design/N40_M8_K8", optimized);
}

criterion_group!(benches, bench);
criterion_main!(benches);
