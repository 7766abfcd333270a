//! `cargo xtask train` and `cargo xtask eval`: argument parsing, the progress display and
//! Ctrl-C; the work is `aris_experiment::train` and `evaluate_run`.

use aris_experiment::{Budget, ExpError, Progress, RunConfig, Start, evaluate_run, train};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

pub const TRAIN_HELP: &str = "\
Usage: cargo xtask train [options]

Trains a policy on the paper's scenario with the aris recipe (configs/aris.toml: attitude held
within 0.33 rad, each change projected to keep |a| <= a_max and |v| <= v_max, phases fixed,
best-checkpoint selection; docs/rl.md says why) and leaves a run directory
runs/{scheme}__{algo}__{seed}__{timestamp}/ with config.toml, metrics.csv, checkpoint.ckpt,
eval_trajectory.csv, learning_curve.{png,svg}, trajectory.{png,svg} and summary.json.

Options:
  --config FILE.toml   run configuration, or an environment file, read over the recipe;
                       configs/paper.toml gives the paper's MDP exactly
  --algo A             sac-per (default) | sac | ppo | ddpg
  --scheme S           proposed (default) | no-tilt | ignore-tilt | fixed | random-phase
  --steps N            environment steps (default 150000, the paper's; smoke: 30000)
  --seed S             agent and training-fading seed (default 1)
  --backend B          flex (default) | ndarray (when compiled in)
  --budget B           paper (default) | quick = smoke (under a minute: 30000 steps, 64x64
                       networks; the run of a quick-budget figure's default point)
  --out DIR            where run directories go (default runs/)
  --set KEY=VALUE      override any configuration field, e.g. --set sac.lr_actor=1e-3,
                       --set scenario.height_m=150 (repeatable; see the run's config.toml)
  --resume RUN_DIR     continue a run from its checkpoint (with --steps: a new total)
  --run-dir DIR        train into DIR exactly (resuming the run there if it has a checkpoint);
                       the job lines of `cargo xtask figure --emit-jobs` use it
  --allow-unphysical   accept values outside their physical ranges (a mass outside 0.1-100 kg,
                       say; docs/model.md lists them), which are refused otherwise

Ctrl-C finishes the current episode, writes a checkpoint, the plots and the summary, and
exits with code 130; --resume continues the run.";

fn usage(e: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(2)
}

pub fn train_task(args: &[String]) -> ExitCode {
    let mut budget = Budget::Paper;
    let mut file: Option<String> = None;
    let mut named: Vec<String> = Vec::new();
    let mut sets: Vec<String> = Vec::new();
    let mut out = PathBuf::from("runs");
    let mut resume: Option<PathBuf> = None;
    let mut fixed_dir: Option<PathBuf> = None;
    let mut steps: Option<u64> = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        if a == "-h" || a == "--help" {
            println!("{TRAIN_HELP}");
            return ExitCode::SUCCESS;
        }
        if a == "--allow-unphysical" {
            named.push("run.allow_unphysical=true".into());
            continue;
        }
        let Some(v) = it.next() else {
            return usage(format_args!("`{a}` needs a value (see cargo xtask train --help)"));
        };
        match a.as_str() {
            "--config" => file = Some(v.clone()),
            "--algo" => {
                if let Err(e) = v.parse::<aris_experiment::Algo>() {
                    return usage(ExpError::Invalid {
                        field: "--algo".into(),
                        value: v.clone(),
                        rule: match e {
                            ExpError::Invalid { rule, .. } => rule,
                            other => other.to_string(),
                        },
                    });
                }
                named.push(format!("run.algo=\"{v}\""))
            }
            "--scheme" => {
                if let Err(e) = v.parse::<aris_env::Scheme>() {
                    return usage(format_args!("`--scheme` ({v}): {e}"));
                }
                named.push(format!("env.scheme.name=\"{v}\""))
            }
            "--steps" => match v.parse::<u64>() {
                Ok(n) if n > 0 => steps = Some(n),
                _ => return usage(format_args!("`--steps` ({v}) must be a positive integer")),
            },
            "--seed" => match v.parse::<u64>() {
                Ok(_) => named.push(format!("run.seed={v}")),
                Err(_) => return usage(format_args!("`--seed` ({v}) must be a non-negative integer")),
            },
            "--backend" => named.push(format!("run.backend=\"{v}\"")),
            "--budget" => match v.parse() {
                Ok(b) => budget = b,
                Err(e) => return usage(e),
            },
            "--out" => out = PathBuf::from(v),
            "--set" => sets.push(v.clone()),
            "--resume" => resume = Some(PathBuf::from(v)),
            "--run-dir" => fixed_dir = Some(PathBuf::from(v)),
            other => {
                return usage(format_args!(
                    "unknown option `{other}` for `train` (see cargo xtask train --help)"
                ));
            }
        }
    }
    let start = if let Some(run_dir) = resume {
        if file.is_some() || !named.is_empty() || !sets.is_empty() || budget != Budget::Paper {
            return usage("`--resume` takes only `--steps`: the run's config.toml decides the rest");
        }
        if !run_dir.join("config.toml").is_file() {
            return usage(format_args!(
                "`--resume` ({}): not a run directory (no config.toml)",
                run_dir.display()
            ));
        }
        Start::Resume { run_dir, steps }
    } else {
        let text = match &file {
            Some(f) => match std::fs::read_to_string(f) {
                Ok(t) => Some(t),
                Err(e) => return usage(format_args!("`--config` ({f}): {e}")),
            },
            None => None,
        };
        if let Some(n) = steps {
            named.push(format!("run.steps={n}"));
        }
        named.extend(sets);
        match RunConfig::resolve(&RunConfig::recipe(budget), text.as_deref(), &named) {
            Ok(config) => match fixed_dir {
                Some(run_dir) => Start::At {
                    config: Box::new(config),
                    run_dir,
                },
                None => Start::Fresh {
                    config: Box::new(config),
                    out_root: out,
                },
            },
            Err(e) => return usage(e),
        }
    };

    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        let _ = ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::SeqCst) {
                eprintln!("\nsecond Ctrl-C: exiting now (the last checkpoint stays)");
                std::process::exit(130);
            }
            eprintln!("\nCtrl-C: finishing the episode, then checkpoint, plots and summary (Ctrl-C again to quit now)");
        });
    }
    let mut display = Display::new();
    let result = train(start, &stop, &mut |p| display.update(p));
    display.finish();
    match result {
        Ok(outcome) => {
            let s = &outcome.summary;
            println!("run directory: {}", outcome.run_dir.display());
            println!(
                "{} steps ({} episodes) in {:.0} s, {:.0} steps/s; evaluation over {} episodes: sum-rate {:.1} ± {:.1} bit/s/Hz, energy {:.0} J, {:.2} violations/episode",
                s.steps,
                s.episodes,
                s.wall_time_s,
                s.steps_per_s,
                s.eval_episodes,
                s.mean_sum_rate,
                s.std_sum_rate,
                s.mean_energy_j,
                s.mean_violations
            );
            if let Some(b) = &s.best {
                println!(
                    "best.ckpt (step {}, the best of the periodic evaluations): sum-rate {:.1} ± {:.1} bit/s/Hz, energy {:.0} J, {:.2} violations/episode",
                    b.step, b.mean_sum_rate, b.std_sum_rate, b.mean_energy_j, b.mean_violations
                );
            }
            if outcome.interrupted {
                println!(
                    "interrupted at step {} of {}: continue with cargo xtask train --resume {}",
                    s.steps,
                    s.target_steps,
                    outcome.run_dir.display()
                );
                ExitCode::from(130)
            } else {
                println!(
                    "next: cargo xtask eval {} (the policy beside the references)",
                    outcome.run_dir.display()
                );
                ExitCode::SUCCESS
            }
        }
        Err(e) if e.is_usage() => usage(e),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// A progress bar on a terminal, a log line every 10 seconds otherwise.
struct Display {
    bar: Option<indicatif::ProgressBar>,
    last_log: Instant,
}

impl Display {
    fn new() -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = indicatif::ProgressBar::new(1);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:30}] {pos}/{len} steps  {msg}  ETA {eta}",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            bar
        });
        Self {
            bar,
            last_log: Instant::now(),
        }
    }

    fn update(&mut self, p: &Progress) {
        let msg = format!(
            "ep {}  ep_rew_mean {:.1}  sum-rate {:.1}  {:.0} steps/s",
            p.episode, p.ep_rew_mean, p.sum_rate, p.steps_per_s
        );
        match &self.bar {
            Some(bar) => {
                bar.set_length(p.total_steps);
                bar.set_position(p.step);
                bar.set_message(msg);
            }
            None => {
                if self.last_log.elapsed() >= Duration::from_secs(10) || p.step >= p.total_steps {
                    self.last_log = Instant::now();
                    let eta = (p.total_steps - p.step.min(p.total_steps)) as f64 / p.steps_per_s.max(1e-9);
                    eprintln!(
                        "[train] step {}/{} ({:.0}%)  {msg}  ETA {:.0} s",
                        p.step,
                        p.total_steps,
                        100.0 * p.step as f64 / p.total_steps as f64,
                        eta
                    );
                }
            }
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish();
        }
    }
}

