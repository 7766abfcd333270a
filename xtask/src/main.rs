//! Project automation for aris, in the style of matklad's cargo-xtask: `cargo xtask <task>`.
//!
//! xtask only parses arguments and orchestrates; the work lives in the library crates and
//! `cargo test` stays the single source of truth for correctness. Bare `cargo xtask` lists
//! the tasks.
//!
//! The tasks are declared with clap's derive API; every failure is a [`Failure`], and
//! [`Failure::exit_code`] is the one place that turns it into the process's exit code
//! (usage 2, runtime 1, Ctrl-C 130). Error messages are one line naming the option or field.

mod bench;
mod figure;
mod train;

use aris_experiment::ExpError;
use clap::{CommandFactory, Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// `cargo xtask <task> [options]`: project automation for aris.
#[derive(Debug, Parser)]
#[command(name = "cargo xtask", bin_name = "cargo xtask", disable_version_flag = true)]
struct Cli {
    #[command(subcommand)]
    task: Option<Task>,
}

#[derive(Debug, Subcommand)]
enum Task {
    /// train SAC-PER (or --algo) on the paper defaults into runs/...; --budget quick: about a minute
    ///
    /// Trains a policy on the paper's scenario with the aris recipe (configs/aris.toml: attitude
    /// held within 0.33 rad, each change projected to keep |a| <= a_max and |v| <= v_max, phases
    /// fixed, best-checkpoint selection; docs/rl.md says why) and leaves a run directory
    /// runs/{scheme}__{algo}__{seed}__{timestamp}/ with config.toml, metrics.csv, checkpoint.ckpt,
    /// eval_trajectory.csv, learning_curve.{png,svg}, trajectory.{png,svg} and summary.json.
    Train(train::TrainArgs),
    /// evaluate a run's policy beside the hover, phase-optimized, go-to-best (two kinds) and planned references
    ///
    /// Evaluates the run's policy deterministically beside the hover, hover + phase-optimized,
    /// go-to-best, go-to-best with fixed phases and planned (CEM) references, on the same scenario
    /// and fading seeds, and prints the table (mean ± std sum-rate, energy, violations, and the
    /// policy's ratio to each). The phase-optimized references choose each slot's phases from its
    /// realized fading, which the policy does not observe; go-to-best with fixed phases is what
    /// flying alone attains without that knowledge.
    Eval(train::EvalArgs),
    /// tune a learner alike with the others: N candidates x the same seeds at one budget, chosen on tuning seeds
    ///
    /// Trains --candidates configurations of the learner's search space (docs/rl.md, "Tuning
    /// every learner alike"; candidate 0 the recipe), each on the same seeds at the budget, scores
    /// each policy on tuning fading seeds of its own and writes results/tuning/ALGO/tuning.csv.
    Tune(train::TuneArgs),
    /// env-step, beamforming, sum-tree and SAC-update medians in one process; --json F, --quick, --criterion
    ///
    /// The env-step, beamforming, sum-tree and SAC-update benchmarks in one process, as a table
    /// of medians with the ratio to the previous run's (saved in target/xtask-bench.json).
    Bench(bench::BenchArgs),
    /// train, evaluate and plot one paper figure into results/ID/ (--budget, --jobs, --emit-jobs, --collect)
    ///
    /// Trains the runs figure ID needs (reusing finished runs of the same resolved configuration),
    /// evaluates them and the references, and writes results/ID/ID.csv and results/ID/ID.png/.svg.
    Figure(figure::FigureArgs),
    /// every figure of the paper at a budget, and docs/reproduction.md (see figure --help)
    ///
    /// Every figure of the paper at a budget (see `cargo xtask figure --help`), then the report
    /// results/reproduction.md (and docs/reproduction.md for the default results folder).
    Reproduce(figure::ReproduceArgs),
    /// evaluate hover, phase-optimized, go-to-best (two kinds), CEM planner [--config F] [--scheme S] [--episodes N] [--cem-iterations N]
    ///
    /// Evaluates the non-learning references on a scenario and prints them as a table.
    References(ReferencesArgs),
    /// rewrite the docs' generated numbers and docs/reproduction.md from the committed results (--check: only list the stale)
    ///
    /// Every `<!-- generated: ... -->` block of README.md and docs/*.md is rewritten from the
    /// committed files under results/, and docs/reproduction.md becomes the report of the
    /// committed figures (its wall-time sentence aside). With --check nothing is written and the
    /// stale files are listed (exit 1); the workspace tests run the same check.
    Docs(DocsArgs),
    /// what CI checks: cargo fmt --check, cargo clippy -D warnings, cargo test --workspace
    Ci,
}

/// Why a task did not succeed. [`Failure::exit_code`] maps each kind to its exit code.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Failure {
    /// The user's input is at fault: an option, a value, a file or a configuration field.
    Usage(String),
    /// Something failed while running.
    Runtime(String),
    /// Stopped by Ctrl-C after saving what it had (the task printed how to go on).
    Interrupted,
    /// Stopped by SIGTERM or SIGUSR1 (a scheduler's preemption or time-limit warning) after
    /// checkpointing: run the same command again (requeue) to resume exactly.
    Preempted,
}

