"""Writes crates/aris-experiment/tests/fixtures/rliable.json: score arrays and what the
`rliable` package computes on them (point estimates and 95% stratified-bootstrap percentile
intervals, 50 000 replications), and what scipy computes for the report's intervals and tests
(Student's t quantiles, Welch's interval, the slope's interval, Kendall's tau-b), for
`aris_experiment::stats` to be checked against.

pandas stays below 3: rliable's `arch` dependency breaks on pandas 3.

    python -m venv /tmp/rl && /tmp/rl/bin/pip install rliable==1.2.0 arch==7.2.0 numpy==2.4.6 scipy==1.17.1 "pandas==2.2.3"
    /tmp/rl/bin/python scripts/rliable_fixture.py
"""

import json
import pathlib

import arch
import numpy as np
import rliable
import scipy
from rliable import library as rly
from rliable import metrics

rng = np.random.RandomState(20261217)
# runs x tasks, as rliable arranges them: 5 seeds at 4 points of a sweep.
x = np.round(rng.normal(1000.0, 60.0, size=(5, 4)) + np.array([0.0, 40.0, 80.0, 120.0]), 3)
y = np.round(rng.normal(960.0, 80.0, size=(5, 4)) + np.array([0.0, 40.0, 80.0, 120.0]), 3)
one = x[:, :1]
# A reference: one value, which resamples to itself.
reference = np.array([[1010.0]])
# 3 and 10 seeds at one point.
three = x[:3, :1]
ten = np.round(rng.normal(1000.0, 60.0, size=(10, 1)), 3)
# Four series at one point for a difference of differences, (a - b) - (c - d).
a, b, c, d = (np.round(rng.normal(m, 50.0, size=(5, 1)), 3) for m in (1000.0, 900.0, 800.0, 760.0))


def interval(scores, func):
    point, iv = rly.get_interval_estimates(
        {"s": scores}, func, reps=50000, random_state=np.random.RandomState(7)
    )
    return [float(np.squeeze(point["s"])), float(np.squeeze(iv["s"][0])), float(np.squeeze(iv["s"][1]))]


cases = {
    "mean_one_point": interval(one, lambda s: np.array([np.mean(s)])),
    "iqm_sweep": interval(x, lambda s: np.array([metrics.aggregate_iqm(s)])),
    "difference_one_point": interval(
        [x[:, :1], y[:, :1]], lambda a, b: np.array([np.mean(a) - np.mean(b)])
    ),
    "improvement_sweep": interval(
        [x, y], lambda a, b: np.array([metrics.probability_of_improvement(a, b)])
    ),
    "difference_to_reference": interval(
        [one, reference], lambda p, r: np.array([np.mean(p) - np.mean(r)])
    ),
    "mean_three_seeds": interval(three, lambda s: np.array([np.mean(s)])),
    "mean_ten_seeds": interval(ten, lambda s: np.array([np.mean(s)])),
    "difference_of_differences": interval(
        [a, b, c, d],
        lambda p, q, r, t: np.array([(np.mean(p) - np.mean(q)) - (np.mean(r) - np.mean(t))]),
    ),
}

# The report's intervals (stats::linear's Welch part) and tests, as scipy computes them.
welch = scipy.stats.ttest_ind(one[:, 0], y[:, 0], equal_var=False)
welch_ci = welch.confidence_interval(0.95)
xs = np.repeat(np.array([20.0, 40.0, 80.0, 120.0]), 5)
ys = x.T.reshape(-1)
fit = scipy.stats.linregress(xs, ys)
q = scipy.stats.t.ppf(0.975, len(xs) - 2)
tau = scipy.stats.kendalltau(xs, ys, method="asymptotic")
scipy_cases = {
    "t_quantiles": {str(df): float(scipy.stats.t.ppf(0.975, df)) for df in (1.0, 2.5, 4.0, 7.3, 9.0, 30.0)},
    "welch_one_point": {
        "estimate": float(np.mean(one) - np.mean(y[:, 0])),
        "low": float(welch_ci.low),
        "high": float(welch_ci.high),
        "p": float(welch.pvalue),
    },
    "slope_sweep": {
        "estimate": float(fit.slope),
        "low": float(fit.slope - q * fit.stderr),
        "high": float(fit.slope + q * fit.stderr),
        "p": float(fit.pvalue),
    },
    "kendall_sweep": {"tau": float(tau.statistic), "p": float(tau.pvalue)},
}
out = {
    "made_by": "scripts/rliable_fixture.py",
    "versions": {
        "rliable": getattr(rliable, "__version__", "1.2.0"),
        "arch": arch.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "pandas": __import__("pandas").__version__,
    },
    # Per point (task), the seeds' scores: the transpose of rliable's runs x tasks.
    "x": x.T.tolist(),
    "y": y.T.tolist(),
    "reference": reference.T.tolist(),
    "ten": ten.T.tolist(),
    "abcd": [a.T.tolist()[0], b.T.tolist()[0], c.T.tolist()[0], d.T.tolist()[0]],
    "sweep_x": xs.tolist(),
    "scipy": scipy_cases,
    "cases": {k: {"estimate": v[0], "low": v[1], "high": v[2]} for k, v in cases.items()},
}
path = pathlib.Path(__file__).resolve().parent.parent / "crates/aris-experiment/tests/fixtures/rliable.json"
path.write_text(json.dumps(out, indent=1) + "\n")
print(path)
