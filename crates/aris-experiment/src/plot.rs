//! Plots of a run, each written as PNG and SVG: the learning curve (return and sum-rate
//! against steps, raw and smoothed) and the evaluation flight over the region. Text uses the
//! bundled DejaVu Sans, so no system font is needed.

use crate::config::RunConfig;
use crate::error::ExpError;
use crate::rows::{EvalPoint, FigureRow, MetricsRow, TrajectoryRow};
use aris_env::EnvConfig;
use aris_env::Trajectory;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

static FONT: std::sync::Once = std::sync::Once::new();

fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/DejaVuSans.ttf");
        // The bundled font parses; a failure would only lose the text, not the plot.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// The mean of the last `w` values at each point (fewer at the start).
pub fn smooth(values: &[f64], w: usize) -> Vec<f64> {
    let w = w.max(1);
    let mut out = Vec::with_capacity(values.len());
    let mut sum = 0.0;
    for (i, &v) in values.iter().enumerate() {
        sum += v;
        if i >= w {
            sum -= values[i - w];
        }
        out.push(sum / (i + 1).min(w) as f64);
    }
    out
}

/// Draws a figure into `{stem}.png` and `{stem}.svg`.
macro_rules! render {
    ($stem:expr, $size:expr, $draw:ident ( $($arg:expr),* )) => {{
        register_font();
        let stem: &Path = $stem;
        let png = stem.with_extension("png");
        let svg = stem.with_extension("svg");
        {
            let root = BitMapBackend::new(&png, $size).into_drawing_area();
            $draw(&root, $($arg),*).and_then(|_| root.present().map_err(|e| e.to_string()))
                .map_err(|e| ExpError::io(&png, e))?;
        }
        {
            let root = SVGBackend::new(&svg, $size).into_drawing_area();
            $draw(&root, $($arg),*).and_then(|_| root.present().map_err(|e| e.to_string()))
                .map_err(|e| ExpError::io(&svg, e))?;
        }
        Ok(())
    }};
}

fn e2s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Axes with labels, a grid and integer tick labels, as every plot has them.
fn mesh<'a, DB: DrawingBackend + 'a>(chart: &mut XyChart<'a, DB>, x_desc: &str, y_desc: &str) -> Result<(), String> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(e2s)
}

/// The legend box every plot uses.
fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut XyChart<'a, DB>,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(e2s)
}

/// `learning_curve.{png,svg}`: episode return and Σ sum-rate against environment steps, each
/// raw (light) and as the mean of the last 20 episodes (dark).
/// With periodic evaluations (`evals.csv`), their deterministic results are drawn as markers.
pub fn learning_curve(rows: &[MetricsRow], evals: &[EvalPoint], title: &str, stem: &Path) -> Result<(), ExpError> {
    render!(stem, (1000, 800), draw_learning_curve(rows, evals, title))
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-6 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

fn draw_learning_curve<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    rows: &[MetricsRow],
    evals: &[EvalPoint],
    title: &str,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(e2s)?;
    let root = root
        .titled(&format!("Learning curve — {title}"), ("sans-serif", 26))
        .map_err(e2s)?;
    let panels = root.split_evenly((2, 1));
    let steps: Vec<f64> = rows.iter().map(|r| r.step as f64).collect();
    let x_max = steps.last().copied().unwrap_or(1.0).max(1.0);
    // (axis label, per-episode values, periodic evaluations as (step, value)).
    type Panel<'a> = (&'a str, Vec<f64>, Vec<(f64, f64)>);
    let series: [Panel; 2] = [
        (
            "episode return",
            rows.iter().map(|r| r.episode_return).collect(),
            evals.iter().map(|e| (e.step as f64, e.mean_return)).collect(),
        ),
        (
            "sum-rate (bit/s/Hz, Σ over the L slots)",
            rows.iter().map(|r| r.sum_rate).collect(),
            evals.iter().map(|e| (e.step as f64, e.mean_sum_rate)).collect(),
        ),
    ];
    for (panel, (label, raw, points)) in panels.iter().zip(series) {
        let smoothed = smooth(&raw, 20);
        let (y0, y1) = range(raw.iter().copied().chain(points.iter().map(|p| p.1)));
        let mut chart = ChartBuilder::on(panel)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(0.0..x_max, y0..y1)
            .map_err(e2s)?;
        mesh(&mut chart, "environment steps", label)?;
        let light = RGBColor(120, 160, 220);
        let dark = RGBColor(20, 60, 160);
        chart
            .draw_series(LineSeries::new(
                steps.iter().copied().zip(raw.iter().copied()),
                light.stroke_width(1),
            ))
            .map_err(e2s)?
            .label("per episode")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], light.stroke_width(2)));
        chart
            .draw_series(LineSeries::new(
                steps.iter().copied().zip(smoothed),
                dark.stroke_width(3),
            ))
            .map_err(e2s)?
            .label("mean of the last 20 episodes")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], dark.stroke_width(3)));
        if !points.is_empty() {
            let orange = RGBColor(230, 120, 20);
            chart
                .draw_series(points.iter().map(|&p| Circle::new(p, 5, orange.filled())))
                .map_err(e2s)?
                .label("deterministic, selection seeds")
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, orange.filled()));
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    }
    Ok(())
}

