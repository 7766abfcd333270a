//! aris-rl's SAC on Gymnasium's Pendulum-v1, a task every RL user knows: a sanity check that
//! the learner is a correct SAC outside the ARIS environment.
//!
//! The pendulum's dynamics are ported from Gymnasium's `PendulumEnv` (g = 10, m = l = 1,
//! dt = 0.05, torque in [-2, 2], speed clipped to ±8, reward −(θ² + 0.1 θ̇² + 0.001 u²),
//! episodes of 200 steps, start θ ~ U(−π, π), θ̇ ~ U(−1, 1)). The hyperparameters are
//! rl-baselines3-zoo's for SAC on Pendulum-v1 (learning rate 1e-3, SB3's defaults otherwise:
//! 256×256 networks, batch 256, τ 0.005, γ 0.99, 100 warm-up steps, automatic temperature
//! from 1, target entropy −1); `examples/python/sb3_pendulum.py` trains SB3's SAC with the
//! same ones. The seeds train as one population.
//!
//!     cargo run --release -p aris-rl --example pendulum -- --steps 50000 --seeds 1,2,3 \
//!         --at 20000,50000 --gym-starts results/pendulum/gymnasium_eval_starts.csv \
//!         --out results/pendulum/aris_rl_sac.csv
//!
//! Prints and writes, per seed and step in `--at`, the deterministic policy's mean return over
//! 10 episodes (starts seeded 1000000 + i), with `--gym-starts FILE` also from the start states
//! Gymnasium's `reset(seed=1000000 + i)` draws (`results/pendulum/gymnasium_eval_starts.csv`),
//! and the wall time so far.

use aris_rl::{
    Backend, ContinuousEnv, EpisodeMetrics, PerConfig, Population, ReplayKind, RlError, Sac, SacConfig, StepOutcome,
    evaluate, learn_population,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::ops::ControlFlow;
use std::time::Instant;

/// Gymnasium's Pendulum-v1; the action in [-1, 1] is the torque / 2. With `starts`, episode
/// e starts from `starts[e % len]` instead of a random state (to evaluate on Gymnasium's own
/// start states).
#[derive(Debug, Clone)]
struct Pendulum {
    theta: f64,
    speed: f64,
    t: usize,
    rng: ChaCha8Rng,
    starts: Vec<(f64, f64)>,
    episode: usize,
}

impl Pendulum {
    const MAX_SPEED: f64 = 8.0;
    const MAX_TORQUE: f64 = 2.0;
    const DT: f64 = 0.05;
    const G: f64 = 10.0;
    const HORIZON: usize = 200;

    fn new() -> Self {
        Self {
            theta: 0.0,
            speed: 0.0,
            t: 0,
            rng: ChaCha8Rng::seed_from_u64(0),
            starts: Vec::new(),
            episode: 0,
        }
    }

    fn observe(&self, obs: &mut [f32]) {
        obs[0] = self.theta.cos() as f32;
        obs[1] = self.theta.sin() as f32;
        obs[2] = self.speed as f32;
    }
}

/// An angle in [-π, π).
fn normalize(x: f64) -> f64 {
    use std::f64::consts::PI;
    (x + PI).rem_euclid(2.0 * PI) - PI
}

impl ContinuousEnv for Pendulum {
    type Info = ();
    fn episode_info(&self) {}
    fn observation_dim(&self) -> usize {
        3
    }
    fn action_dim(&self) -> usize {
        1
    }
    fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]) {
        if let Some(s) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(s);
        }
        self.theta = self.rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        self.speed = self.rng.random_range(-1.0..1.0);
        if !self.starts.is_empty() {
            (self.theta, self.speed) = self.starts[self.episode % self.starts.len()];
        }
        self.episode += 1;
        self.t = 0;
        self.observe(obs);
    }
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Result<StepOutcome, RlError> {
        let u = (action[0] as f64 * Self::MAX_TORQUE).clamp(-Self::MAX_TORQUE, Self::MAX_TORQUE);
        let cost = normalize(self.theta).powi(2) + 0.1 * self.speed.powi(2) + 0.001 * u * u;
        // m = l = 1: θ̈ = 3g/(2l) sin θ + 3/(m l²) u.
        let speed = self.speed + (3.0 * Self::G / 2.0 * self.theta.sin() + 3.0 * u) * Self::DT;
        self.speed = speed.clamp(-Self::MAX_SPEED, Self::MAX_SPEED);
        self.theta += self.speed * Self::DT;
        self.t += 1;
        self.observe(obs);
        Ok(StepOutcome {
            reward: -cost,
            score: -cost,
            terminated: false,
            truncated: self.t >= Self::HORIZON,
        })
    }
}

