//! Project automation for aris, in the style of matklad's cargo-xtask: `cargo xtask <task>`.
//!
//! xtask only parses arguments and orchestrates; the work lives in the library crates and
//! `cargo test` stays the single source of truth for correctness. Bare `cargo xtask` lists
//! the tasks.

mod bench;
mod figure;
mod train;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// (name, one-line description) of every task.
const TASKS: &[(&str, &str)] = &[
    (
        "train",
        "train SAC-PER (or --algo) on the paper defaults into runs/...; --budget smoke: about a minute; --help",
    ),
    (
        "eval",
        "evaluate a run's policy beside the hover, phase-optimized, go-to-best (two kinds) and planned references",
    ),
    (
        "bench",
        "env-step, beamforming, sum-tree and SAC-update medians in one process; --json F, --quick, --criterion",
    ),
    (
        "figure",
        "train, evaluate and plot one paper figure into results/ID/ (--budget, --jobs, --emit-jobs, --collect)",
    ),
    (
        "reproduce",
        "every figure of the paper at a budget, and docs/reproduction.md (see figure --help)",
    ),
    (
        "references",
        "evaluate hover, phase-optimized, go-to-best (two kinds), CEM planner [--config F] [--scheme S] [--episodes N]",
    ),
    (
        "ci",
        "what CI checks: cargo fmt --check, cargo clippy -D warnings, cargo test --workspace",
    ),
];

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        None | Some("help" | "-h" | "--help") => {
            print_tasks();
            ExitCode::SUCCESS
        }
        Some("train") => train::train_task(&args[1..]),
        Some("eval") => train::eval_task(&args[1..]),
        Some("bench") => bench::bench_task(&args[1..]),
        Some("figure") => figure::figure_task(&args[1..], false),
        Some("reproduce") => figure::figure_task(&args[1..], true),
        Some("ci") => ci(),
        Some("references") => references(&args[1..]),
        Some(other) => {
            eprintln!("error: unknown task `{other}`\n");
            print_tasks();
            ExitCode::from(2)
        }
    }
}

fn print_tasks() {
    println!("Usage: cargo xtask <task> [options]\n\nTasks:");
    for (name, what) in TASKS {
        println!("  {name:<11} {what}");
    }
}

pub(crate) fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf()
}

