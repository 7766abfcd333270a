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

use crate::budget::Budget;
use crate::config::RunConfig;
use crate::error::ExpError;
use crate::eval::eval_seeds;
use crate::plot;
use crate::run::{CONFIG, SUMMARY, Start, config_file_text, read_metrics, read_run_file, read_summary, train};
use crate::tables::{num, read_csv, write_atomic};
use aris_env::references::{CemOptions, Evaluation, GoToBest, GoToBestOptions, Hover, evaluate, evaluate_plan};
use aris_env::{ArisEnv, EnvRole, PhaseMode, PhaseSearch};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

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
    /// Grid-searched best hover point, phases fixed: flight alone, without channel knowledge.
    GoToBestFixed,
    /// The CEM plan, phase-optimized.
    Planned,
    /// The CEM plan of the flight alone, phases fixed: the best open-loop flight without
    /// channel knowledge.
    PlannedFixed,
}

impl Reference {
    /// The name in a figure CSV's `source` column and in the cache key.
    pub const fn name(self) -> &'static str {
        match self {
            Reference::Hover => "hover",
            Reference::GoToBest => "go-to-best",
            Reference::GoToBestFixed => "go-to-best-fixed-phases",
            Reference::Planned => "planned",
            Reference::PlannedFixed => "planned-fixed-phases",
        }
    }

    /// The series name in figures.
    pub const fn series(self) -> &'static str {
        match self {
            Reference::Hover => "hover (reference)",
            Reference::GoToBest => "go-to-best (reference)",
            Reference::GoToBestFixed => "go-to-best with fixed phases (reference)",
            Reference::Planned => "planned (reference)",
            Reference::PlannedFixed => "planned with fixed phases (reference)",
        }
    }

    /// Every reference, in the order figures list them.
    pub const ALL: [Reference; 5] = [
        Reference::Hover,
        Reference::GoToBest,
        Reference::GoToBestFixed,
        Reference::Planned,
        Reference::PlannedFixed,
    ];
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
    /// Which figure.
    pub id: FigureId,
    /// The paper's caption, shortened.
    pub title: String,
    /// What it draws.
    pub kind: FigureKind,
    /// The swept quantity with its unit (sweeps).
    pub x_label: &'static str,
    /// Its points.
    pub points: Vec<Point>,
}

/// A figure of the paper's Section V. Every id is listed once, here ([`FigureId::ALL`]);
/// [`figure`] defines each, and its name (`fig4a`, ...) names its directory and CSV.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FigureId {
    /// `fig4a`.
    Fig4a,
    /// `fig4b`.
    Fig4b,
    /// `fig4c`.
    Fig4c,
    /// `fig5`.
    Fig5,
    /// `fig6`.
    Fig6,
    /// `fig7a`.
    Fig7a,
    /// `fig7b`.
    Fig7b,
    /// `fig8`.
    Fig8,
    /// `fig9`.
    Fig9,
    /// `fig10`.
    Fig10,
    /// `fig10b`.
    Fig10b,
    /// `fig11`.
    Fig11,
    /// `fig11b`.
    Fig11b,
    /// `fig12`.
    Fig12,
}

impl FigureId {
    /// Every figure, in the paper's order.
    pub const ALL: [FigureId; 14] = [
        FigureId::Fig4a,
        FigureId::Fig4b,
        FigureId::Fig4c,
        FigureId::Fig5,
        FigureId::Fig6,
        FigureId::Fig7a,
        FigureId::Fig7b,
        FigureId::Fig8,
        FigureId::Fig9,
        FigureId::Fig10,
        FigureId::Fig10b,
        FigureId::Fig11,
        FigureId::Fig11b,
        FigureId::Fig12,
    ];

    /// The id as the paper numbers it (`fig4a`): the name of its directory and files.
    pub const fn as_str(self) -> &'static str {
        match self {
            FigureId::Fig4a => "fig4a",
            FigureId::Fig4b => "fig4b",
            FigureId::Fig4c => "fig4c",
            FigureId::Fig5 => "fig5",
            FigureId::Fig6 => "fig6",
            FigureId::Fig7a => "fig7a",
            FigureId::Fig7b => "fig7b",
            FigureId::Fig8 => "fig8",
            FigureId::Fig9 => "fig9",
            FigureId::Fig10 => "fig10",
            FigureId::Fig10b => "fig10b",
            FigureId::Fig11 => "fig11",
            FigureId::Fig11b => "fig11b",
            FigureId::Fig12 => "fig12",
        }
    }
}

impl std::fmt::Display for FigureId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for FigureId {
    type Err = ExpError;
    fn from_str(s: &str) -> Result<Self, ExpError> {
        Self::ALL
            .into_iter()
            .find(|f| f.as_str() == s)
            .ok_or_else(|| ExpError::Invalid {
                field: "figure".into(),
                value: s.into(),
                rule: format!("must be one of {}", Self::ALL.map(FigureId::as_str).join(", ")),
            })
    }
}

/// fig4a's algorithms, in the paper's order (series names are their upper-case forms).
const ALGORITHMS: [&str; 4] = ["sac-per", "sac", "ppo", "ddpg"];
/// fig4a's series of SAC-PER on the paper's MDP (`configs/paper.toml`).
pub const SAC_PER_PAPER_MDP: &str = "SAC-PER (paper MDP)";
/// fig4a's series of the hybrid scheme: learned flight, phases optimized per slot.
pub const SAC_PER_HYBRID: &str = "SAC-PER / hybrid (optimized phases)";

fn with(base: &RunConfig, sets: &[String]) -> Result<RunConfig, ExpError> {
    RunConfig::resolve(base, None, sets)
}

