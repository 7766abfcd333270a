//! Statistics of learning results over training seeds, as rliable (Agarwal et al., "Deep RL
//! at the edge of the statistical precipice", 2021) computes them: point estimates (mean,
//! interquartile mean, probability of improvement) and percentile intervals of a stratified
//! bootstrap, where each stratum (a point of a sweep, rliable's "task") resamples its own
//! seeds. `tests/rliable.rs` checks every function against the `rliable` package on the same
//! arrays (`tests/fixtures/rliable.json`, made by `scripts/rliable_fixture.py`).
//!
//! Scores are given per stratum: `strata[t]` holds the seeds' scores at point t, so a stratum
//! may have its own number of seeds (an infeasible seed left out, say).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod student;
pub use student::{Test, difference, holm, kendall, linear, linear_with, ratio, slope, t_cdf, t_quantile, welch};

/// Bootstrap replications of every interval the reports print (rliable's default).
pub const BOOTSTRAP_REPS: usize = 50_000;

/// A point estimate and its interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// The statistic on the data.
    pub estimate: f64,
    /// Lower bound.
    pub low: f64,
    /// Upper bound.
    pub high: f64,
}

impl Interval {
    /// Which side of `zero` the interval lies on: `Some(true)` above, `Some(false)` below,
    /// `None` when it contains `zero`.
    pub fn side_of(&self, zero: f64) -> Option<bool> {
        if self.low > zero {
            Some(true)
        } else if self.high < zero {
            Some(false)
        } else {
            None
        }
    }
}

/// The verdict on a claim from the interval of its effect, oriented so that the paper's side
/// is above `zero` (a difference A − B for "A beats B", a probability of improvement against
/// 0.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The interval lies on the paper's side.
    Holds,
    /// The interval lies on the other side.
    Contradicted,
    /// The interval contains `zero`.
    NotDistinguishable,
}

impl Verdict {
    /// The verdict of `effect` against `zero`.
    pub fn of(effect: &Interval, zero: f64) -> Self {
        match effect.side_of(zero) {
            Some(true) => Verdict::Holds,
            Some(false) => Verdict::Contradicted,
            None => Verdict::NotDistinguishable,
        }
    }

    /// How the report prints it.
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Contradicted => "contradicted",
            Verdict::NotDistinguishable => "not distinguishable at this budget",
        }
    }
}

/// The arithmetic mean (NaN when empty).
pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// The mean of every score of every stratum (rliable's `aggregate_mean` averages the task
/// means; with equal seeds per task the two agree).
pub fn mean_of_all(strata: &[&[f64]]) -> f64 {
    let n: usize = strata.iter().map(|s| s.len()).sum();
    strata.iter().flat_map(|s| s.iter()).sum::<f64>() / n as f64
}

/// The interquartile mean of all scores: the mean of the middle half after removing
/// ⌊n/4⌋ from each end (rliable's `aggregate_iqm`, `scipy.stats.trim_mean(x, 0.25)`).
pub fn iqm(strata: &[&[f64]]) -> f64 {
    let mut all: Vec<f64> = strata.iter().flat_map(|s| s.iter().copied()).collect();
    all.sort_by(f64::total_cmp);
    let cut = all.len() / 4;
    mean(&all[cut..all.len() - cut])
}

/// P(X > Y) averaged over strata, ties counting one half: the Mann-Whitney U statistic over
/// n·m per stratum (rliable's `probability_of_improvement`).
///
/// # Panics
/// If `x` and `y` have different numbers of strata.
pub fn probability_of_improvement(x: &[&[f64]], y: &[&[f64]]) -> f64 {
    assert_eq!(x.len(), y.len(), "x and y need the same strata");
    let per: Vec<f64> = x
        .iter()
        .zip(y)
        .map(|(xs, ys)| {
            let u: f64 = xs
                .iter()
                .flat_map(|a| {
                    ys.iter().map(move |b| match a.total_cmp(b) {
                        std::cmp::Ordering::Greater => 1.0,
                        std::cmp::Ordering::Equal => 0.5,
                        std::cmp::Ordering::Less => 0.0,
                    })
                })
                .sum();
            u / (xs.len() * ys.len()) as f64
        })
        .collect();
    mean(&per)
}

/// The q-quantile (0 ≤ q ≤ 1) of sorted data by linear interpolation between order
/// statistics (numpy's default `percentile`).
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    if lo + 1 < sorted.len() {
        sorted[lo] + frac * (sorted[lo + 1] - sorted[lo])
    } else {
        sorted[lo]
    }
}

/// Resamples every stratum of `src` with replacement into `dst` (same shapes).
fn resample(src: &[&[f64]], dst: &mut [Vec<f64>], rng: &mut ChaCha8Rng) {
    for (s, d) in src.iter().zip(dst.iter_mut()) {
        for v in d.iter_mut() {
            *v = s[rng.random_range(0..s.len())];
        }
    }
}

/// The percentile interval of `statistic` over groups of strata (one group per compared
/// series), each stratum resampled independently `reps` times (rliable's stratified,
/// independent bootstrap), at coverage `confidence` (0.95), from `seed`.
///
/// # Panics
/// If a stratum is empty.
pub fn bootstrap(
    groups: &[&[&[f64]]],
    statistic: impl Fn(&[&[&[f64]]]) -> f64,
    reps: usize,
    confidence: f64,
    seed: u64,
) -> Interval {
    assert!(
        groups.iter().all(|g| g.iter().all(|s| !s.is_empty())),
        "every stratum needs a score"
    );
    let estimate = statistic(groups);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut draws: Vec<Vec<Vec<f64>>> = groups.iter().map(|g| g.iter().map(|s| s.to_vec()).collect()).collect();
    let mut values = Vec::with_capacity(reps);
    for _ in 0..reps {
        for (g, d) in groups.iter().zip(draws.iter_mut()) {
            resample(g, d, &mut rng);
        }
        let views: Vec<Vec<&[f64]>> = draws.iter().map(|g| g.iter().map(Vec::as_slice).collect()).collect();
        let refs: Vec<&[&[f64]]> = views.iter().map(Vec::as_slice).collect();
        values.push(statistic(&refs));
    }
    values.sort_by(f64::total_cmp);
    let tail = (1.0 - confidence) / 2.0;
    Interval {
        estimate,
        low: quantile_sorted(&values, tail),
        high: quantile_sorted(&values, 1.0 - tail),
    }
}

