//! The training loop of a population of runs, over named stages: set-up (the agent and the
//! environments), then sittings of the loop until the target or a stop, each ending at a pause
//! (a checkpoint is due, an evaluation is due, the target is reached, or a stop was asked for):
//! every episode is logged ([`EpisodeLog`]: metrics and progress), a due evaluation may become
//! the best checkpoint ([`Evaluations`]), and every member is checkpointed; then each run's
//! summary ([`super::summary::finish`]).

use super::resume::Opened;
use super::summary::{finish, note_kernel_path};
use super::{Outcome, Progress};
use crate::config::{RunConfig, SELECTION_SEED_BASE};
use crate::error::ExpError;
use crate::policy_eval::evaluate_on_seeds;
use crate::rows::{EvalPoint, MetricsRow, csv_line, write_rows};
use crate::run_dir::RunDir;
use aris_env::{ArisEnv, EnvRole};
use aris_rl::{AnyAgent, ArisTask, ContinuousEnv, EpisodeMetrics, Population, learn_population};

/// What a member's episode reports.
type Episode = EpisodeMetrics<<ArisTask as ContinuousEnv>::Info>;
use std::collections::VecDeque;
use std::io::Write;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Episodes over which `ep_rew_mean` averages.
const RECENT_EPISODES: usize = 10;

