//! `cargo xtask figure` and `cargo xtask reproduce`: argument parsing around
//! `aris_experiment::figures`.

use crate::{Failure, TaskResult};
use aris_experiment::Budget;
use aris_experiment::figures::{Figure, FigureId, emit_jobs, figure_on, run_figure};
use std::path::PathBuf;
use std::sync::atomic::Ordering;

#[derive(Debug, clap::Args)]
pub struct FigureArgs {
    /// fig4a fig4b fig4c fig5 fig6 fig7a fig7b fig8 fig9 fig10 fig10b fig11 fig11b fig12
    #[arg(value_name = "ID", value_parser = |s: &str| s.parse::<FigureId>().map_err(crate::rule))]
    id: FigureId,
    #[command(flatten)]
    options: Options,
}

#[derive(Debug, clap::Args)]
pub struct ReproduceArgs {
    #[command(flatten)]
    options: Options,
    /// only rebuild the report from the committed figure CSVs (no training, no run directory
    /// read): on a fresh clone it comes out as committed, its wall-time sentence aside
    #[arg(long = "report-only")]
    report_only: bool,
    /// list per figure the runs still missing and their estimated core-hours (from the
    /// measured speeds of results/bench), then the commands that train them; trains nothing
    #[arg(long)]
    plan: bool,
}

#[derive(Debug, clap::Args)]
struct Options {
    /// smoke (tests: 600 steps, 32x32) | quick (30000 steps, 64x64) | long (150K, 64x64) |
    /// paper (150K, 256x256)
    #[arg(long, value_name = "B", default_value = "quick",
          value_parser = |s: &str| s.parse::<Budget>().map_err(crate::rule))]
    budget: Budget,
    /// runs trained at once (each uses one core)
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = crate::positive::<usize>,
          allow_hyphen_values = true)]
    jobs: usize,
    /// where runs and figures go (default: results for the quick budget, results/BUDGET for the
    /// others, so that no budget overwrites another's figures)
    #[arg(long = "results", value_name = "DIR")]
    results_dir: Option<PathBuf>,
    /// train and judge at most K training seeds per point (the first K of each): a big budget
    /// built in stages; a later call without it reuses the runs and adds the other seeds
    #[arg(long = "max-seeds", value_name = "K", value_parser = crate::positive::<usize>,
          allow_hyphen_values = true)]
    max_seeds: Option<usize>,
    /// override a configuration field of every run of the figures, read over the recipe and
    /// under the figures' own edits (repeatable; e.g. --set sac.hidden=[128,128]); use another
    /// --results folder for the figures it makes
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// write one self-contained command per missing run instead of training (run them with
    /// GNU parallel or as a Slurm array), then use --collect
    #[arg(long = "emit-jobs", value_name = "FILE")]
    emit: Option<PathBuf>,
    /// build the figure from finished run directories only (no training)
    #[arg(long)]
    collect: bool,
    /// first re-file the cached runs of DIR/runs under the keys this version gives their
    /// config.toml (after an upgrade that added settings whose defaults keep the old
    /// behaviour; not after physics changes); a run being trained is left where it is
    #[arg(long)]
    rekey: bool,
    /// keep each finished run's results (config.toml, summary.json, evals.csv,
    /// eval_trajectory.csv: a few KB, no checkpoints) in DIR/{key}, a folder to commit, and
    /// first take back from there the runs missing under DIR/runs: a figure bigger than one
    /// sitting on a machine whose run directories do not last is built over several
    /// (docs/figures.md)
    #[arg(long, value_name = "DIR")]
    carry: Option<PathBuf>,
}

pub fn figure_task(a: FigureArgs) -> TaskResult {
    run(&a.options, &[a.id], false)
}

pub fn reproduce_task(a: ReproduceArgs) -> TaskResult {
    if a.report_only {
        return write_report(&a.options, None);
    }
    if a.plan {
        return plan(&a.options);
    }
    run(&a.options, &FigureId::ALL, true)
}

