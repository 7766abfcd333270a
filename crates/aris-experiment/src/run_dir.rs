//! A run directory and its files: their names, the `config.toml` it holds (with the model
//! version that trained it and the settings older files lack), its lock, and the readers of
//! its `summary.json`, `metrics.csv` and `evals.csv`. [`RunDir`] names every file, so no other
//! module spells a file name.

use crate::config::RunConfig;
use crate::error::ExpError;
use crate::rows::{EvalPoint, MetricsRow, read_rows};
use crate::tables::write_atomic;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A run directory (or a policy directory, which holds a `config.toml` and `policy.ckpt`).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RunDir(PathBuf);

impl RunDir {
    /// The run directory at `path` (nothing is read or made).
    pub fn new(path: impl Into<PathBuf>) -> Self {
        RunDir(path.into())
    }
    /// Its path.
    pub fn path(&self) -> &Path {
        &self.0
    }
    /// `config.toml`: the model version line and the resolved configuration.
    pub fn config_file(&self) -> PathBuf {
        self.0.join(CONFIG)
    }
    /// `metrics.csv`: one row per episode.
    pub fn metrics_file(&self) -> PathBuf {
        self.0.join(METRICS)
    }
    /// `checkpoint.ckpt`: what a resume continues from.
    pub fn checkpoint_file(&self) -> PathBuf {
        self.0.join(CHECKPOINT)
    }
    /// `best.ckpt`: the best periodic evaluation's checkpoint.
    pub fn best_checkpoint_file(&self) -> PathBuf {
        self.0.join(BEST_CHECKPOINT)
    }
    /// `summary.json`.
    pub fn summary_file(&self) -> PathBuf {
        self.0.join(SUMMARY)
    }
    /// `evals.csv`: the periodic evaluations.
    pub fn evals_file(&self) -> PathBuf {
        self.0.join(EVALS)
    }
    /// `eval_trajectory.csv`: the final evaluation's flight.
    pub fn eval_trajectory_file(&self) -> PathBuf {
        self.0.join(EVAL_TRAJECTORY)
    }
    /// The files that hold a finished run's results without its checkpoints and metrics: its
    /// `config.toml`, summary, periodic evaluations and evaluation flight (a few KB together),
    /// all that a sweep or trajectory figure reads of a run.
    pub fn result_files(&self) -> [PathBuf; 4] {
        [
            self.config_file(),
            self.summary_file(),
            self.evals_file(),
            self.eval_trajectory_file(),
        ]
    }
    /// `policy.ckpt` of a policy directory.
    pub fn policy_file(&self) -> PathBuf {
        self.0.join(POLICY)
    }
    /// Writes its `config.toml` (whole or not at all).
    pub fn write_config(&self, config: &RunConfig) -> Result<(), ExpError> {
        write_atomic(&self.config_file(), config_file_text(config).as_bytes())
    }
    /// Its `summary.json`.
    pub fn read_summary(&self) -> Result<Summary, ExpError> {
        read_summary(&self.summary_file())
    }
    /// Writes its `summary.json` (whole or not at all).
    pub fn write_summary(&self, summary: &Summary) -> Result<(), ExpError> {
        let json = serde_json::to_string_pretty(summary).expect("plain data");
        write_atomic(&self.summary_file(), json.as_bytes())
    }
    /// Its metrics rows.
    pub fn read_metrics(&self) -> Result<Vec<MetricsRow>, ExpError> {
        read_metrics(&self.metrics_file())
    }
    /// Its periodic evaluations (none when there is no `evals.csv`).
    pub fn read_evals(&self) -> Result<Vec<EvalPoint>, ExpError> {
        read_evals(&self.evals_file())
    }
    /// Takes its lock, waiting (and saying so) while another process trains it.
    pub(crate) fn lock(&self) -> Result<RunLock, ExpError> {
        lock_run_dir(&self.0)
    }
    /// Whether another process trains it now.
    pub(crate) fn in_training(&self) -> bool {
        in_training(&self.0)
    }
}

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

/// Sets one setting to the value of a run file's time.
type SetLegacy = fn(&mut RunConfig);

/// Settings added after runs were written, whose default is not what trained those runs: a run
/// file without the key reads as the value of its time.
const LEGACY_SETTINGS: &[(&str, SetLegacy)] = &[
    // Issue 21's search trained every hybrid run before `mdp.phase_search` existed.
    ("env.mdp.phase_search", |c| {
        c.env.mdp.phase_search = aris_env::PhaseSearch::issue_21()
    }),
    // burn's autodiff trained every SAC and DDPG run before the fused update existed.
    ("sac.update", |c| c.sac.update = aris_rl::UpdatePath::legacy()),
    ("ddpg.update", |c| c.ddpg.update = aris_rl::UpdatePath::legacy()),
];

