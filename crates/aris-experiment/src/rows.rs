//! Every CSV the crate writes, as one serde row type each: `metrics.csv` ([`MetricsRow`]),
//! `evals.csv` ([`EvalPoint`]), `eval_trajectory.csv` ([`TrajectoryRow`]), a figure's CSV
//! ([`FigureRow`]) and a cached reference evaluation ([`ReferenceCacheRow`]).
//!
//! Rows are written and read with the `csv` crate: readers find columns by header name, so a
//! column order change is harmless, and a missing or renamed column is an error naming it and
//! the file. Floats are written by [`num`] (shortest round-trip digits, `1.0` for whole numbers,
//! `NaN` and `inf` as Rust spells them), so the files are stable across versions.

use crate::error::ExpError;
use crate::tables::write_atomic;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize, Serializer};
use std::path::Path;

/// Formats a float for CSV: full precision, `NaN` and `inf` spelled as Rust does.
pub(crate) fn num(x: f64) -> String {
    if x == x.trunc() && x.abs() < 1e15 {
        format!("{x:.1}")
    } else {
        format!("{x}")
    }
}

/// serde's hook for [`num`].
fn float<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&num(*x))
}

/// One row of `metrics.csv`: one training episode.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MetricsRow {
    /// Episodes finished (1 for the first).
    pub episode: u64,
    /// Environment steps at the end of the episode.
    pub step: u64,
    /// Return of the episode.
    #[serde(rename = "return", serialize_with = "float")]
    pub episode_return: f64,
    /// Mean return of the last 10 episodes.
    #[serde(serialize_with = "float")]
    pub ep_rew_mean: f64,
    /// Σ over the slots of the sum-rate, bit/s/Hz.
    #[serde(serialize_with = "float")]
    pub sum_rate: f64,
    /// Energy used by all ARIS, J.
    #[serde(serialize_with = "float")]
    pub energy_j: f64,
    /// Constraint violations in the episode.
    pub violations: u64,
    /// Last update's critic (PPO: value) loss.
    #[serde(serialize_with = "float")]
    pub critic_loss: f64,
    /// Last update's actor loss.
    #[serde(serialize_with = "float")]
    pub actor_loss: f64,
    /// SAC temperature α (0 for PPO and DDPG).
    #[serde(serialize_with = "float")]
    pub ent_coef: f64,
    /// SAC temperature loss.
    #[serde(serialize_with = "float")]
    pub ent_coef_loss: f64,
    /// Steps per second in the sitting so far.
    #[serde(serialize_with = "float")]
    pub fps: f64,
    /// Seconds of training so far, over all sittings.
    #[serde(serialize_with = "float")]
    pub wall_s: f64,
    /// Last update's mean critic estimate at the replayed state-action pairs (PPO: the value
    /// function's mean over the rollout); NaN in the rows of runs written before the column.
    #[serde(default = "nan", serialize_with = "float")]
    pub q_mean: f64,
    /// Last update's mean |δ| over the minibatch (PPO: |return − value|).
    #[serde(default = "nan", serialize_with = "float")]
    pub td_abs_mean: f64,
    /// Last update's largest |δ| over the minibatch.
    #[serde(default = "nan", serialize_with = "float")]
    pub td_abs_max: f64,
    /// λ of the region constraint after the episode (`reward.region_multiplier`; a resumed
    /// run starts from its last row's); NaN where the run charges P_1, and in the rows of runs
    /// written before the column.
    #[serde(default = "nan", serialize_with = "float")]
    pub region_multiplier: f64,
}

/// The value of a column that a file written before it lacks.
fn nan() -> f64 {
    f64::NAN
}

/// One row of `evals.csv`: a periodic deterministic evaluation on the selection seeds.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EvalPoint {
    /// Environment steps trained when evaluated.
    pub step: u64,
    /// Episodes trained.
    pub episode: u64,
    /// Mean return over the selection episodes (what `best.ckpt` maximizes, by default).
    #[serde(serialize_with = "float")]
    pub mean_return: f64,
    /// Mean Σ sum-rate, bit/s/Hz.
    #[serde(serialize_with = "float")]
    pub mean_sum_rate: f64,
    /// Its standard deviation.
    #[serde(serialize_with = "float")]
    pub std_sum_rate: f64,
    /// Mean violations per episode.
    #[serde(serialize_with = "float")]
    pub mean_violations: f64,
    /// Mean energy, J.
    #[serde(serialize_with = "float")]
    pub mean_energy_j: f64,
}

