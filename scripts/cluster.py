#!/usr/bin/env python3
"""Run the job lines of `cargo xtask reproduce --emit-jobs FILE` as Ray tasks.

    python scripts/cluster.py ray jobs.txt --address auto

Each line becomes one Ray task that runs it with bash in the checkout (`--root`, by default
the current directory; every node must see the same checkout and results folder, as on a
cluster's shared file system). A line is one process on one core (a population trains its
seeds in one thread), so a task asks for `--cpus` CPUs, one by default.

Faults (docs/cluster.md):

- a task whose worker process or node dies is retried (`--retries`, Ray's `max_retries`); the
  line's training process gets SIGTERM when its worker dies (the kernel's parent-death
  signal), checkpoints and exits 75, and the retried line resumes from the checkpoint;
- a line that exits 75 (preempted: SIGTERM or SIGUSR1 reached it) is retried the same way;
- a line that fails otherwise (exit 1 or 2: a bad configuration, a corrupted file) is not
  retried: it is reported at the end with its log;
- two tasks on one line never train side by side: the second waits on the run directory's
  lock and then reuses the finished runs.

Progress (done, failed, running, waiting, ETA) goes to stderr every `--every` seconds; the
end lists the failed lines and their logs and writes `LOGS/summary.json` (per line: exit
code, attempts, the line's own wall time and the launcher's overhead). Exit status: 0 when
every line succeeded, 1 otherwise, 2 for bad arguments.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import socket
import statistics
import subprocess
import sys
import time
from pathlib import Path

PREEMPTED_EXIT = 75  # xtask's exit code after a SIGTERM/SIGUSR1 checkpoint
ATTEMPT = "== aris.cluster attempt"


class Preempted(Exception):
    """A line stopped by a signal after checkpointing: retried, it resumes."""


def read_lines(path: Path) -> list[str]:
    """The job lines of `path`, without blank lines and `#` comments."""
    try:
        text = path.read_text()
    except OSError as e:
        raise SystemExit(f"error: the job file {path}: {e}") from None
    lines = [l.strip() for l in text.splitlines()]
    lines = [l for l in lines if l and not l.startswith("#")]
    if not lines:
        raise SystemExit(f"error: the job file {path} holds no job line")
    return lines


def _die_with_parent() -> None:
    """In the child: SIGTERM when the process that started it (the Ray worker) dies."""
    try:
        import ctypes

        PR_SET_PDEATHSIG = 1
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    except OSError:
        pass  # not Linux: a killed worker's line then finishes or is stopped by the node


def run_line(index: int, line: str, root: str, log: str) -> dict:
    """Runs one job line (in a Ray worker); appends its output to `log`."""
    started = time.time()
    with open(log, "a", buffering=1) as out:
        out.write(f"{ATTEMPT} host {socket.gethostname()} pid {os.getpid()} at {time.ctime()} ==\n")
        out.flush()
        child = subprocess.Popen(
            ["bash", "-c", line],
            cwd=root,
            stdout=out,
            stderr=subprocess.STDOUT,
            preexec_fn=_die_with_parent,
        )
        line_start = time.time()
        rc = child.wait()
        ended = time.time()
        out.write(f"== exit {rc} after {ended - line_start:.1f} s ==\n")
    if rc == PREEMPTED_EXIT:
        raise Preempted(f"line {index + 1} was stopped after checkpointing (exit 75)")
    return {"index": index, "rc": rc, "started": started, "ended": ended, "line_wall_s": ended - line_start,
            "task_wall_s": ended - started}


def attempts(log: Path) -> int:
    try:
        return sum(1 for l in log.read_text(errors="replace").splitlines() if l.startswith(ATTEMPT))
    except OSError:
        return 0


def ray_main(a: argparse.Namespace) -> int:
    import ray

    lines = read_lines(a.jobs)
    root = str(Path(a.root).resolve())
    logs = Path(a.logs or Path(a.jobs).resolve().parent / "logs").resolve()
    logs.mkdir(parents=True, exist_ok=True)
    ray.init(address=a.address, log_to_driver=False)
    task = ray.remote(run_line).options(
        num_cpus=a.cpus, max_retries=a.retries, retry_exceptions=[Preempted]
    )
    log_of = [logs / f"line-{i + 1:05}.log" for i in range(len(lines))]
    for p in log_of:
        p.unlink(missing_ok=True)
    t0 = time.time()
    refs = {task.remote(i, l, root, str(log_of[i])): i for i, l in enumerate(lines)}
    submitted = {i: time.time() for i in range(len(lines))}
    results: dict[int, dict] = {}
    pending = list(refs)
    last = 0.0
    while pending:
        ready, pending = ray.wait(pending, num_returns=1, timeout=a.every)
        for r in ready:
            i = refs[r]
            try:
                res = ray.get(r)
                res["returned"] = time.time()
            except Exception as e:  # retries spent (preempted, worker died) or launcher error
                res = {"index": i, "rc": None, "error": str(e).splitlines()[0]}
            results[i] = res
        now = time.time()
        if now - last >= a.every or not pending:
            last = now
            done = sum(1 for r in results.values() if r.get("rc") == 0)
            failed = len(results) - done
            started = sum(1 for i, p in enumerate(log_of) if i not in results and attempts(p) > 0)
            waiting = len(lines) - len(results) - started
            eta = ""
            if results and pending:
                eta = f", ETA {(now - t0) / len(results) * len(pending):.0f} s"
            print(
                f"[ray] {done}/{len(lines)} done, {failed} failed, {started} running, "
                f"{waiting} waiting, {now - t0:.0f} s{eta}",
                file=sys.stderr,
                flush=True,
            )
    rows = []
    for i, line in enumerate(lines):
        r = results[i]
        rows.append({"line": i + 1, "command": line, "log": str(log_of[i]), "attempts": attempts(log_of[i]), **r})
    # The launcher's overhead per line: from the moment a CPU was free for it (its submission,
    # or the end of the last task before it started) to its line's start, plus the time in
    # the task around the line and the time until the driver had the result.
    ends = sorted(r["ended"] for r in rows if "ended" in r)
    for r in rows:
        if "started" in r:
            free = max([submitted[r["index"]]] + [e for e in ends if e <= r["started"]])
            r["overhead_s"] = (r["started"] - free) + (r["task_wall_s"] - r["line_wall_s"]) + (r["returned"] - r["ended"])
    overheads = [r["overhead_s"] for r in rows if "overhead_s" in r]
    summary = {
        "jobs": str(a.jobs),
        "lines": len(lines),
        "wall_s": time.time() - t0,
        "median_overhead_s": statistics.median(overheads) if overheads else None,
        "rows": rows,
    }
    (logs / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    failed = [r for r in rows if r.get("rc") != 0]
    print(
        f"[ray] {len(rows) - len(failed)}/{len(rows)} lines done in {summary['wall_s']:.0f} s; "
        f"launcher overhead per line: median {summary['median_overhead_s'] or 0:.2f} s; {logs / 'summary.json'}",
        file=sys.stderr,
    )
    for r in failed:
        why = f"exit {r['rc']}" if r.get("rc") is not None else r.get("error", "?")
        print(f"[ray] FAILED line {r['line']} ({why}, {r['attempts']} attempt(s)): log {r['log']}\n    {r['command']}", file=sys.stderr)
    return 1 if failed else 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="cluster.py", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="engine", required=True)
    r = sub.add_parser("ray", help="run each job line as a Ray task")
    r.add_argument("jobs", type=Path, help="the job file of --emit-jobs")
    r.add_argument("--address", default="auto", help="the Ray cluster (default auto: the running one)")
    r.add_argument("--root", default=".", help="the checkout the lines run in (default: the current directory)")
    r.add_argument("--logs", default=None, help="per-line logs and summary.json (default: logs/ beside the job file)")
    r.add_argument("--cpus", type=float, default=1.0, help="CPUs per line (default 1: a line trains in one thread)")
    r.add_argument("--retries", type=int, default=3, help="retries of a preempted line or dead worker (default 3)")
    r.add_argument("--every", type=float, default=10.0, help="seconds between progress lines (default 10)")
    a = p.parse_args(argv)
    if a.cpus <= 0:
        p.error(f"--cpus ({a.cpus}) must be positive")
    if a.retries < 0:
        p.error(f"--retries ({a.retries}) must be 0 or more")
    if a.every <= 0:
        p.error(f"--every ({a.every}) must be positive")
    return ray_main(a)


if __name__ == "__main__":
    sys.exit(main())