/// `reproduce --plan`: what is missing and what it costs, before the spend.
fn plan(o: &Options) -> TaskResult {
    use aris_experiment::figures::plan::{PastCosts, SPEED_SOURCE, Speeds, plan};
    let figs = figures(o, &FigureId::ALL)?;
    let speeds = Speeds::read(&crate::root().join(SPEED_SOURCE)).map_err(Failure::runtime)?;
    let past = PastCosts::read(&o.results());
    let rows = plan(&figs, &o.results(), o.carry.as_deref(), &speeds, &past);
    println!("| figure | runs missing | costed from the seed tables | estimated core-hours |\n|---|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {} | {} | {:.2} |",
            r.figure, r.runs, r.from_tables, r.core_hours
        );
    }
    let (runs, tables, hours) = rows.iter().fold((0, 0, 0.0), |a, r| {
        (a.0 + r.runs, a.1 + r.from_tables, a.2 + r.core_hours)
    });
    println!("| all | {runs} | {tables} | {hours:.2} |");
    let trained: Vec<&str> = rows
        .iter()
        .filter(|r| r.runs > 0 && r.from_tables == r.runs)
        .map(|r| r.figure.as_str())
        .collect();
    if !trained.is_empty() {
        println!(
            "\n{}: every run missing here was trained before (the committed seed tables record it), so their \
             committed files hold these runs already; only rebuilding those figures trains them again.",
            trained.join(", ")
        );
    }
    println!(
        "\nA run the committed seed tables ({}/ID/ID_seeds.csv) record under the same key (the same \
         configuration, so the same update path and phase search) costs what it took then (a population's wall \
         time shared by its members; measured beside other work, so an upper bound); any other from \
         {SPEED_SOURCE} (one core per job; a member of a population of five at the quick networks, one run at \
         the paper's; the phase search scaled with the sub-surfaces and, linearly between M = 8 and 16, with the \
         antennas; evaluations during training not counted). The references are not counted. With J cores the \
         wall time is about core-hours / J.",
        o.results().display()
    );
    // The options that chose these runs, so that the printed lines emit and collect the same.
    let mut b = o.budget.name().to_string();
    if let Some(k) = o.max_seeds {
        b += &format!(" --max-seeds {k}");
    }
    if let Some(r) = &o.results_dir {
        b += &format!(" --results {}", r.display());
    }
    if let Some(c) = &o.carry {
        b += &format!(" --carry {}", c.display());
    }
    for set in &o.sets {
        b += &format!(" --set '{set}'");
    }
    println!(
        "\nThen (docs/cluster.md), from the checkout on a shared file system:\n\
         \x20 cargo build --release -p xtask                      # the binary every job line runs\n\
         \x20 cargo xtask reproduce --budget {b} --emit-jobs jobs.txt\n\
         \x20 parallel -j J < jobs.txt                             # one machine, J cores; or\n\
         \x20 python scripts/cluster.py ray jobs.txt --address auto  # a Ray cluster; or\n\
         \x20 mkdir -p results/jobs/logs && sbatch --array=1-$(grep -c . jobs.txt)%64 scripts/slurm/array.sh jobs.txt\n\
         \x20 cargo xtask reproduce --budget {b} --collect           # the figures and the report"
    );
    Ok(())
}

impl Options {
    /// The results folder: `--results`, or the budget's default.
    fn results(&self) -> PathBuf {
        self.results_dir.clone().unwrap_or_else(|| match self.budget {
            Budget::Quick => PathBuf::from("results"),
            b => PathBuf::from("results").join(b.name()),
        })
    }
}

/// The program a job line runs: this binary, by its path relative to the current directory
/// where it lies below it (`target/release/xtask` after `cargo xtask`), so the lines run from
/// the same directory on any machine sharing the checkout, without cargo (docs/cluster.md).
fn job_program() -> Result<PathBuf, Failure> {
    let exe = std::env::current_exe().map_err(|e| Failure::runtime(format!("cannot name this binary: {e}")))?;
    let here = std::env::current_dir().map_err(|e| Failure::runtime(format!("no current directory: {e}")))?;
    Ok(exe.strip_prefix(&here).map(PathBuf::from).unwrap_or(exe))
}

