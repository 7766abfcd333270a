//! The paper's claims judged against the figures' committed CSVs: each [`Claim`] states the
//! paper's claim, the effect measured over training seeds with its 95% interval
//! ([`crate::stats::linear`]), the comparisons that bear its verdict with their raw and
//! Holm-adjusted evidence ([`super::judge`]), and a verdict: holds, contradicted, or not
//! distinguishable at this budget.
//!
//! Invariants: every number comes from `results/{id}/{id}.csv`, `{id}_seeds.csv` and
//! `{id}_curves.csv`, never from an ignored run directory; a point whose policy breaks a limit
//! (infeasible) enters no verdict and is listed in the claim; a figure not built yet gives a
//! claim without a verdict, never a guess; a claim whose runs another figure's claim judged
//! says so and is not counted twice.

use super::judge::{self, Comparison, Judged};
use crate::config::{Algo, PAPER_STEPS};
use crate::figures::{Arm, FigureId, SAC_PER, SAC_PER_FIXED, Series, curves_csv, evals_csv, figure_csv, seeds_csv};
use crate::rows::{CurveRow, FigureRow, SeedEvalRow, SeedRow, read_rows};
use crate::stats::{self, Interval, Verdict};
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
    /// The verdict; `None` when the data is missing, the claim cannot be tested here, or it
    /// repeats another figure's claim.
    pub verdict: Option<Verdict>,
    /// What the runs suggest, from the same numbers (empty when there is nothing to add).
    pub reading: String,
    /// The comparisons that bear the verdict (none for a claim without one).
    pub comparisons: Vec<Comparison>,
    /// The claim of another figure whose runs these are ("fig6: \"...\""), if any.
    pub repeats: Option<String>,
}

impl Judged for Claim {
    fn figure_name(&self) -> &str {
        self.figure.as_str()
    }
    fn comparisons_mut(&mut self) -> &mut Vec<Comparison> {
        &mut self.comparisons
    }
    fn set_repeats(&mut self, earlier: String) {
        self.repeats = Some(earlier);
    }
    fn repeats(&self) -> bool {
        self.repeats.is_some()
    }
    fn claim_text(&self) -> &str {
        &self.claim
    }
}

const GO_TO_BEST: Series = Series::Reference(Reference::GoToBest);
const GO_TO_BEST_FIXED: Series = Series::Reference(Reference::GoToBestFixed);
const PLANNED: Series = Series::Reference(Reference::Planned);
const PLANNED_FIXED: Series = Series::Reference(Reference::PlannedFixed);
const HOVER: Series = Series::Reference(Reference::Hover);
const PPO: Series = Series::Learned(Algo::Ppo, Arm::PROPOSED);
const RANDOM_PHASE: Series = Series::Learned(Algo::SacPer, Arm::RANDOM_PHASE);
const FIXED_RIS: Series = Series::Unlearned(Arm::Scheme(Scheme::Fixed, PhaseDesign::Optimized));
const FROM_HOVER_POINT: Series = Series::Learned(Algo::SacPer, Arm::FromHoverPoint(PhaseDesign::Optimized));
const NO_TILT: Series = Series::Learned(Algo::SacPer, Arm::Scheme(Scheme::NoTilt, PhaseDesign::Optimized));
const IGNORE_TILT: Series = Series::Learned(Algo::SacPer, Arm::Scheme(Scheme::IgnoreTilt, PhaseDesign::Optimized));
/// The paper's N, where fig6 meets the other figures' default point.
const DEFAULT_N: f64 = 40.0;
/// A settling step in the last tenth of the run is censored: the seed may not have settled.
const CENSORED_TAIL: f64 = 0.1;

/// A figure's committed numbers.
struct Data {
    rows: Vec<FigureRow>,
    seeds: Vec<SeedRow>,
    evals: Vec<SeedEvalRow>,
}