/// The exit code of a task stopped by SIGTERM or SIGUSR1 after checkpointing (BSD's
/// EX_TEMPFAIL: try again). A cluster launcher requeues a job that exits with it.
pub(crate) const PREEMPTED_EXIT: u8 = 75;

/// Set by the SIGTERM/SIGUSR1 handler: the stop that follows is a preemption.
static PREEMPTED: AtomicBool = AtomicBool::new(false);

impl Failure {
    /// The process exit code of each kind: usage 2, runtime 1, Ctrl-C 130 (128 + SIGINT).
    pub(crate) const fn exit_code(&self) -> u8 {
        match self {
            Failure::Usage(_) => 2,
            Failure::Runtime(_) => 1,
            Failure::Interrupted => 130,
            Failure::Preempted => PREEMPTED_EXIT,
        }
    }

    /// A usage failure.
    pub(crate) fn usage(e: impl std::fmt::Display) -> Self {
        Failure::Usage(e.to_string())
    }

    /// A runtime failure.
    pub(crate) fn runtime(e: impl std::fmt::Display) -> Self {
        Failure::Runtime(e.to_string())
    }

    /// The clap error of a command line that did not parse, as one line in the project's style
    /// (`` `--steps` (-5) must be a positive integer ``).
    fn from_clap(e: &clap::Error) -> Self {
        use clap::error::{ContextKind, ContextValue, ErrorKind};
        if e.kind() == ErrorKind::ValueValidation
            && let (Some(ContextValue::String(arg)), Some(ContextValue::String(value))) =
                (e.get(ContextKind::InvalidArg), e.get(ContextKind::InvalidValue))
        {
            // "--steps <N>" names the option; a positional "<ID>" is named "ID".
            let field = arg.split(' ').next().unwrap_or(arg).trim_matches(['<', '>', '[', ']']);
            let rule = std::error::Error::source(e).map_or_else(|| "is invalid".to_string(), |s| s.to_string());
            return Failure::usage(ExpError::Invalid {
                field: field.into(),
                value: value.clone(),
                rule,
            });
        }
        // clap's first paragraph, on one line, and the task whose help to read.
        let rendered = e.render().to_string();
        let what: Vec<&str> = rendered
            .lines()
            .take_while(|l| !l.trim().is_empty())
            .map(str::trim)
            .collect();
        let task = rendered.lines().find_map(|l| l.strip_prefix("Usage: ")).map_or_else(
            || "cargo xtask".to_string(),
            |u| {
                let words: Vec<&str> = u.split(' ').take_while(|w| !w.starts_with(['[', '<', '-'])).collect();
                words.join(" ")
            },
        );
        Failure::Usage(format!(
            "{} (see {task} --help)",
            what.join(" ").trim_start_matches("error: ")
        ))
    }
}

