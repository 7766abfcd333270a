//! Numbers the docs quote from results, generated from the committed files (the pattern of
//! rust-analyzer's `codegen --check`): a block
//!
//! ```text
//! <!-- generated: figure-table fig6 x=40 -->
//! ...
//! <!-- end generated -->
//! ```
//!
//! (the opening comment at the start of a line) in README.md or `docs/*.md` holds what its
//! generator writes from `results/`, and
//! `docs/reproduction.md` is the report of the committed figures. `cargo xtask docs`
//! rewrites them; [`stale`] (a test of the workspace, so CI) lists those that differ.
//!
//! Generators: `figure-table ID [x=V] [budget=B]`: the figure's rows (at x = V only; built at
//! budget B, under `results/B`, where B is not the quick budget of `results/`) as a table of
//! the series' mean sum-rate with its 95% interval over seeds, the seeds and feasibility;
//! `figure-seeds ID [x=V] [budget=B]`: each learned series' seeds (`{id}_seeds.csv`) with
//! their sum-rates and the range of their training wall times;
//! `kernel-compare ID [budget=B]`: per point of the seeds retrained elsewhere
//! (`results/[B/]kernel-paths/{id}/{id}_seeds.csv`), the committed seeds of the same numbers
//! against them, the committed point's every seed and the retrained seeds it lacks (each with
//! its mean, 95% interval and kernel paths), the differences of means with their 95% intervals
//! (none from a single seed), and how many seeds gave the same bits.
//! `update-compare ID [budget=B]`: per point trained on SAC's fused update path
//! (`results/[B/]update-paths/{id}/{id}_seeds.csv`), the seeds retrained on the autodiff path
//! (`kernel-paths`, above) against them, each with its mean and 95% interval, and the
//! difference of the means with its interval.
//! `arms-table FILE`: the arms of an ablation as `examples/compare_arms` wrote them
//! (`results/FILE`, its `--csv`): each arm's seeds, mean sum-rate with its 95% interval, worst
//! seed, infeasible seeds, ratio to the yardstick, difference to the first arm with its
//! interval, and wall time.
//! `budget-compare ID A B`: figure ID built at budget A against budget B (`results/[A/]ID`; A or
//! B may also name a variant of a budget built into its own folder, `long-w128`):
//! per learned series and point both have, each side's mean with its 95% interval, A − B with
//! its interval and p-value, then the figure's claims with each budget's verdict, and whether
//! they agree.
//! `csv-table FILE`: any CSV under `results/` as a markdown table, its header the columns
//! (the coverage test's `stats/coverage.csv`, the long budget's validation).
//! `tuning-table FILE`: a search of `cargo xtask tune` (`results/FILE`, its `tuning.csv`): each
//! candidate's overrides, mean return on the tuning seeds, feasibility, wall time, the chosen
//! one in bold.

use crate::budget::Budget;
use crate::error::ExpError;
use crate::figures::{FigureId, figure_csv, read_figure_csv, seeds_csv};
use crate::rows::{SeedRow, read_rows};
use std::path::{Path, PathBuf};

use super::compare::{budget_compare, kernel_compare, update_compare};
pub use super::compare::{fused_seeds_csv, rerun_seeds_csv};

const OPEN: &str = "<!-- generated: ";
const CLOSE: &str = "<!-- end generated -->";