/// A series' scores at one point: the seeds' values (a reference: its one value) and the
/// seeds' run directories.
#[derive(Debug, Clone, PartialEq)]
struct Scores {
    x: f64,
    values: Vec<f64>,
    feasible: bool,
    runs: Vec<String>,
    /// A learned point with a single seed: its one value is no reference, and no interval
    /// can be drawn from it ([`guarded`]).
    single_seed: bool,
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
                let seeds: Vec<&SeedRow> = self.seeds.iter().filter(|s| s.series == name && s.x == r.x).collect();
                Scores {
                    x: r.x,
                    values: if seeds.is_empty() {
                        vec![r.mean_sum_rate]
                    } else {
                        seeds.iter().map(|s| s.mean_sum_rate).collect()
                    },
                    feasible: r.feasible,
                    single_seed: seeds.len() == 1,
                    runs: seeds
                        .iter()
                        .filter(|s| !s.source.is_empty())
                        .map(|s| format!("{}#{}", s.source, s.seed))
                        .collect(),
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

/// What a judge returns: the text of the effect, the comparisons bearing the verdict (none:
/// the claim has no verdict), and the reading.
struct Judgement {
    measured: String,
    comparisons: Vec<Comparison>,
    reading: String,
}

impl Judgement {
    fn new(measured: impl Into<String>, comparisons: Vec<Comparison>, reading: impl Into<String>) -> Self {
        Self {
            measured: measured.into(),
            comparisons,
            reading: reading.into(),
        }
    }

    /// The judgement with `note` put before its reading.
    fn with_note(mut self, note: &str) -> Self {
        self.reading = if self.reading.is_empty() {
            note.into()
        } else {
            format!("{note}; {}", self.reading)
        };
        self
    }
}

fn fmt(i: &Interval, digits: usize) -> String {
    format!(
        "{:.*} [{:.*}, {:.*}]",
        digits, i.estimate, digits, i.low, digits, i.high
    )
}

/// The runs of every point given.
fn runs_of(points: &[&Scores]) -> Vec<String> {
    points.iter().flat_map(|p| p.runs.iter().cloned()).collect()
}

/// `test` with its evidence void (p = 1) where `single_seed`: a learned series of one seed,
/// whose one value `stats` would read as a deterministic reference.
fn void_if(single_seed: bool, mut test: stats::Test) -> stats::Test {
    if single_seed {
        test.p = 1.0;
    }
    test
}

/// A comparison over `points` ([`void_if`] one of them is a learned point of a single seed).
fn guarded(label: impl Into<String>, test: stats::Test, points: &[&Scores]) -> Comparison {
    let single = points.iter().any(|p| p.single_seed);
    Comparison::new(label, void_if(single, test), runs_of(points))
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

/// "A beats B" over the points both have feasible, judged on the mean over those points of
/// the difference of means (one comparison; a reference's one value adds no variance), with
/// the per-point differences and the probability of improvement beside it.
fn beats(data: &Data, a: &Series, b: &Series) -> Option<Judgement> {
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
        return (!left.is_empty()).then(|| Judgement::new(NO_FEASIBLE, vec![], excluded(&left)));
    }
    let w = 1.0 / pairs.len() as f64;
    let groups: Vec<(&[f64], f64)> = pairs
        .iter()
        .flat_map(|(p, q)| [(p.values.as_slice(), w), (q.values.as_slice(), -w)])
        .collect();
    let test = stats::linear(&groups, 0.0);
    let xs: Vec<&[f64]> = pairs.iter().map(|(p, _)| p.values.as_slice()).collect();
    let ys: Vec<&[f64]> = pairs.iter().map(|(_, q)| q.values.as_slice()).collect();
    let poi = stats::probability_of_improvement(&xs, &ys);
    let diffs: Vec<String> = pairs
        .iter()
        .map(|(p, q)| format!("{}: {}", p.x, fmt(&stats::difference_interval(&p.values, &q.values), 0)))
        .collect();
    let points: Vec<&Scores> = pairs.iter().flat_map(|(p, q)| [*p, *q]).collect();
    Some(Judgement::new(
        format!(
            "{a} − {b}, mean over {} points: {}; by point: {}; P({a} > {b}) = {poi:.2}",
            pairs.len(),
            fmt(&test.effect, 0),
            diffs.join(", ")
        ),
        vec![guarded(
            format!("mean difference over {} points", pairs.len()),
            test,
            &points,
        )],
        excluded(&left),
    ))
}

/// "grows with x", judged on the least-squares slope over every feasible point and seed, with
/// Kendall's τ and the step-by-step differences beside it.
fn grows(data: &Data, series: &Series, unit: &str) -> Option<Judgement> {
    let line = data.line(series);
    let feasible: Vec<&Scores> = line.iter().filter(|p| p.feasible).collect();
    let left: Vec<(&Series, &Scores)> = line.iter().map(|p| (series, p)).collect();
    let (xs, ys): (Vec<f64>, Vec<f64>) = feasible
        .iter()
        .flat_map(|p| p.values.iter().map(move |&v| (p.x, v)))
        .unzip();
    if feasible.len() < 2 || xs.len() < 3 {
        return (!line.is_empty()).then(|| Judgement::new(NO_FEASIBLE, vec![], excluded(&left)));
    }
    let test = stats::slope(&xs, &ys, 0.0);
    let (tau, p_tau) = stats::kendall(&xs, &ys);
    let steps: Vec<String> = feasible
        .windows(2)
        .map(|w| {
            format!(
                "{} → {}: {}",
                w[0].x,
                w[1].x,
                fmt(&stats::difference_interval(&w[1].values, &w[0].values), 0)
            )
        })
        .collect();
    Some(Judgement::new(
        format!(
            "{series}: slope {} per {unit} over {} points and {} runs; Kendall τ = {tau:.2} (p = {}); step by step: {}",
            fmt(&test.effect, 2),
            feasible.len(),
            xs.len(),
            judge::p_text(p_tau),
            steps.join(", ")
        ),
        vec![guarded("slope", test, &feasible)],
        excluded(&left),
    ))
}

/// Each seed's learning curve of `series` (fig4a's curves), in seed order, each by step.
fn seed_curves<'a>(curves: &'a [CurveRow], series: &Series) -> Vec<Vec<&'a CurveRow>> {
    let series = series.to_string();
    let series = series.as_str();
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
fn final_returns(curves: &[CurveRow], series: &Series) -> Vec<f64> {
    seed_curves(curves, series)
        .iter()
        .filter_map(|c| c.last().map(|r| r.smoothed_return))
        .collect()
}

/// Each seed's settling step (from which its smoothed return stays within ±5% of its final
/// value), and whether it is censored: in the run's last tenth, where the seed may not have
/// settled at all (the step is then a lower bound).
fn settled_steps(curves: &[CurveRow], series: &Series, length: u64) -> Vec<(f64, bool)> {
    seed_curves(curves, series)
        .iter()
        .filter_map(|c| {
            let last = c.last()?.smoothed_return;
            let band = 0.05 * last.abs();
            let i = c.iter().rposition(|r| (r.smoothed_return - last).abs() > band);
            let step = i.map_or(c[0].step, |i| c[(i + 1).min(c.len() - 1)].step) as f64;
            Some((step, step > (1.0 - CENSORED_TAIL) * length as f64))
        })
        .collect()
}

/// The settling steps as text: "mean [interval]", or "≥ mean (k of n censored)".
fn settled_text(steps: &[(f64, bool)]) -> String {
    let v: Vec<f64> = steps.iter().map(|s| s.0).collect();
    let censored = steps.iter().filter(|s| s.1).count();
    let i = stats::mean_interval(&v);
    if censored == 0 {
        fmt(&i, 0)
    } else {
        format!("≥ {:.0} ({censored} of {} seeds censored)", i.estimate, v.len())
    }
}

/// Several comparisons of `a` against each of `others` at one point (`a` − other, above 0).
fn against_each(a: &Scores, others: &[(Series, Scores)], digits: usize, what: &str) -> (String, Vec<Comparison>) {
    let mut text = Vec::new();
    let mut out = Vec::new();
    for (o, q) in others {
        let t = stats::difference(&a.values, &q.values, 0.0);
        text.push(format!("{what} − {o}: {}", fmt(&t.effect, digits)));
        out.push(guarded(format!("{what} − {o}"), t, &[a, q]));
    }
    (text.join(", "), out)
}

/// The learners fig4a sets beside SAC-PER.
const OTHER_LEARNERS: [Algo; 3] = [Algo::Sac, Algo::Ppo, Algo::Ddpg];

/// The claims judged so far.
struct Claims(Vec<Claim>);

impl Claims {
    /// Adds a claim with its judgement (none: its figure is not built); `bears_verdict` false
    /// keeps its comparisons out of the verdict (a ratio shown for reading).
    fn push(&mut self, figure: FigureId, claim: &str, judged: Option<Judgement>, bears_verdict: bool) {
        let j = judged.unwrap_or_else(|| Judgement::new(NOT_BUILT, vec![], ""));
        self.0.push(Claim {
            figure,
            claim: claim.into(),
            measured: j.measured,
            verdict: None,
            reading: j.reading,
            comparisons: if bears_verdict { j.comparisons } else { vec![] },
            repeats: None,
        })
    }
}

/// The claims of the paper's Section V (and a few of ours) against the figures under
/// `results`, judged together: Holm's adjustment runs over every verdict-bearing comparison
/// of the list ([`judge::finish`]).
pub fn claims(results: &Path) -> Vec<Claim> {
    let mut c = Claims(Vec::new());
    let (f6, f4a) = (
        Data::load(results, FigureId::Fig6),
        Data::load(results, FigureId::Fig4a),
    );
    for judge in [fig4a_training, fig4a_evaluated, trends, sweeps, tilt, yardsticks] {
        judge(&mut c, results, &f6, &f4a);
    }
    let mut out = c.0;

    judge::finish(&mut out);
    for c in &mut out {
        c.verdict = if c.repeats.is_some() {
            None
        } else {
            judge::combined(&c.comparisons)
        };
        if let Some(r) = &c.repeats {
            c.reading = if c.reading.is_empty() {
                format!("its runs are those of {r}: not judged again")
            } else {
                format!("its runs are those of {r}: not judged again; {}", c.reading)
            };
        }
    }
    out
}

/// fig4a: SAC-PER's training return and its convergence against the other learners, from the committed learning curves.
fn fig4a_training(c: &mut Claims, results: &Path, _f6: &Option<Data>, _f4a: &Option<Data>) {
    // fig4a: the algorithms' final returns and convergence, from the committed curves.
    let curves: Option<Vec<CurveRow>> = read_rows(&curves_csv(results, FigureId::Fig4a))
        .ok()
        .filter(|c: &Vec<CurveRow>| !c.is_empty());
    c.push(
        FigureId::Fig4a,
        "SAC-PER reaches the highest return of the four algorithms",
        curves.as_ref().and_then(|c| {
            let sac_per = final_returns(c, &Series::Algorithm(Algo::SacPer));
            if sac_per.is_empty() {
                return None;
            }
            let mut text = Vec::new();
            let mut comparisons = Vec::new();
            for &a in &OTHER_LEARNERS {
                let o = final_returns(c, &Series::Algorithm(a));
                if o.is_empty() {
                    continue;
                }
                let t = void_if(sac_per.len() < 2 || o.len() < 2, stats::difference(&sac_per, &o, 0.0));
                text.push(format!("SAC-PER − {}: {}", a.label(), fmt(&t.effect, 0)));
                comparisons.push(Comparison::new(format!("SAC-PER − {} (return)", a.label()), t, vec![]));
            }
            Some(Judgement::new(
                format!(
                    "final training return (mean of the last 20 episodes), over {} seeds: {}",
                    sac_per.len(),
                    text.join(", ")
                ),
                comparisons,
                "the training return of the recipe's MDP (metrics.csv, with the learner's reward)",
            ))
        }),
        true,
    );
    c.push(
        FigureId::Fig4a,
        "SAC-PER converges first (about 150K steps; PPO and SAC about 200K; DDPG does not converge)",
        curves.as_ref().and_then(|c| {
            let length = c.iter().map(|r| r.step).max()?;
            let name = Series::Algorithm;
            let sac_per = settled_steps(c, &name(Algo::SacPer), length);
            if sac_per.is_empty() {
                return None;
            }
            let mut text = vec![format!("SAC-PER settles at {}", settled_text(&sac_per))];
            let mut comparisons = Vec::new();
            for a in [Algo::Sac, Algo::Ppo] {
                let o = settled_steps(c, &name(a), length);
                if o.is_empty() {
                    continue;
                }
                text.push(format!("{} at {}", a.label(), settled_text(&o)));
                let values = |s: &[(f64, bool)]| s.iter().map(|x| x.0).collect::<Vec<f64>>();
                let t = stats::difference(&values(&o), &values(&sac_per), 0.0);
                let mut k = Comparison::new(
                    format!("{} − SAC-PER (settling step)", a.label()),
                    void_if(o.len() < 2 || sac_per.len() < 2, t),
                    vec![],
                );
                // A censored step is a lower bound: on the other learner's side the difference
                // is a lower bound too (it can show SAC-PER first, never the other way), on
                // SAC-PER's an upper bound (it can show SAC-PER later, never first).
                k.may_contradict = !o.iter().any(|s| s.1);
                k.may_hold = !sac_per.iter().any(|s| s.1);
                comparisons.push(k);
            }
            let testable = length >= PAPER_STEPS;
            let reading = if testable {
                "settled: the step from which the smoothed return stays within ±5% of its final value; one in the \
                 run's last tenth is censored (a lower bound: a censored SAC-PER can only be found later, a censored \
                 other learner only earlier)"
                    .to_string()
            } else {
                format!("the runs are {length} steps long, shorter than the paper's convergence points: not testable at this budget")
            };
            Some(Judgement::new(text.join("; "), if testable { comparisons } else { vec![] }, reading))
        }),
        true,
    );
}

/// fig4a's evaluated policies (ours), the recipe against the paper's MDP, and fig6's SAC-PER against PPO.
fn fig4a_evaluated(c: &mut Claims, _results: &Path, f6: &Option<Data>, f4a: &Option<Data>) {
    // Ours, beside the paper's training-return claim: the evaluated policies (best.ckpt,
    // deterministic, the evaluation seeds), the number every other figure compares.
    let sac_per_algo = Series::Algorithm(Algo::SacPer);
    c.push(
        FigureId::Fig4a,
        "(ours) SAC-PER's evaluated policy beats those of SAC, PPO and DDPG (best.ckpt, the evaluation seeds)",
        f4a.as_ref().and_then(|d| {
            let p = d.at(&sac_per_algo, 0.0)?;
            let mut left = vec![(sac_per_algo.clone(), p.clone())];
            let mut feasible = Vec::new();
            for o in OTHER_LEARNERS.iter().map(|&a| Series::Algorithm(a)) {
                let Some(q) = d.at(&o, 0.0) else { continue };
                if p.feasible && q.feasible {
                    feasible.push((o.clone(), q.clone()));
                }
                left.push((o, q));
            }
            let left: Vec<(&Series, &Scores)> = left.iter().map(|(s, q)| (s, q)).collect();
            if feasible.is_empty() {
                return Some(Judgement::new(NO_FEASIBLE, vec![], excluded(&left)));
            }
            let (text, comparisons) = against_each(&p, &feasible, 1, "SAC-PER");
            Some(Judgement::new(
                format!("evaluated sum-rate, over {} seeds: {text}", p.values.len()),
                comparisons,
                excluded(&left),
            ))
        }),
        true,
    );
    c.push(
        FigureId::Fig4a,
        "(ours) the aris recipe against the paper's MDP (SAC-PER, evaluated policies)",
        f4a.as_ref().and_then(|d| {
            let (p, q) = (d.at(&sac_per_algo, 0.0)?, d.at(&Series::PaperMdp, 0.0)?);
            if !(p.feasible && q.feasible) {
                return Some(Judgement::new(
                    NO_FEASIBLE,
                    vec![],
                    excluded(&[(&sac_per_algo, &p), (&Series::PaperMdp, &q)]),
                ));
            }
            Some(Judgement::new(
                format!(
                    "{sac_per_algo} ÷ {}: {}",
                    Series::PaperMdp,
                    fmt(&stats::ratio(&p.values, &q.values, 1.0).effect, 2)
                ),
                vec![],
                "the recipe holds the tilt within 0.33 rad, projects each slot into the safe set and keeps the \
                 phases fixed (configs/aris.toml)",
            ))
        }),
        false,
    );
    c.push(
        FigureId::Fig6,
        "SAC-PER beats PPO in sum-rate (at every N), by up to 14.4%",
        f6.as_ref().and_then(|d| beats(d, &SAC_PER, &PPO)),
        true,
    );
}

/// The trends: sum-rate grows with N, M, P_max and the energy budget.
fn trends(c: &mut Claims, results: &Path, _f6: &Option<Data>, _f4a: &Option<Data>) {
    for (id, what, unit) in [
        (FigureId::Fig6, "N", "element"),
        (FigureId::Fig7a, "M", "antenna"),
        (FigureId::Fig7b, "P_max", "W"),
    ] {
        c.push(
            id,
            &format!("sum-rate grows with {what}"),
            Data::load(results, id).and_then(|d| grows(&d, &SAC_PER, unit)),
            true,
        );
    }
    c.push(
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
            grows(&d, &Series::Variant(name), "J")
        }),
        true,
    );
}

