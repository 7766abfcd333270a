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

mod evidence;
mod judges;

use evidence::{Data, Judgement};
use judges::*;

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
    for judge in [
        fig4a_training,
        fig4a_evaluated,
        trends,
        sweeps,
        tilt,
        yardsticks,
        ratios,
    ] {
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
mod tests;