impl From<ExpError> for Failure {
    fn from(e: ExpError) -> Self {
        if e.is_usage() {
            Failure::usage(e)
        } else {
            Failure::runtime(e)
        }
    }
}

/// What a task returns.
pub(crate) type TaskResult = Result<(), Failure>;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help: clap's text on stdout, success.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => return exit(Err(Failure::from_clap(&e))),
    };
    // Every task here trains or evaluates with burn: keep freed tensor memory for reuse
    // (aris_rl::keep_freed_memory; results are unchanged).
    aris_rl::keep_freed_memory();
    exit(match cli.task {
        None => {
            let _ = Cli::command().print_help();
            Ok(())
        }
        Some(Task::Train(a)) => train::train_task(a),
        Some(Task::Eval(a)) => train::eval_task(a),
        Some(Task::Tune(a)) => train::tune_task(a),
        Some(Task::Bench(a)) => bench::bench_task(a),
        Some(Task::Figure(a)) => figure::figure_task(a),
        Some(Task::Reproduce(a)) => figure::reproduce_task(a),
        Some(Task::Docs(a)) => docs_task(a),
        Some(Task::References(a)) => references(a),
        Some(Task::Ci) => ci(),
    })
}

/// Prints a failure's message and returns its exit code.
fn exit(result: TaskResult) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            if let Failure::Usage(m) | Failure::Runtime(m) = &f {
                eprintln!("error: {m}");
            }
            // A stop that a scheduler's signal asked for is a preemption, not a Ctrl-C.
            let f = match f {
                Failure::Interrupted if PREEMPTED.load(Ordering::SeqCst) => Failure::Preempted,
                f => f,
            };
            ExitCode::from(f.exit_code())
        }
    }
}

/// The flag long tasks poll to stop cleanly: the first Ctrl-C sets it (and prints `first`),
/// a second one exits at once with the Ctrl-C code, as the first does during set-up (before a
/// training loop polls the flag: [`aris_experiment::stopping::polled`]).
pub(crate) fn stop_on_ctrl_c(first: &'static str) -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    on_preemption_signals(first, stop.clone());
    let s = stop.clone();
    let _ = ctrlc::set_handler(move || {
        if !aris_experiment::stopping::polled() {
            eprintln!("\nCtrl-C during set-up: nothing to save yet; exiting");
            std::process::exit(i32::from(Failure::Interrupted.exit_code()));
        }
        if s.swap(true, Ordering::SeqCst) {
            eprintln!("\nsecond Ctrl-C: exiting now (the last checkpoint stays)");
            std::process::exit(i32::from(Failure::Interrupted.exit_code()));
        }
        eprintln!("\nCtrl-C: {first} (Ctrl-C again to quit now)");
    });
    stop
}