/// The sweeps' comparisons of schemes within one phase design, and fig8's small-K claim.
fn sweeps(c: &mut Claims, results: &Path, _f6: &Option<Data>, _f4a: &Option<Data>) {
    for id in [FigureId::Fig6, FigureId::Fig7a, FigureId::Fig7b, FigureId::Fig8] {
        let data = Data::load(results, id);
        c.push(
            id,
            "the proposed scheme beats random phase (both with phases designed per slot where they can be)",
            data.as_ref().and_then(|d| beats(d, &SAC_PER, &RANDOM_PHASE)),
            true,
        );
        c.push(
            id,
            "the proposed scheme beats the fixed RIS (the paper's comparison: the fixed RIS hovers at (60, 60) \
             from the first slot, the flyers start at (20, 20))",
            data.as_ref().and_then(|d| beats(d, &SAC_PER, &FIXED_RIS)).map(|j| {
                j.with_note(
                    "every flying scheme spends its first slots in transit from (20, 20); the next row starts \
                     it at the hover point",
                )
            }),
            true,
        );
        if matches!(id, FigureId::Fig6 | FigureId::Fig7b) {
            c.push(
                id,
                "(ours) flying beats hovering from the same start: the proposed scheme from (60, 60) against the \
                 fixed RIS there",
                data.as_ref().and_then(|d| beats(d, &FROM_HOVER_POINT, &FIXED_RIS)),
                true,
            );
        }
    }
    c.push(
        FigureId::Fig8,
        "sum-rate is highest for small K",
        Data::load(results, FigureId::Fig8).and_then(|d| {
            let line: Vec<Scores> = d.line(&SAC_PER).into_iter().filter(|p| p.feasible).collect();
            let first = line.first()?;
            let mut text = Vec::new();
            let mut comparisons = Vec::new();
            for p in &line[1..] {
                let t = stats::difference(&first.values, &p.values, 0.0);
                text.push(format!("K = {} minus K = {}: {}", first.x, p.x, fmt(&t.effect, 0)));
                comparisons.push(guarded(format!("K = {} − K = {}", first.x, p.x), t, &[first, p]));
            }
            Some(Judgement::new(
                text.join(", "),
                comparisons,
                "with zero forcing each added user (K ≤ M) adds a stream, so the sum-rate need not fall with K",
            ))
        }),
        true,
    );
}

