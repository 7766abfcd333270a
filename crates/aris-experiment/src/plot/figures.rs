//! The figures' plots: a sweep (mean ± std against the swept value, a line per series), the
//! convergence bands of fig4a and the evaluation flights of fig12.

use super::*;

/// Series colours (matplotlib's tab10 order, then black and light blue), as 0xRRGGBB.
const PALETTE: [RGBColor; 12] = rgb([
    0x1f77b4, 0xd62728, 0x2ca02c, 0x9467bd, 0xff7f0e, 0x17becf, 0x8c564b, 0x7f7f7f, 0xbcbd22, 0xe377c2, 0x000000,
    0xaec7e8,
]);

const fn rgb<const N: usize>(hex: [u32; N]) -> [RGBColor; N] {
    let mut out = [RGBColor(0, 0, 0); N];
    let mut i = 0;
    while i < N {
        out[i] = RGBColor((hex[i] >> 16) as u8, (hex[i] >> 8) as u8, hex[i] as u8);
        i += 1;
    }
    out
}

/// A sweep figure: mean Σ sum-rate over training seeds against the swept value, one line per
/// series, error bars of the 95% interval over seeds, a cross on each infeasible
/// point.
pub fn sweep(rows: &[FigureRow], title: &str, x_label: &str, stem: &Path) -> Result<(), ExpError> {
    render!(stem, (1000, 700), draw_sweep(rows, title, x_label))
}

fn draw_sweep<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rows: &[FigureRow],
    title: &str,
    x_label: &str,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(e2s)?;
    let mut series: Vec<&str> = Vec::new();
    for r in rows {
        if !series.contains(&r.series.as_str()) {
            series.push(&r.series);
        }
    }
    let (x0, x1) = range(rows.iter().map(|r| r.x));
    let (y0, y1) = range(rows.iter().flat_map(|r| [r.ci_low, r.ci_high]));
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(x0..x1, y0.min(0.0)..y1)
        .map_err(e2s)?;
    mesh(&mut chart, x_label, "sum-rate (bit/s/Hz, Σ over the L slots)")?;
    for (k, name) in series.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        // References are drawn thinner than the learned schemes.
        let width = if name.ends_with("(reference)") { 1 } else { 3 };
        let mut pts: Vec<&FigureRow> = rows.iter().filter(|r| r.series == *name).collect();
        pts.sort_by(|a, b| a.x.total_cmp(&b.x));
        chart
            .draw_series(LineSeries::new(
                pts.iter().map(|r| (r.x, r.mean_sum_rate)),
                color.stroke_width(width),
            ))
            .map_err(e2s)?
            .label(*name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(width)));
        chart
            .draw_series(
                pts.iter()
                    .map(|r| ErrorBar::new_vertical(r.x, r.ci_low, r.mean_sum_rate, r.ci_high, color.filled(), 8)),
            )
            .map_err(e2s)?;
        // An infeasible point (its policy breaks a limit) is marked with a cross.
        chart
            .draw_series(
                pts.iter()
                    .filter(|r| !r.feasible)
                    .map(|r| Cross::new((r.x, r.mean_sum_rate), 9, color.stroke_width(2))),
            )
            .map_err(e2s)?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}

/// A convergence figure: per series, the interquartile mean over its seeds of the return
/// smoothed over the last 20 episodes, with its 95% bootstrap band (rliable's learning
/// curves; a series of one seed is its curve). The y-range follows the curves after their
/// first quarter, so an early dip (the paper MDP's) does not squeeze the rest: what lies below is
/// drawn on the bottom edge, as the caption says.
pub fn convergence(curves: &[(String, Vec<MetricsRow>)], title: &str, stem: &Path) -> Result<(), ExpError> {
    render!(stem, (1000, 700), draw_convergence(curves, title))
}

/// One series of a convergence figure: steps, IQM, band.
struct Band {
    name: String,
    points: Vec<(f64, f64, f64, f64)>,
}

/// The IQM curves with bands of `curves`, grouped by series (seeds in the order given), every
/// 5th episode.
fn bands(curves: &[(String, Vec<MetricsRow>)]) -> Vec<Band> {
    let mut names: Vec<&str> = Vec::new();
    for (n, _) in curves {
        if !names.contains(&n.as_str()) {
            names.push(n);
        }
    }
    names
        .into_iter()
        .map(|name| {
            let seeds: Vec<(Vec<f64>, Vec<f64>)> = curves
                .iter()
                .filter(|(n, _)| n == name)
                .map(|(_, rows)| {
                    let r: Vec<f64> = rows.iter().map(|m| m.episode_return).collect();
                    (rows.iter().map(|m| m.step as f64).collect(), smooth(&r, 20))
                })
                .collect();
            let len = seeds.iter().map(|s| s.1.len()).min().unwrap_or(0);
            let points = (0..len)
                .filter(|i| i % 5 == 4 || i + 1 == len)
                .map(|i| {
                    let at: Vec<f64> = seeds.iter().map(|s| s.1[i]).collect();
                    let band = crate::stats::bootstrap(&[&[&at]], |g| crate::stats::iqm(g[0]), 500, 0.95, i as u64);
                    (seeds[0].0[i], band.estimate, band.low, band.high)
                })
                .collect();
            Band {
                name: name.to_string(),
                points,
            }
        })
        .collect()
}

