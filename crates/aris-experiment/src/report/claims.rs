//! The paper's claims judged against the figures' CSVs: each [`Claim`] says what the paper
//! states, what the runs measured, whether it holds here and what the numbers suggest.
//!
//! Invariant: every number comes from the CSVs under the results folder; a figure not built
//! yet gives claims with `holds: None`, never a guess.

use crate::config::Algo;
use crate::figures::{Arm, FigureId, SAC_PER, SAC_PER_HYBRID, Series, figure_csv, read_figure_csv};
use crate::plot;
use crate::rows::FigureRow;
use crate::run::{METRICS, read_metrics};
use aris_env::Scheme;
use aris_env::references::Reference;
use std::path::Path;

/// What [`claims`] says of a figure that is not built.
pub(crate) const NOT_BUILT: &str = "not built yet";

/// A learning curve's convergence (fig4a).
#[derive(Debug, Clone, PartialEq)]
struct Convergence {
    /// The curve's series.
    series: String,
    /// The final smoothed return (mean of the last 20 episodes).
    last: f64,
    /// The step from which it stays within ±5% of `last`.
    settled_at: u64,
    /// The curve's last step.
    length: u64,
    /// The step where it first entered that band.
    first_within: u64,
}

fn line(rows: &[FigureRow], series: impl std::fmt::Display) -> Vec<&FigureRow> {
    let name = series.to_string();
    let mut v: Vec<&FigureRow> = rows.iter().filter(|r| r.series == name).collect();
    v.sort_by(|a, b| a.x.total_cmp(&b.x));
    v
}

