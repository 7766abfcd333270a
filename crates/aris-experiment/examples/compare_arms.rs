//! The arms of an ablation side by side: each ARM a folder of finished run directories (one
//! `cargo xtask train --seeds … --out ARM` population, say), each run scored by its
//! `summary.json` (best.ckpt's evaluation on the standard evaluation fading seeds, or the last
//! policy's where a run kept no best.ckpt). Prints, per arm, the seeds, the mean sum-rate with its
//! 95% interval (`aris_experiment::stats`, as the figures' tables), the worst seed,
//! the seeds that break a limit (infeasible by the figures' rule, `aris_experiment::feasible`:
//! more than 0.1 violations per evaluated episode or more energy than the budget; judged on
//! nothing), the training wall time, the mean's ratio to `--ref` (a yardstick such as
//! go-to-best with fixed phases), and the difference to the first arm with its interval. The
//! same as CSV with `--csv FILE`, and every run's score with `--seeds-csv FILE`.
//!
//! ```text
//! cargo run --release -p aris-experiment --example compare_arms -- [--ref X] [--csv FILE] [--seeds-csv FILE] ARM...
//! ```

use aris_experiment::stats::{difference_interval, mean_interval};
use aris_experiment::{ExpError, feasible, read_run_config, read_summary};
use std::path::{Path, PathBuf};

/// One run's score: its sum-rate, its violations per episode, whether it kept the limits, and
/// its population's wall time.
struct Score {
    seed: u64,
    sum_rate: f64,
    violations: f64,
    feasible: bool,
    wall_s: f64,
}

/// Every finished run under `arm`, in its directories' order.
fn scores(arm: &Path) -> Result<Vec<Score>, ExpError> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(arm)
        .map_err(|e| ExpError::io(arm, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("summary.json").is_file())
        .collect();
    dirs.sort();
    let mut out = Vec::new();
    for dir in dirs {
        let s = read_summary(&dir.join("summary.json"))?;
        if !s.finished {
            continue;
        }
        let (sum_rate, violations, energy) = match &s.best {
            Some(b) => (b.mean_sum_rate, b.mean_violations, b.mean_energy_j),
            None => (s.mean_sum_rate, s.mean_violations, s.mean_energy_j),
        };
        out.push(Score {
            seed: s.seed,
            sum_rate,
            violations,
            feasible: feasible(violations, energy, &read_run_config(&dir)?),
            wall_s: s.wall_time_s,
        });
    }
    Ok(out)
}

fn main() -> Result<(), ExpError> {
    let mut args = std::env::args().skip(1).peekable();
    let (mut reference, mut csv, mut seeds_csv, mut arms) = (None, None, None, Vec::new());
    while let Some(a) = args.next() {
        match a.as_str() {
            "--ref" => {
                let v = args.next().unwrap_or_default();
                reference = Some(v.parse::<f64>().map_err(|_| ExpError::Invalid {
                    field: "--ref".into(),
                    value: v.clone(),
                    rule: "must be a number".into(),
                })?);
            }
            "--csv" => csv = args.next().map(PathBuf::from),
            "--seeds-csv" => seeds_csv = args.next().map(PathBuf::from),
            _ => arms.push(PathBuf::from(a)),
        }
    }
    if arms.is_empty() {
        eprintln!("usage: compare_arms [--ref X] [--csv FILE] [--seeds-csv FILE] ARM...");
        std::process::exit(2);
    }
    let mut lines = vec![
        "arm,seeds,mean,low,high,worst,infeasible,ratio_to_ref,diff_to_first,diff_low,diff_high,wall_s".to_string(),
    ];
    let mut seed_lines = vec!["arm,seed,sum_rate,violations,wall_s".to_string()];
    let mut first: Option<Vec<f64>> = None;
    println!(
        "{:<28} {:>5} {:>26} {:>8} {:>10} {:>7} {:>28} {:>7}",
        "arm", "seeds", "mean [95%]", "worst", "infeasible", "÷ ref", "− first arm [95%]", "wall s"
    );
    for arm in &arms {
        let runs = scores(arm)?;
        let name = arm
            .file_name()
            .map_or(arm.display().to_string(), |n| n.to_string_lossy().into());
        if runs.is_empty() {
            println!("{name:<28} no finished runs");
            continue;
        }
        for r in &runs {
            seed_lines.push(format!(
                "\"{name}\",{},{:.2},{:.2},{:.0}",
                r.seed, r.sum_rate, r.violations, r.wall_s
            ));
        }
        let x: Vec<f64> = runs.iter().map(|r| r.sum_rate).collect();
        let m = mean_interval(&x);
        let worst = x.iter().copied().fold(f64::INFINITY, f64::min);
        let infeasible = runs.iter().filter(|r| !r.feasible).count();
        let wall = runs.iter().map(|r| r.wall_s).fold(0.0, f64::max);
        let ratio = reference.map_or(f64::NAN, |r| m.estimate / r);
        let d = first.as_ref().map(|f| difference_interval(&x, f));
        let diff = d.map_or(String::new(), |d| {
            format!("{:+.1} [{:+.1}, {:+.1}]", d.estimate, d.low, d.high)
        });
        println!(
            "{name:<28} {:>5} {:>26} {worst:>8.1} {infeasible:>10} {ratio:>7.3} {diff:>28} {wall:>7.0}",
            x.len(),
            format!("{:.1} [{:.1}, {:.1}]", m.estimate, m.low, m.high),
        );
        let (de, dl, dh) = d.map_or((f64::NAN, f64::NAN, f64::NAN), |d| (d.estimate, d.low, d.high));
        lines.push(format!(
            "\"{name}\",{},{:.1},{:.1},{:.1},{worst:.1},{infeasible},{ratio:.4},{de:.1},{dl:.1},{dh:.1},{wall:.0}",
            x.len(),
            m.estimate,
            m.low,
            m.high
        ));
        if first.is_none() {
            first = Some(x);
        }
    }
    if let Some(path) = csv {
        aris_experiment::write_atomic(&path, (lines.join("\n") + "\n").as_bytes())?;
    }
    if let Some(path) = seeds_csv {
        aris_experiment::write_atomic(&path, (seed_lines.join("\n") + "\n").as_bytes())?;
    }
    Ok(())
}