/// The report beside the results, and as docs/reproduction.md for the default folder.
fn write_report(o: &Options, wall: Option<f64>) -> TaskResult {
    let here = aris_experiment::report::reproduction(&o.results(), o.budget, "", wall);
    let mut targets = vec![(o.results().join("reproduction.md"), here)];
    if o.results() == std::path::Path::new("results") {
        let docs = aris_experiment::report::reproduction(&o.results(), o.budget, "../results/", wall);
        targets.push((crate::root().join("docs").join("reproduction.md"), docs));
    }
    for (path, text) in targets {
        aris_experiment::write_atomic(&path, text.as_bytes()).map_err(Failure::runtime)?;
        println!("report: {}", path.display());
    }
    Ok(())
}

/// The figures `ids` at the options' budget, each with at most `--max-seeds` seeds a point.
fn figures(o: &Options, ids: &[FigureId]) -> Result<Vec<Figure>, Failure> {
    ids.iter()
        .map(|&id| figure_on(id, o.budget, &o.sets).map(|f| o.max_seeds.map_or(f.clone(), |k| f.first_seeds(k))))
        .collect::<Result<Vec<Figure>, _>>()
        .map_err(Into::into)
}

fn run(o: &Options, ids: &[FigureId], report: bool) -> TaskResult {
    let figs = figures(o, ids)?;
    if o.rekey {
        let r = aris_experiment::figures::rekey_runs(&o.results()).map_err(Failure::runtime)?;
        eprintln!(
            "rekey: {} run(s) moved to their current key, {} already there",
            r.moved, r.kept
        );
        for s in &r.skipped {
            eprintln!("rekey: left {s}");
        }
    }
    if let Some(carry) = &o.carry {
        let c = aris_experiment::figures::carry_runs(&figs, &o.results(), carry, true)?;
        eprintln!(
            "carry: {} finished run(s) taken back from {} ({} of them first rebuilt there from the committed tables)",
            c.restored,
            carry.display(),
            c.recovered
        );
    }
    if let Some(file) = &o.emit {
        let n = emit_jobs(&figs, &o.results(), file, &job_program()?).map_err(Failure::runtime)?;
        println!(
            "wrote the job lines of {n} run(s) to {} (a point's seeds in one line)",
            file.display()
        );
        return Ok(());
    }
    let stop = crate::stop_on_ctrl_c("finishing the current episodes and checkpointing");
    let started = std::time::Instant::now();
    let built = build(o, &figs, &stop);
    if let Some(carry) = &o.carry {
        // Also after a stop or a failure: whatever finished is kept.
        let c = aris_experiment::figures::carry_runs(&figs, &o.results(), carry, false)?;
        eprintln!("carry: {} finished run(s) kept in {}", c.saved, carry.display());
    }
    built?;
    let wall = started.elapsed().as_secs_f64();
    eprintln!("done in {wall:.0} s");
    if report {
        write_report(o, Some(wall))?;
    }
    Ok(())
}

/// Trains, evaluates and plots each of `figs` in turn.
fn build(o: &Options, figs: &[Figure], stop: &std::sync::atomic::AtomicBool) -> TaskResult {
    let log = |m: &str| eprintln!("{m}");
    for f in figs {
        let r = run_figure(f, o.budget, &o.results(), o.jobs, o.collect, stop, &log).map_err(|e| {
            if stop.load(Ordering::SeqCst) {
                eprintln!("{e}");
                Failure::Interrupted
            } else {
                Failure::runtime(e)
            }
        })?;
        println!(
            "{}: {} ({} run(s) trained, {} reused), {}",
            f.id,
            r.csv.display(),
            r.trained,
            r.reused,
            r.png.display()
        );
    }
    Ok(())
}
