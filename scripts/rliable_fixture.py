"""Writes crates/aris-experiment/tests/fixtures/rliable.json: score arrays and what the
`rliable` package computes on them (point estimates and 95% stratified-bootstrap percentile
intervals, 50 000 replications), for `aris_experiment::stats` to be checked against.

    python -m venv /tmp/rl && /tmp/rl/bin/pip install rliable==1.2.0 arch==7.2.0 numpy==2.4.6 scipy==1.17.1 pandas==2.2.3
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
    "cases": {k: {"estimate": v[0], "low": v[1], "high": v[2]} for k, v in cases.items()},
}
path = pathlib.Path(__file__).resolve().parent.parent / "crates/aris-experiment/tests/fixtures/rliable.json"
path.write_text(json.dumps(out, indent=1) + "\n")
print(path)
