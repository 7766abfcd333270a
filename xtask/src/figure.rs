//! `cargo xtask figure` and `cargo xtask reproduce`: argument parsing around
//! `aris_experiment::figures`.

use aris_experiment::figures::{FigureBudget, FigureId, emit_jobs, figure, run_figure};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

pub const FIGURE_HELP: &str = "\
Usage: cargo xtask figure ID [--budget smoke|quick|paper] [--jobs N] [--results DIR]
                             [--emit-jobs FILE] [--collect] [--rekey]

Trains the runs figure ID needs (reusing finished runs of the same resolved configuration),
evaluates them and the references, and writes results/ID/ID.csv and results/ID/ID.png/.svg.
IDs: fig4a fig4b fig4c fig5 fig6 fig7a fig7b fig8 fig9 fig10 fig10b fig11 fig11b fig12.

  --budget B        smoke (tests) | quick (default: 30000 steps, 64x64) | paper (150K, 256x256)
  --jobs N          runs trained at once (default 1; each uses one core)
  --results DIR     where runs and figures go (default results/)
  --emit-jobs FILE  write one self-contained command per missing run instead of training
                    (run them with GNU parallel or as a Slurm array), then use --collect
  --collect         build the figure from finished run directories only (no training)
  --rekey           first re-file the cached runs of DIR/runs under the keys this version
                    gives their config.toml (after an upgrade that added settings whose
                    defaults keep the old behaviour; not after physics changes)";

struct Options {
    budget: FigureBudget,
    jobs: usize,
    results: PathBuf,
    emit: Option<PathBuf>,
    collect: bool,
    rekey: bool,
}

fn usage(e: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(2)
}

fn parse(args: &[String], ids: &mut Vec<String>) -> Result<Options, String> {
    let mut o = Options {
        budget: FigureBudget::Quick,
        jobs: 1,
        results: PathBuf::from("results"),
        emit: None,
        collect: false,
        rekey: false,
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().cloned().ok_or_else(|| format!("`{a}` needs a value"));
        match a.as_str() {
            "--budget" => o.budget = value()?.parse().map_err(|e: aris_experiment::ExpError| e.to_string())?,
            "--jobs" => {
                let v = value()?;
                o.jobs = match v.parse::<usize>() {
                    Ok(n) if n > 0 => n,
                    _ => return Err(format!("`--jobs` ({v}) must be a positive integer")),
                }
            }
            "--results" => o.results = PathBuf::from(value()?),
            "--emit-jobs" => o.emit = Some(PathBuf::from(value()?)),
            "--collect" => o.collect = true,
            "--rekey" => o.rekey = true,
            other if other.starts_with("--") => return Err(format!("unknown option `{other}`")),
            id => ids.push(id.to_string()),
        }
    }
    Ok(o)
}

fn stop_flag() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    let _ = ctrlc::set_handler(move || {
        if s.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!("\nCtrl-C: finishing the current episodes and checkpointing (again to quit now)");
    });
    stop
}

pub fn figure_task(args: &[String], all: bool) -> ExitCode {
    if args.iter().any(|a| a == "-h" || a == "--help") {
        println!("{FIGURE_HELP}");
        return ExitCode::SUCCESS;
    }
    let mut ids = Vec::new();
    let o = match parse(args, &mut ids) {
        Ok(o) => o,
        Err(e) => return usage(e),
    };
    if all {
        if !ids.is_empty() {
            return usage("`reproduce` takes no figure ids (it makes all of them)");
        }
        ids = FigureId::ALL.iter().map(|id| id.to_string()).collect();
    } else if ids.len() != 1 {
        return usage("`figure` takes one figure id (see cargo xtask figure --help)");
    }
    let mut figs = Vec::new();
    for id in &ids {
        match id.parse().and_then(|id| figure(id, o.budget)) {
            Ok(f) => figs.push(f),
            Err(e) => return usage(e),
        }
    }
    if o.rekey {
        match aris_experiment::figures::rekey_runs(&o.results) {
            Ok(r) => {
                eprintln!(
                    "rekey: {} run(s) moved to their current key, {} already there",
                    r.moved, r.kept
                );
                for s in &r.skipped {
                    eprintln!("rekey: left {s}");
                }
            }
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    if let Some(file) = &o.emit {
        return match emit_jobs(&figs, &o.results, file) {
            Ok(n) => {
                println!("wrote {n} job line(s) to {}", file.display());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        };
    }
    let stop = stop_flag();
    let started = std::time::Instant::now();
    let log = |m: &str| eprintln!("{m}");
    for f in &figs {
        match run_figure(f, o.budget, &o.results, o.jobs, o.collect, &stop, &log) {
            Ok(r) => println!(
                "{}: {} ({} run(s) trained, {} reused), {}",
                f.id,
                r.csv.display(),
                r.trained,
                r.reused,
                r.png.display()
            ),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    let wall = started.elapsed().as_secs_f64();
    eprintln!("done in {wall:.0} s");
    if all {
        // The report beside the results, and as docs/reproduction.md for the default folder.
        let here = aris_experiment::figures::report(&o.results, o.budget, "", Some(wall));
        let mut targets = vec![(o.results.join("reproduction.md"), here)];
        if o.results == std::path::Path::new("results") {
            let docs = aris_experiment::figures::report(&o.results, o.budget, "../results/", Some(wall));
            targets.push((crate::root().join("docs").join("reproduction.md"), docs));
        }
        for (path, text) in targets {
            if let Err(e) = aris_experiment::write_atomic(&path, text.as_bytes()) {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
            println!("report: {}", path.display());
        }
    }
    ExitCode::SUCCESS
}
