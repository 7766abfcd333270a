//! The resolved configuration of a training run: what to train (algorithm, steps, seed,
//! backend), every hyperparameter of the agents, and the environment. It is written to the run
//! directory as `config.toml`, so a run can be reproduced or resumed from that file alone.

use crate::error::ExpError;
use aris_env::EnvConfig;
use aris_env::overrides::{self, ENV_SECTIONS, merge, one_line, parse_value};
pub use aris_rl::Algo;
use aris_rl::{DdpgConfig, PerConfig, PpoConfig, ReplayKind, SacConfig};
use serde::{Deserialize, Serialize};

/// What to train and how long.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunSettings {
    /// Algorithm.
    pub algo: Algo,
    /// Environment steps to train for (in total, over resumed sittings).
    pub steps: u64,
    /// Seed of the agent (networks, exploration, sampling) and of the training episodes'
    /// fading (episode e uses `seed + e`). The scenario (user positions) is `env.seeds`.
    pub seed: u64,
    /// CPU backend: `flex` or `ndarray` (when compiled in).
    pub backend: String,
    /// Deterministic evaluation episodes at the end of training (fading seeds
    /// `EVAL_SEED_BASE + i`, the same for every run and reference).
    pub eval_episodes: usize,
    /// A checkpoint is written every this many episodes (and at the end).
    pub checkpoint_every_episodes: u64,
    /// Flush subnormal floats to zero on the training thread (faster, see docs/rl.md).
    pub flush_denormals: bool,
    /// Every this many steps (0: never) the deterministic policy is evaluated on
    /// `selection_episodes` fading seeds from `SELECTION_SEED_BASE` (outside both the training
    /// and the evaluation seeds); the best mean return so far is kept as `best.ckpt` (see
    /// `select_feasible_first`), and
    /// `cargo xtask eval` evaluates that one unless told `--last` (SB3's EvalCallback).
    pub eval_every_steps: u64,
    /// Episodes of each periodic evaluation.
    pub selection_episodes: usize,
    /// Choose `best.ckpt` among the periodic evaluations that keep the limits first (at most
    /// 0.1 violations per episode, energy within the budget, on the selection seeds), by mean
    /// return among those, and by return alone only while none does. Off (the default): by mean
    /// return alone, which charges a violation its penalty and no more. The choice does not feed
    /// back into training. Written to a run's `config.toml` only when set, so it keys no run
    /// that leaves it off.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub select_feasible_first: bool,
    /// Accept environment values outside their documented physical ranges
    /// (`aris_env::PLAUSIBLE_RANGES`; `cargo xtask train --allow-unphysical`). Written to a
    /// run's `config.toml` only when set, so it keys no run that leaves it off.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub allow_unphysical: bool,
    /// Whose hyperparameters the learner trains with: `tuned` (the recipe's: each learner's
    /// values as `cargo xtask tune` chose them, `configs/tuned.toml`, applied by
    /// [`RunConfig::resolve`] before the file's and the `--set`s' own) or `spec` (spec section
    /// 11's, the default). Not part of a run's key: the values it chose are.
    #[serde(skip_serializing_if = "Hyperparameters::is_spec")]
    pub hyperparameters: Hyperparameters,
}

/// Whose hyperparameters a run trains with (`run.hyperparameters`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Hyperparameters {
    /// Spec section 11's (the learners' defaults).
    #[default]
    Spec,
    /// Each learner's chosen by `cargo xtask tune` (`configs/tuned.toml`).
    Tuned,
}

aris_env::named_enum!(Hyperparameters, field = "run.hyperparameters", { Spec => "spec", Tuned => "tuned" });

impl Hyperparameters {
    fn is_spec(&self) -> bool {
        *self == Hyperparameters::Spec
    }
}

/// Each learner's tuned hyperparameters (`configs/tuned.toml`).
pub const TUNED_TOML: &str = include_str!("../../../configs/tuned.toml");