/// Trains runs of one configuration (but the seed) standing at one step as one population.
pub(super) fn train_group(
    mut runs: Vec<Opened>,
    stop: &AtomicBool,
    on_progress: &mut dyn FnMut(usize, &Progress),
) -> Result<Vec<Outcome>, ExpError> {
    let config = runs[0].config.clone();
    let seeds: Vec<u64> = runs.iter().map(|r| r.config.run.seed).collect();
    let mut agent = build_agent(&mut runs, &config, &seeds)?;
    if config.run.flush_denormals {
        aris_rl::set_flush_denormal(true);
    }
    let mut tasks = build_tasks(&runs, &config)?;
    let slots = tasks[0].env().episode_slots() as u64;
    // Whole episodes only: the loop seeds episodes by their index, so a checkpoint at an
    // episode end resumes exactly.
    let target = config.run.steps.div_ceil(slots) * slots;
    // Set up: from here a stop request waits for the checkpoint and the summary.
    let _polling = crate::stopping::Polling::start();
    let mut log = EpisodeLog::open(&runs, agent.population_steps(), target)?;
    let kernel_paths = runs.iter().map(note_kernel_path).collect::<Result<Vec<_>, _>>()?;
    let mut evals = Evaluations::open(&runs, &config)?;
    let mut interrupted = false;
    while agent.population_steps() < target && !interrupted {
        let pause = Pause {
            every: config.run.checkpoint_every_episodes,
            target,
            next_eval: evals.next,
        };
        interrupted = train_until_pause(
            &mut agent,
            &mut tasks,
            &seeds,
            &mut runs,
            &mut log,
            pause,
            stop,
            on_progress,
        )?;
        evals.evaluate_if_due(&mut agent, &runs, &config, target)?;
        for (i, r) in runs.iter().enumerate() {
            agent.save_member(i, &RunDir::new(&r.run_dir).checkpoint_file())?;
        }
    }
    let wall = log.sitting.elapsed().as_secs_f64();
    let mut out = Vec::with_capacity(runs.len());
    for (i, r) in runs.iter().enumerate() {
        let wall = log.prior_wall[i] + wall;
        // Over all sittings, so a resumed run that was already finished does not report 0.
        let steps_per_s = agent.population_steps() as f64 / wall.max(1e-9);
        let mut policy = agent.member_policy(i)?;
        let summary = finish(
            &r.config,
            &r.run_dir,
            policy.agent(),
            &r.rows,
            &evals.points[i],
            target,
            wall,
            steps_per_s,
            runs.len(),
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

/// Set-up: the agent of one run (fresh, or the one its checkpoint held), or of a population
/// (fresh, or its members' checkpoints stacked).
fn build_agent(runs: &mut [Opened], config: &RunConfig, seeds: &[u64]) -> Result<AnyAgent, ExpError> {
    if runs.len() == 1
        && let Some(a) = runs[0].agent.take()
    {
        return Ok(a);
    }
    if runs[0].agent.is_some() {
        runs.iter_mut().for_each(|r| r.agent = None);
        let paths: Vec<PathBuf> = runs.iter().map(|r| RunDir::new(&r.run_dir).checkpoint_file()).collect();
        let refs: Vec<&Path> = paths.iter().map(|p| p.as_path()).collect();
        return Ok(AnyAgent::load_members(config.run.algo, &refs, config.backend()?)?);
    }
    let env = ArisEnv::new(config.env.clone())?;
    if runs.len() == 1 {
        config.agent(env.observation_dim(), env.action_dim())
    } else {
        config.population(env.observation_dim(), env.action_dim(), seeds)
    }
}

/// Set-up: each member's training environment; a resumed run's region multiplier goes on from
/// its last episode's.
fn build_tasks(runs: &[Opened], config: &RunConfig) -> Result<Vec<ArisTask>, ExpError> {
    let mut tasks = Vec::with_capacity(runs.len());
    for r in runs {
        let mut env = ArisEnv::with_role(config.env.clone(), EnvRole::Train)?;
        if let Some(lambda) = r.rows.last().map(|row| row.region_multiplier) {
            env.set_region_multiplier(lambda);
        }
        tasks.push(ArisTask::new(env));
    }
    Ok(tasks)
}

/// When a stretch of the loop pauses: after `every` episodes (a checkpoint), at the target, or
/// at the next evaluation's step.
#[derive(Debug, Clone, Copy)]
struct Pause {
    every: u64,
    target: u64,
    next_eval: u64,
}

/// Trains until the next pause, logging every episode and reporting its progress; returns
/// whether a stop was asked for.
#[allow(clippy::too_many_arguments)]
fn train_until_pause(
    agent: &mut AnyAgent,
    tasks: &mut [ArisTask],
    seeds: &[u64],
    runs: &mut [Opened],
    log: &mut EpisodeLog,
    pause: Pause,
    stop: &AtomicBool,
    on_progress: &mut dyn FnMut(usize, &Progress),
) -> Result<bool, ExpError> {
    let mut since_checkpoint = 0;
    let mut interrupted = false;
    let mut write_error = None;
    let remaining = pause.target - agent.population_steps();
    let mut refs: Vec<&mut ArisTask> = tasks.iter_mut().collect();
    learn_population(agent, &mut refs, remaining, seeds, &mut |i, m| {
        let row = match log.record(i, m) {
            Ok(row) => row,
            Err(e) => {
                write_error = Some(e);
                return ControlFlow::Break(());
            }
        };
        runs[i].rows.push(row);
        on_progress(i, &log.progress(m, &row));
        if i == 0 {
            since_checkpoint += 1;
        }
        if stop.load(Ordering::SeqCst) {
            interrupted = true;
            return ControlFlow::Break(());
        }
        if since_checkpoint >= pause.every || m.step >= pause.target || m.step >= pause.next_eval {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })?;
    match write_error {
        Some(e) => Err(e),
        None => Ok(interrupted),
    }
}

/// The metrics stage: each member's `metrics.csv` (appended and flushed every episode), its
/// last returns for `ep_rew_mean`, and the sitting's clock.
struct EpisodeLog {
    files: Vec<(PathBuf, std::fs::File)>,
    recent: Vec<VecDeque<f64>>,
    /// Each run's wall time before this sitting.
    prior_wall: Vec<f64>,
    sitting: Instant,
    steps_at_start: u64,
    target: u64,
}

impl EpisodeLog {
    fn open(runs: &[Opened], steps_at_start: u64, target: u64) -> Result<Self, ExpError> {
        let mut files = Vec::with_capacity(runs.len());
        for r in runs {
            let path = RunDir::new(&r.run_dir).metrics_file();
            let file = std::fs::OpenOptions::new()
                .append(true)
                .open(&path)
                .map_err(|e| ExpError::io(&path, e))?;
            files.push((path, file));
        }
        let recent = runs
            .iter()
            .map(|r| {
                let from = r.rows.len().saturating_sub(RECENT_EPISODES);
                r.rows[from..].iter().map(|row| row.episode_return).collect()
            })
            .collect();
        Ok(Self {
            files,
            recent,
            prior_wall: runs
                .iter()
                .map(|r| r.rows.last().map_or(0.0, |row| row.wall_s))
                .collect(),
            sitting: Instant::now(),
            steps_at_start,
            target,
        })
    }

    /// Member `i`'s row of the episode `m` ended, written to its `metrics.csv`.
    fn record(&mut self, i: usize, m: &Episode) -> Result<MetricsRow, ExpError> {
        let recent = &mut self.recent[i];
        recent.push_back(m.episode_return);
        if recent.len() > RECENT_EPISODES {
            recent.pop_front();
        }
        let ep_rew_mean = recent.iter().sum::<f64>() / recent.len() as f64;
        let elapsed = self.sitting.elapsed().as_secs_f64();
        let row = MetricsRow {
            episode: m.episode,
            step: m.step,
            episode_return: m.episode_return,
            ep_rew_mean,
            sum_rate: m.info.sum_rate,
            energy_j: m.info.energy_j,
            violations: m.info.violations as u64,
            critic_loss: m.train.critic_loss,
            actor_loss: m.train.actor_loss,
            ent_coef: m.train.ent_coef,
            ent_coef_loss: m.train.ent_coef_loss,
            fps: (m.step - self.steps_at_start) as f64 / elapsed.max(1e-9),
            wall_s: self.prior_wall[i] + elapsed,
            q_mean: m.train.q_mean,
            td_abs_mean: m.train.td_abs_mean,
            td_abs_max: m.train.td_abs_max,
            region_multiplier: m.info.region_multiplier.unwrap_or(f64::NAN),
        };
        let (path, file) = &mut self.files[i];
        let line = csv_line(&row)?;
        writeln!(file, "{line}")
            .and_then(|_| file.flush())
            .map_err(|e| ExpError::io(path, e))?;
        Ok(row)
    }

    /// The progress report of an episode.
    fn progress(&self, m: &Episode, row: &MetricsRow) -> Progress {
        Progress {
            step: m.step,
            total_steps: self.target,
            episode: m.episode,
            ep_rew_mean: row.ep_rew_mean,
            sum_rate: m.info.sum_rate,
            steps_per_s: row.fps,
        }
    }
}

/// The evaluation stage: every `run.eval_every_steps`, each member's policy on the selection
/// seeds (`evals.csv`), and `best.ckpt` when it beats the member's earlier evaluations.
struct Evaluations {
    every: u64,
    /// The step of the next evaluation (`u64::MAX`: none).
    next: u64,
    selection: Vec<u64>,
    paths: Vec<PathBuf>,
    /// Each member's evaluations so far.
    points: Vec<Vec<EvalPoint>>,
}

impl Evaluations {
    fn open(runs: &[Opened], config: &RunConfig) -> Result<Self, ExpError> {
        let every = config.run.eval_every_steps;
        let dirs: Vec<RunDir> = runs.iter().map(|r| RunDir::new(&r.run_dir)).collect();
        let points: Vec<Vec<EvalPoint>> = dirs.iter().map(RunDir::read_evals).collect::<Result<_, _>>()?;
        let next = next_after(every, points[0].last().map_or(0, |e| e.step));
        Ok(Self {
            every,
            next,
            selection: (0..config.run.selection_episodes as u64)
                .map(|i| SELECTION_SEED_BASE + i)
                .collect(),
            paths: dirs.iter().map(RunDir::evals_file).collect(),
            points,
        })
    }

    /// Evaluates every member when an evaluation is due (its step, or the target, reached).
    fn evaluate_if_due(
        &mut self,
        agent: &mut AnyAgent,
        runs: &[Opened],
        config: &RunConfig,
        target: u64,
    ) -> Result<(), ExpError> {
        let step = agent.population_steps();
        if self.every == 0 || (step < self.next && step < target) {
            return Ok(());
        }
        for (i, run) in runs.iter().enumerate() {
            let e = {
                let mut policy = agent.member_policy(i)?;
                evaluate_on_seeds(policy.agent(), &config.env, &self.selection)?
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
            if is_new_best(&point, &self.points[i], config) {
                agent.save_member(i, &RunDir::new(&run.run_dir).best_checkpoint_file())?;
            }
            self.points[i].push(point);
            write_rows(&self.paths[i], &self.points[i])?;
        }
        self.next = next_after(self.every, step);
        Ok(())
    }
}

/// The first multiple of `every` after `step` (never, when `every` is 0).
fn next_after(every: u64, step: u64) -> u64 {
    step.checked_div(every).map_or(u64::MAX, |q| (q + 1) * every)
}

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

#[cfg(test)]
mod tests {
    use super::*;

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
