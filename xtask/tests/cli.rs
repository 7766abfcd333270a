//! End-to-end tests of `cargo xtask train` and `eval`: the smoke budget in a temporary
//! directory, every file it leaves, resuming, deterministic evaluation, and bad arguments.

use aris_experiment::{
    AnyAgent, RunConfig, SELECTION_SEED_BASE, evaluate_on_seeds, read_csv, read_evals, read_metrics, read_summary,
};
use aris_rl::Population;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn xtask(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .expect("xtask runs")
}

/// Starts xtask with `args` and the given stdout and stderr.
fn spawn_xtask<S: AsRef<std::ffi::OsStr>>(args: &[S], stdout: Stdio, stderr: Stdio) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .stdout(stdout)
        .stderr(stderr)
        .spawn()
        .expect("xtask starts")
}

/// Sends `signal` (`-INT`, `-KILL`, ...) to `child`.
fn signal(child: &std::process::Child, signal: &str) {
    let sent = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success(), "kill {signal}");
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aris-xtask-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn only_run_dir(out: &Path) -> PathBuf {
    let dirs: Vec<PathBuf> = std::fs::read_dir(out).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(dirs.len(), 1, "one run directory in {out:?}: {dirs:?}");
    dirs[0].clone()
}

fn check_png(path: &Path) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{path:?} is a PNG");
    // Width and height from the IHDR chunk.
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert!(w >= 800 && h >= 800, "{path:?} is {w}x{h}");
    assert!(bytes.len() > 20_000, "{path:?} has content ({} bytes)", bytes.len());
}

