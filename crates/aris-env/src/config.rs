//! The environment's configuration: every parameter of the paper's scenario, the reward
//! penalties, the scheme and the seeds. `Default` is the paper (Table II, Section V-A); a TOML
//! file (feature `serde`) overrides any subset. [`EnvConfig::validate`] checks everything once.

use crate::error::ConfigError;
use crate::scheme::Scheme;
use aris_channel::{ChannelParams, DirectLink};
use aris_dynamics::{Airframe, AttitudeLimits, Region, SlotDynamics, Vec2, Vec3};
use aris_energy::{MotorParams, PowerModel};
use std::f64::consts::{FRAC_PI_4, PI};

/// The whole configuration.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct EnvConfig {
    /// Geometry, arrays, time.
    pub scenario: ScenarioConfig,
    /// Airframe, motor, attitude limits, speed/acceleration limits, energy budget.
    pub uav: UavConfig,
    /// Propagation, RIS pattern, BS power and noise.
    pub channel: ChannelConfig,
    /// Penalties of the reward (35).
    pub reward: RewardConfig,
    /// Scheme, number of ARIS, separation, position uncertainty.
    pub scheme: SchemeConfig,
    /// Seeds.
    pub seeds: SeedConfig,
    /// How the agent's actions reach the physics and what it observes: the paper's MDP by
    /// default; the departures of `configs/aris.toml` (docs/model.md).
    pub mdp: MdpConfig,
}

/// Geometry, arrays and time (Table II).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ScenarioConfig {
    /// K, ground users (single antenna). K <= M.
    pub k_users: usize,
    /// M, BS antennas.
    pub m_antennas: usize,
    /// N, RIS elements.
    pub n_elements: usize,
    /// Ñ, elements per sub-surface; N must be a multiple of Ñ.
    pub elements_per_subsurface: usize,
    /// T, flight time, seconds.
    pub flight_time_s: f64,
    /// L, time slots per episode (δ = T/L).
    pub slots: usize,
    /// H, flight height, metres.
    pub height_m: f64,
    /// q_B, BS position (x, y, z), metres.
    pub bs_position_m: [f64; 3],
    /// q[0] of each ARIS (x, y), metres; at least one entry per ARIS (ARIS i starts at entry i).
    pub start_positions_m: Vec<[f64; 2]>,
    /// q_l, lower-left corner of the region, metres.
    pub region_min_m: [f64; 2],
    /// q_r, upper-right corner of the region, metres.
    pub region_max_m: [f64; 2],
    /// Ground-user positions (x, y), metres. Empty: drawn uniformly in the region from the
    /// scenario seed (the paper's setting).
    pub user_positions_m: Vec<[f64; 2]>,
}

impl Default for ScenarioConfig {
    fn default() -> Self {
        Self {
            k_users: 8,
            m_antennas: 8,
            n_elements: 40,
            elements_per_subsurface: 10,
            flight_time_s: 30.0,
            slots: 60,
            height_m: 100.0,
            bs_position_m: [100.0, 100.0, 10.0],
            start_positions_m: vec![[20.0, 20.0], [20.0, 130.0]],
            region_min_m: [0.0, 0.0],
            region_max_m: [150.0, 150.0],
            user_positions_m: Vec::new(),
        }
    }
}

/// Airframe, motor and flight limits (Table II).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct UavConfig {
    /// m, kilograms.
    pub mass_kg: f64,
    /// g, m/s².
    pub gravity_mps2: f64,
    /// C_dx, kg/m.
    pub drag_x: f64,
    /// C_dy, kg/m.
    pub drag_y: f64,
    /// C_dz, kg/m.
    pub drag_z: f64,
    /// C_t, N·s².
    pub thrust_coefficient: f64,
    /// C_m, N·m·s².
    pub torque_coefficient: f64,
    /// I_0, amperes.
    pub no_load_current_a: f64,
    /// U_0, volts.
    pub no_load_voltage_v: f64,
    /// R_0, ohms.
    pub resistance_ohm: f64,
    /// K_v, rpm per volt.
    pub kv_rpm_per_v: f64,
    /// φ_max, radians.
    pub max_roll_rad: f64,
    /// θ_max, radians.
    pub max_pitch_rad: f64,
    /// Δφ_max per slot, radians.
    pub max_delta_roll_rad: f64,
    /// Δθ_max per slot, radians.
    pub max_delta_pitch_rad: f64,
    /// Δψ_max per slot, radians.
    pub max_delta_yaw_rad: f64,
    /// v_max, m/s (penalty P_2 above it).
    pub max_speed_mps: f64,
    /// a_max, m/s² (penalty P_3 above it).
    pub max_accel_mps2: f64,
    /// E_max, joules, per ARIS.
    pub energy_budget_j: f64,
}

