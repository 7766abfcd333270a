//! What a sitting leaves: `summary.json` (the final evaluation, the best checkpoint's, the
//! speed and the kernel path of every sitting), `eval_trajectory.csv` and the plots.

use super::resume::Opened;
use crate::config::{EVAL_SEED_BASE, RunConfig};
use crate::error::ExpError;
use crate::plot;
use crate::policy_eval::{eval_seeds, evaluate_on_seeds, evaluate_policy};
use crate::rows::{EvalPoint, MetricsRow, SeedRow, TrajectoryRow, write_rows};
use crate::run_dir::{BestSummary, RunDir, Summary, UNRECORDED, read_summary};
use crate::tables::write_atomic;
use aris_rl::{AnyAgent, Population};
use std::path::Path;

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
    pub(crate) fn empty(config: &RunConfig) -> Self {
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
            recovered_from: None,
        }
    }

    /// The summary of `config`'s run as a figure's seed table `table` records it (`row`, one
    /// of `population` runs trained together): the row's evaluation as the run's, nothing of
    /// what the table does not keep.
    pub(crate) fn from_seed_row(config: &RunConfig, row: &SeedRow, population: usize, table: String) -> Self {
        Summary {
            steps: row.steps,
            finished: row.steps >= config.run.steps,
            wall_time_s: row.wall_time_s,
            steps_per_s: if row.wall_time_s > 0.0 {
                row.steps as f64 / row.wall_time_s
            } else {
                0.0
            },
            eval_episodes: row.episodes,
            mean_sum_rate: row.mean_sum_rate,
            std_sum_rate: row.std_sum_rate,
            mean_return: row.mean_return,
            mean_energy_j: row.mean_energy_j,
            mean_violations: row.mean_violations,
            population,
            kernel_path: row.kernel_path.clone(),
            recovered_from: Some(table),
            ..Summary::empty(config)
        }
    }
}

/// The kernel paths of a run's sittings, this one's included: those its summary records (a
/// resumed run without a summary: [`UNRECORDED`]) and this machine's. Where the summary lacks
/// this machine's path it is rewritten with it now, so a sitting killed before its own summary
/// is still named.
pub(super) fn note_kernel_path(run: &Opened) -> Result<String, ExpError> {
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

/// Evaluation, plots and summary at the end of a sitting.
#[allow(clippy::too_many_arguments)]
pub(super) fn finish(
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
        recovered_from: None,
    };
    RunDir::new(run_dir).write_summary(&summary)?;
    Ok(summary)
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
}