/// fig9: the proposed scheme against no-tilt and ignore-tilt, and its gain by altitude.
fn tilt(c: &mut Claims, results: &Path, _f6: &Option<Data>, _f4a: &Option<Data>) {
    let f9 = Data::load(results, FigureId::Fig9);
    for (baseline, what) in [(&NO_TILT, "no-tilt"), (&IGNORE_TILT, "ignore-tilt")] {
        c.push(
            FigureId::Fig9,
            &format!("the proposed scheme beats {what} (all with phases designed per slot)"),
            f9.as_ref().and_then(|d| {
                beats(d, &SAC_PER, baseline).map(|j| {
                    j.with_note(if baseline == &NO_TILT {
                        "no-tilt is a gimballed RIS (always level), which no attitude can hurt: in physics it bounds \
                         the proposed scheme from above; ignore-tilt is the test of tilt awareness"
                    } else {
                        "ignore-tilt flies a policy trained on a level RIS and designs its phases on the level-RIS \
                         channel: the test of tilt awareness"
                    })
                })
            }),
            true,
        );
    }
    c.push(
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
                return (!p.is_empty()).then(|| Judgement::new(NO_FEASIBLE, vec![], excluded(&left)));
            }
            let ((lp, li), (hp, hi)) = (both.first()?, both.last()?);
            let t = stats::linear(
                &[
                    (&lp.values, 1.0),
                    (&li.values, -1.0),
                    (&hp.values, -1.0),
                    (&hi.values, 1.0),
                ],
                0.0,
            );
            Some(Judgement::new(
                format!(
                    "gain at H = {} m minus gain at H = {} m: {}",
                    lp.x,
                    hp.x,
                    fmt(&t.effect, 0)
                ),
                vec![guarded("difference of the gains", t, &[lp, li, hp, hi])],
                "",
            ))
        }),
        true,
    );
}

