//! Runs kept over sittings (`--carry DIR`): each finished run's result files in a folder that
//! can be committed, taken back into `results/runs` by the next sitting; and the runs a
//! figure's committed tables record that no folder holds, rebuilt from those tables.

use super::cache::{finished, run_dir, run_key};
use super::points::{Figure, FigureKind, Source};
use super::runner::{evals_csv, seeds_csv};
use crate::config::RunConfig;
use crate::error::ExpError;
use crate::rows::{EvalPoint, SeedEvalRow, SeedRow, population_sizes, read_rows, write_rows};
use crate::run::Summary;
use crate::run_dir::RunDir;
use crate::tables::write_atomic;
use std::collections::BTreeMap;
use std::path::Path;

/// What [`carry_runs`] did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Carried {
    /// Runs taken back from the carry folder into `results/runs` (their directory was missing).
    pub restored: usize,
    /// Finished runs whose result files were written into the carry folder.
    pub saved: usize,
    /// Runs rebuilt in the carry folder from their figure's committed tables
    /// ([`recover_from_tables`]).
    pub recovered: usize,
}

/// Keeps the finished runs of `figs` in `carry`, a folder that can be committed, so that a
/// figure too big for one sitting on a machine whose run directories do not last is built over
/// several: first the runs a sweep's committed tables record that neither folder holds are
/// rebuilt there ([`recover_from_tables`]), and every run kept there whose directory under
/// `results/runs` is missing is copied back (`restore`); then every finished run of the figures has its
/// [`result_files`](RunDir::result_files) copied into `carry/{key}` (`save`). A restored run
/// has no checkpoints or metrics: figures reuse it like any finished run, and a convergence
/// figure, which plots every run's metrics, is refused.
pub fn carry_runs(figs: &[Figure], results: &Path, carry: &Path, restore: bool) -> Result<Carried, ExpError> {
    if let Some(f) = figs.iter().find(|f| f.kind == FigureKind::Convergence) {
        return Err(ExpError::Invalid {
            field: "--carry".into(),
            value: carry.display().to_string(),
            rule: format!(
                "keeps no metrics, which {} plots for every run: build it in one sitting",
                f.id
            ),
        });
    }
    let mut out = Carried::default();
    let copy = |from: &RunDir, to: &RunDir| -> Result<(), ExpError> {
        std::fs::create_dir_all(to.path()).map_err(|e| ExpError::io(to.path(), e))?;
        for (a, b) in from.result_files().iter().zip(to.result_files()) {
            if a.exists() {
                let bytes = std::fs::read(a).map_err(|e| ExpError::io(a, e))?;
                write_atomic(&b, &bytes)?;
            }
        }
        Ok(())
    };
    if restore {
        out.recovered = recover_from_tables(figs, results, carry)?;
    }
    if restore && carry.is_dir() {
        for entry in std::fs::read_dir(carry).map_err(|e| ExpError::io(carry, e))? {
            let kept = RunDir::new(entry.map_err(|e| ExpError::io(carry, e))?.path());
            let target = RunDir::new(results.join("runs").join(kept.path().file_name().unwrap_or_default()));
            if finished(kept.path()) && !target.path().exists() {
                copy(&kept, &target)?;
                out.restored += 1;
            }
        }
    }
    if !restore {
        let mut seen = std::collections::BTreeSet::new();
        for c in figs.iter().flat_map(|f| &f.points).filter_map(|p| match &p.source {
            Source::Runs(configs) => Some(configs),
            _ => None,
        }) {
            for config in c {
                let dir = run_dir(results, config);
                let key = dir.file_name().unwrap_or_default().to_owned();
                if finished(&dir) && seen.insert(key.clone()) {
                    copy(&RunDir::new(&dir), &RunDir::new(carry.join(key)))?;
                    out.saved += 1;
                }
            }
        }
    }
    Ok(out)
}

