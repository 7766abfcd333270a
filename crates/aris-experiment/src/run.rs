//! A training run in its directory: fresh or resumed, metrics flushed every episode, periodic
//! atomic checkpoints, a clean stop on request, and the files a researcher looks at afterwards.

use crate::config::{EVAL_SEED_BASE, RunConfig, SELECTION_SEED_BASE};
use crate::error::ExpError;
use crate::plot;
use crate::policy_eval::{eval_seeds, evaluate_on_seeds, evaluate_policy};
use crate::rows::{EvalPoint, MetricsRow, TrajectoryRow, csv_line, read_rows, write_rows};
use crate::tables::write_atomic;
use aris_env::{ArisEnv, EnvRole};
use aris_rl::AnyAgent;
use aris_rl::{Agent, ArisTask, learn};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::io::Write;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// File names inside a run directory.
pub(crate) const CONFIG: &str = "config.toml";

/// The first line of a run's `config.toml` (a TOML comment): the model version it was trained
/// with, followed by the number.
const VERSION_LINE: &str = "# aris model version ";

/// A run's `config.toml`: the model version line ([`aris_env::MODEL_VERSION`]), then the
/// resolved configuration. Hashed in keyed form, it is the run's cache key.
pub(crate) fn config_file_text(config: &RunConfig) -> String {
    format!("{VERSION_LINE}{}\n{}", aris_env::MODEL_VERSION, config.to_toml_string())
}

/// A run directory's `config.toml`, read once: the model version that trained it (the first
/// line; runs written before the line existed are version 1) and the configuration, resolved
/// over the defaults so that settings added since the run keep their defaults.
pub(crate) fn read_run_file(run_dir: &Path) -> Result<(u32, RunConfig), ExpError> {
    let path = run_dir.join(CONFIG);
    let text = std::fs::read_to_string(&path).map_err(|e| ExpError::io(&path, e))?;
    let version = match text.lines().next().and_then(|l| l.strip_prefix(VERSION_LINE)) {
        None => 1,
        Some(v) => v
            .trim()
            .parse()
            .map_err(|_| ExpError::io(&path, format!("unreadable model version `{v}`")))?,
    };
    Ok((version, RunConfig::resolve(&RunConfig::default(), Some(&text), &[])?))
}

/// Ok when a run directory's model version is this build's: a run of another version (the
/// physics or the MDP changed since) is not continued.
fn check_model_version(run_dir: &Path, version: u32) -> Result<(), ExpError> {
    if version == aris_env::MODEL_VERSION {
        return Ok(());
    }
    Err(ExpError::io(
        run_dir,
        format!(
            "was trained by model version {version}, and this build computes version {} \
             (the physics or the MDP changed): it cannot be continued; start a new run",
            aris_env::MODEL_VERSION
        ),
    ))
}

/// The configuration a run directory holds ([`read_run_file`] without the version).
pub(crate) fn read_run_config(run_dir: &Path) -> Result<RunConfig, ExpError> {
    read_run_file(run_dir).map(|(_, config)| config)
}
pub(crate) const METRICS: &str = "metrics.csv";
pub(crate) const CHECKPOINT: &str = "checkpoint.ckpt";
pub(crate) const SUMMARY: &str = "summary.json";
pub(crate) const EVAL_TRAJECTORY: &str = "eval_trajectory.csv";
pub(crate) const BEST_CHECKPOINT: &str = "best.ckpt";
pub(crate) const EVALS: &str = "evals.csv";

/// Reads `evals.csv` (empty when the file does not exist).
pub fn read_evals(path: &Path) -> Result<Vec<EvalPoint>, ExpError> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    read_rows(path)
}

/// Reads `metrics.csv`.
pub fn read_metrics(path: &Path) -> Result<Vec<MetricsRow>, ExpError> {
    read_rows(path)
}