fn sets(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// The definition of figure `id` at `budget`.
pub fn figure(id: FigureId, budget: Budget) -> Result<Figure, ExpError> {
    let base = RunConfig::recipe(budget);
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
                for r in Reference::ALL {
                    pts.push(point(r.series(), v, reference(r, &extra)?));
                }
            }
        }
        Ok(pts)
    };
    let steps_400k = format!(
        "run.steps={}",
        if budget == Budget::Paper {
            400_000
        } else {
            base.run.steps
        }
    );
    let fig = match id {
        FigureId::Fig4a => Figure {
            id: FigureId::Fig4a,
            title: "Convergence of SAC-PER, SAC, PPO, DDPG; the paper's MDP; the hybrid".into(),
            kind: FigureKind::Convergence,
            x_label: "",
            points: {
                let mut pts = ALGORITHMS
                    .iter()
                    .map(|a| Ok(point(&a.to_uppercase(), 0.0, run(&[&format!("run.algo=\"{a}\"")])?)))
                    .collect::<Result<Vec<_>, ExpError>>()?;
                // The paper-exact MDP (`--config configs/paper.toml` over the recipe): the
                // run settings stay, the environment is the paper's.
                let mut paper = base.clone();
                paper.env = aris_env::EnvConfig::default();
                paper.validate()?;
                pts.push(point(SAC_PER_PAPER_MDP, 0.0, Source::Run(Box::new(paper))));
                pts.push(point(SAC_PER_HYBRID, 0.0, run(&["mdp.phases=\"optimized\""])?));
                pts
            },
        },
        FigureId::Fig4b => Figure {
            id: FigureId::Fig4b,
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
        FigureId::Fig4c => Figure {
            id: FigureId::Fig4c,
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
        FigureId::Fig5 => {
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
                id: FigureId::Fig5,
                title: "Trajectories, proposed vs no-tilt, H = 100 / 150 m, user seeds 2019 / 2020".into(),
                kind: FigureKind::Trajectories,
                x_label: "",
                points: pts,
            }
        }
        FigureId::Fig6 => Figure {
            id: FigureId::Fig6,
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
        FigureId::Fig7a => Figure {
            id: FigureId::Fig7a,
            title: "Sum-rate vs M (N = 200, K = 8)".into(),
            kind: FigureKind::Sweep,
            x_label: "BS antennas M",
            points: sweep(
                "scenario.m_antennas",
                &[8.0, 10.0, 12.0, 14.0, 16.0],
                &["scenario.n_elements=200"],
                true,
            )?,
        },
        FigureId::Fig7b => Figure {
            id: FigureId::Fig7b,
            title: "Sum-rate vs P_max (M = 8, N = 40)".into(),
            kind: FigureKind::Sweep,
            x_label: "BS power P_max (W)",
            points: sweep("channel.bs_power_w", &[5.0, 10.0, 15.0, 20.0, 25.0, 30.0], &[], true)?,
        },
        FigureId::Fig8 => Figure {
            id: FigureId::Fig8,
            title: "Sum-rate vs K (N = 40, M = 8, user seed 2019)".into(),
            kind: FigureKind::Sweep,
            x_label: "ground users K",
            points: sweep(
                "scenario.k_users",
                &[2.0, 4.0, 6.0, 8.0],
                &["seeds.scenario=2019"],
                true,
            )?,
        },
        FigureId::Fig9 => {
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
                id: FigureId::Fig9,
                title: "Sum-rate vs flight height H (user seed 2018)".into(),
                kind: FigureKind::Sweep,
                x_label: "flight height H (m)",
                points: pts,
            }
        }
        FigureId::Fig10 | FigureId::Fig10b => {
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
                id,
                title: if id == FigureId::Fig10 {
                    "Trajectories under energy budgets 8500 / 9000 / 9500 J".into()
                } else {
                    "Sum-rate vs energy budget".into()
                },
                kind: if id == FigureId::Fig10 {
                    FigureKind::Trajectories
                } else {
                    FigureKind::Sweep
                },
                x_label: "energy budget E_max (J)",
                points: pts,
            }
        }
        FigureId::Fig11 | FigureId::Fig11b => {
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
                id,
                title: if id == FigureId::Fig11 {
                    "Trajectories under position uncertainty ε0".into()
                } else {
                    "Sum-rate vs position uncertainty ε0".into()
                },
                kind: if id == FigureId::Fig11 {
                    FigureKind::Trajectories
                } else {
                    FigureKind::Sweep
                },
                x_label: "position error ε0 (m, per axis)",
                points: pts,
            }
        }
        FigureId::Fig12 => Figure {
            id: FigureId::Fig12,
            title: "Two ARIS with d_min = 10 m".into(),
            kind: FigureKind::Convergence,
            x_label: "",
            points: vec![point(
                "SAC-PER / two ARIS",
                0.0,
                run(&["scheme.n_aris=2", &steps_400k])?,
            )],
        },
    };
    Ok(fig)
}

/// A learning curve's convergence: series, final smoothed return, the step from which it
/// stays within ±5% of it, the last step, and the step where it first entered that band.
type Convergence = (String, f64, u64, u64, u64);

/// The stable name of a run: 16 hex digits of the FNV-1a hash of its `config.toml` text (the
/// model version line, [`aris_env::MODEL_VERSION`], and the resolved configuration) with the
/// sections of the learners it does not train at their defaults, so that one learner's
/// settings (the recipe's `[ddpg]`, say) do not change the other learners' runs, and a run of
/// an older model is never found.
pub fn run_key(config: &RunConfig) -> String {
    fnv(&config_file_text(&config.keyed()))
}

/// 64-bit FNV-1a of `text`, as 16 hex digits.
fn fnv(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Where a reference's evaluation is cached: `results/refs/{key}.csv`, the key hashing
/// everything the evaluation depends on (the model version, the reference and its search
/// settings, the environment, the evaluation episodes and the planner's settings).
pub fn reference_cache(results: &Path, r: Reference, config: &RunConfig, cem: &CemOptions) -> PathBuf {
    let text = format!(
        "model {}\n{}\n{:?}\n{:?}\n{:?}\n{:?}\n{}\n{}",
        aris_env::MODEL_VERSION,
        r.name(),
        GoToBestOptions::default(),
        GoToBestOptions::fixed_phases(),
        PhaseSearch::default(),
        cem,
        config.run.eval_episodes,
        config.env.to_toml_string()
    );
    results.join("refs").join(format!("{}.csv", fnv(&text)))
}

const REF_HEADER: &str = "reference,episodes,mean_sum_rate,std_sum_rate,mean_return,mean_energy_j,mean_violations";

fn read_reference(path: &Path, r: Reference) -> Option<Evaluation> {
    let (header, rows) = read_csv(path).ok()?;
    let row = rows.first()?;
    if header.join(",") != REF_HEADER || row.len() != 7 || row[0] != r.name() {
        return None;
    }
    let f = |k: usize| row[k].parse::<f64>().ok();
    Some(Evaluation {
        episodes: row[1].parse().ok()?,
        mean_sum_rate: f(2)?,
        std_sum_rate: f(3)?,
        mean_return: f(4)?,
        mean_energy_j: f(5)?,
        mean_violations: f(6)?,
    })
}

fn write_reference(path: &Path, r: Reference, e: &Evaluation) -> Result<(), ExpError> {
    let text = format!(
        "{REF_HEADER}\n{},{},{},{},{},{},{}\n",
        r.name(),
        e.episodes,
        num(e.mean_sum_rate),
        num(e.std_sum_rate),
        num(e.mean_return),
        num(e.mean_energy_j),
        num(e.mean_violations)
    );
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| ExpError::io(dir, e))?;
    }
    write_atomic(path, text.as_bytes())
}

