//! Building a figure: train the runs it is missing (several at once), evaluate its points,
//! write `results/{id}/{id}.csv` and draw it.

use super::cache::{missing_runs, population_jobs, reference_evaluation, run_dir, run_key};
use super::points::{Figure, FigureId, FigureKind, Series, Source};
use crate::budget::Budget;
use crate::config::RunConfig;
use crate::error::ExpError;
use crate::plot;
use crate::rows::{CurveRow, FigureRow, SeedEvalRow, SeedRow, TrajectoryRow, read_rows, write_rows};
use crate::run::{Start, Summary, train_many};
use crate::run_dir::RunDir;
use crate::stats;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

/// A figure's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureResult {
    /// `results/{id}/{id}.csv`.
    pub csv: PathBuf,
    /// `results/{id}/{id}.png` (and `.svg`).
    pub png: PathBuf,
    /// Runs trained by this call.
    pub trained: usize,
    /// Runs reused from earlier calls.
    pub reused: usize,
}

/// Trains what `fig` needs (`jobs` runs at a time; none if `collect_only`), evaluates the
/// references, and writes the figure's CSV and plot. `stop` ends training at the next episode
/// end (the runs keep their checkpoints and continue on the next call).
pub fn run_figure(
    fig: &Figure,
    budget: Budget,
    results: &Path,
    jobs: usize,
    collect_only: bool,
    stop: &AtomicBool,
    log: &(dyn Fn(&str) + Sync),
) -> Result<FigureResult, ExpError> {
    let missing = missing_runs(fig, results);
    let total_runs = fig
        .points
        .iter()
        .flat_map(|p| match &p.source {
            Source::Runs(configs) => configs.iter().map(|c| run_dir(results, c)).collect(),
            Source::Reference(..) => Vec::new(),
        })
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    if collect_only && !missing.is_empty() {
        let names: Vec<String> = missing.iter().map(|(d, _)| d.display().to_string()).collect();
        return Err(ExpError::Io {
            path: names.join(", "),
            message: format!(
                "{} run(s) of {} have not finished; run the emitted jobs first",
                missing.len(),
                fig.id
            ),
        });
    }
    let trained = missing.len();
    if !missing.is_empty() {
        train_missing(fig, missing, jobs, stop, log)?;
    }
    let out_dir = results.join(fig.id.as_str());
    std::fs::create_dir_all(&out_dir).map_err(|e| ExpError::io(&out_dir, e))?;
    let (rows, seed_rows, eval_rows) = evaluate_points(fig, budget, results, log)?;
    if let Some(note) = kernel_note(fig.id, &seed_rows, aris_rl::kernel_path()) {
        log(&note);
    }
    let csv = figure_csv(results, fig.id);
    write_rows(&csv, &rows)?;
    write_rows(&seeds_csv(results, fig.id), &seed_rows)?;
    write_rows(&evals_csv(results, fig.id), &eval_rows)?;
    if budget == Budget::Paper {
        export_policies(results, fig.id, &seed_rows)?;
    }
    let stem = out_dir.join(fig.id.as_str());
    let title = format!("{} — {} ({} budget)", fig.id, fig.title, budget.name());
    plot_figure(fig, results, &rows, &seed_rows, &title, &stem)?;
    Ok(FigureResult {
        csv,
        png: stem.with_extension("png"),
        trained,
        reused: total_runs - trained,
    })
}

/// Trains a figure's missing runs, a point's seeds as one population job, `jobs` jobs at once.
fn train_missing(
    fig: &Figure,
    missing: Vec<(PathBuf, RunConfig)>,
    jobs: usize,
    stop: &AtomicBool,
    log: &(dyn Fn(&str) + Sync),
) -> Result<(), ExpError> {
    let trained = missing.len();
    log(&format!(
        "{}: training {} run(s) with {} job(s)",
        fig.id,
        trained,
        jobs.max(1)
    ));
    // A point's seeds train as one population job (member i computes what the single run
    // of seed i computes, so the grouping changes no result).
    let groups = population_jobs(missing);
    log(&format!("{}: {} population job(s)", fig.id, groups.len()));
    let queue = Mutex::new(groups.into_iter().enumerate());
    let errors: Mutex<Vec<ExpError>> = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1) {
            scope.spawn(|| {
                loop {
                    let next = queue.lock().expect("queue lock").next();
                    let Some((_, group)) = next else { break };
                    if stop.load(Ordering::SeqCst) {
                        break;
                    }
                    let seeds: Vec<String> = group.iter().map(|(_, c)| c.run.seed.to_string()).collect();
                    log(&format!("  {} (seeds {})", group[0].0.display(), seeds.join(",")));
                    let starts = group
                        .into_iter()
                        .map(|(dir, config)| Start::At {
                            config: Box::new(config),
                            run_dir: dir,
                        })
                        .collect();
                    if let Err(e) = train_many(starts, stop, &mut |_, _| {}) {
                        errors.lock().expect("error lock").push(e);
                    }
                }
            });
        }
    });
    if let Some(e) = errors.into_inner().expect("error lock").into_iter().next() {
        return Err(e);
    }
    if stop.load(Ordering::SeqCst) {
        return Err(ExpError::Mismatch(format!(
            "{}: stopped; finished runs are kept and the next call continues",
            fig.id
        )));
    }
    Ok(())
}