/// Ours: the yardsticks, as ratios (issue 21's target, flight against hovering).
fn yardsticks(c: &mut Claims, _results: &Path, f6: &Option<Data>, f4a: &Option<Data>) {
    // Ours: the yardsticks, as ratios.
    // Judged on fig6 at N = 40, or where fig6 is not built (the paper budget) on fig4a, whose
    // searched-phase series and references are the same point.
    let (target_figure, target) = match &f6 {
        Some(d) => (FigureId::Fig6, Some((d, DEFAULT_N))),
        None => (FigureId::Fig4a, f4a.as_ref().map(|d| (d, 0.0))),
    };
    c.push(
        target_figure,
        "(ours, a target of issue 21) SAC-PER with phases searched per slot reaches ≥ 0.98× go-to-best at N = 40",
        target.and_then(|(d, x)| {
            let (p, g) = (d.at(&SAC_PER, x)?, d.at(&GO_TO_BEST, x)?);
            if !(p.feasible && g.feasible) {
                return Some(Judgement::new(
                    NO_FEASIBLE,
                    vec![],
                    excluded(&[(&SAC_PER, &p), (&GO_TO_BEST, &g)]),
                ));
            }
            let t = stats::ratio(&p.values, &g.values, 0.98);
            Some(Judgement::new(
                format!("÷ go-to-best: {}", fmt(&t.effect, 3)),
                vec![guarded("÷ go-to-best − 0.98", t, &[&p])],
                "go-to-best flies to the best hover point and searches each slot's phases as the learned flight's \
                 slots do: the attainable yardstick of a scheme that designs its phases from the slot's channel",
            ))
        }),
        true,
    );
    c.push(
        FigureId::Fig6,
        "(ours; the quick budget must pass it) the learned policy beats hover by at least 10% at every N",
        f6.as_ref().and_then(|d| {
            let (p, h) = (d.line(&SAC_PER_FIXED), d.line(&HOVER));
            let mut text = Vec::new();
            let mut comparisons = Vec::new();
            for a in p.iter().filter(|a| a.feasible) {
                let Some(b) = h.iter().find(|b| b.x == a.x) else {
                    continue;
                };
                let t = stats::ratio(&a.values, &b.values, 1.1);
                text.push(format!("{}: {}", a.x, fmt(&t.effect, 2)));
                comparisons.push(guarded(format!("÷ hover at N = {} − 1.1", a.x), t, &[a]));
            }
            (!comparisons.is_empty()).then(|| {
                Judgement::new(
                    format!("{SAC_PER_FIXED} ÷ hover by N: {}", text.join(", ")),
                    comparisons,
                    "hover with phases π against flight with phases π: flight alone",
                )
            })
        }),
        true,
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
        c.push(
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
                            .map(|q| format!("{}: {}", p.x, fmt(&stats::ratio(&p.values, &q.values, 1.0).effect, 2)))
                    })
                    .collect();
                (!text.is_empty()).then(|| {
                    Judgement::new(
                        format!("{series} ÷ {reference} by N: {}", text.join(", ")),
                        vec![],
                        note,
                    )
                })
            }),
            false,
        );
    }
}