/// The mean over seeds at one point with its 95% interval ([`linear`]: the interval the
/// figures' rows and the report print).
pub fn mean_interval(x: &[f64]) -> Interval {
    linear(&[(x, 1.0)], 0.0).effect
}

/// The difference of means x − y at one point with its 95% interval ([`difference`]; a
/// series of one value is a deterministic reference).
pub fn difference_interval(x: &[f64], y: &[f64]) -> Interval {
    difference(x, y, 0.0).effect
}

/// The mean over seeds at one point with its 95% percentile-bootstrap interval (rliable's;
/// it undercovers over a few seeds, so the report no longer prints it).
pub fn bootstrap_mean_interval(x: &[f64], seed: u64) -> Interval {
    bootstrap(&[&[x]], |g| mean(g[0][0]), BOOTSTRAP_REPS, 0.95, seed)
}

/// The difference of means x − y at one point with its 95% percentile-bootstrap interval (the
/// two series' seeds resampled independently; rliable's).
pub fn bootstrap_difference_interval(x: &[f64], y: &[f64], seed: u64) -> Interval {
    bootstrap(
        &[&[x], &[y]],
        |g| mean(g[0][0]) - mean(g[1][0]),
        BOOTSTRAP_REPS,
        0.95,
        seed,
    )
}

/// The probability that X improves on Y over a sweep's points with its 95% stratified
/// bootstrap interval.
pub fn improvement_interval(x: &[&[f64]], y: &[&[f64]], seed: u64) -> Interval {
    bootstrap(
        &[x, y],
        |g| probability_of_improvement(g[0], g[1]),
        BOOTSTRAP_REPS,
        0.95,
        seed,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_estimates_by_hand() {
        assert_eq!(mean(&[1.0, 2.0, 6.0]), 3.0);
        // 8 scores: drop 2 from each end, mean of 3, 4, 5, 6.
        let a = [8.0, 1.0, 3.0, 4.0];
        let b = [2.0, 6.0, 5.0, 7.0];
        assert_eq!(iqm(&[&a, &b]), 4.5);
        // 5 scores: drop 1 from each end (scipy cuts ⌊0.25·5⌋ = 1).
        assert_eq!(iqm(&[&[10.0, 0.0, 1.0, 2.0, 3.0]]), 2.0);
        // Pairs (2, 0), (2, 1), (1, 0) are wins, (1, 1) a tie: (1 + 1 + 1 + 0.5) / 4.
        assert_eq!(probability_of_improvement(&[&[2.0, 1.0]], &[&[0.0, 1.0]]), 0.875);
        assert_eq!(probability_of_improvement(&[&[1.0], &[0.0]], &[&[0.0], &[1.0]]), 0.5);
        assert_eq!(quantile_sorted(&[0.0, 10.0], 0.25), 2.5);
        assert_eq!(quantile_sorted(&[0.0, 10.0, 20.0], 1.0), 20.0);
    }

    #[test]
    fn intervals_cover_their_estimate_and_shrink_with_seeds() {
        let few = [1.0, 2.0, 3.0, 4.0, 5.0];
        let many: Vec<f64> = (0..80).map(|i| 1.0 + (i % 5) as f64).collect();
        let (a, b) = (bootstrap_mean_interval(&few, 1), bootstrap_mean_interval(&many, 1));
        assert_eq!(a.estimate, 3.0);
        assert!(a.low < 3.0 && a.high > 3.0 && a.low >= 1.0 && a.high <= 5.0);
        assert!(b.high - b.low < 0.5 * (a.high - a.low), "{a:?} vs {b:?}");
        // Constant data: a degenerate interval.
        let c = bootstrap_mean_interval(&[2.0; 5], 3);
        assert_eq!((c.low, c.estimate, c.high), (2.0, 2.0, 2.0));
    }

    #[test]
    fn verdicts_follow_the_interval() {
        let clear = bootstrap_difference_interval(&[10.0, 11.0, 12.0, 10.5, 11.5], &[1.0, 2.0, 1.5, 2.5, 1.0], 7);
        assert_eq!(Verdict::of(&clear, 0.0), Verdict::Holds);
        let other = bootstrap_difference_interval(&[1.0, 2.0, 1.5, 2.5, 1.0], &[10.0, 11.0, 12.0, 10.5, 11.5], 7);
        assert_eq!(Verdict::of(&other, 0.0), Verdict::Contradicted);
        let mixed = bootstrap_difference_interval(&[1.0, 5.0, 2.0, 6.0, 3.0], &[2.0, 4.0, 3.0, 5.0, 1.0], 7);
        assert_eq!(Verdict::of(&mixed, 0.0), Verdict::NotDistinguishable);
        assert_eq!(Verdict::NotDistinguishable.text(), "not distinguishable at this budget");
    }

    #[test]
    fn the_bootstrap_is_reproducible_from_its_seed() {
        let x = [3.0, 1.0, 4.0, 1.0, 5.0];
        assert_eq!(bootstrap_mean_interval(&x, 9), bootstrap_mean_interval(&x, 9));
    }
}
