//! `cargo xtask train` and `cargo xtask eval`: argument parsing, the progress display and
//! Ctrl-C; the work is `aris_experiment::train` and `evaluate_run`.

use crate::{Failure, TaskResult};
use aris_env::references::CemOptions;
use aris_experiment::{Algo, Budget, ExpError, MAX_MEMBERS, Progress, RunConfig, Start, evaluate_run, train_many};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(Debug, clap::Args)]
#[command(
    after_help = "Ctrl-C finishes the current episode, writes a checkpoint, the plots and the summary, and
exits with code 130; --resume continues the run.

--seeds 1-5 (or 1,4,9, or 1-3,7) trains one run per seed, each in an ordinary run directory
of its own, as one population in this process: every network layer of all seeds is one
batched matrix product, and each seed computes bit for bit what its single run computes.
--resume takes every directory of such a population (repeat it)."
)]
pub struct TrainArgs {
    /// run configuration, or an environment file, read over the recipe; configs/paper.toml
    /// gives the paper's MDP exactly
    #[arg(long, value_name = "FILE.toml")]
    config: Option<PathBuf>,
    /// sac-per (default) | sac | ppo | ddpg
    #[arg(long, value_name = "A", value_parser = |s: &str| s.parse::<Algo>().map_err(crate::rule))]
    algo: Option<Algo>,
    /// proposed (default) | no-tilt | ignore-tilt | fixed (the phase design is `mdp.phases`)
    #[arg(long, value_name = "S", value_parser = crate::scheme)]
    scheme: Option<aris_env::Scheme>,
    /// environment steps (default: the budget's; paper and long 150000, quick 30000, smoke 600)
    #[arg(long, value_name = "N", value_parser = crate::positive::<u64>, allow_hyphen_values = true)]
    steps: Option<u64>,
    /// agent and training-fading seed (default 1)
    #[arg(long, value_name = "S", value_parser = crate::non_negative, allow_hyphen_values = true)]
    seed: Option<u64>,
    /// train one run per seed as one population: a range 1-5, a list 1,4,9, or both 1-3,7
    #[arg(long, value_name = "LIST", value_parser = seed_list, conflicts_with = "seed", allow_hyphen_values = true)]
    seeds: Option<SeedList>,
    /// flex (default) | ndarray (when compiled in)
    #[arg(long, value_name = "B")]
    backend: Option<String>,
    /// paper (default: 150000 steps, 256x256) | long (150000 steps, 64x64 networks, the report's
    /// budget) | quick (30000 steps, 64x64; the fast check) | smoke (seconds: 600 steps, 32x32;
    /// for tests)
    #[arg(long, value_name = "B", value_parser = |s: &str| s.parse::<Budget>().map_err(crate::rule))]
    budget: Option<Budget>,
    /// where run directories go
    #[arg(long, value_name = "DIR", default_value = "runs")]
    out: PathBuf,
    /// override any configuration field, e.g. --set sac.lr_actor=1e-3, --set
    /// scenario.height_m=150 (repeatable; see the run's config.toml)
    #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    sets: Vec<String>,
    /// continue a run from its checkpoint (with --steps: a new total); repeat it for every
    /// run of a population
    #[arg(long, value_name = "RUN_DIR")]
    resume: Vec<PathBuf>,
    /// train into DIR exactly (resuming the run there if it has a checkpoint); with --seeds,
    /// once per seed in order; the job lines of `cargo xtask figure --emit-jobs` use it
    #[arg(long, value_name = "DIR")]
    run_dir: Vec<PathBuf>,
    /// accept values outside their physical ranges (a mass outside 0.1-100 kg, say;
    /// docs/model.md lists them), which are refused otherwise
    #[arg(long)]
    allow_unphysical: bool,
}

/// The seeds of `--seeds`, in the order given.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct SeedList(pub Vec<u64>);

/// Parses `--seeds`: comma-separated seeds and inclusive ranges `a-b`; at least one, none
/// twice, ranges ascending, at most [`MAX_MEMBERS`] in all.
pub(crate) fn seed_list(s: &str) -> Result<SeedList, String> {
    let mut out: Vec<u64> = Vec::new();
    let parse = |t: &str| {
        t.trim()
            .parse::<u64>()
            .map_err(|_| format!("`{}` is not a non-negative integer", t.trim()))
    };
    for part in s.split(',') {
        if part.trim().is_empty() {
            return Err("must list at least one seed, with none empty between commas".into());
        }
        let (a, b) = match part.split_once('-') {
            Some((a, b)) => (parse(a)?, parse(b)?),
            None => {
                let a = parse(part)?;
                (a, a)
            }
        };
        if a > b {
            return Err(format!("the range {a}-{b} is reversed (write {b}-{a})"));
        }
        if b - a >= MAX_MEMBERS as u64 || out.len() + (b - a) as usize >= MAX_MEMBERS {
            return Err(format!("at most {MAX_MEMBERS} seeds train in one population"));
        }
        for x in a..=b {
            if out.contains(&x) {
                return Err(format!("seed {x} is listed twice"));
            }
            out.push(x);
        }
    }
    Ok(SeedList(out))
}

