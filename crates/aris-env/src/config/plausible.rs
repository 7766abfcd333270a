//! The documented physical range of every field (`PLAUSIBLE_RANGES`), and
//! `EnvConfig::check_plausible`.

use super::EnvConfig;
use super::validate::invalid;
use crate::error::ConfigError;

/// A documented physical range of one configuration field: what a quadrotor-borne RIS and its
/// base station can plausibly have. [`EnvConfig::validate`] only rejects values the model
/// cannot compute with; [`EnvConfig::check_plausible`] also rejects values that compute but
/// describe no real system (a 1000 kg quadrotor, a 1 MW base station), which are usually typos
/// or unit slips. docs/model.md lists the table.
#[derive(Debug, Clone, Copy)]
pub struct PlausibleRange {
    /// Dotted path of the field.
    pub field: &'static str,
    /// Smallest plausible value (inclusive).
    pub min: f64,
    /// Largest plausible value (inclusive).
    pub max: f64,
    /// Unit of the field, as its name gives it.
    pub unit: &'static str,
    /// Why these bounds.
    pub why: &'static str,
    get: fn(&EnvConfig) -> f64,
}

impl PlausibleRange {
    /// The field's value in `config`.
    pub fn value(&self, config: &EnvConfig) -> f64 {
        (self.get)(config)
    }
}

const fn range(
    field: &'static str,
    min: f64,
    max: f64,
    unit: &'static str,
    why: &'static str,
    get: fn(&EnvConfig) -> f64,
) -> PlausibleRange {
    PlausibleRange {
        field,
        min,
        max,
        unit,
        why,
        get,
    }
}

/// The physical ranges [`EnvConfig::check_plausible`] enforces (the paper's values and every
/// figure's sweep lie inside them).
pub const PLAUSIBLE_RANGES: &[PlausibleRange] = &[
    range(
        "uav.mass_kg",
        0.1,
        100.0,
        "kg",
        "small quadrotors to heavy-lift multirotors",
        |c| c.uav.mass_kg,
    ),
    range(
        "uav.gravity_mps2",
        9.7,
        9.9,
        "m/s²",
        "Earth's surface (9.78-9.83)",
        |c| c.uav.gravity_mps2,
    ),
    range(
        "uav.drag_x",
        0.0,
        10.0,
        "kg/m",
        "quadratic drag of a multirotor airframe",
        |c| c.uav.drag_x,
    ),
    range(
        "uav.drag_y",
        0.0,
        10.0,
        "kg/m",
        "quadratic drag of a multirotor airframe",
        |c| c.uav.drag_y,
    ),
    range(
        "uav.drag_z",
        0.0,
        10.0,
        "kg/m",
        "quadratic drag of a multirotor airframe",
        |c| c.uav.drag_z,
    ),
    range(
        "uav.max_speed_mps",
        0.1,
        100.0,
        "m/s",
        "multirotor flight speeds",
        |c| c.uav.max_speed_mps,
    ),
    range(
        "uav.max_accel_mps2",
        0.1,
        50.0,
        "m/s²",
        "multirotor horizontal accelerations (≤ 5 g)",
        |c| c.uav.max_accel_mps2,
    ),
    range(
        "uav.energy_budget_j",
        100.0,
        1.0e7,
        "J",
        "battery energy (1e7 J is 2.8 kWh)",
        |c| c.uav.energy_budget_j,
    ),
    range("scenario.height_m", 1.0, 1000.0, "m", "low-altitude UAV flight", |c| {
        c.scenario.height_m
    }),
    range(
        "scenario.flight_time_s",
        1.0,
        7200.0,
        "s",
        "multirotor endurance (≤ 2 h)",
        |c| c.scenario.flight_time_s,
    ),
    range(
        "scenario.region_max_m",
        1.0,
        1.0e4,
        "m",
        "the region's x side, region_max_m - region_min_m",
        |c| c.scenario.region_max_m[0] - c.scenario.region_min_m[0],
    ),
    range(
        "scenario.region_max_m",
        1.0,
        1.0e4,
        "m",
        "the region's y side, region_max_m - region_min_m",
        |c| c.scenario.region_max_m[1] - c.scenario.region_min_m[1],
    ),
    range(
        "channel.bs_power_w",
        0.0,
        1000.0,
        "W",
        "base-station transmit power",
        |c| c.channel.bs_power_w,
    ),
    range(
        "channel.noise_dbm",
        -200.0,
        -30.0,
        "dBm",
        "receiver noise power (thermal: -174 dBm/Hz)",
        |c| c.channel.noise_dbm,
    ),
    range(
        "channel.path_loss_1m_db",
        -100.0,
        0.0,
        "dB",
        "path gain at 1 m (a gain, not above 0 dB)",
        |c| c.channel.path_loss_1m_db,
    ),
    range(
        "channel.alpha_bs_ris",
        1.5,
        6.0,
        "",
        "path-loss exponents (free space: 2)",
        |c| c.channel.alpha_bs_ris,
    ),
    range(
        "channel.alpha_ris_gu",
        1.5,
        6.0,
        "",
        "path-loss exponents (free space: 2)",
        |c| c.channel.alpha_ris_gu,
    ),
    range(
        "channel.direct_path_loss_exponent",
        1.5,
        6.0,
        "",
        "path-loss exponents (free space: 2)",
        |c| c.channel.direct_path_loss_exponent,
    ),
];

impl EnvConfig {
    /// Errs naming the first field outside its documented physical range
    /// ([`PLAUSIBLE_RANGES`]). Not part of [`validate`](Self::validate): the environment runs
    /// any value it can compute with, and the command line calls this unless told
    /// `--allow-unphysical`.
    pub fn check_plausible(&self) -> Result<(), ConfigError> {
        for r in PLAUSIBLE_RANGES {
            let v = r.value(self);
            if !(r.min..=r.max).contains(&v) {
                let unit = if r.unit.is_empty() {
                    String::new()
                } else {
                    format!(" {}", r.unit)
                };
                return Err(invalid(
                    r.field,
                    v,
                    format!(
                        "lies outside the physical range [{}, {}]{unit} ({})",
                        r.min, r.max, r.why
                    ),
                ));
            }
        }
        Ok(())
    }
}
