//! The seed table of runs of one figure point trained elsewhere (another machine, other seeds),
//! to set beside the committed one: each finished run directory given, checked to hold a run
//! of the point's configuration (its seed aside), as a row of the figure's seed table, kernel
//! path included, written to `OUT/{id}/{id}_seeds.csv` (rows of other points already there
//! are kept). Nothing is trained or evaluated.
//!
//! ```text
//! cargo run --release -p aris-experiment --example rerun_seeds -- results/kernel-paths fig4a quick SAC-PER 0 RUN_DIR...
//! ```
//!
//! With OUT = `results/kernel-paths`, the `kernel-compare ID` block of docs/figures.md sets
//! them beside the committed seeds (`cargo xtask docs`).

use aris_experiment::figures::{FigureId, figure, seed_rows_of_runs, seeds_csv};
use aris_experiment::{Budget, ExpError, SeedRow, read_rows, write_rows};
use std::path::PathBuf;

fn main() -> Result<(), ExpError> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [out, id, budget, series, x, dirs @ ..] = args.as_slice() else {
        eprintln!("usage: rerun_seeds OUT ID BUDGET SERIES X RUN_DIR...");
        std::process::exit(2);
    };
    let id: FigureId = id.parse()?;
    let fig = figure(id, budget.parse::<Budget>()?)?;
    let x: f64 = x.parse().map_err(|_| ExpError::Invalid {
        field: "X".into(),
        value: x.clone(),
        rule: "must be a number".into(),
    })?;
    let dirs: Vec<PathBuf> = dirs.iter().map(PathBuf::from).collect();
    let new = seed_rows_of_runs(&fig, series, x, &dirs)?;
    let path = seeds_csv(&PathBuf::from(out), id);
    let mut rows: Vec<SeedRow> = if path.exists() { read_rows(&path)? } else { Vec::new() };
    rows.retain(|r| !(r.series == *series && r.x == x));
    rows.extend(new);
    std::fs::create_dir_all(path.parent().expect("a folder")).map_err(|e| ExpError::io(&path, e))?;
    write_rows(&path, &rows)?;
    eprintln!("{id}: {} row(s) -> {}", rows.len(), path.display());
    Ok(())
}
