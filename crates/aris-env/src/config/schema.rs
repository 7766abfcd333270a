//! The schema: every section of the configuration with its paper defaults.

use crate::scheme::Scheme;
use aris_channel::ChannelParams;
use aris_dynamics::Airframe;
use aris_energy::MotorParams;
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
    /// q\[0\] of each ARIS (x, y), metres; at least one entry per ARIS (ARIS i starts at entry i).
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
    /// κ, a region penalty relative to the slot's sum-rate: each ARIS outside the region also
    /// costs κ R̄\[l\] (0, the paper: P_1 alone).
    pub penalty_region_per_rate: f64,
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
    /// The region constraint as a constraint: a training environment charges a learned Lagrange
    /// multiplier λ in place of P_1, which rises while its episodes break the region more
    /// than `multiplier_cost_limit` times and falls to zero while they keep it
    /// (`RegionMultiplier`; RCPO's penalized reward). Off (the paper): P_1. Evaluations
    /// charge P_1 either way.
    pub region_multiplier: bool,
    /// η, λ's step per episode and per slot outside beyond the limit.
    pub multiplier_lr: f64,
    /// d, the slots outside the region per episode (summed over the ARIS) the constraint
    /// allows.
    pub multiplier_cost_limit: f64,
    /// λ at the start of training.
    pub multiplier_initial: f64,
    /// λ_max, the largest λ.
    pub multiplier_max: f64,
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self {
            penalty_region: 20.0,
            penalty_region_per_rate: 0.0,
            penalty_speed: 10.0,
            penalty_accel: 10.0,
            energy_weight_per_j: 0.1,
            penalty_separation: 20.0,
            rate_scale_bps_hz: 30.0,
            region_multiplier: false,
            multiplier_lr: 1.0,
            multiplier_cost_limit: 0.1,
            multiplier_initial: 0.0,
            multiplier_max: 1000.0,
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

crate::named_enum!(
    PhaseDesign,
    field = "mdp.phases",
    { Learned => "learned", Fixed => "fixed", Random => "random", Optimized => "optimized" }
);

/// The named searches `mdp.phase_search` may give instead of a table of parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum PhaseSearchPreset {
    /// Issue 21's search ([`crate::PhaseSearch::issue_21`]), every candidate evaluated from
    /// scratch: what trained and evaluated every run before this key existed.
    Issue21,
    /// [`crate::PhaseSearch::structured`]: more starts, the best three searched on, candidates
    /// evaluated by the rank-2 Gram update; ≥ 0.99× the fine yardstick also where flights
    /// start and at N = 200 (docs/model.md section 8).
    #[default]
    Structured,
}

crate::named_enum!(
    PhaseSearchPreset,
    field = "mdp.phase_search",
    { Issue21 => "issue-21", Structured => "structured" }
);

impl PhaseSearchPreset {
    /// The search's settings.
    pub const fn search(self) -> crate::PhaseSearch {
        match self {
            PhaseSearchPreset::Issue21 => crate::PhaseSearch::issue_21(),
            PhaseSearchPreset::Structured => crate::PhaseSearch::structured(),
        }
    }

    /// The preset whose settings `search` is, if any.
    pub fn of(search: &crate::PhaseSearch) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.search() == *search)
    }
}

impl PhaseDesign {
    /// Whether the action carries the phases.
    pub const fn in_action(self) -> bool {
        matches!(self, PhaseDesign::Learned)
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
    /// With `keep_region`: the fraction of a_max the braking distance to a boundary assumes,
    /// in (0, 1] (0.6; larger keeps a shorter margin).
    pub region_brake_fraction: f64,
    /// With `keep_region`: the slots flown at the new velocity before that braking, >= 0 (2).
    pub region_reaction_slots: f64,
    /// The energy entry of the observation.
    pub energy_observation: EnergyObservation,
    /// Keep the energy budget: when the slot's attitude would leave less energy than hovering
    /// level to the end needs (plus levelling out from that tilt), the roll and pitch head for
    /// level instead (yaw unchanged).
    pub energy_guard: bool,
    /// The phase design.
    pub phases: PhaseDesign,
    /// The phase search of the `optimized` design (unused by the others): a preset's name
    /// ([`PhaseSearchPreset`]) or a table of its parameters in TOML.
    pub phase_search: crate::PhaseSearch,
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
            region_brake_fraction: aris_dynamics::BRAKE_FRACTION,
            region_reaction_slots: aris_dynamics::REACTION_SLOTS,
            energy_observation: EnergyObservation::Remaining,
            energy_guard: false,
            phases: PhaseDesign::Learned,
            phase_search: crate::PhaseSearch::structured(),
            shaping_slots: 0.0,
            shaping_gamma: 0.99,
        }
    }
}
