//! The environments the agents train on: a small trait any continuous task implements, the
//! aerial-RIS environment behind it, and a point-steering task with a known best return for
//! tests.

use crate::error::RlError;
use aris_env::ArisEnv;
use aris_env::references::EpisodeStats;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What a step reports to the learner.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepOutcome {
    /// The reward the learner trains on (the ARIS task: (35) plus any shaping term).
    pub reward: f64,
    /// The task's own measure of the step, which evaluations sum (the ARIS task: the reward
    /// (35) without the shaping term; a task without shaping: its reward).
    pub score: f64,
    /// The episode ended in a terminal state (no bootstrapping).
    pub terminated: bool,
    /// The episode was cut by a time limit (bootstrapping continues).
    pub truncated: bool,
}

/// A task with continuous observations and actions in [-1, 1].
pub trait ContinuousEnv {
    /// What the task reports about an episode besides its return (the ARIS task:
    /// aris-env's [`EpisodeStats`]; `()` for a task with nothing to add). The training loop hands it
    /// to its caller at every episode end.
    type Info: Copy + Default + std::fmt::Debug;
    /// The info of the episode so far (after its last step: the whole episode's).
    fn episode_info(&self) -> Self::Info;
    /// Observation length.
    fn observation_dim(&self) -> usize;
    /// Action length.
    fn action_dim(&self) -> usize;
    /// Starts an episode and writes the first observation.
    fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]);
    /// Applies an action (entries in [-1, 1]) and writes the next observation.
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Result<StepOutcome, RlError>;
}

/// [`ArisEnv`] as a [`ContinuousEnv`] (f32 in and out; each episode's return (35), sum-rate,
/// energy and violations reported as aris-env's [`EpisodeStats`], the references' episode
/// summary too).
#[derive(Debug, Clone)]
pub struct ArisTask {
    env: ArisEnv,
    action: Vec<f64>,
    episode: EpisodeStats,
}

impl ArisTask {
    /// Wraps an environment.
    pub fn new(env: ArisEnv) -> Self {
        let action = vec![0.0; env.action_dim()];
        Self {
            env,
            action,
            episode: EpisodeStats::default(),
        }
    }
    /// The environment.
    pub fn env(&self) -> &ArisEnv {
        &self.env
    }
    /// The environment, mutably (e.g. to restore a resumed run's λ).
    pub fn env_mut(&mut self) -> &mut ArisEnv {
        &mut self.env
    }
}

impl ContinuousEnv for ArisTask {
    type Info = EpisodeStats;
    fn episode_info(&self) -> EpisodeStats {
        EpisodeStats {
            energy_j: self.env.info().energy_used_j(),
            region_multiplier: self.env.region_multiplier(),
            ..self.episode
        }
    }
    fn observation_dim(&self) -> usize {
        self.env.observation_dim()
    }
    fn action_dim(&self) -> usize {
        self.env.action_dim()
    }
    fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]) {
        self.episode = EpisodeStats::default();
        let (o, _) = self.env.reset(seed);
        for (d, s) in obs.iter_mut().zip(o) {
            *d = *s as f32;
        }
    }
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Result<StepOutcome, RlError> {
        for (d, &a) in self.action.iter_mut().zip(action) {
            *d = a as f64;
        }
        let s = self.env.step(&self.action).map_err(RlError::Env)?;
        for (d, x) in obs.iter_mut().zip(s.observation) {
            *d = *x as f32;
        }
        self.episode.episode_return += s.reward;
        self.episode.sum_rate += s.info.terms.sum_rate;
        self.episode.violations += s.info.violations();
        Ok(StepOutcome {
            reward: s.learning_reward(),
            score: s.reward,
            terminated: s.terminated,
            truncated: s.truncated,
        })
    }
}

/// Steer a point in the plane to the origin: observation `(x, y)`, action `(v_x, v_y)` in
/// [-1, 1], `p' = clamp(p + STEP · a, [-1, 1]²)`, reward `-‖p'‖`, 10 steps, start uniform in
/// [-1, 1]². The best policy moves each coordinate straight to 0 at full speed;
/// [`PointTarget::best_return`] computes its return exactly.
#[derive(Debug, Clone)]
pub struct PointTarget {
    p: [f64; 2],
    t: usize,
    rng: ChaCha8Rng,
}

impl PointTarget {
    /// Step size per action unit.
    pub const STEP: f64 = 0.25;
    /// Steps per episode.
    pub const HORIZON: usize = 10;

    /// A task with its own start-position stream.
    pub fn new(seed: u64) -> Self {
        Self {
            p: [0.0; 2],
            t: 0,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The return of the best policy from start `p`.
    pub fn best_return(p: [f64; 2]) -> f64 {
        let mut p = p;
        let mut r = 0.0;
        for _ in 0..Self::HORIZON {
            for x in p.iter_mut() {
                *x -= x.signum() * x.abs().min(Self::STEP);
            }
            r -= (p[0] * p[0] + p[1] * p[1]).sqrt();
        }
        r
    }

    /// The current position.
    pub fn position(&self) -> [f64; 2] {
        self.p
    }
}

impl ContinuousEnv for PointTarget {
    type Info = ();
    fn episode_info(&self) {}
    fn observation_dim(&self) -> usize {
        2
    }
    fn action_dim(&self) -> usize {
        2
    }
    fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]) {
        if let Some(s) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(s);
        }
        self.p = [self.rng.random_range(-1.0..1.0), self.rng.random_range(-1.0..1.0)];
        self.t = 0;
        obs[0] = self.p[0] as f32;
        obs[1] = self.p[1] as f32;
    }
    fn step(&mut self, action: &[f32], obs: &mut [f32]) -> Result<StepOutcome, RlError> {
        for (index, (x, &a)) in self.p.iter_mut().zip(action).enumerate() {
            if !(a.is_finite() && a.abs() <= 1.0) {
                return Err(RlError::Env(aris_env::EnvError::ActionRange { index, value: a as f64 }));
            }
            *x = (*x + Self::STEP * a as f64).clamp(-1.0, 1.0);
        }
        self.t += 1;
        obs[0] = self.p[0] as f32;
        obs[1] = self.p[1] as f32;
        let reward = -(self.p[0] * self.p[0] + self.p[1] * self.p[1]).sqrt();
        Ok(StepOutcome {
            reward,
            score: reward,
            terminated: false,
            truncated: self.t >= Self::HORIZON,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn best_return_is_achieved_by_full_speed_steering() {
        let mut task = PointTarget::new(1);
        let mut obs = [0.0f32; 2];
        task.reset(Some(3), &mut obs);
        let start = task.position();
        let mut ret = 0.0;
        loop {
            let p = task.position();
            let a: Vec<f32> = p
                .iter()
                .map(|x| (-x / PointTarget::STEP).clamp(-1.0, 1.0) as f32)
                .collect();
            let s = task.step(&a, &mut obs).unwrap();
            ret += s.reward;
            if s.truncated {
                break;
            }
        }
        assert!((ret - PointTarget::best_return(start)).abs() < 1e-5);
    }
}