/// The text of generator `spec` (the words after `generated:`) from the figures under
/// `results`.
pub fn generate(spec: &str, results: &Path) -> Result<String, ExpError> {
    let words: Vec<&str> = spec.split_whitespace().collect();
    let invalid = |rule: &str| ExpError::Invalid {
        field: "generated block".into(),
        value: spec.into(),
        rule: rule.into(),
    };
    if let ["arms-table", file] = words.as_slice() {
        return arms_table(&results.join(file));
    }
    if let ["tuning-table", file] = words.as_slice() {
        return tuning_table(&results.join(file));
    }
    if let ["csv-table", file] = words.as_slice() {
        return csv_table(&results.join(file));
    }
    if let ["budget-compare", id, a, b] = words.as_slice() {
        // A budget's results, or a variant of a budget's built into its own folder
        // (`long-w128`: the long budget with other `--set`s, under `results/long-w128`).
        let dir = |name: &str| -> Result<PathBuf, ExpError> {
            match name.parse::<Budget>() {
                Ok(Budget::Quick) => Ok(results.to_path_buf()),
                Ok(budget) => Ok(results.join(budget.name())),
                Err(e) => {
                    let variant = name.split_once('-').is_some_and(|(b, rest)| {
                        b.parse::<Budget>().is_ok()
                            && !rest.is_empty()
                            && rest.chars().all(|c| c.is_ascii_alphanumeric() || c == '-')
                    });
                    if variant && results.join(name).is_dir() {
                        Ok(results.join(name))
                    } else if variant {
                        Err(ExpError::Invalid {
                            field: "budget-compare".into(),
                            value: name.into(),
                            rule: format!(
                                "names a budget's variant, but {} is not a folder",
                                results.join(name).display()
                            ),
                        })
                    } else {
                        Err(e.into())
                    }
                }
            }
        };
        return budget_compare(id.parse()?, (a, &dir(a)?), (b, &dir(b)?));
    }
    let [generator, id, rest @ ..] = words.as_slice() else {
        return Err(invalid("takes a generator and a figure id"));
    };
    if !matches!(
        *generator,
        "figure-table" | "figure-seeds" | "kernel-compare" | "update-compare"
    ) {
        return Err(invalid(
            "unknown generator (known: figure-table, figure-seeds, kernel-compare, update-compare, arms-table, tuning-table, csv-table, budget-compare)",
        ));
    }
    let id: FigureId = id.parse()?;
    let (mut x, mut dir) = (None, results.to_path_buf());
    for word in rest {
        if let Some(v) = word.strip_prefix("x=") {
            if x.is_some() {
                return Err(invalid("takes `x=VALUE` at most once"));
            }
            x = Some(v.parse::<f64>().map_err(|_| invalid("takes `x=VALUE` with a number"))?);
        } else if let Some(b) = word.strip_prefix("budget=") {
            // The committed figures are the quick budget's, under `results/`; the others live
            // under `results/{budget}` (`--results results/paper`).
            let budget: Budget = b.parse()?;
            if budget != Budget::Quick {
                dir = results.join(budget.name());
            }
        } else {
            return Err(invalid("takes a figure id, then `x=VALUE` and `budget=NAME` at most"));
        }
    }
    if *generator == "kernel-compare" {
        if x.is_some() {
            return Err(invalid(
                "kernel-compare takes no `x=VALUE`: it compares every retrained point",
            ));
        }
        return kernel_compare(id, &dir);
    }
    if *generator == "update-compare" {
        if x.is_some() {
            return Err(invalid("update-compare takes no `x=VALUE`: it compares every point"));
        }
        return update_compare(id, &dir);
    }
    if *generator == "figure-table" {
        figure_table(id, &dir, x)
    } else {
        figure_seeds(id, &dir, x)
    }
}

/// A figure's rows (at `x`, or every point): series, point, mean with its interval, seeds,
/// feasibility.
fn figure_table(id: FigureId, dir: &Path, x: Option<f64>) -> Result<String, ExpError> {
    let rows = read_figure_csv(&figure_csv(dir, id))?;
    let mut s =
        format!("| {id} series | x | sum-rate (mean [95% interval]) | seeds | feasible |\n|---|---|---|---|---|\n");
    for r in rows.iter().filter(|r| x.is_none_or(|x| r.x == x)) {
        s += &format!(
            "| {} | {} | {} | {} | {} |\n",
            r.series,
            r.x,
            super::markdown::sum_rate_cell(r),
            r.seeds,
            super::markdown::feasible_cell(r)
        );
    }
    Ok(s)
}