/// The figure's plot, and for a convergence figure its learning curves (`{id}_curves.csv`).
fn plot_figure(
    fig: &Figure,
    results: &Path,
    rows: &[FigureRow],
    seed_rows: &[SeedRow],
    title: &str,
    stem: &Path,
) -> Result<(), ExpError> {
    match fig.kind {
        FigureKind::Sweep => plot::sweep(rows, title, fig.x_label, stem)?,
        FigureKind::Convergence => {
            let mut curves = Vec::new();
            let mut curve_rows = Vec::new();
            for r in seed_rows {
                let m = RunDir::new(results.join(&r.source)).read_metrics()?;
                let returns: Vec<f64> = m.iter().map(|x| x.episode_return).collect();
                let smoothed = plot::smooth(&returns, 20);
                for (i, (row, v)) in m.iter().zip(&smoothed).enumerate() {
                    if i % 10 == 9 || i + 1 == m.len() {
                        curve_rows.push(CurveRow {
                            figure: fig.id.to_string(),
                            series: r.series.clone(),
                            seed: r.seed,
                            episode: row.episode,
                            step: row.step,
                            smoothed_return: *v,
                        });
                    }
                }
                curves.push((r.series.clone(), m));
            }
            write_rows(&curves_csv(results, fig.id), &curve_rows)?;
            plot::convergence(&curves, title, stem)?;
        }
        FigureKind::Trajectories => {
            // Each point's first seed's flight.
            let mut flights = Vec::new();
            for (p, r) in fig.points.iter().zip(rows) {
                if let Source::Runs(configs) = &p.source {
                    let slots: Vec<TrajectoryRow> =
                        read_rows(&RunDir::new(results.join(&r.source)).eval_trajectory_file())?;
                    flights.push(plot::Flight {
                        series: r.series.clone(),
                        slots,
                        config: configs[0].clone(),
                    });
                }
            }
            plot::flights(&flights, title, stem)?;
        }
    }
    Ok(())
}

/// The feasibility rule, at home beside the run configuration it reads (training's choice of
/// `best.ckpt` uses it too).
pub use crate::config::feasible;

/// A figure's rows, its seeds' rows and their periodic evaluations.
type Evaluated = (Vec<FigureRow>, Vec<SeedRow>, Vec<SeedEvalRow>);

/// The seed-table row of the run of `config` whose summary is `s`: the evaluation of the
/// policy `cargo xtask eval` evaluates, `best.ckpt` where the run kept one (chosen on the
/// selection seeds, never on the evaluation seeds), else the last.
pub fn seed_row(id: FigureId, series: &Series, x: f64, config: &RunConfig, s: Summary) -> SeedRow {
    let (mean_sum_rate, std_sum_rate, mean_return, mean_energy_j, mean_violations) = match &s.best {
        Some(b) => (
            b.mean_sum_rate,
            b.std_sum_rate,
            b.mean_return,
            b.mean_energy_j,
            b.mean_violations,
        ),
        None => (
            s.mean_sum_rate,
            s.std_sum_rate,
            s.mean_return,
            s.mean_energy_j,
            s.mean_violations,
        ),
    };
    SeedRow {
        figure: id.to_string(),
        series: series.to_string(),
        x,
        seed: config.run.seed,
        mean_sum_rate,
        std_sum_rate,
        episodes: s.eval_episodes,
        mean_return,
        mean_energy_j,
        mean_violations,
        feasible: feasible(mean_violations, mean_energy_j, config),
        steps: s.steps,
        wall_time_s: s.wall_time_s,
        source: format!("runs/{}", run_key(config)),
        kernel_path: s.kernel_path,
    }
}