/// One row of `eval_trajectory.csv`: one ARIS in one slot of the recorded evaluation episode.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TrajectoryRow {
    /// Slot, 1..=L.
    pub slot: usize,
    /// ARIS, 1-based.
    pub aris: usize,
    /// Position, m.
    #[serde(serialize_with = "float")]
    pub x_m: f64,
    /// Position, m.
    #[serde(serialize_with = "float")]
    pub y_m: f64,
    /// Height, m.
    #[serde(serialize_with = "float")]
    pub z_m: f64,
    /// Velocity, m/s.
    #[serde(serialize_with = "float")]
    pub vx_mps: f64,
    /// Velocity, m/s.
    #[serde(serialize_with = "float")]
    pub vy_mps: f64,
    /// Roll, rad.
    #[serde(serialize_with = "float")]
    pub roll_rad: f64,
    /// Pitch, rad.
    #[serde(serialize_with = "float")]
    pub pitch_rad: f64,
    /// Yaw, rad.
    #[serde(serialize_with = "float")]
    pub yaw_rad: f64,
    /// Flight power, W.
    #[serde(serialize_with = "float")]
    pub flight_power_w: f64,
    /// Energy left, J.
    #[serde(serialize_with = "float")]
    pub energy_left_j: f64,
    /// The slot's sum-rate (over all ARIS), bit/s/Hz.
    #[serde(serialize_with = "float")]
    pub sum_rate_bps_hz: f64,
    /// The slot's reward.
    #[serde(serialize_with = "float")]
    pub reward: f64,
}

impl TrajectoryRow {
    /// The rows of a recorded episode, slot by slot, ARIS by ARIS.
    pub fn of(t: &aris_env::Trajectory) -> Vec<TrajectoryRow> {
        let mut rows = Vec::new();
        for r in &t.slots {
            for (i, p) in r.positions_m.iter().enumerate() {
                let (v, a) = (r.velocities_mps[i], r.attitudes[i]);
                rows.push(TrajectoryRow {
                    slot: r.slot,
                    aris: i + 1,
                    x_m: p.x,
                    y_m: p.y,
                    z_m: p.z,
                    vx_mps: v.x,
                    vy_mps: v.y,
                    roll_rad: a.roll,
                    pitch_rad: a.pitch,
                    yaw_rad: a.yaw,
                    flight_power_w: r.flight_power_w[i],
                    energy_left_j: r.energy_left_j[i],
                    sum_rate_bps_hz: r.terms.sum_rate,
                    reward: r.reward,
                });
            }
        }
        rows
    }
}

/// One row of a figure's CSV (`results/{id}/{id}.csv`): one series at one point, over its
/// training seeds (a reference: its one deterministic evaluation, `seeds` = 0). The seeds'
/// own rows are in the companion `{id}_seeds.csv` ([`SeedRow`]).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct FigureRow {
    /// Figure id.
    pub figure: String,
    /// Series.
    pub series: String,
    /// Swept value.
    #[serde(serialize_with = "float")]
    pub x: f64,
    /// Mean over the seeds of each seed's mean Σ sum-rate over the evaluation episodes,
    /// bit/s/Hz.
    #[serde(serialize_with = "float")]
    pub mean_sum_rate: f64,
    /// Lower bound of its 95% interval over seeds (`stats::mean_interval`; the mean
    /// itself for a reference).
    #[serde(serialize_with = "float")]
    pub ci_low: f64,
    /// Upper bound of the interval.
    #[serde(serialize_with = "float")]
    pub ci_high: f64,
    /// Training seeds (0 for a reference).
    pub seeds: usize,
    /// Whether every seed's evaluated policy is feasible (≤ 0.1 violations per episode and
    /// within the energy budget): only feasible points enter a verdict.
    pub feasible: bool,
    /// Seeds whose evaluated policy is feasible.
    pub feasible_seeds: usize,
    /// Evaluation episodes per seed.
    pub episodes: usize,
    /// Mean return over seeds.
    #[serde(serialize_with = "float")]
    pub mean_return: f64,
    /// Mean energy of all ARIS per episode over seeds, J.
    #[serde(serialize_with = "float")]
    pub mean_energy_j: f64,
    /// Mean violations per episode over seeds.
    #[serde(serialize_with = "float")]
    pub mean_violations: f64,
    /// Training steps per seed (0 for references).
    pub steps: u64,
    /// The first seed's run directory relative to the results folder, or the reference's name.
    pub source: String,
}