/// One learner's line of `configs/tuned.toml`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TunedLine {
    /// The chosen candidate's row in `results/tuning/ALGO/tuning.csv`.
    pub candidate: usize,
    /// Its values, as `--set` takes them.
    pub sets: Vec<String>,
}

/// Every learner's line of `configs/tuned.toml`, by the learner's name.
fn tuned_lines() -> std::collections::BTreeMap<String, TunedLine> {
    // Built in; a test reads every line, so a malformed file fails it.
    toml::from_str(TUNED_TOML).expect("configs/tuned.toml is valid")
}

/// `algo`'s line of `configs/tuned.toml` (none for a learner without one).
pub fn tuned_line(algo: Algo) -> Option<TunedLine> {
    tuned_lines().remove(algo.name())
}

/// Whether an evaluated policy keeps the limits: at most 0.1 violations per episode and no
/// more energy than the budget of all ARIS (issue 21's feasibility rule; the figures mark a
/// point by it, and `run.select_feasible_first` chooses `best.ckpt` by it).
pub fn feasible(mean_violations: f64, mean_energy_j: f64, config: &RunConfig) -> bool {
    let budget = config.env.uav.energy_budget_j * config.env.scheme.n_aris as f64;
    mean_violations <= 0.1 && mean_energy_j <= budget
}

/// Fading seeds of evaluation episodes start here, far from the training episodes' seeds.
pub const EVAL_SEED_BASE: u64 = 1_000_000;

/// Fading seeds of the periodic evaluations that choose `best.ckpt` start here: never trained
/// on (training episodes use `seed + e`) and never the evaluation seeds.
pub const SELECTION_SEED_BASE: u64 = 2_000_000;

/// The step count of the default run: the paper reports SAC-PER converging at about 150K
/// steps on its scenario (Fig. 4a).
pub const PAPER_STEPS: u64 = 150_000;

impl Default for RunSettings {
    fn default() -> Self {
        Self {
            algo: Algo::SacPer,
            steps: PAPER_STEPS,
            seed: 1,
            backend: "flex".into(),
            eval_episodes: 10,
            checkpoint_every_episodes: 50,
            flush_denormals: true,
            eval_every_steps: 0,
            selection_episodes: 3,
            select_feasible_first: false,
            allow_unphysical: false,
            hyperparameters: Hyperparameters::Spec,
        }
    }
}

/// Everything a run needs, as written to `config.toml`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    /// What to train.
    pub run: RunSettings,
    /// SAC and SAC-PER hyperparameters (the replay kind follows `run.algo`).
    pub sac: SacConfig,
    /// Prioritized replay settings (SAC-PER).
    pub per: PerConfig,
    /// PPO hyperparameters.
    pub ppo: PpoConfig,
    /// DDPG hyperparameters.
    pub ddpg: DdpgConfig,
    /// The environment.
    pub env: EnvConfig,
}

/// The aris recipe (`configs/aris.toml`): the departures from the paper's MDP that made
/// SAC-PER learn to fly (docs/rl.md), the base of `cargo xtask train`.
pub const RECIPE_TOML: &str = include_str!("../../../configs/aris.toml");

impl RunConfig {
    /// This configuration with the sections of the learners `run.algo` does not train reset to
    /// their defaults, and `mdp.phase_search` too unless the phase design searches: two runs are the same run when their keyed forms are equal (what the
    /// figures' cache keys hash, and what resuming into a run directory compares).
    pub fn keyed(&self) -> RunConfig {
        let mut keyed = self.clone();
        let d = RunConfig::default();
        let algo = keyed.run.algo;
        if !matches!(algo, Algo::SacPer | Algo::Sac) {
            keyed.sac = d.sac;
        }
        if algo != Algo::SacPer {
            keyed.per = d.per;
        }
        if algo != Algo::Ppo {
            keyed.ppo = d.ppo;
        }
        if algo != Algo::Ddpg {
            keyed.ddpg = d.ddpg;
        }
        // The values `run.hyperparameters` chose are keyed, not the choice.
        keyed.run.hyperparameters = Hyperparameters::Spec;
        if keyed.env.mdp.phases != aris_env::PhaseDesign::Optimized {
            // Only the `optimized` design searches phases.
            keyed.env.mdp.phase_search = d.env.mdp.phase_search;
        }
        keyed
    }

