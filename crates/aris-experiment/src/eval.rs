//! Deterministic evaluation of a trained policy beside the non-learning references, on the
//! same scenario and fading seeds.

use crate::config::EVAL_SEED_BASE;
use crate::error::ExpError;
use crate::policy_eval::{evaluate_on_seeds, seeds_from};
use crate::run::{UNRECORDED, read_run_config};
use crate::run_dir::RunDir;
use aris_env::references::{CemOptions, EvaluationRow, reference_table};
use aris_env::{ArisEnv, EnvRole};
use aris_rl::AnyAgent;
use aris_rl::Population;
use std::path::{Path, PathBuf};
use std::time::Instant;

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
    pub policy: EvaluationRow,
    /// hover, hover + phase-optimized, go-to-best, go-to-best with fixed phases, planned.
    pub references: Vec<EvaluationRow>,
    /// The kernel path the policy trained on (its `summary.json`; `unrecorded` without one).
    pub trained_on: String,
    /// The kernel path this evaluation ran on (`aris_rl::kernel_path()` of the run's backend).
    pub evaluated_on: String,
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
        if let Some(note) = self.kernel_note() {
            s += &format!("\n{note}\n");
        }
        s
    }

    /// A note when the policy trained on another kernel path than this evaluation runs on (or
    /// on one not recorded); `None` when they are the same.
    pub fn kernel_note(&self) -> Option<String> {
        (self.trained_on != self.evaluated_on).then(|| {
            format!(
                "Note: the policy trained on kernel path {}, and this evaluation ran on {}. Retraining \
                 it here gives another policy of the same distribution; evaluating it runs only its \
                 forward pass (docs/training.md says what reproduces where).",
                self.trained_on, self.evaluated_on
            )
        })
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
    let (algo, backend) = (config.run.algo, config.backend()?);
    let policy_file = RunDir::new(run_dir).policy_file();
    let (mut agent, which) = if policy_file.exists() && !RunDir::new(run_dir).checkpoint_file().exists() {
        (AnyAgent::load_policy(algo, &policy_file, backend)?, "policy file, at")
    } else {
        let (checkpoint, which) = chosen_checkpoint(run_dir, last);
        (AnyAgent::load(algo, &checkpoint, backend)?, which)
    };
    let t = Instant::now();
    // The standard evaluation seeds, or `seed_base + i` for a check on fresh fading.
    let seed_base = seed_base.unwrap_or(EVAL_SEED_BASE);
    let seeds = seeds_from(seed_base, episodes);
    let evaluation = evaluate_on_seeds(&mut agent, &config.env, &seeds)?;
    let policy = EvaluationRow {
        name: format!("{} ({which} {} steps)", config.run.algo.label(), agent.steps()),
        evaluation,
        seconds: t.elapsed().as_secs_f64(),
    };
    let env = ArisEnv::with_role(config.env.clone(), EnvRole::Evaluate)?;
    let references = reference_table(&env, &seeds, cem)?;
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
        trained_on: RunDir::new(run_dir)
            .read_summary()
            .map_or_else(|_| UNRECORDED.to_string(), |s| s.kernel_path),
        evaluated_on: backend.kernel_path().to_string(),
    })
}

/// Writes the policy of the run in `run_dir` (its `best.ckpt`, or with `last` its last
/// checkpoint) as a policy directory `out_dir`: the run's `config.toml`, its `summary.json`
/// (where it has one) and `policy.ckpt`, the
/// actor alone (no critics, optimizer states or replay buffer), which [`evaluate_run`] reads as
/// it reads a run directory. This is how trained policies are committed (as
/// rl-baselines3-zoo ships its agents): a reader checks a number in seconds instead of
/// retraining. Returns the policy file's path.
pub fn export_policy(run_dir: &Path, out_dir: &Path, last: bool) -> Result<PathBuf, ExpError> {
    let config = read_run_config(run_dir)?;
    let (checkpoint, _) = chosen_checkpoint(run_dir, last);
    let agent = AnyAgent::load(config.run.algo, &checkpoint, config.backend()?)?;
    std::fs::create_dir_all(out_dir).map_err(|e| ExpError::io(out_dir, e))?;
    let text = std::fs::read(RunDir::new(run_dir).config_file())
        .map_err(|e| ExpError::io(&RunDir::new(run_dir).config_file(), e))?;
    crate::tables::write_atomic(&RunDir::new(out_dir).config_file(), &text)?;
    // The run's summary travels with its policy: what it trained on (its kernel path among
    // it) and what it gave.
    let summary = RunDir::new(run_dir).summary_file();
    if summary.exists() {
        let text = std::fs::read(&summary).map_err(|e| ExpError::io(&summary, e))?;
        crate::tables::write_atomic(&RunDir::new(out_dir).summary_file(), &text)?;
    }
    let path = RunDir::new(out_dir).policy_file();
    agent.save_policy(0, &path)?;
    Ok(path)
}

/// The checkpoint that stands for a run's policy, and how the table names it: `best.ckpt`
/// (chosen by the periodic evaluations) unless `last` or there is none, else the last one.
fn chosen_checkpoint(run_dir: &Path, last: bool) -> (PathBuf, &'static str) {
    let best = RunDir::new(run_dir).best_checkpoint_file();
    if !last && best.exists() {
        (best, "best of the periodic evaluations, at")
    } else {
        (RunDir::new(run_dir).checkpoint_file(), "last,")
    }
}
