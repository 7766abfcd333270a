//! Experiments on the aerial-RIS model: the library behind `cargo xtask train` and `eval`.
//!
//! A training run ([`train`]) resolves a [`RunConfig`] (algorithm, steps, seed, every
//! hyperparameter and the environment), trains in a run directory
//! `runs/{scheme}__{algo}__{seed}__{timestamp}/` and leaves there the resolved `config.toml`,
//! `metrics.csv` (one row per episode, flushed every episode), a checkpoint that
//! [`Start::Resume`] continues from, `eval_trajectory.csv`, `learning_curve.{png,svg}`,
//! `trajectory.{png,svg}` and `summary.json`. [`evaluate_run`] compares a trained policy with
//! the non-learning references on the same scenario and fading seeds.
//!
//! Main design decision: the command line only parses and displays; everything that produces
//! a file lives here, so tests and other front ends get the same results.
#![deny(missing_docs)]

mod agent;
mod budget;
mod config;
mod error;
mod eval;
pub mod figures;
mod memory;
pub mod plot;
mod policy_eval;
pub mod report;
mod rows;
mod run;
mod run_dir;
pub mod stats;
pub mod stopping;
mod tables;
#[cfg(test)]
mod testing {
    use crate::FigureId;
    use crate::rows::{FigureRow, SeedRow};
    use std::path::{Path, PathBuf};

    /// A fresh, empty folder `{temp}/{name}-{pid}` for one test, removed when the test passes
    /// (kept for a look when it fails).
    pub(crate) struct Scratch(PathBuf);

    impl std::ops::Deref for Scratch {
        type Target = Path;
        fn deref(&self) -> &Path {
            &self.0
        }
    }

    impl AsRef<Path> for Scratch {
        fn as_ref(&self) -> &Path {
            &self.0
        }
    }

    impl Drop for Scratch {
        fn drop(&mut self) {
            if !std::thread::panicking() {
                let _ = std::fs::remove_dir_all(&self.0);
            }
        }
    }

    /// A [`Scratch`] folder named `name` (whatever an earlier run left there is removed).
    pub(crate) fn scratch(name: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("a scratch folder in the temporary directory");
        Scratch(dir)
    }

    /// A `summary.json` in run directory `dir` (created): a smoke-sized run's, `finished` or
    /// interrupted.
    pub(crate) fn write_summary(dir: &Path, finished: bool) {
        let summary = format!(
            r#"{{"scheme":"proposed","algo":"sac-per","seed":1,"steps":600,"target_steps":600,"episodes":10,
            "finished":{finished},"wall_time_s":1.0,"steps_per_s":600.0,"eval_episodes":2,"eval_seed_base":1000,
            "mean_sum_rate":900.0,"std_sum_rate":1.0,"mean_return":900.0,"mean_energy_j":8000.0,"mean_violations":0.0}}"#
        );
        let run = crate::RunDir::new(dir);
        std::fs::create_dir_all(dir).expect("a run directory");
        std::fs::write(run.summary_file(), summary).expect("summary.json");
    }

    /// Figure `id`'s CSVs under `dir`: for each `(series, x, values, feasible)` a point (a
    /// reference where `values` holds one value) and, with more than one value, a seed row each.
    pub(crate) fn write_figure(dir: &Path, id: FigureId, rows: &[(&str, f64, &[f64], bool)]) {
        std::fs::create_dir_all(dir.join(id.as_str())).unwrap();
        let mut fig = Vec::new();
        let mut seeds = Vec::new();
        for &(series, x, values, feasible) in rows {
            let ci = crate::stats::mean_interval(values);
            fig.push(FigureRow {
                figure: id.to_string(),
                series: series.into(),
                x,
                mean_sum_rate: ci.estimate,
                ci_low: ci.low,
                ci_high: ci.high,
                seeds: if values.len() > 1 { values.len() } else { 0 },
                feasible,
                ..Default::default()
            });
            if values.len() > 1 {
                for (k, &v) in values.iter().enumerate() {
                    seeds.push(SeedRow {
                        figure: id.to_string(),
                        series: series.into(),
                        x,
                        seed: k as u64 + 1,
                        mean_sum_rate: v,
                        feasible,
                        ..Default::default()
                    });
                }
            }
        }
        crate::rows::write_rows(&crate::figures::figure_csv(dir, id), &fig).unwrap();
        crate::rows::write_rows(&crate::figures::seeds_csv(dir, id), &seeds).unwrap();
    }

    /// The 0.98× target's point (SAC-PER with searched phases and go-to-best) as figure `id`'s
    /// CSVs at `x`: the learned series' seeds `sac`, the reference's one value `gtb`.
    pub(crate) fn write_target_point(dir: &Path, id: FigureId, x: f64, sac: &[f64], gtb: f64) {
        let reference = crate::figures::Series::Reference(aris_env::references::Reference::GoToBest);
        let names = (crate::figures::SAC_PER.to_string(), reference.to_string());
        write_figure(dir, id, &[(&names.0, x, sac, true), (&names.1, x, &[gtb], true)]);
    }
}
pub mod tune;

pub use aris_rl::AnyAgent;
pub use budget::Budget;
pub use config::{
    Algo, EVAL_SEED_BASE, Hyperparameters, PAPER_STEPS, RECIPE_TOML, RunConfig, RunSettings, SELECTION_SEED_BASE,
    TUNED_TOML, TunedLine, feasible, tuned_line,
};
pub use error::ExpError;
pub use eval::{EvalReport, evaluate_run, export_policy};
pub use figures::{Figure, FigureId, FigureResult, emit_jobs, figure, run_figure};
pub use policy_eval::{evaluate_on_seeds, evaluate_policy};
pub use rows::{
    CurveRow, EvalPoint, FigureRow, MetricsRow, SeedEvalRow, SeedRow, TrajectoryRow, read_csv, read_rows, write_rows,
};
pub use run::{
    BestSummary, MAX_MEMBERS, Outcome, POPULATION_MAX_WIDTH, Progress, Start, Summary, max_members, read_evals,
    read_metrics, read_run_config, read_summary, train, train_many, train_to_end,
};
pub use run_dir::RunDir;
pub use tables::write_atomic;