#[test]
fn smoke_run_leaves_every_file_resumes_and_evaluates_deterministically() {
    let out = temp_dir("smoke");
    let out_s = out.to_str().unwrap();
    // 20 episodes, checkpoints every 5.
    let o = xtask(&[
        "train",
        "--budget",
        "quick",
        "--steps",
        "1200",
        "--seed",
        "4",
        "--out",
        out_s,
        "--set",
        "run.checkpoint_every_episodes=5",
        "--set",
        "run.eval_episodes=2",
        "--set",
        "run.eval_every_steps=600",
        "--set",
        "run.selection_episodes=2",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let run = only_run_dir(&out);
    let name = run.file_name().unwrap().to_str().unwrap();
    assert!(name.starts_with("proposed__sac-per__4__"), "{name}");

    let config = std::fs::read_to_string(run.join("config.toml")).unwrap();
    let config = RunConfig::resolve(&RunConfig::default(), Some(&config), &[]).unwrap();
    assert_eq!(config.run.steps, 1200);
    assert_eq!(config.sac.hidden, vec![64, 64]);

    let metrics = read_metrics(&run.join("metrics.csv")).unwrap();
    assert_eq!(metrics.len(), 20);
    assert_eq!(metrics.last().unwrap().step, 1200);
    assert!(metrics.iter().all(|r| r.sum_rate > 0.0 && r.energy_j > 0.0));
    let (header, rows) = read_csv(&run.join("eval_trajectory.csv")).unwrap();
    assert_eq!(header[0], "slot");
    assert!(header.contains(&"sum_rate_bps_hz".to_string()));
    assert_eq!(rows.len(), 60, "one row per slot (one ARIS)");
    for f in ["learning_curve.png", "trajectory.png"] {
        check_png(&run.join(f));
    }
    for f in ["learning_curve.svg", "trajectory.svg"] {
        let svg = std::fs::read_to_string(run.join(f)).unwrap();
        assert!(
            svg.contains("<svg") && svg.contains("SAC-PER"),
            "{f} is an SVG with its title"
        );
    }
    let summary = read_summary(&run.join("summary.json")).unwrap();
    assert_eq!((summary.steps, summary.episodes, summary.finished), (1200, 20, true));
    assert_eq!(summary.eval_episodes, 2);
    assert!(summary.mean_sum_rate > 0.0 && summary.steps_per_s > 0.0);
    assert!(run.join("checkpoint.ckpt").exists());

    // Periodic evaluations at 600 and 1200 steps; best.ckpt is their maximum and reloads to
    // exactly that evaluation.
    let evals = read_evals(&run.join("evals.csv")).unwrap();
    assert_eq!(evals.iter().map(|e| e.step).collect::<Vec<_>>(), vec![600, 1200]);
    let top = evals
        .iter()
        .max_by(|a, b| a.mean_return.total_cmp(&b.mean_return))
        .unwrap();
    let mut best = AnyAgent::load(config.run.algo, &run.join("best.ckpt"), config.backend().unwrap()).unwrap();
    assert_eq!(best.steps(), top.step);
    let seeds: Vec<u64> = (0..2).map(|i| SELECTION_SEED_BASE + i).collect();
    let again = evaluate_on_seeds(&mut best, &config.env, &seeds).unwrap();
    assert_eq!(again.mean_return.to_bits(), top.mean_return.to_bits());
    let b = summary
        .best
        .as_ref()
        .expect("summary has the best checkpoint's evaluation");
    assert_eq!((b.step, b.selection_return), (top.step, top.mean_return));

    // Resume to 2400 steps: the counters continue where the checkpoint left them.
    let run_s = run.to_str().unwrap();
    let o = xtask(&["train", "--resume", run_s, "--steps", "2400"]);
    assert!(o.status.success(), "{}", text(&o));
    let metrics = read_metrics(&run.join("metrics.csv")).unwrap();
    assert_eq!(metrics.len(), 40);
    assert_eq!((metrics[20].episode, metrics[20].step), (21, 1260));
    assert!(metrics[20].wall_s >= metrics[19].wall_s);
    let summary = read_summary(&run.join("summary.json")).unwrap();
    assert_eq!((summary.steps, summary.episodes), (2400, 40));
    let steps: Vec<u64> = read_evals(&run.join("evals.csv"))
        .unwrap()
        .iter()
        .map(|e| e.step)
        .collect();
    assert_eq!(steps, vec![600, 1200, 1800, 2400]);

    // Evaluation prints the table, and a re-run prints the same numbers.
    let eval = |last: bool| {
        let mut args = vec!["eval", run_s, "--episodes", "2", "--cem-iterations", "1"];
        if last {
            args.push("--last");
        }
        xtask(&args)
    };
    let (a, b) = (eval(true), eval(true));
    assert!(a.status.success(), "{}", text(&a));
    let table = String::from_utf8(a.stdout.clone()).unwrap();
    for row in [
        "SAC-PER (last, 2400 steps)",
        "hover",
        "phase-optimized",
        "go-to-best",
        "planned (CEM",
        "planned with fixed phases (CEM",
    ] {
        assert!(table.contains(row), "row {row} in\n{table}");
    }
    assert_eq!(a.stdout, b.stdout, "evaluation is deterministic");
    let best = String::from_utf8(eval(false).stdout).unwrap();
    let chosen = read_evals(&run.join("evals.csv")).unwrap();
    let top = chosen
        .iter()
        .max_by(|a, b| a.mean_return.total_cmp(&b.mean_return))
        .unwrap();
    assert!(
        best.contains(&format!(
            "SAC-PER (best of the periodic evaluations, at {} steps)",
            top.step
        )),
        "{best}"
    );
    assert!(table.contains("fading seeds 1000000..1000001"), "{table}");
    // Fresh fading seeds: the title names them and the numbers change.
    let fresh = xtask(&[
        "eval",
        run_s,
        "--episodes",
        "2",
        "--cem-iterations",
        "1",
        "--last",
        "--seed-base",
        "3000000",
    ]);
    assert!(fresh.status.success(), "{}", text(&fresh));
    let fresh = String::from_utf8(fresh.stdout).unwrap();
    assert!(fresh.contains("fading seeds 3000000..3000001"), "{fresh}");
    assert_ne!(fresh, table);
    let bad = xtask(&["eval", run_s, "--seed-base", "-1"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(text(&bad).contains("`--seed-base` (-1)"), "{}", text(&bad));
    std::fs::remove_dir_all(&out).unwrap();
}

/// Runs xtask with `args` and `--out out`, expecting a usage error (exit 2) whose message
/// contains `named`; returns the message.
fn usage_error(args: &[&str], out: &str, named: &str) -> String {
    let args = [args, &["--out", out]].concat();
    let o = xtask(&args);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(err.contains(named), "{args:?} names {named}: {err}");
    err
}

#[test]
fn bad_arguments_exit_2_with_the_field_named_and_write_nothing() {
    let out = temp_dir("bad");
    let out_s = out.to_str().unwrap();
    let cfg = out.join("bad.toml");
    std::fs::write(&cfg, "[scenario]\nn_elementz = 40\n").unwrap();
    let cases: [(&[&str], &str); 6] = [
        (&["train", "--algo", "a2c"], "a2c"),
        (
            &["train", "--set", "uav.mass_kg=1000"],
            "`uav.mass_kg` (1000) lies outside the physical range",
        ),
        (&["train", "--steps", "-5"], "--steps"),
        (&["train", "--config", cfg.to_str().unwrap()], "n_elementz"),
        (&["train", "--set", "sac.lr_actor=-1"], "sac.lr_actor"),
        (&["train", "--scheme", "upside-down"], "upside-down"),
    ];
    for (args, named) in cases {
        let err = usage_error(args, out_s, named);
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    }
    let left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        left,
        vec![std::ffi::OsString::from("bad.toml")],
        "no run directory was made"
    );
    std::fs::remove_dir_all(&out).unwrap();
}

/// Configurations too large for the machine are refused before anything is allocated: exit 2
/// at once, naming the field, its value and the estimate. They run under a 4 GB address-space
/// limit, so a command that began allocating them would die of it instead (as the first of
/// them once grew to 17 GB, and the second aborted asking for 640 GB).
#[test]
#[cfg(unix)]
fn oversized_configurations_exit_2_at_once_without_allocating() {
    let out = temp_dir("oversized");
    let cases: [(&[&str], &str); 2] = [
        (
            &["--set", "scenario.n_elements=1000000000"],
            "`scenario.n_elements` (1000000000)",
        ),
        (
            &[
                "--set",
                "scenario.k_users=100000",
                "--set",
                "scenario.m_antennas=100000",
            ],
            "(100000): the configuration needs about",
        ),
    ];
    for (sets, named) in cases {
        let started = std::time::Instant::now();
        let o = Command::new("sh")
            .arg("-c")
            .arg("ulimit -v 4000000 && exec \"$0\" \"$@\"")
            .arg(env!("CARGO_BIN_EXE_xtask"))
            .args(["train", "--budget", "smoke", "--out"])
            .arg(&out)
            .args(sets)
            .env_remove("ARIS_MEMORY_LIMIT")
            .output()
            .unwrap();
        let took = started.elapsed();
        assert_eq!(o.status.code(), Some(2), "{sets:?}: {}", text(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains(named) && err.contains("of memory, over the limit"),
            "{sets:?}: {err}"
        );
        assert!(took < std::time::Duration::from_secs(1), "{sets:?} took {took:?}");
    }
    // A configured cap refuses what the machine would allow, and a cap that is no size is a
    // usage error naming the variable.
    for (cap, named) in [
        ("1MB", "over the limit of 1.0 MB (ARIS_MEMORY_LIMIT"),
        ("lots", "`ARIS_MEMORY_LIMIT` (lots)"),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_xtask"))
            .args([
                "train",
                "--budget",
                "smoke",
                "--set",
                "scenario.n_elements=4000000",
                "--out",
            ])
            .arg(&out)
            .env("ARIS_MEMORY_LIMIT", cap)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{cap}: {}", text(&o));
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(named),
            "{cap}: {}",
            text(&o)
        );
    }
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0, "no run directory was made");
    std::fs::remove_dir_all(&out).unwrap();
}

/// SIGTERM (a scheduler's stop) during a long set-up, here the shaping potential's hover-rate
/// map on a 40 000-element RIS, which takes minutes, exits at once with the preemption code:
/// there is nothing to checkpoint yet.
#[test]
#[cfg(unix)]
fn sigterm_during_a_long_set_up_exits_promptly() {
    let out = temp_dir("setup-term");
    let child = spawn_xtask(
        &[
            "train",
            "--budget",
            "smoke",
            "--set",
            "mdp.shaping_slots=5",
            "--set",
            "scenario.n_elements=40000",
            "--out",
            out.to_str().unwrap(),
        ],
        Stdio::null(),
        Stdio::piped(),
    );
    // The run directory is made before the environments are built.
    wait_until("the run directory", || {
        std::fs::read_dir(&out)
            .is_ok_and(|mut d| d.next().is_some_and(|e| e.unwrap().path().join("metrics.csv").exists()))
    });
    std::thread::sleep(std::time::Duration::from_millis(300));
    let sent = std::time::Instant::now();
    signal(&child, "-TERM");
    let o = child.wait_with_output().unwrap();
    let took = sent.elapsed();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(75), "{stderr}");
    assert!(stderr.contains("SIGTERM during set-up"), "{stderr}");
    assert!(
        took < std::time::Duration::from_secs(5),
        "exited {took:?} after SIGTERM"
    );
    let run = only_run_dir(&out);
    assert_eq!(metrics_lines(&run), 1, "no episode was trained (only the header)");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
#[cfg(unix)]
fn ctrl_c_checkpoints_and_exits_130_and_usage_and_runtime_errors_have_their_codes() {
    let out = temp_dir("ctrl-c");
    let child = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["train", "--budget", "quick", "--steps", "100000", "--out"])
        .arg(&out)
        .args([
            "--set",
            "run.checkpoint_every_episodes=1",
            "--set",
            "run.eval_episodes=1",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("xtask starts");
    // Wait until two episodes are in metrics.csv (the handler is installed before training).
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(300);
    let run = loop {
        let dirs: Vec<PathBuf> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().path()).collect();
        let rows = dirs.first().map_or(0, |d| {
            std::fs::read_to_string(d.join("metrics.csv")).map_or(0, |t| t.lines().count())
        });
        if rows >= 3 {
            break dirs[0].clone();
        }
        assert!(std::time::Instant::now() < deadline, "no episode finished in time");
        std::thread::sleep(std::time::Duration::from_millis(100));
    };
    signal(&child, "-INT");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("interrupted at step"),
        "{}",
        text(&o)
    );
    assert!(run.join("checkpoint.ckpt").exists());
    let summary = read_summary(&run.join("summary.json")).unwrap();
    assert!(!summary.finished && summary.steps < 100_000);
    // A usage error is 2, a failure while running 1 (here: resuming a run whose checkpoint
    // file is damaged).
    assert_eq!(xtask(&["train", "--budget", "huge"]).status.code(), Some(2));
    // A checkpoint changed after it was written (one flipped bit) is refused: exit 1, naming
    // the file, and nothing is trained from it.
    let ckpt = run.join("checkpoint.ckpt");
    let mut bytes = std::fs::read(&ckpt).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x04;
    std::fs::write(&ckpt, &bytes).unwrap();
    let o = xtask(&["train", "--resume", run.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("checkpoint.ckpt") && err.contains("corrupted"), "{err}");
    std::fs::write(&ckpt, b"not a checkpoint").unwrap();
    let o = xtask(&["train", "--resume", run.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_configuration_that_validates_but_fails_in_a_slot_exits_1() {
    // An unphysical noise power (accepted with --allow-unphysical) becomes infinite watts in
    // the channel: a runtime failure of the physics, not a usage error.
    let out = temp_dir("runtime-failure");
    let noisy = |extra: &[&str]| {
        let mut args = vec!["train", "--budget", "smoke", "--set", "channel.noise_dbm=1e6"];
        args.extend_from_slice(extra);
        args.extend(["--out", out.to_str().unwrap()]);
        xtask(&args)
    };
    let o = noisy(&["--steps", "60", "--allow-unphysical"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("physics"), "{}", text(&o));
    // Without --allow-unphysical the same value is the user's input: exit 2.
    let o = noisy(&[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn bare_xtask_lists_the_tasks() {
    let o = xtask(&[]);
    assert!(o.status.success());
    let s = String::from_utf8(o.stdout).unwrap();
    for task in ["train", "eval", "bench", "figure", "reproduce", "references", "ci"] {
        assert!(s.contains(&format!("  {task} ")), "{task} listed:\n{s}");
    }
}

fn csv_rows(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    read_csv(path).unwrap()
}

#[test]
fn figures_at_the_smoke_budget_write_csv_and_png_and_reuse_their_runs() {
    let results = temp_dir("figures");
    let r = results.to_str().unwrap();
    // fig10b: three points of the smoke budget's two compared seeds each (its "grows with the
    // energy budget" compares them); fig4c: one point per compared seed.
    for (id, rows, runs) in [("fig10b", 3, 6), ("fig4c", 2, 2)] {
        let o = xtask(&["figure", id, "--budget", "smoke", "--jobs", "2", "--results", r]);
        assert!(o.status.success(), "{}", text(&o));
        let (header, body) = csv_rows(&results.join(id).join(format!("{id}.csv")));
        assert_eq!(
            header.join(","),
            "figure,series,x,mean_sum_rate,ci_low,ci_high,seeds,feasible,feasible_seeds,episodes,mean_return,\
             mean_energy_j,mean_violations,steps,source"
        );
        assert_eq!(body.len(), rows, "{id}: one row per point");
        let (_, seeds) = csv_rows(&results.join(id).join(format!("{id}_seeds.csv")));
        assert_eq!(seeds.len(), runs, "{id}: one row per seed of every point");
        assert!(
            body.iter()
                .all(|row| row[0] == id && row[3].parse::<f64>().unwrap() > 0.0)
        );
        let png = std::fs::read(results.join(id).join(format!("{id}.png"))).unwrap();
        assert_eq!(&png[..4], b"\x89PNG");
        // A second call trains nothing.
        let o = xtask(&["figure", id, "--budget", "smoke", "--results", r]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            out.contains(&format!("(0 run(s) trained, {runs} reused)")),
            "{}",
            text(&o)
        );
    }

    // The job-file path gives the same CSV as the in-process one.
    let jobs_results = temp_dir("figures-jobs");
    let jr = jobs_results.to_str().unwrap();
    let jobs = jobs_results.join("jobs.txt");
    let o = xtask(&[
        "figure",
        "fig10b",
        "--budget",
        "smoke",
        "--results",
        jr,
        "--emit-jobs",
        jobs.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let lines = std::fs::read_to_string(&jobs).unwrap();
    assert_eq!(lines.lines().count(), 3);
    let o = xtask(&["figure", "fig10b", "--budget", "smoke", "--results", jr, "--collect"]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "collect before the jobs ran fails: {}",
        text(&o)
    );
    // Each line runs the built binary that wrote it (no cargo), as a shell command.
    let bin = std::path::Path::new(env!("CARGO_BIN_EXE_xtask"));
    let here = std::env::current_dir().unwrap();
    let named = bin.strip_prefix(&here).unwrap_or(bin).display().to_string();
    for line in lines.lines() {
        assert!(line.starts_with(&format!("{named} train --config ")), "{line}");
        let o = Command::new("sh").args(["-c", line]).output().expect("sh runs");
        assert!(o.status.success(), "{line}: {}", text(&o));
    }
    let o = xtask(&["figure", "fig10b", "--budget", "smoke", "--results", jr, "--collect"]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        std::fs::read_to_string(jobs_results.join("fig10b/fig10b.csv")).unwrap(),
        std::fs::read_to_string(results.join("fig10b/fig10b.csv")).unwrap(),
        "the emitted jobs and the in-process path agree"
    );
    std::fs::remove_dir_all(&results).unwrap();
    std::fs::remove_dir_all(&jobs_results).unwrap();
}

#[test]
fn bad_seed_lists_exit_2_naming_the_option_and_write_nothing() {
    let out = temp_dir("bad-seeds");
    let out_s = out.to_str().unwrap();
    let d = out.join("d");
    let d_s = d.to_str().unwrap();
    let cases: [(&[&str], &str); 8] = [
        (&["--seeds", ""], "at least one seed"),
        (&["--seeds", "1,,2"], "at least one seed"),
        (&["--seeds", "3,1-4"], "seed 3 is listed twice"),
        (&["--seeds", "5-1"], "the range 5-1 is reversed"),
        (&["--seeds", "0-100"], "at most 64 seeds"),
        (&["--seeds", "one"], "`one` is not a non-negative integer"),
        (&["--seeds", "1,2", "--run-dir", d_s], "one directory per seed"),
        (&["--seeds", "1,2", "--seed", "3"], "--seed"),
    ];
    for (args, named) in cases {
        let err = usage_error(&[&["train", "--budget", "smoke"], args].concat(), out_s, named);
        assert!(err.contains("--seeds") || err.contains("--run-dir"), "{args:?}: {err}");
    }
    let left: Vec<_> = std::fs::read_dir(&out).unwrap().collect();
    assert!(left.is_empty(), "nothing was written: {left:?}");
    std::fs::remove_dir_all(&out).unwrap();
}

/// The files of a run that training determines (no wall times): the checkpoint, and the
/// metrics without their speed and wall-time columns.
/// Polls `done` every 20 ms for up to 300 s, failing with `what` when it never holds.
fn wait_until(what: &str, mut done: impl FnMut() -> bool) {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(300);
    while !done() {
        assert!(std::time::Instant::now() < deadline, "{what}: not in time");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// The lines of a run's metrics.csv so far (the header included; 0 before it exists).
fn metrics_lines(run: &Path) -> usize {
    std::fs::read_to_string(run.join("metrics.csv")).map_or(0, |t| t.lines().count())
}

/// `cargo xtask train` at the smoke budget for 900 steps of `seeds`, one run directory each,
/// checkpointing every episode.
fn population_line(seeds: &str, dirs: &[PathBuf]) -> Vec<String> {
    let mut a: Vec<String> = [
        "train",
        "--budget",
        "smoke",
        "--steps",
        "900",
        "--seeds",
        seeds,
        "--set",
        "run.checkpoint_every_episodes=1",
        "--set",
        "run.eval_episodes=1",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for d in dirs {
        a.extend(["--run-dir".to_string(), d.display().to_string()]);
    }
    a
}

fn trained_state(run: &Path) -> (Vec<u8>, Vec<Vec<String>>) {
    let (header, rows) = csv_rows(&run.join("metrics.csv"));
    let keep: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| !matches!(h.as_str(), "fps" | "wall_s"))
        .map(|(i, _)| i)
        .collect();
    let rows = rows
        .into_iter()
        .map(|r| keep.iter().map(|&i| r[i].clone()).collect())
        .collect();
    (std::fs::read(run.join("checkpoint.ckpt")).unwrap(), rows)
}

#[test]
#[cfg(unix)]
fn seeds_train_ordinary_runs_as_one_population_and_resume_exactly_after_ctrl_c_and_sigkill() {
    let out = temp_dir("seeds");
    let dirs = |tag: &str| -> Vec<PathBuf> { (1..=2).map(|i| out.join(format!("{tag}{i}"))).collect() };
    let args = |dirs: &[PathBuf]| population_line("4,7", dirs);
    // Uninterrupted.
    let straight = dirs("a");
    let a = args(&straight);
    let o = xtask(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", text(&o));
    for (d, seed) in straight.iter().zip([4, 7]) {
        let s = read_summary(&d.join("summary.json")).unwrap();
        assert!(s.finished && s.seed == seed && s.population == 2, "{s:?}");
        let text = std::fs::read_to_string(d.join("config.toml")).unwrap();
        let config = RunConfig::resolve(&RunConfig::default(), Some(&text), &[]).unwrap();
        assert_eq!(config.run.seed, seed, "each directory holds its seed's configuration");
    }
    // Killed after a checkpoint, then resumed.
    let killed = dirs("b");
    let b = args(&killed);
    let child = spawn_xtask(&b, Stdio::null(), Stdio::null());
    wait_until("three episodes and a checkpoint", || {
        metrics_lines(&killed[1]) >= 4 && killed[1].join("checkpoint.ckpt").exists()
    });
    signal(&child, "-KILL");
    let mut child = child;
    child.wait().unwrap();
    let summary = read_summary(&killed[0].join("summary.json"));
    assert!(summary.is_err() || !summary.unwrap().finished, "killed before the end");
    let resume: Vec<String> = killed
        .iter()
        .flat_map(|d| ["--resume".to_string(), d.display().to_string()])
        .collect();
    let mut r = vec!["train".to_string()];
    r.extend(resume);
    let o = xtask(&r.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", text(&o));
    // Ctrl-C: every member checkpoints at the same episode end, exit 130, and the printed
    // command resumes them all.
    let stopped = dirs("c");
    let c = args(&stopped);
    let child = spawn_xtask(&c, Stdio::piped(), Stdio::null());
    wait_until("two episodes", || metrics_lines(&stopped[1]) >= 3);
    signal(&child, "-INT");
    let o = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    let finished = o.status.code() == Some(0);
    if !finished {
        assert_eq!(o.status.code(), Some(130), "{stdout}");
        let line = stdout
            .lines()
            .find(|l| l.contains("continue with"))
            .expect("a resume line");
        let resume: Vec<&str> = line.split("cargo xtask ").nth(1).unwrap().split_whitespace().collect();
        assert_eq!(resume.iter().filter(|a| **a == "--resume").count(), 2, "{line}");
        let o = xtask(&resume);
        assert!(o.status.success(), "{}", text(&o));
    }
    for (s, k) in straight.iter().zip(&stopped) {
        assert_eq!(
            trained_state(s),
            trained_state(k),
            "{k:?}: Ctrl-C and resume differ from the uninterrupted run"
        );
    }
    for (s, k) in straight.iter().zip(&killed) {
        let (ckpt_s, rows_s) = trained_state(s);
        let (ckpt_k, rows_k) = trained_state(k);
        assert_eq!(rows_s, rows_k, "{k:?}: metrics differ from the uninterrupted run");
        assert!(ckpt_s == ckpt_k, "{k:?}: checkpoint differs from the uninterrupted run");
        let agent = AnyAgent::load(
            aris_rl::Algo::SacPer,
            &k.join("checkpoint.ckpt"),
            aris_rl::Backend::default_cpu(),
        );
        let steps = read_summary(&s.join("summary.json")).unwrap().steps;
        assert_eq!(
            agent.unwrap().steps(),
            steps,
            "a member's checkpoint is an ordinary run's"
        );
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// What Slurm sends before preemption and at the time limit: SIGUSR1 (and SIGTERM) make a
/// population checkpoint at the next episode end and exit 75; the same command line run again
/// (a requeued job) resumes every member to the uninterrupted result, bit for bit.
#[test]
fn sigusr1_and_sigterm_checkpoint_exit_75_and_the_requeued_line_resumes_exactly() {
    let out = temp_dir("preempt");
    let args = |tag: &str| {
        let dirs: Vec<PathBuf> = (1..=2).map(|i| out.join(format!("{tag}{i}"))).collect();
        population_line("3,5", &dirs)
    };
    let o = xtask(&args("a").iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", text(&o));
    for (tag, sig) in [("u", "-USR1"), ("t", "-TERM")] {
        let line = args(tag);
        let child = spawn_xtask(&line, Stdio::null(), Stdio::piped());
        let watched = out.join(format!("{tag}2"));
        wait_until("two episodes", || metrics_lines(&watched) >= 3);
        signal(&child, sig);
        let o = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        if o.status.code() != Some(0) {
            assert_eq!(o.status.code(), Some(75), "{sig}: {stderr}");
            assert!(stderr.contains("exit code 75"), "{stderr}");
            let summary = read_summary(&out.join(format!("{tag}1")).join("summary.json")).unwrap();
            assert!(!summary.finished, "stopped before the end");
            // The requeued job: the same line again.
            let o = xtask(&line.iter().map(String::as_str).collect::<Vec<_>>());
            assert!(o.status.success(), "{}", text(&o));
        }
        for i in 1..=2 {
            assert_eq!(
                trained_state(&out.join(format!("a{i}"))),
                trained_state(&out.join(format!("{tag}{i}"))),
                "{sig}, member {i}: the resumed run differs from the uninterrupted one"
            );
        }
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// A run directory has one owner: two processes started on the same job line never train it
/// side by side. The second waits (saying so) and then finds the run finished; the directory
/// ends as one uninterrupted run leaves it.
#[test]
fn two_processes_on_one_line_train_it_once() {
    let out = temp_dir("race");
    let line = |dir: &Path| -> Vec<String> {
        [
            "train",
            "--budget",
            "smoke",
            "--steps",
            "900",
            "--seed",
            "6",
            "--run-dir",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([dir.display().to_string()])
        .collect()
    };
    let single = out.join("single");
    let o = xtask(&line(&single).iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", text(&o));
    let raced = out.join("raced");
    let spawn = || spawn_xtask(&line(&raced), Stdio::piped(), Stdio::piped());
    let first = spawn();
    // The second starts once the first holds the directory.
    wait_until("the first process starting", || raced.join("metrics.csv").exists());
    let second = spawn();
    let (a, b) = (first.wait_with_output().unwrap(), second.wait_with_output().unwrap());
    assert!(a.status.success() && b.status.success(), "{}\n{}", text(&a), text(&b));
    let waited = String::from_utf8_lossy(&b.stderr);
    assert!(
        waited.contains("another process is training this run; waiting"),
        "the second process says it waits: {waited}"
    );
    assert_eq!(
        trained_state(&single),
        trained_state(&raced),
        "the raced directory is one uninterrupted run"
    );
    std::fs::remove_dir_all(&out).unwrap();
}