    /// Reads a run configuration (or an environment file such as `configs/paper.toml`, taken
    /// as the `[env]` section) from TOML text, applies `overrides` (`key=value`, dotted keys;
    /// environment keys may omit the `env.` prefix), and checks every field. Fields the text
    /// does not give keep the defaults of `base`. Where the result trains with
    /// `run.hyperparameters = "tuned"` and `base` was tuned for another learner (or not at
    /// all), the result's learner's tuned values ([`tuned_line`]) go over `base` before the
    /// text and the overrides, so those still win.
    pub fn resolve(base: &RunConfig, text: Option<&str>, overrides: &[String]) -> Result<Self, ExpError> {
        use Hyperparameters::{Spec, Tuned};
        let first = Self::resolve_over(base, text, overrides)?;
        let (was, is) = (base.run.hyperparameters, first.run.hyperparameters);
        let base = match (was, is) {
            (Tuned, Tuned) if base.run.algo == first.run.algo => return Ok(first),
            (_, Tuned) => base.tuned_for(first.run.algo)?,
            (Tuned, Spec) => base.untuned()?,
            (Spec, Spec) => return Ok(first),
        };
        Self::resolve_over(&base, text, overrides)
    }

    /// `self` trained by `algo` with its tuned values ([`tuned_line`]) over its sections,
    /// `run.hyperparameters = "tuned"`: every key of a tuned line back at the recipe's value
    /// first, so the result does not depend on another learner's line having been applied.
    pub fn tuned_for(&self, algo: Algo) -> Result<Self, ExpError> {
        let mut sets = vec![
            format!("run.algo=\"{}\"", algo.name()),
            "run.hyperparameters=\"tuned\"".to_string(),
        ];
        sets.extend(tuned_line(algo).map(|l| l.sets).unwrap_or_default());
        Self::resolve_over(&self.untuned()?, None, &sets)
    }

    /// `self` with every key that a learner's tuned line sets back at the recipe's value
    /// (`configs/aris.toml` over the defaults: spec section 11's but where the recipe departs),
    /// `run.hyperparameters = "spec"`.
    fn untuned(&self) -> Result<Self, ExpError> {
        let recipe = Self::untuned_recipe()?;
        let table = toml::Table::try_from(&recipe).map_err(|e| ExpError::Parse(e.to_string()))?;
        let mut sets = vec!["run.hyperparameters=\"spec\"".to_string()];
        for set in tuned_lines().into_values().flat_map(|l| l.sets) {
            let key = set.split_once('=').map_or(set.as_str(), |(k, _)| k);
            let at = overrides::get_path(&table, key)
                .ok_or_else(|| ExpError::Parse(format!("configs/tuned.toml: no key `{key}`")))?;
            sets.push(format!("{key}={at}"));
        }
        Self::resolve_over(self, None, &sets)
    }

    /// `configs/aris.toml` over the defaults, without any learner's tuned values.
    pub(crate) fn untuned_recipe() -> Result<Self, ExpError> {
        Self::resolve_over(&Self::default(), Some(RECIPE_TOML), &[])
    }