/// Evaluates reference `r` on `config`'s environment, or reads it from the cache.
fn reference_evaluation(
    results: &Path,
    r: Reference,
    config: &RunConfig,
    cem: &CemOptions,
) -> Result<Evaluation, ExpError> {
    let cache = reference_cache(results, r, config, cem);
    if let Some(e) = read_reference(&cache, r) {
        return Ok(e);
    }
    let env_err = |e: aris_env::EnvError| ExpError::Env(e.to_string());
    let mut env =
        ArisEnv::with_role(config.env.clone(), EnvRole::Evaluate).map_err(|e| ExpError::Env(e.to_string()))?;
    let seeds = eval_seeds(config.run.eval_episodes);
    let e = match r {
        Reference::Hover => {
            env.set_phase_mode(PhaseMode::FromAction);
            evaluate(&mut env, &mut Hover, &seeds).map_err(env_err)?
        }
        Reference::GoToBest => {
            env.set_phase_mode(PhaseMode::Optimized(PhaseSearch::default()));
            let mut g = GoToBest::search(&mut env, GoToBestOptions::default()).map_err(env_err)?;
            evaluate(&mut env, &mut g, &seeds).map_err(env_err)?
        }
        Reference::GoToBestFixed => {
            env.set_phase_mode(PhaseMode::FromAction);
            let mut g = GoToBest::search(&mut env, GoToBestOptions::fixed_phases()).map_err(env_err)?;
            evaluate(&mut env, &mut g, &seeds).map_err(env_err)?
        }
        Reference::Planned | Reference::PlannedFixed => {
            let opts = CemOptions {
                fixed_phases: r == Reference::PlannedFixed,
                ..cem.clone()
            };
            evaluate_plan(&mut env, &opts, &seeds).map_err(env_err)?.1
        }
    };
    write_reference(&cache, r, &e)?;
    Ok(e)
}

/// The run directory of `config` under `results`.
pub fn run_dir(results: &Path, config: &RunConfig) -> PathBuf {
    results.join("runs").join(run_key(config))
}

/// What [`rekey_runs`] did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rekeyed {
    /// Runs moved to the key of their configuration as this version reads it.
    pub moved: usize,
    /// Runs already under that key.
    pub kept: usize,
    /// Directories left where they are, with the reason.
    pub skipped: Vec<String>,
}

