//! `aris_experiment::stats` against the `rliable` package on the same arrays
//! (`fixtures/rliable.json`, written by `scripts/rliable_fixture.py`): point estimates equal
//! to rounding, bootstrap bounds within Monte-Carlo error (the two draw different resamples).

use aris_experiment::stats::{self, Interval};
use serde_json::Value;

fn fixture() -> Value {
    let text = include_str!("fixtures/rliable.json");
    serde_json::from_str(text).expect("the fixture is JSON")
}

fn strata(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect())
        .collect()
}

fn views(s: &[Vec<f64>]) -> Vec<&[f64]> {
    s.iter().map(Vec::as_slice).collect()
}

fn check(name: &str, ours: Interval, theirs: &Value) {
    let get = |k: &str| theirs[k].as_f64().unwrap();
    let (est, low, high) = (get("estimate"), get("low"), get("high"));
    assert!(
        (ours.estimate - est).abs() <= 1e-9 * est.abs().max(1.0),
        "{name}: {ours:?} vs {theirs}"
    );
    // Monte-Carlo error of a percentile of 50 000 resamples: well under 3% of the width.
    let tol = 0.03 * (high - low);
    eprintln!(
        "{name}: ours {:.4} [{:.4}, {:.4}], rliable {est:.4} [{low:.4}, {high:.4}]",
        ours.estimate, ours.low, ours.high
    );
    assert!((ours.low - low).abs() <= tol, "{name} low: {ours:?} vs {theirs}");
    assert!((ours.high - high).abs() <= tol, "{name} high: {ours:?} vs {theirs}");
}

#[test]
fn point_estimates_and_intervals_match_rliable() {
    let f = fixture();
    let (x, y) = (strata(&f["x"]), strata(&f["y"]));
    let (xv, yv) = (views(&x), views(&y));
    let cases = &f["cases"];
    check(
        "mean_one_point",
        stats::bootstrap_mean_interval(&x[0], 1),
        &cases["mean_one_point"],
    );
    check(
        "iqm_sweep",
        stats::bootstrap(&[&xv], |g| stats::iqm(g[0]), stats::BOOTSTRAP_REPS, 0.95, 2),
        &cases["iqm_sweep"],
    );
    check(
        "difference_one_point",
        stats::bootstrap_difference_interval(&x[0], &y[0], 3),
        &cases["difference_one_point"],
    );
    check(
        "improvement_sweep",
        stats::improvement_interval(&xv, &yv, 4),
        &cases["improvement_sweep"],
    );
}