impl TrainArgs {
    /// Where the runs start: resumed run directories, or a configuration resolved from the
    /// recipe at the budget, the file, the named options and the `--set`s (in that order), one
    /// per seed.
    fn starts(self) -> Result<Vec<Start>, Failure> {
        if !self.resume.is_empty() {
            let others = self.config.is_some()
                || self.algo.is_some()
                || self.scheme.is_some()
                || self.seed.is_some()
                || self.seeds.is_some()
                || self.backend.is_some()
                || self.budget.is_some()
                || !self.run_dir.is_empty()
                || self.allow_unphysical
                || !self.sets.is_empty();
            if others {
                return Err(Failure::usage(
                    "`--resume` takes only `--steps`: the run's config.toml decides the rest",
                ));
            }
            for run_dir in &self.resume {
                if !aris_experiment::RunDir::new(run_dir).config_file().is_file() {
                    return Err(Failure::usage(format_args!(
                        "`--resume` ({}): not a run directory (no config.toml)",
                        run_dir.display()
                    )));
                }
            }
            return Ok(self
                .resume
                .into_iter()
                .map(|run_dir| Start::Resume {
                    run_dir,
                    steps: self.steps,
                })
                .collect());
        }
        let seeds = match (self.seeds.as_ref().map(|s| &s.0), self.run_dir.len()) {
            (Some(seeds), n) if n > 0 && n != seeds.len() => {
                return Err(Failure::usage(format_args!(
                    "`--run-dir` is given {n} time(s) and `--seeds` lists {} seed(s): give one directory per seed",
                    seeds.len()
                )));
            }
            (None, n) if n > 1 => {
                return Err(Failure::usage(format_args!(
                    "`--run-dir` is given {n} times: several directories need `--seeds`, one seed per directory"
                )));
            }
            (seeds, _) => seeds.cloned(),
        };
        let text = match &self.config {
            Some(f) => Some(
                std::fs::read_to_string(f)
                    .map_err(|e| Failure::usage(format_args!("`--config` ({}): {e}", f.display())))?,
            ),
            None => None,
        };
        let mut named: Vec<String> = Vec::new();
        if let Some(a) = self.algo {
            named.push(format!("run.algo=\"{}\"", a.name()));
        }
        if let Some(s) = self.scheme {
            named.push(format!("env.scheme.name=\"{}\"", s.name()));
        }
        if let Some(s) = self.seed {
            named.push(format!("run.seed={s}"));
        }
        if let Some(b) = &self.backend {
            named.push(format!("run.backend=\"{b}\""));
        }
        if self.allow_unphysical {
            named.push("run.allow_unphysical=true".into());
        }
        if let Some(n) = self.steps {
            named.push(format!("run.steps={n}"));
        }
        named.extend(self.sets);
        let budget = self.budget.unwrap_or(Budget::Paper);
        let config = RunConfig::resolve(&RunConfig::recipe(budget), text.as_deref(), &named)?;
        let configs: Vec<RunConfig> = match seeds {
            None => vec![config],
            Some(seeds) => seeds
                .into_iter()
                .map(|seed| {
                    let mut c = config.clone();
                    c.run.seed = seed;
                    c
                })
                .collect(),
        };
        let mut dirs = self.run_dir.into_iter();
        Ok(configs
            .into_iter()
            .map(|config| {
                let config = Box::new(config);
                match dirs.next() {
                    Some(run_dir) => Start::At { config, run_dir },
                    None => Start::Fresh {
                        config,
                        out_root: self.out.clone(),
                    },
                }
            })
            .collect())
    }
}