/// How a run starts.
#[derive(Debug, Clone)]
pub enum Start {
    /// A new run directory under `out_root`.
    Fresh {
        /// The resolved configuration.
        config: Box<RunConfig>,
        /// Where run directories go (`runs/` by default).
        out_root: PathBuf,
    },
    /// A run in the given directory: a fresh one if it holds no checkpoint yet, else the run
    /// there resumed (its `config.toml` must equal `config` in [`RunConfig::keyed`] form: the
    /// sections of learners the run does not train may differ). Figures and job files use this so
    /// that a run's directory is a function of its configuration.
    At {
        /// The resolved configuration.
        config: Box<RunConfig>,
        /// The run directory.
        run_dir: PathBuf,
    },
    /// Continue the run in `run_dir` from its checkpoint, up to `steps` in total (default: the
    /// run's configured steps).
    Resume {
        /// The run directory.
        run_dir: PathBuf,
        /// A new total step count.
        steps: Option<u64>,
    },
}

/// Reported after every episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Environment steps so far (over all sittings).
    pub step: u64,
    /// Steps the run trains for.
    pub total_steps: u64,
    /// Episodes so far.
    pub episode: u64,
    /// Mean return of the last 10 episodes.
    pub ep_rew_mean: f64,
    /// Σ sum-rate of the last episode, bit/s/Hz.
    pub sum_rate: f64,
    /// Steps per second in this sitting.
    pub steps_per_s: f64,
}

/// `summary.json`: the run's final evaluation and speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Scheme.
    pub scheme: String,
    /// Algorithm.
    pub algo: String,
    /// Seed.
    pub seed: u64,
    /// Steps trained.
    pub steps: u64,
    /// Steps the run is configured for.
    pub target_steps: u64,
    /// Episodes trained.
    pub episodes: u64,
    /// Whether training reached `target_steps` (false after an interruption).
    pub finished: bool,
    /// Training wall time over all sittings, seconds.
    pub wall_time_s: f64,
    /// Training steps per second over all sittings (`steps / wall_time_s`).
    pub steps_per_s: f64,
    /// Deterministic evaluation episodes.
    pub eval_episodes: usize,
    /// Their fading seeds are `eval_seed_base + i`.
    pub eval_seed_base: u64,
    /// Mean Σ sum-rate over the evaluation episodes, bit/s/Hz.
    pub mean_sum_rate: f64,
    /// Its standard deviation (population).
    pub std_sum_rate: f64,
    /// Mean return.
    pub mean_return: f64,
    /// Mean energy, J.
    pub mean_energy_j: f64,
    /// Mean violations per episode.
    pub mean_violations: f64,
    /// The policy of `best.ckpt` on the same evaluation seeds (absent without periodic
    /// evaluations).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best: Option<BestSummary>,
}

/// The evaluation of `best.ckpt` in `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BestSummary {
    /// Steps trained when it was saved.
    pub step: u64,
    /// Its mean return on the selection seeds.
    pub selection_return: f64,
    /// Mean Σ sum-rate over the evaluation episodes, bit/s/Hz.
    pub mean_sum_rate: f64,
    /// Its standard deviation.
    pub std_sum_rate: f64,
    /// Mean return.
    pub mean_return: f64,
    /// Mean energy, J.
    pub mean_energy_j: f64,
    /// Mean violations per episode.
    pub mean_violations: f64,
}

/// Reads `summary.json`.
pub fn read_summary(path: &Path) -> Result<Summary, ExpError> {
    let text = std::fs::read_to_string(path).map_err(|e| ExpError::io(path, e))?;
    serde_json::from_str(&text).map_err(|e| ExpError::io(path, e))
}

/// What [`train`] leaves.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The run directory.
    pub run_dir: PathBuf,
    /// Its summary (also in `summary.json`).
    pub summary: Summary,
    /// Training stopped early because `stop` was set; `Start::Resume` continues it.
    pub interrupted: bool,
}

