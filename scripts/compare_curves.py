#!/usr/bin/env python3
"""The learning curves of two sets of runs of one point, side by side in distribution.

Each run directory's `evals.csv` holds its periodic deterministic evaluations (the selection
seeds, `run.eval_every_steps`). At every step both sets evaluated, this prints the mean of
`mean_return` over each set's seeds with a 95% percentile-bootstrap interval (10 000 resamples,
a fixed generator), and whether the two intervals overlap, and writes the per-seed rows and the
per-step summary as CSV.

    python3 scripts/compare_curves.py OUT_PREFIX NAME_A NAME_B --a RUN_DIR... --b RUN_DIR...

writes OUT_PREFIX_seeds.csv (path, seed, step, mean_return) and OUT_PREFIX.csv (step, and per
path the mean and its interval, then `overlap`). Standard library only.
"""

import argparse
import csv
import json
import random
from pathlib import Path


def curve(run_dir):
    """(seed, {step: mean_return}) of one run directory."""
    seed = json.loads((Path(run_dir) / "summary.json").read_text())["seed"]
    with open(Path(run_dir) / "evals.csv") as f:
        return seed, {int(r["step"]): float(r["mean_return"]) for r in csv.DictReader(f)}


def interval(values, rng, resamples=10_000):
    """The mean and its 95% percentile-bootstrap interval."""
    n = len(values)
    means = sorted(sum(rng.choice(values) for _ in range(n)) / n for _ in range(resamples))
    return sum(values) / n, means[int(0.025 * resamples)], means[int(0.975 * resamples) - 1]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out")
    p.add_argument("name_a")
    p.add_argument("name_b")
    p.add_argument("--a", nargs="+", required=True)
    p.add_argument("--b", nargs="+", required=True)
    args = p.parse_args()
    sets = {args.name_a: [curve(d) for d in args.a], args.name_b: [curve(d) for d in args.b]}
    steps = sorted(set.intersection(*(set(c) for runs in sets.values() for _, c in runs)))
    rng = random.Random(0)
    with open(f"{args.out}_seeds.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["path", "seed", "step", "mean_return"])
        for name, runs in sets.items():
            for seed, c in sorted(runs):
                for s in steps:
                    w.writerow([name, seed, s, c[s]])
    rows = []
    for s in steps:
        row = {"step": s}
        for name, runs in sets.items():
            m, lo, hi = interval([c[s] for _, c in runs], rng)
            row.update({f"{name}_mean": m, f"{name}_low": lo, f"{name}_high": hi})
        a, b = args.name_a, args.name_b
        row["overlap"] = row[f"{a}_low"] <= row[f"{b}_high"] and row[f"{b}_low"] <= row[f"{a}_high"]
        rows.append(row)
    with open(f"{args.out}.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        cells = "  ".join(
            f"{n} {r[f'{n}_mean']:.1f} [{r[f'{n}_low']:.1f}, {r[f'{n}_high']:.1f}]" for n in sets
        )
        print(f"step {r['step']:>6}: {cells}  overlap: {r['overlap']}")


if __name__ == "__main__":
    main()