fn arg<'a>(args: &'a [String], name: &str, default: &'a str) -> &'a str {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .map_or(default, |s| s.as_str())
}

fn list(s: &str) -> Vec<u64> {
    s.split(',')
        .map(|x| x.trim().parse().expect("a list of integers"))
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds = list(arg(&args, "--seeds", "1,2,3"));
    let at = list(arg(&args, "--at", "20000,50000"));
    let replay = match arg(&args, "--replay", "uniform") {
        "per" => ReplayKind::Prioritized(PerConfig::default()),
        _ => ReplayKind::Uniform,
    };
    let out = arg(&args, "--out", "");
    // Gymnasium's start states of its evaluation seeds (examples/python: `env.state` after
    // `reset(seed=1000000 + i)`), so both learners can be evaluated from the same states.
    let gym_starts: Vec<(f64, f64)> = match arg(&args, "--gym-starts", "") {
        "" => Vec::new(),
        f => std::fs::read_to_string(f)
            .expect("the starts file")
            .lines()
            .skip(1)
            .map(|l| {
                let (a, b) = l.split_once(',').expect("theta,theta_dot");
                (a.parse().expect("theta"), b.parse().expect("theta_dot"))
            })
            .collect(),
    };
    aris_rl::set_flush_denormal(true);
    aris_rl::keep_freed_memory();
    let config = SacConfig {
        lr_actor: 1e-3,
        lr_critic: 1e-3,
        lr_alpha: 1e-3,
        gamma: 0.99,
        tau: 0.005,
        batch_size: 256,
        buffer_size: 1_000_000,
        hidden: vec![256, 256],
        learning_starts: 100,
        init_alpha: 1.0,
        target_entropy: None,
        replay,
        ..SacConfig::default()
    };
    let mut pop = Sac::population(3, 1, config, &seeds, Backend::default_cpu()).expect("valid config");
    let mut envs: Vec<Pendulum> = seeds.iter().map(|_| Pendulum::new()).collect();
    let started = Instant::now();
    let mut csv = String::from("seed,steps,mean_return,mean_return_gym_starts,wall_s\n");
    let mut done = 0;
    for &target in &at {
        let mut refs: Vec<&mut Pendulum> = envs.iter_mut().collect();
        let mut last = Instant::now();
        learn_population(
            &mut pop,
            &mut refs,
            target - done,
            &seeds,
            &mut |i, m: &EpisodeMetrics| {
                if i == 0 && last.elapsed().as_secs() >= 30 {
                    last = Instant::now();
                    eprintln!(
                        "step {} ep_rew_mean {:.1} ({:.0} s)",
                        m.step,
                        m.ep_rew_mean,
                        started.elapsed().as_secs_f64()
                    );
                }
                ControlFlow::Continue(())
            },
        )
        .expect("training");
        done = target;
        let wall = started.elapsed().as_secs_f64();
        for (i, &seed) in seeds.iter().enumerate() {
            let mut policy = pop.member_policy(i).expect("member");
            let e = evaluate(&mut policy, &mut Pendulum::new(), 10, 1_000_000).expect("evaluation");
            let gym = if gym_starts.is_empty() {
                f64::NAN
            } else {
                let mut env = Pendulum {
                    starts: gym_starts.clone(),
                    ..Pendulum::new()
                };
                evaluate(&mut policy, &mut env, gym_starts.len(), 0)
                    .expect("evaluation")
                    .mean_return()
            };
            println!(
                "seed {seed} steps {target}: mean return {:.1}, from Gymnasium's starts {gym:.1} (wall {wall:.0} s)",
                e.mean_return()
            );
            csv += &format!("{seed},{target},{:.3},{gym:.3},{wall:.1}\n", e.mean_return());
        }
        assert_eq!(pop.population_steps(), target);
    }
    if !out.is_empty() {
        if let Some(dir) = std::path::Path::new(out).parent() {
            std::fs::create_dir_all(dir).expect("output directory");
        }
        std::fs::write(out, csv).expect("write the CSV");
        eprintln!("wrote {out}");
    }
}