/// Re-files the run directories under `results/runs` whose configuration, read by this
/// version, has another key, and rewrites their `config.toml` as this version writes it.
///
/// A key hashes the resolved configuration ([`run_key`]), so a version that adds a setting
/// changes every key although no run changes: a new setting's default keeps the behaviour before it
/// (docs/rl.md), and a stored `config.toml` lists every value the run used. Physics or MDP
/// changes bump [`aris_env::MODEL_VERSION`] instead, which is part of the key: a run of
/// another model version is never re-filed. A directory whose `config.toml` is missing or
/// does not parse, whose model version is not this build's, or whose new key is taken, stays
/// where it is and is listed in [`Rekeyed::skipped`].
pub fn rekey_runs(results: &Path) -> Result<Rekeyed, ExpError> {
    let runs = results.join("runs");
    let mut out = Rekeyed::default();
    let Ok(entries) = std::fs::read_dir(&runs) else {
        return Ok(out);
    };
    let mut dirs: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    for dir in dirs {
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let config = match read_run_file(&dir) {
            Ok((v, c)) if v == aris_env::MODEL_VERSION => c,
            Ok((v, _)) => {
                out.skipped.push(format!(
                    "runs/{name}: trained by model version {v}, not this build's {}",
                    aris_env::MODEL_VERSION
                ));
                continue;
            }
            Err(e) => {
                out.skipped.push(format!("runs/{name}: {e}"));
                continue;
            }
        };
        let key = run_key(&config);
        if key == name {
            out.kept += 1;
            continue;
        }
        let target = runs.join(&key);
        if target.exists() {
            out.skipped.push(format!("runs/{name}: its key {key} is taken"));
            continue;
        }
        write_atomic(&dir.join(CONFIG), config_file_text(&config).as_bytes())?;
        std::fs::rename(&dir, &target).map_err(|e| ExpError::io(&target, e))?;
        out.moved += 1;
    }
    Ok(out)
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
            write_atomic(&cfg, config_file_text(&config).as_bytes())?;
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
    let out_dir = results.join(fig.id.as_str());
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
    let stem = out_dir.join(fig.id.as_str());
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
    budget: Budget,
    results: &Path,
    log: &(dyn Fn(&str) + Sync),
) -> Result<Vec<FigureRow>, ExpError> {
    let mut rows = Vec::new();
    for p in &fig.points {
        let row = match &p.source {
            Source::Run(c) => {
                let dir = run_dir(results, c);
                let s = read_summary(&dir.join(SUMMARY))?;
                // The policy `cargo xtask eval` evaluates: best.ckpt where the run kept one
                // (chosen on the selection seeds, never on the evaluation seeds), else the last.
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
                FigureRow {
                    figure: fig.id.to_string(),
                    series: p.series.clone(),
                    x: p.x,
                    mean_sum_rate,
                    std_sum_rate,
                    episodes: s.eval_episodes,
                    mean_return,
                    mean_energy_j,
                    mean_violations,
                    steps: s.steps,
                    source: format!("runs/{}", run_key(c)),
                }
            }
            Source::Reference(r, c) => {
                log(&format!("  {}: {} at x = {}", fig.id, p.series, p.x));
                let e = reference_evaluation(results, *r, c, &budget.cem())?;
                FigureRow {
                    figure: fig.id.to_string(),
                    series: p.series.clone(),
                    x: p.x,
                    mean_sum_rate: e.mean_sum_rate,
                    std_sum_rate: e.std_sum_rate,
                    episodes: e.episodes,
                    mean_return: e.mean_return,
                    mean_energy_j: e.mean_energy_j,
                    mean_violations: e.mean_violations,
                    steps: 0,
                    source: r.name().into(),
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
    pub figure: FigureId,
    /// The paper's claim.
    pub claim: String,
    /// What we measured.
    pub measured: String,
    /// Whether it holds here (`None` when the data to judge it is missing, or the claim cannot
    /// be tested at this budget).
    pub holds: Option<bool>,
    /// What the runs suggest, from the same numbers (empty when there is nothing to add).
    pub reading: String,
}

/// The spread of SAC-PER's evaluated sum-rate over training seeds at the default point
/// (fig4c): the sample standard deviation of the seeds' means, and the number of seeds.
fn seed_spread(results: &Path) -> Option<(f64, usize)> {
    let rows = read_figure_csv(&figure_csv(results, FigureId::Fig4c)).ok()?;
    let n = rows.len();
    if n < 2 {
        return None;
    }
    let mean = rows.iter().map(|r| r.mean_sum_rate).sum::<f64>() / n as f64;
    let var = rows.iter().map(|r| (r.mean_sum_rate - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    Some((var.sqrt(), n))
}

/// "the seed-to-seed spread ..." for the readings.
fn spread_text(spread: Option<(f64, usize)>) -> String {
    match spread {
        Some((s, n)) => format!("SAC-PER's spread over {n} training seeds at the default point is ±{s:.0} (fig4c)"),
        None => "the seed-to-seed spread is not measured yet (fig4c)".into(),
    }
}

/// The minimum and maximum of the ratios' second entries, as "a–b".
fn span(v: &[(f64, f64)]) -> String {
    let lo = v.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let hi = v.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    format!("{lo:.2}–{hi:.2}")
}

/// Ratios of two lines point by point (same x values, in order).
fn ratios(rows: &[FigureRow], num: &str, den: &str) -> Option<Vec<(f64, f64)>> {
    let (a, b) = (line(rows, num), line(rows, den));
    (!a.is_empty() && a.len() == b.len()).then(|| {
        a.iter()
            .zip(&b)
            .map(|(x, y)| (x.x, x.mean_sum_rate / y.mean_sum_rate))
            .collect()
    })
}

/// The largest fall between consecutive points of a line.
fn largest_drop(rows: &[FigureRow], series: &str) -> f64 {
    line(rows, series)
        .windows(2)
        .map(|w| w[0].mean_sum_rate - w[1].mean_sum_rate)
        .fold(0.0, f64::max)
}

const SAC_PER: &str = "SAC-PER / proposed";
const FIXED_FLIGHT: &str = Reference::GoToBestFixed.series();
const PLANNED: &str = Reference::Planned.series();
const GO_TO_BEST: &str = Reference::GoToBest.series();
/// The paper's N, where fig6 meets the other figures' default point.
const DEFAULT_N: f64 = 40.0;
const PLANNED_FIXED: &str = Reference::PlannedFixed.series();
const HOVER: &str = Reference::Hover.series();

/// The claims of the paper's Section V (and two of ours) against the figures' CSVs under
/// `results`, each with what the runs suggest. Figures not built yet give claims with
/// `holds: None`.
pub fn claims(results: &Path) -> Vec<Claim> {
    let load = |id: FigureId| read_figure_csv(&figure_csv(results, id)).ok();
    let spread = seed_spread(results);
    let noise = spread_text(spread);
    let mut out = Vec::new();
    let mut push = |figure: FigureId, claim: &str, judged: Option<(String, Option<bool>, String)>| {
        let (measured, holds, reading) = judged.unwrap_or_else(|| (NOT_BUILT.into(), None, String::new()));
        out.push(Claim {
            figure,
            claim: claim.into(),
            measured,
            holds,
            reading,
        })
    };
    // fig4a: final smoothed return per algorithm, and the step where it first came within 5% of it.
    let conv: Option<Vec<Convergence>> = load(FigureId::Fig4a).map(|rows| {
        rows.iter()
            .filter_map(|r| {
                let m = read_metrics(&results.join(&r.source).join("metrics.csv")).ok()?;
                let ret: Vec<f64> = m.iter().map(|x| x.episode_return).collect();
                let sm = plot::smooth(&ret, 20);
                let last = *sm.last()?;
                // Where the smoothed return settles: the first episode after the last one
                // outside ±5% of the final value.
                let band = 0.05 * last.abs();
                let at = match m.iter().zip(&sm).rposition(|(_, v)| (*v - last).abs() > band) {
                    Some(i) => m.get(i + 1).map_or(m.last()?.step, |x| x.step),
                    None => m.first()?.step,
                };
                let first = m
                    .iter()
                    .zip(&sm)
                    .find(|(_, v)| (**v - last).abs() <= band)
                    .map_or(at, |(x, _)| x.step);
                Some((r.series.clone(), last, at, m.last()?.step, first))
            })
            .collect()
    });
    let conv = conv.filter(|c| !c.is_empty());
    push(
        FigureId::Fig4a,
        "SAC-PER reaches the highest return of the four algorithms",
        conv.as_ref().map(|c| {
            let four = |n: &str| ALGORITHMS.iter().any(|a| a.to_uppercase() == n);
            let best = c
                .iter()
                .filter(|x| four(&x.0))
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .map(|b| b.0.clone());
            let text: Vec<String> = c
                .iter()
                .filter(|x| four(&x.0))
                .map(|(n, last, ..)| format!("{n}: {last:.0}"))
                .collect();
            (
                format!("final return (mean of the last 20 episodes): {}", text.join(", ")),
                Some(best.as_deref() == Some("SAC-PER")),
                String::new(),
            )
        }),
    );
    push(
        FigureId::Fig4a,
        "SAC-PER converges at about 150K steps, PPO and SAC at about 200K; DDPG does not converge",
        conv.as_ref().map(|c| {
            let text: Vec<String> = c
                .iter()
                .map(|(n, _, at, _, first)| {
                    format!("{n}: first within 5% of its final return at step {first}, for good from step {at}")
                })
                .collect();
            let length = c.iter().map(|x| x.3).min().unwrap_or(0);
            let step = |name: &str| c.iter().find(|x| x.0 == name).map(|x| x.2);
            let (holds, reading) = if length < crate::config::PAPER_STEPS {
                (
                    None,
                    format!(
                        "the runs are {length} steps long, shorter than the paper's convergence points: not testable at \
                         this budget"
                    ),
                )
            } else {
                let sac_per = step("SAC-PER");
                let first = sac_per.is_some_and(|s| ["SAC", "PPO"].iter().all(|o| step(o).is_none_or(|t| s < t)));
                (
                    Some(first),
                    format!(
                        "judged by SAC-PER staying within 5% of its final return before SAC and PPO do; one collapse \
                         and recovery late in a run moves that step (the first entry to the band is the other view), a \
                         run of {length} steps cannot show a plateau at 200K, and each curve is one seed"
                    ),
                )
            };
            (text.join("; "), holds, reading)
        }),
    );
    let f6 = load(FigureId::Fig6);
    push(
        FigureId::Fig6,
        "SAC-PER beats PPO in sum-rate (at every N), by up to 14.4%",
        f6.as_ref().and_then(|rows| {
            let gains: Vec<(f64, f64)> = ratios(rows, SAC_PER, "PPO / proposed")?
                .into_iter()
                .map(|(n, r)| (n, 100.0 * (r - 1.0)))
                .collect();
            let (n, g) = gains.iter().copied().max_by(|p, q| p.1.total_cmp(&q.1))?;
            let ahead = gains.iter().filter(|g| g.1 > 0.0).count();
            let holds = ahead == gains.len();
            let reading = match (
                ratios(rows, SAC_PER, FIXED_FLIGHT),
                ratios(rows, "PPO / proposed", FIXED_FLIGHT),
            ) {
                (Some(a), Some(b)) if !holds => format!(
                    "the gap changes sign with N; ÷ go-to-best with fixed phases (what flight alone attains): SAC-PER \
                     {}, PPO {}; {noise}: at this budget the gap is within training noise, not shown to be an \
                     algorithmic difference",
                    span(&a),
                    span(&b)
                ),
                _ => String::new(),
            };
            Some((
                format!(
                    "ahead at {ahead} of {} values of N; largest gain {g:.1}% (N = {n}); gain in % by N: {}",
                    gains.len(),
                    fmt_pairs(&gains)
                ),
                Some(holds),
                reading,
            ))
        }),
    );
    for (id, series, what) in [
        (FigureId::Fig6, SAC_PER, "N"),
        (FigureId::Fig7a, SAC_PER, "M"),
        (FigureId::Fig7b, SAC_PER, "P_max"),
        (FigureId::Fig10b, "", "the energy budget"),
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
            let mut reading = Vec::new();
            if ups < n {
                reading.push(format!(
                    "the largest fall between neighbouring points is {:.0}, and {noise}",
                    largest_drop(&rows, &s)
                ));
            }
            for r in [FIXED_FLIGHT, PLANNED] {
                if let Some((u, m, a, b)) = growth(&rows, r) {
                    reading.push(format!(
                        "{} grows at {u} of {m} steps ({a:.0} → {b:.0})",
                        r.trim_end_matches(" (reference)")
                    ));
                }
            }
            Some((
                format!("{ups} of {n} steps up; {first:.0} → {last:.0}"),
                Some(ups == n),
                reading.join("; "),
            ))
        });
        push(id, &format!("sum-rate grows with {what}"), judged);
    }
    push(
        FigureId::Fig6,
        "the proposed scheme beats random phase and fixed RIS",
        f6.as_ref().map(|rows| {
            let p = line(rows, SAC_PER);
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
            let mut reading = Vec::new();
            if let Some(v) = ratios(rows, SAC_PER, "SAC-PER / random phase") {
                reading.push(format!(
                    "proposed ÷ random phase {}: the observation carries no channel state, so phases chosen without \
                     the fading (learned, or fixed as in the recipe) gain little over random ones",
                    span(&v)
                ));
            }
            if let (Some(f), Some(p)) = (
                ratios(rows, "SAC-PER / fixed RIS", HOVER),
                ratios(rows, SAC_PER, FIXED_FLIGHT),
            ) {
                reading.push(format!(
                    "the fixed RIS hovers level at (60, 60), nearer the base station than the start, and gets {} × \
                     hover; the learned flights reach {} of go-to-best with fixed phases",
                    span(&f),
                    span(&p)
                ));
            }
            (
                format!("proposed above both at {wins} of {} values of N", p.len()),
                Some(wins == p.len()),
                reading.join("; "),
            )
        }),
    );
    push(
        FigureId::Fig8,
        "sum-rate is highest for small K",
        load(FigureId::Fig8).and_then(|rows| {
            let l = line(&rows, SAC_PER);
            let best = l.iter().max_by(|a, b| a.mean_sum_rate.total_cmp(&b.mean_sum_rate))?;
            let pairs: Vec<(f64, f64)> = l.iter().map(|r| (r.x, r.mean_sum_rate)).collect();
            let mut reading = Vec::new();
            for r in [FIXED_FLIGHT, PLANNED] {
                let rl = line(&rows, r);
                if let Some(b) = rl.iter().max_by(|a, b| a.mean_sum_rate.total_cmp(&b.mean_sum_rate)) {
                    reading.push(format!(
                        "{} is highest at K = {}",
                        r.trim_end_matches(" (reference)"),
                        b.x
                    ));
                }
            }
            if !reading.is_empty() {
                reading.push(
                    "with zero forcing each added user (K ≤ M) adds a stream, so the sum-rate need not fall with K"
                        .into(),
                );
            }
            Some((
                format!("highest at K = {}; {}", best.x, fmt_pairs(&pairs)),
                Some(best.x == l[0].x),
                reading.join("; "),
            ))
        }),
    );
    push(
        FigureId::Fig9,
        "the proposed scheme beats no-tilt and ignore-tilt, most at low altitude",
        load(FigureId::Fig9).and_then(|rows| {
            let p = line(&rows, SAC_PER);
            let (nt, it) = (line(&rows, "SAC-PER / no-tilt"), line(&rows, "SAC-PER / ignore-tilt"));
            let gaps: Vec<(f64, f64)> = p
                .iter()
                .zip(nt.iter().zip(&it))
                .map(|(a, (b, c))| (a.x, a.mean_sum_rate - b.mean_sum_rate.max(c.mean_sum_rate)))
                .collect();
            let best = gaps.iter().max_by(|a, b| a.1.total_cmp(&b.1))?;
            let holds = gaps.iter().all(|g| g.1 > 0.0) && best.0 == gaps[0].0;
            let aware: Vec<(f64, f64)> = p
                .iter()
                .zip(&it)
                .map(|(a, c)| (a.x, a.mean_sum_rate - c.mean_sum_rate))
                .collect();
            let mut reading = vec![format!(
                "no-tilt is a gimballed RIS (always level, spec §10), which no attitude can hurt: in physics it bounds \
                 the proposed scheme from above; ignore-tilt (trained gimballed, flown tilted) is the test of tilt \
                 awareness, and proposed minus ignore-tilt is {}",
                fmt_pairs(&aware)
            )];
            if !holds {
                reading.push(format!(
                    "the gain over the better baseline is largest at H = {} m and {:.0} at the lowest H = {} m; {noise}",
                    best.0, gaps[0].1, gaps[0].0
                ));
            }
            let reading = reading.join("; ");
            Some((
                format!("proposed minus the better baseline: {}", fmt_pairs(&gaps)),
                Some(holds),
                reading,
            ))
        }),
    );
    push(
        FigureId::Fig6,
        "(ours; the quick budget must pass it) the learned policy beats hover by at least 10% at every N",
        f6.as_ref().and_then(|rows| ratios(rows, SAC_PER, HOVER)).map(|v| {
            (
                format!("SAC-PER ÷ hover by N: {}", fmt_pairs(&v)),
                Some(v.iter().all(|x| x.1 >= 1.1)),
                String::new(),
            )
        }),
    );
    for (claim, reference, label, reading) in [
        (
            "(ours) how much of what flight alone attains SAC-PER reaches",
            FIXED_FLIGHT,
            "go-to-best with fixed phases",
            "go-to-best with fixed phases flies to the best hover point and keeps every sub-surface at one phase: \
             what a policy that observes no channel state can attain by flying",
        ),
        (
            "(ours) how much of the best open-loop flight without channel knowledge SAC-PER reaches",
            PLANNED_FIXED,
            "planned with fixed phases",
            "the CEM planner over the flight alone, every sub-surface at one phase: the best open-loop flight a \
             policy without channel state can aim at",
        ),
        (
            "(ours) how close SAC-PER comes to the planned reference",
            PLANNED,
            "planned",
            "the planner and go-to-best choose each slot's phases from its realized fading, knowledge no \
             observation carries: an upper bound rather than a target",
        ),
    ] {
        push(
            FigureId::Fig6,
            claim,
            f6.as_ref().and_then(|rows| ratios(rows, SAC_PER, reference)).map(|v| {
                (
                    format!("SAC-PER ÷ {label} by N: {}", fmt_pairs(&v)),
                    None,
                    reading.into(),
                )
            }),
        );
    }
    // The hybrid scheme (ours): fig4a's run beside fig6's references at the default point.
    let hybrid = load(FigureId::Fig4a).and_then(|rows| rows.into_iter().find(|r| r.series == SAC_PER_HYBRID));
    push(
        FigureId::Fig4a,
        "(ours) the hybrid scheme, learned flight with each slot's phases optimized, against the references that \
         also optimize the phases",
        hybrid.and_then(|h| {
            let refs = f6.as_ref()?;
            let at = |series: &str| {
                line(refs, series)
                    .into_iter()
                    .find(|r| r.x == DEFAULT_N)
                    .map(|r| r.mean_sum_rate)
            };
            let (g, p) = (at(GO_TO_BEST)?, at(PLANNED)?);
            let r = h.mean_sum_rate;
            Some((
                format!(
                    "{r:.0}, {:.0} violations per episode: ÷ go-to-best {:.3}, ÷ planned {:.3} (fig6's references at \
                     N = {DEFAULT_N})",
                    h.mean_violations,
                    r / g,
                    r / p
                ),
                None,
                "go-to-best and planned choose each slot's phases from its realized fading, as the hybrid does; \
                 planned is the best open-loop flight the CEM search finds"
                    .into(),
            ))
        }),
    );
    out
}

/// `results/{id}/{id}.csv`.
fn figure_csv(results: &Path, id: FigureId) -> PathBuf {
    results.join(id.as_str()).join(format!("{id}.csv"))
}

fn fmt_pairs(p: &[(f64, f64)]) -> String {
    p.iter()
        .map(|(x, y)| format!("{x}: {y:.2}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `docs/reproduction.md`: each built figure with its numbers, and the claims table. Every
/// number comes from the CSVs and run directories under `results`.
pub fn report(results: &Path, budget: Budget, image_prefix: &str, wall_s: Option<f64>) -> String {
    let mut s = String::from("# Reproduction of the paper's Section V\n\n");
    s += &format!(
        "Generated by `cargo xtask reproduce --budget {0}` from the CSVs under `results/` (nothing here is typed \
         by hand). Budget: {0} (see [figures.md](figures.md)).",
        budget.name()
    );
    if let Some(w) = wall_s {
        s += &format!(
            " Wall time of the generating call: {w:.0} s on this 2-core machine (it reuses the runs and reference \
             evaluations earlier calls finished; [figures.md](figures.md) gives the time from scratch)."
        );
    }
    // Training time of every run the figures use, from their summaries.
    let mut runs = std::collections::BTreeMap::new();
    for id in FigureId::ALL {
        if let Ok(rows) = read_figure_csv(&figure_csv(results, id)) {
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
    s += "\n\n## Claims\n\n";
    s += &claims_table(&claims(results));
    s += "\n\"holds?\" judges a claim on these runs only, and \"—\" marks a claim these runs cannot judge. Each \
          point is one training run (one seed), so a comparison of two learned schemes compares two training runs as \
          much as two schemes: read a \"no\" as \"not shown at this budget\", and compare gaps with the seed spread \
          of fig4c. The learned runs use the aris recipe (`configs/aris.toml`); fig4a also shows SAC-PER on the \
          paper's MDP. A learned row is what `cargo xtask eval` reports for its run: the best checkpoint (chosen \
          by the periodic evaluations on fading seeds outside the evaluation set) on the evaluation seeds. The \
          references bound what a policy can reach. Go-to-best and planned with fixed phases are \
          what flying attains without channel knowledge, which is all the MDP's observation gives. Go-to-best and \
          planned also choose every slot's phases from its realized fading, an upper bound for a policy of the \
          paper's design, reached only by the hybrid scheme, which optimizes the phases the same way.\n";
    s += "\n## Figures\n";
    s += &figure_sections(results, image_prefix, false);
    // Figures built at the paper budget beside these (`--results {results}/paper`).
    let paper = results.join(Budget::Paper.name());
    let built: Vec<FigureId> = FigureId::ALL
        .into_iter()
        .filter(|&id| figure_csv(&paper, id).is_file())
        .collect();
    if budget != Budget::Paper && !built.is_empty() {
        s += &format!(
            "\n## At the paper budget: {}\n\nBuilt with `cargo xtask figure ID --budget paper --results {}` \
             (150K steps, 256×256, batch 256, 10 evaluation episodes). The claims these figures can judge:\n\n",
            built.iter().map(|id| id.as_str()).collect::<Vec<_>>().join(", "),
            paper.display()
        );
        let judged: Vec<Claim> = claims(&paper)
            .into_iter()
            .filter(|c| built.contains(&c.figure) && c.measured != NOT_BUILT)
            .collect();
        if judged.is_empty() {
            s += "None of the claims is judged by these figures alone.\n";
        } else {
            s += &claims_table(&judged);
        }
        s += &figure_sections(&paper, &format!("{image_prefix}{}/", Budget::Paper.name()), true);
    }
    s
}

const NOT_BUILT: &str = "not built yet";

/// The claims as a Markdown table.
fn claims_table(claims: &[Claim]) -> String {
    let mut s = String::from(
        "| figure | the paper's claim | measured here | holds? | what the runs suggest |\n|---|---|---|---|---|\n",
    );
    for c in claims {
        let holds = match c.holds {
            Some(true) => "yes",
            Some(false) => "**no**",
            None => "—",
        };
        s += &format!(
            "| {} | {} | {} | {} | {} |\n",
            c.figure, c.claim, c.measured, holds, c.reading
        );
    }
    s
}

/// Each figure under `results` with its plot and rows (`built_only`: skip the missing ones).
fn figure_sections(results: &Path, image_prefix: &str, built_only: bool) -> String {
    let mut s = String::new();
    for id in FigureId::ALL {
        let Ok(rows) = read_figure_csv(&figure_csv(results, id)) else {
            if !built_only {
                s += &format!("\n### {id}\n\nNot built yet.\n");
            }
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
    use crate::config::Algo;

    #[test]
    fn every_figure_is_defined_at_every_budget() {
        for b in [Budget::Smoke, Budget::Quick, Budget::Paper] {
            for id in FigureId::ALL {
                let f = figure(id, b).unwrap();
                assert!(!f.points.is_empty(), "{id}");
                assert_eq!(f.id, id);
            }
        }
        // Names round-trip; an unknown one is refused naming it and the list.
        for id in FigureId::ALL {
            assert_eq!(id.as_str().parse::<FigureId>().unwrap(), id);
        }
        let e = "fig99".parse::<FigureId>().unwrap_err().to_string();
        assert!(e.contains("fig99") && e.contains("fig4a, fig4b"), "{e}");
    }

    #[test]
    fn run_keys_follow_the_configuration() {
        let a = RunConfig::recipe(Budget::Smoke);
        let mut b = a.clone();
        assert_eq!(run_key(&a), run_key(&b));
        b.env.scenario.n_elements = 80;
        assert_ne!(run_key(&a), run_key(&b));
        // A learner's settings key its runs only.
        let mut c = a.clone();
        c.ddpg.preactivation_penalty = 7.0;
        c.ppo.lr = 1e-2;
        assert_eq!(run_key(&a), run_key(&c));
        c.sac.lr_actor = 1e-2;
        assert_ne!(run_key(&a), run_key(&c));
        let mut d = a.clone();
        d.run.algo = Algo::Ddpg;
        let mut e = d.clone();
        e.sac.lr_actor = 1e-2;
        assert_eq!(run_key(&d), run_key(&e));
        e.ddpg.preactivation_penalty = 7.0;
        assert_ne!(run_key(&d), run_key(&e));
        // The shared default point of two sweeps is one run.
        let f6 = figure(FigureId::Fig6, Budget::Smoke).unwrap();
        let f7b = figure(FigureId::Fig7b, Budget::Smoke).unwrap();
        let key = |f: &Figure, x: f64| match &f.points.iter().find(|p| p.x == x).unwrap().source {
            Source::Run(c) => run_key(c),
            Source::Reference(..) => unreachable!(),
        };
        assert_eq!(key(&f6, 40.0), key(&f7b, 20.0));
    }

    /// A run filed under the key an older version gave it (its config.toml lacks a setting
    /// added since) moves to its key now; a second pass moves nothing; a directory without a
    /// readable configuration stays.
    #[test]
    fn rekey_refiles_runs_under_the_current_key() {
        let results = std::env::temp_dir().join(format!("aris-rekey-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&results);
        // A DDPG run on the paper's settings, whose configuration predates the pre-tanh penalty.
        let mut config = RunConfig::default();
        config.run.algo = Algo::Ddpg;
        let text = config.to_toml_string();
        let older: String = text
            .lines()
            .filter(|l| !l.starts_with("preactivation_penalty"))
            .map(|l| format!("{l}\n"))
            .collect();
        assert_ne!(older, text, "the test drops a line that exists");
        let old = results.join("runs").join("00000000000000aa");
        std::fs::create_dir_all(&old).unwrap();
        std::fs::write(old.join("config.toml"), &older).unwrap();
        std::fs::write(old.join("summary.json"), "{}").unwrap();
        let broken = results.join("runs").join("00000000000000bb");
        std::fs::create_dir_all(&broken).unwrap();
        // A run of another model version: never re-filed, whatever its configuration.
        let stale = results.join("runs").join("00000000000000cc");
        std::fs::create_dir_all(&stale).unwrap();
        std::fs::write(stale.join("config.toml"), format!("# aris model version 999\n{text}")).unwrap();
        let r = rekey_runs(&results).unwrap();
        assert_eq!((r.moved, r.kept, r.skipped.len()), (1, 0, 2), "{r:?}");
        assert!(r.skipped[1].contains("trained by model version 999"), "{r:?}");
        let now = run_dir(&results, &config);
        assert_eq!(
            std::fs::read_to_string(now.join("config.toml")).unwrap(),
            config_file_text(&config)
        );
        assert!(now.join("summary.json").exists() && !old.exists() && broken.exists() && stale.exists());
        let again = rekey_runs(&results).unwrap();
        assert_eq!((again.moved, again.kept), (0, 1));
        std::fs::remove_dir_all(&results).unwrap();
    }

    #[test]
    fn reference_evaluations_are_cached_by_what_they_depend_on() {
        let dir = std::env::temp_dir().join(format!("aris-refs-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let config = RunConfig::recipe(Budget::Smoke);
        let cem = Budget::Smoke.cem();
        let first = reference_evaluation(&dir, Reference::Hover, &config, &cem).unwrap();
        let cache = reference_cache(&dir, Reference::Hover, &config, &cem);
        assert!(cache.exists(), "{cache:?}");
        // A second call reads the file: doctor it and see the doctored value come back.
        let text = std::fs::read_to_string(&cache).unwrap();
        let doctored = text.replace(&num(first.mean_sum_rate), "12345");
        assert_ne!(text, doctored);
        std::fs::write(&cache, doctored).unwrap();
        let again = reference_evaluation(&dir, Reference::Hover, &config, &cem).unwrap();
        assert_eq!(again.mean_sum_rate, 12345.0);
        assert_eq!(again.episodes, first.episodes);
        // Another reference, environment or episode count has another key.
        let mut other = config.clone();
        other.env.scenario.height_m = 150.0;
        let mut more = config.clone();
        more.run.eval_episodes += 1;
        for key in [
            reference_cache(&dir, Reference::GoToBestFixed, &config, &cem),
            reference_cache(&dir, Reference::Hover, &other, &cem),
            reference_cache(&dir, Reference::Hover, &more, &cem),
            reference_cache(&dir, Reference::Hover, &config, &CemOptions::default()),
        ] {
            assert_ne!(key, cache);
        }
        // A damaged cache file is recomputed, not trusted.
        std::fs::write(&cache, "garbage").unwrap();
        assert_eq!(
            reference_evaluation(&dir, Reference::Hover, &config, &cem).unwrap(),
            first
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn claims_are_judged_from_the_csv() {
        let dir = std::env::temp_dir().join(format!("aris-claims-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("fig6")).unwrap();
        let mut csv = format!("{CSV_HEADER}\n");
        for (n, sac, ppo, hover, fixed, plan) in [
            (20.0, 500.0, 400.0, 300.0, 800.0, 1000.0),
            (40.0, 900.0, 950.0, 500.0, 1000.0, 2000.0),
        ] {
            for (series, v) in [
                ("SAC-PER / proposed", sac),
                ("PPO / proposed", ppo),
                ("hover (reference)", hover),
                ("go-to-best with fixed phases (reference)", fixed),
                ("planned (reference)", plan),
                ("go-to-best (reference)", plan - 100.0),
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
        assert!(
            ppo.reading.contains("SAC-PER 0.62–0.90, PPO 0.50–0.95") && ppo.reading.contains("not measured yet"),
            "{ppo:?}"
        );
        assert!(
            grows
                .reading
                .contains("go-to-best with fixed phases grows at 1 of 1 steps (800 → 1000)"),
            "{grows:?}"
        );
        assert_eq!(find("beats hover").holds, Some(true));
        assert!(find("planned").measured.contains("20: 0.50, 40: 0.45"));
        assert!(find("flight alone").measured.contains("20: 0.62, 40: 0.90"));
        assert_eq!(find("small K").holds, None, "fig8 is not built");
        // With seeds measured, the readings quote their spread (sample std of 800, 820, 840: 20).
        std::fs::create_dir_all(dir.join("fig4c")).unwrap();
        let mut csv = format!("{CSV_HEADER}\n");
        for (k, v) in [800.0, 820.0, 840.0].iter().enumerate() {
            csv += &format!("fig4c,seed {k},0,{v},1.0,2,0.0,8000.0,0.0,600,x\n");
        }
        std::fs::write(dir.join("fig4c/fig4c.csv"), csv).unwrap();
        let ppo = claims(&dir)
            .into_iter()
            .find(|c| c.claim.contains("beats PPO"))
            .unwrap();
        assert!(
            ppo.reading
                .contains("spread over 3 training seeds at the default point is ±20"),
            "{ppo:?}"
        );
        let report = report(&dir, Budget::Smoke, "../results/", None);
        assert!(report.contains("| what the runs suggest |"));
        assert!(report.contains("![fig6](../results/fig6/fig6.png)"));
        assert!(report.contains("### fig8\n\nNot built yet."));
        assert!(!report.contains("At the paper budget"), "no paper-budget figure yet");
        // The hybrid's row of fig4a is judged against fig6's references at N = 40.
        std::fs::create_dir_all(dir.join("fig4a")).unwrap();
        std::fs::write(
            dir.join("fig4a/fig4a.csv"),
            format!("{CSV_HEADER}\nfig4a,{SAC_PER_HYBRID},0,1900,1.0,2,0.0,8000.0,0.0,600,x\n"),
        )
        .unwrap();
        let hybrid = claims(&dir).into_iter().find(|c| c.claim.contains("hybrid")).unwrap();
        assert!(
            hybrid.measured.contains("÷ go-to-best 1.000, ÷ planned 0.950"),
            "1900 / 2000 at N = 40: {hybrid:?}"
        );
        // A figure built at the paper budget under results/paper gets its own section, with
        // the claims its data can judge and none of the others.
        std::fs::create_dir_all(dir.join("paper/fig4c")).unwrap();
        std::fs::copy(dir.join("fig4c/fig4c.csv"), dir.join("paper/fig4c/fig4c.csv")).unwrap();
        let text = super::report(&dir, Budget::Quick, "../results/", None);
        let paper = &text[text.find("## At the paper budget: fig4c").expect("paper section")..];
        assert!(paper.contains("![fig4c](../results/paper/fig4c/fig4c.png)"), "{paper}");
        assert!(
            !paper.contains("Not built yet") && !paper.contains("beats PPO"),
            "{paper}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
