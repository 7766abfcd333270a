#!/usr/bin/env bash
# One ablation row: trains SAC-PER at the quick budget (30K steps, 64x64) on seeds 1-3, two at
# a time, and prints each seed's deterministic evaluation (10 episodes on the standard fading
# seeds) and the row's mean and worst seed. Usage: scripts/ablate.sh NAME [--set K=V ...]
# Runs go to runs/ablation/NAME/seed{1,2,3}; a seed whose summary exists is not retrained.
set -euo pipefail
cd "$(dirname "$0")/.."
name=$1; shift
root=runs/ablation/$name
mkdir -p "$root"
bin=${XTASK_BIN:-target/release/xtask}
run_seed() {
  local s=$1; shift
  [ -f "$root/seed$s/summary.json" ] && return 0
  "$bin" train --budget quick --seed "$s" --run-dir "$root/seed$s" --set run.eval_episodes=10 "$@" \
    > "$root/seed$s.log" 2>&1
}
seeds=${SEEDS:-"1 2 3"}
pids=()
n=0
for s in $seeds; do
  run_seed "$s" "$@" & pids+=($!)
  n=$((n+1))
  if [ $((n % ${JOBS:-2})) -eq 0 ]; then wait "${pids[@]}"; pids=(); fi
done
wait "${pids[@]}" 2>/dev/null || true
python3 - "$root" "$name" $seeds <<'PY'
import json, sys
root, name, seeds = sys.argv[1], sys.argv[2], sys.argv[3:]
rows = []
for s in seeds:
    try:
        j = json.load(open(f"{root}/seed{s}/summary.json"))
    except Exception as e:
        print(f"{name} seed {s}: no summary ({e})"); continue
    rows.append(j)
    b = j.get('best')
    best = f"; best.ckpt (step {b['step']}): {b['mean_sum_rate']:.1f}, violations {b['mean_violations']:.2f}" if b else ""
    print(f"{name} seed {s}: sum-rate {j['mean_sum_rate']:.1f} ± {j['std_sum_rate']:.1f}, "
          f"violations {j['mean_violations']:.2f}, energy {j['mean_energy_j']:.0f} J, "
          f"{j['wall_time_s']:.0f} s, {j['steps_per_s']:.0f} steps/s{best}")
if rows:
    m = [r['mean_sum_rate'] for r in rows]
    v = [r['mean_violations'] for r in rows]
    print(f"ROW {name}: mean {sum(m)/len(m):.1f}, worst {min(m):.1f}, best {max(m):.1f}, "
          f"violations mean {sum(v)/len(v):.2f} max {max(v):.2f}, wall {sum(r['wall_time_s'] for r in rows):.0f} s")
    bs = [r['best'] for r in rows if r.get('best')]
    if len(bs) == len(rows):
        m = [b['mean_sum_rate'] for b in bs]
        v = [b['mean_violations'] for b in bs]
        print(f"ROW {name} (best.ckpt): mean {sum(m)/len(m):.1f}, worst {min(m):.1f}, best {max(m):.1f}, "
              f"violations mean {sum(v)/len(v):.2f} max {max(v):.2f}")
PY
