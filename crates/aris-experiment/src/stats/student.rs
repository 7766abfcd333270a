//! Intervals and tests that keep their coverage over a few training seeds (issue 35).
//!
//! Every verdict of the report is a comparison of a linear combination of seed means against a
//! line: a mean (a ratio to a deterministic reference is a mean scaled by it), a difference of
//! two learners, a difference averaged over a sweep's points, a difference of differences.
//! [`linear`] gives its interval and two-sided p-value: the hull of Welch's t interval and the
//! smoothed studentized bootstrap's. A group of one value is deterministic (a reference): it adds
//! nothing to the variance, so an interval against a reference comes from the learned side's
//! seeds. docs/statistics.md says why (the percentile bootstrap undercovers over a few seeds,
//! t alone on skewed seeds); the coverage test (`tests::coverage_at_five_and_ten_seeds`)
//! fails below 0.93 at 5 and 10 seeds.
//!
//! Trends are judged by [`slope`] (least squares over every point and seed, t with n − 2
//! degrees of freedom) with Kendall's τ-b beside it ([`kendall`]); a family of verdicts is
//! adjusted by [`holm`].

use super::Interval;

/// ln Γ(x) for x > 0 (Lanczos, g = 7, 9 terms; relative error below 1e-14).
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x) Γ(1 − x) = π / sin(πx).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + 7.5;
    let s = C[1..]
        .iter()
        .enumerate()
        .fold(C[0], |s, (i, c)| s + c / (x + i as f64 + 1.0));
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + s.ln()
}

/// The continued fraction of the incomplete beta function (modified Lentz).
fn beta_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    d = if d.abs() < TINY { TINY } else { d };
    d = 1.0 / d;
    let mut h = d;
    for m in 1..300 {
        let m = m as f64;
        let m2 = 2.0 * m;
        for aa in [
            m * (b - m) * x / ((qam + m2) * (a + m2)),
            -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)),
        ] {
            d = 1.0 + aa * d;
            d = if d.abs() < TINY { TINY } else { d };
            c = 1.0 + aa / c;
            c = if c.abs() < TINY { TINY } else { c };
            d = 1.0 / d;
            h *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// The regularized incomplete beta function I_x(a, b), 0 ≤ x ≤ 1.
fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front = (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_fraction(a, b, x) / a
    } else {
        1.0 - front * beta_fraction(b, a, 1.0 - x) / b
    }
}

/// P(T ≤ t) for Student's t with `df` > 0 degrees of freedom (not necessarily whole).
pub fn t_cdf(t: f64, df: f64) -> f64 {
    if t.is_infinite() {
        return if t > 0.0 { 1.0 } else { 0.0 };
    }
    let tail = 0.5 * incomplete_beta(0.5 * df, 0.5, df / (df + t * t));
    if t > 0.0 { 1.0 - tail } else { tail }
}

