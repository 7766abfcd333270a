//! A training run in its directory (`run_dir.rs` owns the directory's files): fresh or resumed,
//! metrics flushed every episode, periodic atomic checkpoints, a clean stop on request, and the
//! files a researcher looks at afterwards.

use crate::config::{Algo, EVAL_SEED_BASE, RunConfig, SELECTION_SEED_BASE};
use crate::error::ExpError;
use crate::plot;
use crate::policy_eval::{eval_seeds, evaluate_on_seeds, evaluate_policy};
use crate::rows::{EvalPoint, MetricsRow, TrajectoryRow, csv_line, write_rows};
use crate::run_dir::{RunDir, check_model_version};
pub(crate) use crate::run_dir::{config_file_text, read_run_file};
pub use crate::run_dir::{read_evals, read_metrics, read_run_config, read_summary};
use crate::tables::write_atomic;
use aris_env::{ArisEnv, EnvRole};
use aris_rl::AnyAgent;
use aris_rl::{ArisTask, Population, learn_population};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::io::Write;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Whether the periodic evaluation `point` beats every earlier one of its run (`earlier`), so
/// that its checkpoint becomes `best.ckpt`: by mean return, or with
/// `run.select_feasible_first` by (feasible, mean return) in that order.
pub(crate) fn is_new_best(point: &EvalPoint, earlier: &[EvalPoint], config: &RunConfig) -> bool {
    // Tuples order lexicographically; a NaN return compares as false, as it did before.
    let rank = |e: &EvalPoint| {
        let feasible =
            config.run.select_feasible_first && crate::config::feasible(e.mean_violations, e.mean_energy_j, config);
        (feasible, e.mean_return)
    };
    let mine = rank(point);
    earlier.iter().all(|b| mine > rank(b))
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

/// `recorded` (paths joined by `+`, or none) with `now` added if it is not among them.
pub(crate) fn merge_kernel_paths(recorded: Option<&str>, now: &str) -> String {
    let mut paths: Vec<&str> = recorded.map_or(Vec::new(), |r| r.split('+').filter(|p| !p.is_empty()).collect());
    if !paths.contains(&now) {
        paths.push(now);
    }
    paths.join("+")
}

impl Summary {
    /// The summary of a run that has not trained yet.
    fn empty(config: &RunConfig) -> Self {
        Summary {
            scheme: config.env.scheme.name.to_string(),
            algo: config.run.algo.name().into(),
            seed: config.run.seed,
            steps: 0,
            target_steps: config.run.steps,
            episodes: 0,
            finished: false,
            wall_time_s: 0.0,
            steps_per_s: 0.0,
            eval_episodes: 0,
            eval_seed_base: EVAL_SEED_BASE,
            mean_sum_rate: 0.0,
            std_sum_rate: 0.0,
            mean_return: 0.0,
            mean_energy_j: 0.0,
            mean_violations: 0.0,
            best: None,
            population: 1,
            kernel_path: UNRECORDED.into(),
        }
    }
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
        let out = train_group(runs, stop, &mut |j, p| on_progress(members[j], p))?;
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

/// One run opened for training: its configuration and directory, its metrics so far, and its
/// agent when it resumes from a checkpoint (a fresh run's agent is built with its group).
struct Opened {
    config: RunConfig,
    run_dir: PathBuf,
    agent: Option<AnyAgent>,
    rows: Vec<MetricsRow>,
}

impl Opened {
    /// A new run in the (created, empty) `run_dir`: its `config.toml` and an empty metrics file.
    fn fresh(config: RunConfig, run_dir: PathBuf) -> Result<Self, ExpError> {
        RunDir::new(&run_dir).write_config(&config)?;
        write_rows::<MetricsRow>(&RunDir::new(&run_dir).metrics_file(), &[])?;
        Ok(Opened {
            config,
            run_dir,
            agent: None,
            rows: Vec::new(),
        })
    }
}

/// Trains runs of one configuration (but the seed) standing at one step as one population.
fn train_group(
    mut runs: Vec<Opened>,
    stop: &AtomicBool,
    on_progress: &mut dyn FnMut(usize, &Progress),
) -> Result<Vec<Outcome>, ExpError> {
    let s = runs.len();
    let config = runs[0].config.clone();
    let seeds: Vec<u64> = runs.iter().map(|r| r.config.run.seed).collect();
    let mut agent = if s == 1 {
        match runs[0].agent.take() {
            Some(a) => a,
            None => {
                let env = ArisEnv::new(config.env.clone())?;
                config.agent(env.observation_dim(), env.action_dim())?
            }
        }
    } else if runs[0].agent.is_some() {
        runs.iter_mut().for_each(|r| r.agent = None);
        let paths: Vec<PathBuf> = runs.iter().map(|r| RunDir::new(&r.run_dir).checkpoint_file()).collect();
        let refs: Vec<&Path> = paths.iter().map(|p| p.as_path()).collect();
        AnyAgent::load_members(config.run.algo, &refs, config.backend()?)?
    } else {
        let env = ArisEnv::new(config.env.clone())?;
        config.population(env.observation_dim(), env.action_dim(), &seeds)?
    };
    if config.run.flush_denormals {
        aris_rl::set_flush_denormal(true);
    }
    let mut tasks = Vec::with_capacity(s);
    for r in &runs {
        let mut env = ArisEnv::with_role(config.env.clone(), EnvRole::Train)?;
        // A resumed run's region multiplier goes on from its last episode's.
        if let Some(lambda) = r.rows.last().map(|row| row.region_multiplier) {
            env.set_region_multiplier(lambda);
        }
        tasks.push(ArisTask::new(env));
    }
    let slots = tasks[0].env().episode_slots() as u64;
    // Whole episodes only: the loop seeds episodes by their index, so a checkpoint at an
    // episode end resumes exactly.
    let target = config.run.steps.div_ceil(slots) * slots;
    // Set up: from here a stop request waits for the checkpoint and the summary.
    let _polling = crate::stopping::Polling::start();
    let mut metrics = Vec::with_capacity(s);
    for r in &runs {
        let path = RunDir::new(&r.run_dir).metrics_file();
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(|e| ExpError::io(&path, e))?;
        metrics.push((path, file));
    }
    let kernel_paths = runs.iter().map(note_kernel_path).collect::<Result<Vec<_>, _>>()?;
    let sitting = Instant::now();
    let prior_wall: Vec<f64> = runs
        .iter()
        .map(|r| r.rows.last().map_or(0.0, |row| row.wall_s))
        .collect();
    let steps_at_start = agent.population_steps();
    let mut recent: Vec<VecDeque<f64>> = runs
        .iter()
        .map(|r| {
            r.rows
                .iter()
                .rev()
                .take(10)
                .rev()
                .map(|row| row.episode_return)
                .collect()
        })
        .collect();
    let mut interrupted = false;
    let mut write_error = None;
    let every = config.run.checkpoint_every_episodes;
    let eval_every = config.run.eval_every_steps;
    let evals_paths: Vec<PathBuf> = runs.iter().map(|r| RunDir::new(&r.run_dir).evals_file()).collect();
    let mut evals: Vec<Vec<EvalPoint>> = evals_paths.iter().map(|p| read_evals(p)).collect::<Result<_, _>>()?;
    // The first multiple of `eval_every` after `step` (never, when it is 0).
    let next_after = |step: u64| step.checked_div(eval_every).map_or(u64::MAX, |q| (q + 1) * eval_every);
    let mut next_eval = next_after(evals[0].last().map_or(0, |e| e.step));
    let selection: Vec<u64> = (0..config.run.selection_episodes as u64)
        .map(|i| SELECTION_SEED_BASE + i)
        .collect();
    while agent.population_steps() < target && !interrupted {
        let mut since_checkpoint = 0;
        let remaining = target - agent.population_steps();
        let mut refs: Vec<&mut ArisTask> = tasks.iter_mut().collect();
        learn_population(&mut agent, &mut refs, remaining, &seeds, &mut |i, m| {
            let recent = &mut recent[i];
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
                violations: m.info.violations as u64,
                critic_loss: m.train.critic_loss,
                actor_loss: m.train.actor_loss,
                ent_coef: m.train.ent_coef,
                ent_coef_loss: m.train.ent_coef_loss,
                fps: steps_per_s,
                wall_s: prior_wall[i] + elapsed,
                q_mean: m.train.q_mean,
                td_abs_mean: m.train.td_abs_mean,
                td_abs_max: m.train.td_abs_max,
                region_multiplier: m.info.region_multiplier.unwrap_or(f64::NAN),
            };
            let (path, file) = &mut metrics[i];
            if let Err(e) = csv_line(&row).and_then(|line| {
                writeln!(file, "{line}")
                    .and_then(|_| file.flush())
                    .map_err(|e| ExpError::io(path, e))
            }) {
                write_error = Some(e);
                return ControlFlow::Break(());
            }
            runs[i].rows.push(row);
            on_progress(
                i,
                &Progress {
                    step: m.step,
                    total_steps: target,
                    episode: m.episode,
                    ep_rew_mean: row.ep_rew_mean,
                    sum_rate: m.info.sum_rate,
                    steps_per_s,
                },
            );
            if i == 0 {
                since_checkpoint += 1;
            }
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
        let step = agent.population_steps();
        if eval_every > 0 && (step >= next_eval || step >= target) {
            for i in 0..s {
                let e = {
                    let mut policy = agent.member_policy(i)?;
                    evaluate_on_seeds(policy.agent(), &config.env, &selection)?
                };
                let point = EvalPoint {
                    step,
                    episode: agent.member_episodes(i),
                    mean_return: e.mean_return,
                    mean_sum_rate: e.mean_sum_rate,
                    std_sum_rate: e.std_sum_rate,
                    mean_violations: e.mean_violations,
                    mean_energy_j: e.mean_energy_j,
                };
                if is_new_best(&point, &evals[i], &config) {
                    agent.save_member(i, &RunDir::new(&runs[i].run_dir).best_checkpoint_file())?;
                }
                evals[i].push(point);
                write_rows(&evals_paths[i], &evals[i])?;
            }
            next_eval = next_after(step);
        }
        for (i, r) in runs.iter().enumerate() {
            agent.save_member(i, &RunDir::new(&r.run_dir).checkpoint_file())?;
        }
    }
    let wall = sitting.elapsed().as_secs_f64();
    let mut out = Vec::with_capacity(s);
    for (i, r) in runs.iter().enumerate() {
        let wall = prior_wall[i] + wall;
        // Over all sittings, so a resumed run that was already finished does not report 0.
        let steps_per_s = agent.population_steps() as f64 / wall.max(1e-9);
        let mut policy = agent.member_policy(i)?;
        let summary = finish(
            &r.config,
            &r.run_dir,
            policy.agent(),
            &r.rows,
            &evals[i],
            target,
            wall,
            steps_per_s,
            s,
            kernel_paths[i].clone(),
        )?;
        out.push(Outcome {
            run_dir: r.run_dir.clone(),
            summary,
            interrupted,
        });
    }
    Ok(out)
}

/// The kernel paths of a run's sittings, this one's included: those its summary records (a
/// resumed run without a summary: [`UNRECORDED`]) and this machine's. Where the summary lacks
/// this machine's path it is rewritten with it now, so a sitting killed before its own summary
/// is still named.
fn note_kernel_path(run: &Opened) -> Result<String, ExpError> {
    let now = run.config.backend()?.kernel_path();
    let path = RunDir::new(&run.run_dir).summary_file();
    match read_summary(&path) {
        Ok(mut s) => {
            let merged = merge_kernel_paths(Some(&s.kernel_path), now);
            if merged != s.kernel_path {
                s.kernel_path = merged.clone();
                write_atomic(&path, serde_json::to_string_pretty(&s).expect("plain data").as_bytes())?;
            }
            Ok(merged)
        }
        Err(_) if run.rows.is_empty() => Ok(now.into()),
        Err(_) => Ok(merge_kernel_paths(Some(UNRECORDED), now)),
    }
}

/// Checks a start's configuration (or, to resume, its run directory's) without writing.
fn check_start(start: &Start) -> Result<(), ExpError> {
    match start {
        Start::Fresh { config, .. } | Start::At { config, .. } => {
            config.validate()?;
            Ok(config.memory_estimate().check()?)
        }
        Start::Resume { run_dir, steps } => {
            let (version, _) = read_run_file(run_dir)?;
            check_model_version(run_dir, version)?;
            if *steps == Some(0) {
                return Err(ExpError::Invalid {
                    field: "--steps".into(),
                    value: "0".into(),
                    rule: "must be at least 1".into(),
                });
            }
            Ok(())
        }
    }
}

/// Evaluation, plots and summary at the end of a sitting.
#[allow(clippy::too_many_arguments)]
fn finish(
    config: &RunConfig,
    run_dir: &Path,
    agent: &mut dyn Population,
    rows: &[MetricsRow],
    evals: &[EvalPoint],
    target: u64,
    wall_time_s: f64,
    steps_per_s: f64,
    population: usize,
    kernel_path: String,
) -> Result<Summary, ExpError> {
    let (evaluation, trajectory) = evaluate_policy(agent, &config.env, config.run.eval_episodes)?;
    write_rows(
        &RunDir::new(run_dir).eval_trajectory_file(),
        &TrajectoryRow::of(&trajectory),
    )?;
    let title = format!(
        "{}, {}, seed {}",
        config.env.scheme.name,
        config.run.algo.label(),
        config.run.seed
    );
    plot::learning_curve(rows, evals, &title, &run_dir.join("learning_curve"))?;
    let best_path = RunDir::new(run_dir).best_checkpoint_file();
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
        population,
        kernel_path,
    };
    RunDir::new(run_dir).write_summary(&summary)?;
    Ok(summary)
}

/// Sets up a fresh run directory or reopens one to resume.
fn open(start: Start) -> Result<Opened, ExpError> {
    match start {
        Start::Fresh { config, out_root } => {
            let config = *config;
            config.validate()?;
            ArisEnv::new(config.env.clone())?;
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
            Opened::fresh(config, run_dir)
        }
        Start::At { config, run_dir } => {
            let config = *config;
            config.validate()?;
            if RunDir::new(&run_dir).checkpoint_file().exists() {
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
            ArisEnv::new(config.env.clone())?;
            std::fs::create_dir_all(&run_dir).map_err(|e| ExpError::io(&run_dir, e))?;
            Opened::fresh(config, run_dir)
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
            let checkpoint = RunDir::new(&run_dir).checkpoint_file();
            if !checkpoint.exists() {
                return Err(ExpError::io(&checkpoint, "no checkpoint to resume from"));
            }
            let agent = AnyAgent::load(config.run.algo, &checkpoint, config.backend()?)?;
            eprintln!(
                "{}: resuming from its checkpoint at step {} of {}",
                run_dir.display(),
                agent.steps(),
                config.run.steps
            );
            // Episodes logged after the checkpoint (a crash between two checkpoints) are
            // trained again, so their rows go.
            let mut rows = RunDir::new(&run_dir).read_metrics()?;
            rows.retain(|r| r.episode <= agent.episodes());
            write_rows(&RunDir::new(&run_dir).metrics_file(), &rows)?;
            let mut evals = RunDir::new(&run_dir).read_evals()?;
            if evals.iter().any(|e| e.step > agent.steps()) {
                evals.retain(|e| e.step <= agent.steps());
                write_rows(&RunDir::new(&run_dir).evals_file(), &evals)?;
            }
            if steps.is_some() {
                RunDir::new(&run_dir).write_config(&config)?;
            }
            Ok(Opened {
                config,
                run_dir,
                agent: Some(agent),
                rows,
            })
        }
    }
}

/// `YYYYMMDDTHHMMSSZ` for now.
fn utc_timestamp() -> String {
    let t = time::OffsetDateTime::now_utc();
    format!(
        "{:04}{:02}{:02}T{:02}{:02}{:02}Z",
        t.year(),
        u8::from(t.month()),
        t.day(),
        t.hour(),
        t.minute(),
        t.second()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_paths_of_sittings_are_joined_once_each_in_order() {
        assert_eq!(merge_kernel_paths(None, "x86-64-v3"), "x86-64-v3");
        assert_eq!(merge_kernel_paths(Some("x86-64-v3"), "x86-64-v3"), "x86-64-v3");
        assert_eq!(
            merge_kernel_paths(Some("x86-64-v4"), "x86-64-v3"),
            "x86-64-v4+x86-64-v3"
        );
        assert_eq!(
            merge_kernel_paths(Some("x86-64-v4+x86-64-v3"), "x86-64-v4"),
            "x86-64-v4+x86-64-v3"
        );
        assert_eq!(
            merge_kernel_paths(Some(UNRECORDED), "x86-64-v3"),
            "unrecorded+x86-64-v3"
        );
    }

    #[test]
    fn run_timestamps_are_compact_iso_utc() {
        let t = utc_timestamp();
        assert_eq!(t.len(), 16, "{t}");
        assert!(
            t.starts_with("20") && t.as_bytes()[8] == b'T' && t.ends_with('Z'),
            "{t}"
        );
        assert!(
            t[..8].bytes().chain(t[9..15].bytes()).all(|b| b.is_ascii_digit()),
            "{t}"
        );
    }

    #[test]
    fn best_checkpoint_by_return_or_feasible_first() {
        let eval = |mean_return: f64, mean_violations: f64| EvalPoint {
            mean_return,
            mean_violations,
            mean_energy_j: 8000.0,
            ..Default::default()
        };
        // A checkpoint 200 ahead with two wall slots per episode, then a feasible one.
        let history = [eval(3700.0, 2.0)];
        let feasible = eval(3600.0, 0.0);
        let mut c = RunConfig::default();
        assert!(!is_new_best(&feasible, &history, &c), "by return, the paper's rule");
        assert!(is_new_best(&eval(3800.0, 2.0), &history, &c));
        c.run.select_feasible_first = true;
        assert!(is_new_best(&feasible, &history, &c), "feasible first");
        let history = [eval(3700.0, 2.0), feasible];
        assert!(
            !is_new_best(&eval(3900.0, 1.0), &history, &c),
            "an infeasible one never beats a feasible one"
        );
        assert!(
            is_new_best(&eval(3650.0, 0.1), &history, &c),
            "0.1 violations per episode is feasible"
        );
        assert!(!is_new_best(&eval(3550.0, 0.0), &history, &c));
        let over_budget = EvalPoint {
            mean_energy_j: c.env.uav.energy_budget_j * c.env.scheme.n_aris as f64 + 1.0,
            ..eval(3650.0, 0.0)
        };
        assert!(
            !is_new_best(&over_budget, &history, &c),
            "over the energy budget is infeasible"
        );
        // While none is feasible, by return.
        assert!(is_new_best(&eval(3800.0, 3.0), &[eval(3700.0, 2.0)], &c));
        assert!(
            is_new_best(&eval(1.0, 0.0), &[], &c),
            "the first evaluation is the best so far"
        );
        // Off, it keys no run: config.toml does not mention it.
        assert!(!RunConfig::default().to_toml_string().contains("select_feasible_first"));
        assert!(c.to_toml_string().contains("select_feasible_first = true"));
    }
}