impl Default for UavConfig {
    fn default() -> Self {
        let a = Airframe::default();
        let m = MotorParams::default();
        Self {
            mass_kg: a.mass_kg,
            gravity_mps2: a.gravity_mps2,
            drag_x: a.drag_x,
            drag_y: a.drag_y,
            drag_z: a.drag_z,
            thrust_coefficient: m.thrust_coefficient,
            torque_coefficient: m.torque_coefficient,
            no_load_current_a: m.no_load_current_a,
            no_load_voltage_v: m.no_load_voltage_v,
            resistance_ohm: m.resistance_ohm,
            kv_rpm_per_v: m.kv_rpm_per_v,
            max_roll_rad: FRAC_PI_4,
            max_pitch_rad: FRAC_PI_4,
            max_delta_roll_rad: PI / 12.0,
            max_delta_pitch_rad: PI / 12.0,
            max_delta_yaw_rad: PI / 12.0,
            max_speed_mps: 15.0,
            max_accel_mps2: 5.0,
            energy_budget_j: 9000.0,
        }
    }
}

/// The optional direct BS-user link, as written in the config.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum DirectLinkKind {
    /// No direct link (default).
    #[default]
    Blocked,
    /// Rayleigh fading with `direct_path_loss_exponent` and `direct_extra_loss_db`.
    Rayleigh,
}

/// Propagation, RIS pattern, power and noise.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ChannelConfig {
    /// P_max, BS transmit power, watts.
    pub bs_power_w: f64,
    /// σ², noise power, dBm (*assumption*: -90).
    pub noise_dbm: f64,
    /// ρ_0, path loss at 1 m, dB (*assumption*: -30).
    pub path_loss_1m_db: f64,
    /// α_1, BS-RIS path-loss exponent.
    pub alpha_bs_ris: f64,
    /// α_2, RIS-user path-loss exponent.
    pub alpha_ris_gu: f64,
    /// K_1, BS-RIS Rician factor (linear).
    pub rician_bs_ris: f64,
    /// K_2, RIS-user Rician factor (linear).
    pub rician_ris_gu: f64,
    /// z, Lambertian exponent (*assumption*: 1).
    pub lambert_z: f64,
    /// D_m, maximum directivity; absent means 2(z + 1).
    pub max_directivity: Option<f64>,
    /// κ_min, coverage threshold.
    pub kappa_min: f64,
    /// The direct BS-user link.
    pub direct_link: DirectLinkKind,
    /// Path-loss exponent of the direct link (when `rayleigh`).
    pub direct_path_loss_exponent: f64,
    /// Extra blockage loss of the direct link, dB (when `rayleigh`).
    pub direct_extra_loss_db: f64,
}

impl Default for ChannelConfig {
    fn default() -> Self {
        let p = ChannelParams::default();
        Self {
            bs_power_w: 20.0,
            noise_dbm: -90.0,
            path_loss_1m_db: p.path_loss_1m_db,
            alpha_bs_ris: p.alpha_bs_ris,
            alpha_ris_gu: p.alpha_ris_gu,
            rician_bs_ris: p.rician_bs_ris,
            rician_ris_gu: p.rician_ris_gu,
            lambert_z: p.lambert_z,
            max_directivity: None,
            kappa_min: p.kappa_min,
            direct_link: DirectLinkKind::Blocked,
            direct_path_loss_exponent: 3.5,
            direct_extra_loss_db: 20.0,
        }
    }
}

