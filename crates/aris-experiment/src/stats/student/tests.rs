//! Tests of `student.rs`.

use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn t_quantiles_and_cdf_match_the_tables() {
    // scipy.stats.t.ppf(0.975, df).
    for (df, q) in [
        (1.0, 12.706_204_736),
        (2.0, 4.302_652_730),
        (4.0, 2.776_445_105),
        (9.0, 2.262_157_163),
        (30.0, 2.042_272_456),
        (1000.0, 1.962_339_081),
    ] {
        assert!(
            close(t_quantile(0.975, df), q, 1e-8),
            "df {df}: {}",
            t_quantile(0.975, df)
        );
    }
    for df in [1.5, 4.7, 13.2] {
        for p in [0.01, 0.3, 0.9, 0.999] {
            assert!(close(t_cdf(t_quantile(p, df), df), p, 1e-10), "df {df} p {p}");
        }
    }
    assert_eq!(t_cdf(0.0, 3.0), 0.5);
    assert!(close(ln_gamma(5.0), 24f64.ln(), 1e-13) && close(ln_gamma(0.5), std::f64::consts::PI.sqrt().ln(), 1e-13));
}

#[test]
fn symmetric_data_give_student_t_and_references_add_no_variance() {
    // Mean 3, s = √2.5, se = √0.5, t(0.975, 4) = 2.776445.
    let x = [1.0, 2.0, 3.0, 4.0, 5.0];
    let t = welch(&[(&x, 1.0)], 0.0);
    let h = 2.776_445_105 * 0.5f64.sqrt();
    assert!(
        close(t.effect.low, 3.0 - h, 1e-8) && close(t.effect.high, 3.0 + h, 1e-8),
        "{t:?}"
    );
    // The hull holds Welch's interval; at 3 seeds it is Welch's alone.
    let hull = linear(&[(&x, 1.0)], 0.0);
    assert!(
        hull.effect.low <= t.effect.low && hull.effect.high >= t.effect.high,
        "{hull:?}"
    );
    assert_eq!(linear(&[(&x[..3], 1.0)], 0.0), welch(&[(&x[..3], 1.0)], 0.0));
    // Against a reference of one value the interval is the learned side's, shifted.
    let d = welch(&[(&x, 1.0), (&[10.0], -1.0)], 0.0);
    assert!(
        close(d.effect.low, -7.0 - h, 1e-8) && close(d.effect.high, -7.0 + h, 1e-8),
        "{d:?}"
    );
    let d = difference(&x, &[10.0], 0.0);
    assert!(close(d.effect.low, hull.effect.low - 10.0, 1e-9), "{d:?}");
    assert!(d.p < 0.01, "{d:?}");
    // The ratio to a reference is the scaled mean.
    let r = ratio(&x, &[2.0], 1.0);
    assert!(
        close(r.effect.estimate, 1.5, 1e-12) && close(r.effect.low, hull.effect.low / 2.0, 1e-9),
        "{r:?}"
    );
    // The 95% interval excludes the line exactly when p < 0.05.
    for line in [0.0, 1.0, 1.2, 1.3, 3.0, 4.8, 5.0, 6.0] {
        let t = linear(&[(&[1.0, 2.0, 2.5, 4.0, 9.0], 1.0)], line);
        assert_eq!(t.p < 0.05, t.effect.side_of(line).is_some(), "line {line}: {t:?}");
    }
    // No variance anywhere: the point.
    let c = difference(&[2.0; 5], &[1.0], 0.0);
    assert_eq!((c.effect.low, c.effect.high, c.p), (1.0, 1.0, 0.0));
}

#[test]
fn slope_kendall_and_holm_by_hand() {
    // y = 2x + e with e = (1, −1, −1, 1): slope 2 exactly (e is orthogonal to x).
    let x = [1.0, 2.0, 3.0, 4.0];
    let s = slope(&x, &[3.0, 3.0, 5.0, 9.0], 0.0);
    assert!(close(s.effect.estimate, 2.0, 1e-12), "{s:?}");
    // rss 4, df 2, sxx 5: se = √(4 / 2 / 5), t(0.975, 2) = 4.302653.
    assert!(close(s.effect.high - 2.0, 4.302_652_730 * 0.4f64.sqrt(), 1e-8), "{s:?}");
    // 5 concordant pairs, 1 discordant: τ = 4/6; Var(S) = 4·3·13/18, z = 4/√8.667.
    let (tau, p) = kendall(&x, &[1.0, 3.0, 2.0, 4.0]);
    assert!(close(tau, 4.0 / 6.0, 1e-12) && close(p, 0.174_231, 1e-5), "{tau} {p}");
    // Holm: 0.005·4, 0.01·3, 0.03·2, then 0.04·1 held up to 0.06.
    let adj = holm(&[0.01, 0.04, 0.03, 0.005]);
    for (a, b) in adj.iter().zip([0.03, 0.06, 0.06, 0.02]) {
        assert!(close(*a, b, 1e-12), "{adj:?}");
    }
}