/// The p-quantile (0 < p < 1) of Student's t with `df` degrees of freedom.
pub fn t_quantile(p: f64, df: f64) -> f64 {
    if p == 0.5 {
        return 0.0;
    }
    if p < 0.5 {
        return -t_quantile(1.0 - p, df);
    }
    // Bracket, then bisect on the monotone CDF (60 halvings: below 1e-12 of the bracket).
    let mut hi = 1.0;
    while t_cdf(hi, df) < p {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if t_cdf(mid, df) < p {
            lo = mid
        } else {
            hi = mid
        }
        if hi - lo < 1e-12 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// A comparison of an effect against a line: the effect with its interval, and the
/// two-sided p-value of "the effect equals the line" (below 0.05 exactly when the 95%
/// interval excludes the line).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Test {
    /// The effect and its 95% interval.
    pub effect: Interval,
    /// The two-sided p-value against the line.
    pub p: f64,
    /// The line the effect is compared with.
    pub line: f64,
}

/// Resamples of every studentized bootstrap the report computes: its p-values resolve 1e-4,
/// below Holm's smallest threshold for a family of 100 (5e-4).
pub const STUDENTIZED_RESAMPLES: usize = 20_000;

/// The fewest seeds a learned group needs for the studentized bootstrap: at 3 seeds one
/// resample in nine has no spread and the bootstrap-t interval is unbounded.
pub const STUDENTIZED_MIN_SEEDS: usize = 4;

/// The comparison of Σ cᵢ mean(xᵢ) with `line`, at 95%: each group `(xᵢ, cᵢ)` holds one
/// series' seeds and its coefficient; a group of one value is deterministic.
///
/// The interval is the hull of Welch's t interval (Student's t, Welch–Satterthwaite degrees
/// of freedom) and the smoothed studentized bootstrap's (each group resampled on its own,
/// [`STUDENTIZED_RESAMPLES`] times, from a fixed seed), and the p-value the larger of theirs
/// (the hull excludes the line exactly when both do). The t interval is exact on normal seeds
/// and too short on skewed ones; the bootstrap-t corrects the skewness but is erratic over a
/// few seeds; the hull keeps the coverage of both (the coverage test, docs/statistics.md).
/// With a learned group of fewer than [`STUDENTIZED_MIN_SEEDS`] seeds the interval is Welch's
/// alone. With no variance at all it is the point, and p is 0 or 1.
///
/// # Panics
/// If a group is empty.
pub fn linear(groups: &[(&[f64], f64)], line: f64) -> Test {
    linear_with(groups, line, STUDENTIZED_RESAMPLES, 35)
}

/// [`linear`] with `resamples` bootstrap resamples drawn from `seed`.
pub fn linear_with(groups: &[(&[f64], f64)], line: f64, resamples: usize, seed: u64) -> Test {
    let t = welch(groups, line);
    let mut learned = groups.iter().filter(|(x, _)| x.len() > 1);
    if t.effect.low == t.effect.high || learned.any(|(x, _)| x.len() < STUDENTIZED_MIN_SEEDS) {
        return t;
    }
    let boot = bootstrap_t(groups, line, resamples, seed);
    Test {
        effect: Interval {
            estimate: t.effect.estimate,
            low: t.effect.low.min(boot.effect.low),
            high: t.effect.high.max(boot.effect.high),
        },
        p: t.p.max(boot.p),
        line,
    }
}

/// Σ cᵢ mean(xᵢ), its standard error (Σ cᵢ² sᵢ² / nᵢ)^{1/2}, and the Welch–Satterthwaite
/// degrees of freedom (Σ vᵢ)² / Σ vᵢ² / (nᵢ − 1), vᵢ = cᵢ² sᵢ² / nᵢ.
fn moments(groups: &[(&[f64], f64)]) -> (f64, f64, f64) {
    let (mut est, mut var, mut den) = (0.0, 0.0, 0.0);
    for &(x, c) in groups {
        let (n, m) = (x.len() as f64, super::mean(x));
        est += c * m;
        if x.len() < 2 {
            continue;
        }
        let v = c * c * x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0) / n;
        var += v;
        den += v * v / (n - 1.0);
    }
    (est, var.sqrt(), if den > 0.0 { var * var / den } else { f64::INFINITY })
}

