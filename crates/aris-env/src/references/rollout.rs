//! The episode runner: the `Policy` trait, one episode (`run_episode`) and an evaluation
//! over fading seeds (`evaluate`).

use crate::env::ArisEnv;
use crate::error::EnvError;
use crate::trajectory::Trajectory;

/// A policy: fills the action for the environment's current state.
pub trait Policy {
    /// A short name for tables.
    fn name(&self) -> &str;
    /// Called after `reset`, before the first `act` of an episode.
    fn begin_episode(&mut self, _env: &ArisEnv) {}
    /// Writes the action (length `env.action_dim()`, entries in [-1, 1]).
    fn act(&mut self, env: &ArisEnv, action: &mut [f64]);
}

/// What one episode produced: the one episode summary of the workspace (the references'
/// episodes, and aris-rl's ARIS task reports it to the training loop and its evaluation).
/// [`Evaluation`] summarizes many episodes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EpisodeStats {
    /// Σ of the rewards (35), without any shaping term: the same return every evaluation sums.
    pub episode_return: f64,
    /// Σ of the slots' sum-rates, bits/s/Hz (the paper's sum-rate of an episode).
    pub sum_rate: f64,
    /// Energy used by all ARIS, joules.
    pub energy_j: f64,
    /// Constraint violations: region, speed, acceleration (per ARIS and slot), separation
    /// (per pair and slot), and slots flown over the energy budget (per ARIS).
    pub violations: usize,
    /// λ of the region constraint after the episode, where the environment learns one
    /// ([`ArisEnv::region_multiplier`]).
    pub region_multiplier: Option<f64>,
}

/// Runs one episode of `policy` from `seed`, optionally recording it.
pub fn run_episode(
    env: &mut ArisEnv,
    policy: &mut dyn Policy,
    seed: u64,
    mut trajectory: Option<&mut Trajectory>,
) -> Result<EpisodeStats, EnvError> {
    env.reset(Some(seed));
    if let Some(t) = trajectory.as_deref_mut() {
        *t = Trajectory::new(env);
    }
    policy.begin_episode(env);
    let mut action = vec![0.0; env.action_dim()];
    let mut stats = EpisodeStats {
        episode_return: 0.0,
        sum_rate: 0.0,
        energy_j: 0.0,
        violations: 0,
        region_multiplier: None,
    };
    loop {
        policy.act(env, &mut action);
        let step = env.step(&action)?;
        stats.episode_return += step.reward;
        stats.sum_rate += step.info.terms.sum_rate;
        stats.violations += step.info.violations();
        if let Some(t) = trajectory.as_deref_mut() {
            t.record(step.reward, step.info);
        }
        if step.truncated {
            stats.energy_j = step.info.energy_used_j();
            stats.region_multiplier = env.region_multiplier();
            return Ok(stats);
        }
    }
}

/// Mean and standard deviation over evaluation episodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// Episodes run.
    pub episodes: usize,
    /// Mean episode sum-rate, bits/s/Hz.
    pub mean_sum_rate: f64,
    /// Standard deviation of the episode sum-rate (population).
    pub std_sum_rate: f64,
    /// Mean episode return.
    pub mean_return: f64,
    /// Mean energy, joules.
    pub mean_energy_j: f64,
    /// Mean violations per episode.
    pub mean_violations: f64,
}

/// Runs `policy` once per seed and summarizes.
pub fn evaluate(env: &mut ArisEnv, policy: &mut dyn Policy, seeds: &[u64]) -> Result<Evaluation, EnvError> {
    let mut runs = Vec::with_capacity(seeds.len());
    for &s in seeds {
        runs.push(run_episode(env, policy, s, None)?);
    }
    let n = runs.len().max(1) as f64;
    let mean = |f: &dyn Fn(&EpisodeStats) -> f64| runs.iter().map(f).sum::<f64>() / n;
    let mean_sum_rate = mean(&|r| r.sum_rate);
    let var = runs.iter().map(|r| (r.sum_rate - mean_sum_rate).powi(2)).sum::<f64>() / n;
    Ok(Evaluation {
        episodes: runs.len(),
        mean_sum_rate,
        std_sum_rate: var.sqrt(),
        mean_return: mean(&|r| r.episode_return),
        mean_energy_j: mean(&|r| r.energy_j),
        mean_violations: mean(&|r| r.violations as f64),
    })
}