/// One line per learned series and point: its seeds' sum-rates in seed order (an infeasible
/// seed marked), and the range of their training wall times.
fn figure_seeds(id: FigureId, dir: &Path, x: Option<f64>) -> Result<String, ExpError> {
    let mut rows: Vec<SeedRow> = read_rows(&seeds_csv(dir, id))?;
    rows.sort_by_key(|r| r.seed);
    let mut s = format!("| {id} series | x | best.ckpt sum-rate by seed | wall time (s) |\n|---|---|---|---|\n");
    // The figure's rows give the series and points in its order; a reference has no seeds.
    for point in read_figure_csv(&figure_csv(dir, id))?
        .iter()
        .filter(|r| x.is_none_or(|x| r.x == x))
    {
        let seeds: Vec<&SeedRow> = rows
            .iter()
            .filter(|r| r.series == point.series && r.x == point.x)
            .collect();
        if seeds.is_empty() {
            continue;
        }
        let values: Vec<String> = seeds
            .iter()
            .map(|r| {
                let mark = if r.feasible { "" } else { " (infeasible)" };
                format!("{}: {:.1}{mark}", r.seed, r.mean_sum_rate)
            })
            .collect();
        let (lo, hi) = seeds.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), r| {
            (lo.min(r.wall_time_s), hi.max(r.wall_time_s))
        });
        s += &format!(
            "| {} | {} | {} | {lo:.0}–{hi:.0} |\n",
            point.series,
            point.x,
            values.join(", ")
        );
    }
    Ok(s)
}

/// `text` with every generated block rewritten from `results`.
pub fn refresh(text: &str, results: &Path) -> Result<String, ExpError> {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    // A block opens at the start of a line (a mention of the syntax in prose is not one).
    let opening = |t: &str| {
        t.match_indices(OPEN)
            .map(|(i, _)| i)
            .find(|&i| i == 0 || t.as_bytes()[i - 1] == b'\n')
    };
    while let Some(start) = opening(rest) {
        let head_end = rest[start..]
            .find("-->")
            .map(|i| start + i + 3)
            .ok_or_else(|| ExpError::Invalid {
                field: "generated block".into(),
                value: rest[start..].lines().next().unwrap_or("").into(),
                rule: "its opening comment is not closed with -->".into(),
            })?;
        let spec = rest[start + OPEN.len()..head_end - 3].trim();
        let close = rest[head_end..]
            .find(CLOSE)
            .map(|i| head_end + i)
            .ok_or_else(|| ExpError::Invalid {
                field: "generated block".into(),
                value: spec.into(),
                rule: format!("has no `{CLOSE}`"),
            })?;
        out += &rest[..head_end];
        out += "\n";
        out += &generate(spec, results)?;
        rest = &rest[close..];
    }
    out += rest;
    Ok(out)
}

/// The report with its wall-time sentence (the one part that depends on the machine) left out.
fn without_wall_time(report: &str) -> String {
    let re_start = " Wall time of the generating call: ";
    match report.find(re_start) {
        Some(a) => {
            let end = report[a..]
                .find("scratch).")
                .map_or(report.len(), |i| a + i + "scratch).".len());
            format!("{}{}", &report[..a], &report[end..])
        }
        None => report.to_string(),
    }
}