/// The smoothed studentized bootstrap of Σ cᵢ mean(xᵢ): T* = (L̂* − L̂) / se*, each learned
/// group resampled on its own, each resampled seed jittered by N(0, sᵢ²/nᵢ); the interval [L̂ − se t*₀.₉₇₅, L̂ − se t*₀.₀₂₅] and the p-value
/// 2 min(P*(T* ≥ t₀), P*(T* ≤ t₀)) at t₀ = (L̂ − line) / se.
fn bootstrap_t(groups: &[(&[f64], f64)], line: f64, resamples: usize, seed: u64) -> Test {
    use rand::{Rng, SeedableRng};
    let (est, se, _) = moments(groups);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut draws: Vec<Vec<f64>> = groups.iter().map(|(x, _)| x.to_vec()).collect();
    let mut ts = Vec::with_capacity(resamples);
    for _ in 0..resamples {
        for (d, (x, _)) in draws.iter_mut().zip(groups) {
            if x.len() > 1 {
                // Smoothed: each resampled seed jittered by N(0, h²), h = s/√n (Silverman and
                // Young 1987), so that a resample of near-equal seeds (one outlier left out)
                // cannot make t* explode.
                let (n, m) = (x.len() as f64, super::mean(x));
                let h = (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
                for v in d.iter_mut() {
                    let (u, w): (f64, f64) = (rng.random::<f64>().max(f64::MIN_POSITIVE), rng.random());
                    let z = (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * w).cos();
                    *v = x[rng.random_range(0..x.len())] + h * z;
                }
            }
        }
        let g: Vec<(&[f64], f64)> = draws.iter().zip(groups).map(|(d, (_, c))| (d.as_slice(), *c)).collect();
        let (e, s, _) = moments(&g);
        // A resample without spread has t = ±∞ (0 at the estimate itself).
        ts.push(match (s > 0.0, e.total_cmp(&est)) {
            (true, _) => (e - est) / s,
            (false, std::cmp::Ordering::Greater) => f64::INFINITY,
            (false, std::cmp::Ordering::Less) => f64::NEG_INFINITY,
            (false, std::cmp::Ordering::Equal) => 0.0,
        });
    }
    ts.sort_by(f64::total_cmp);
    let q = |p: f64| super::quantile_sorted(&ts, p);
    let t0 = (est - line) / se;
    let above = ts.iter().filter(|&&t| t >= t0).count();
    let below = ts.iter().filter(|&&t| t <= t0).count();
    Test {
        effect: Interval {
            estimate: est,
            low: est - se * q(0.975),
            high: est - se * q(0.025),
        },
        p: (2.0 * above.min(below) as f64 / resamples as f64).min(1.0),
        line,
    }
}

/// Welch's t alone: Student's t with Welch–Satterthwaite degrees of freedom (the part of
/// [`linear`] that is exact on normal seeds).
pub fn welch(groups: &[(&[f64], f64)], line: f64) -> Test {
    assert!(groups.iter().all(|(x, _)| !x.is_empty()), "every group needs a score");
    let (estimate, se, df) = moments(groups);
    if se <= 0.0 {
        let point = Interval {
            estimate,
            low: estimate,
            high: estimate,
        };
        let p = if estimate == line { 1.0 } else { 0.0 };
        return Test { effect: point, p, line };
    }
    let q = t_quantile(0.975, df);
    Test {
        effect: Interval {
            estimate,
            low: estimate - q * se,
            high: estimate + q * se,
        },
        p: (2.0 * t_cdf(-((estimate - line) / se).abs(), df)).min(1.0),
        line,
    }
}

/// The comparison of mean(x) − mean(y) with `line` ([`linear`] with coefficients 1 and −1).
pub fn difference(x: &[f64], y: &[f64], line: f64) -> Test {
    linear(&[(x, 1.0), (y, -1.0)], line)
}

/// The comparison of mean(a) ÷ mean(b) with `line`. A deterministic `b` (one value) scales
/// [`linear`] exactly; two learned series are linearized (the delta method: R̂ − R ≈
/// (ā − R b̄) / b̄, the combination with coefficients 1/b̄ and −R̂/b̄).
pub fn ratio(a: &[f64], b: &[f64], line: f64) -> Test {
    let mb = super::mean(b);
    if b.len() < 2 {
        return linear(&[(a, 1.0 / mb)], line);
    }
    let r = super::mean(a) / mb;
    // The combination is 0 at the estimate: shift it, and the line with it, by R̂.
    let t = linear(&[(a, 1.0 / mb), (b, -r / mb)], line - r);
    Test {
        effect: Interval {
            estimate: r,
            low: r + t.effect.low,
            high: r + t.effect.high,
        },
        p: t.p,
        line,
    }
}

/// The least-squares slope of y on x over every (x, y) pair compared with `line`, with its
/// 95% t interval (n − 2 degrees of freedom).
///
/// # Panics
/// With fewer than 3 pairs, or all x equal.
pub fn slope(x: &[f64], y: &[f64], line: f64) -> Test {
    assert!(x.len() == y.len() && x.len() >= 3, "a slope needs 3 pairs or more");
    let n = x.len() as f64;
    let (mx, my) = (super::mean(x), super::mean(y));
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    assert!(sxx > 0.0, "a slope needs two x values");
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let b = sxy / sxx;
    let rss: f64 = x.iter().zip(y).map(|(a, c)| (c - my - b * (a - mx)).powi(2)).sum();
    let df = n - 2.0;
    let se = (rss / df / sxx).sqrt();
    let q = t_quantile(0.975, df);
    let p = if !(se.is_finite() && b.is_finite()) {
        1.0
    } else if se > 0.0 {
        (2.0 * t_cdf(-((b - line) / se).abs(), df)).min(1.0)
    } else if b == line {
        1.0
    } else {
        0.0
    };
    Test {
        effect: Interval {
            estimate: b,
            low: b - q * se,
            high: b + q * se,
        },
        p,
        line,
    }
}

/// Kendall's τ-b of the pairs (x, y) and the two-sided p-value of τ = 0 (the normal
/// approximation with the variance corrected for ties in x and in y, as scipy's
/// `kendalltau(method="asymptotic")`).
pub fn kendall(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len();
    let (mut s, mut ties_x, mut ties_y, mut pairs) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for i in 0..n {
        for j in i + 1..n {
            let (dx, dy) = (x[i] - x[j], y[i] - y[j]);
            pairs += 1.0;
            if dx == 0.0 {
                ties_x += 1.0;
            }
            if dy == 0.0 {
                ties_y += 1.0;
            }
            s += (dx * dy).signum() * f64::from(dx != 0.0 && dy != 0.0);
        }
    }
    let tau = s / ((pairs - ties_x) * (pairs - ties_y)).sqrt();
    // Var(S) with ties: [v0 − Σ t(t−1)(2t+5)] / 18 + Σ t(t−1)(t−2) Σ u(u−1)(u−2) / (9 n(n−1)(n−2))
    // + Σ t(t−1) Σ u(u−1) / (2 n(n−1)), over the tie groups t of x and u of y.
    let groups = |v: &[f64]| -> Vec<f64> {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        let mut out = Vec::new();
        let mut k = 1.0;
        for w in s.windows(2) {
            if w[0] == w[1] {
                k += 1.0;
            } else {
                out.push(k);
                k = 1.0;
            }
        }
        out.push(k);
        out
    };
    let (gx, gy) = (groups(x), groups(y));
    let nf = n as f64;
    let sum = |g: &[f64], f: &dyn Fn(f64) -> f64| g.iter().map(|&t| f(t)).sum::<f64>();
    let v0 = nf * (nf - 1.0) * (2.0 * nf + 5.0);
    let (vt, vu) = (
        sum(&gx, &|t| t * (t - 1.0) * (2.0 * t + 5.0)),
        sum(&gy, &|t| t * (t - 1.0) * (2.0 * t + 5.0)),
    );
    let (t2, u2) = (sum(&gx, &|t| t * (t - 1.0)), sum(&gy, &|t| t * (t - 1.0)));
    let (t3, u3) = (
        sum(&gx, &|t| t * (t - 1.0) * (t - 2.0)),
        sum(&gy, &|t| t * (t - 1.0) * (t - 2.0)),
    );
    let var =
        (v0 - vt - vu) / 18.0 + t3 * u3 / (9.0 * nf * (nf - 1.0) * (nf - 2.0)) + t2 * u2 / (2.0 * nf * (nf - 1.0));
    let z = s / var.sqrt();
    (tau, 2.0 * normal_tail(z.abs()))
}

/// P(Z > z) for a standard normal Z.
fn normal_tail(z: f64) -> f64 {
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

/// The complementary error function (a Chebyshev fit, relative error below 1.2e-7).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.265_512_23
            + t * (1.000_023_68
                + t * (0.374_091_96
                    + t * (0.096_784_18
                        + t * (-0.186_288_06
                            + t * (0.278_868_07
                                + t * (-1.135_203_98
                                    + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77)))))))))
            .exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

/// Holm's step-down adjustment of a family of p-values (Holm 1979): the k-th smallest
/// becomes max over j ≤ k of min(1, (m − j + 1) p₍ⱼ₎). Controls the family-wise error rate
/// at the level compared with, whatever the dependence between the tests.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut out = vec![0.0; m];
    let mut running: f64 = 0.0;
    for (k, &i) in order.iter().enumerate() {
        running = running.max(((m - k) as f64 * p[i]).min(1.0));
        out[i] = running;
    }
    out
}

#[cfg(test)]
mod tests;