pub fn train_task(args: TrainArgs) -> TaskResult {
    let starts = args.starts()?;
    let members = starts.len();
    let stop = crate::stop_on_ctrl_c("finishing the episode, then checkpoint, plots and summary");
    let mut display = Display::new(members);
    let result = train_many(starts, &stop, &mut |i, p| {
        if i == 0 {
            display.update(p)
        }
    });
    display.finish();
    let outcomes = result?;
    for outcome in &outcomes {
        let s = &outcome.summary;
        println!("run directory: {}", outcome.run_dir.display());
        println!(
            "{} steps ({} episodes) in {:.0} s, {:.0} steps/s{}; evaluation over {} episodes: sum-rate {:.1} ± {:.1} bit/s/Hz, energy {:.0} J, {:.2} violations/episode",
            s.steps,
            s.episodes,
            s.wall_time_s,
            s.steps_per_s,
            if s.population > 1 {
                format!(" (seed {} of a population of {})", s.seed, s.population)
            } else {
                String::new()
            },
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
    }
    let resume: Vec<String> = outcomes
        .iter()
        .map(|o| format!("--resume {}", o.run_dir.display()))
        .collect();
    if outcomes.iter().any(|o| o.interrupted) {
        let s = &outcomes[0].summary;
        println!(
            "interrupted at step {} of {}: continue with cargo xtask train {}",
            s.steps,
            s.target_steps,
            resume.join(" ")
        );
        return Err(Failure::Interrupted);
    }
    println!(
        "next: cargo xtask eval {} (the policy beside the references)",
        outcomes[0].run_dir.display()
    );
    Ok(())
}

/// A progress bar on a terminal, a log line every 10 seconds otherwise.
struct Display {
    bar: Option<indicatif::ProgressBar>,
    last_log: Instant,
    members: usize,
}

impl Display {
    fn new(members: usize) -> Self {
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
            members,
        }
    }

    fn update(&mut self, p: &Progress) {
        let msg = if self.members > 1 {
            format!(
                "{} seeds, first: ep {}  ep_rew_mean {:.1}  sum-rate {:.1}  {:.0} steps/s of each",
                self.members, p.episode, p.ep_rew_mean, p.sum_rate, p.steps_per_s
            )
        } else {
            format!(
                "ep {}  ep_rew_mean {:.1}  sum-rate {:.1}  {:.0} steps/s",
                p.episode, p.ep_rew_mean, p.sum_rate, p.steps_per_s
            )
        };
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

#[derive(Debug, clap::Args)]
#[command(
    after_help = "The policy is the run's best.ckpt (the best of its periodic evaluations, run.eval_every_steps)
when it has one; --last evaluates the last checkpoint instead. The fading seeds are the
standard evaluation seeds 1000000 + i; --seed-base N evaluates policy and references on N + i
instead (fresh fading, e.g. 3000000: a check that nothing was fitted to the standard seeds)."
)]
pub struct EvalArgs {
    /// the run directory
    #[arg(value_name = "RUN_DIR")]
    run_dir: PathBuf,
    /// evaluation episodes (default: the run's run.eval_episodes)
    #[arg(long, value_name = "N", value_parser = crate::positive::<usize>, allow_hyphen_values = true)]
    episodes: Option<usize>,
    /// the planner's effort
    #[arg(long, value_name = "N", default_value_t = CemOptions::default().iterations,
          value_parser = crate::positive::<usize>, allow_hyphen_values = true)]
    cem_iterations: usize,
    /// evaluate the last checkpoint instead of best.ckpt
    #[arg(long)]
    last: bool,
    /// evaluate on the fading seeds N + i instead of the standard ones
    #[arg(long, value_name = "N", value_parser = crate::non_negative, allow_hyphen_values = true)]
    seed_base: Option<u64>,
    /// instead of evaluating, write the policy (best.ckpt, or with --last the last checkpoint)
    /// as a policy directory DIR: the run's config.toml and policy.ckpt, the actor alone, which
    /// `cargo xtask eval DIR` evaluates
    #[arg(long, value_name = "DIR")]
    export_policy: Option<PathBuf>,
}

pub fn eval_task(a: EvalArgs) -> TaskResult {
    let cem = CemOptions {
        iterations: a.cem_iterations,
        ..CemOptions::default()
    };
    if let Some(out) = &a.export_policy {
        let path = aris_experiment::export_policy(&a.run_dir, out, a.last).map_err(Failure::runtime)?;
        let kb = std::fs::metadata(&path).map(|m| m.len() / 1024).unwrap_or(0);
        println!("wrote {} ({kb} KiB) and its config.toml", path.display());
        return Ok(());
    }
    eprintln!("evaluating {} and the references ...", a.run_dir.display());
    match evaluate_run(&a.run_dir, a.episodes, &cem, a.last, a.seed_base) {
        Ok(report) => {
            print!("{}", report.to_markdown());
            Ok(())
        }
        // A run directory that is not there, or lacks a file, is the user's input.
        Err(e @ ExpError::Io { .. }) => Err(Failure::usage(e)),
        Err(e) => Err(e.into()),
    }
}