pub const EVAL_HELP: &str = "\
Usage: cargo xtask eval RUN_DIR [--episodes N] [--cem-iterations N] [--last] [--seed-base N]

Evaluates the run's policy deterministically beside the hover, hover + phase-optimized,
go-to-best, go-to-best with fixed phases and planned (CEM) references, on the same scenario
and fading seeds, and prints the table (mean ± std sum-rate, energy, violations, and the
policy's ratio to each). The phase-optimized references choose each slot's phases from its
realized fading, which the policy does not observe; go-to-best with fixed phases is what
flying alone attains without that knowledge.
The policy is the run's best.ckpt (the best of its periodic evaluations, run.eval_every_steps)
when it has one; --last evaluates the last checkpoint instead.
--cem-iterations sets the planner's effort (default 12). The fading seeds are the standard
evaluation seeds 1000000 + i; --seed-base N evaluates policy and references on N + i instead
(fresh fading, e.g. 3000000: a check that nothing was fitted to the standard seeds).";

pub fn eval_task(args: &[String]) -> ExitCode {
    let mut run_dir: Option<PathBuf> = None;
    let mut episodes: Option<usize> = None;
    let mut cem = aris_env::references::CemOptions::default();
    let mut last = false;
    let mut seed_base: Option<u64> = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "-h" | "--help" => {
                println!("{EVAL_HELP}");
                return ExitCode::SUCCESS;
            }
            "--last" => last = true,
            "--episodes" => match it.next().map(|v| (v, v.parse::<usize>())) {
                Some((_, Ok(n))) if n > 0 => episodes = Some(n),
                Some((v, _)) => return usage(format_args!("`--episodes` ({v}) must be a positive integer")),
                None => return usage("`--episodes` needs a value"),
            },
            "--seed-base" => match it.next().map(|v| (v, v.parse::<u64>())) {
                Some((_, Ok(n))) => seed_base = Some(n),
                Some((v, _)) => return usage(format_args!("`--seed-base` ({v}) must be a non-negative integer")),
                None => return usage("`--seed-base` needs a value"),
            },
            "--cem-iterations" => match it.next().map(|v| (v, v.parse::<usize>())) {
                Some((_, Ok(n))) if n > 0 => cem.iterations = n,
                Some((v, _)) => return usage(format_args!("`--cem-iterations` ({v}) must be a positive integer")),
                None => return usage("`--cem-iterations` needs a value"),
            },
            other if other.starts_with("--") => return usage(format_args!("unknown option `{other}` for `eval`")),
            dir => run_dir = Some(PathBuf::from(dir)),
        }
    }
    let Some(run_dir) = run_dir else {
        return usage("`eval` needs a run directory (cargo xtask eval RUN_DIR)");
    };
    eprintln!("evaluating {} and the references ...", run_dir.display());
    match evaluate_run(&run_dir, episodes, &cem, last, seed_base) {
        Ok(report) => {
            print!("{}", report.to_markdown());
            ExitCode::SUCCESS
        }
        Err(e @ ExpError::Io { .. }) => usage(e),
        Err(e) if e.is_usage() => usage(e),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
