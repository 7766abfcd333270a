#!/usr/bin/env bash
# One job line of `cargo xtask reproduce --emit-jobs FILE` per Slurm array task.
#
#   sbatch --array=1-$(grep -c . jobs.txt)%16 scripts/slurm/array.sh jobs.txt
#
# Submit it from the checkout (the lines name the built binary and results/ relative to it;
# docs/cluster.md). `%16` caps the tasks running at once. SLURM_ARRAY_TASK_ID N runs the
# file's N-th line (blank lines and `#` comments are not counted). A task logs to
# results/jobs/logs/%A_%a.log (make the folder first: sbatch does not).
#
# Preemption and the time limit: Slurm sends this script USR1 120 s before the limit
# (--signal=B:USR1@120) and SIGTERM at preemption; the script passes either to the line, which
# finishes its episode, checkpoints and exits 75; the script then requeues its own task
# (--requeue allows it), and the requeued task resumes the run from the checkpoint. A line that
# ran before resumes or reuses its runs, and two tasks on one line never train side by side
# (each run directory's lock). Any other failure ends the task with the line's exit status.
#SBATCH --job-name=aris
#SBATCH --cpus-per-task=1
#SBATCH --requeue
#SBATCH --signal=B:USR1@120
#SBATCH --open-mode=append
#SBATCH --output=results/jobs/logs/%A_%a.log
set -uo pipefail
PREEMPTED_EXIT=75
jobs=${1:?usage: sbatch --array=1-N%CAP scripts/slurm/array.sh JOBS.txt}
id=${SLURM_ARRAY_TASK_ID:?SLURM_ARRAY_TASK_ID is not set: submit this script with sbatch --array}
[[ $id =~ ^[1-9][0-9]*$ ]] || { echo "SLURM_ARRAY_TASK_ID ($id) must be a positive integer" >&2; exit 2; }
[ -r "$jobs" ] || { echo "the job file $jobs cannot be read" >&2; exit 2; }
line=$(grep -v -e '^[[:space:]]*$' -e '^[[:space:]]*#' "$jobs" | sed -n "${id}p")
[ -n "$line" ] || { echo "the job file $jobs has no line $id" >&2; exit 2; }

echo "== aris slurm task ${SLURM_ARRAY_JOB_ID:-?}_${id} (job ${SLURM_JOB_ID:-?}, restart ${SLURM_RESTART_COUNT:-0}) on $(hostname) at $(date -Is) =="
echo "$line"
bash -c "$line" &
child=$!
forward() { echo "== $1: passing it to the line (pid $child) =="; kill "-$1" "$child" 2>/dev/null; }
trap 'forward USR1' USR1
trap 'forward TERM' TERM
# `wait` returns early when a trapped signal arrives: wait again until the line has ended.
while true; do
  wait "$child"
  rc=$?
  kill -0 "$child" 2>/dev/null || break
done
echo "== line exited $rc at $(date -Is) =="
if [ "$rc" -eq "$PREEMPTED_EXIT" ] && [ -n "${SLURM_JOB_ID:-}" ]; then
  echo "== checkpointed: requeueing job $SLURM_JOB_ID =="
  scontrol requeue "$SLURM_JOB_ID" && exit 0
  echo "== scontrol requeue failed: run the line again to resume ==" >&2
fi
exit "$rc"
