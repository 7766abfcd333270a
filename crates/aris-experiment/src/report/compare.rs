//! The generators that set one set of seeds against another (`kernel-compare`,
//! `update-compare`, `budget-compare`, [`super::generated`]): the same figure's seeds retrained
//! on another kernel path, on the other update path, or at another budget, each side's mean
//! with its 95% interval and the difference of the means with its interval.

use crate::error::ExpError;
use crate::figures::{FigureId, figure_csv, read_figure_csv, seeds_csv};
use crate::rows::{SeedRow, read_rows};
use std::path::{Path, PathBuf};

/// Where seeds of a committed figure retrained on another kernel path are committed:
/// `results/kernel-paths/{id}/{id}_seeds.csv`, rows of the figure's own seed table.
pub fn rerun_seeds_csv(results: &Path, id: FigureId) -> PathBuf {
    seeds_csv(&results.join("kernel-paths"), id)
}

/// The distinct items of `items`, in the order they first come.
fn distinct<T: PartialEq>(items: impl Iterator<Item = T>) -> Vec<T> {
    let mut out = Vec::new();
    for item in items {
        if !out.contains(&item) {
            out.push(item);
        }
    }
    out
}

/// The `kernel-compare` table: per series and point of the rerun, the committed seeds against
/// the same seeds retrained.
pub(super) fn kernel_compare(id: FigureId, results: &Path) -> Result<String, ExpError> {
    use crate::stats::{difference_interval, mean_interval};
    let committed: Vec<SeedRow> = read_rows(&seeds_csv(results, id))?;
    let rerun: Vec<SeedRow> = read_rows(&rerun_seeds_csv(results, id))?;
    let paths = |rows: &[&SeedRow]| distinct(rows.iter().map(|r| r.kernel_path.as_str())).join(", ");
    let cell = |v: &[f64]| {
        let i = mean_interval(v);
        if v.len() < 2 {
            format!("{:.1}", i.estimate)
        } else {
            format!("{:.1} [{:.1}, {:.1}]", i.estimate, i.low, i.high)
        }
    };
    let mut s = String::new();
    for (series, x) in distinct(rerun.iter().map(|r| (r.series.as_str(), r.x))) {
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
pub(super) fn update_compare(id: FigureId, results: &Path) -> Result<String, ExpError> {
    use crate::stats::{difference_interval, mean_interval};
    let autodiff: Vec<SeedRow> = read_rows(&rerun_seeds_csv(results, id))?;
    let fused: Vec<SeedRow> = read_rows(&fused_seeds_csv(results, id))?;
    let mut s = String::new();
    for (series, x) in distinct(fused.iter().map(|r| (r.series.as_str(), r.x))) {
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
            let paths = distinct(v.iter().map(|r| r.2.as_str()));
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
    // Each side's verdict with its comparisons' raw and Holm-adjusted p-values: the two
    // sides' families (every verdict-bearing comparison of their own folder's figures) need
    // not be of one size, so the raw p-values are what compares across them.
    // A claim that one side judges on another figure (the 0.98× target moves to fig6 once fig6
    // is built beside fig4a) keeps its row, with the figure that side judged it on.
    let side = |c: &super::Claim| {
        let v = c.verdict.map_or("—", |v| v.text());
        let on = if c.figure == id {
            String::new()
        } else {
            format!(", judged on {}", c.figure)
        };
        if c.comparisons.is_empty() {
            return format!("{v}{on}");
        }
        let ps: Vec<String> = c
            .comparisons
            .iter()
            .map(|k| {
                format!(
                    "{} / {}",
                    super::judge::p_text(k.test.p),
                    super::judge::p_text(k.p_adjusted)
                )
            })
            .collect();
        format!("{v} ({}){on}", ps.join("; "))
    };
    let (ca, cb) = (super::claims(a), super::claims(b));
    s += &format!(
        "\n| {id} claim | {na}: verdict (p / Holm p) | {nb}: verdict (p / Holm p) | agree |\n|---|---|---|---|\n"
    );
    for (x, y) in ca.iter().zip(&cb).filter(|(x, y)| x.figure == id || y.figure == id) {
        // `claims` lists every claim in one order, built or not, so the two sides pair by place.
        debug_assert_eq!(x.claim, y.claim, "the two budgets' claims pair by place");
        s += &format!(
            "| {} | {} | {} | {} |\n",
            x.claim,
            side(x),
            side(y),
            if x.verdict == y.verdict { "yes" } else { "**no**" }
        );
    }
    s += &format!(
        "\nHolm's families: {na} {} comparisons, {nb} {} (each side's verdict-bearing comparisons over \
         the figures built in its folder).\n",
        super::family_size(&ca),
        super::family_size(&cb)
    );
    Ok(s)
}