/// The seed rows of finished run directories `dirs` of one learned point of `fig` (the series
/// named `series` at `x`), without training or evaluating anything: runs a user trained of a
/// figure's point, on another machine or with other seeds, to set beside its committed seed
/// table. A directory that holds a run of another configuration (its seed and the update
/// path aside), or an unfinished one, is refused.
pub fn seed_rows_of_runs(fig: &Figure, series: &str, x: f64, dirs: &[PathBuf]) -> Result<Vec<SeedRow>, ExpError> {
    let point = fig
        .points
        .iter()
        .find(|p| p.series.to_string() == series && p.x == x)
        .ok_or_else(|| ExpError::Invalid {
            field: "series".into(),
            value: format!("{series} at x = {x}"),
            rule: format!("must be a point of {}", fig.id),
        })?;
    let Source::Runs(configs) = &point.source else {
        return Err(ExpError::Invalid {
            field: "series".into(),
            value: series.into(),
            rule: "must be a learned series (a reference has no runs)".into(),
        });
    };
    let mut out = Vec::new();
    for dir in dirs {
        let config = crate::run::read_run_config(dir)?;
        let mut want = configs[0].clone();
        // What a rerun varies: the seed, and the learners' update path (the paths compared).
        want.run.seed = config.run.seed;
        want.sac.update = config.sac.update;
        want.ddpg.update = config.ddpg.update;
        if config.keyed() != want.keyed() {
            return Err(ExpError::io(
                dir,
                format!("holds a run of another configuration than {}'s {series}", fig.id),
            ));
        }
        let summary = RunDir::new(dir).read_summary().ok().filter(|s| s.finished);
        let Some(summary) = summary else {
            return Err(ExpError::io(dir, "has not finished training"));
        };
        out.push(seed_row(fig.id, &point.series, x, &config, summary));
    }
    out.sort_by_key(|r| r.seed);
    Ok(out)
}

/// The figure's rows, its seeds' rows and their periodic evaluations: each run's evaluation
/// from its summary, each reference evaluated (or read from its cache).
fn evaluate_points(
    fig: &Figure,
    budget: Budget,
    results: &Path,
    log: &(dyn Fn(&str) + Sync),
) -> Result<Evaluated, ExpError> {
    let mut rows = Vec::new();
    let mut seed_rows = Vec::new();
    let mut eval_rows = Vec::new();
    for p in &fig.points {
        let row = match &p.source {
            Source::Runs(configs) => {
                let first = seed_rows.len();
                for c in configs {
                    let dir = run_dir(results, c);
                    let summary = RunDir::new(&dir).read_summary()?;
                    seed_rows.push(seed_row(fig.id, &p.series, p.x, c, summary));
                    for e in RunDir::new(&dir).read_evals()? {
                        eval_rows.push(SeedEvalRow {
                            figure: fig.id.to_string(),
                            series: p.series.to_string(),
                            x: p.x,
                            seed: c.run.seed,
                            step: e.step,
                            mean_return: e.mean_return,
                            mean_sum_rate: e.mean_sum_rate,
                            mean_violations: e.mean_violations,
                            mean_energy_j: e.mean_energy_j,
                            feasible: feasible(e.mean_violations, e.mean_energy_j, c),
                        });
                    }
                }
                let seeds = &seed_rows[first..];
                let of = |f: fn(&SeedRow) -> f64| stats::mean(&seeds.iter().map(f).collect::<Vec<_>>());
                let rates: Vec<f64> = seeds.iter().map(|r| r.mean_sum_rate).collect();
                let ci = stats::mean_interval(&rates);
                let feasible_seeds = seeds.iter().filter(|r| r.feasible).count();
                FigureRow {
                    figure: fig.id.to_string(),
                    series: p.series.to_string(),
                    x: p.x,
                    mean_sum_rate: ci.estimate,
                    ci_low: ci.low,
                    ci_high: ci.high,
                    seeds: seeds.len(),
                    feasible: feasible_seeds == seeds.len(),
                    feasible_seeds,
                    episodes: seeds[0].episodes,
                    mean_return: of(|r| r.mean_return),
                    mean_energy_j: of(|r| r.mean_energy_j),
                    mean_violations: of(|r| r.mean_violations),
                    steps: seeds[0].steps,
                    source: seeds[0].source.clone(),
                }
            }
            Source::Reference(r, c) => {
                log(&format!("  {}: {} at x = {}", fig.id, p.series, p.x));
                let e = reference_evaluation(results, *r, c, &budget.cem())?;
                let ok = feasible(e.mean_violations, e.mean_energy_j, c);
                FigureRow {
                    figure: fig.id.to_string(),
                    series: p.series.to_string(),
                    x: p.x,
                    mean_sum_rate: e.mean_sum_rate,
                    ci_low: e.mean_sum_rate,
                    ci_high: e.mean_sum_rate,
                    seeds: 0,
                    feasible: ok,
                    feasible_seeds: 0,
                    episodes: e.episodes,
                    mean_return: e.mean_return,
                    mean_energy_j: e.mean_energy_j,
                    mean_violations: e.mean_violations,
                    steps: 0,
                    source: r.id().into(),
                }
            }
        };
        rows.push(row);
    }
    Ok((rows, seed_rows, eval_rows))
}