/// The runs of the sweeps among `figs` that their committed tables (`{id}_seeds.csv`,
/// `{id}_evals.csv` under `results`) record but that neither `results/runs` nor `carry` holds
/// finished (trained where the run directories did not outlast the sitting, before `--carry`
/// kept them), rebuilt in `carry/{key}`: the configuration the figure gives the run (whose key
/// the table's row names), a summary whose evaluation is the row's (marked
/// [`recovered_from`](Summary::recovered_from) the table) and the periodic evaluations the
/// evaluations table keeps. A figure built from them gives the same seed and evaluation rows
/// as the tables; what the tables do not keep (training episodes, the final policy's
/// evaluation apart from the chosen one, each evaluation's episode count and spread) is 0.
/// The trajectories and convergence figures need what no table keeps, so only sweeps are
/// read. Returns how many runs were rebuilt.
pub fn recover_from_tables(figs: &[Figure], results: &Path, carry: &Path) -> Result<usize, ExpError> {
    let mut recovered = 0;
    for fig in figs {
        let recorded = recorded_runs(fig, results);
        if recorded.is_empty() {
            continue;
        }
        let table = seeds_csv(results, fig.id);
        let from = table.strip_prefix(results).unwrap_or(&table).display().to_string();
        let evals: Vec<SeedEvalRow> = read_rows(&evals_csv(results, fig.id)).unwrap_or_default();
        let members = population_sizes(recorded.iter().map(|(_, row)| row.wall_time_s));
        for (config, row) in &recorded {
            let kept = RunDir::new(carry.join(run_key(config)));
            if finished(&run_dir(results, config)) || finished(kept.path()) {
                continue;
            }
            std::fs::create_dir_all(kept.path()).map_err(|e| ExpError::io(kept.path(), e))?;
            kept.write_config(config)?;
            let population = members[&row.wall_time_s.to_bits()];
            kept.write_summary(&Summary::from_seed_row(config, row, population, from.clone()))?;
            let points: Vec<EvalPoint> = evals
                .iter()
                .filter(|e| e.series == row.series && e.x == row.x && e.seed == row.seed)
                .map(|e| EvalPoint {
                    step: e.step,
                    mean_return: e.mean_return,
                    mean_sum_rate: e.mean_sum_rate,
                    mean_violations: e.mean_violations,
                    mean_energy_j: e.mean_energy_j,
                    ..EvalPoint::default()
                })
                .collect();
            write_rows(&kept.evals_file(), &points)?;
            recovered += 1;
        }
    }
    Ok(recovered)
}