fn cargo(args: &[&str]) -> bool {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    eprintln!("$ cargo {}", args.join(" "));
    Command::new(cargo)
        .args(args)
        .current_dir(root())
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

/// The non-learning references on a scenario, as a table.
fn references(args: &[String]) -> ExitCode {
    use aris_env::references::{CemOptions, reference_table};
    use aris_env::{ArisEnv, EnvConfig, EnvPhase, Scheme};
    let mut config = EnvConfig::default();
    let mut scheme: Option<Scheme> = None;
    let mut episodes = 10usize;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |name: &str| match it.next() {
            Some(v) => Ok(v.clone()),
            None => Err(format!("`{name}` needs a value")),
        };
        let r = match a.as_str() {
            "--config" => value("--config")
                .and_then(|p| EnvConfig::from_toml_file(&p).map_err(|e| e.to_string()))
                .map(|c| config = c),
            "--scheme" => value("--scheme")
                .and_then(|s| s.parse::<Scheme>())
                .map(|s| scheme = Some(s)),
            "--episodes" => value("--episodes").and_then(|n| match n.parse::<usize>() {
                Ok(n) if n > 0 => {
                    episodes = n;
                    Ok(())
                }
                _ => Err(format!("`--episodes` ({n}) must be a positive integer")),
            }),
            other => Err(format!("unknown option `{other}` for `references`")),
        };
        if let Err(e) = r {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    }
    if let Some(s) = scheme {
        config.scheme.name = s;
    }
    let scheme_name = config.scheme.name;
    let mut env = match ArisEnv::with_phase(config, EnvPhase::Evaluate) {
        Ok(env) => env,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let seeds: Vec<u64> = (1..=episodes as u64).collect();
    eprintln!("evaluating references on scheme {scheme_name}, {episodes} fading seeds ...");
    match reference_table(&mut env, &seeds, &CemOptions::default()) {
        Ok(rows) => {
            println!("| reference | sum-rate (bit/s/Hz, L slots) | std | energy (J) | violations | time (s) |");
            println!("|---|---|---|---|---|---|");
            for r in rows {
                let e = r.evaluation;
                println!(
                    "| {} | {:.1} | {:.1} | {:.0} | {:.1} | {:.2} |",
                    r.name, e.mean_sum_rate, e.std_sum_rate, e.mean_energy_j, e.mean_violations, r.seconds
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn ci() -> ExitCode {
    let ok = cargo(&["fmt", "--all", "--", "--check"])
        && cargo(&["clippy", "--workspace", "--all-targets", "--", "-D", "warnings"])
        && cargo(&["test", "--workspace"]);
    if ok { ExitCode::SUCCESS } else { ExitCode::FAILURE }
}

/// The criterion suites of every crate, then a table of their medians read back from
/// criterion's `estimates.json` files.
pub(crate) fn criterion_bench(args: &[String]) -> ExitCode {
    let mut timing: Vec<&str> = Vec::new();
    for a in args {
        match a.as_str() {
            "--quick" => timing.extend(["--warm-up-time", "1", "--measurement-time", "2"]),
            "--criterion" => {}
            other => {
                eprintln!("error: unknown option `{other}` for `bench --criterion` (known: --quick)");
                return ExitCode::from(2);
            }
        }
    }
    let mut cmd = vec![
        "bench",
        "-p",
        "aris-channel",
        "-p",
        "aris-beamforming",
        "-p",
        "aris-env",
        "-p",
        "aris-rl",
        // Only the criterion targets (`--benches` would include the libs, whose libtest harness
        // rejects criterion's options).
        "--bench",
        "*",
        "--",
    ];
    cmd.extend(timing);
    let started = std::time::SystemTime::now();
    if !cargo(&cmd) {
        return ExitCode::FAILURE;
    }
    let dir = root().join("target").join("criterion");
    let mut rows = Vec::new();
    collect_medians(&dir, started, &mut rows);
    rows.sort_by(|a, b| a.0.cmp(&b.0));
    println!("\n{:<45} {:>12}", "benchmark", "median");
    for (name, ns) in rows {
        println!("{name:<45} {:>12}", human(ns));
    }
    ExitCode::SUCCESS
}

/// Medians of the benchmarks that ran since `since` (criterion keeps results of older runs).
fn collect_medians(dir: &Path, since: std::time::SystemTime, rows: &mut Vec<(String, f64)>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            let est = p.join("new").join("estimates.json");
            let fresh = std::fs::metadata(&est)
                .and_then(|m| m.modified())
                .is_ok_and(|t| t >= since);
            if !fresh && est.exists() {
                continue;
            }
            if let (Ok(text), Ok(bench_json)) = (
                std::fs::read_to_string(&est),
                std::fs::read_to_string(p.join("new").join("benchmark.json")),
            ) {
                if let (Some(ns), Some(id)) = (
                    json_number_after(&text, "\"median\"", "\"point_estimate\":"),
                    json_string(&bench_json, "\"full_id\":"),
                ) {
                    rows.push((id, ns));
                }
            } else if p.file_name().is_some_and(|n| n != "report") {
                collect_medians(&p, since, rows);
            }
        }
    }
}

/// The first number after `key` that follows `section` in a JSON text (criterion's files are
/// small and regular; a full JSON parser is not worth a dependency here).
fn json_number_after(text: &str, section: &str, key: &str) -> Option<f64> {
    let rest = &text[text.find(section)?..];
    let rest = &rest[rest.find(key)? + key.len()..];
    let end = rest.find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))?;
    rest[..end].trim().parse().ok()
}

fn json_string(text: &str, key: &str) -> Option<String> {
    let rest = &text[text.find(key)? + key.len()..];
    let start = rest.find('"')? + 1;
    let end = start + rest[start..].find('"')?;
    Some(rest[start..end].to_string())
}

pub(crate) fn human(ns: f64) -> String {
    if ns < 1e3 {
        format!("{ns:.1} ns")
    } else if ns < 1e6 {
        format!("{:.2} µs", ns / 1e3)
    } else {
        format!("{:.2} ms", ns / 1e6)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_criterion_estimates() {
        let est = r#"{"mean":{"point_estimate":10.0},"median":{"confidence_interval":{"lower_bound":1.0},"point_estimate":12345.5,"standard_error":3.0}}"#;
        assert_eq!(
            json_number_after(est, "\"median\"", "\"point_estimate\":"),
            Some(12345.5)
        );
        assert_eq!(
            json_string(r#"{"group_id":"g","full_id":"slot/x/N40"}"#, "\"full_id\":").as_deref(),
            Some("slot/x/N40")
        );
        assert_eq!(human(12345.5), "12.35 µs");
    }

    #[test]
    fn every_task_is_dispatched() {
        for (name, _) in TASKS {
            assert!(
                ["train", "eval", "bench", "figure", "reproduce", "ci", "references"].contains(name),
                "task {name} listed but not dispatched"
            );
        }
    }
}