/// Reward penalties of (35) (*assumption*: the paper leaves them to tuning).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct RewardConfig {
    /// P_1, for leaving the region (per ARIS).
    pub penalty_region: f64,
    /// P_2, for ‖v‖ > v_max (per ARIS).
    pub penalty_speed: f64,
    /// P_3, for ‖a‖ > a_max (per ARIS).
    pub penalty_accel: f64,
    /// ω, per joule of overdraft: the reward adds ω·E_rem while E_rem < 0 before the last slot.
    pub energy_weight_per_j: f64,
    /// P_4, per pair of ARIS closer than d_min.
    pub penalty_separation: f64,
    /// Rate scale of the observation: R_cum is reported as R_cum / (L · scale), bits/s/Hz.
    pub rate_scale_bps_hz: f64,
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self {
            penalty_region: 20.0,
            penalty_speed: 10.0,
            penalty_accel: 10.0,
            energy_weight_per_j: 0.1,
            penalty_separation: 20.0,
            rate_scale_bps_hz: 30.0,
        }
    }
}

/// The scheme and the multi-ARIS and robustness settings (spec section 10).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct SchemeConfig {
    /// Which scheme.
    pub name: Scheme,
    /// I, number of ARIS.
    pub n_aris: usize,
    /// d_min, metres (penalty P_4 below it; *assumption*: 10).
    pub min_separation_m: f64,
    /// ε_0, standard deviation of the position error per axis, metres (0: none).
    pub position_error_std_m: f64,
    /// Where the fixed RIS hovers (x, y), metres.
    pub fixed_position_m: [f64; 2],
}

impl Default for SchemeConfig {
    fn default() -> Self {
        Self {
            name: Scheme::Proposed,
            n_aris: 1,
            min_separation_m: 10.0,
            position_error_std_m: 0.0,
            fixed_position_m: [60.0, 60.0],
        }
    }
}

/// Seeds: the scenario seed fixes the users, the episode seed the fading of the first episode.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct SeedConfig {
    /// Fixes the ground-user positions.
    pub scenario: u64,
    /// Seeds the episode stream (fading, random phases, position errors) when `reset` is
    /// called without a seed for the first time.
    pub episode: u64,
}

impl Default for SeedConfig {
    fn default() -> Self {
        Self {
            scenario: 2019,
            episode: 0,
        }
    }
}

/// How the attitude change of an action is made safe before the slot is flown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum ActionLayer {
    /// The paper: the change is clipped per slot (30g) and the attitude clamped (30e, 30f);
    /// speed and acceleration beyond their limits are penalized (P_2, P_3).
    #[default]
    Paper,
    /// In addition, the change is projected so that the slot keeps ‖a‖ <= a_max and
    /// ‖v‖ <= v_max where that is reachable (`aris_dynamics::SlotDynamics::safe_change`).
    Safe,
}

/// What the attitude part of an action means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum AttitudeAction {
    /// The paper: the change ΔΦ = a ⊙ ΔΦ_max (36).
    #[default]
    Change,
    /// The attitude to head for: roll a₀ φ_max, pitch a₁ θ_max, yaw π a₂; the slot moves
    /// towards it by at most ΔΦ_max (30g). The position is then a second integral of the action
    /// rather than a third.
    Absolute,
}

/// What entry 9 of the observation reports about energy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum EnergyObservation {
    /// The paper's state: E_rem / E_max.
    #[default]
    Remaining,
    /// The energy left beyond what hovering level to the end of the episode needs,
    /// (E_rem − P_hover · t_left) / (E_max − P_hover · T): 1 at the start, 0 when only hovering
    /// is still affordable, negative when even that overdraws.
    Margin,
}

/// The phase design: how each slot's RIS phases are chosen, an axis orthogonal to the scheme
/// (which physics the RIS sees and whether it flies). Every design but `learned` takes the
/// phases out of the action.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum PhaseDesign {
    /// The paper's MDP: the action carries the N̄ phases, chosen without channel state (the
    /// observation holds none).
    #[default]
    #[cfg_attr(feature = "serde", serde(alias = "action"))]
    Learned,
    /// Every sub-surface keeps one phase, π (action 0's): the design without channel state
    /// (flight alone, as go-to-best with fixed phases flies).
    Fixed,
    /// Phases uniform in [0, 2π) each slot (the paper's "random phase" baseline).
    Random,
    /// Each slot's phases searched on the slot's realized channel ([`crate::PhaseSearch`]),
    /// as zero forcing chooses W from it: the hybrid scheme.
    Optimized,
}