/// `trajectory.{png,svg}`: the flight of each ARIS over the region (x-y, metres), coloured by
/// slot from blue (first) to red (last), with the BS, the users and the start points.
pub fn trajectory(t: &Trajectory, env: &EnvConfig, title: &str, stem: &Path) -> Result<(), ExpError> {
    render!(stem, (900, 900), draw_trajectory(t, env, title))
}

type XyChart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// A chart of the flight region (x-y, metres) with axes, grid and the region's boundary.
fn region_chart<'a, DB: DrawingBackend + 'a>(
    area: &DrawingArea<DB, Shift>,
    env: &EnvConfig,
    caption: &str,
    caption_size: u32,
) -> Result<XyChart<'a, DB>, String> {
    let s = &env.scenario;
    let (lo, hi) = (s.region_min_m, s.region_max_m);
    let pad = 0.04 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", caption_size))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(55)
        .build_cartesian_2d((lo[0] - pad)..(hi[0] + pad), (lo[1] - pad)..(hi[1] + pad))
        .map_err(e2s)?;
    mesh(&mut chart, "x (m)", "y (m)")?;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(lo[0], lo[1]), (hi[0], hi[1])],
            BLACK.stroke_width(1),
        )))
        .map_err(e2s)?;
    Ok(chart)
}

/// The base station (triangle) and the ground users (green crosses), with legend entries.
fn scenario_markers<'a, DB: DrawingBackend + 'a>(
    chart: &mut XyChart<'a, DB>,
    bs: (f64, f64),
    users: &[(f64, f64)],
) -> Result<(), String> {
    chart
        .draw_series(std::iter::once(TriangleMarker::new(bs, 12, BLACK.filled())))
        .map_err(e2s)?
        .label("base station")
        .legend(|(x, y)| TriangleMarker::new((x + 10, y), 8, BLACK.filled()));
    let green = RGBColor(0, 140, 60);
    chart
        .draw_series(users.iter().map(|&u| Cross::new(u, 7, green.stroke_width(3))))
        .map_err(e2s)?
        .label("ground users")
        .legend(move |(x, y)| Cross::new((x + 10, y), 6, green.stroke_width(3)));
    Ok(())
}

fn slot_color(slot: usize, slots: usize) -> HSLColor {
    let f = if slots > 1 {
        (slot - 1) as f64 / (slots - 1) as f64
    } else {
        0.0
    };
    HSLColor(0.66 * (1.0 - f), 0.85, 0.45)
}

fn draw_trajectory<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    t: &Trajectory,
    env: &EnvConfig,
    title: &str,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(e2s)?;
    let mut chart = region_chart(root, env, title, 20)?;
    let slots = t.slots.len();
    let n_aris = t.start_m.len();
    for i in 0..n_aris {
        let mut prev = (t.start_m[i].x, t.start_m[i].y);
        let mut segments = Vec::with_capacity(slots);
        for r in &t.slots {
            let p = (r.positions_m[i].x, r.positions_m[i].y);
            segments.push(PathElement::new(
                vec![prev, p],
                slot_color(r.slot, slots).stroke_width(3),
            ));
            prev = p;
        }
        let series = chart.draw_series(segments).map_err(e2s)?;
        if i == 0 {
            series
                .label(format!("flight, slot 1 (blue) to {slots} (red)"))
                .legend(move |(x, y)| {
                    PathElement::new(
                        vec![(x, y), (x + 20, y)],
                        slot_color(slots.max(2) / 2, slots.max(2)).stroke_width(3),
                    )
                });
        }
        chart
            .draw_series(t.slots.iter().map(|r| {
                Circle::new(
                    (r.positions_m[i].x, r.positions_m[i].y),
                    3,
                    slot_color(r.slot, slots).filled(),
                )
            }))
            .map_err(e2s)?;
    }
    chart
        .draw_series(
            t.start_m
                .iter()
                .map(|p| Rectangle::new([(p.x - 2.0, p.y - 2.0), (p.x + 2.0, p.y + 2.0)], BLACK.filled())),
        )
        .map_err(e2s)?
        .label("start")
        .legend(|(x, y)| Rectangle::new([(x + 5, y - 5), (x + 15, y + 5)], BLACK.filled()));
    let users: Vec<(f64, f64)> = t.users_m.iter().map(|u| (u.x, u.y)).collect();
    scenario_markers(&mut chart, (t.bs_m.x, t.bs_m.y), &users)?;
    legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    Ok(())
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothing_is_a_trailing_mean() {
        assert_eq!(smooth(&[1.0, 3.0, 5.0, 7.0], 2), vec![1.0, 2.0, 4.0, 6.0]);
        assert_eq!(smooth(&[2.0], 20), vec![2.0]);
    }
}