/// The docs under `root` whose generated parts differ from what the committed results give:
/// each with its fresh text. `docs/reproduction.md` is compared without its wall-time
/// sentence.
pub fn stale(root: &Path) -> Result<Vec<(PathBuf, String)>, ExpError> {
    let results = root.join("results");
    let mut out = Vec::new();
    let mut docs = vec![root.join("README.md")];
    let mut md: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .map_err(|e| ExpError::io(&root.join("docs"), e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    md.sort();
    docs.extend(md);
    for path in docs {
        let text = std::fs::read_to_string(&path).map_err(|e| ExpError::io(&path, e))?;
        let fresh = if path.ends_with("docs/reproduction.md") {
            let report = super::reproduction(&results, report_budget(&text), "../results/", None);
            if without_wall_time(&text) == report {
                continue;
            }
            report
        } else {
            refresh(&text, &results)?
        };
        if fresh != text {
            out.push((path, fresh));
        }
    }
    Ok(out)
}

/// The budget a report names in its first paragraph (quick when it names none).
fn report_budget(text: &str) -> Budget {
    Budget::ALL
        .into_iter()
        .find(|b| text.contains(&format!("--budget {}`", b.name())))
        .unwrap_or(Budget::Quick)
}

/// The index of column `name` of the CSV at `path`, or an error naming the file and the column
/// that `table` needs.
fn column(path: &Path, header: &[String], name: &str, table: &str) -> Result<usize, ExpError> {
    header.iter().position(|h| h == name).ok_or_else(|| ExpError::Invalid {
        field: path.display().to_string(),
        value: name.into(),
        rule: format!("is a column {table} needs"),
    })
}

/// The table of `tuning-table FILE`: a `tuning.csv` as markdown.
fn tuning_table(path: &Path) -> Result<String, ExpError> {
    let (header, rows) = crate::rows::read_csv(path)?;
    let col = |name: &str| column(path, &header, name, "a tuning table");
    let (c, sets, mean, feasible, wall, chosen) = (
        col("candidate")?,
        col("sets")?,
        col("mean_return")?,
        col("feasible")?,
        col("wall_s")?,
        col("chosen")?,
    );
    let mut s = String::from(
        "| candidate | overrides | mean return (tuning seeds) | feasible | wall s |\n|---|---|---|---|---|\n",
    );
    for r in &rows {
        let b = if r[chosen] == "true" { "**" } else { "" };
        let o = if r[sets].is_empty() {
            "(the recipe)".to_string()
        } else {
            format!("`{}`", r[sets])
        };
        let f = if r[feasible] == "true" { "yes" } else { "no" };
        s += &format!("| {b}c{}{b} | {o} | {b}{}{b} | {f} | {} |\n", r[c], r[mean], r[wall]);
    }
    Ok(s)
}

/// The table of `csv-table FILE`: the CSV as it is, a row a line.
fn csv_table(path: &Path) -> Result<String, ExpError> {
    let (header, rows) = crate::rows::read_csv(path)?;
    let mut s = format!("| {} |\n|{}\n", header.join(" | "), "---|".repeat(header.len()));
    for r in &rows {
        s += &format!("| {} |\n", r.join(" | "));
    }
    Ok(s)
}

/// The table of `arms-table FILE`: a compare_arms CSV as markdown.
fn arms_table(path: &Path) -> Result<String, ExpError> {
    let (header, rows) = crate::rows::read_csv(path)?;
    let col = |name: &str| column(path, &header, name, "an arms table");
    let c: Vec<usize> = [
        "arm",
        "seeds",
        "mean",
        "low",
        "high",
        "worst",
        "infeasible",
        "ratio_to_ref",
        "diff_to_first",
        "diff_low",
        "diff_high",
        "wall_s",
    ]
    .iter()
    .map(|n| col(n))
    .collect::<Result<_, _>>()?;
    let mut s = String::from(
        "| arm | seeds | sum-rate (mean [95% interval]) | worst | infeasible | ÷ yardstick | − first arm [95% interval] | wall s |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in &rows {
        let diff = if r[c[8]] == "NaN" {
            String::new()
        } else {
            format!("{} [{}, {}]", r[c[8]], r[c[9]], r[c[10]])
        };
        s += &format!(
            "| {} | {} | {} [{}, {}] | {} | {} | {} | {diff} | {} |\n",
            r[c[0]], r[c[1]], r[c[2]], r[c[3]], r[c[4]], r[c[5]], r[c[6]], r[c[7]], r[c[11]]
        );
    }
    Ok(s)
}

#[cfg(test)]
mod tests;