impl PhaseDesign {
    /// Every design.
    pub const ALL: [PhaseDesign; 4] = [
        PhaseDesign::Learned,
        PhaseDesign::Fixed,
        PhaseDesign::Random,
        PhaseDesign::Optimized,
    ];

    /// The name in configuration files (`mdp.phases`) and series labels.
    pub const fn name(self) -> &'static str {
        match self {
            PhaseDesign::Learned => "learned",
            PhaseDesign::Fixed => "fixed",
            PhaseDesign::Random => "random",
            PhaseDesign::Optimized => "optimized",
        }
    }

    /// Whether the action carries the phases.
    pub const fn in_action(self) -> bool {
        matches!(self, PhaseDesign::Learned)
    }
}

impl std::fmt::Display for PhaseDesign {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The MDP's departures from the paper, each off by default (docs/model.md lists them with
/// their measured effect).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct MdpConfig {
    /// What the attitude entries of an action mean.
    pub attitude_action: AttitudeAction,
    /// How attitude changes are made safe.
    pub action_layer: ActionLayer,
    /// Fraction of a_max and v_max the safe layer keeps clear (it aims at (1 − margin) a_max).
    pub safety_margin: f64,
    /// The safe layer also keeps the region (it brakes before a boundary instead of flying
    /// into it, where P_1 applies and the velocity normal to it is zeroed).
    pub keep_region: bool,
    /// The energy entry of the observation.
    pub energy_observation: EnergyObservation,
    /// Keep the energy budget: when the slot's attitude would leave less energy than hovering
    /// level to the end needs (plus levelling out from that tilt), the roll and pitch head for
    /// level instead (yaw unchanged).
    pub energy_guard: bool,
    /// The phase design.
    pub phases: PhaseDesign,
    /// κ of the potential-based shaping (Ng et al., 1999) added to the learner's reward,
    /// `F = γ Φ(s') − Φ(s)` with `Φ(s) = κ m(q)`, where m is the expected slot sum-rate of
    /// hovering level at q with fixed phases (a 16 × 16 map of the region, bilinear), and
    /// γ = `mdp.shaping_gamma`; in slots (0: off). It leaves the optimal policy unchanged;
    /// evaluation returns and sum-rates never include it.
    pub shaping_slots: f64,
    /// γ of the shaping term (the learner's discount).
    pub shaping_gamma: f64,
}

impl Default for MdpConfig {
    fn default() -> Self {
        Self {
            attitude_action: AttitudeAction::Change,
            action_layer: ActionLayer::Paper,
            safety_margin: 0.02,
            keep_region: true,
            energy_observation: EnergyObservation::Remaining,
            energy_guard: false,
            phases: PhaseDesign::Learned,
            shaping_slots: 0.0,
            shaping_gamma: 0.99,
        }
    }
}

fn invalid(field: &'static str, value: impl std::fmt::Display, rule: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        field,
        value: value.to_string(),
        rule: rule.into(),
    }
}

fn finite(field: &'static str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, v, "must be finite"))
    }
}

fn positive(field: &'static str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be finite and positive"))
    }
}

fn non_negative(field: &'static str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be finite and not negative"))
    }
}

