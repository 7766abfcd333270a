//! The paper's figures as sets of independent training runs and reference evaluations.
//!
//! A figure is a list of points; each point is either a training run (a [`RunConfig`], whose
//! directory `results/runs/{key}` is named by a hash of its resolved configuration, so a run
//! is trained once and reused by every figure and every later call that needs it) or a
//! non-learning reference evaluated on the same scenario and fading seeds. [`run_figure`]
//! trains what is missing (several runs at once with `jobs > 1`), evaluates, and writes
//! `results/{id}/{id}.csv` and `{id}.png`/`.svg`; [`emit_jobs`] writes one self-contained
//! command per missing run instead, and [`collect`] builds the figure from the run
//! directories those commands leave.

use crate::config::{Budget, RunConfig};
use crate::error::ExpError;
use crate::eval::eval_seeds;
use crate::plot;
use crate::run::{SUMMARY, Start, read_metrics, read_summary, train};
use crate::tables::{num, read_csv, write_atomic};
use aris_env::references::{CemOptions, GoToBest, GoToBestOptions, Hover, OpenLoop, evaluate, plan_cem};
use aris_env::{ArisEnv, EnvPhase, PhaseMode, PhaseSearch};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

/// The training effort of a figure's runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FigureBudget {
    /// For tests: 600 steps, 32×32 networks, 2 evaluation episodes, a one-iteration planner.
    Smoke,
    /// Every figure within two hours here: the `smoke` training budget of `cargo xtask train`
    /// (30 000 steps, 64×64, batch 64), 5 evaluation episodes, the default planner.
    Quick,
    /// The paper's: 150 000 steps per run (400 000 for two ARIS), 256×256, batch 256,
    /// 10 evaluation episodes.
    Paper,
}

impl std::str::FromStr for FigureBudget {
    type Err = ExpError;
    fn from_str(s: &str) -> Result<Self, ExpError> {
        match s {
            "smoke" => Ok(FigureBudget::Smoke),
            "quick" => Ok(FigureBudget::Quick),
            "paper" => Ok(FigureBudget::Paper),
            _ => Err(ExpError::Invalid {
                field: "--budget".into(),
                value: s.into(),
                rule: "must be smoke, quick or paper".into(),
            }),
        }
    }
}

impl FigureBudget {
    /// The name used in paths and reports.
    pub fn name(self) -> &'static str {
        match self {
            FigureBudget::Smoke => "smoke",
            FigureBudget::Quick => "quick",
            FigureBudget::Paper => "paper",
        }
    }

    /// The base configuration of every run at this budget.
    pub fn base(self) -> RunConfig {
        match self {
            FigureBudget::Paper => RunConfig::with_budget(Budget::Paper),
            FigureBudget::Quick => RunConfig::with_budget(Budget::Smoke),
            FigureBudget::Smoke => {
                let mut c = RunConfig::with_budget(Budget::Smoke);
                c.run.steps = 600;
                c.run.eval_episodes = 2;
                c.run.checkpoint_every_episodes = 10;
                c.sac.hidden = vec![32, 32];
                c.sac.batch_size = 32;
                c.sac.learning_starts = 200;
                c.ppo.hidden = vec![32, 32];
                c.ppo.n_steps = 300;
                c.ppo.batch_size = 60;
                c.ddpg.hidden = vec![32, 32];
                c.ddpg.batch_size = 32;
                c.ddpg.learning_starts = 200;
                c
            }
        }
    }

    fn cem(self) -> CemOptions {
        match self {
            FigureBudget::Smoke => CemOptions {
                iterations: 1,
                population: 8,
                elites: 2,
                ..CemOptions::default()
            },
            _ => CemOptions::default(),
        }
    }
}

/// What a figure draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FigureKind {
    /// Episode return against steps, one curve per run.
    Convergence,
    /// Evaluated sum-rate (mean ± std) against a swept parameter, one line per series.
    Sweep,
    /// Evaluation flights over the region.
    Trajectories,
}

/// The non-learning references a sweep can include.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reference {
    /// Stays level at the start point, phases of action 0.
    Hover,
    /// Grid-searched best hover point, phase-optimized.
    GoToBest,
    /// The CEM plan, phase-optimized.
    Planned,
}

/// Where a point's numbers come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// A training run.
    Run(Box<RunConfig>),
    /// A reference on a run configuration's environment.
    Reference(Reference, Box<RunConfig>),
}

/// One point of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The curve or line it belongs to.
    pub series: String,
    /// The swept value (0 for convergence and trajectory figures).
    pub x: f64,
    /// Its source.
    pub source: Source,
}

/// A figure: what to compute and how to draw it.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// `fig4a`, ...
    pub id: &'static str,
    /// The paper's caption, shortened.
    pub title: String,
    /// What it draws.
    pub kind: FigureKind,
    /// The swept quantity with its unit (sweeps).
    pub x_label: &'static str,
    /// Its points.
    pub points: Vec<Point>,
}

