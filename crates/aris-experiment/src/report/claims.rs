//! The paper's claims judged against the figures' committed CSVs: each [`Claim`] states the
//! paper's claim, the effect measured over training seeds with its 95% bootstrap interval
//! ([`crate::stats`]), and a verdict: holds (the interval on the paper's side), contradicted
//! (on the other side) or not distinguishable at this budget (it straddles the line).
//!
//! Invariants: every number comes from `results/{id}/{id}.csv`, `{id}_seeds.csv` and
//! `{id}_curves.csv`, never from an ignored run directory; a point whose policy breaks a limit
//! (infeasible) enters no verdict and is listed in the claim; a figure not built yet gives a
//! claim without a verdict, never a guess.

use crate::config::{Algo, PAPER_STEPS};
use crate::figures::{Arm, FigureId, SAC_PER, SAC_PER_FIXED, Series, curves_csv, evals_csv, figure_csv, seeds_csv};
use crate::rows::{CurveRow, FigureRow, SeedEvalRow, SeedRow, read_rows};
use crate::stats::{self, BOOTSTRAP_REPS, Interval, Verdict};
use aris_env::references::Reference;
use aris_env::{PhaseDesign, Scheme};
use std::path::Path;

/// What [`claims`] says of a figure that is not built.
pub(crate) const NOT_BUILT: &str = "not built yet";
/// What a claim on a built figure says when too few of its points are feasible to judge.
pub(crate) const NO_FEASIBLE: &str = "too few feasible points to judge (the infeasible ones are listed)";

/// One claim of the paper checked against our numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// The figure.
    pub figure: FigureId,
    /// The paper's claim.
    pub claim: String,
    /// The effect measured, with its interval.
    pub measured: String,
    /// The verdict; `None` when the data is missing or the claim cannot be tested here.
    pub verdict: Option<Verdict>,
    /// What the runs suggest, from the same numbers (empty when there is nothing to add).
    pub reading: String,
}

const GO_TO_BEST: Series = Series::Reference(Reference::GoToBest);
const GO_TO_BEST_FIXED: Series = Series::Reference(Reference::GoToBestFixed);
const PLANNED: Series = Series::Reference(Reference::Planned);
const PLANNED_FIXED: Series = Series::Reference(Reference::PlannedFixed);
const HOVER: Series = Series::Reference(Reference::Hover);
const PPO: Series = Series::Learned(Algo::Ppo, Arm::PROPOSED);
const RANDOM_PHASE: Series = Series::Learned(Algo::SacPer, Arm::RANDOM_PHASE);
const FIXED_RIS: Series = Series::Unlearned(Arm::Scheme(Scheme::Fixed, PhaseDesign::Optimized));
const NO_TILT: Series = Series::Learned(Algo::SacPer, Arm::Scheme(Scheme::NoTilt, PhaseDesign::Optimized));
const IGNORE_TILT: Series = Series::Learned(Algo::SacPer, Arm::Scheme(Scheme::IgnoreTilt, PhaseDesign::Optimized));
/// The paper's N, where fig6 meets the other figures' default point.
const DEFAULT_N: f64 = 40.0;
/// The seed of every bootstrap of the report (the report is reproducible byte for byte).
const SEED: u64 = 21;

/// A figure's committed numbers.
struct Data {
    rows: Vec<FigureRow>,
    seeds: Vec<SeedRow>,
    evals: Vec<SeedEvalRow>,
}

/// A series' scores at one point: the seeds' values (a reference: its one value).
#[derive(Debug, Clone, PartialEq)]
struct Scores {
    x: f64,
    values: Vec<f64>,
    feasible: bool,
}

impl Data {
    fn load(results: &Path, id: FigureId) -> Option<Self> {
        Some(Self {
            rows: read_rows(&figure_csv(results, id)).ok()?,
            seeds: read_rows(&seeds_csv(results, id)).unwrap_or_default(),
            evals: read_rows(&evals_csv(results, id)).unwrap_or_default(),
        })
    }

    /// The series' points in x order, with their seeds' sum-rates.
    fn line(&self, series: &Series) -> Vec<Scores> {
        let name = series.to_string();
        let mut v: Vec<Scores> = self
            .rows
            .iter()
            .filter(|r| r.series == name)
            .map(|r| {
                let seeds: Vec<f64> = self
                    .seeds
                    .iter()
                    .filter(|s| s.series == name && s.x == r.x)
                    .map(|s| s.mean_sum_rate)
                    .collect();
                Scores {
                    x: r.x,
                    values: if seeds.is_empty() { vec![r.mean_sum_rate] } else { seeds },
                    feasible: r.feasible,
                }
            })
            .collect();
        v.sort_by(|a, b| a.x.total_cmp(&b.x));
        v
    }

    fn at(&self, series: &Series, x: f64) -> Option<Scores> {
        self.line(series).into_iter().find(|p| p.x == x)
    }
}