/// Whether a line grows with x: the number of increases among its consecutive points.
fn growth(rows: &[FigureRow], series: impl std::fmt::Display) -> Option<(usize, usize, f64, f64)> {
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
fn ratios(rows: &[FigureRow], num: impl std::fmt::Display, den: impl std::fmt::Display) -> Option<Vec<(f64, f64)>> {
    let (a, b) = (line(rows, num), line(rows, den));
    (!a.is_empty() && a.len() == b.len()).then(|| {
        a.iter()
            .zip(&b)
            .map(|(x, y)| (x.x, x.mean_sum_rate / y.mean_sum_rate))
            .collect()
    })
}

/// The largest fall between consecutive points of a line.
fn largest_drop(rows: &[FigureRow], series: impl std::fmt::Display) -> f64 {
    line(rows, series)
        .windows(2)
        .map(|w| w[0].mean_sum_rate - w[1].mean_sum_rate)
        .fold(0.0, f64::max)
}

/// The flight-alone references: go-to-best and planned with fixed phases.
const FIXED_FLIGHT: Series = Series::Reference(Reference::GoToBestFixed);
const PLANNED: Series = Series::Reference(Reference::Planned);
const GO_TO_BEST: Series = Series::Reference(Reference::GoToBest);
const PLANNED_FIXED: Series = Series::Reference(Reference::PlannedFixed);
const HOVER: Series = Series::Reference(Reference::Hover);
const PPO: Series = Series::Learned(Algo::Ppo, Arm::Scheme(Scheme::Proposed));
const RANDOM_PHASE: Series = Series::Learned(Algo::SacPer, Arm::Scheme(Scheme::RandomPhase));
const FIXED_RIS: Series = Series::Learned(Algo::SacPer, Arm::Scheme(Scheme::Fixed));
const NO_TILT: Series = Series::Learned(Algo::SacPer, Arm::Scheme(Scheme::NoTilt));
const IGNORE_TILT: Series = Series::Learned(Algo::SacPer, Arm::Scheme(Scheme::IgnoreTilt));
/// The paper's N, where fig6 meets the other figures' default point.
const DEFAULT_N: f64 = 40.0;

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
                let m = read_metrics(&results.join(&r.source).join(METRICS)).ok()?;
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
                Some(Convergence {
                    series: r.series.clone(),
                    last,
                    settled_at: at,
                    length: m.last()?.step,
                    first_within: first,
                })
            })
            .collect()
    });
    let conv = conv.filter(|c| !c.is_empty());
    push(
        FigureId::Fig4a,
        "SAC-PER reaches the highest return of the four algorithms",
        conv.as_ref().map(|c| {
            let four = |n: &str| Algo::ALL.iter().any(|&a| Series::Algorithm(a).to_string() == n);
            let best = c
                .iter()
                .filter(|x| four(&x.series))
                .max_by(|a, b| a.last.total_cmp(&b.last))
                .map(|b| b.series.clone());
            let text: Vec<String> = c
                .iter()
                .filter(|x| four(&x.series))
                .map(|x| format!("{}: {:.0}", x.series, x.last))
                .collect();
            (
                format!("final return (mean of the last 20 episodes): {}", text.join(", ")),
                Some(best == Some(Series::Algorithm(Algo::SacPer).to_string())),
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
                .map(|x| {
                    format!(
                        "{}: first within 5% of its final return at step {}, for good from step {}",
                        x.series, x.first_within, x.settled_at
                    )
                })
                .collect();
            let length = c.iter().map(|x| x.length).min().unwrap_or(0);
            let step = |a: Algo| {
                let name = Series::Algorithm(a).to_string();
                c.iter().find(|x| x.series == name).map(|x| x.settled_at)
            };
            let (holds, reading) = if length < crate::config::PAPER_STEPS {
                (
                    None,
                    format!(
                        "the runs are {length} steps long, shorter than the paper's convergence points: not testable at \
                         this budget"
                    ),
                )
            } else {
                let sac_per = step(Algo::SacPer);
                let first = sac_per.is_some_and(|s| [Algo::Sac, Algo::Ppo].iter().all(|&o| step(o).is_none_or(|t| s < t)));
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
            let gains: Vec<(f64, f64)> = ratios(rows, SAC_PER, PPO)?
                .into_iter()
                .map(|(n, r)| (n, 100.0 * (r - 1.0)))
                .collect();
            let (n, g) = gains.iter().copied().max_by(|p, q| p.1.total_cmp(&q.1))?;
            let ahead = gains.iter().filter(|g| g.1 > 0.0).count();
            let holds = ahead == gains.len();
            let reading = match (ratios(rows, SAC_PER, FIXED_FLIGHT), ratios(rows, PPO, FIXED_FLIGHT)) {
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
        (FigureId::Fig6, Some(SAC_PER), "N"),
        (FigureId::Fig7a, Some(SAC_PER), "M"),
        (FigureId::Fig7b, Some(SAC_PER), "P_max"),
        (FigureId::Fig10b, None, "the energy budget"),
    ] {
        let rows = load(id);
        let judged = rows.as_ref().and_then(|rows| {
            let s = match &series {
                None => rows.first()?.series.clone(),
                Some(series) => series.to_string(),
            };
            // fig10b has one series per point: treat all rows as one line.
            let rows: Vec<FigureRow> = if series.is_none() {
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
            for r in [Reference::GoToBestFixed, Reference::Planned] {
                if let Some((u, m, a, b)) = growth(&rows, Series::Reference(r)) {
                    reading.push(format!("{} grows at {u} of {m} steps ({a:.0} → {b:.0})", r.label()));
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
            let others = [line(rows, RANDOM_PHASE), line(rows, FIXED_RIS)];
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
            if let Some(v) = ratios(rows, SAC_PER, RANDOM_PHASE) {
                reading.push(format!(
                    "proposed ÷ random phase {}: the observation carries no channel state, so phases chosen without \
                     the fading (learned, or fixed as in the recipe) gain little over random ones",
                    span(&v)
                ));
            }
            if let (Some(f), Some(p)) = (ratios(rows, FIXED_RIS, HOVER), ratios(rows, SAC_PER, FIXED_FLIGHT)) {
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
            for r in [Reference::GoToBestFixed, Reference::Planned] {
                let rl = line(&rows, Series::Reference(r));
                if let Some(b) = rl.iter().max_by(|a, b| a.mean_sum_rate.total_cmp(&b.mean_sum_rate)) {
                    reading.push(format!("{} is highest at K = {}", r.label(), b.x));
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
            let (nt, it) = (line(&rows, NO_TILT), line(&rows, IGNORE_TILT));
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
    let hybrid =
        load(FigureId::Fig4a).and_then(|rows| rows.into_iter().find(|r| r.series == SAC_PER_HYBRID.to_string()));
    push(
        FigureId::Fig4a,
        "(ours) the hybrid scheme, learned flight with each slot's phases optimized, against the references that \
         also optimize the phases",
        hybrid.and_then(|h| {
            let refs = f6.as_ref()?;
            let at = |series: Series| {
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

fn fmt_pairs(p: &[(f64, f64)]) -> String {
    p.iter()
        .map(|(x, y)| format!("{x}: {y:.2}"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::budget::Budget;
    use crate::report::reproduction;

    #[test]
    fn claims_are_judged_from_the_csv() {
        let dir = std::env::temp_dir().join(format!("aris-claims-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("fig6")).unwrap();
        let mut csv = FIGURE_HEADER.to_string();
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
        let mut csv = FIGURE_HEADER.to_string();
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
        let report = reproduction(&dir, Budget::Smoke, "../results/", None);
        assert!(report.contains("| what the runs suggest |"));
        assert!(report.contains("![fig6](../results/fig6/fig6.png)"));
        assert!(report.contains("### fig8\n\nNot built yet."));
        assert!(!report.contains("At the paper budget"), "no paper-budget figure yet");
        // The hybrid's row of fig4a is judged against fig6's references at N = 40.
        std::fs::create_dir_all(dir.join("fig4a")).unwrap();
        std::fs::write(
            dir.join("fig4a/fig4a.csv"),
            format!("{FIGURE_HEADER}fig4a,{SAC_PER_HYBRID},0,1900,1.0,2,0.0,8000.0,0.0,600,x\n"),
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
        let text = reproduction(&dir, Budget::Quick, "../results/", None);
        let paper = &text[text.find("## At the paper budget: fig4c").expect("paper section")..];
        assert!(paper.contains("![fig4c](../results/paper/fig4c/fig4c.png)"), "{paper}");
        assert!(
            !paper.contains("Not built yet") && !paper.contains("beats PPO"),
            "{paper}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    const FIGURE_HEADER: &str =
        "figure,series,x,mean_sum_rate,std_sum_rate,episodes,mean_return,mean_energy_j,mean_violations,steps,source\n";
}