/// A standard normal draw (Box–Muller).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let (u, v): (f64, f64) = (rng.random::<f64>().max(1e-300), rng.random());
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// The share of `reps` simulated 95% intervals that cover the true value, for the mean of
/// n draws and the difference of two series' means (n each, the second twice as spread).
fn coverage(n: usize, lognormal: bool, reps: usize, seed: u64) -> (f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let draw = |rng: &mut ChaCha8Rng| {
        if lognormal {
            (0.5 * normal(rng)).exp()
        } else {
            normal(rng)
        }
    };
    let mean = if lognormal { 0.125f64.exp() } else { 0.0 };
    let (mut one, mut two) = (0, 0);
    for _ in 0..reps {
        let x: Vec<f64> = (0..n).map(|_| draw(&mut rng)).collect();
        let y: Vec<f64> = (0..n).map(|_| 2.0 * draw(&mut rng)).collect();
        let (m, d) = (
            linear_with(&[(&x, 1.0)], 0.0, 999, rng.random()),
            linear_with(&[(&x, 1.0), (&y, -1.0)], 0.0, 999, rng.random()),
        );
        one += usize::from(m.effect.low <= mean && mean <= m.effect.high);
        two += usize::from(d.effect.low <= -mean && -mean <= d.effect.high);
    }
    (one as f64 / reps as f64, two as f64 / reps as f64)
}

/// The coverage table docs/statistics.md quotes: the test recomputes it and compares it with
/// the committed file (`ARIS_WRITE_COVERAGE=1` rewrites the file).
const COVERAGE_CSV: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../results/stats/coverage.csv");

#[test]
fn coverage_at_five_and_ten_seeds() {
    // 2000 replications (999 bootstrap resamples each): a coverage of 0.95 is estimated
    // within ±0.01 (95%).
    let reps = 2000;
    let mut table = String::from("seeds,data,mean,difference,replications\n");
    for n in [3, 5, 10] {
        for lognormal in [false, true] {
            let (m, d) = coverage(n, lognormal, reps, 35 + n as u64);
            let data = if lognormal { "log-normal sigma 0.5" } else { "normal" };
            table += &format!("{n},{data},{m:.3},{d:.3},{reps}\n");
            if n >= 5 {
                assert!(
                    m >= 0.93 && d >= 0.93,
                    "coverage at n = {n}, {data}: mean {m}, difference {d}"
                );
            }
        }
    }
    if std::env::var_os("ARIS_WRITE_COVERAGE").is_some() {
        std::fs::create_dir_all(std::path::Path::new(COVERAGE_CSV).parent().unwrap()).unwrap();
        std::fs::write(COVERAGE_CSV, &table).unwrap();
    }
    // The same cells, each share within 2 replications in 2000: the draws are scalar
    // ChaCha8 and libm (exp, ln, cos), which a CPU without FMA may round differently
    // (AVX2 and AVX-512 machines take the same glibc paths).
    let committed = std::fs::read_to_string(COVERAGE_CSV).unwrap_or_default();
    let cells =
        |t: &str| -> Vec<Vec<String>> { t.lines().map(|l| l.split(',').map(str::to_string).collect()).collect() };
    let (ours, theirs) = (cells(&table), cells(&committed));
    let stale = "results/stats/coverage.csv is stale: rerun with ARIS_WRITE_COVERAGE=1";
    assert_eq!(ours.len(), theirs.len(), "{stale}");
    for (a, b) in ours.iter().zip(&theirs) {
        assert_eq!((a.len(), &a[..2], &a[4..]), (b.len(), &b[..2], &b[4..]), "{stale}");
        for (x, y) in a[2..4].iter().zip(&b[2..4]) {
            if let (Ok(x), Ok(y)) = (x.parse::<f64>(), y.parse::<f64>()) {
                assert!((x - y).abs() <= 0.0011, "{stale}: {a:?} vs {b:?}");
            } else {
                assert_eq!(x, y, "{stale}");
            }
        }
    }
}