/// The interval of mean(a) − mean(b) (a reference's single value resamples to itself).
fn difference(a: &[f64], b: &[f64]) -> Interval {
    stats::difference_interval(a, b, SEED)
}

/// The interval of mean(a) / mean(b).
fn ratio(a: &[f64], b: &[f64]) -> Interval {
    stats::bootstrap(
        &[&[a], &[b]],
        |g| stats::mean(g[0][0]) / stats::mean(g[1][0]),
        BOOTSTRAP_REPS,
        0.95,
        SEED,
    )
}

fn fmt(i: &Interval, digits: usize) -> String {
    format!(
        "{:.*} [{:.*}, {:.*}]",
        digits, i.estimate, digits, i.low, digits, i.high
    )
}

/// The verdict of several intervals that must all lie above `zero`: contradicted if any lies
/// below, holds if all lie above, else not distinguishable.
fn all_above(effects: &[Interval], zero: f64) -> Option<Verdict> {
    if effects.is_empty() {
        return None;
    }
    let v: Vec<Verdict> = effects.iter().map(|e| Verdict::of(e, zero)).collect();
    Some(if v.contains(&Verdict::Contradicted) {
        Verdict::Contradicted
    } else if v.iter().all(|&x| x == Verdict::Holds) {
        Verdict::Holds
    } else {
        Verdict::NotDistinguishable
    })
}

/// The infeasible points left out of a claim, as text ("" when none).
fn excluded(points: &[(&Series, &Scores)]) -> String {
    let out: Vec<String> = points
        .iter()
        .filter(|(_, p)| !p.feasible)
        .map(|(s, p)| format!("{s} at {}", p.x))
        .collect();
    if out.is_empty() {
        String::new()
    } else {
        format!("infeasible, left out: {}", out.join("; "))
    }
}

/// "A beats B" over the points both have feasible: the per-point differences and the
/// probability of improvement over the sweep (stratified bootstrap), judged on the latter.
/// A judged claim with `note` put before its reading.
fn with_note(note: &str, (m, v, r): (String, Option<Verdict>, String)) -> (String, Option<Verdict>, String) {
    (
        m,
        v,
        if r.is_empty() {
            note.into()
        } else {
            format!("{note}; {r}")
        },
    )
}

fn beats(data: &Data, a: &Series, b: &Series) -> Option<(String, Option<Verdict>, String)> {
    let (la, lb) = (data.line(a), data.line(b));
    let mut pairs = Vec::new();
    let mut left = Vec::new();
    for p in &la {
        let Some(q) = lb.iter().find(|q| q.x == p.x) else {
            continue;
        };
        if p.feasible && q.feasible {
            pairs.push((p, q));
        } else {
            left.push((a, p));
            left.push((b, q));
        }
    }
    if pairs.is_empty() {
        // Built, but no point where both are feasible: nothing to judge, and not "not built".
        return (!left.is_empty()).then(|| (NO_FEASIBLE.into(), None, excluded(&left)));
    }
    let xs: Vec<&[f64]> = pairs.iter().map(|(p, _)| p.values.as_slice()).collect();
    let ys: Vec<&[f64]> = pairs.iter().map(|(_, q)| q.values.as_slice()).collect();
    let poi = stats::improvement_interval(&xs, &ys, SEED);
    let diffs: Vec<String> = pairs
        .iter()
        .map(|(p, q)| format!("{}: {}", p.x, fmt(&difference(&p.values, &q.values), 0)))
        .collect();
    Some((
        format!(
            "P({a} > {b}) over {} points = {}; differences by point: {}",
            pairs.len(),
            fmt(&poi, 2),
            diffs.join(", ")
        ),
        Some(Verdict::of(&poi, 0.5)),
        excluded(&left),
    ))
}

/// "grows with x", judged step by step on consecutive feasible points.
fn grows(data: &Data, series: &Series) -> Option<(String, Option<Verdict>, String)> {
    let line = data.line(series);
    let feasible: Vec<&Scores> = line.iter().filter(|p| p.feasible).collect();
    let steps: Vec<(f64, f64, Interval)> = feasible
        .windows(2)
        .map(|w| (w[0].x, w[1].x, difference(&w[1].values, &w[0].values)))
        .collect();
    if steps.is_empty() {
        let left: Vec<(&Series, &Scores)> = line.iter().filter(|p| !p.feasible).map(|p| (series, p)).collect();
        return (!line.is_empty()).then(|| (NO_FEASIBLE.into(), None, excluded(&left)));
    }
    let effects: Vec<Interval> = steps.iter().map(|s| s.2).collect();
    let text: Vec<String> = steps
        .iter()
        .map(|(a, b, i)| format!("{a} → {b}: {}", fmt(i, 0)))
        .collect();
    let left: Vec<(&Series, &Scores)> = line.iter().map(|p| (series, p)).collect();
    Some((
        format!("{series}, step by step: {}", text.join(", ")),
        all_above(&effects, 0.0),
        excluded(&left),
    ))
}