/// Every figure id, in the paper's order.
pub const FIGURES: [&str; 14] = [
    "fig4a", "fig4b", "fig4c", "fig5", "fig6", "fig7a", "fig7b", "fig8", "fig9", "fig10", "fig10b", "fig11", "fig11b",
    "fig12",
];

fn with(base: &RunConfig, sets: &[String]) -> Result<RunConfig, ExpError> {
    RunConfig::resolve(base, None, sets)
}

fn sets(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// The definition of figure `id` at `budget`.
pub fn figure(id: &str, budget: FigureBudget) -> Result<Figure, ExpError> {
    let base = budget.base();
    let run = |extra: &[&str]| -> Result<Source, ExpError> { Ok(Source::Run(Box::new(with(&base, &sets(extra))?))) };
    let reference = |r: Reference, extra: &[&str]| -> Result<Source, ExpError> {
        Ok(Source::Reference(r, Box::new(with(&base, &sets(extra))?)))
    };
    let point = |series: &str, x: f64, source: Source| Point {
        series: series.into(),
        x,
        source,
    };
    // The schemes a sweep compares: the paper's lines, then the references.
    let sweep = |field: &str, values: &[f64], fixed: &[&str], with_refs: bool| -> Result<Vec<Point>, ExpError> {
        let mut pts = Vec::new();
        for &v in values {
            let value = if field.ends_with("_w") || field.ends_with("_m") || field.ends_with("_j") {
                format!("{field}={v:?}")
            } else {
                format!("{field}={}", v as i64)
            };
            let mut extra: Vec<&str> = fixed.to_vec();
            extra.push(&value);
            pts.push(point("SAC-PER / proposed", v, run(&extra)?));
            let mut ppo = extra.clone();
            ppo.push("run.algo=\"ppo\"");
            pts.push(point("PPO / proposed", v, run(&ppo)?));
            let mut rp = extra.clone();
            rp.push("scheme.name=\"random-phase\"");
            pts.push(point("SAC-PER / random phase", v, run(&rp)?));
            let mut fx = extra.clone();
            fx.push("scheme.name=\"fixed\"");
            pts.push(point("SAC-PER / fixed RIS", v, run(&fx)?));
            if with_refs {
                pts.push(point("hover (reference)", v, reference(Reference::Hover, &extra)?));
                pts.push(point(
                    "go-to-best (reference)",
                    v,
                    reference(Reference::GoToBest, &extra)?,
                ));
                pts.push(point("planned (reference)", v, reference(Reference::Planned, &extra)?));
            }
        }
        Ok(pts)
    };
    let steps_400k = format!(
        "run.steps={}",
        if budget == FigureBudget::Paper {
            400_000
        } else {
            base.run.steps
        }
    );
    let fig = match id {
        "fig4a" => Figure {
            id: "fig4a",
            title: "Convergence of SAC-PER, SAC, PPO and DDPG".into(),
            kind: FigureKind::Convergence,
            x_label: "",
            points: ["sac-per", "sac", "ppo", "ddpg"]
                .iter()
                .map(|a| Ok(point(&a.to_uppercase(), 0.0, run(&[&format!("run.algo=\"{a}\"")])?)))
                .collect::<Result<_, ExpError>>()?,
        },
        "fig4b" => Figure {
            id: "fig4b",
            title: "SAC-PER at learning rates 1e-4, 1e-3, 1e-2".into(),
            kind: FigureKind::Convergence,
            x_label: "",
            points: ["1e-4", "1e-3", "1e-2"]
                .iter()
                .map(|lr| {
                    let s = [
                        format!("sac.lr_actor={lr}"),
                        format!("sac.lr_critic={lr}"),
                        format!("sac.lr_alpha={lr}"),
                    ];
                    let s: Vec<&str> = s.iter().map(String::as_str).collect();
                    Ok(point(&format!("lr {lr}"), 0.0, run(&s)?))
                })
                .collect::<Result<_, ExpError>>()?,
        },
        "fig4c" => Figure {
            id: "fig4c",
            title: "SAC-PER over seeds 1, 2, 3".into(),
            kind: FigureKind::Convergence,
            x_label: "",
            points: (1..=3)
                .map(|seed| {
                    Ok(point(
                        &format!("seed {seed}"),
                        0.0,
                        run(&[&format!("run.seed={seed}")])?,
                    ))
                })
                .collect::<Result<_, ExpError>>()?,
        },
        "fig5" => {
            let mut pts = Vec::new();
            for h in [100.0, 150.0] {
                for seed in [2019, 2020] {
                    for scheme in ["proposed", "no-tilt"] {
                        let s = [
                            format!("scenario.height_m={h:?}"),
                            format!("seeds.scenario={seed}"),
                            format!("scheme.name=\"{scheme}\""),
                        ];
                        let s: Vec<&str> = s.iter().map(String::as_str).collect();
                        pts.push(point(&format!("{scheme} / H = {h} m / users {seed}"), h, run(&s)?));
                    }
                }
            }
            Figure {
                id: "fig5",
                title: "Trajectories, proposed vs no-tilt, H = 100 / 150 m, user seeds 2019 / 2020".into(),
                kind: FigureKind::Trajectories,
                x_label: "",
                points: pts,
            }
        }
        "fig6" => Figure {
            id: "fig6",
            title: "Sum-rate vs N (M = K = 8)".into(),
            kind: FigureKind::Sweep,
            x_label: "RIS elements N",
            points: sweep(
                "scenario.n_elements",
                &[20.0, 40.0, 80.0, 120.0, 160.0, 200.0],
                &[],
                true,
            )?,
        },
        "fig7a" => Figure {
            id: "fig7a",
            title: "Sum-rate vs M (N = 200, K = 8)".into(),
            kind: FigureKind::Sweep,
            x_label: "BS antennas M",
            points: sweep(
                "scenario.m_antennas",
                &[8.0, 10.0, 12.0, 14.0, 16.0],
                &["scenario.n_elements=200"],
                false,
            )?,
        },
        "fig7b" => Figure {
            id: "fig7b",
            title: "Sum-rate vs P_max (M = 8, N = 40)".into(),
            kind: FigureKind::Sweep,
            x_label: "BS power P_max (W)",
            points: sweep("channel.bs_power_w", &[5.0, 10.0, 15.0, 20.0, 25.0, 30.0], &[], false)?,
        },
        "fig8" => Figure {
            id: "fig8",
            title: "Sum-rate vs K (N = 40, M = 8, user seed 2019)".into(),
            kind: FigureKind::Sweep,
            x_label: "ground users K",
            points: sweep(
                "scenario.k_users",
                &[2.0, 4.0, 6.0, 8.0],
                &["seeds.scenario=2019"],
                false,
            )?,
        },
        "fig9" => {
            let mut pts = Vec::new();
            for h in [20.0, 50.0, 100.0, 150.0] {
                for scheme in ["proposed", "no-tilt", "ignore-tilt"] {
                    let s = [
                        format!("scenario.height_m={h:?}"),
                        "seeds.scenario=2018".to_string(),
                        format!("scheme.name=\"{scheme}\""),
                    ];
                    let s: Vec<&str> = s.iter().map(String::as_str).collect();
                    pts.push(point(&format!("SAC-PER / {scheme}"), h, run(&s)?));
                }
            }
            Figure {
                id: "fig9",
                title: "Sum-rate vs flight height H (user seed 2018)".into(),
                kind: FigureKind::Sweep,
                x_label: "flight height H (m)",
                points: pts,
            }
        }
        "fig10" | "fig10b" => {
            let pts = [8500.0, 9000.0, 9500.0]
                .iter()
                .map(|e| {
                    Ok(point(
                        &format!("E_max = {e} J"),
                        *e,
                        run(&[&format!("uav.energy_budget_j={e:?}")])?,
                    ))
                })
                .collect::<Result<_, ExpError>>()?;
            Figure {
                id: if id == "fig10" { "fig10" } else { "fig10b" },
                title: if id == "fig10" {
                    "Trajectories under energy budgets 8500 / 9000 / 9500 J".into()
                } else {
                    "Sum-rate vs energy budget".into()
                },
                kind: if id == "fig10" {
                    FigureKind::Trajectories
                } else {
                    FigureKind::Sweep
                },
                x_label: "energy budget E_max (J)",
                points: pts,
            }
        }
        "fig11" | "fig11b" => {
            let pts = [0.0, 1.0, 2.0, 5.0]
                .iter()
                .map(|e| {
                    Ok(point(
                        &format!("ε0 = {e} m"),
                        *e,
                        run(&[&format!("scheme.position_error_std_m={e:?}")])?,
                    ))
                })
                .collect::<Result<_, ExpError>>()?;
            Figure {
                id: if id == "fig11" { "fig11" } else { "fig11b" },
                title: if id == "fig11" {
                    "Trajectories under position uncertainty ε0".into()
                } else {
                    "Sum-rate vs position uncertainty ε0".into()
                },
                kind: if id == "fig11" {
                    FigureKind::Trajectories
                } else {
                    FigureKind::Sweep
                },
                x_label: "position error ε0 (m, per axis)",
                points: pts,
            }
        }
        "fig12" => Figure {
            id: "fig12",
            title: "Two ARIS with d_min = 10 m".into(),
            kind: FigureKind::Convergence,
            x_label: "",
            points: vec![point(
                "SAC-PER / two ARIS",
                0.0,
                run(&["scheme.n_aris=2", &steps_400k])?,
            )],
        },
        other => {
            return Err(ExpError::Invalid {
                field: "figure".into(),
                value: other.into(),
                rule: format!("must be one of {}", FIGURES.join(", ")),
            });
        }
    };
    Ok(fig)
}

/// The stable name of a run: 16 hex digits of the FNV-1a hash of its resolved configuration.
pub fn run_key(config: &RunConfig) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in config.to_toml_string().bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The run directory of `config` under `results`.
pub fn run_dir(results: &Path, config: &RunConfig) -> PathBuf {
    results.join("runs").join(run_key(config))
}

fn finished(dir: &Path) -> bool {
    read_summary(&dir.join(SUMMARY)).is_ok_and(|s| s.finished)
}

/// The training runs of `fig` that have not finished, without duplicates.
pub fn missing_runs(fig: &Figure, results: &Path) -> Vec<(PathBuf, RunConfig)> {
    let mut out: Vec<(PathBuf, RunConfig)> = Vec::new();
    for p in &fig.points {
        if let Source::Run(c) = &p.source {
            let dir = run_dir(results, c);
            if !finished(&dir) && !out.iter().any(|(d, _)| *d == dir) {
                out.push((dir, (**c).clone()));
            }
        }
    }
    out
}

/// Writes one self-contained shell command per missing run of the figures to `file`: each
/// trains its run into its directory (resuming if a checkpoint is there), so the lines can
/// run in any order, in parallel, or as a Slurm array. Returns the number of lines.
pub fn emit_jobs(figs: &[Figure], results: &Path, file: &Path) -> Result<usize, ExpError> {
    let jobs_dir = results.join("jobs");
    std::fs::create_dir_all(&jobs_dir).map_err(|e| ExpError::io(&jobs_dir, e))?;
    let mut lines = String::new();
    let mut n = 0;
    let mut seen = Vec::new();
    for fig in figs {
        for (dir, config) in missing_runs(fig, results) {
            if seen.contains(&dir) {
                continue;
            }
            let key = run_key(&config);
            let cfg = jobs_dir.join(format!("{key}.toml"));
            write_atomic(&cfg, config.to_toml_string().as_bytes())?;
            lines += &format!(
                "cargo xtask train --config {} --run-dir {}\n",
                shell_path(&cfg),
                shell_path(&dir)
            );
            seen.push(dir);
            n += 1;
        }
    }
    write_atomic(file, lines.as_bytes())?;
    Ok(n)
}

fn shell_path(p: &Path) -> String {
    let s = p.display().to_string();
    if s.chars().all(|c| c.is_ascii_alphanumeric() || "/._-+".contains(c)) {
        s
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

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
    budget: FigureBudget,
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
        .filter(|p| matches!(p.source, Source::Run(_)))
        .map(|p| match &p.source {
            Source::Run(c) => run_dir(results, c),
            Source::Reference(..) => unreachable!(),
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
        log(&format!(
            "{}: training {} run(s) with {} job(s)",
            fig.id,
            trained,
            jobs.max(1)
        ));
        let queue = Mutex::new(missing.into_iter().enumerate());
        let errors: Mutex<Vec<ExpError>> = Mutex::new(Vec::new());
        std::thread::scope(|scope| {
            for _ in 0..jobs.max(1) {
                scope.spawn(|| {
                    loop {
                        let next = queue.lock().expect("queue lock").next();
                        let Some((i, (dir, config))) = next else { break };
                        if stop.load(Ordering::SeqCst) {
                            break;
                        }
                        log(&format!("  run {} of {trained}: {}", i + 1, dir.display()));
                        let started = Start::At {
                            config: Box::new(config),
                            run_dir: dir.clone(),
                        };
                        if let Err(e) = train(started, stop, &mut |_| {}) {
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
            return Err(ExpError::Rl(format!(
                "{}: stopped; finished runs are kept and the next call continues",
                fig.id
            )));
        }
    }
    let out_dir = results.join(fig.id);
    std::fs::create_dir_all(&out_dir).map_err(|e| ExpError::io(&out_dir, e))?;
    let rows = evaluate_points(fig, budget, results, log)?;
    let csv = out_dir.join(format!("{}.csv", fig.id));
    let mut text = String::from(CSV_HEADER);
    text.push('\n');
    for r in &rows {
        text += &r.csv();
        text.push('\n');
    }
    write_atomic(&csv, text.as_bytes())?;
    let stem = out_dir.join(fig.id);
    let title = format!("{} — {} ({} budget)", fig.id, fig.title, budget.name());
    match fig.kind {
        FigureKind::Sweep => plot::sweep(&rows, &title, fig.x_label, &stem)?,
        FigureKind::Convergence => {
            let mut curves = Vec::new();
            for r in &rows {
                curves.push((
                    r.series.clone(),
                    read_metrics(&results.join(&r.source).join("metrics.csv"))?,
                ));
            }
            plot::convergence(&curves, &title, &stem)?;
        }
        FigureKind::Trajectories => {
            let mut flights = Vec::new();
            for (p, r) in fig.points.iter().zip(&rows) {
                if let Source::Run(c) = &p.source {
                    let (_, cells) = read_csv(&results.join(&r.source).join(crate::run::EVAL_TRAJECTORY))?;
                    flights.push((r.series.clone(), cells, (**c).clone()));
                }
            }
            plot::flights(&flights, &title, &stem)?;
        }
    }
    Ok(FigureResult {
        csv,
        png: stem.with_extension("png"),
        trained,
        reused: total_runs - trained,
    })
}

/// The columns of a figure's CSV.
pub const CSV_HEADER: &str =
    "figure,series,x,mean_sum_rate,std_sum_rate,episodes,mean_return,mean_energy_j,mean_violations,steps,source";

/// One row of a figure's CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureRow {
    /// Figure id.
    pub figure: String,
    /// Series.
    pub series: String,
    /// Swept value.
    pub x: f64,
    /// Mean Σ sum-rate over the evaluation episodes, bit/s/Hz.
    pub mean_sum_rate: f64,
    /// Its standard deviation.
    pub std_sum_rate: f64,
    /// Evaluation episodes.
    pub episodes: usize,
    /// Mean return.
    pub mean_return: f64,
    /// Mean energy, J.
    pub mean_energy_j: f64,
    /// Mean violations per episode.
    pub mean_violations: f64,
    /// Training steps (0 for references).
    pub steps: u64,
    /// The run directory relative to the results folder, or the reference's name.
    pub source: String,
}

impl FigureRow {
    fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{},{},{},{}",
            self.figure,
            self.series.replace(',', ";"),
            num(self.x),
            num(self.mean_sum_rate),
            num(self.std_sum_rate),
            self.episodes,
            num(self.mean_return),
            num(self.mean_energy_j),
            num(self.mean_violations),
            self.steps,
            self.source
        )
    }
}

fn evaluate_points(
    fig: &Figure,
    budget: FigureBudget,
    results: &Path,
    log: &(dyn Fn(&str) + Sync),
) -> Result<Vec<FigureRow>, ExpError> {
    let env_err = |e: aris_env::EnvError| ExpError::Env(e.to_string());
    let mut rows = Vec::new();
    for p in &fig.points {
        let row = match &p.source {
            Source::Run(c) => {
                let dir = run_dir(results, c);
                let s = read_summary(&dir.join(SUMMARY))?;
                FigureRow {
                    figure: fig.id.into(),
                    series: p.series.clone(),
                    x: p.x,
                    mean_sum_rate: s.mean_sum_rate,
                    std_sum_rate: s.std_sum_rate,
                    episodes: s.eval_episodes,
                    mean_return: s.mean_return,
                    mean_energy_j: s.mean_energy_j,
                    mean_violations: s.mean_violations,
                    steps: s.steps,
                    source: format!("runs/{}", run_key(c)),
                }
            }
            Source::Reference(r, c) => {
                log(&format!("  {}: {} at x = {}", fig.id, p.series, p.x));
                let mut env =
                    ArisEnv::with_phase(c.env.clone(), EnvPhase::Evaluate).map_err(|e| ExpError::Env(e.to_string()))?;
                let seeds = eval_seeds(c.run.eval_episodes);
                let e = match r {
                    Reference::Hover => evaluate(&mut env, &mut Hover, &seeds).map_err(env_err)?,
                    Reference::GoToBest => {
                        env.set_phase_mode(PhaseMode::Optimized(PhaseSearch::default()));
                        let mut g = GoToBest::search(&mut env, GoToBestOptions::default()).map_err(env_err)?;
                        evaluate(&mut env, &mut g, &seeds).map_err(env_err)?
                    }
                    Reference::Planned => {
                        env.set_phase_mode(PhaseMode::Optimized(PhaseSearch::default()));
                        let plan = plan_cem(&env, &budget.cem()).map_err(env_err)?;
                        evaluate(&mut env, &mut OpenLoop::new("planned", plan.actions), &seeds).map_err(env_err)?
                    }
                };
                FigureRow {
                    figure: fig.id.into(),
                    series: p.series.clone(),
                    x: p.x,
                    mean_sum_rate: e.mean_sum_rate,
                    std_sum_rate: e.std_sum_rate,
                    episodes: e.episodes,
                    mean_return: e.mean_return,
                    mean_energy_j: e.mean_energy_j,
                    mean_violations: e.mean_violations,
                    steps: 0,
                    source: match r {
                        Reference::Hover => "hover",
                        Reference::GoToBest => "go-to-best",
                        Reference::Planned => "planned",
                    }
                    .into(),
                }
            }
        };
        rows.push(row);
    }
    Ok(rows)
}

/// Reads a figure's CSV back.
pub fn read_figure_csv(path: &Path) -> Result<Vec<FigureRow>, ExpError> {
    let (header, rows) = read_csv(path)?;
    if header.join(",") != CSV_HEADER {
        return Err(ExpError::io(path, "not a figure CSV"));
    }
    let bad = |v: &str| ExpError::io(path, format!("`{v}` is not a number"));
    rows.iter()
        .map(|r| {
            let f = |k: usize| r[k].parse::<f64>().map_err(|_| bad(&r[k]));
            Ok(FigureRow {
                figure: r[0].clone(),
                series: r[1].clone(),
                x: f(2)?,
                mean_sum_rate: f(3)?,
                std_sum_rate: f(4)?,
                episodes: r[5].parse().map_err(|_| bad(&r[5]))?,
                mean_return: f(6)?,
                mean_energy_j: f(7)?,
                mean_violations: f(8)?,
                steps: r[9].parse().map_err(|_| bad(&r[9]))?,
                source: r[10].clone(),
            })
        })
        .collect()
}

fn line<'a>(rows: &'a [FigureRow], series: &str) -> Vec<&'a FigureRow> {
    let mut v: Vec<&FigureRow> = rows.iter().filter(|r| r.series == series).collect();
    v.sort_by(|a, b| a.x.total_cmp(&b.x));
    v
}

/// Whether a line grows with x: the number of increases among its consecutive points.
fn growth(rows: &[FigureRow], series: &str) -> Option<(usize, usize, f64, f64)> {
    let l = line(rows, series);
    if l.len() < 2 {
        return None;
    }
    let ups = l.windows(2).filter(|w| w[1].mean_sum_rate > w[0].mean_sum_rate).count();
    Some((ups, l.len() - 1, l[0].mean_sum_rate, l[l.len() - 1].mean_sum_rate))
}

/// One claim of the paper checked against our numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// The figure.
    pub figure: &'static str,
    /// The paper's claim.
    pub claim: String,
    /// What we measured.
    pub measured: String,
    /// Whether it holds here (`None` when the data to judge it is missing).
    pub holds: Option<bool>,
}

/// The claims of the paper's Section V (and one of ours) against the figures' CSVs under
/// `results`. Figures not built yet give claims with `holds: None`.
pub fn claims(results: &Path) -> Vec<Claim> {
    let load = |id: &str| read_figure_csv(&results.join(id).join(format!("{id}.csv"))).ok();
    let mut out = Vec::new();
    let mut push = |figure: &'static str, claim: &str, judged: Option<(String, bool)>| {
        out.push(Claim {
            figure,
            claim: claim.into(),
            measured: judged.as_ref().map_or("not built yet".into(), |j| j.0.clone()),
            holds: judged.map(|j| j.1),
        })
    };
    // fig4a: final smoothed return per algorithm, and the step where it first reached 95% of it.
    let conv = load("fig4a").map(|rows| {
        let mut parts = Vec::new();
        let mut finals = Vec::new();
        for r in &rows {
            if let Ok(m) = read_metrics(&results.join(&r.source).join("metrics.csv")) {
                let ret: Vec<f64> = m.iter().map(|x| x.episode_return).collect();
                let sm = plot::smooth(&ret, 20);
                let last = *sm.last().unwrap_or(&0.0);
                let at = m
                    .iter()
                    .zip(&sm)
                    .find(|(_, v)| **v >= last - 0.05 * last.abs())
                    .map_or(0, |(x, _)| x.step);
                parts.push(format!("{}: final {:.0}, within 5% from step {}", r.series, last, at));
                finals.push((r.series.clone(), last));
            }
        }
        let best = finals.iter().max_by(|a, b| a.1.total_cmp(&b.1)).map(|b| b.0.clone());
        (parts.join("; "), best.as_deref() == Some("SAC-PER"))
    });
    push(
        "fig4a",
        "SAC-PER converges fastest and highest (about 150K steps; PPO and SAC about 200K; DDPG does not converge)",
        conv,
    );
    let f6 = load("fig6");
    push(
        "fig6",
        "SAC-PER beats PPO in sum-rate (at every N), by up to 14.4%",
        f6.as_ref().and_then(|rows| {
            let (a, b) = (line(rows, "SAC-PER / proposed"), line(rows, "PPO / proposed"));
            let gains: Vec<(f64, f64)> = a
                .iter()
                .zip(&b)
                .map(|(x, y)| (x.x, 100.0 * (x.mean_sum_rate / y.mean_sum_rate - 1.0)))
                .collect();
            let (n, g) = gains.iter().copied().max_by(|p, q| p.1.total_cmp(&q.1))?;
            let ahead = gains.iter().filter(|g| g.1 > 0.0).count();
            Some((
                format!(
                    "ahead at {ahead} of {} values of N; largest gain {g:.1}% (N = {n}); gain in % by N: {}",
                    gains.len(),
                    fmt_pairs(&gains)
                ),
                ahead == gains.len(),
            ))
        }),
    );
    for (id, series, what) in [
        ("fig6", "SAC-PER / proposed", "N"),
        ("fig7a", "SAC-PER / proposed", "M"),
        ("fig7b", "SAC-PER / proposed", "P_max"),
        ("fig10b", "", "the energy budget"),
    ] {
        let rows = load(id);
        let judged = rows.as_ref().and_then(|rows| {
            let s = if series.is_empty() {
                rows.first()?.series.clone()
            } else {
                series.to_string()
            };
            // fig10b has one series per point: treat all rows as one line.
            let rows: Vec<FigureRow> = if series.is_empty() {
                rows.iter()
                    .cloned()
                    .map(|mut r| {
                        r.series = s.clone();
                        r
                    })
                    .collect()
            } else {
                rows.clone()
            };
            let (ups, n, first, last) = growth(&rows, &s)?;
            Some((format!("{ups} of {n} steps up; {first:.0} → {last:.0}"), ups == n))
        });
        push(id_static(id), &format!("sum-rate grows with {what}"), judged);
    }
    push(
        "fig6",
        "the proposed scheme beats random phase and fixed RIS",
        f6.as_ref().map(|rows| {
            let p = line(rows, "SAC-PER / proposed");
            let others = [line(rows, "SAC-PER / random phase"), line(rows, "SAC-PER / fixed RIS")];
            let wins = p
                .iter()
                .enumerate()
                .filter(|(i, r)| {
                    others
                        .iter()
                        .all(|o| o.get(*i).is_none_or(|x| r.mean_sum_rate > x.mean_sum_rate))
                })
                .count();
            (
                format!("proposed above both at {wins} of {} values of N", p.len()),
                wins == p.len(),
            )
        }),
    );
    push(
        "fig8",
        "sum-rate is highest for small K",
        load("fig8").and_then(|rows| {
            let l = line(&rows, "SAC-PER / proposed");
            let best = l.iter().max_by(|a, b| a.mean_sum_rate.total_cmp(&b.mean_sum_rate))?;
            let pairs: Vec<(f64, f64)> = l.iter().map(|r| (r.x, r.mean_sum_rate)).collect();
            Some((
                format!("highest at K = {}; {}", best.x, fmt_pairs(&pairs)),
                best.x == l[0].x,
            ))
        }),
    );
    push(
        "fig9",
        "the proposed scheme beats no-tilt and ignore-tilt, most at low altitude",
        load("fig9").and_then(|rows| {
            let p = line(&rows, "SAC-PER / proposed");
            let (nt, it) = (line(&rows, "SAC-PER / no-tilt"), line(&rows, "SAC-PER / ignore-tilt"));
            let gaps: Vec<(f64, f64)> = p
                .iter()
                .zip(nt.iter().zip(&it))
                .map(|(a, (b, c))| (a.x, a.mean_sum_rate - b.mean_sum_rate.max(c.mean_sum_rate)))
                .collect();
            let best = gaps.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
            Some((
                format!("proposed minus the better baseline: {}", fmt_pairs(&gaps)),
                gaps.iter().all(|g| g.1 > 0.0) && best.0 == gaps[0].0,
            ))
        }),
    );
    let ratios = |of: &str| {
        f6.as_ref().and_then(|rows| {
            let p = line(rows, "SAC-PER / proposed");
            let r = line(rows, of);
            (!p.is_empty() && r.len() == p.len()).then(|| {
                p.iter()
                    .zip(&r)
                    .map(|(a, b)| (a.x, a.mean_sum_rate / b.mean_sum_rate))
                    .collect::<Vec<_>>()
            })
        })
    };
    let vs_hover = ratios("hover (reference)");
    push(
        "fig6",
        "(ours; the quick budget must pass it) the learned policy beats hover by at least 10% at every N",
        vs_hover.map(|v| {
            (
                format!("SAC-PER ÷ hover by N: {}", fmt_pairs(&v)),
                v.iter().all(|x| x.1 >= 1.1),
            )
        }),
    );
    let vs_plan = ratios("planned (reference)");
    out.push(Claim {
        figure: "fig6",
        claim: "(ours) how close SAC-PER comes to the planned reference".into(),
        measured: vs_plan.map_or("not built yet".into(), |v| {
            format!("SAC-PER ÷ planned by N: {}", fmt_pairs(&v))
        }),
        holds: None,
    });
    out
}

fn id_static(id: &str) -> &'static str {
    FIGURES.iter().find(|f| **f == id).copied().unwrap_or("?")
}

fn fmt_pairs(p: &[(f64, f64)]) -> String {
    p.iter()
        .map(|(x, y)| format!("{x}: {y:.2}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `docs/reproduction.md`: each built figure with its numbers, and the claims table. Every
/// number comes from the CSVs and run directories under `results`.
pub fn report(results: &Path, budget: FigureBudget, image_prefix: &str, wall_s: Option<f64>) -> String {
    let mut s = String::from("# Reproduction of the paper's Section V\n\n");
    s += &format!(
        "Generated by `cargo xtask reproduce --budget {0}` from the CSVs under `results/` (nothing here is typed \
         by hand). Budget: {0} (see [figures.md](figures.md)).",
        budget.name()
    );
    if let Some(w) = wall_s {
        s += &format!(" Wall time of the generating call: {w:.0} s on this 2-core machine.");
    }
    // Training time of every run the figures use, from their summaries.
    let mut runs = std::collections::BTreeMap::new();
    for id in FIGURES {
        if let Ok(rows) = read_figure_csv(&results.join(id).join(format!("{id}.csv"))) {
            for r in rows.iter().filter(|r| r.source.starts_with("runs/")) {
                if let Ok(sum) = read_summary(&results.join(&r.source).join(SUMMARY)) {
                    runs.insert(r.source.clone(), sum.wall_time_s);
                }
            }
        }
    }
    if !runs.is_empty() {
        let total: f64 = runs.values().sum();
        s += &format!(
            " The figures use {} distinct training runs, whose training took {:.0} s in total (one core each; \
             `--jobs 2` runs two at a time), plus the references' evaluations.",
            runs.len(),
            total
        );
    }
    s += "\n\n## Claims\n\n| figure | the paper's claim | measured here | holds? |\n|---|---|---|---|\n";
    for c in claims(results) {
        let holds = match c.holds {
            Some(true) => "yes",
            Some(false) => "**no**",
            None => "—",
        };
        s += &format!("| {} | {} | {} | {} |\n", c.figure, c.claim, c.measured, holds);
    }
    s += "\n\"holds?\" judges a claim on these runs only. At this budget the learned policies stay far from the \
          references (the last row), so a comparison of two learned schemes compares two imperfect training runs \
          as much as two schemes: read a \"no\" as \"not shown at this budget\".\n";
    s += "\n## Figures\n";
    for id in FIGURES {
        let Ok(rows) = read_figure_csv(&results.join(id).join(format!("{id}.csv"))) else {
            s += &format!("\n### {id}\n\nNot built yet.\n");
            continue;
        };
        s += &format!(
            "\n### {id}\n\n![{id}]({image_prefix}{id}/{id}.png)\n\n| series | x | sum-rate (mean ± std) | energy (J) | \
             violations | steps |\n|---|---|---|---|---|---|\n"
        );
        for r in &rows {
            s += &format!(
                "| {} | {} | {:.1} ± {:.1} | {:.0} | {:.2} | {} |\n",
                r.series, r.x, r.mean_sum_rate, r.std_sum_rate, r.mean_energy_j, r.mean_violations, r.steps
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_figure_is_defined_at_every_budget() {
        for b in [FigureBudget::Smoke, FigureBudget::Quick, FigureBudget::Paper] {
            for id in FIGURES {
                let f = figure(id, b).unwrap();
                assert!(!f.points.is_empty(), "{id}");
            }
        }
        assert!(
            figure("fig99", FigureBudget::Smoke)
                .unwrap_err()
                .to_string()
                .contains("fig99")
        );
    }

    #[test]
    fn run_keys_follow_the_configuration() {
        let a = FigureBudget::Smoke.base();
        let mut b = a.clone();
        assert_eq!(run_key(&a), run_key(&b));
        b.env.scenario.n_elements = 80;
        assert_ne!(run_key(&a), run_key(&b));
        // The shared default point of two sweeps is one run.
        let f6 = figure("fig6", FigureBudget::Smoke).unwrap();
        let f7b = figure("fig7b", FigureBudget::Smoke).unwrap();
        let key = |f: &Figure, x: f64| match &f.points.iter().find(|p| p.x == x).unwrap().source {
            Source::Run(c) => run_key(c),
            Source::Reference(..) => unreachable!(),
        };
        assert_eq!(key(&f6, 40.0), key(&f7b, 20.0));
    }

    #[test]
    fn claims_are_judged_from_the_csv() {
        let dir = std::env::temp_dir().join(format!("aris-claims-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("fig6")).unwrap();
        let mut csv = format!("{CSV_HEADER}\n");
        for (n, sac, ppo, hover, plan) in [(20.0, 500.0, 400.0, 300.0, 1000.0), (40.0, 900.0, 950.0, 500.0, 2000.0)] {
            for (series, v) in [
                ("SAC-PER / proposed", sac),
                ("PPO / proposed", ppo),
                ("hover (reference)", hover),
                ("planned (reference)", plan),
            ] {
                csv += &format!("fig6,{series},{n},{v},1.0,2,0.0,8000.0,0.0,600,x\n");
            }
        }
        std::fs::write(dir.join("fig6/fig6.csv"), csv).unwrap();
        let c = claims(&dir);
        let find = |text: &str| c.iter().find(|c| c.claim.contains(text)).unwrap().clone();
        let grows = find("grows with N");
        assert_eq!(grows.holds, Some(true), "{grows:?}");
        let ppo = find("beats PPO");
        assert_eq!(ppo.holds, Some(false), "ahead at one of two N: {ppo:?}");
        assert!(
            ppo.measured.contains("ahead at 1 of 2") && ppo.measured.contains("25.0%"),
            "{ppo:?}"
        );
        assert_eq!(find("beats hover").holds, Some(true));
        assert!(find("planned").measured.contains("20: 0.50, 40: 0.45"));
        assert_eq!(find("small K").holds, None, "fig8 is not built");
        let report = report(&dir, FigureBudget::Smoke, "../results/", None);
        assert!(report.contains("![fig6](../results/fig6/fig6.png)"));
        assert!(report.contains("### fig8\n\nNot built yet."));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