/// One training seed of a figure's point (`results/{id}/{id}_seeds.csv`): what its evaluated
/// policy gave, so anyone can recompute the figure's rows.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SeedRow {
    /// Figure id.
    pub figure: String,
    /// Series.
    pub series: String,
    /// Swept value.
    #[serde(serialize_with = "float")]
    pub x: f64,
    /// The training seed.
    pub seed: u64,
    /// Mean Σ sum-rate over the evaluation episodes, bit/s/Hz.
    #[serde(serialize_with = "float")]
    pub mean_sum_rate: f64,
    /// Its standard deviation over the episodes.
    #[serde(serialize_with = "float")]
    pub std_sum_rate: f64,
    /// Evaluation episodes.
    pub episodes: usize,
    /// Mean return.
    #[serde(serialize_with = "float")]
    pub mean_return: f64,
    /// Mean energy, J.
    #[serde(serialize_with = "float")]
    pub mean_energy_j: f64,
    /// Mean violations per episode.
    #[serde(serialize_with = "float")]
    pub mean_violations: f64,
    /// Whether the evaluated policy is feasible.
    pub feasible: bool,
    /// Training steps.
    pub steps: u64,
    /// Wall time of its training, seconds (all sittings; a population member: its population's).
    #[serde(serialize_with = "float")]
    pub wall_time_s: f64,
    /// The run directory relative to the results folder.
    pub source: String,
    /// The kernel path it trained on (its summary's `kernel_path`: `x86-64-v4`, `x86-64-v3`,
    /// several joined by `+`, or `unrecorded` for runs trained before runs recorded it).
    #[serde(default = "crate::run::unrecorded")]
    pub kernel_path: String,
}

/// One point of a training seed's learning curve (`results/{id}/{id}_curves.csv`, convergence
/// figures): the training episode return smoothed over the last 20 episodes, every 10th
/// episode and the last, so that the convergence claims are rebuilt from committed files.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CurveRow {
    /// Figure id.
    pub figure: String,
    /// Series.
    pub series: String,
    /// The training seed.
    pub seed: u64,
    /// Episodes finished.
    pub episode: u64,
    /// Environment steps.
    pub step: u64,
    /// Mean training-episode return of the last 20 episodes (`metrics.csv`'s
    /// `episode_return`, as the learner saw it).
    #[serde(serialize_with = "float")]
    pub smoothed_return: f64,
}

/// How many runs share each wall time, keyed by its bits: a population's members carry its wall
/// time bit for bit, so this is the size of the population a seed row's run trained in.
pub(crate) fn population_sizes(walls: impl IntoIterator<Item = f64>) -> std::collections::BTreeMap<u64, usize> {
    let mut members = std::collections::BTreeMap::new();
    for w in walls {
        *members.entry(w.to_bits()).or_default() += 1;
    }
    members
}

/// One periodic evaluation of a training seed of a figure's point (`results/{id}/{id}_evals.csv`):
/// its run's `evals.csv` row ([`EvalPoint`], on the selection seeds), keyed like [`SeedRow`], so
/// that the report can say of an infeasible seed whether any of its checkpoints was feasible.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SeedEvalRow {
    /// Figure id.
    pub figure: String,
    /// Series.
    pub series: String,
    /// Swept value.
    #[serde(serialize_with = "float")]
    pub x: f64,
    /// The training seed.
    pub seed: u64,
    /// Environment steps trained when evaluated.
    pub step: u64,
    /// Mean return over the selection episodes (what `best.ckpt` maximizes, by default).
    #[serde(serialize_with = "float")]
    pub mean_return: f64,
    /// Mean Σ sum-rate, bit/s/Hz.
    #[serde(serialize_with = "float")]
    pub mean_sum_rate: f64,
    /// Mean violations per episode.
    #[serde(serialize_with = "float")]
    pub mean_violations: f64,
    /// Mean energy of all ARIS per episode, J.
    #[serde(serialize_with = "float")]
    pub mean_energy_j: f64,
    /// Whether this checkpoint kept the limits on the selection seeds (the feasibility rule of
    /// the figures).
    pub feasible: bool,
}