/// Each seed's learning curve of `series` (fig4a's curves), in seed order, each by step.
fn seed_curves<'a>(curves: &'a [CurveRow], series: &str) -> Vec<Vec<&'a CurveRow>> {
    let mut by_seed: std::collections::BTreeMap<u64, Vec<&CurveRow>> = std::collections::BTreeMap::new();
    for c in curves.iter().filter(|c| c.series == series) {
        by_seed.entry(c.seed).or_default().push(c);
    }
    by_seed
        .into_values()
        .map(|mut c| {
            c.sort_by_key(|r| r.step);
            c
        })
        .collect()
}

/// The final smoothed training return of each seed of `series`.
fn final_returns(curves: &[CurveRow], series: &str) -> Vec<f64> {
    seed_curves(curves, series)
        .iter()
        .filter_map(|c| c.last().map(|r| r.smoothed_return))
        .collect()
}

/// The step from which a seed's smoothed return stays within ±5% of its final value.
fn settled_steps(curves: &[CurveRow], series: &str) -> Vec<f64> {
    seed_curves(curves, series)
        .iter()
        .filter_map(|c| {
            let last = c.last()?.smoothed_return;
            let band = 0.05 * last.abs();
            let i = c.iter().rposition(|r| (r.smoothed_return - last).abs() > band);
            Some(i.map_or(c[0].step, |i| c[(i + 1).min(c.len() - 1)].step) as f64)
        })
        .collect()
}