#[derive(Debug, clap::Args)]
#[command(
    after_help = "Candidate 0 is the configuration as given (the recipe, with --config and --set);
candidates 1.. draw every key of the learner's search space (docs/rl.md, \"Tuning every
learner alike\") from a fixed stream. Each candidate's seeds train as one population into
OUT/runs/c{i}/seed{s}/ (ignored by git); a finished run there is not trained again, so an interrupted search resumes
when the command is run again. Each policy (best.ckpt) is scored on the tuning fading seeds
4 000 000 + i, never the evaluation or selection seeds; OUT/tuning.csv holds every candidate."
)]
pub struct TuneArgs {
    /// sac-per (default) | sac | ppo | ddpg
    #[arg(long, value_name = "A", value_parser = |s: &str| s.parse::<Algo>().map_err(crate::rule))]
    algo: Option<Algo>,
    /// the budget every candidate trains at (default quick)
    #[arg(long, value_name = "B", value_parser = |s: &str| s.parse::<Budget>().map_err(crate::rule))]
    budget: Option<Budget>,
    /// candidates, the incumbent included (default 12)
    #[arg(long, value_name = "N", default_value_t = 12, value_parser = crate::positive::<usize>)]
    candidates: usize,
    /// training seeds of every candidate (default 1-3)
    #[arg(long, value_name = "LIST", value_parser = seed_list)]
    seeds: Option<SeedList>,
    /// tuning episodes per run (default 5)
    #[arg(long, value_name = "N", default_value_t = 5, value_parser = crate::positive::<usize>)]
    episodes: usize,
    /// where the candidates' runs and tuning.csv go (default results/tuning/ALGO)
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// run configuration read over the recipe (as for train)
    #[arg(long, value_name = "FILE.toml")]
    config: Option<PathBuf>,
    /// override a configuration field of every candidate (repeatable)
    #[arg(long = "set", value_name = "KEY=VALUE", allow_hyphen_values = true)]
    sets: Vec<String>,
}

pub fn tune_task(a: TuneArgs) -> TaskResult {
    use aris_experiment::tune::{Search, candidates, run_search};
    let algo = a.algo.unwrap_or(Algo::SacPer);
    let text = match &a.config {
        Some(f) => Some(
            std::fs::read_to_string(f)
                .map_err(|e| Failure::usage(format_args!("`--config` ({}): {e}", f.display())))?,
        ),
        None => None,
    };
    // Candidate 0 is the recipe before tuning: spec section 11's values where the recipe does
    // not depart (a `--set run.hyperparameters="tuned"` starts from the tuned ones).
    let mut named = vec![
        format!("run.algo=\"{}\"", algo.name()),
        "run.hyperparameters=\"spec\"".to_string(),
    ];
    named.extend(a.sets);
    let budget = a.budget.unwrap_or(Budget::Quick);
    let base = RunConfig::resolve(&RunConfig::recipe(budget), text.as_deref(), &named)?;
    let seeds = a.seeds.map_or(vec![1, 2, 3], |s| s.0);
    let search = Search {
        base,
        candidates: candidates(algo, a.candidates),
        seeds: seeds.clone(),
        episodes: a.episodes,
        out: a
            .out
            .unwrap_or_else(|| PathBuf::from("results/tuning").join(algo.name())),
    };
    let stop = crate::stop_on_ctrl_c("finishing the episode, then checkpoints; run the command again to go on");
    let mut display = Display::new(seeds.len());
    let outcome = run_search(&search, &stop, &mut |i, p| {
        if i == 0 {
            display.update(p)
        }
    })?;
    display.finish();
    println!(
        "{} on {} seeds at the {} budget, tuning seeds 4 000 000 + i ({} episodes):",
        algo.label(),
        seeds.len(),
        budget.name(),
        search.episodes
    );
    for (i, s) in outcome.scored.iter().enumerate() {
        let mark = if outcome.chosen == Some(i) { "  <- chosen" } else { "" };
        println!(
            "  c{i:<3} return {:8.1}{}  {}{mark}",
            s.mean_return,
            if s.feasible { "" } else { " (infeasible)" },
            if s.sets.is_empty() {
                "(the incumbent)".to_string()
            } else {
                s.sets.join(" ")
            }
        );
    }
    match outcome.chosen {
        Some(_) => {
            println!("table: {}", search.out.join("tuning.csv").display());
            Ok(())
        }
        None => {
            println!("interrupted: run the same command again to go on");
            Err(Failure::Interrupted)
        }
    }
}