/// Trains (or resumes) a run, writing every file of the run directory; see the crate docs.
/// `stop` is polled after every episode: when set, the run checkpoints, writes its plots and
/// summary and returns with `interrupted`. `on_progress` sees every episode.
///
/// Errors in the configuration are reported before anything is written. A non-finite loss
/// stops training with an error and leaves the last checkpoint as it was.
pub fn train(start: Start, stop: &AtomicBool, on_progress: &mut dyn FnMut(&Progress)) -> Result<Outcome, ExpError> {
    let (config, run_dir, mut agent, mut rows) = open(start)?;
    if config.run.flush_denormals {
        aris_rl::set_flush_denormal(true);
    }
    let env = ArisEnv::with_role(config.env.clone(), EnvRole::Train).map_err(|e| ExpError::Env(e.to_string()))?;
    let slots = env.episode_slots() as u64;
    // Whole episodes only: the loop seeds episodes by their index, so a checkpoint at an
    // episode end resumes exactly.
    let target = config.run.steps.div_ceil(slots) * slots;
    let mut task = ArisTask::new(env);
    let metrics_path = run_dir.join(METRICS);
    let mut metrics = std::fs::OpenOptions::new()
        .append(true)
        .open(&metrics_path)
        .map_err(|e| ExpError::io(&metrics_path, e))?;
    let checkpoint = run_dir.join(CHECKPOINT);
    let sitting = Instant::now();
    let prior_wall = rows.last().map_or(0.0, |r| r.wall_s);
    let steps_at_start = agent.steps();
    let mut recent: VecDeque<f64> = rows.iter().rev().take(10).rev().map(|r| r.episode_return).collect();
    let mut interrupted = false;
    let mut write_error = None;
    let every = config.run.checkpoint_every_episodes;
    let eval_every = config.run.eval_every_steps;
    let evals_path = run_dir.join(EVALS);
    let mut evals = read_evals(&evals_path)?;
    // The first multiple of `eval_every` after `step` (never, when it is 0).
    let next_after = |step: u64| step.checked_div(eval_every).map_or(u64::MAX, |q| (q + 1) * eval_every);
    let mut next_eval = next_after(evals.last().map_or(0, |e| e.step));
    let selection: Vec<u64> = (0..config.run.selection_episodes as u64)
        .map(|i| SELECTION_SEED_BASE + i)
        .collect();
    while agent.steps() < target && !interrupted {
        let mut since_checkpoint = 0;
        let remaining = target - agent.steps();
        learn(&mut agent, &mut task, remaining, config.run.seed, &mut |m| {
            recent.push_back(m.episode_return);
            if recent.len() > 10 {
                recent.pop_front();
            }
            let elapsed = sitting.elapsed().as_secs_f64();
            let steps_per_s = (m.step - steps_at_start) as f64 / elapsed.max(1e-9);
            let row = MetricsRow {
                episode: m.episode,
                step: m.step,
                episode_return: m.episode_return,
                ep_rew_mean: recent.iter().sum::<f64>() / recent.len() as f64,
                sum_rate: m.info.sum_rate,
                energy_j: m.info.energy_j,
                violations: m.info.violations,
                critic_loss: m.train.critic_loss,
                actor_loss: m.train.actor_loss,
                ent_coef: m.train.ent_coef,
                ent_coef_loss: m.train.ent_coef_loss,
                fps: steps_per_s,
                wall_s: prior_wall + elapsed,
            };
            if let Err(e) = csv_line(&row).and_then(|line| {
                writeln!(metrics, "{line}")
                    .and_then(|_| metrics.flush())
                    .map_err(|e| ExpError::io(&metrics_path, e))
            }) {
                write_error = Some(e);
                return ControlFlow::Break(());
            }
            rows.push(row);
            on_progress(&Progress {
                step: m.step,
                total_steps: target,
                episode: m.episode,
                ep_rew_mean: row.ep_rew_mean,
                sum_rate: m.info.sum_rate,
                steps_per_s,
            });
            since_checkpoint += 1;
            if stop.load(Ordering::SeqCst) {
                interrupted = true;
                return ControlFlow::Break(());
            }
            if since_checkpoint >= every || m.step >= target || m.step >= next_eval {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })?;
        if let Some(e) = write_error.take() {
            return Err(e);
        }
        if eval_every > 0 && (agent.steps() >= next_eval || agent.steps() >= target) {
            let e = evaluate_on_seeds(&mut agent, &config.env, &selection)?;
            let point = EvalPoint {
                step: agent.steps(),
                episode: agent.episodes(),
                mean_return: e.mean_return,
                mean_sum_rate: e.mean_sum_rate,
                std_sum_rate: e.std_sum_rate,
                mean_violations: e.mean_violations,
                mean_energy_j: e.mean_energy_j,
            };
            if evals.iter().all(|b| point.mean_return > b.mean_return) {
                agent.save(&run_dir.join(BEST_CHECKPOINT))?;
            }
            evals.push(point);
            write_rows(&evals_path, &evals)?;
            next_eval = next_after(agent.steps());
        }
        agent.save(&checkpoint)?;
    }
    let wall = prior_wall + sitting.elapsed().as_secs_f64();
    // Over all sittings, so a resumed run that was already finished does not report 0.
    let steps_per_s = agent.steps() as f64 / wall.max(1e-9);
    finish(&config, &run_dir, &mut agent, &rows, &evals, target, wall, steps_per_s).map(|summary| Outcome {
        run_dir,
        summary,
        interrupted,
    })
}

/// Evaluation, plots and summary at the end of a sitting.
#[allow(clippy::too_many_arguments)]
fn finish(
    config: &RunConfig,
    run_dir: &Path,
    agent: &mut AnyAgent,
    rows: &[MetricsRow],
    evals: &[EvalPoint],
    target: u64,
    wall_time_s: f64,
    steps_per_s: f64,
) -> Result<Summary, ExpError> {
    let (evaluation, trajectory) = evaluate_policy(agent, &config.env, config.run.eval_episodes)?;
    write_rows(&run_dir.join(EVAL_TRAJECTORY), &TrajectoryRow::of(&trajectory))?;
    let title = format!(
        "{}, {}, seed {}",
        config.env.scheme.name,
        config.run.algo.label(),
        config.run.seed
    );
    plot::learning_curve(rows, evals, &title, &run_dir.join("learning_curve"))?;
    let best_path = run_dir.join(BEST_CHECKPOINT);
    let best = match evals.iter().max_by(|a, b| a.mean_return.total_cmp(&b.mean_return)) {
        Some(chosen) if best_path.exists() => {
            let mut b = AnyAgent::load(config.run.algo, &best_path, config.backend()?)?;
            let e = evaluate_on_seeds(&mut b, &config.env, &eval_seeds(config.run.eval_episodes))?;
            Some(BestSummary {
                step: b.steps(),
                selection_return: chosen.mean_return,
                mean_sum_rate: e.mean_sum_rate,
                std_sum_rate: e.std_sum_rate,
                mean_return: e.mean_return,
                mean_energy_j: e.mean_energy_j,
                mean_violations: e.mean_violations,
            })
        }
        _ => None,
    };
    plot::trajectory(
        &trajectory,
        &config.env,
        &format!("{title}: evaluation flight (fading seed {EVAL_SEED_BASE})"),
        &run_dir.join("trajectory"),
    )?;
    let summary = Summary {
        scheme: config.env.scheme.name.to_string(),
        algo: config.run.algo.name().into(),
        seed: config.run.seed,
        steps: agent.steps(),
        target_steps: target,
        episodes: agent.episodes(),
        finished: agent.steps() >= target,
        wall_time_s,
        steps_per_s,
        eval_episodes: evaluation.episodes,
        eval_seed_base: EVAL_SEED_BASE,
        mean_sum_rate: evaluation.mean_sum_rate,
        std_sum_rate: evaluation.std_sum_rate,
        mean_return: evaluation.mean_return,
        mean_energy_j: evaluation.mean_energy_j,
        mean_violations: evaluation.mean_violations,
        best,
    };
    let json = serde_json::to_string_pretty(&summary).expect("plain data");
    write_atomic(&run_dir.join(SUMMARY), json.as_bytes())?;
    Ok(summary)
}

/// Sets up a fresh run directory or reopens one to resume.
fn open(start: Start) -> Result<(RunConfig, PathBuf, AnyAgent, Vec<MetricsRow>), ExpError> {
    match start {
        Start::Fresh { config, out_root } => {
            let config = *config;
            config.validate()?;
            let env = ArisEnv::new(config.env.clone()).map_err(|e| ExpError::Env(e.to_string()))?;
            let agent = config.agent(env.observation_dim(), env.action_dim())?;
            let name = format!(
                "{}__{}__{}__{}",
                config.env.scheme.name,
                config.run.algo,
                config.run.seed,
                utc_timestamp()
            );
            std::fs::create_dir_all(&out_root).map_err(|e| ExpError::io(&out_root, e))?;
            let mut run_dir = out_root.join(&name);
            let mut k = 2;
            while run_dir.exists() {
                run_dir = out_root.join(format!("{name}-{k}"));
                k += 1;
            }
            std::fs::create_dir(&run_dir).map_err(|e| ExpError::io(&run_dir, e))?;
            write_atomic(&run_dir.join(CONFIG), config_file_text(&config).as_bytes())?;
            write_rows::<MetricsRow>(&run_dir.join(METRICS), &[])?;
            Ok((config, run_dir, agent, Vec::new()))
        }
        Start::At { config, run_dir } => {
            let config = *config;
            config.validate()?;
            if run_dir.join(CHECKPOINT).exists() {
                let (version, existing) = read_run_file(&run_dir)?;
                check_model_version(&run_dir, version)?;
                if existing.keyed() != config.keyed() {
                    return Err(ExpError::io(
                        &run_dir,
                        "holds a run of another configuration; remove it or choose another directory",
                    ));
                }
                return open(Start::Resume { run_dir, steps: None });
            }
            let env = ArisEnv::new(config.env.clone()).map_err(|e| ExpError::Env(e.to_string()))?;
            let agent = config.agent(env.observation_dim(), env.action_dim())?;
            std::fs::create_dir_all(&run_dir).map_err(|e| ExpError::io(&run_dir, e))?;
            write_atomic(&run_dir.join(CONFIG), config_file_text(&config).as_bytes())?;
            write_rows::<MetricsRow>(&run_dir.join(METRICS), &[])?;
            Ok((config, run_dir, agent, Vec::new()))
        }
        Start::Resume { run_dir, steps } => {
            let (version, mut config) = read_run_file(&run_dir)?;
            check_model_version(&run_dir, version)?;
            if let Some(steps) = steps {
                if steps == 0 {
                    return Err(ExpError::Invalid {
                        field: "--steps".into(),
                        value: "0".into(),
                        rule: "must be at least 1".into(),
                    });
                }
                config.run.steps = steps;
            }
            let checkpoint = run_dir.join(CHECKPOINT);
            if !checkpoint.exists() {
                return Err(ExpError::io(&checkpoint, "no checkpoint to resume from"));
            }
            let agent = AnyAgent::load(config.run.algo, &checkpoint, config.backend()?)?;
            // Episodes logged after the checkpoint (a crash between two checkpoints) are
            // trained again, so their rows go.
            let mut rows = read_metrics(&run_dir.join(METRICS))?;
            rows.retain(|r| r.episode <= agent.episodes());
            write_rows(&run_dir.join(METRICS), &rows)?;
            let mut evals = read_evals(&run_dir.join(EVALS))?;
            if evals.iter().any(|e| e.step > agent.steps()) {
                evals.retain(|e| e.step <= agent.steps());
                write_rows(&run_dir.join(EVALS), &evals)?;
            }
            if steps.is_some() {
                write_atomic(&run_dir.join(CONFIG), config_file_text(&config).as_bytes())?;
            }
            Ok((config, run_dir, agent, rows))
        }
    }
}

/// `YYYYMMDDTHHMMSSZ` for now.
fn utc_timestamp() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let (y, m, d) = civil_from_days(days as i64);
    format!(
        "{y:04}{m:02}{d:02}T{:02}{:02}{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// Gregorian date of a day count since 1970-01-01 (H. Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + (m <= 2) as i64, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_from_day_counts() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(19_722), (2023, 12, 31));
        assert_eq!(civil_from_days(20_801), (2026, 12, 14));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
    }
}