/// The claims of the paper's Section V (and a few of ours) against the figures under
/// `results`.
pub fn claims(results: &Path) -> Vec<Claim> {
    let mut out = Vec::new();
    let mut push = |figure: FigureId, claim: &str, judged: Option<(String, Option<Verdict>, String)>| {
        let (measured, verdict, reading) = judged.unwrap_or_else(|| (NOT_BUILT.into(), None, String::new()));
        out.push(Claim {
            figure,
            claim: claim.into(),
            measured,
            verdict,
            reading,
        })
    };

    // fig4a: the algorithms' final returns and convergence, from the committed curves.
    let curves: Option<Vec<CurveRow>> = read_rows(&curves_csv(results, FigureId::Fig4a))
        .ok()
        .filter(|c: &Vec<CurveRow>| !c.is_empty());
    let others = [Algo::Sac, Algo::Ppo, Algo::Ddpg];
    push(
        FigureId::Fig4a,
        "SAC-PER reaches the highest return of the four algorithms",
        curves.as_ref().and_then(|c| {
            let sac_per = final_returns(c, &Series::Algorithm(Algo::SacPer).to_string());
            if sac_per.is_empty() {
                return None;
            }
            let effects: Vec<(Algo, Interval)> = others
                .iter()
                .filter_map(|&a| {
                    let o = final_returns(c, &Series::Algorithm(a).to_string());
                    (!o.is_empty()).then(|| (a, difference(&sac_per, &o)))
                })
                .collect();
            let text: Vec<String> = effects
                .iter()
                .map(|(a, i)| format!("SAC-PER − {}: {}", a.label(), fmt(i, 0)))
                .collect();
            Some((
                format!(
                    "final training return (mean of the last 20 episodes), over {} seeds: {}",
                    sac_per.len(),
                    text.join(", ")
                ),
                all_above(&effects.iter().map(|e| e.1).collect::<Vec<_>>(), 0.0),
                "the training return of the recipe's MDP (metrics.csv, with the learner's reward)".into(),
            ))
        }),
    );
    push(
        FigureId::Fig4a,
        "SAC-PER converges first (about 150K steps; PPO and SAC about 200K; DDPG does not converge)",
        curves.as_ref().and_then(|c| {
            let length = c.iter().map(|r| r.step).max()?;
            let sac_per = settled_steps(c, &Series::Algorithm(Algo::SacPer).to_string());
            let effects: Vec<(Algo, Interval)> = [Algo::Sac, Algo::Ppo]
                .iter()
                .filter_map(|&a| {
                    let o = settled_steps(c, &Series::Algorithm(a).to_string());
                    (!o.is_empty() && !sac_per.is_empty()).then(|| (a, difference(&o, &sac_per)))
                })
                .collect();
            let text: Vec<String> = effects
                .iter()
                .map(|(a, i)| format!("{} settles later than SAC-PER by {} steps", a.label(), fmt(i, 0)))
                .collect();
            let testable = length >= PAPER_STEPS;
            Some((
                text.join("; "),
                if testable {
                    all_above(&effects.iter().map(|e| e.1).collect::<Vec<_>>(), 0.0)
                } else {
                    None
                },
                if testable {
                    "settled: the step from which the smoothed return stays within ±5% of its final value".into()
                } else {
                    format!("the runs are {length} steps long, shorter than the paper's convergence points: not testable at this budget")
                },
            ))
        }),
    );

    let f6 = Data::load(results, FigureId::Fig6);
    let f4a = Data::load(results, FigureId::Fig4a);
    // Ours, beside the paper's training-return claim: the evaluated policies (best.ckpt,
    // deterministic, the evaluation seeds), the number every other figure compares.
    let sac_per_algo = Series::Algorithm(Algo::SacPer);
    push(
        FigureId::Fig4a,
        "(ours) SAC-PER's evaluated policy beats those of SAC, PPO and DDPG (best.ckpt, the evaluation seeds)",
        f4a.as_ref().and_then(|d| {
            let p = d.at(&sac_per_algo, 0.0)?;
            let mut left = vec![(&sac_per_algo, p.clone())];
            let mut effects = Vec::new();
            let others: Vec<Series> = others.iter().map(|&a| Series::Algorithm(a)).collect();
            for o in &others {
                let Some(q) = d.at(o, 0.0) else { continue };
                if p.feasible && q.feasible {
                    effects.push((o, difference(&p.values, &q.values)));
                }
                left.push((o, q));
            }
            let left: Vec<(&Series, &Scores)> = left.iter().map(|(s, q)| (*s, q)).collect();
            if effects.is_empty() {
                return Some((NO_FEASIBLE.into(), None, excluded(&left)));
            }
            let text: Vec<String> = effects
                .iter()
                .map(|(o, i)| format!("SAC-PER − {o}: {}", fmt(i, 1)))
                .collect();
            Some((
                format!("evaluated sum-rate, over {} seeds: {}", p.values.len(), text.join(", ")),
                all_above(&effects.iter().map(|e| e.1).collect::<Vec<_>>(), 0.0),
                excluded(&left),
            ))
        }),
    );
    push(
        FigureId::Fig4a,
        "(ours) the aris recipe against the paper's MDP (SAC-PER, evaluated policies)",
        f4a.as_ref().and_then(|d| {
            let (p, q) = (d.at(&sac_per_algo, 0.0)?, d.at(&Series::PaperMdp, 0.0)?);
            if !(p.feasible && q.feasible) {
                return Some((
                    NO_FEASIBLE.into(),
                    None,
                    excluded(&[(&sac_per_algo, &p), (&Series::PaperMdp, &q)]),
                ));
            }
            Some((
                format!(
                    "{sac_per_algo} ÷ {}: {}",
                    Series::PaperMdp,
                    fmt(&ratio(&p.values, &q.values), 2)
                ),
                None,
                "the recipe holds the tilt within 0.33 rad, projects each slot into the safe set and keeps the \
                 phases fixed (configs/aris.toml)"
                    .into(),
            ))
        }),
    );
    push(
        FigureId::Fig6,
        "SAC-PER beats PPO in sum-rate (at every N), by up to 14.4%",
        f6.as_ref().and_then(|d| beats(d, &SAC_PER, &PPO)),
    );
    for (id, what) in [
        (FigureId::Fig6, "N"),
        (FigureId::Fig7a, "M"),
        (FigureId::Fig7b, "P_max"),
    ] {
        push(
            id,
            &format!("sum-rate grows with {what}"),
            Data::load(results, id).and_then(|d| grows(&d, &SAC_PER)),
        );
    }
    push(
        FigureId::Fig10b,
        "sum-rate grows with the energy budget",
        Data::load(results, FigureId::Fig10b).and_then(|mut d| {
            // One series per point: read them as one line.
            let name = "SAC-PER over E_max".to_string();
            for r in &mut d.rows {
                r.series = name.clone();
            }
            for s in &mut d.seeds {
                s.series = name.clone();
            }
            grows(&d, &Series::Variant(name))
        }),
    );
    for id in [FigureId::Fig6, FigureId::Fig7a, FigureId::Fig7b, FigureId::Fig8] {
        let data = Data::load(results, id);
        for (baseline, what) in [(&RANDOM_PHASE, "random phase"), (&FIXED_RIS, "the fixed RIS")] {
            push(
                id,
                &format!("the proposed scheme beats {what} (both with phases designed per slot where they can be)"),
                data.as_ref().and_then(|d| beats(d, &SAC_PER, baseline)).map(|j| {
                    if baseline != &FIXED_RIS {
                        return j;
                    }
                    with_note(
                        "the fixed RIS hovers at its point (60, 60) from the first slot, while every flying \
                                scheme starts at (20, 20) and spends its first slots in transit (docs/rl.md)",
                        j,
                    )
                }),
            );
        }
    }
    push(
        FigureId::Fig8,
        "sum-rate is highest for small K",
        Data::load(results, FigureId::Fig8).and_then(|d| {
            let line: Vec<Scores> = d.line(&SAC_PER).into_iter().filter(|p| p.feasible).collect();
            let first = line.first()?;
            let effects: Vec<(f64, Interval)> = line[1..]
                .iter()
                .map(|p| (p.x, difference(&first.values, &p.values)))
                .collect();
            let text: Vec<String> = effects
                .iter()
                .map(|(x, i)| format!("K = {} minus K = {x}: {}", first.x, fmt(i, 0)))
                .collect();
            Some((
                text.join(", "),
                all_above(&effects.iter().map(|e| e.1).collect::<Vec<_>>(), 0.0),
                "with zero forcing each added user (K ≤ M) adds a stream, so the sum-rate need not fall with K".into(),
            ))
        }),
    );
    let f9 = Data::load(results, FigureId::Fig9);
    for (baseline, what) in [(&NO_TILT, "no-tilt"), (&IGNORE_TILT, "ignore-tilt")] {
        push(
            FigureId::Fig9,
            &format!("the proposed scheme beats {what} (all with phases designed per slot)"),
            f9.as_ref().and_then(|d| {
                beats(d, &SAC_PER, baseline).map(|j| {
                    let note = if baseline == &NO_TILT {
                        "no-tilt is a gimballed RIS (always level), which no attitude can hurt: in physics it bounds \
                         the proposed scheme from above; ignore-tilt is the test of tilt awareness"
                    } else {
                        "ignore-tilt flies a policy trained on a level RIS and designs its phases on the level-RIS \
                         channel: the test of tilt awareness"
                    };
                    with_note(note, j)
                })
            }),
        );
    }
    push(
        FigureId::Fig9,
        "the proposed scheme's gain over ignore-tilt is largest at low altitude",
        f9.as_ref().and_then(|d| {
            let (p, it) = (d.line(&SAC_PER), d.line(&IGNORE_TILT));
            let both: Vec<(&Scores, &Scores)> = p
                .iter()
                .filter_map(|a| it.iter().find(|b| b.x == a.x).map(|b| (a, b)))
                .filter(|(a, b)| a.feasible && b.feasible)
                .collect();
            if both.len() < 2 {
                // Built, but fewer than two heights where both are feasible: say so.
                let left: Vec<(&Series, &Scores)> = p
                    .iter()
                    .map(|a| (&SAC_PER, a))
                    .chain(it.iter().map(|b| (&IGNORE_TILT, b)))
                    .collect();
                return (!p.is_empty()).then(|| (NO_FEASIBLE.into(), None, excluded(&left)));
            }
            let ((lp, li), (hp, hi)) = (both.first()?, both.last()?);
            let e = stats::bootstrap(
                &[&[&lp.values], &[&li.values], &[&hp.values], &[&hi.values]],
                |g| (stats::mean(g[0][0]) - stats::mean(g[1][0])) - (stats::mean(g[2][0]) - stats::mean(g[3][0])),
                BOOTSTRAP_REPS,
                0.95,
                SEED,
            );
            Some((
                format!("gain at H = {} m minus gain at H = {} m: {}", lp.x, hp.x, fmt(&e, 0)),
                Some(Verdict::of(&e, 0.0)),
                String::new(),
            ))
        }),
    );
    // Ours: the yardsticks, as ratios.
    // Judged on fig6 at N = 40, or where fig6 is not built (the paper budget) on fig4a, whose
    // searched-phase series and references are the same point.
    let (target_figure, target) = match &f6 {
        Some(d) => (FigureId::Fig6, Some((d, DEFAULT_N))),
        None => (FigureId::Fig4a, f4a.as_ref().map(|d| (d, 0.0))),
    };
    push(
        target_figure,
        "(ours, a target of issue 21) SAC-PER with phases searched per slot reaches ≥ 0.98× go-to-best at N = 40",
        target.and_then(|(d, x)| {
            let (p, g) = (d.at(&SAC_PER, x)?, d.at(&GO_TO_BEST, x)?);
            let r = ratio(&p.values, &g.values);
            Some((
                format!("÷ go-to-best: {}", fmt(&r, 3)),
                if p.feasible { Some(Verdict::of(&r, 0.98)) } else { None },
                "go-to-best flies to the best hover point and searches each slot's phases as the learned flight's \
                 slots do: the attainable yardstick of a scheme that designs its phases from the slot's channel"
                    .into(),
            ))
        }),
    );
    push(
        FigureId::Fig6,
        "(ours; the quick budget must pass it) the learned policy beats hover by at least 10% at every N",
        f6.as_ref().and_then(|d| {
            let (p, h) = (d.line(&SAC_PER_FIXED), d.line(&HOVER));
            let effects: Vec<(f64, Interval)> = p
                .iter()
                .filter(|a| a.feasible)
                .filter_map(|a| {
                    h.iter()
                        .find(|b| b.x == a.x)
                        .map(|b| (a.x, ratio(&a.values, &b.values)))
                })
                .collect();
            let text: Vec<String> = effects.iter().map(|(x, i)| format!("{x}: {}", fmt(i, 2))).collect();
            (!effects.is_empty()).then(|| {
                (
                    format!("{SAC_PER_FIXED} ÷ hover by N: {}", text.join(", ")),
                    all_above(&effects.iter().map(|e| e.1).collect::<Vec<_>>(), 1.1),
                    "hover with phases π against flight with phases π: flight alone".into(),
                )
            })
        }),
    );
    for (claim, series, reference, note) in [
        (
            "(ours) how much of what flight alone attains the learned flight reaches",
            &SAC_PER_FIXED,
            &GO_TO_BEST_FIXED,
            "both keep every sub-surface at π: flight alone",
        ),
        (
            "(ours) how much of the best open-loop flight without channel state the learned flight reaches",
            &SAC_PER_FIXED,
            &PLANNED_FIXED,
            "the CEM planner over the flight alone",
        ),
        (
            "(ours) how close the learned flight with searched phases comes to the planned reference",
            &SAC_PER,
            &PLANNED,
            "both search each slot's phases; planned is the best open-loop flight the CEM search finds",
        ),
    ] {
        push(
            FigureId::Fig6,
            claim,
            f6.as_ref().and_then(|d| {
                let (a, b) = (d.line(series), d.line(reference));
                let text: Vec<String> = a
                    .iter()
                    .filter(|p| p.feasible)
                    .filter_map(|p| {
                        b.iter()
                            .find(|q| q.x == p.x)
                            .map(|q| format!("{}: {}", p.x, fmt(&ratio(&p.values, &q.values), 2)))
                    })
                    .collect();
                (!text.is_empty()).then(|| {
                    (
                        format!("{series} ÷ {reference} by N: {}", text.join(", ")),
                        None,
                        note.into(),
                    )
                })
            }),
        );
    }
    out
}

