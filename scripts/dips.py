#!/usr/bin/env python3
"""How far a run's periodic evaluations fall below its final one, and what the critic did then.

For each run directory (a `cargo xtask train` run with `run.eval_every_steps`), after the
first `--after` share of training (20% by default, issue 34's measure): the lowest periodic
evaluation (`evals.csv`, mean sum-rate on the selection seeds) divided by the last one, the
step of that lowest point, and from `metrics.csv` (the last update's value diagnostics, one row
per episode) the highest and the lowest mean critic estimate `q_mean` after the same share,
the largest temperature `ent_coef`, and the training violations per episode.

    python3 scripts/dips.py OUT.csv ARM=RUN_DIR_PARENT...

writes one row per run (arm, seed, min_over_final, min_step, final, q_high, q_low, alpha_max,
train_violations) and prints them with each arm's worst ratio. Standard library only.
"""

import csv
import json
import sys
from pathlib import Path


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def run_row(arm, run_dir, after):
    summary = json.loads((run_dir / "summary.json").read_text())
    evals = rows(run_dir / "evals.csv")
    total = summary["target_steps"]
    late = [e for e in evals if int(e["step"]) > after * total]
    final = float(evals[-1]["mean_sum_rate"])
    low = min(late, key=lambda e: float(e["mean_sum_rate"]))
    metrics = [m for m in rows(run_dir / "metrics.csv") if int(m["step"]) > after * total]
    # Per 10 episodes, so that one update's noise is not the extreme.
    q = [float(m["q_mean"]) for m in metrics]
    blocks = [sum(q[i : i + 10]) / len(q[i : i + 10]) for i in range(0, len(q), 10)]
    return {
        "arm": arm,
        "seed": summary["seed"],
        "min_over_final": round(float(low["mean_sum_rate"]) / final, 4),
        "min_step": int(low["step"]),
        "final": round(final, 1),
        "q_high": round(max(blocks), 1),
        "q_low": round(min(blocks), 1),
        "alpha_max": round(max(float(m["ent_coef"]) for m in metrics), 4),
        "train_violations": round(sum(float(m["violations"]) for m in metrics) / len(metrics), 3),
    }


def main():
    after = 0.2
    args = sys.argv[1:]
    if len(args) < 2:
        sys.exit(__doc__)
    out, arms = args[0], args[1:]
    table = []
    for spec in arms:
        arm, parent = spec.rsplit("=", 1)
        for run_dir in sorted(p for p in Path(parent).iterdir() if (p / "evals.csv").is_file()):
            table.append(run_row(arm, run_dir, after))
    with open(out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0]))
        w.writeheader()
        w.writerows(table)
    for r in table:
        print(r)
    for arm in dict.fromkeys(r["arm"] for r in table):
        worst = min(r["min_over_final"] for r in table if r["arm"] == arm)
        print(f"{arm}: worst lowest-after-20% / final = {worst}")


if __name__ == "__main__":
    main()
