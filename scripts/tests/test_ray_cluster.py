"""scripts/cluster.py on a real local Ray cluster: a head and two worker nodes (raylets) on
this machine, started with `ray start` as on a cluster.

A smoke-budget figure (fig4c) goes through the launcher with one line given twice; while the
line trains, the Ray worker process running it is killed (SIGKILL). The task is retried and
the run resumes from its checkpoint; `--collect` then gives the figure CSV of the in-process
run byte for byte, and nothing trained beside another process on the same run.

Needs the built xtask binary (XTASK_BIN, default target/debug/xtask, which `cargo test
--workspace` builds) and `ray` in this Python (`.ci/run` installs the pinned version).
"""

from __future__ import annotations

import os
import secrets
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
XTASK = os.environ.get("XTASK_BIN", "target/debug/xtask")
if os.environ.get("CI") == "true":
    import ray  # noqa: F401  (CI installs it: a missing ray fails there)
else:
    ray = pytest.importorskip("ray")


def xtask(*args: str) -> subprocess.CompletedProcess:
    p = subprocess.run([XTASK, *args], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, f"xtask {' '.join(args)}: {p.stdout}\n{p.stderr}"
    return p


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def cluster(tmp_path):
    """A Ray head (no CPUs: it schedules only) and two worker nodes of one CPU each."""
    token = tmp_path / "ray-token"
    token.write_text(secrets.token_hex(32) + "\n")
    env = dict(os.environ, RAY_AUTH_TOKEN_PATH=str(token), RAY_USAGE_STATS_ENABLED="0")
    port = free_port()
    address = f"127.0.0.1:{port}"
    ray_cli = str(Path(sys.executable).with_name("ray"))

    def start(*args: str) -> None:
        p = subprocess.run([ray_cli, "start", *args, "--disable-usage-stats"], env=env, capture_output=True, text=True)
        assert p.returncode == 0, f"ray start {' '.join(args)}: {p.stdout}\n{p.stderr}"

    try:
        start("--head", f"--port={port}", "--num-cpus=0", "--include-dashboard=false")
        for _ in range(2):
            start(f"--address={address}", "--num-cpus=1")
        yield address, env
    finally:
        subprocess.run([ray_cli, "stop", "--force"], env=env, capture_output=True)


def lock_holder(run_dir: Path) -> int | None:
    """The pid holding the flock of `run_dir/.lock` (/proc/locks), if any."""
    try:
        ino = (run_dir / ".lock").stat().st_ino
    except OSError:
        return None
    for line in Path("/proc/locks").read_text().splitlines():
        f = line.split()
        if len(f) > 5 and f[1] == "FLOCK" and f[5].endswith(f":{ino}"):
            return int(f[4])
    return None


def parent(pid: int) -> int:
    stat = Path(f"/proc/{pid}/stat").read_text()
    return int(stat.rsplit(")", 1)[1].split()[1])


def test_a_killed_worker_and_a_duplicate_line_end_with_the_in_process_figure(tmp_path, cluster):
    address, env = cluster
    reference, results = tmp_path / "in-process", tmp_path / "ray-results"
    xtask("figure", "fig4c", "--budget", "smoke", "--results", str(reference))
    jobs = tmp_path / "jobs.txt"
    xtask("figure", "fig4c", "--budget", "smoke", "--results", str(results), "--emit-jobs", str(jobs))
    lines = jobs.read_text().splitlines()
    # Each line runs the binary that wrote it (no cargo).
    bin_ = (ROOT / XTASK).resolve()
    assert lines and all(
        (ROOT / l.split()[0]).resolve() == bin_ and l.split()[1:3] == ["train", "--config"] for l in lines
    ), lines
    jobs.write_text("\n".join(lines + lines[:1]) + "\n")  # the first line twice
    run_dirs = [Path(w) for w in lines[0].split() if w.startswith(str(results / "runs"))]

    launcher = subprocess.Popen(
        [sys.executable, str(ROOT / "scripts" / "cluster.py"), "ray", str(jobs), "--address", address, "--every", "1"],
        cwd=ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    # Catch the training mid-run: once the first episode is logged, stop the process holding
    # the run's lock, kill its Ray worker, and let it go on (it then has its parent-death
    # SIGTERM: it finishes the episode, checkpoints and exits 75).
    killed = None
    deadline = time.time() + 300
    while killed is None and time.time() < deadline and launcher.poll() is None:
        metrics = run_dirs[0] / "metrics.csv"
        holder = lock_holder(run_dirs[0])
        if holder and metrics.exists() and len(metrics.read_text().splitlines()) >= 2:
            os.kill(holder, signal.SIGSTOP)
            worker = parent(holder)
            assert "xtask" not in Path(f"/proc/{worker}/cmdline").read_text(), "the parent is the Ray worker"
            os.kill(worker, signal.SIGKILL)
            os.kill(holder, signal.SIGCONT)
            killed = worker
        time.sleep(0.002)
    out, _ = launcher.communicate(timeout=600)
    assert killed is not None, f"no training process was caught mid-run:\n{out}"
    assert launcher.returncode == 0, out

    logs = sorted((jobs.parent / "logs").glob("line-*.log"))
    text = {p.name: p.read_text() for p in logs}
    assert sum(t.count("== aris.cluster attempt") for t in text.values()) >= len(lines) + 2, text
    assert any("resuming from its checkpoint" in t for t in text.values()), text
    summary = (jobs.parent / "logs" / "summary.json").read_text()
    assert '"median_overhead_s"' in summary

    xtask("figure", "fig4c", "--budget", "smoke", "--results", str(results), "--collect")
    assert (results / "fig4c" / "fig4c.csv").read_bytes() == (reference / "fig4c" / "fig4c.csv").read_bytes()
    # The interrupted runs resumed bit for bit: their final checkpoints are the uninterrupted ones'.
    for d in (reference / "runs").iterdir():
        assert (results / "runs" / d.name / "checkpoint.ckpt").read_bytes() == (d / "checkpoint.ckpt").read_bytes(), d.name
