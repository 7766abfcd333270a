#!/usr/bin/env python3
"""Prints the ablation rows under runs/ablation/ as a Markdown table: per row the seeds' mean,
worst and best evaluated sum-rate (10 deterministic episodes on the standard evaluation
fading seeds), ratios to hover and to go-to-best with fixed phases, violations, wall time.
Usage: scripts/ablation_table.py [ROW ...] (default: every row, alphabetically)."""
import json, os, sys

HOVER, FIXED_FLIGHT, GO_TO_BEST = 523.4, 1290.5, 2032.8  # the same 10 evaluation seeds
root = "runs/ablation"
rows = sys.argv[1:] or sorted(os.listdir(root))
print("| row | seeds | sum-rate mean ± spread | worst | ÷ hover | ÷ go-to-best fixed (mean / worst) | violations / episode (mean, max) | wall s (3 seeds) |")
print("|---|---|---|---|---|---|---|---|")
for name in rows:
    d = os.path.join(root, name)
    sums = []
    for s in sorted(os.listdir(d)):
        p = os.path.join(d, s, "summary.json")
        if os.path.isdir(os.path.join(d, s)) and os.path.exists(p):
            sums.append(json.load(open(p)))
    if not sums:
        continue
    m = [x["mean_sum_rate"] for x in sums]
    v = [x["mean_violations"] for x in sums]
    mean = sum(m) / len(m)
    spread = (sum((x - mean) ** 2 for x in m) / len(m)) ** 0.5
    ref = GO_TO_BEST if "hybrid" in name else FIXED_FLIGHT
    tag = " (÷ go-to-best)" if "hybrid" in name else ""
    print(f"| {name} | {len(m)} | {mean:.0f} ± {spread:.0f} | {min(m):.0f} | {mean / HOVER:.2f} | "
          f"{mean / ref:.2f} / {min(m) / ref:.2f}{tag} | {sum(v) / len(v):.2f}, {max(v):.2f} | "
          f"{sum(x['wall_time_s'] for x in sums):.0f} |")
