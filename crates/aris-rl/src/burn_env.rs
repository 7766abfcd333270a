//! The ARIS environment behind burn's `burn::rl::Environment` trait (feature `burn-rl`), for
//! users of burn's own RL tooling.
//!
//! Where the trait does not fit, and what this adapter does instead:
//! - `MAX_STEPS` is a compile-time constant; it is set to the paper's L = 60, while episodes
//!   are truncated by the environment's own configured L (reported in `truncated`).
//! - `step` cannot return an error. An action the environment refuses (wrong length, NaN,
//!   outside [-1, 1]) ends the episode (`done = true`, reward 0) and the error is kept for
//!   [`BurnArisEnv::last_error`]; nothing is clamped silently.

use aris_env::ArisEnv;
use burn::rl::{Environment, StepResult};

/// [`ArisEnv`] as a `burn::rl::Environment` with `f32` observations and actions.
#[derive(Debug, Clone)]
pub struct BurnArisEnv {
    env: ArisEnv,
    state: Vec<f32>,
    action: Vec<f64>,
    next_seed: u64,
    last_error: Option<String>,
}

impl BurnArisEnv {
    /// Wraps an environment; episodes are seeded `seed, seed + 1, ...`.
    pub fn new(mut env: ArisEnv, seed: u64) -> Self {
        let (obs, _) = env.reset(Some(seed));
        let state = obs.iter().map(|&x| x as f32).collect();
        let action = vec![0.0; env.action_dim()];
        Self {
            env,
            state,
            action,
            next_seed: seed.wrapping_add(1),
            last_error: None,
        }
    }

    /// The error of the last refused action, if any.
    pub fn last_error(&self) -> Option<&str> {
        self.last_error.as_deref()
    }

    /// The wrapped environment.
    pub fn env(&self) -> &ArisEnv {
        &self.env
    }
}

impl Environment for BurnArisEnv {
    type State = Vec<f32>;
    type Action = Vec<f32>;
    const MAX_STEPS: usize = 60;

    fn state(&self) -> Vec<f32> {
        self.state.clone()
    }

    fn step(&mut self, action: Vec<f32>) -> StepResult<Vec<f32>> {
        self.action.clear();
        self.action.extend(action.iter().map(|&a| a as f64));
        match self.env.step(&self.action) {
            Ok(s) => {
                for (d, &x) in self.state.iter_mut().zip(s.observation) {
                    *d = x as f32;
                }
                StepResult {
                    next_state: self.state.clone(),
                    reward: s.learning_reward(),
                    done: s.terminated,
                    truncated: s.truncated,
                }
            }
            Err(e) => {
                self.last_error = Some(e.to_string());
                StepResult {
                    next_state: self.state.clone(),
                    reward: 0.0,
                    done: true,
                    truncated: false,
                }
            }
        }
    }

    fn reset(&mut self) {
        let (obs, _) = self.env.reset(Some(self.next_seed));
        self.next_seed = self.next_seed.wrapping_add(1);
        for (d, &x) in self.state.iter_mut().zip(obs) {
            *d = x as f32;
        }
        self.last_error = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aris_env::EnvConfig;

    #[test]
    fn runs_an_episode_through_burns_trait() {
        let mut env = BurnArisEnv::new(ArisEnv::new(EnvConfig::default()).unwrap(), 3);
        assert_eq!(env.state().len(), 11);
        let mut steps = 0;
        loop {
            let r = env.step(vec![0.0; 7]);
            steps += 1;
            assert!(!r.done && r.reward.is_finite());
            if r.truncated {
                break;
            }
        }
        assert_eq!(steps, BurnArisEnv::MAX_STEPS);
        let r = env.step(vec![0.0; 7]);
        assert!(r.done, "stepping past the end ends the episode");
        assert!(env.last_error().unwrap().contains("reset"));
        env.reset();
        let r = env.step(vec![2.0; 7]);
        assert!(r.done);
        assert_eq!(
            env.last_error(),
            Some("`action[0]` (2) must be finite and lie in [-1, 1]")
        );
    }
}