    fn resolve_over(base: &RunConfig, text: Option<&str>, overrides: &[String]) -> Result<Self, ExpError> {
        let mut table = toml::Table::try_from(base).map_err(|e| ExpError::Parse(e.to_string()))?;
        if let Some(text) = text {
            let mut given: toml::Table = text
                .parse()
                .map_err(|e: toml::de::Error| ExpError::Parse(one_line(&e)))?;
            if given.keys().any(|k| ENV_SECTIONS.contains(&k.as_str())) {
                let mut wrapped = toml::Table::new();
                let env: toml::Table = std::mem::take(&mut given);
                wrapped.insert("env".into(), toml::Value::Table(env));
                given = wrapped;
            }
            merge(&mut table, given);
        }
        for o in overrides {
            let (key, value) = o.split_once('=').ok_or_else(|| ExpError::Invalid {
                field: "--set".into(),
                value: o.clone(),
                rule: "must be key=value".into(),
            })?;
            let mut path: Vec<&str> = key.trim().split('.').collect();
            if ENV_SECTIONS.contains(&path[0]) {
                path.insert(0, "env");
            }
            set_path(&mut table, &path, parse_value(value.trim()), o)?;
        }
        let config: RunConfig = table
            .try_into()
            .map_err(|e: toml::de::Error| ExpError::Parse(one_line(&e)))?;
        config.validate()?;
        Ok(config)
    }

    /// Checks every section.
    pub fn validate(&self) -> Result<(), ExpError> {
        let invalid = |field: &str, value: String, rule: &str| ExpError::Invalid {
            field: field.into(),
            value,
            rule: rule.into(),
        };
        if self.run.steps == 0 {
            return Err(invalid("run.steps", "0".into(), "must be at least 1"));
        }
        if self.run.eval_episodes == 0 {
            return Err(invalid("run.eval_episodes", "0".into(), "must be at least 1"));
        }
        if self.run.eval_every_steps > 0 && self.run.selection_episodes == 0 {
            return Err(invalid(
                "run.selection_episodes",
                "0".into(),
                "must be at least 1 when `run.eval_every_steps` is set",
            ));
        }
        if self.run.checkpoint_every_episodes == 0 {
            return Err(invalid(
                "run.checkpoint_every_episodes",
                "0".into(),
                "must be at least 1",
            ));
        }
        self.backend()?;
        self.env.validate()?;
        if self.env.scheme.name == aris_env::Scheme::Fixed && !self.env.mdp.phases.in_action() {
            return Err(invalid(
                "mdp.phases",
                self.env.mdp.phases.to_string(),
                "leaves the fixed RIS nothing to learn (it neither flies nor sets phases): \
                 train it with `learned` phases, or evaluate it as a reference",
            ));
        }
        if !self.run.allow_unphysical {
            self.env.check_plausible().map_err(ExpError::Unphysical)?;
        }
        let prefixed = |section: &str, e: aris_rl::RlError| match e {
            aris_rl::RlError::Config { field, value, rule } => invalid(&format!("{section}.{field}"), value, rule),
            other => ExpError::Rl(other),
        };
        self.per.validate().map_err(|e| prefixed("per", e))?;
        self.sac_config().validate().map_err(|e| prefixed("sac", e))?;
        self.ddpg.validate().map_err(|e| prefixed("ddpg", e))?;
        self.ppo.validate().map_err(|e| prefixed("ppo", e))?;
        Ok(())
    }

    /// The backend named by `run.backend`.
    pub fn backend(&self) -> Result<aris_rl::Backend, ExpError> {
        self.run.backend.parse().map_err(|rule: String| ExpError::Invalid {
            field: "run.backend".into(),
            value: self.run.backend.clone(),
            rule,
        })
    }

    /// The SAC configuration for `run.algo` (replay kind, seed).
    pub fn sac_config(&self) -> SacConfig {
        SacConfig {
            replay: match self.run.algo {
                Algo::SacPer => ReplayKind::Prioritized(self.per),
                _ => ReplayKind::Uniform,
            },
            seed: self.run.seed,
            ..self.sac.clone()
        }
    }

    /// The resolved configuration as TOML.
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).expect("the configuration is plain data")
    }
}

fn set_path(table: &mut toml::Table, path: &[&str], value: toml::Value, raw: &str) -> Result<(), ExpError> {
    overrides::set_path(table, path, value).map_err(|rule| ExpError::Invalid {
        field: path.join("."),
        value: raw.split_once('=').map(|(_, v)| v.trim()).unwrap_or(raw).into(),
        rule,
    })
}

#[cfg(test)]
mod tests;