/// A run directory's `config.toml`, read once: the model version that trained it (the first
/// line; runs written before the line existed are version 1) and the configuration, resolved
/// over the defaults so that settings added since the run keep their defaults, except the
/// [`LEGACY_SETTINGS`], which a file without them reads as the values of its time
/// (`mdp.phase_search = "issue-21"`, `sac.update` and `ddpg.update` = `"autodiff"`).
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
    let mut config = RunConfig::resolve(&RunConfig::default(), Some(&text), &[])?;
    let table: Option<toml::Table> = text.parse().ok();
    for (key, legacy) in LEGACY_SETTINGS {
        if table
            .as_ref()
            .and_then(|t| aris_env::overrides::get_path(t, key))
            .is_none()
        {
            legacy(&mut config);
        }
    }
    Ok((version, config))
}

/// Ok when a run directory's model version is this build's: a run of another version (the
/// physics or the MDP changed since) is not continued.
pub(crate) fn check_model_version(run_dir: &Path, version: u32) -> Result<(), ExpError> {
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

/// The configuration a run (or policy) directory's `config.toml` holds, resolved over the
/// defaults; a file older than `mdp.phase_search` reads it as `issue-21`, the search that
/// trained it, and one older than `sac.update` or `ddpg.update` reads it as `autodiff`.
pub fn read_run_config(run_dir: &Path) -> Result<RunConfig, ExpError> {
    read_run_file(run_dir).map(|(_, config)| config)
}
pub(crate) const METRICS: &str = "metrics.csv";
pub(crate) const CHECKPOINT: &str = "checkpoint.ckpt";
pub(crate) const SUMMARY: &str = "summary.json";
pub(crate) const EVAL_TRAJECTORY: &str = "eval_trajectory.csv";
pub(crate) const BEST_CHECKPOINT: &str = "best.ckpt";
/// A policy directory's policy file (the actor alone, [`crate::eval::export_policy`]).
pub(crate) const POLICY: &str = "policy.ckpt";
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

/// Reads `summary.json`.
pub fn read_summary(path: &Path) -> Result<Summary, ExpError> {
    let text = std::fs::read_to_string(path).map_err(|e| ExpError::io(path, e))?;
    serde_json::from_str(&text).map_err(|e| ExpError::io(path, e))
}

/// The lock file of a run directory.
pub(crate) const LOCK: &str = ".lock";

/// An exclusive lock on a run directory (std's `File::lock`, `flock` on Unix, on its
/// `.lock`), held while a process trains the run: a second process on the same directory waits,
/// saying so, and then finds the run as the first left it (finished, or checkpointed); the
/// kernel releases the lock of a killed process, so the next process takes it over.
#[derive(Debug)]
pub(crate) struct RunLock(#[allow(dead_code)] std::fs::File);

pub(crate) fn lock_run_dir(dir: &Path) -> Result<RunLock, ExpError> {
    let path = dir.join(LOCK);
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|e| ExpError::io(&path, e))?;
    match file.try_lock() {
        Ok(()) => Ok(RunLock(file)),
        Err(std::fs::TryLockError::WouldBlock) => {
            eprintln!(
                "{}: another process is training this run; waiting until it stops",
                dir.display()
            );
            file.lock()
                .map_err(|e| ExpError::io(&path, format!("cannot lock: {e}")))?;
            Ok(RunLock(file))
        }
        Err(std::fs::TryLockError::Error(e)) => Err(ExpError::io(&path, format!("cannot lock: {e}"))),
    }
}

/// Whether another process holds `dir`'s run lock, i.e. is training the run now (a directory
/// without a lock file was never trained by this version, so nobody is).
pub(crate) fn in_training(dir: &Path) -> bool {
    std::fs::OpenOptions::new()
        .write(true)
        .open(dir.join(LOCK))
        .is_ok_and(|f| matches!(f.try_lock(), Err(std::fs::TryLockError::WouldBlock)))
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
    /// Runs trained together in the last sitting's population (1: alone; written only above
    /// 1). The wall time is the population's: S runs trained in it.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub population: usize,
    /// The kernel path its training ran on (`aris_rl::kernel_path()`, e.g. `x86-64-v4`): the
    /// property of the machine that decides its bits. Sittings on different paths are joined
    /// by `+` in the order they first ran; `unrecorded` for a run (or a sitting before the
    /// last summary) written before runs recorded it.
    #[serde(default = "unrecorded")]
    pub kernel_path: String,
    /// The committed table this summary was rebuilt from (`fig8/fig8_seeds.csv`), for a run
    /// whose directory was lost ([`recover_from_tables`](crate::figures::recover_from_tables)):
    /// its evaluation is the table's row (the chosen policy's) and what the table does not keep
    /// is 0. Absent for a run trained here.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recovered_from: Option<String>,
}

fn one() -> usize {
    1
}

fn is_one(n: &usize) -> bool {
    *n == 1
}

/// The kernel path of a run written before runs recorded one.
pub const UNRECORDED: &str = "unrecorded";

pub(crate) fn unrecorded() -> String {
    UNRECORDED.into()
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
