//! A learned policy run deterministically on given fading seeds: the evaluation behind the
//! periodic `best.ckpt` selection, a run's final summary and `cargo xtask eval`.

use crate::config::EVAL_SEED_BASE;
use crate::error::ExpError;
use aris_env::Trajectory;
use aris_env::references::{Evaluation, Policy, evaluate, run_episode};
use aris_env::{ArisEnv, EnvConfig, EnvRole};
use aris_rl::Population;

/// A learned agent as an `aris-env` policy: the mode of its action distribution.
struct LearnedPolicy<'a> {
    agent: &'a mut dyn Population,
    obs: Vec<f32>,
    action: Vec<f32>,
}

impl Policy for LearnedPolicy<'_> {
    fn name(&self) -> &str {
        "policy"
    }
    fn act(&mut self, env: &ArisEnv, action: &mut [f64]) {
        self.obs.clear();
        self.obs.extend(env.observation().iter().map(|&x| x as f32));
        self.action.resize(action.len(), 0.0);
        // `run_policy` checked the agent's lengths against the environment's.
        self.agent
            .act(&self.obs, true, &mut self.action)
            .expect("the agent's lengths were checked against the environment's");
        for (d, &a) in action.iter_mut().zip(&self.action) {
            *d = a as f64;
        }
    }
}

/// The fading seeds of `n` evaluation episodes.
pub(crate) fn eval_seeds(n: usize) -> Vec<u64> {
    seeds_from(EVAL_SEED_BASE, n)
}

/// `n` consecutive fading seeds from `base`.
pub(crate) fn seeds_from(base: u64, n: usize) -> Vec<u64> {
    (0..n as u64).map(|i| base + i).collect()
}

/// Runs `episodes` deterministic episodes of `agent` on the fading seeds
/// `EVAL_SEED_BASE + i` (the environment in its evaluation phase), and records the first.
pub fn evaluate_policy(
    agent: &mut dyn Population,
    env_config: &EnvConfig,
    episodes: usize,
) -> Result<(Evaluation, Trajectory), ExpError> {
    let (evaluation, trajectory) = run_policy(agent, env_config, &eval_seeds(episodes.max(1)), true)?;
    Ok((evaluation, trajectory.unwrap_or_default()))
}

/// Deterministic episodes of `agent` on the given fading seeds (the environment in its
/// evaluation phase), as the periodic evaluations that choose `best.ckpt` run them.
pub fn evaluate_on_seeds(
    agent: &mut dyn Population,
    env_config: &EnvConfig,
    seeds: &[u64],
) -> Result<Evaluation, ExpError> {
    Ok(run_policy(agent, env_config, seeds, false)?.0)
}

/// The evaluation on `seeds` and, with `record`, the first seed's episode recorded again.
fn run_policy(
    agent: &mut dyn Population,
    env_config: &EnvConfig,
    seeds: &[u64],
    record: bool,
) -> Result<(Evaluation, Option<Trajectory>), ExpError> {
    let env_err = ExpError::Env;
    let mut env = ArisEnv::with_role(env_config.clone(), EnvRole::Evaluate)?;
    if (agent.obs_dim(), agent.act_dim()) != (env.observation_dim(), env.action_dim()) {
        return Err(ExpError::Mismatch(format!(
            "the agent takes {} observations and gives {} actions; this environment has {} and {}",
            agent.obs_dim(),
            agent.act_dim(),
            env.observation_dim(),
            env.action_dim()
        )));
    }
    let mut policy = LearnedPolicy {
        agent,
        obs: Vec::new(),
        action: Vec::new(),
    };
    let evaluation = evaluate(&mut env, &mut policy, seeds).map_err(env_err)?;
    let trajectory = match seeds.first() {
        Some(&first) if record => {
            let mut t = Trajectory::default();
            run_episode(&mut env, &mut policy, first, Some(&mut t)).map_err(env_err)?;
            Some(t)
        }
        _ => None,
    };
    Ok((evaluation, trajectory))
}