fn physics(section: &'static str) -> impl Fn(String) -> ConfigError {
    move |message| ConfigError::Physics { section, message }
}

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

    /// Checks every field once; the error names the field (dotted path), the value and the rule.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let s = &self.scenario;
        if s.k_users == 0 {
            return Err(invalid("scenario.k_users", 0, "must be at least 1"));
        }
        if s.m_antennas == 0 {
            return Err(invalid("scenario.m_antennas", 0, "must be at least 1"));
        }
        if s.k_users > s.m_antennas {
            return Err(invalid(
                "scenario.k_users",
                s.k_users,
                format!(
                    "must not exceed `scenario.m_antennas` ({}): zero forcing needs K <= M",
                    s.m_antennas
                ),
            ));
        }
        if s.elements_per_subsurface == 0 {
            return Err(invalid("scenario.elements_per_subsurface", 0, "must be at least 1"));
        }
        if s.n_elements == 0 || !s.n_elements.is_multiple_of(s.elements_per_subsurface) {
            return Err(invalid(
                "scenario.n_elements",
                s.n_elements,
                format!(
                    "must be a positive multiple of `scenario.elements_per_subsurface` ({})",
                    s.elements_per_subsurface
                ),
            ));
        }
        positive("scenario.flight_time_s", s.flight_time_s)?;
        if s.slots == 0 {
            return Err(invalid("scenario.slots", 0, "must be at least 1"));
        }
        positive("scenario.height_m", s.height_m)?;
        for v in s.bs_position_m {
            finite("scenario.bs_position_m", v)?;
        }
        let region = self.region();
        region.validate().map_err(|e| physics("scenario")(e.to_string()))?;
        if s.start_positions_m.len() < self.scheme.n_aris {
            return Err(invalid(
                "scenario.start_positions_m",
                format!("{} entries", s.start_positions_m.len()),
                format!(
                    "must hold a start position for each of the `scheme.n_aris` ({}) ARIS",
                    self.scheme.n_aris
                ),
            ));
        }
        for p in s.start_positions_m.iter().take(self.scheme.n_aris) {
            inside(&region, "scenario.start_positions_m", *p)?;
        }
        if !s.user_positions_m.is_empty() {
            if s.user_positions_m.len() != s.k_users {
                return Err(invalid(
                    "scenario.user_positions_m",
                    format!("{} entries", s.user_positions_m.len()),
                    format!("must be empty or hold `scenario.k_users` ({}) positions", s.k_users),
                ));
            }
            for p in &s.user_positions_m {
                inside(&region, "scenario.user_positions_m", *p)?;
            }
        }

        let u = &self.uav;
        self.airframe().validate().map_err(|e| physics("uav")(e.to_string()))?;
        self.limits().validate().map_err(|e| physics("uav")(e.to_string()))?;
        self.motor().validate().map_err(|e| physics("uav")(e.to_string()))?;
        positive("uav.max_speed_mps", u.max_speed_mps)?;
        positive("uav.max_accel_mps2", u.max_accel_mps2)?;
        positive("uav.energy_budget_j", u.energy_budget_j)?;

        let c = &self.channel;
        non_negative("channel.bs_power_w", c.bs_power_w)?;
        finite("channel.noise_dbm", c.noise_dbm)?;
        self.channel_params()
            .validate()
            .map_err(|e| physics("channel")(e.to_string()))?;

        let r = &self.reward;
        non_negative("reward.penalty_region", r.penalty_region)?;
        non_negative("reward.penalty_speed", r.penalty_speed)?;
        non_negative("reward.penalty_accel", r.penalty_accel)?;
        non_negative("reward.energy_weight_per_j", r.energy_weight_per_j)?;
        non_negative("reward.penalty_separation", r.penalty_separation)?;
        positive("reward.rate_scale_bps_hz", r.rate_scale_bps_hz)?;

        let sc = &self.scheme;
        if sc.n_aris == 0 {
            return Err(invalid("scheme.n_aris", 0, "must be at least 1"));
        }
        non_negative("scheme.min_separation_m", sc.min_separation_m)?;
        non_negative("scheme.position_error_std_m", sc.position_error_std_m)?;
        inside(&region, "scheme.fixed_position_m", sc.fixed_position_m)?;

        let m = &self.mdp;
        if !(m.safety_margin.is_finite() && (0.0..0.5).contains(&m.safety_margin)) {
            return Err(invalid("mdp.safety_margin", m.safety_margin, "must lie in [0, 0.5)"));
        }
        non_negative("mdp.shaping_slots", m.shaping_slots)?;
        if !(0.0..=1.0).contains(&m.shaping_gamma) {
            return Err(invalid("mdp.shaping_gamma", m.shaping_gamma, "must lie in [0, 1]"));
        }
        Ok(())
    }

    /// δ = T / L, seconds.
    pub fn slot_s(&self) -> f64 {
        self.scenario.flight_time_s / self.scenario.slots as f64
    }

    /// N̄ = N / Ñ.
    pub fn n_subsurfaces(&self) -> usize {
        self.scenario.n_elements / self.scenario.elements_per_subsurface.max(1)
    }

    /// σ², watts.
    pub fn noise_w(&self) -> f64 {
        10f64.powf((self.channel.noise_dbm - 30.0) / 10.0)
    }

    /// The flight region.
    pub fn region(&self) -> Region {
        let s = &self.scenario;
        Region {
            min_m: Vec2::new(s.region_min_m[0], s.region_min_m[1]),
            max_m: Vec2::new(s.region_max_m[0], s.region_max_m[1]),
        }
    }

    /// The airframe of the dynamics and energy crates.
    pub fn airframe(&self) -> Airframe {
        let u = &self.uav;
        Airframe {
            mass_kg: u.mass_kg,
            gravity_mps2: u.gravity_mps2,
            drag_x: u.drag_x,
            drag_y: u.drag_y,
            drag_z: u.drag_z,
        }
    }

    /// The attitude limits.
    pub fn limits(&self) -> AttitudeLimits {
        let u = &self.uav;
        AttitudeLimits {
            max_roll_rad: u.max_roll_rad,
            max_pitch_rad: u.max_pitch_rad,
            max_delta_roll_rad: u.max_delta_roll_rad,
            max_delta_pitch_rad: u.max_delta_pitch_rad,
            max_delta_yaw_rad: u.max_delta_yaw_rad,
        }
    }

    /// The motor constants.
    pub fn motor(&self) -> MotorParams {
        let u = &self.uav;
        MotorParams {
            thrust_coefficient: u.thrust_coefficient,
            torque_coefficient: u.torque_coefficient,
            no_load_current_a: u.no_load_current_a,
            no_load_voltage_v: u.no_load_voltage_v,
            resistance_ohm: u.resistance_ohm,
            kv_rpm_per_v: u.kv_rpm_per_v,
        }
    }

    /// The channel parameters.
    pub fn channel_params(&self) -> ChannelParams {
        let (s, c) = (&self.scenario, &self.channel);
        ChannelParams {
            m_antennas: s.m_antennas,
            n_elements: s.n_elements,
            elements_per_subsurface: s.elements_per_subsurface,
            bs_position_m: Vec3::from(s.bs_position_m),
            path_loss_1m_db: c.path_loss_1m_db,
            alpha_bs_ris: c.alpha_bs_ris,
            alpha_ris_gu: c.alpha_ris_gu,
            rician_bs_ris: c.rician_bs_ris,
            rician_ris_gu: c.rician_ris_gu,
            lambert_z: c.lambert_z,
            max_directivity: c.max_directivity,
            kappa_min: c.kappa_min,
            direct_link: match c.direct_link {
                DirectLinkKind::Blocked => DirectLink::Blocked,
                DirectLinkKind::Rayleigh => DirectLink::Rayleigh {
                    path_loss_exponent: c.direct_path_loss_exponent,
                    extra_loss_db: c.direct_extra_loss_db,
                },
            },
        }
    }

    /// The validated slot dynamics.
    pub(crate) fn dynamics(&self) -> Result<SlotDynamics, ConfigError> {
        SlotDynamics::new(self.airframe(), self.limits(), self.region(), self.slot_s())
            .map_err(|e| physics("uav")(e.to_string()))
    }

    /// The validated power model.
    pub(crate) fn power_model(&self) -> Result<PowerModel, ConfigError> {
        PowerModel::new(&self.airframe(), self.motor()).map_err(|e| physics("uav")(e.to_string()))
    }
}

fn inside(region: &Region, field: &'static str, p: [f64; 2]) -> Result<(), ConfigError> {
    if p.iter().all(|v| v.is_finite()) && region.contains(Vec2::new(p[0], p[1])) {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("[{}, {}]", p[0], p[1]),
            "must lie inside the region",
        ))
    }
}

#[cfg(feature = "serde")]
impl EnvConfig {
    /// Parses a TOML text over the paper defaults (any subset of fields) and validates it.
    pub fn from_toml_str(text: &str) -> Result<Self, ConfigError> {
        let cfg: EnvConfig = toml::from_str(text).map_err(|e| ConfigError::Parse(one_line(&e.to_string())))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Reads and validates a TOML file.
    pub fn from_toml_file(path: impl AsRef<std::path::Path>) -> Result<Self, ConfigError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text)
    }

    /// The resolved configuration as TOML (every field).
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).expect("the configuration is plain data")
    }
}

#[cfg(feature = "serde")]
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}
