#!/usr/bin/env python3
"""Prints the ablation rows under runs/ablation/ as a Markdown table: per row the seeds' mean,
worst and best evaluated sum-rate (10 deterministic episodes on the standard evaluation
fading seeds), ratios to hover and to go-to-best with fixed phases, violations, wall time.
Usage: scripts/ablation_table.py [--csv FILE] [ROW ...] (default: every row, alphabetically);
--csv also writes one line per row and seed (the file committed as results/ablation/quick.csv)."""
import csv, json, os, sys

HOVER, FIXED_FLIGHT, GO_TO_BEST = 523.4, 1290.5, 2032.8  # the same 10 evaluation seeds
root = os.environ.get("ABLATION_ROOT", "runs/ablation")  # runs/paper-budget for the 150K runs
args = sys.argv[1:]
out = None
if args[:1] == ["--csv"]:
    out, args = args[1], args[2:]
rows = args or sorted(os.listdir(root))
per_seed = []
print("| row | seeds | sum-rate mean ± spread | worst | ÷ hover | ÷ go-to-best fixed (mean / worst) | violations / episode (mean, max) | wall s (3 seeds) |")
print("|---|---|---|---|---|---|---|---|")
for name in (r for r in rows if os.path.isdir(os.path.join(root, r))):
    d = os.path.join(root, name)
    sums = []
    for s in sorted(os.listdir(d)):
        p = os.path.join(d, s, "summary.json")
        if os.path.isdir(os.path.join(d, s)) and os.path.exists(p):
            j = json.load(open(p))
            sums.append(j)
            b = j.get("best") or {}
            per_seed.append([name, j["seed"], j["steps"], round(j["mean_sum_rate"], 3), round(j["std_sum_rate"], 3),
                             j["mean_violations"], round(j["mean_energy_j"], 1), round(j["wall_time_s"], 1),
                             round(j["steps_per_s"], 1), round(b["mean_sum_rate"], 3) if b else "",
                             b.get("step", ""), b.get("mean_violations", "")])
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
if out:
    os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
    with open(out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["row", "seed", "steps", "mean_sum_rate", "std_sum_rate", "mean_violations", "mean_energy_j",
                    "wall_time_s", "steps_per_s", "best_mean_sum_rate", "best_step", "best_mean_violations"])
        w.writerows(per_seed)
