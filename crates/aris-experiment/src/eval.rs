//! Deterministic evaluation of a trained policy beside the non-learning references, on the
//! same scenario and fading seeds.

use crate::agent::AnyAgent;
use crate::config::EVAL_SEED_BASE;
use crate::error::ExpError;
use crate::run::{BEST_CHECKPOINT, CHECKPOINT, read_run_config};
use aris_env::Trajectory;
use aris_env::references::{CemOptions, Evaluation, Policy, evaluate, reference_table, run_episode};
use aris_env::{ArisEnv, EnvConfig, EnvRole};
use aris_rl::Agent;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A learned agent as an `aris-env` policy: the mode of its action distribution.
struct LearnedPolicy<'a> {
    agent: &'a mut dyn Agent,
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
fn seeds_from(base: u64, n: usize) -> Vec<u64> {
    (0..n as u64).map(|i| base + i).collect()
}

/// Runs `episodes` deterministic episodes of `agent` on the fading seeds
/// `EVAL_SEED_BASE + i` (the environment in its evaluation phase), and records the first.
pub fn evaluate_policy(
    agent: &mut dyn Agent,
    env_config: &EnvConfig,
    episodes: usize,
) -> Result<(Evaluation, Trajectory), ExpError> {
    let (evaluation, trajectory) = run_policy(agent, env_config, &eval_seeds(episodes.max(1)), true)?;
    Ok((evaluation, trajectory.unwrap_or_default()))
}

/// Deterministic episodes of `agent` on the given fading seeds (the environment in its
/// evaluation phase), as the periodic evaluations that choose `best.ckpt` run them.
pub fn evaluate_on_seeds(agent: &mut dyn Agent, env_config: &EnvConfig, seeds: &[u64]) -> Result<Evaluation, ExpError> {
    Ok(run_policy(agent, env_config, seeds, false)?.0)
}

/// The evaluation on `seeds` and, with `record`, the first seed's episode recorded again.
fn run_policy(
    agent: &mut dyn Agent,
    env_config: &EnvConfig,
    seeds: &[u64],
    record: bool,
) -> Result<(Evaluation, Option<Trajectory>), ExpError> {
    let env_err = |e: aris_env::EnvError| ExpError::Env(e.to_string());
    let mut env =
        ArisEnv::with_role(env_config.clone(), EnvRole::Evaluate).map_err(|e| ExpError::Env(e.to_string()))?;
    if (agent.obs_dim(), agent.act_dim()) != (env.observation_dim(), env.action_dim()) {
        return Err(ExpError::Rl(format!(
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

/// One row of an evaluation table.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalRow {
    /// Policy or reference.
    pub name: String,
    /// Its evaluation.
    pub evaluation: Evaluation,
    /// Wall time (search and evaluation), seconds.
    pub seconds: f64,
}

/// A trained policy against the references.
#[derive(Debug, Clone, PartialEq)]
pub struct EvalReport {
    /// The run evaluated.
    pub run_dir: PathBuf,
    /// Scheme, algorithm and seed, for the title.
    pub title: String,
    /// The first fading seed (the episodes use `seed_base + i`; normally [`EVAL_SEED_BASE`]).
    pub seed_base: u64,
    /// The trained policy.
    pub policy: EvalRow,
    /// hover, hover + phase-optimized, go-to-best, go-to-best with fixed phases, planned.
    pub references: Vec<EvalRow>,
}

impl EvalReport {
    /// A Markdown table: mean ± std sum-rate, energy, violations, and the policy's sum-rate as
    /// a ratio of each row's.
    pub fn to_markdown(&self) -> String {
        let e = &self.policy.evaluation;
        let mut s = format!(
            "{} — {} evaluation episodes, fading seeds {}..{}\n\n",
            self.title,
            e.episodes,
            self.seed_base,
            self.seed_base + e.episodes as u64 - 1
        );
        s += "| | sum-rate (bit/s/Hz, Σ over L slots) | energy (J) | violations / episode | policy ÷ this |\n";
        s += "|---|---|---|---|---|\n";
        for row in std::iter::once(&self.policy).chain(&self.references) {
            let r = &row.evaluation;
            s += &format!(
                "| {} | {:.1} ± {:.1} | {:.0} | {:.2} | {:.3} |\n",
                row.name,
                r.mean_sum_rate,
                r.std_sum_rate,
                r.mean_energy_j,
                r.mean_violations,
                e.mean_sum_rate / r.mean_sum_rate
            );
        }
        s
    }
}

/// Evaluates the policy of the run in `run_dir` (its checkpoint) on `episodes` fading seeds
/// (default: the run's `eval_episodes`) beside the references on the same seeds; `cem` sets
/// the planner's effort (`CemOptions::default()`: 12 iterations of 32 plans).
///
/// The policy is the run's `best.ckpt` (chosen by its periodic evaluations) when it has one and
/// `last` is false, else its last checkpoint.
pub fn evaluate_run(
    run_dir: &Path,
    episodes: Option<usize>,
    cem: &CemOptions,
    last: bool,
    seed_base: Option<u64>,
) -> Result<EvalReport, ExpError> {
    let config = read_run_config(run_dir)?;
    let episodes = match episodes {
        Some(0) => {
            return Err(ExpError::Invalid {
                field: "--episodes".into(),
                value: "0".into(),
                rule: "must be at least 1".into(),
            });
        }
        Some(n) => n,
        None => config.run.eval_episodes,
    };
    if config.run.flush_denormals {
        aris_rl::set_flush_denormal(true);
    }
    let best = run_dir.join(BEST_CHECKPOINT);
    let (checkpoint, which) = if !last && best.exists() {
        (best, "best of the periodic evaluations, at")
    } else {
        (run_dir.join(CHECKPOINT), "last,")
    };
    let mut agent = AnyAgent::load(config.run.algo, &checkpoint, config.backend()?)?;
    let t = Instant::now();
    // The standard evaluation seeds, or `seed_base + i` for a check on fresh fading.
    let seed_base = seed_base.unwrap_or(EVAL_SEED_BASE);
    let seeds = seeds_from(seed_base, episodes);
    let evaluation = evaluate_on_seeds(&mut agent, &config.env, &seeds)?;
    let policy = EvalRow {
        name: format!("{} ({which} {} steps)", config.run.algo.label(), agent.steps()),
        evaluation,
        seconds: t.elapsed().as_secs_f64(),
    };
    let mut env =
        ArisEnv::with_role(config.env.clone(), EnvRole::Evaluate).map_err(|e| ExpError::Env(e.to_string()))?;
    let references = reference_table(&mut env, &seeds, cem)
        .map_err(|e| ExpError::Env(e.to_string()))?
        .into_iter()
        .map(|r| EvalRow {
            name: r.name,
            evaluation: r.evaluation,
            seconds: r.seconds,
        })
        .collect();
    Ok(EvalReport {
        run_dir: run_dir.to_path_buf(),
        title: format!(
            "{}, {}, seed {}",
            config.env.scheme.name,
            config.run.algo.label(),
            config.run.seed
        ),
        seed_base,
        policy,
        references,
    })
}
