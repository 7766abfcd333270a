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
//! `budget-compare ID A B`: figure ID built at budget A against budget B (`results/[A/]ID`):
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
        let dir = |name: &str| -> Result<PathBuf, ExpError> {
            let budget: Budget = name.parse()?;
            Ok(if budget == Budget::Quick {
                results.to_path_buf()
            } else {
                results.join(budget.name())
            })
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

/// Where seeds of a committed figure retrained on another kernel path are committed:
/// `results/kernel-paths/{id}/{id}_seeds.csv`, rows of the figure's own seed table.
pub fn rerun_seeds_csv(results: &Path, id: FigureId) -> PathBuf {
    seeds_csv(&results.join("kernel-paths"), id)
}

/// The `kernel-compare` table: per series and point of the rerun, the committed seeds against
/// the same seeds retrained.
fn kernel_compare(id: FigureId, results: &Path) -> Result<String, ExpError> {
    use crate::stats::{difference_interval, mean_interval};
    let committed: Vec<SeedRow> = read_rows(&seeds_csv(results, id))?;
    let rerun: Vec<SeedRow> = read_rows(&rerun_seeds_csv(results, id))?;
    let paths = |rows: &[&SeedRow]| {
        let mut p: Vec<&str> = Vec::new();
        for r in rows {
            if !p.contains(&r.kernel_path.as_str()) {
                p.push(&r.kernel_path);
            }
        }
        p.join(", ")
    };
    let cell = |v: &[f64]| {
        let i = mean_interval(v);
        if v.len() < 2 {
            format!("{:.1}", i.estimate)
        } else {
            format!("{:.1} [{:.1}, {:.1}]", i.estimate, i.low, i.high)
        }
    };
    let mut s = String::new();
    let mut points: Vec<(&str, f64)> = Vec::new();
    for r in &rerun {
        if !points.contains(&(r.series.as_str(), r.x)) {
            points.push((&r.series, r.x));
        }
    }
    for (series, x) in points {
        let mut new: Vec<&SeedRow> = rerun.iter().filter(|r| r.series == series && r.x == x).collect();
        new.sort_by_key(|r| r.seed);
        let of_committed = |seed: u64| {
            committed
                .iter()
                .find(|c| c.series == series && c.x == x && c.seed == seed)
        };
        let (pairs, others): (Vec<&SeedRow>, Vec<&SeedRow>) = new.iter().partition(|n| of_committed(n.seed).is_some());
        if pairs.is_empty() {
            return Err(ExpError::Mismatch(format!(
                "{id}: {series} at x = {x}: no retrained seed is a committed one"
            )));
        }
        let old: Vec<&SeedRow> = pairs.iter().filter_map(|n| of_committed(n.seed)).collect();
        let rates = |rows: &[&SeedRow]| rows.iter().map(|r| r.mean_sum_rate).collect::<Vec<f64>>();
        let seed_list = |rows: &[&SeedRow]| rows.iter().map(|r| r.seed.to_string()).collect::<Vec<_>>().join(", ");
        let diff = |x: &[&SeedRow], y: &[&SeedRow]| {
            let d = difference_interval(&rates(x), &rates(y));
            if x.len() < 2 || y.len() < 2 {
                format!("{:+.1} (a single seed: no interval)", d.estimate)
            } else {
                format!("{:+.1} [{:+.1}, {:+.1}]", d.estimate, d.low, d.high)
            }
        };
        let mut every: Vec<&SeedRow> = committed.iter().filter(|c| c.series == series && c.x == x).collect();
        every.sort_by_key(|r| r.seed);
        let same = old
            .iter()
            .zip(&pairs)
            .filter(|(p, q)| p.mean_sum_rate.to_bits() == q.mean_sum_rate.to_bits())
            .count();
        s += &format!(
            "| {id} {series} at x = {x} | seeds | kernel path | sum-rate, mean [95% interval] |\n|---|---|---|---|\n"
        );
        let mut line = |what: &str, rows: &[&SeedRow]| {
            s += &format!(
                "| {what} | {} | {} | {} |\n",
                seed_list(rows),
                paths(rows),
                cell(&rates(rows))
            );
        };
        line("committed", &old);
        if every.len() > old.len() {
            line("committed, every seed", &every);
        }
        line("retrained, the same seeds", &pairs);
        if !others.is_empty() {
            line("retrained, other seeds", &others);
            line("retrained, all", &new);
        }
        s += &format!(
            "| the same seeds: retrained − committed ({same} of {} with the same bits) | | | {} |\n",
            pairs.len(),
            diff(&pairs, &old)
        );
        if !others.is_empty() {
            s += &format!(
                "| one path: other seeds − the same seeds | | | {} |\n",
                diff(&others, &pairs)
            );
            s += &format!("| all retrained − committed | | | {} |\n", diff(&new, &old));
        }
    }
    Ok(s)
}

/// Where seeds of a figure point trained on SAC's fused update path are committed:
/// `results/update-paths/{id}/{id}_seeds.csv`, rows of the figure's own seed table.
pub fn fused_seeds_csv(results: &Path, id: FigureId) -> PathBuf {
    seeds_csv(&results.join("update-paths"), id)
}

/// The `update-compare` table: per series and point trained on the fused update path, the
/// seeds retrained on the autodiff path on this kind of machine (`kernel-paths`) against them,
/// each with its mean and 95% interval, and the difference of the means.
fn update_compare(id: FigureId, results: &Path) -> Result<String, ExpError> {
    use crate::stats::{difference_interval, mean_interval};
    let autodiff: Vec<SeedRow> = read_rows(&rerun_seeds_csv(results, id))?;
    let fused: Vec<SeedRow> = read_rows(&fused_seeds_csv(results, id))?;
    let mut s = String::new();
    let mut points: Vec<(&str, f64)> = Vec::new();
    for r in &fused {
        if !points.contains(&(r.series.as_str(), r.x)) {
            points.push((&r.series, r.x));
        }
    }
    for (series, x) in points {
        let pick = |rows: &[SeedRow]| -> Vec<(u64, f64, String)> {
            let mut v: Vec<(u64, f64, String)> = rows
                .iter()
                .filter(|r| r.series == series && r.x == x)
                .map(|r| (r.seed, r.mean_sum_rate, r.kernel_path.clone()))
                .collect();
            v.sort_by_key(|r| r.0);
            v
        };
        let (a, f) = (pick(&autodiff), pick(&fused));
        if a.len() < 2 || f.len() < 2 {
            return Err(ExpError::Mismatch(format!(
                "{id}: {series} at x = {x}: fewer than two seeds on a path ({} autodiff, {} fused)",
                a.len(),
                f.len()
            )));
        }
        let rates = |v: &[(u64, f64, String)]| v.iter().map(|r| r.1).collect::<Vec<f64>>();
        s += &format!(
            "| {id} {series} at x = {x} | seeds | kernel path | sum-rate, mean [95% interval] |\n|---|---|---|---|\n"
        );
        for (what, v) in [("autodiff update", &a), ("fused update", &f)] {
            let i = mean_interval(&rates(v));
            let seeds: Vec<String> = v.iter().map(|r| r.0.to_string()).collect();
            let mut paths: Vec<&str> = Vec::new();
            for r in v.iter() {
                if !paths.contains(&r.2.as_str()) {
                    paths.push(&r.2);
                }
            }
            s += &format!(
                "| {what} | {} | {} | {:.1} [{:.1}, {:.1}] |\n",
                seeds.join(", "),
                paths.join(", "),
                i.estimate,
                i.low,
                i.high
            );
        }
        let d = difference_interval(&rates(&f), &rates(&a));
        s += &format!(
            "| fused − autodiff | | | {:+.1} [{:+.1}, {:+.1}] |\n",
            d.estimate, d.low, d.high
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

/// The tables of `budget-compare ID A B`.
pub(crate) fn budget_compare(id: FigureId, (na, a): (&str, &Path), (nb, b): (&str, &Path)) -> Result<String, ExpError> {
    use crate::stats::{difference, mean_interval};
    let (sa, sb): (Vec<SeedRow>, Vec<SeedRow>) = (read_rows(&seeds_csv(a, id))?, read_rows(&seeds_csv(b, id))?);
    let fmt = |i: &crate::stats::Interval| format!("{:.1} [{:.1}, {:.1}]", i.estimate, i.low, i.high);
    let mut s = format!(
        "| {id} series | x | {na}: sum-rate [95% interval] (seeds) | {nb}: sum-rate [95% interval] (seeds) | {na} − {nb} [95% interval] | p |\n|---|---|---|---|---|---|\n"
    );
    for point in read_figure_csv(&figure_csv(b, id))? {
        let pick = |rows: &[SeedRow]| -> Vec<f64> {
            rows.iter()
                .filter(|r| r.series == point.series && r.x == point.x)
                .map(|r| r.mean_sum_rate)
                .collect()
        };
        let (va, vb) = (pick(&sa), pick(&sb));
        if va.is_empty() || vb.is_empty() {
            continue;
        }
        let d = difference(&va, &vb, 0.0);
        s += &format!(
            "| {} | {} | {} ({}) | {} ({}) | {} | {} |\n",
            point.series,
            point.x,
            fmt(&mean_interval(&va)),
            va.len(),
            fmt(&mean_interval(&vb)),
            vb.len(),
            fmt(&d.effect),
            super::judge::p_text(d.p)
        );
    }
    let verdict = |v: Option<crate::stats::Verdict>| v.map_or("—", |v| v.text());
    let (ca, cb) = (super::claims(a), super::claims(b));
    s += &format!("\n| {id} claim | {na} | {nb} | agree |\n|---|---|---|---|\n");
    for (x, y) in ca.iter().zip(&cb).filter(|(x, _)| x.figure == id) {
        s += &format!(
            "| {} | {} | {} | {} |\n",
            x.claim,
            verdict(x.verdict),
            verdict(y.verdict),
            if x.verdict == y.verdict { "yes" } else { "**no**" }
        );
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
mod tests {
    use super::*;
    use crate::rows::{FigureRow, write_rows};

    #[test]
    fn an_arms_table_renders_the_compare_arms_csv_and_names_a_missing_column() {
        let dir = std::env::temp_dir().join(format!("aris-arms-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("ablation")).unwrap();
        std::fs::write(
            dir.join("ablation/a.csv"),
            "arm,seeds,mean,low,high,worst,infeasible,ratio_to_ref,diff_to_first,diff_low,diff_high,wall_s\n\
             base,15,1187.4,1134.6,1239.7,1032.7,0,0.9410,NaN,NaN,NaN,117\n\
             p20,15,1242.7,1201.5,1279.1,1062.9,0,0.9849,55.3,-10.0,119.4,135\n",
        )
        .unwrap();
        let t = refresh(
            "<!-- generated: arms-table ablation/a.csv -->\n<!-- end generated -->",
            &dir,
        )
        .unwrap();
        assert!(
            t.contains("| base | 15 | 1187.4 [1134.6, 1239.7] | 1032.7 | 0 | 0.9410 |  | 117 |"),
            "{t}"
        );
        assert!(
            t.contains("| p20 | 15 | 1242.7 [1201.5, 1279.1] | 1062.9 | 0 | 0.9849 | 55.3 [-10.0, 119.4] | 135 |"),
            "{t}"
        );
        std::fs::write(dir.join("ablation/b.csv"), "arm,seeds\nx,1\n").unwrap();
        let e = refresh(
            "<!-- generated: arms-table ablation/b.csv -->\n<!-- end generated -->",
            &dir,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("b.csv") && e.contains("mean"), "{e}");
        // A tuning.csv: the recipe named, the chosen candidate in bold.
        std::fs::write(
            dir.join("ablation/tuning.csv"),
            "candidate,sets,return_0,sum_rate_0,violations_0,mean_return,feasible,wall_s,chosen\n\
             0,\"\",1.0,1.0,0.00,1.00,true,10,false\n1,\"ppo.lr=0.0005 ppo.clip=0.2\",2.0,2.0,0.00,2.00,true,11,true\n",
        )
        .unwrap();
        let t = refresh(
            "<!-- generated: tuning-table ablation/tuning.csv -->\n<!-- end generated -->",
            &dir,
        )
        .unwrap();
        assert!(t.contains("| c0 | (the recipe) | 1.00 | yes | 10 |"), "{t}");
        assert!(
            t.contains("| **c1** | `ppo.lr=0.0005 ppo.clip=0.2` | **2.00** | yes | 11 |"),
            "{t}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn blocks_are_rewritten_from_the_results_and_the_rest_is_kept() {
        let dir = std::env::temp_dir().join(format!("aris-generated-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("fig6")).unwrap();
        let row = |x: f64, v: f64| FigureRow {
            figure: "fig6".into(),
            series: "hover (reference)".into(),
            x,
            mean_sum_rate: v,
            ci_low: v,
            ci_high: v,
            feasible: true,
            ..Default::default()
        };
        write_rows(&figure_csv(&dir, FigureId::Fig6), &[row(20.0, 500.0), row(40.0, 600.0)]).unwrap();
        let doc = "intro\n<!-- generated: figure-table fig6 x=40 -->\nstale 2286\n<!-- end generated -->\noutro\n";
        let fresh = refresh(doc, &dir).unwrap();
        assert_eq!(
            fresh,
            "intro\n<!-- generated: figure-table fig6 x=40 -->\n| fig6 series | x | sum-rate (mean [95% interval]) | \
             seeds | feasible |\n|---|---|---|---|---|\n| hover (reference) | 40 | 600.0 [600.0, 600.0] | 0 | yes |\n\
             <!-- end generated -->\noutro\n"
        );
        assert_eq!(refresh(&fresh, &dir).unwrap(), fresh, "a fresh text is a fixed point");
        // `budget=paper` reads the figure built under results/paper instead.
        std::fs::create_dir_all(dir.join("paper/fig6")).unwrap();
        write_rows(&figure_csv(&dir.join("paper"), FigureId::Fig6), &[row(40.0, 700.0)]).unwrap();
        let paper = refresh(
            "<!-- generated: figure-table fig6 x=40 budget=paper -->\n<!-- end generated -->",
            &dir,
        )
        .unwrap();
        assert!(paper.contains("| 40 | 700.0 [700.0, 700.0] |"), "{paper}");
        assert!(!paper.contains("600.0"), "{paper}");
        // `figure-seeds`: each series' seeds in seed order, an infeasible one marked.
        let seed = |seed: u64, v: f64, feasible: bool, wall: f64| SeedRow {
            figure: "fig6".into(),
            series: "SAC-PER".into(),
            x: 40.0,
            seed,
            mean_sum_rate: v,
            feasible,
            wall_time_s: wall,
            ..Default::default()
        };
        // The series come from the figure's rows, in its order; the reference has no seeds.
        let learned = FigureRow {
            series: "SAC-PER".into(),
            ..row(40.0, 700.0)
        };
        write_rows(
            &figure_csv(&dir.join("paper"), FigureId::Fig6),
            &[row(40.0, 700.0), learned],
        )
        .unwrap();
        write_rows(
            &seeds_csv(&dir.join("paper"), FigureId::Fig6),
            &[seed(2, 710.25, false, 1200.0), seed(1, 690.0, true, 1100.4)],
        )
        .unwrap();
        let seeds = refresh(
            "<!-- generated: figure-seeds fig6 budget=paper -->\n<!-- end generated -->",
            &dir,
        )
        .unwrap();
        assert!(
            seeds.contains("| SAC-PER | 40 | 1: 690.0, 2: 710.2 (infeasible) | 1100–1200 |"),
            "{seeds}"
        );
        assert!(!seeds.contains("hover"), "a reference has no seeds: {seeds}");
        for bad in ["budget=large", "x=forty", "x=40 x=20", "seeds=5"] {
            let doc = format!("<!-- generated: figure-table fig6 {bad} -->\n<!-- end generated -->");
            assert!(refresh(&doc, &dir).is_err(), "{bad} is refused");
        }
        assert!(refresh("<!-- generated: plot fig6 -->\n<!-- end generated -->", &dir).is_err());
        assert!(refresh("<!-- generated: figure-seeds -->\n<!-- end generated -->", &dir).is_err());
        assert!(refresh("<!-- generated: figure-table fig6 -->\nno end", &dir).is_err());
        let prose = "the `<!-- generated: ... -->` blocks";
        assert_eq!(
            refresh(prose, &dir).unwrap(),
            prose,
            "a mention in prose is not a block"
        );
        let with_wall = "Budget: quick (see x). Wall time of the generating call: 12 s on this machine (from scratch). \
                         Rest";
        assert_eq!(without_wall_time(with_wall), "Budget: quick (see x). Rest");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