/// The runs of `fig` (a sweep; none for another kind) that its committed seed table under
/// `results` records, each with its row (the row naming the run's key), in the figure's order.
pub(crate) fn recorded_runs<'f>(fig: &'f Figure, results: &Path) -> Vec<(&'f RunConfig, SeedRow)> {
    if fig.kind != FigureKind::Sweep {
        return Vec::new();
    }
    let Ok(seeds) = read_rows::<SeedRow>(&seeds_csv(results, fig.id)) else {
        return Vec::new();
    };
    let by_source: BTreeMap<&str, &SeedRow> = seeds.iter().map(|r| (r.source.as_str(), r)).collect();
    let mut out = Vec::new();
    for p in &fig.points {
        if let Source::Runs(configs) = &p.source {
            for c in configs {
                if let Some(&row) = by_source.get(format!("runs/{}", run_key(c)).as_str()) {
                    out.push((c, row.clone()));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::budget::Budget;
    use crate::figures::{FigureId, figure, missing_runs};

    /// A finished run's result files go into the carry folder and come back into a results folder
    /// that lost its runs, where the figure then finds them finished; a convergence figure, which
    /// would need the metrics, is refused.
    #[test]
    fn carried_runs_come_back_finished() {
        let results = crate::testing::scratch("aris-carry-results");
        let carry = crate::testing::scratch("aris-carry-kept");
        let fig = figure(FigureId::Fig6, Budget::Smoke).unwrap();
        let missing = missing_runs(&fig, &results);
        let (dir, config) = missing[0].clone();
        // One run finished, one interrupted (not kept).
        let run = RunDir::new(&dir);
        crate::testing::write_summary(&dir, true);
        run.write_config(&config).unwrap();
        let evals = [crate::rows::EvalPoint {
            step: 600,
            ..Default::default()
        }];
        write_rows(&run.evals_file(), &evals).unwrap();
        std::fs::write(run.best_checkpoint_file(), [0u8; 64]).unwrap();
        let (other, other_config) = missing[1].clone();
        crate::testing::write_summary(&other, false);
        RunDir::new(&other).write_config(&other_config).unwrap();

        let saved = carry_runs(std::slice::from_ref(&fig), &results, &carry, false).unwrap();
        assert_eq!(
            saved,
            Carried {
                restored: 0,
                saved: 1,
                recovered: 0
            }
        );
        let kept = RunDir::new(carry.join(run_key(&config)));
        assert!(kept.config_file().exists() && kept.summary_file().exists() && kept.evals_file().exists());
        assert!(!kept.best_checkpoint_file().exists(), "no checkpoints are carried");
        assert!(
            !carry.join(run_key(&other_config)).exists(),
            "an unfinished run is not carried"
        );

        std::fs::remove_dir_all(results.join("runs")).unwrap();
        assert_eq!(missing_runs(&fig, &results).len(), missing.len());
        let back = carry_runs(std::slice::from_ref(&fig), &results, &carry, true).unwrap();
        assert_eq!(
            back,
            Carried {
                restored: 1,
                saved: 0,
                recovered: 0
            }
        );
        assert_eq!(missing_runs(&fig, &results).len(), missing.len() - 1);
        assert!(finished(&dir));
        assert_eq!(RunDir::new(&dir).read_evals().unwrap()[0].step, 600);
        // A second restore leaves the run it finds in place.
        let again = carry_runs(std::slice::from_ref(&fig), &results, &carry, true).unwrap();
        assert_eq!(again.restored, 0);

        let fig4a = figure(FigureId::Fig4a, Budget::Smoke).unwrap();
        let e = carry_runs(&[fig4a], &results, &carry, true).unwrap_err().to_string();
        assert!(e.contains("--carry") && e.contains("fig4a"), "{e}");
    }

    /// A sweep's runs that only its committed tables record come back from them: a figure built
    /// from the rebuilt runs gives the tables' seed and evaluation rows; a run a folder holds, or
    /// one of another configuration than the figure's, is left alone.
    #[test]
    fn runs_only_the_tables_record_are_rebuilt_from_them() {
        let results = crate::testing::scratch("aris-recover-results");
        let carry = crate::testing::scratch("aris-recover-kept");
        let fig = figure(FigureId::Fig6, Budget::Smoke).unwrap();
        assert_eq!(fig.kind, FigureKind::Sweep);
        let point = fig.points.iter().find(|p| matches!(p.source, Source::Runs(_))).unwrap();
        let Source::Runs(configs) = &point.source else {
            unreachable!()
        };
        // Two seeds trained together (one wall time), as a build would have committed them.
        let row = |c: &crate::config::RunConfig, rate: f64| SeedRow {
            figure: fig.id.to_string(),
            series: point.series.to_string(),
            x: point.x,
            seed: c.run.seed,
            mean_sum_rate: rate,
            std_sum_rate: 3.0,
            episodes: 2,
            mean_return: rate - 1.0,
            mean_energy_j: 8000.0,
            mean_violations: 0.0,
            feasible: true,
            steps: c.run.steps,
            wall_time_s: 42.5,
            source: format!("runs/{}", run_key(c)),
            kernel_path: "x86-64-v3".into(),
        };
        let rows = vec![row(&configs[0], 900.0), row(&configs[1], 910.0)];
        let eval = |c: &crate::config::RunConfig, step: u64| SeedEvalRow {
            figure: fig.id.to_string(),
            series: point.series.to_string(),
            x: point.x,
            seed: c.run.seed,
            step,
            mean_return: step as f64,
            mean_sum_rate: step as f64 + 1.0,
            mean_violations: 0.0,
            mean_energy_j: 8100.0,
            feasible: true,
        };
        let evals = vec![eval(&configs[0], 300), eval(&configs[0], 600), eval(&configs[1], 600)];
        std::fs::create_dir_all(results.join(fig.id.as_str())).unwrap();
        write_rows(&seeds_csv(&results, fig.id), &rows).unwrap();
        write_rows(&evals_csv(&results, fig.id), &evals).unwrap();
        // The second seed's run is kept finished in the carry folder already.
        crate::testing::write_summary(&carry.join(run_key(&configs[1])), true);

        // `--plan --carry` counts both as there (the one rebuilt, the one kept).
        let speeds = crate::figures::plan::Speeds {
            quick_seed_step_s: 1e-3,
            paper_seed_step_s: 1e-2,
            search_extra_s: 1e-3,
            search_m16_factor: 1.0,
        };
        let runs = |carry: Option<&Path>| {
            let past = crate::figures::plan::PastCosts::default();
            crate::figures::plan::plan(std::slice::from_ref(&fig), &results, carry, &speeds, &past)[0].runs
        };
        assert_eq!(runs(None) - runs(Some(&carry)), 2);

        let back = carry_runs(std::slice::from_ref(&fig), &results, &carry, true).unwrap();
        assert_eq!(back.recovered, 1, "{back:?}");
        assert_eq!(back.restored, 2, "the rebuilt run and the kept one come back");
        let dir = run_dir(&results, &configs[0]);
        let summary = RunDir::new(&dir).read_summary().unwrap();
        assert_eq!(summary.recovered_from.as_deref(), Some("fig6/fig6_seeds.csv"));
        assert_eq!(summary.population, 2);
        let rebuilt = super::super::runner::seed_row(fig.id, &point.series, point.x, &configs[0], summary);
        assert_eq!(rebuilt, rows[0], "the figure's seed row comes out as committed");
        let steps: Vec<u64> = RunDir::new(&dir).read_evals().unwrap().iter().map(|e| e.step).collect();
        assert_eq!(steps, [300, 600], "its own periodic evaluations only");
        assert_eq!(crate::run::read_run_config(&dir).unwrap().keyed(), configs[0].keyed());
        // Nothing more to rebuild the second time.
        let again = carry_runs(std::slice::from_ref(&fig), &results, &carry, true).unwrap();
        assert_eq!(again.recovered, 0);
    }
}