/// SIGTERM and SIGUSR1 set `stop` as a first Ctrl-C does (finish the episode, checkpoint),
/// and the exit code becomes [`PREEMPTED_EXIT`]; during set-up, before a training loop polls
/// `stop` ([`aris_experiment::stopping::polled`]), the process exits at once with that code. The handler only stores the signal; a thread
/// passes it on to `stop`.
#[cfg(unix)]
fn on_preemption_signals(first: &'static str, stop: Arc<AtomicBool>) {
    use nix::sys::signal::{SaFlags, SigAction, SigHandler, SigSet, Signal, sigaction};
    use std::sync::atomic::AtomicI32;
    static SIGNAL: AtomicI32 = AtomicI32::new(0);
    extern "C" fn record(sig: nix::libc::c_int) {
        SIGNAL.store(sig, Ordering::SeqCst);
    }
    let action = SigAction::new(SigHandler::Handler(record), SaFlags::SA_RESTART, SigSet::empty());
    for sig in [Signal::SIGTERM, Signal::SIGUSR1] {
        // SAFETY: the handler only stores an integer in an atomic (async-signal-safe), and no
        // other handler of these signals is installed.
        #[allow(unsafe_code)]
        let _ = unsafe { sigaction(sig, &action) };
    }
    std::thread::spawn(move || {
        loop {
            let sig = SIGNAL.swap(0, Ordering::SeqCst);
            if sig != 0 {
                PREEMPTED.store(true, Ordering::SeqCst);
                let name = Signal::try_from(sig).map_or("a signal", |s| s.as_str());
                if !aris_experiment::stopping::polled() {
                    eprintln!(
                        "\n{name} during set-up: nothing to save yet; exit code {PREEMPTED_EXIT} (run the same command again)"
                    );
                    std::process::exit(i32::from(PREEMPTED_EXIT));
                }
                if !stop.swap(true, Ordering::SeqCst) {
                    eprintln!("\n{name}: {first}; exit code {PREEMPTED_EXIT} (run the same command again to resume)");
                }
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
    });
}

#[cfg(not(unix))]
fn on_preemption_signals(_first: &'static str, _stop: Arc<AtomicBool>) {}

/// A value parser for a positive integer option.
pub(crate) fn positive<T: std::str::FromStr + PartialEq + Default>(s: &str) -> Result<T, String> {
    match s.parse::<T>() {
        Ok(n) if n != T::default() => Ok(n),
        _ => Err("must be a positive integer".into()),
    }
}

/// A value parser for a non-negative integer option.
pub(crate) fn non_negative(s: &str) -> Result<u64, String> {
    s.parse().map_err(|_| "must be a non-negative integer".into())
}

/// A value parser for a scheme name.
pub(crate) fn scheme(s: &str) -> Result<aris_env::Scheme, String> {
    s.parse().map_err(|e: aris_env::UnknownName| e.rule())
}

/// The rule an [`ExpError::Invalid`] states (the option and value are named by the caller).
pub(crate) fn rule(e: impl Into<ExpError>) -> String {
    match e.into() {
        ExpError::Invalid { rule, .. } => rule,
        other => other.to_string(),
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

#[derive(Debug, clap::Args)]
struct DocsArgs {
    /// list the stale files and exit 1 instead of rewriting them
    #[arg(long)]
    check: bool,
}

fn docs_task(a: DocsArgs) -> TaskResult {
    let root = root();
    let stale = aris_experiment::report::generated::stale(&root).map_err(Failure::runtime)?;
    for (path, fresh) in &stale {
        if a.check {
            eprintln!("stale: {} (run `cargo xtask docs`)", path.display());
        } else {
            aris_experiment::write_atomic(path, fresh.as_bytes()).map_err(Failure::runtime)?;
            println!("rewrote {}", path.display());
        }
    }
    if a.check && !stale.is_empty() {
        return Err(Failure::runtime(format!(
            "{} file(s) with stale generated numbers",
            stale.len()
        )));
    }
    if stale.is_empty() {
        println!("the generated numbers are up to date");
    }
    Ok(())
}

#[derive(Debug, clap::Args)]
struct ReferencesArgs {
    /// environment file (e.g. configs/paper.toml; default: the paper's scenario)
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// proposed | no-tilt | ignore-tilt | fixed (default: the file's; random phases are `--set mdp.phases=random`)
    #[arg(long, value_name = "S", value_parser = scheme)]
    scheme: Option<aris_env::Scheme>,
    /// fading seeds 1..=N
    #[arg(long, value_name = "N", default_value_t = 10, value_parser = positive::<usize>, allow_hyphen_values = true)]
    episodes: usize,
    /// the planner's effort
    #[arg(long, value_name = "N", default_value_t = aris_env::references::CemOptions::default().iterations,
          value_parser = positive::<usize>, allow_hyphen_values = true)]
    cem_iterations: usize,
    /// also print every number in full (`exact ID mean_sum_rate std_sum_rate mean_return
    /// mean_energy_j mean_violations`)
    #[arg(long)]
    exact: bool,
}

/// The non-learning references on a scenario, as a table.
fn references(args: ReferencesArgs) -> TaskResult {
    use aris_env::references::{CemOptions, reference_table};
    use aris_env::{ArisEnv, EnvConfig, EnvRole};
    let mut config = match &args.config {
        Some(p) => EnvConfig::from_toml_file(p).map_err(Failure::usage)?,
        None => EnvConfig::default(),
    };
    if let Some(s) = args.scheme {
        config.scheme.name = s;
    }
    let scheme_name = config.scheme.name;
    let env = ArisEnv::with_role(config, EnvRole::Evaluate).map_err(Failure::usage)?;
    let seeds: Vec<u64> = (1..=args.episodes as u64).collect();
    eprintln!(
        "evaluating references on scheme {scheme_name}, {} fading seeds ...",
        args.episodes
    );
    let cem = CemOptions {
        iterations: args.cem_iterations,
        ..CemOptions::default()
    };
    let rows = reference_table(&env, &seeds, &cem).map_err(Failure::runtime)?;
    println!("| reference | sum-rate (bit/s/Hz, L slots) | std | energy (J) | violations | time (s) |");
    println!("|---|---|---|---|---|---|");
    for r in &rows {
        let e = r.evaluation;
        println!(
            "| {} | {:.1} | {:.1} | {:.0} | {:.1} | {:.2} |",
            r.name, e.mean_sum_rate, e.std_sum_rate, e.mean_energy_j, e.mean_violations, r.seconds
        );
    }
    if args.exact {
        // Every number in full, for bit-for-bit comparisons (the Python package's tests).
        println!();
        for (id, r) in aris_env::references::Reference::ALL.iter().map(|r| r.id()).zip(&rows) {
            let e = r.evaluation;
            println!(
                "exact {id} {:?} {:?} {:?} {:?} {:?}",
                e.mean_sum_rate, e.std_sum_rate, e.mean_return, e.mean_energy_j, e.mean_violations
            );
        }
    }
    Ok(())
}

fn ci() -> TaskResult {
    let ok = cargo(&["fmt", "--all", "--", "--check"])
        && cargo(&["clippy", "--workspace", "--all-targets", "--", "-D", "warnings"])
        && cargo(&["test", "--workspace"]);
    if ok {
        Ok(())
    } else {
        Err(Failure::runtime("a CI step failed (its output is above)"))
    }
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
    fn the_command_line_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn each_failure_kind_has_its_exit_code() {
        assert_eq!(Failure::usage("x").exit_code(), 2);
        assert_eq!(Failure::runtime("x").exit_code(), 1);
        assert_eq!(Failure::Interrupted.exit_code(), 130);
        let bad_field = ExpError::Invalid {
            field: "f".into(),
            value: "v".into(),
            rule: "r".into(),
        };
        assert_eq!(Failure::from(bad_field), Failure::Usage("`f` (v) r".into()));
        let nan = aris_rl::RlError::NonFinite {
            what: "train/critic_loss",
            value: f64::NAN,
            step: 3,
        };
        assert_eq!(Failure::from(ExpError::Rl(nan)).exit_code(), 1);
        let physics = aris_env::EnvError::from(aris_beamforming::BeamformingError::Empty { field: "covered" });
        assert_eq!(Failure::from(ExpError::Env(physics)).exit_code(), 1);
    }

    #[test]
    fn clap_errors_become_one_line_naming_the_option_and_value() {
        let e = Cli::try_parse_from(["xtask", "train", "--steps", "-5"]).unwrap_err();
        assert_eq!(
            Failure::from_clap(&e),
            Failure::Usage("`--steps` (-5) must be a positive integer".into())
        );
        let e = Cli::try_parse_from(["xtask", "figure", "fig99"]).unwrap_err();
        let Failure::Usage(m) = Failure::from_clap(&e) else {
            panic!("usage")
        };
        assert!(m.starts_with("`ID` (fig99) must be one of fig4a"), "{m}");
        let e = Cli::try_parse_from(["xtask", "train", "--nope"]).unwrap_err();
        let Failure::Usage(m) = Failure::from_clap(&e) else {
            panic!("usage")
        };
        assert!(m.contains("--nope") && !m.contains('\n'), "{m}");
        assert_eq!(human(12345.5), "12.35 µs");
    }
}
