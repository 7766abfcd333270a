#!/usr/bin/env bash
# The Slurm path of docs/cluster.md, tested on a real single-node Slurm (local-cluster.sh):
# a smoke-budget figure's job lines (fig10b, three lines) go in as an array capped at two
# tasks; while task 1 trains, it gets USR1 as at a time limit (scancel --signal=USR1 --batch),
# checkpoints, exits 75 and requeues itself; released (scontrol update BeginTime=now), it
# resumes. Then --collect must give the in-process run's figure CSV byte for byte, and the
# interrupted run's final checkpoint must equal the uninterrupted one's (a bit-exact resume).
#
# Needs root and the packages slurmctld, slurmd, slurm-client and munge. Under CI=true it
# fails when the cluster cannot start; elsewhere it then skips the cluster with a message
# naming why and still runs array.sh under bash with SLURM_ARRAY_TASK_ID set.
# XTASK_BIN: the built binary (default target/debug/xtask, which `cargo test --workspace`
# builds).
set -euo pipefail
cd "$(dirname "$0")/../.."
xtask=${XTASK_BIN:-target/debug/xtask}
[ -x "$xtask" ] || { echo "slurm test: $xtask is not built (cargo test --workspace builds it)" >&2; exit 1; }
tmp=$(mktemp -d)
fail() { echo "slurm test: FAILED: $*" >&2; exit 1; }
say() { echo "slurm test: $*"; }

"$xtask" figure fig10b --budget smoke --results "$tmp/in-process" >/dev/null 2>&1
"$xtask" figure fig10b --budget smoke --results "$tmp/slurm" --emit-jobs "$tmp/jobs.txt" >/dev/null
n=$(grep -c . "$tmp/jobs.txt")
[ "$n" -ge 2 ] || fail "expected several job lines, got $n"
mkdir -p "$tmp/logs"

same_results() {
  "$xtask" figure fig10b --budget smoke --results "$tmp/slurm" --collect >/dev/null 2>&1
  cmp "$tmp/slurm/fig10b/fig10b.csv" "$tmp/in-process/fig10b/fig10b.csv" \
    || fail "the figure CSV differs from the in-process run's"
  for d in "$tmp"/in-process/runs/*/; do
    cmp "$d/checkpoint.ckpt" "$tmp/slurm/runs/$(basename "$d")/checkpoint.ckpt" \
      || fail "run $(basename "$d"): the checkpoint differs from the uninterrupted run's"
  done
}

why=""
[ "$(id -u)" -eq 0 ] || why="not root"
for c in slurmctld slurmd sbatch munged; do command -v "$c" >/dev/null || why="${why:+$why; }no $c"; done
if [ -n "$why" ]; then
  [ "${CI:-}" = true ] && fail "cannot start a Slurm cluster: $why"
  say "skipping the cluster ($why); running array.sh under bash with SLURM_ARRAY_TASK_ID set"
  for i in $(seq "$n"); do SLURM_ARRAY_TASK_ID=$i bash scripts/slurm/array.sh "$tmp/jobs.txt" > "$tmp/logs/$i.log" 2>&1 \
    || fail "line $i: $(tail -3 "$tmp/logs/$i.log")"; done
  for bad in 0 "$((n + 1))" x; do
    if SLURM_ARRAY_TASK_ID=$bad bash scripts/slurm/array.sh "$tmp/jobs.txt" >/dev/null 2>&1; then fail "task id $bad was accepted"; fi
  done
  same_results
  say "ok (array.sh under bash)"
  rm -rf "$tmp"
  exit 0
fi

cluster=$tmp/cluster
trap 'scripts/slurm/local-cluster.sh stop "$cluster"' EXIT
eval "$(scripts/slurm/local-cluster.sh start "$cluster")"
say "cluster up ($(sinfo -h -o '%N %c CPUs %T'))"
array=$(sbatch --parsable --array="1-$n%2" --output="$tmp/logs/%A_%a.log" scripts/slurm/array.sh "$tmp/jobs.txt")
array=${array%%;*}
say "array job $array: $n tasks, at most 2 at once"

# Task 1's run: catch its training process mid-run (it holds the run directory's lock and has
# logged an episode), hold it, signal the batch script as Slurm does before a time limit,
# and let it go on.
run1=$(grep -o -- "--run-dir [^ ]*" <(sed -n 1p "$tmp/jobs.txt") | head -1 | cut -d' ' -f2)
holder=""
for _ in $(seq 30000); do
  if [ -f "$run1/.lock" ] && [ -f "$run1/metrics.csv" ] && [ "$(wc -l < "$run1/metrics.csv")" -ge 2 ]; then
    ino=$(stat -c %i "$run1/.lock")
    holder=$(awk -v i=":$ino" '$2 == "FLOCK" && substr($6, length($6) - length(i) + 1) == i { print $5 }' /proc/locks | head -1)
    [ -n "$holder" ] && break
  fi
  sleep 0.005
done
[ -n "$holder" ] || fail "task 1 was not caught training"
kill -STOP "$holder"
[ -f "$run1/summary.json" ] && grep -q '"finished": true' "$run1/summary.json" && fail "task 1 had finished already"
scancel --signal=USR1 --batch "${array}_1"
for _ in $(seq 500); do grep -q "== USR1: passing it to the line" "$tmp/logs/${array}_1.log" 2>/dev/null && break; sleep 0.02; done
kill -CONT "$holder"
grep -q "== USR1: passing it to the line" "$tmp/logs/${array}_1.log" || fail "the batch script did not get USR1"

# It checkpoints, exits 75 and requeues itself; then held until its BeginTime: release it.
for _ in $(seq 1500); do grep -q "requeueing job" "$tmp/logs/${array}_1.log" && break; sleep 0.1; done
grep -q "line exited 75" "$tmp/logs/${array}_1.log" || fail "task 1 did not exit 75 after USR1: $(tail -5 "$tmp/logs/${array}_1.log")"
[ -f "$run1/checkpoint.ckpt" ] || fail "task 1 left no checkpoint"
grep -q '"finished": true' "$run1/summary.json" 2>/dev/null && fail "task 1's run is marked finished after the stop"
for _ in $(seq 300); do
  [ "$(squeue -h -j "${array}_1" -o %t 2>/dev/null)" = PD ] && break
  sleep 0.1
done
say "task 1 checkpointed and was requeued ($(squeue -h -j "${array}_1" -o '%t %r'))"
scontrol update JobId="$(squeue -h -j "${array}_1" -o %A)" StartTime=now

for _ in $(seq 3000); do
  [ -z "$(squeue -h -j "$array" 2>/dev/null)" ] && break
  sleep 0.2
done
[ -z "$(squeue -h -j "$array")" ] || fail "the array did not finish: $(squeue -j "$array")"
grep -q "restart 1" "$tmp/logs/${array}_1.log" || fail "task 1 did not start again"
grep -q "resuming from its checkpoint at step" "$tmp/logs/${array}_1.log" || fail "task 1 did not resume"
for i in $(seq "$n"); do
  tail -1 "$tmp/logs/${array}_$i.log" | grep -q "line exited 0" || fail "task $i: $(tail -3 "$tmp/logs/${array}_$i.log")"
done
same_results
say "ok ($n tasks, one stopped by USR1, requeued and resumed bit-exactly)"
rm -rf "$tmp/in-process" "$tmp/slurm"
[ "${KEEP_LOGS:-}" = 1 ] && say "logs in $tmp/logs" || true
