//! A training run in its directory (`run_dir.rs` owns the directory's files): fresh or resumed,
//! metrics flushed every episode, periodic atomic checkpoints, a clean stop on request, and the
//! files a researcher looks at afterwards.
//!
//! One file a job: this one the entry points ([`train`], [`train_many`]: which runs train
//! together), `resume.rs` how a sitting starts (a fresh run directory, or a checkpoint and the
//! rows logged before it), `training.rs` the loop over named stages (metrics and progress, stop,
//! evaluation and the best checkpoint, checkpoint), `summary.rs` what a sitting leaves
//! (`summary.json`, the final evaluation and the plots).

mod resume;
mod summary;
mod training;

use crate::config::{Algo, RunConfig};
use crate::error::ExpError;
use crate::run_dir::RunDir;
pub(crate) use crate::run_dir::unrecorded;
pub use crate::run_dir::{BestSummary, Summary, UNRECORDED};
pub(crate) use crate::run_dir::{config_file_text, read_run_file};
pub use crate::run_dir::{read_evals, read_metrics, read_run_config, read_summary};
use aris_rl::Population;
use resume::{Opened, check_start, open};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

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
/// stops training with an error and leaves the last checkpoint as it was. This is
/// [`train_many`] with one run.
pub fn train(start: Start, stop: &AtomicBool, on_progress: &mut dyn FnMut(&Progress)) -> Result<Outcome, ExpError> {
    let mut out = train_many(vec![start], stop, &mut |_, p| on_progress(p))?;
    Ok(out.remove(0))
}

/// [`train`] to the end: no stop flag, no progress callback (tests, scripts, notebooks).
pub fn train_to_end(start: Start) -> Result<Outcome, ExpError> {
    train(start, &AtomicBool::new(false), &mut |_| {})
}

/// The most runs [`train_many`] trains as one population (and `--seeds` accepts).
pub const MAX_MEMBERS: usize = 64;

/// Networks wider than this train one run per population: their update is bound by its
/// arithmetic, and stacking members made each slower, while at the quick budget's 64×64 a
/// population saves time per seed (docs/benchmarks.md has both measurements).
pub const POPULATION_MAX_WIDTH: usize = 128;

/// The most members a population of runs of `config` has: [`MAX_MEMBERS`], or 1 for networks
/// wider than [`POPULATION_MAX_WIDTH`] (those runs still train in one process, one after
/// another or side by side). Grouping changes no result (a member computes the bits of its
/// single run), only the time.
pub fn max_members(config: &RunConfig) -> usize {
    let widths = match config.run.algo {
        Algo::SacPer | Algo::Sac => &config.sac.hidden,
        Algo::Ddpg => &config.ddpg.hidden,
        Algo::Ppo => &config.ppo.hidden,
    };
    if widths.iter().any(|&w| w > POPULATION_MAX_WIDTH) {
        1
    } else {
        MAX_MEMBERS
    }
}

/// Trains (or resumes) several runs, each in its own ordinary run directory, as populations:
/// runs whose configurations differ only in `run.seed` and that stand at the same step train
/// together in lockstep, at most [`max_members`] of them (one batched network pass for all, `aris_rl::Population`);
/// the others form groups of their own, trained one after another. Member i of a population
/// computes bit for bit what the single run of its seed computes, so how runs are grouped
/// changes no result, only the wall time (which each run's summary reports as the time of
/// its population, with the population's size).
///
/// Every configuration is checked before any directory is written. `on_progress(i, p)` sees
/// run `i`'s episodes (the index into `starts`). The outcomes come back in `starts`' order.
pub fn train_many(
    starts: Vec<Start>,
    stop: &AtomicBool,
    on_progress: &mut dyn FnMut(usize, &Progress),
) -> Result<Vec<Outcome>, ExpError> {
    if starts.is_empty() {
        return Ok(Vec::new());
    }
    for start in &starts {
        check_start(start)?;
    }
    // A population holds every member's environments, buffers and networks at once.
    let largest = starts
        .iter()
        .filter_map(|s| match s {
            Start::Fresh { config, .. } | Start::At { config, .. } => Some(config.memory_estimate()),
            Start::Resume { .. } => None,
        })
        .max_by(|a, b| a.bytes().total_cmp(&b.bytes()));
    if let Some(e) = largest {
        e.times(starts.len().min(MAX_MEMBERS), "runs trained together")
            .check()?;
    }
    let mut dirs = std::collections::BTreeSet::new();
    let mut opened = Vec::with_capacity(starts.len());
    // Each run directory has one owner: held until every run here is done.
    let mut _locks = Vec::with_capacity(starts.len());
    for start in starts {
        match &start {
            Start::At { run_dir, .. } => {
                std::fs::create_dir_all(run_dir).map_err(|e| ExpError::io(run_dir, e))?;
                _locks.push(RunDir::new(run_dir).lock()?);
            }
            Start::Resume { run_dir, .. } if run_dir.is_dir() => _locks.push(RunDir::new(run_dir).lock()?),
            _ => {}
        }
        let o = open(start)?;
        if !dirs.insert(o.run_dir.clone()) {
            return Err(ExpError::io(
                &o.run_dir,
                "is named twice: each run needs its own directory",
            ));
        }
        opened.push(o);
    }
    // Groups: the configuration without its seed, and the step the run stands at.
    let key = |o: &Opened| {
        let mut c = o.config.keyed();
        c.run.seed = 0;
        (c.to_toml_string(), o.agent.as_ref().map_or(0, |a| a.population_steps()))
    };
    let mut groups: Vec<(String, u64, Vec<usize>)> = Vec::new();
    for (i, o) in opened.iter().enumerate() {
        let (k, steps) = key(o);
        let most = max_members(&o.config);
        match groups.iter_mut().find(|g| g.0 == k && g.1 == steps && g.2.len() < most) {
            Some(g) => g.2.push(i),
            None => groups.push((k, steps, vec![i])),
        }
    }
    let mut slots: Vec<Option<Opened>> = opened.into_iter().map(Some).collect();
    let mut outcomes: Vec<Option<Outcome>> = (0..slots.len()).map(|_| None).collect();
    for (_, _, members) in groups {
        let runs: Vec<Opened> = members
            .iter()
            .map(|&i| slots[i].take().expect("each run once"))
            .collect();
        let out = training::train_group(runs, stop, &mut |j, p| on_progress(members[j], p))?;
        for (&i, o) in members.iter().zip(out) {
            outcomes[i] = Some(o);
        }
        if stop.load(Ordering::SeqCst) {
            break;
        }
    }
    // Runs of groups not reached after a stop are reported as interrupted where they stand.
    Ok(outcomes
        .into_iter()
        .zip(slots)
        .map(|(o, left)| {
            o.unwrap_or_else(|| {
                let left = left.expect("a run not trained is still here");
                Outcome {
                    summary: RunDir::new(&left.run_dir)
                        .read_summary()
                        .unwrap_or_else(|_| Summary::empty(&left.config)),
                    run_dir: left.run_dir,
                    interrupted: true,
                }
            })
        })
        .collect())
}