/// Reads a figure's CSV back (columns by name).
pub fn read_figure_csv(path: &Path) -> Result<Vec<FigureRow>, ExpError> {
    read_rows(path)
}

/// `results/{id}/{id}.csv`.
pub fn figure_csv(results: &Path, id: FigureId) -> PathBuf {
    results.join(id.as_str()).join(format!("{id}.csv"))
}

/// `results/{id}/{id}_curves.csv`: the seeds' learning curves of a convergence figure.
pub fn curves_csv(results: &Path, id: FigureId) -> PathBuf {
    results.join(id.as_str()).join(format!("{id}_curves.csv"))
}

/// `results/{id}/{id}_seeds.csv`: one row per training seed of every learned point.
pub fn seeds_csv(results: &Path, id: FigureId) -> PathBuf {
    results.join(id.as_str()).join(format!("{id}_seeds.csv"))
}

/// `results/{id}/{id}_evals.csv`: every periodic evaluation of every training seed of a learned
/// point (on the selection seeds).
pub fn evals_csv(results: &Path, id: FigureId) -> PathBuf {
    results.join(id.as_str()).join(format!("{id}_evals.csv"))
}

/// `results/{id}/policies`: where a paper-budget figure's policies are committed.
pub fn policies_dir(results: &Path, id: FigureId) -> PathBuf {
    results.join(id.as_str()).join("policies")
}

/// A note when a figure's runs trained on another kernel path than `here` (or on one not
/// recorded): how many runs took each path. `None` when every run took `here`.
pub fn kernel_note(id: FigureId, seeds: &[SeedRow], here: &str) -> Option<String> {
    let mut counts: Vec<(&str, usize)> = Vec::new();
    for s in seeds {
        match counts.iter_mut().find(|(p, _)| *p == s.kernel_path) {
            Some((_, n)) => *n += 1,
            None => counts.push((&s.kernel_path, 1)),
        }
    }
    if counts.iter().all(|(p, _)| *p == here) {
        return None;
    }
    let paths: Vec<String> = counts.iter().map(|(p, n)| format!("{p} ({n} runs)")).collect();
    Some(format!(
        "{id}: note: its runs trained on kernel path {}, and this machine takes {here}. A run \
         retrained here gives other bits of the same distribution (docs/figures.md says what \
         reproduces where)",
        paths.join(", ")
    ))
}

/// Writes the policy of every training seed in `seeds` (its `best.ckpt`, the policy the figure
/// evaluates) as the policy directory `results/{id}/policies/{key}`, where the seed row's
/// `source` is `runs/{key}`: the run's `config.toml`, its `summary.json` and its actor alone, a few hundred KB at the
/// paper's networks, which `cargo xtask eval` evaluates beside the references in seconds. The
/// folder is rewritten whole, so no policy of an earlier build stays. Paper-budget figures do
/// this when they are built.
pub fn export_policies(results: &Path, id: FigureId, seeds: &[SeedRow]) -> Result<(), ExpError> {
    let dir = policies_dir(results, id);
    if dir.exists() {
        std::fs::remove_dir_all(&dir).map_err(|e| ExpError::io(&dir, e))?;
    }
    for s in seeds {
        let key = s.source.strip_prefix("runs/").unwrap_or(&s.source);
        crate::eval::export_policy(&results.join(&s.source), &dir.join(key), false)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_note_names_the_paths_that_differ_from_this_machines() {
        let row = |path: &str| SeedRow {
            kernel_path: path.into(),
            ..SeedRow::default()
        };
        let same = [row("x86-64-v3"), row("x86-64-v3")];
        assert_eq!(kernel_note(FigureId::Fig4a, &same, "x86-64-v3"), None);
        let mixed = [row("x86-64-v4"), row("unrecorded"), row("x86-64-v4")];
        let note = kernel_note(FigureId::Fig4a, &mixed, "x86-64-v3").unwrap();
        assert!(
            note.starts_with("fig4a: note: its runs trained on kernel path x86-64-v4 (2 runs), unrecorded (1 runs), and this machine takes x86-64-v3"),
            "{note}"
        );
        assert_eq!(
            kernel_note(FigureId::Fig4a, &[], "x86-64-v3"),
            None,
            "a figure of references only"
        );
    }
}