/// An infeasible point of a figure, for the report's list.
#[derive(Debug, Clone, PartialEq)]
pub struct Infeasible {
    /// The figure.
    pub figure: FigureId,
    /// The point.
    pub row: FigureRow,
    /// Each infeasible seed of a learned point: (seed, its feasible periodic evaluations, all
    /// of them). None feasible means no checkpoint of the run kept the limits on the selection
    /// seeds (the learner, not the choice of `best.ckpt`); some feasible means a choice that
    /// puts feasibility first might have kept a feasible one.
    pub seeds: Vec<(u64, usize, usize)>,
}

/// Every infeasible point of the figures under `results`, with its infeasible seeds' periodic
/// evaluations (`{id}_evals.csv`).
pub fn infeasible_points(results: &Path) -> Vec<Infeasible> {
    let mut out = Vec::new();
    for id in FigureId::ALL {
        let Some(d) = Data::load(results, id) else { continue };
        for row in d.rows.iter().filter(|r| !r.feasible) {
            let seeds = d
                .seeds
                .iter()
                .filter(|s| s.series == row.series && s.x == row.x && !s.feasible)
                .map(|s| {
                    let evals: Vec<&SeedEvalRow> = d
                        .evals
                        .iter()
                        .filter(|e| e.series == s.series && e.x == s.x && e.seed == s.seed)
                        .collect();
                    (s.seed, evals.iter().filter(|e| e.feasible).count(), evals.len())
                })
                .collect();
            out.push(Infeasible {
                figure: id,
                row: row.clone(),
                seeds,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, id: FigureId, rows: &[(&str, f64, &[f64], bool)]) {
        std::fs::create_dir_all(dir.join(id.as_str())).unwrap();
        let mut fig = Vec::new();
        let mut seeds = Vec::new();
        for &(series, x, values, feasible) in rows {
            let ci = stats::mean_interval(values, 0);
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
        crate::rows::write_rows(&figure_csv(dir, id), &fig).unwrap();
        crate::rows::write_rows(&seeds_csv(dir, id), &seeds).unwrap();
    }

    #[test]
    fn the_target_is_judged_on_fig4a_where_fig6_is_not_built() {
        // The paper budget builds fig4a alone: its searched-phase series and go-to-best are the
        // target's point.
        let dir = std::env::temp_dir().join(format!("aris-claims-target-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let (sac, gtb) = (SAC_PER.to_string(), GO_TO_BEST.to_string());
        write(
            &dir,
            FigureId::Fig4a,
            &[
                (&sac, 0.0, &[2050.0, 2080.0, 2070.0, 2060.0, 2090.0], true),
                (&gtb, 0.0, &[2000.0], true),
            ],
        );
        let c = claims(&dir);
        let target = c.iter().find(|c| c.claim.contains("0.98×")).unwrap();
        assert_eq!(target.figure, FigureId::Fig4a, "{target:?}");
        assert!(target.measured.contains("1.035"), "{target:?}");
        assert_eq!(target.verdict, Some(Verdict::Holds), "{target:?}");
        // With fig6 built beside it, fig6 judges it.
        write(
            &dir,
            FigureId::Fig6,
            &[
                (&sac, 40.0, &[930.0, 940.0, 920.0, 935.0, 925.0], true),
                (&gtb, 40.0, &[950.0], true),
            ],
        );
        let c = claims(&dir);
        let target = c.iter().find(|c| c.claim.contains("0.98×")).unwrap();
        assert_eq!(target.figure, FigureId::Fig6, "{target:?}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn fig4a_compares_the_evaluated_learners_and_the_recipe_on_feasible_points() {
        let dir = std::env::temp_dir().join(format!("aris-claims-learners-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let name = |a: Algo| Series::Algorithm(a).to_string();
        let paper = Series::PaperMdp.to_string();
        let fig = |ppo: f64, paper_feasible: bool| {
            write(
                &dir,
                FigureId::Fig4a,
                &[
                    (
                        &name(Algo::SacPer),
                        0.0,
                        &[1340.0, 1350.0, 1345.0, 1335.0, 1342.0],
                        true,
                    ),
                    (&name(Algo::Sac), 0.0, &[1300.0, 1310.0, 1305.0, 1295.0, 1302.0], true),
                    (
                        &name(Algo::Ppo),
                        0.0,
                        &[ppo, ppo + 10.0, ppo + 5.0, ppo - 5.0, ppo + 2.0],
                        true,
                    ),
                    (&name(Algo::Ddpg), 0.0, &[1200.0, 1210.0, 1205.0, 1195.0, 1202.0], false),
                    (&paper, 0.0, &[1100.0, 1120.0, 1110.0, 1090.0, 1130.0], paper_feasible),
                ],
            )
        };
        let find = |c: &[Claim], what: &str| c.iter().find(|c| c.claim.contains(what)).unwrap().clone();
        // SAC-PER above SAC and PPO: holds; DDPG's infeasible point is left out and named.
        fig(1200.0, true);
        let c = claims(&dir);
        let learners = find(&c, "evaluated policy beats");
        assert_eq!(learners.verdict, Some(Verdict::Holds), "{learners:?}");
        assert!(learners.measured.contains("SAC-PER − SAC: 40.0 ["), "{learners:?}");
        assert!(!learners.measured.contains("DDPG"), "{learners:?}");
        assert!(
            learners.reading.contains("infeasible, left out: DDPG at 0"),
            "{learners:?}"
        );
        let recipe = find(&c, "against the paper's MDP");
        assert!(recipe.measured.contains("÷ SAC-PER (paper MDP): 1.21"), "{recipe:?}");
        assert_eq!(recipe.verdict, None, "a ratio of ours, no claim to judge");
        // PPO above SAC-PER: contradicted; an infeasible paper MDP gives no ratio.
        fig(1400.0, false);
        let c = claims(&dir);
        assert_eq!(find(&c, "evaluated policy beats").verdict, Some(Verdict::Contradicted));
        let recipe = find(&c, "against the paper's MDP");
        assert_eq!(recipe.measured, NO_FEASIBLE, "{recipe:?}");
        assert!(recipe.reading.contains("SAC-PER (paper MDP) at 0"), "{recipe:?}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn verdicts_come_from_intervals_over_seeds_and_skip_infeasible_points() {
        let dir = std::env::temp_dir().join(format!("aris-claims-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let sac = SAC_PER.to_string();
        let ppo = PPO.to_string();
        let random = RANDOM_PHASE.to_string();
        let gtb = GO_TO_BEST.to_string();
        write(
            &dir,
            FigureId::Fig6,
            &[
                (&sac, 20.0, &[500.0, 510.0, 520.0, 505.0, 515.0], true),
                (&sac, 40.0, &[900.0, 960.0, 930.0, 910.0, 950.0], true),
                (&sac, 80.0, &[100.0, 110.0, 120.0, 105.0, 115.0], false),
                (&ppo, 20.0, &[400.0, 600.0, 450.0, 550.0, 500.0], true),
                (&ppo, 40.0, &[900.0, 950.0, 940.0, 930.0, 920.0], true),
                (&ppo, 80.0, &[900.0, 950.0, 940.0, 930.0, 920.0], true),
                (&random, 20.0, &[300.0, 310.0, 320.0, 305.0, 315.0], true),
                (&random, 40.0, &[600.0, 610.0, 620.0, 605.0, 615.0], true),
                (&gtb, 40.0, &[950.0], true),
            ],
        );
        let c = claims(&dir);
        let find = |text: &str| c.iter().find(|c| c.claim.contains(text)).unwrap().clone();
        // 500-520 then 900-960: both steps judged on feasible points only (80 is infeasible).
        let grows = find("grows with N");
        assert_eq!(grows.verdict, Some(Verdict::Holds), "{grows:?}");
        assert!(grows.reading.contains("infeasible, left out"), "{grows:?}");
        assert!(grows.measured.contains("20 → 40"), "{grows:?}");
        // Against PPO the two feasible points are a tie in probability: not distinguishable.
        let ppo_claim = find("beats PPO");
        assert_eq!(ppo_claim.verdict, Some(Verdict::NotDistinguishable), "{ppo_claim:?}");
        assert!(
            ppo_claim.reading.contains("80"),
            "the infeasible point is named: {ppo_claim:?}"
        );
        // Random phase is beaten at every seed of every point.
        let random_claim = c
            .iter()
            .find(|c| c.figure == FigureId::Fig6 && c.claim.contains("beats random phase"))
            .unwrap();
        assert_eq!(random_claim.verdict, Some(Verdict::Holds), "{random_claim:?}");
        assert!(
            random_claim.measured.contains("= 1.00 [1.00, 1.00]"),
            "{random_claim:?}"
        );
        // 930 / 950 = 0.979: the interval straddles 0.98.
        let target = find("0.98×");
        assert!(target.measured.contains("0.979"), "{target:?}");
        assert_eq!(target.verdict, Some(Verdict::NotDistinguishable), "{target:?}");
        assert_eq!(find("small K").verdict, None, "fig8 is not built");
        assert_eq!(find("small K").measured, NOT_BUILT);
        // A built figure whose points are all infeasible judges nothing and says so (it is
        // not "not built"), naming the points.
        write(
            &dir,
            FigureId::Fig7a,
            &[
                (&sac, 8.0, &[500.0, 510.0, 520.0, 505.0, 515.0], false),
                (&sac, 16.0, &[900.0, 960.0, 930.0, 910.0, 950.0], false),
                (&random, 8.0, &[300.0, 310.0, 320.0, 305.0, 315.0], false),
            ],
        );
        let c = claims(&dir);
        let m = c
            .iter()
            .find(|c| c.figure == FigureId::Fig7a && c.claim.contains("grows with M"))
            .unwrap();
        assert_eq!((m.measured.as_str(), m.verdict), (NO_FEASIBLE, None), "{m:?}");
        assert!(m.reading.contains("at 8") && m.reading.contains("at 16"), "{m:?}");
        let r = c
            .iter()
            .find(|c| c.figure == FigureId::Fig7a && c.claim.contains("beats random phase"))
            .unwrap();
        assert_eq!(r.measured, NO_FEASIBLE, "{r:?}");
        // Seed 1 at fig6's infeasible N = 80 had one feasible checkpoint of three; seed 2 none.
        let eval = |seed: u64, step: u64, feasible: bool| SeedEvalRow {
            figure: "fig6".into(),
            series: sac.clone(),
            x: 80.0,
            seed,
            step,
            feasible,
            ..Default::default()
        };
        let evals = [
            eval(1, 100, false),
            eval(1, 200, true),
            eval(1, 300, false),
            eval(2, 100, false),
            eval(2, 200, false),
        ];
        crate::rows::write_rows(&evals_csv(&dir, FigureId::Fig6), &evals).unwrap();
        let bad = infeasible_points(&dir);
        assert_eq!(bad.len(), 4);
        assert_eq!((bad[0].figure, bad[0].row.x), (FigureId::Fig6, 80.0));
        assert_eq!(&bad[0].seeds[..2], &[(1, 1, 3), (2, 0, 2)], "{:?}", bad[0]);
        assert_eq!(bad[0].seeds[2], (3, 0, 0), "a seed without evaluations");
        let report = crate::report::reproduction(&dir, crate::Budget::Smoke, "../results/", None);
        assert!(report.contains("| 1: 1 / 3, 2: 0 / 2, 3: no evaluations,"), "{report}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn fig4a_is_judged_from_the_committed_curves() {
        let dir = std::env::temp_dir().join(format!("aris-claims-4a-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("fig4a")).unwrap();
        let mut rows = Vec::new();
        for (algo, level) in [
            (Algo::SacPer, 1000.0),
            (Algo::Sac, 900.0),
            (Algo::Ppo, 500.0),
            (Algo::Ddpg, 700.0),
        ] {
            for seed in 1..=5u64 {
                for k in 1..=10u64 {
                    rows.push(CurveRow {
                        figure: "fig4a".into(),
                        series: Series::Algorithm(algo).to_string(),
                        seed,
                        episode: 10 * k,
                        step: 600 * k,
                        smoothed_return: level * (k as f64 / 10.0) + seed as f64,
                    });
                }
            }
        }
        crate::rows::write_rows(&curves_csv(&dir, FigureId::Fig4a), &rows).unwrap();
        let c = claims(&dir);
        let best = c.iter().find(|c| c.claim.contains("highest return")).unwrap();
        assert_eq!(best.verdict, Some(Verdict::Holds), "{best:?}");
        assert!(best.measured.contains("SAC-PER − SAC: 100 ["), "{best:?}");
        let conv = c.iter().find(|c| c.claim.contains("converges first")).unwrap();
        assert_eq!(conv.verdict, None, "6000-step runs cannot test it: {conv:?}");
        assert!(conv.reading.contains("not testable"), "{conv:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