/// The size of the family Holm's adjustment ran over in `claims` (their verdict-bearing
/// comparisons, repeats left out).
pub fn family_size(claims: &[Claim]) -> usize {
    claims
        .iter()
        .filter(|c| c.repeats.is_none())
        .map(|c| c.comparisons.len())
        .sum()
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
            let ci = stats::mean_interval(values);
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

    /// fig4a's curves: for each of `algos`, seeds 1-5 of ten points `every` steps apart, the
    /// k-th (1-10) returning `level(algo index, seed, k)`.
    fn write_curves(dir: &Path, algos: &[Algo], every: u64, level: impl Fn(usize, u64, u64) -> f64) {
        std::fs::create_dir_all(dir.join("fig4a")).unwrap();
        let mut rows = Vec::new();
        for (i, &algo) in algos.iter().enumerate() {
            for seed in 1..=5u64 {
                for k in 1..=10u64 {
                    rows.push(CurveRow {
                        figure: "fig4a".into(),
                        series: Series::Algorithm(algo).to_string(),
                        seed,
                        episode: 10 * k,
                        step: every * k,
                        smoothed_return: level(i, seed, k),
                    });
                }
            }
        }
        crate::rows::write_rows(&curves_csv(dir, FigureId::Fig4a), &rows).unwrap();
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
            random_claim.measured.contains("mean over 2 points: 260 [") && random_claim.measured.ends_with("= 1.00"),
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
        // Five seeds of ten points each, 600 steps apart.
        let levels = [
            (Algo::SacPer, 1000.0),
            (Algo::Sac, 900.0),
            (Algo::Ppo, 500.0),
            (Algo::Ddpg, 700.0),
        ];
        write_curves(&dir, &levels.map(|(a, _)| a), 600, |i, seed, k| {
            levels[i].1 * (k as f64 / 10.0) + seed as f64
        });
        let c = claims(&dir);
        let best = c.iter().find(|c| c.claim.contains("highest return")).unwrap();
        assert_eq!(best.verdict, Some(Verdict::Holds), "{best:?}");
        assert!(best.measured.contains("SAC-PER − SAC: 100 ["), "{best:?}");
        let conv = c.iter().find(|c| c.claim.contains("converges first")).unwrap();
        assert_eq!(conv.verdict, None, "6000-step runs cannot test it: {conv:?}");
        assert!(conv.reading.contains("not testable"), "{conv:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn trends_references_censoring_and_repeats_are_judged_as_issue_35_asks() {
        let dir = std::env::temp_dir().join(format!("aris-claims-35-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let (sac, fixed, from) = (SAC_PER.to_string(), FIXED_RIS.to_string(), FROM_HOVER_POINT.to_string());
        // A trend that flattens: the last step straddles 0, the slope over all runs does not.
        let jitter = [-6.0, -3.0, 0.0, 3.0, 6.0];
        let at = |level: f64| jitter.map(|j| level + j);
        write(
            &dir,
            FigureId::Fig6,
            &[
                (&sac, 20.0, &at(500.0), true),
                (&sac, 80.0, &at(700.0), true),
                (&sac, 200.0, &at(702.0), true),
                // The fixed RIS is one value a point: the interval comes from the flyer's seeds.
                (&fixed, 20.0, &[510.0], true),
                (&fixed, 80.0, &[690.0], true),
                (&fixed, 200.0, &[690.0], true),
                (&from, 20.0, &at(530.0), true),
                (&from, 80.0, &at(720.0), true),
                (&from, 200.0, &at(720.0), true),
            ],
        );
        let c = claims(&dir);
        let find = |fig: FigureId, text: &str| {
            c.iter()
                .find(|c| c.figure == fig && c.claim.contains(text))
                .unwrap()
                .clone()
        };
        let grows = find(FigureId::Fig6, "grows with N");
        assert_eq!(grows.verdict, Some(Verdict::Holds), "{grows:?}");
        assert!(
            grows.measured.contains("80 → 200: 2 [-"),
            "the last step straddles 0: {grows:?}"
        );
        assert!(grows.measured.contains("Kendall τ"), "{grows:?}");
        let paper = find(FigureId::Fig6, "beats the fixed RIS");
        let mean = &paper.comparisons[0].test.effect;
        assert!(
            mean.low < mean.estimate && mean.estimate < mean.high,
            "never zero-width: {paper:?}"
        );
        let same_start = find(FigureId::Fig6, "from the same start");
        assert_eq!(same_start.verdict, Some(Verdict::Holds), "{same_start:?}");
        // Every verdict-bearing comparison is in one family, shown raw and adjusted.
        assert_eq!(family_size(&c), c.iter().map(|c| c.comparisons.len()).sum::<usize>());
        assert!(grows.comparisons[0].evidence().contains("(Holm "), "{grows:?}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_claim_on_another_figures_runs_is_not_judged_twice() {
        let dir = std::env::temp_dir().join(format!("aris-claims-repeat-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let (sac, random) = (SAC_PER.to_string(), RANDOM_PHASE.to_string());
        // fig7a's only point (M = 8) is fig6's N = 200: the same run directories.
        for (id, x) in [(FigureId::Fig6, 200.0), (FigureId::Fig7a, 8.0)] {
            write(
                &dir,
                id,
                &[
                    (&sac, x, &[900.0, 910.0, 905.0, 915.0, 920.0], true),
                    (&random, x, &[600.0, 610.0, 605.0, 615.0, 620.0], true),
                ],
            );
            let mut seeds: Vec<SeedRow> = read_rows(&seeds_csv(&dir, id)).unwrap();
            for s in &mut seeds {
                s.source = format!("runs/{}", if s.series == sac { "a" } else { "b" });
            }
            crate::rows::write_rows(&seeds_csv(&dir, id), &seeds).unwrap();
        }
        let c = claims(&dir);
        let of = |fig: FigureId| {
            c.iter()
                .find(|c| c.figure == fig && c.claim.contains("beats random phase"))
                .unwrap()
                .clone()
        };
        assert_eq!(of(FigureId::Fig6).verdict, Some(Verdict::Holds));
        let again = of(FigureId::Fig7a);
        assert_eq!((again.verdict, again.repeats.is_some()), (None, true), "{again:?}");
        assert!(again.reading.contains("its runs are those of fig6"), "{again:?}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_settling_step_in_the_last_tenth_is_censored() {
        let dir = std::env::temp_dir().join(format!("aris-claims-censored-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        // SAC-PER flat from the start; PPO climbs to its very last point: censored.
        let algos = [Algo::SacPer, Algo::Sac, Algo::Ppo];
        write_curves(&dir, &algos, PAPER_STEPS / 10, |i, seed, k| {
            (if algos[i] == Algo::Ppo {
                100.0 * k as f64
            } else {
                1000.0
            }) + seed as f64
        });
        let c = claims(&dir);
        let conv = c.iter().find(|c| c.claim.contains("converges first")).unwrap();
        assert!(
            conv.measured.contains("PPO at ≥ 150000 (5 of 5 seeds censored)"),
            "{conv:?}"
        );
        let ppo = conv.comparisons.iter().find(|k| k.label.starts_with("PPO")).unwrap();
        assert!(!ppo.may_contradict && ppo.may_hold, "{conv:?}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
