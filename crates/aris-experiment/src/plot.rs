//! Plots of a run, each written as PNG and SVG: the learning curve (return and sum-rate
//! against steps, raw and smoothed) and the evaluation flight over the region; the figures'
//! plots are in `plot/figures.rs`. Text uses the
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

// After `render!`, which it uses.
mod figures;
pub use figures::*;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothing_is_a_trailing_mean() {
        assert_eq!(smooth(&[1.0, 3.0, 5.0, 7.0], 2), vec![1.0, 2.0, 4.0, 6.0]);
        assert_eq!(smooth(&[2.0], 20), vec![2.0]);
    }
}