/// The one row of a cached reference evaluation (`results/refs/{key}.csv`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub(crate) struct ReferenceCacheRow {
    /// The reference's id.
    pub reference: String,
    /// Evaluation episodes.
    pub episodes: usize,
    /// Mean Σ sum-rate, bit/s/Hz.
    #[serde(serialize_with = "float")]
    pub mean_sum_rate: f64,
    /// Its standard deviation.
    #[serde(serialize_with = "float")]
    pub std_sum_rate: f64,
    /// Mean return.
    #[serde(serialize_with = "float")]
    pub mean_return: f64,
    /// Mean energy, J.
    #[serde(serialize_with = "float")]
    pub mean_energy_j: f64,
    /// Mean violations per episode.
    #[serde(serialize_with = "float")]
    pub mean_violations: f64,
}

/// `rows` as CSV text with its header line, the field names serde gives the row type (the
/// header alone when `rows` is empty).
pub(crate) fn csv_text<T: Serialize + Default>(rows: &[T]) -> Result<String, ExpError> {
    let bad = |e: String| ExpError::Parse(format!("CSV: {e}"));
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).map_err(|e| bad(e.to_string()))?;
    }
    let mut text =
        String::from_utf8(w.into_inner().map_err(|e| bad(e.to_string()))?).map_err(|e| bad(e.to_string()))?;
    if rows.is_empty() {
        // The header line of a default row.
        text = csv_text(&[T::default()])?;
        text.truncate(text.find('\n').map_or(text.len(), |i| i + 1));
    }
    Ok(text)
}

/// Writes `rows` to `path` atomically, with the header.
pub fn write_rows<T: Serialize + Default>(path: &Path, rows: &[T]) -> Result<(), ExpError> {
    write_atomic(path, csv_text(rows)?.as_bytes())
}

/// One row as a CSV line without its newline (for appending to an open file).
pub(crate) fn csv_line<T: Serialize + Default>(row: &T) -> Result<String, ExpError> {
    let text = csv_text(std::slice::from_ref(row))?;
    Ok(text.lines().nth(1).unwrap_or_default().to_string())
}

/// Reads the rows of a CSV file by header name. A column the row type needs and the file
/// lacks, or a value that does not parse, is an error naming the file, the row and the column.
pub fn read_rows<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>, ExpError> {
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| ExpError::io(path, e))?;
    let header = r.headers().map_err(|e| ExpError::io(path, e))?.clone();
    r.deserialize()
        .enumerate()
        .map(|(i, row)| {
            row.map_err(|e| {
                let column = match e.kind() {
                    csv::ErrorKind::Deserialize { err, .. } => match err.field() {
                        Some(k) => format!(", column `{}`", header.get(k as usize).unwrap_or("?")),
                        None => String::new(),
                    },
                    _ => String::new(),
                };
                let what = match e.kind() {
                    csv::ErrorKind::Deserialize { err, .. } => err.kind().to_string(),
                    _ => e.to_string(),
                };
                ExpError::io(path, format!("row {}{column}: {what}", i + 1))
            })
        })
        .collect()
}

/// A CSV file as its header and rows of text fields (for files of any schema; the row
/// types above are read with [`read_rows`]).
pub fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>), ExpError> {
    let mut r = csv::ReaderBuilder::new()
        .from_path(path)
        .map_err(|e| ExpError::io(path, e))?;
    let header: Vec<String> = r
        .headers()
        .map_err(|e| ExpError::io(path, e))?
        .iter()
        .map(str::to_string)
        .collect();
    if header.is_empty() {
        return Err(ExpError::io(path, "empty CSV file"));
    }
    let rows = r
        .records()
        .map(|rec| {
            rec.map(|rec| rec.iter().map(str::to_string).collect())
                .map_err(|e| ExpError::io(path, e))
        })
        .collect::<Result<Vec<Vec<String>>, ExpError>>()?;
    Ok((header, rows))
}

#[cfg(test)]
mod tests;