fn draw_convergence<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    curves: &[(String, Vec<MetricsRow>)],
    title: &str,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(e2s)?;
    let bands = bands(curves);
    let x1 = bands.iter().flat_map(|b| &b.points).map(|p| p.0).fold(1.0, f64::max);
    // The range of the curves after their first quarter of training; the early part is clipped.
    let late = |b: &Band| {
        b.points
            .iter()
            .filter(|p| p.0 >= 0.25 * x1)
            .copied()
            .collect::<Vec<_>>()
    };
    let (y0, y1) = range(bands.iter().flat_map(late).map(|p| p.1));
    let clipped = bands.iter().flat_map(|b| &b.points).any(|p| p.2 < y0 || p.3 > y1);
    let y_desc = if clipped {
        format!("episode return, last 20 episodes (IQM over seeds, 95% band; clipped below {y0:.0})")
    } else {
        "episode return, last 20 episodes (IQM over seeds, 95% band)".to_string()
    };
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0..x1, y0..y1)
        .map_err(e2s)?;
    mesh(&mut chart, "environment steps", &y_desc)?;
    let clip = |v: f64| v.clamp(y0, y1);
    for (k, b) in bands.iter().enumerate() {
        let color = PALETTE[k % PALETTE.len()];
        let mut outline: Vec<(f64, f64)> = b.points.iter().map(|p| (p.0, clip(p.3))).collect();
        outline.extend(b.points.iter().rev().map(|p| (p.0, clip(p.2))));
        chart
            .draw_series(std::iter::once(Polygon::new(outline, color.mix(0.15).filled())))
            .map_err(e2s)?;
        chart
            .draw_series(LineSeries::new(
                b.points.iter().map(|p| (p.0, clip(p.1))),
                color.stroke_width(2),
            ))
            .map_err(e2s)?
            .label(b.name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    Ok(())
}

/// One run's flight for [`flights`].
#[derive(Debug, Clone, PartialEq)]
pub struct Flight {
    /// The legend's label.
    pub series: String,
    /// The rows of its `eval_trajectory.csv`.
    pub slots: Vec<TrajectoryRow>,
    /// Its configuration (the scenario to draw).
    pub config: RunConfig,
}

/// A trajectory figure: the evaluation flights of several runs (rows of their
/// `eval_trajectory.csv`), one panel per scenario (user seed and height), one colour per run.
pub fn flights(runs: &[Flight], title: &str, stem: &Path) -> Result<(), ExpError> {
    let mut groups: Vec<(u64, u64)> = Vec::new();
    for Flight { config: c, .. } in runs {
        let g = (c.env.seeds.scenario, c.env.scenario.height_m.to_bits());
        if !groups.contains(&g) {
            groups.push(g);
        }
    }
    let cols = if groups.len() > 1 { 2 } else { 1 };
    let rows_n = groups.len().div_ceil(cols) as u32;
    let size = (900 * cols as u32, 900 * rows_n);
    render!(stem, size, draw_flights(runs, &groups, cols, title))
}

fn draw_flights<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    runs: &[Flight],
    groups: &[(u64, u64)],
    cols: usize,
    title: &str,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(e2s)?;
    let root = root.titled(title, ("sans-serif", 22)).map_err(e2s)?;
    let panels = root.split_evenly((groups.len().div_ceil(cols), cols));
    for (panel, g) in panels.iter().zip(groups) {
        let members: Vec<(usize, &Flight)> = runs
            .iter()
            .enumerate()
            .filter(|(_, f)| (f.config.env.seeds.scenario, f.config.env.scenario.height_m.to_bits()) == *g)
            .collect();
        let cfg = &members[0].1.config;
        let env = aris_env::ArisEnv::new(cfg.env.clone()).map_err(e2s)?;
        let caption = format!(
            "users of seed {}, H = {} m",
            cfg.env.seeds.scenario, cfg.env.scenario.height_m
        );
        let mut chart = region_chart(panel, &cfg.env, &caption, 17)?;
        for (
            k,
            Flight {
                series: name,
                slots,
                config: c,
            },
        ) in &members
        {
            let color = PALETTE[*k % PALETTE.len()];
            let n_aris = c.env.scheme.n_aris;
            for i in 1..=n_aris {
                let mut path: Vec<(f64, f64)> = c
                    .env
                    .scenario
                    .start_positions_m
                    .get(i - 1)
                    .map(|p| vec![(p[0], p[1])])
                    .unwrap_or_default();
                path.extend(slots.iter().filter(|r| r.aris == i).map(|r| (r.x_m, r.y_m)));
                let series = chart
                    .draw_series(LineSeries::new(path, color.stroke_width(3)))
                    .map_err(e2s)?;
                if i == 1 {
                    series
                        .label(name.as_str())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
                }
            }
        }
        let bs = cfg.env.scenario.bs_position_m;
        let users: Vec<(f64, f64)> = env.users().iter().map(|u| (u.x, u.y)).collect();
        scenario_markers(&mut chart, (bs[0], bs[1]), &users)?;
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    Ok(())
}
