//! What the judges read and return: a figure's committed numbers (`Data`), a series' scores
//! at a point (`Scores`), a judgement (`Judgement`), and the comparisons they are made of
//! (`beats`, `grows`, the learning curves' final returns and settling steps).

use super::*;

/// A figure's committed numbers.
pub(super) struct Data {
    pub(super) rows: Vec<FigureRow>,
    pub(super) seeds: Vec<SeedRow>,
    pub(super) evals: Vec<SeedEvalRow>,
}

/// A series' scores at one point: the seeds' values (a reference: its one value) and the
/// seeds' run directories.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Scores {
    pub(super) x: f64,
    pub(super) values: Vec<f64>,
    pub(super) feasible: bool,
    pub(super) runs: Vec<String>,
    /// A learned point with a single seed: its one value is no reference, and no interval
    /// can be drawn from it ([`guarded`]).
    pub(super) single_seed: bool,
}

impl Data {
    pub(super) fn load(results: &Path, id: FigureId) -> Option<Self> {
        Some(Self {
            rows: read_rows(&figure_csv(results, id)).ok()?,
            seeds: read_rows(&seeds_csv(results, id)).unwrap_or_default(),
            evals: read_rows(&evals_csv(results, id)).unwrap_or_default(),
        })
    }

    /// The series' points in x order, with their seeds' sum-rates.
    pub(super) fn line(&self, series: &Series) -> Vec<Scores> {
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

    pub(super) fn at(&self, series: &Series, x: f64) -> Option<Scores> {
        self.line(series).into_iter().find(|p| p.x == x)
    }
}

/// What a judge returns: the text of the effect, the comparisons bearing the verdict (none:
/// the claim has no verdict), and the reading.
pub(super) struct Judgement {
    pub(super) measured: String,
    pub(super) comparisons: Vec<Comparison>,
    pub(super) reading: String,
}

impl Judgement {
    pub(super) fn new(measured: impl Into<String>, comparisons: Vec<Comparison>, reading: impl Into<String>) -> Self {
        Self {
            measured: measured.into(),
            comparisons,
            reading: reading.into(),
        }
    }

    /// The judgement with `note` put before its reading.
    pub(super) fn with_note(mut self, note: &str) -> Self {
        self.reading = if self.reading.is_empty() {
            note.into()
        } else {
            format!("{note}; {}", self.reading)
        };
        self
    }
}

pub(super) fn fmt(i: &Interval, digits: usize) -> String {
    format!(
        "{:.*} [{:.*}, {:.*}]",
        digits, i.estimate, digits, i.low, digits, i.high
    )
}

/// The runs of every point given.
pub(super) fn runs_of(points: &[&Scores]) -> Vec<String> {
    points.iter().flat_map(|p| p.runs.iter().cloned()).collect()
}

/// `test` with its evidence void (p = 1) where `single_seed`: a learned series of one seed,
/// whose one value `stats` would read as a deterministic reference.
pub(super) fn void_if(single_seed: bool, mut test: stats::Test) -> stats::Test {
    if single_seed {
        test.p = 1.0;
    }
    test
}

/// A comparison over `points` ([`void_if`] one of them is a learned point of a single seed).
pub(super) fn guarded(label: impl Into<String>, test: stats::Test, points: &[&Scores]) -> Comparison {
    let single = points.iter().any(|p| p.single_seed);
    Comparison::new(label, void_if(single, test), runs_of(points))
}

/// The infeasible points left out of a claim, as text ("" when none).
pub(super) fn excluded(points: &[(&Series, &Scores)]) -> String {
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
pub(super) fn beats(data: &Data, a: &Series, b: &Series) -> Option<Judgement> {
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
pub(super) fn grows(data: &Data, series: &Series, unit: &str) -> Option<Judgement> {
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
pub(super) fn seed_curves<'a>(curves: &'a [CurveRow], series: &Series) -> Vec<Vec<&'a CurveRow>> {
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
pub(super) fn final_returns(curves: &[CurveRow], series: &Series) -> Vec<f64> {
    seed_curves(curves, series)
        .iter()
        .filter_map(|c| c.last().map(|r| r.smoothed_return))
        .collect()
}

/// Each seed's settling step (from which its smoothed return stays within ±5% of its final
/// value), and whether it is censored: in the run's last tenth, where the seed may not have
/// settled at all (the step is then a lower bound).
pub(super) fn settled_steps(curves: &[CurveRow], series: &Series, length: u64) -> Vec<(f64, bool)> {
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
pub(super) fn settled_text(steps: &[(f64, bool)]) -> String {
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
pub(super) fn against_each(
    a: &Scores,
    others: &[(Series, Scores)],
    digits: usize,
    what: &str,
) -> (String, Vec<Comparison>) {
    let mut text = Vec::new();
    let mut out = Vec::new();
    for (o, q) in others {
        let t = stats::difference(&a.values, &q.values, 0.0);
        text.push(format!("{what} − {o}: {}", fmt(&t.effect, digits)));
        out.push(guarded(format!("{what} − {o}"), t, &[a, q]));
    }
    (text.join(", "), out)
}
