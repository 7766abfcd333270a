//! The environment: reset, step, observation, info (spec section 9).

use crate::config::{ActionLayer, AttitudeAction, EnergyObservation, EnvConfig, PhaseDesign};
use crate::error::{ConfigError, EnvError};
use crate::rng;
use crate::scheme::{EnvRole, Scheme};
use aris_beamforming::{ZfOptions, ZfWorkspace};
use aris_channel::{ArisPose, ChannelModel, ChannelWorkspace, RisMount, sample_standard_normal};
use aris_dynamics::math::wrap_two_pi;
use aris_dynamics::{EulerAngles, FlightState, MotionLimits, SlotDynamics, Vec2, Vec3};
use aris_energy::PowerModel;
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{PI, TAU};

/// Observation entries per ARIS. The layout of one ARIS's block (all roughly in [-1, 1]):
///
/// | index | entry |
/// |---|---|
/// | 0, 1 | sin ψ, cos ψ |
/// | 2, 3 | φ / φ_max, θ / θ_max |
/// | 4, 5 | x, y mapped to [-1, 1] over the region |
/// | 6, 7 | v_x / v_max, v_y / v_max |
/// | 8 | R_cum / (L · `reward.rate_scale_bps_hz`), R_cum the sum-rate of the slots flown |
/// | 9 | E_rem / E_max of this ARIS (negative once over budget); with `mdp.energy_observation = "margin"`, (E_rem − P_hover t_left) / (E_max − P_hover T) |
/// | 10 | l / L, slots flown over slots per episode |
///
/// With I ARIS the observation concatenates I such blocks (entries 8 and 10 repeat).
pub const OBS_PER_ARIS: usize = 11;

/// Which attitude entries an action carries per ARIS.
pub const ATTITUDE_ACTIONS: usize = 3;

/// How phases are chosen in `step`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum PhaseMode {
    /// As the phase design gives them: from the action (`learned`), π (`fixed`, and where
    /// `optimized` starts), or uniform at random (`random`).
    #[default]
    FromAction,
    /// The `phase-optimized` reference: per slot, coordinate descent over a grid of the N̄
    /// phases of every ARIS, starting from the action's phases, maximizing the slot's sum-rate
    /// with zero forcing and water-filling. Overrides the action's (and random) phases.
    Optimized(PhaseSearch),
}

/// Settings of the phase coordinate descent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PhaseSearch {
    /// Grid points per phase over [0, 2π).
    pub levels: usize,
    /// Passes over all sub-surfaces on the grid.
    pub sweeps: usize,
    /// Rounds of continuous refinement after the grid: each tries every phase ± δ, δ starting
    /// at half the grid spacing and halving every round.
    pub refine: usize,
    /// Random starting phases searched besides the given ones (drawn from a fixed stream, the
    /// same every slot); the best result is kept.
    pub starts: usize,
    /// Also start from the previous slot's chosen phases (an episode's first slot has none).
    pub warm: bool,
}

impl PhaseSearch {
    /// A grid search without refinement or extra starts.
    pub const fn grid(levels: usize, sweeps: usize) -> Self {
        Self {
            levels,
            sweeps,
            refine: 0,
            starts: 0,
            warm: false,
        }
    }

    /// The much finer yardstick of issue 21: 64 levels × 6 sweeps, the best of the given start
    /// and 7 random ones.
    pub const fn fine() -> Self {
        Self {
            levels: 64,
            sweeps: 6,
            refine: 0,
            starts: 7,
            warm: false,
        }
    }
}

impl Default for PhaseSearch {
    /// Four starts (the given phases π, the previous slot's phases and two random ones), each
    /// 6 levels × 1 sweep and 5 rounds of ± δ refinement: about 1.9× the
    /// evaluations of the former 16 × 2 grid (130 per slot with N̄ = 4) for 99.1–99.4% of a
    /// 64 × 6, eight-start search's rate at go-to-best's hover points, against 93–97% before
    /// (`examples/phase_search.rs`, docs/model.md section 8).
    fn default() -> Self {
        Self {
            levels: 6,
            sweeps: 1,
            refine: 5,
            starts: 2,
            warm: true,
        }
    }
}

/// The reward's terms: `reward = sum_rate - region - speed - accel - energy - separation
/// + shaping`. Every penalty is the (non-negative) amount subtracted; `shaping` is 0 unless
/// `mdp.shaping_slots` is set, and [`RewardTerms::paper_reward`] leaves it out.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RewardTerms {
    /// R̄[l], the slot's sum-rate, bits/s/Hz.
    pub sum_rate: f64,
    /// P_1 × ARIS that left the region.
    pub region: f64,
    /// P_2 × ARIS faster than v_max.
    pub speed: f64,
    /// P_3 × ARIS accelerating harder than a_max.
    pub accel: f64,
    /// -ω Σ_i E_rem,i over the ARIS with E_rem < 0, before the last slot.
    pub energy: f64,
    /// P_4 × pairs of ARIS closer than d_min.
    pub separation: f64,
    /// The potential-based shaping term γΦ(s') − Φ(s) (0 unless `mdp.shaping_slots` > 0).
    pub shaping: f64,
}

impl RewardTerms {
    /// The reward the learner sees: (35) plus the shaping term.
    pub fn reward(&self) -> f64 {
        self.paper_reward() + self.shaping
    }

    /// The reward (35), without shaping: what evaluations sum.
    pub fn paper_reward(&self) -> f64 {
        self.sum_rate - self.region - self.speed - self.accel - self.energy - self.separation
    }
}

/// Per-ARIS part of the info.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArisInfo {
    /// True position q, metres.
    pub position_m: Vec3,
    /// Position the channel was computed at, q̂ = q + Δq (equals q when ε_0 = 0), metres.
    pub channel_position_m: Vec3,
    /// Velocity, m/s.
    pub velocity_mps: Vec2,
    /// Attitude.
    pub attitude: EulerAngles,
    /// Acceleration applied in the slot, m/s².
    pub acceleration_mps2: Vec2,
    /// Flight power of the slot, watts.
    pub flight_power_w: f64,
    /// Energy used since reset, joules.
    pub energy_used_j: f64,
    /// E_rem = E_max - used, joules (negative once over budget).
    pub energy_left_j: f64,
    /// Left the region in this slot (P_1).
    pub left_region: bool,
    /// ‖v‖ > v_max in this slot (P_2).
    pub over_speed: bool,
    /// ‖a‖ > a_max in this slot (P_3).
    pub over_accel: bool,
}

/// Everything a step reports beside observation and reward. Buffers are reused between steps.
#[derive(Debug, Clone, PartialEq)]
pub struct StepInfo {
    /// Slots flown since reset (0 after `reset`, L after the last step).
    pub slot: usize,
    /// The reward's terms.
    pub terms: RewardTerms,
    /// R_k of each user in this slot, bits/s/Hz.
    pub rates_bps_hz: Vec<f64>,
    /// Whether each user was covered (κ > κ_min for some ARIS).
    pub covered: Vec<bool>,
    /// RIS gain κ_{i,k} (26) of ARIS i for user k, at index `i·K + k`.
    pub gains: Vec<f64>,
    /// The phases used in this slot, N̄ per ARIS, radians.
    pub phases_rad: Vec<f64>,
    /// Per ARIS.
    pub aris: Vec<ArisInfo>,
    /// Pairs of ARIS closer than d_min in this slot (P_4).
    pub separation_violations: usize,
    /// Σ of the sum-rates of the slots flown, bits/s/Hz.
    pub cumulative_sum_rate: f64,
    /// The seed of the current episode's random streams.
    pub episode_seed: u64,
}

impl StepInfo {
    /// Constraint violations of this slot: region, speed and acceleration per ARIS, pairs
    /// closer than d_min, and ARIS flying over their energy budget.
    pub fn violations(&self) -> usize {
        let per_aris: usize = self
            .aris
            .iter()
            .map(|a| {
                a.left_region as usize
                    + a.over_speed as usize
                    + a.over_accel as usize
                    + (a.energy_left_j < 0.0) as usize
            })
            .sum();
        per_aris + self.separation_violations
    }

    /// Energy used by all ARIS since reset, joules.
    pub fn energy_used_j(&self) -> f64 {
        self.aris.iter().map(|a| a.energy_used_j).sum()
    }
}

/// The result of a step, borrowing the environment's buffers (no allocation).
#[derive(Debug, Clone, Copy)]
pub struct Step<'a> {
    /// The next observation.
    pub observation: &'a [f64],
    /// The reward (35).
    pub reward: f64,
    /// Always false: the MDP has no terminal state before L.
    pub terminated: bool,
    /// True after the L-th slot.
    pub truncated: bool,
    /// The reward's terms and the state.
    pub info: &'a StepInfo,
}

/// The aerial-RIS environment, Gymnasium-shaped.
///
/// ```
/// use aris_env::{ArisEnv, EnvConfig};
///
/// let mut env = ArisEnv::new(EnvConfig::default()).unwrap();
/// let (obs, _info) = env.reset(Some(7));
/// assert_eq!(obs.len(), env.observation_dim());
/// let action = vec![0.0; env.action_dim()]; // hover level, all phases π
/// let mut total = 0.0;
/// loop {
///     let step = env.step(&action).unwrap();
///     total += step.info.terms.sum_rate;
///     if step.truncated { break; }
/// }
/// assert!(total > 0.0);
/// ```
#[derive(Debug, Clone)]
pub struct ArisEnv {
    config: EnvConfig,
    role: EnvRole,
    mount: RisMount,
    phase_mode: PhaseMode,
    dynamics: SlotDynamics,
    power: PowerModel,
    channel: ChannelModel,
    users: Vec<Vec3>,
    noise_w: f64,
    n_aris: usize,
    n_sub: usize,
    per_aris_action: usize,
    /// `mdp.phases`.
    design: PhaseDesign,
    /// The level-RIS channel of the slot's fading draw, on which `ignore-tilt`'s phase search
    /// designs in evaluation (its rate is then that of the tilted channel).
    ws_level: Option<ChannelWorkspace>,
    hover_power_w: f64,
    rate_map: Option<RateMap>,
    states: Vec<FlightState>,
    energy_used: Vec<f64>,
    slot: usize,
    r_cum: f64,
    started: bool,
    master: ChaCha8Rng,
    master_seeded: bool,
    fading: ChaCha8Rng,
    extra: ChaCha8Rng,
    episode_seed: u64,
    poses: Vec<ArisPose>,
    phases: Vec<f64>,
    search: SearchScratch,
    ws: ChannelWorkspace,
    zf: ZfWorkspace,
    obs: Vec<f64>,
    info: StepInfo,
}

impl ArisEnv {
    /// Validates the configuration and builds the environment in its training physics.
    pub fn new(config: EnvConfig) -> Result<Self, ConfigError> {
        Self::with_role(config, EnvRole::Train)
    }

    /// Builds the environment for training or for evaluation (only `ignore-tilt` differs).
    pub fn with_role(config: EnvConfig, role: EnvRole) -> Result<Self, ConfigError> {
        config.validate()?;
        let dynamics = config.dynamics()?;
        let power = config.power_model()?;
        let channel = ChannelModel::new(config.channel_params()).map_err(|e| ConfigError::Physics {
            section: "channel",
            message: e.to_string(),
        })?;
        let users = user_positions(&config);
        let (k, n_aris, n_sub) = (config.scenario.k_users, config.scheme.n_aris, config.n_subsurfaces());
        let scheme = config.scheme.name;
        let design = config.mdp.phases;
        let ws_level = (scheme == Scheme::IgnoreTilt && role == EnvRole::Evaluate)
            .then(|| ChannelWorkspace::new(&channel, k, n_aris));
        let hybrid = design == PhaseDesign::Optimized;
        let phases_in_action = design.in_action();
        let per_aris_action = if scheme.controls_attitude() {
            ATTITUDE_ACTIONS
        } else {
            0
        } + if phases_in_action { n_sub } else { 0 };
        let hover_power_w = power
            .flight_power_w(&EulerAngles::LEVEL)
            .map_err(|e| ConfigError::Physics {
                section: "uav",
                message: e.to_string(),
            })?;
        let blank = ArisInfo {
            position_m: Vec3::zeros(),
            channel_position_m: Vec3::zeros(),
            velocity_mps: Vec2::zeros(),
            attitude: EulerAngles::LEVEL,
            acceleration_mps2: Vec2::zeros(),
            flight_power_w: 0.0,
            energy_used_j: 0.0,
            energy_left_j: config.uav.energy_budget_j,
            left_region: false,
            over_speed: false,
            over_accel: false,
        };
        let mut env = Self {
            role,
            mount: scheme.mount(role),
            phase_mode: if hybrid {
                PhaseMode::Optimized(PhaseSearch::default())
            } else {
                PhaseMode::FromAction
            },
            noise_w: config.noise_w(),
            ws: ChannelWorkspace::new(&channel, k, n_aris),
            zf: ZfWorkspace::new(ZfOptions::default()),
            dynamics,
            power,
            channel,
            users,
            n_aris,
            n_sub,
            per_aris_action,
            design,
            ws_level,
            hover_power_w,
            rate_map: None,
            states: vec![FlightState::at_rest(Vec3::zeros()); n_aris],
            energy_used: vec![0.0; n_aris],
            slot: 0,
            r_cum: 0.0,
            started: false,
            master: ChaCha8Rng::seed_from_u64(config.seeds.episode),
            master_seeded: false,
            fading: ChaCha8Rng::seed_from_u64(0),
            extra: ChaCha8Rng::seed_from_u64(0),
            episode_seed: 0,
            poses: vec![
                ArisPose {
                    position_m: Vec3::zeros(),
                    attitude: EulerAngles::LEVEL
                };
                n_aris
            ],
            phases: vec![0.0; n_aris * n_sub],
            search: SearchScratch::new(n_aris * n_sub),
            obs: vec![0.0; n_aris * OBS_PER_ARIS],
            info: StepInfo {
                slot: 0,
                terms: RewardTerms::default(),
                rates_bps_hz: vec![0.0; k],
                covered: vec![false; k],
                gains: vec![0.0; n_aris * k],
                phases_rad: vec![0.0; n_aris * n_sub],
                aris: vec![blank; n_aris],
                separation_violations: 0,
                cumulative_sum_rate: 0.0,
                episode_seed: 0,
            },
            config,
        };
        if env.config.mdp.shaping_slots > 0.0 {
            env.rate_map = Some(RateMap::build(&mut env).map_err(|e| ConfigError::Physics {
                section: "mdp",
                message: e.to_string(),
            })?);
        }
        env.place_at_start();
        Ok(env)
    }

    /// Φ(s) of the shaping term: κ times the sum of the hover-rate map at each ARIS's position
    /// (0 without shaping).
    fn potential(&self) -> f64 {
        match &self.rate_map {
            Some(map) => {
                let region = self.dynamics.region();
                let k = self.config.mdp.shaping_slots;
                self.states.iter().map(|s| k * map.at(region, s.position_m.xy())).sum()
            }
            None => 0.0,
        }
    }

    /// The validated configuration.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }
    /// Training or evaluation physics.
    pub fn role(&self) -> EnvRole {
        self.role
    }
    /// The RIS mount in use.
    pub fn mount(&self) -> RisMount {
        self.mount
    }
    /// The scheme.
    pub fn scheme(&self) -> Scheme {
        self.config.scheme.name
    }
    /// Length of the observation: 11 per ARIS (see [`OBS_PER_ARIS`]).
    pub fn observation_dim(&self) -> usize {
        self.n_aris * OBS_PER_ARIS
    }
    /// The bounds of each observation entry (the table of docs/model.md section 8): sin ψ,
    /// cos ψ, the attitude over its limits and the position over the region (the dynamics
    /// project it into the region) lie in [-1, 1]; the velocity over v_max, the cumulative
    /// sum-rate and the energy entry are unbounded (a policy may fly faster than v_max or
    /// overdraw its budget); the slot counter lies in [0, 1].
    pub fn observation_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let inf = f64::INFINITY;
        let low = [-1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -inf, -inf, 0.0, -inf, 0.0];
        let high = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, inf, inf, inf, inf, 1.0];
        (low.repeat(self.n_aris), high.repeat(self.n_aris))
    }
    /// Length of the action, all entries in [-1, 1]. Per ARIS, concatenated: `[Δφ, Δθ, Δψ]`
    /// (scaled by the per-slot limits) unless the scheme is `fixed`, then the N̄ phases
    /// (`φ = π (a + 1)`) under the `learned` phase design only. Proposed: 3 + N̄ = 7 by
    /// default, 3 under the other designs; the fixed RIS: N̄, or 0 (nothing to learn).
    pub fn action_dim(&self) -> usize {
        self.n_aris * self.per_aris_action
    }
    /// Entries per ARIS in the action.
    pub fn action_dim_per_aris(&self) -> usize {
        self.per_aris_action
    }
    /// Number of ARIS.
    pub fn n_aris(&self) -> usize {
        self.n_aris
    }
    /// N̄, phases per ARIS.
    pub fn n_subsurfaces(&self) -> usize {
        self.n_sub
    }
    /// L, slots per episode.
    pub fn episode_slots(&self) -> usize {
        self.config.scenario.slots
    }
    /// Ground-user positions, metres (fixed by the scenario seed).
    pub fn users(&self) -> &[Vec3] {
        &self.users
    }
    /// The flight states of the ARIS (true positions).
    pub fn flight_states(&self) -> &[FlightState] {
        &self.states
    }
    /// The current observation.
    pub fn observation(&self) -> &[f64] {
        &self.obs
    }
    /// The last info.
    pub fn info(&self) -> &StepInfo {
        &self.info
    }
    /// Slots flown since reset.
    pub fn slot(&self) -> usize {
        self.slot
    }
    /// The slot dynamics in use.
    pub fn dynamics(&self) -> &SlotDynamics {
        &self.dynamics
    }
    /// How phases are chosen.
    pub fn phase_mode(&self) -> PhaseMode {
        self.phase_mode
    }
    /// Chooses how phases are set in `step` (e.g. the `phase-optimized` post-processor). When
    /// `mdp.phases` takes the phases out of the action (`fixed`, `optimized`), `FromAction`
    /// holds every sub-surface at action 0's phase π.
    pub fn set_phase_mode(&mut self, mode: PhaseMode) {
        self.phase_mode = mode;
    }

    /// Starts an episode. With `Some(seed)` the episode's random streams (fading; random
    /// phases and position errors) restart from that seed and later `reset(None)` calls
    /// continue from it; with `None` the next episode seed is drawn from the environment's own
    /// stream (seeded by `seeds.episode` of the config). Returns the observation and the info.
    pub fn reset(&mut self, seed: Option<u64>) -> (&[f64], &StepInfo) {
        let episode_seed = match seed {
            Some(s) => {
                self.master = rng::EPISODE_SEEDS.generator(s);
                self.master_seeded = true;
                s
            }
            None => {
                if !self.master_seeded {
                    self.master = rng::EPISODE_SEEDS.generator(self.config.seeds.episode);
                    self.master_seeded = true;
                }
                self.master.next_u64()
            }
        };
        self.episode_seed = episode_seed;
        // Independent streams of one seed: the fading never depends on the scheme's own draws.
        self.fading = rng::FADING.generator(episode_seed);
        self.extra = rng::SCHEME_DRAWS.generator(episode_seed);
        self.place_at_start();
        self.started = true;
        (&self.obs, &self.info)
    }

    fn place_at_start(&mut self) {
        let h = self.config.scenario.height_m;
        for (i, s) in self.states.iter_mut().enumerate() {
            let xy = if self.config.scheme.name == Scheme::Fixed {
                self.config.scheme.fixed_position_m
            } else {
                self.config.scenario.start_positions_m[i]
            };
            *s = FlightState::at_rest(Vec3::new(xy[0], xy[1], h));
        }
        self.energy_used.fill(0.0);
        self.search.has_previous = false;
        self.slot = 0;
        self.r_cum = 0.0;
        let budget = self.config.uav.energy_budget_j;
        let info = &mut self.info;
        info.slot = 0;
        info.terms = RewardTerms::default();
        info.rates_bps_hz.fill(0.0);
        info.covered.fill(false);
        info.gains.fill(0.0);
        info.phases_rad.fill(0.0);
        info.separation_violations = 0;
        info.cumulative_sum_rate = 0.0;
        info.episode_seed = self.episode_seed;
        for (a, s) in info.aris.iter_mut().zip(&self.states) {
            *a = ArisInfo {
                position_m: s.position_m,
                channel_position_m: s.position_m,
                velocity_mps: s.velocity_mps,
                attitude: s.attitude,
                acceleration_mps2: Vec2::zeros(),
                flight_power_w: 0.0,
                energy_used_j: 0.0,
                energy_left_j: budget,
                left_region: false,
                over_speed: false,
                over_accel: false,
            };
        }
        self.write_observation();
    }

    /// Advances one slot (spec section 9): attitude and position by (36)-(38), energy by (13),
    /// channel, zero forcing and water-filling, reward (35). Allocates nothing.
    pub fn step(&mut self, action: &[f64]) -> Result<Step<'_>, EnvError> {
        if !self.started || self.slot >= self.config.scenario.slots {
            return Err(EnvError::NeedsReset);
        }
        if action.len() != self.action_dim() {
            return Err(EnvError::ActionLength {
                found: action.len(),
                expected: self.action_dim(),
            });
        }
        if let Some((index, &value)) = action
            .iter()
            .enumerate()
            .find(|(_, a)| !(a.is_finite() && a.abs() <= 1.0))
        {
            return Err(EnvError::ActionRange { index, value });
        }
        let scheme = self.config.scheme.name;
        let (lim, u, r) = (self.config.limits(), &self.config.uav, &self.config.reward);
        let slot_s = self.dynamics.slot_s();
        let eps = self.config.scheme.position_error_std_m;
        let mut terms = RewardTerms::default();
        let potential_before = self.potential();

        // Flight and energy, ARIS by ARIS.
        for i in 0..self.n_aris {
            let a = &action[i * self.per_aris_action..(i + 1) * self.per_aris_action];
            let (state, accel, v_check, left) = if scheme.controls_attitude() {
                let now = self.states[i].attitude;
                let mut delta = match self.config.mdp.attitude_action {
                    AttitudeAction::Change => EulerAngles::new(
                        a[0] * lim.max_delta_roll_rad,
                        a[1] * lim.max_delta_pitch_rad,
                        a[2] * lim.max_delta_yaw_rad,
                    ),
                    AttitudeAction::Absolute => EulerAngles::new(
                        a[0] * lim.max_roll_rad - now.roll,
                        a[1] * lim.max_pitch_rad - now.pitch,
                        wrap_pi(PI * a[2] - now.yaw),
                    ),
                };
                if self.config.mdp.action_layer == ActionLayer::Safe {
                    let keep = 1.0 - self.config.mdp.safety_margin;
                    let motion = MotionLimits {
                        max_speed_mps: keep * u.max_speed_mps,
                        max_accel_mps2: keep * u.max_accel_mps2,
                        keep_region: self.config.mdp.keep_region,
                    };
                    delta = self.dynamics.safe_change(&self.states[i], &delta, &motion).delta;
                }
                if self.config.mdp.energy_guard {
                    delta = self.energy_guarded(i, delta)?;
                }
                let out = self
                    .dynamics
                    .step(&self.states[i], &delta)
                    .map_err(|e| EnvError::Physics(e.to_string()))?;
                (
                    out.state,
                    out.acceleration_mps2,
                    out.unprojected_velocity_mps,
                    out.left_region,
                )
            } else {
                (self.states[i], Vec2::zeros(), Vec2::zeros(), false) // the fixed RIS hovers level
            };
            self.states[i] = state;
            let p_fly = self
                .power
                .flight_power_w(&state.attitude)
                .map_err(|e| EnvError::Physics(e.to_string()))?; // (13)
            self.energy_used[i] += p_fly * slot_s;
            let phases = &mut self.phases[i * self.n_sub..(i + 1) * self.n_sub];
            match self.design {
                PhaseDesign::Learned => {
                    let off = if scheme.controls_attitude() {
                        ATTITUDE_ACTIONS
                    } else {
                        0
                    };
                    for (ph, &x) in phases.iter_mut().zip(&a[off..]) {
                        *ph = PI * (x + 1.0);
                    }
                }
                // Action 0's phase: kept, or where the search starts.
                PhaseDesign::Fixed | PhaseDesign::Optimized => phases.fill(PI),
                PhaseDesign::Random => {
                    for ph in phases.iter_mut() {
                        *ph = self.extra.random_range(0.0..TAU);
                    }
                }
            }
            // Position uncertainty (54, 55): the channel sees q̂ = q + Δq, Δq ~ N(0, ε0² I).
            let mut q_hat = state.position_m;
            if eps > 0.0 {
                for c in q_hat.iter_mut() {
                    *c += eps * sample_standard_normal(&mut self.extra);
                }
            }
            self.poses[i] = ArisPose {
                position_m: q_hat,
                attitude: state.attitude,
            };
            let left_budget = u.energy_budget_j - self.energy_used[i];
            let over_speed = v_check.norm() > u.max_speed_mps;
            let over_accel = accel.norm() > u.max_accel_mps2;
            terms.region += if left { r.penalty_region } else { 0.0 };
            terms.speed += if over_speed { r.penalty_speed } else { 0.0 };
            terms.accel += if over_accel { r.penalty_accel } else { 0.0 };
            if left_budget < 0.0 && self.slot + 1 < self.config.scenario.slots {
                terms.energy -= r.energy_weight_per_j * left_budget;
            }
            self.info.aris[i] = ArisInfo {
                position_m: state.position_m,
                channel_position_m: q_hat,
                velocity_mps: state.velocity_mps,
                attitude: state.attitude,
                acceleration_mps2: accel,
                flight_power_w: p_fly,
                energy_used_j: self.energy_used[i],
                energy_left_j: left_budget,
                left_region: left,
                over_speed,
                over_accel,
            };
        }
        let mut pairs = 0;
        for i in 0..self.n_aris {
            for j in i + 1..self.n_aris {
                if (self.states[i].position_m - self.states[j].position_m).norm() < self.config.scheme.min_separation_m
                {
                    pairs += 1;
                }
            }
        }
        terms.separation = pairs as f64 * r.penalty_separation;
        if self.rate_map.is_some() {
            let last = self.slot + 1 >= self.config.scenario.slots;
            // Φ of the final state is 0, so the episode's shaping telescopes to −Φ(s_0).
            let after = if last { 0.0 } else { self.potential() };
            terms.shaping = self.config.mdp.shaping_gamma * after - potential_before;
        }

        // Channel, beamforming, rate.
        let p_max = self.config.channel.bs_power_w;
        let optimized = matches!(self.phase_mode, PhaseMode::Optimized(_));
        // The generator state of the slot's draw, for ignore-tilt's level-RIS copy of it.
        let same_draw = (optimized && self.ws_level.is_some()).then(|| self.fading.clone());
        self.ws
            .realize(&self.channel, &self.poses, &self.users, self.mount, &mut self.fading)
            .map_err(|e| EnvError::Physics(e.to_string()))?;
        let sum_rate = match self.phase_mode {
            PhaseMode::FromAction => slot_rate(
                &mut self.ws,
                &mut self.zf,
                &self.channel,
                &self.phases,
                self.noise_w,
                p_max,
            )?,
            PhaseMode::Optimized(search) => {
                // Ignoring tilt, a phase designer searches the level-RIS channel of the same
                // fading draw; the slot then gets the rate of those phases on the true, tilted
                // channel.
                let designer = match (self.ws_level.as_mut(), same_draw) {
                    (Some(level), Some(mut draw)) => {
                        level
                            .realize(&self.channel, &self.poses, &self.users, RisMount::Level, &mut draw)
                            .map_err(|e| EnvError::Physics(e.to_string()))?;
                        level
                    }
                    _ => &mut self.ws,
                };
                let rate = search_phases(
                    designer,
                    &mut self.zf,
                    &self.channel,
                    &mut self.phases,
                    &mut self.search,
                    search,
                    self.noise_w,
                    p_max,
                )?;
                if self.ws_level.is_some() {
                    slot_rate(
                        &mut self.ws,
                        &mut self.zf,
                        &self.channel,
                        &self.phases,
                        self.noise_w,
                        p_max,
                    )?
                } else {
                    rate
                }
            }
        };
        terms.sum_rate = sum_rate;
        self.info.rates_bps_hz.copy_from_slice(&self.zf.solution().rates);
        self.info.covered.copy_from_slice(&self.ws.channel().covered);
        self.info.gains.copy_from_slice(&self.ws.channel().gains);
        self.info.phases_rad.copy_from_slice(&self.phases);
        self.info.separation_violations = pairs;
        self.info.terms = terms;
        self.r_cum += sum_rate;
        self.slot += 1;
        self.info.slot = self.slot;
        self.info.cumulative_sum_rate = self.r_cum;
        self.write_observation();
        let truncated = self.slot >= self.config.scenario.slots;
        Ok(Step {
            observation: &self.obs,
            reward: terms.reward(),
            terminated: false,
            truncated,
            info: &self.info,
        })
    }

    /// The energy guard (`mdp.energy_guard`): `delta` unless its attitude would leave ARIS i
    /// less energy than hovering level to the end needs, plus the extra of levelling out from
    /// it (the attitude turns at most Δ_max per slot); then roll and pitch head for level.
    fn energy_guarded(&self, i: usize, delta: EulerAngles) -> Result<EulerAngles, EnvError> {
        let (lim, u, dt) = (self.config.limits(), &self.config.uav, self.dynamics.slot_s());
        let now = self.states[i].attitude;
        let next = lim.apply(&now, &delta);
        let power = |a: &EulerAngles| {
            self.power
                .flight_power_w(a)
                .map_err(|e| EnvError::Physics(e.to_string()))
        };
        let p = power(&next)?;
        let tilt_steps = (next.roll.abs() / lim.max_delta_roll_rad.max(1e-9))
            .max(next.pitch.abs() / lim.max_delta_pitch_rad.max(1e-9))
            .ceil();
        let slots_left = (self.config.scenario.slots - self.slot - 1) as f64;
        let left_after = u.energy_budget_j - self.energy_used[i] - p * dt;
        let needed =
            self.hover_power_w * slots_left * dt + (p - self.hover_power_w).max(0.0) * tilt_steps.min(slots_left) * dt;
        if left_after >= needed {
            return Ok(delta);
        }
        Ok(EulerAngles::new(-now.roll, -now.pitch, delta.yaw))
    }

    fn write_observation(&mut self) {
        let (u, s) = (&self.config.uav, &self.config.scenario);
        let region = self.dynamics.region();
        let cum = self.r_cum / (s.slots as f64 * self.config.reward.rate_scale_bps_hz);
        let progress = self.slot as f64 / s.slots as f64;
        for (i, st) in self.states.iter().enumerate() {
            let o = &mut self.obs[i * OBS_PER_ARIS..(i + 1) * OBS_PER_ARIS];
            let (sy, cy) = st.attitude.yaw.sin_cos();
            let xy = region.normalize(st.position_m.xy());
            o[0] = sy;
            o[1] = cy;
            o[2] = st.attitude.roll / u.max_roll_rad;
            o[3] = st.attitude.pitch / u.max_pitch_rad;
            o[4] = xy.x;
            o[5] = xy.y;
            o[6] = st.velocity_mps.x / u.max_speed_mps;
            o[7] = st.velocity_mps.y / u.max_speed_mps;
            o[8] = cum;
            let left_j = u.energy_budget_j - self.energy_used[i];
            o[9] = match self.config.mdp.energy_observation {
                EnergyObservation::Remaining => left_j / u.energy_budget_j,
                EnergyObservation::Margin => {
                    let hover_j = |t: f64| self.hover_power_w * t;
                    let t_left = (s.slots - self.slot) as f64 * self.dynamics.slot_s();
                    let spare = (u.energy_budget_j - hover_j(s.flight_time_s)).max(0.05 * u.energy_budget_j);
                    (left_j - hover_j(t_left)) / spare
                }
            };
            o[10] = progress;
        }
    }

    /// Slot evaluations (one zero-forcing and water-filling solve each) that this
    /// environment's phase searches have made, in `step` and [`ArisEnv::hover_sum_rate`]: the
    /// search's cost, counted.
    pub fn phase_evaluations(&self) -> u64 {
        self.search.evaluations
    }

    /// Expected sum-rate of ARIS hovering level at `positions_xy` (height H), averaged over
    /// `draws` fading draws from `seed`, with phases from `search` (the phase-optimized
    /// reference). Used by the `go-to-best` reference; does not touch the episode state.
    pub fn hover_sum_rate(
        &mut self,
        positions_xy: &[Vec2],
        draws: usize,
        search: PhaseSearch,
        seed: u64,
    ) -> Result<f64, EnvError> {
        if positions_xy.len() != self.n_aris {
            return Err(EnvError::Physics(format!(
                "`positions_xy` has {} entries, expected {}",
                positions_xy.len(),
                self.n_aris
            )));
        }
        let h = self.config.scenario.height_m;
        let mut poses = self.poses.clone();
        for (p, xy) in poses.iter_mut().zip(positions_xy) {
            *p = ArisPose {
                position_m: Vec3::new(xy.x, xy.y, h),
                attitude: EulerAngles::LEVEL,
            };
        }
        let mut rng = rng::REFERENCE.generator(seed);
        let mut phases = vec![0.0; self.phases.len()];
        let mut scratch = SearchScratch::new(phases.len());
        let mut total = 0.0;
        for _ in 0..draws.max(1) {
            self.ws
                .realize(&self.channel, &poses, &self.users, self.mount, &mut rng)
                .map_err(|e| EnvError::Physics(e.to_string()))?;
            phases.fill(0.0);
            total += search_phases(
                &mut self.ws,
                &mut self.zf,
                &self.channel,
                &mut phases,
                &mut scratch,
                search,
                self.noise_w,
                self.config.channel.bs_power_w,
            )?;
        }
        self.search.evaluations += scratch.evaluations;
        Ok(total / draws.max(1) as f64)
    }
}

/// The expected slot sum-rate of hovering level with fixed phases over a grid of the region,
/// for the shaping potential.
#[derive(Debug, Clone, PartialEq)]
struct RateMap {
    n: usize,
    values: Vec<f64>,
}

impl RateMap {
    const GRID: usize = 16;
    const DRAWS: usize = 4;
    const SEED: u64 = 0x5a4e_d1ce;

    /// Hovers ARIS 1 at every grid point (any others at their starts); the potential applies
    /// the same map to every ARIS, an approximation when I > 1.
    fn build(env: &mut ArisEnv) -> Result<Self, EnvError> {
        let n = Self::GRID;
        let region = *env.dynamics.region();
        let starts: Vec<Vec2> = env.states.iter().map(|s| s.position_m.xy()).collect();
        let fixed = PhaseSearch::grid(1, 0);
        let mut values = vec![0.0; n * n];
        for gx in 0..n {
            for gy in 0..n {
                let p = region.lattice_point(gx, gy, n);
                let mut at = starts.clone();
                at[0] = p;
                values[gx * n + gy] = env.hover_sum_rate(&at, Self::DRAWS, fixed, Self::SEED)?;
            }
        }
        Ok(Self { n, values })
    }

    /// Bilinear interpolation at `q` (clamped to the region).
    fn at(&self, region: &aris_dynamics::Region, q: Vec2) -> f64 {
        let u = (q - region.min_m).component_div(&region.size_m()) * (self.n - 1) as f64;
        let (x, y) = (u.x.clamp(0.0, (self.n - 1) as f64), u.y.clamp(0.0, (self.n - 1) as f64));
        let (i, j) = ((x as usize).min(self.n - 2), (y as usize).min(self.n - 2));
        let (fx, fy) = (x - i as f64, y - j as f64);
        let v = |a: usize, b: usize| self.values[a * self.n + b];
        (1.0 - fx) * ((1.0 - fy) * v(i, j) + fy * v(i, j + 1)) + fx * ((1.0 - fy) * v(i + 1, j) + fy * v(i + 1, j + 1))
    }
}

/// Sum-rate of the realized channel with the given phases.
fn slot_rate(
    ws: &mut ChannelWorkspace,
    zf: &mut ZfWorkspace,
    model: &ChannelModel,
    phases: &[f64],
    noise_w: f64,
    p_max: f64,
) -> Result<f64, EnvError> {
    let ch = ws
        .cascade(model, phases)
        .map_err(|e| EnvError::Physics(e.to_string()))?;
    Ok(zf
        .solve(&ch.v, &ch.covered, noise_w, p_max)
        .map_err(|e| EnvError::Physics(e.to_string()))?
        .sum_rate)
}

/// Buffers of [`search_phases`], and the previous slot's chosen phases for its warm start.
#[derive(Debug, Clone, PartialEq)]
struct SearchScratch {
    trial: Vec<f64>,
    start: Vec<f64>,
    best: Vec<f64>,
    /// The last chosen phases, valid when `has_previous` (not at the start of an episode).
    previous: Vec<f64>,
    has_previous: bool,
    /// Slot evaluations (zero forcing and water-filling) of every search so far.
    evaluations: u64,
}

impl SearchScratch {
    fn new(n: usize) -> Self {
        Self {
            trial: vec![0.0; n],
            start: vec![0.0; n],
            best: vec![0.0; n],
            previous: vec![0.0; n],
            has_previous: false,
            evaluations: 0,
        }
    }
}

/// The phase search of a slot: from `phases`, the previous slot's phases (`search.warm`) and
/// `search.starts` random starts, each given coordinate descent over a grid and `search.refine`
/// rounds of ± δ refinement. Leaves the best phases in `phases` and the workspaces holding
/// their solution. Only improvements are accepted, so the result is never worse than the
/// starting phases.
#[allow(clippy::too_many_arguments)]
fn search_phases(
    ws: &mut ChannelWorkspace,
    zf: &mut ZfWorkspace,
    model: &ChannelModel,
    phases: &mut [f64],
    scratch: &mut SearchScratch,
    search: PhaseSearch,
    noise_w: f64,
    p_max: f64,
) -> Result<f64, EnvError> {
    let SearchScratch {
        trial,
        start,
        best: best_phases,
        previous,
        has_previous,
        evaluations,
    } = scratch;
    let mut best = descend(ws, zf, model, phases, trial, evaluations, search, noise_w, p_max)?;
    best_phases.copy_from_slice(phases);
    let warm = (search.warm && *has_previous).then_some(&*previous);
    let mut rng = rng::PHASE_STARTS.generator(0x5EA2_C4E5);
    for k in 0..search.starts + usize::from(warm.is_some()) {
        match (k, warm) {
            (0, Some(w)) => start.copy_from_slice(w),
            _ => start.iter_mut().for_each(|p| *p = rng.random_range(0.0..TAU)),
        }
        let r = descend(ws, zf, model, start, trial, evaluations, search, noise_w, p_max)?;
        if r > best {
            best = r;
            best_phases.copy_from_slice(start);
        }
    }
    phases.copy_from_slice(best_phases);
    previous.copy_from_slice(phases);
    *has_previous = true;
    // Leave the workspaces holding the chosen phases' solution.
    *evaluations += 1;
    slot_rate(ws, zf, model, phases, noise_w, p_max)
}

/// One start of [`search_phases`]: the grid sweeps, then the refinement; returns the rate of
/// the phases it leaves in `phases`.
#[allow(clippy::too_many_arguments)]
fn descend(
    ws: &mut ChannelWorkspace,
    zf: &mut ZfWorkspace,
    model: &ChannelModel,
    phases: &mut [f64],
    trial: &mut [f64],
    evaluations: &mut u64,
    search: PhaseSearch,
    noise_w: f64,
    p_max: f64,
) -> Result<f64, EnvError> {
    let levels = search.levels.max(1);
    let mut rate = |trial: &[f64]| {
        *evaluations += 1;
        slot_rate(ws, zf, model, trial, noise_w, p_max)
    };
    let mut best = rate(phases)?;
    trial.copy_from_slice(phases);
    for _ in 0..search.sweeps {
        let mut improved = false;
        for idx in 0..phases.len() {
            for g in 0..levels {
                trial[idx] = TAU * g as f64 / levels as f64;
                let r = rate(trial)?;
                if r > best {
                    best = r;
                    phases[idx] = trial[idx];
                    improved = true;
                }
            }
            trial[idx] = phases[idx];
        }
        if !improved {
            break;
        }
    }
    let mut delta = PI / levels as f64;
    for _ in 0..search.refine {
        for idx in 0..phases.len() {
            for step in [delta, -delta] {
                trial[idx] = wrap_two_pi(phases[idx] + step);
                let r = rate(trial)?;
                if r > best {
                    best = r;
                    phases[idx] = trial[idx];
                    break;
                }
            }
            trial[idx] = phases[idx];
        }
        delta *= 0.5;
    }
    Ok(best)
}

/// The ground users: from the config, or uniform in the region from the scenario seed.
fn user_positions(config: &EnvConfig) -> Vec<Vec3> {
    let s = &config.scenario;
    if !s.user_positions_m.is_empty() {
        return s.user_positions_m.iter().map(|p| Vec3::new(p[0], p[1], 0.0)).collect();
    }
    let mut rng = rng::USERS.generator(config.seeds.scenario);
    (0..s.k_users)
        .map(|_| {
            Vec3::new(
                rng.random_range(s.region_min_m[0]..=s.region_max_m[0]),
                rng.random_range(s.region_min_m[1]..=s.region_max_m[1]),
                0.0,
            )
        })
        .collect()
}

/// Wraps an angle to (-π, π].
pub(crate) fn wrap_pi(a: f64) -> f64 {
    let w = wrap_two_pi(a);
    if w > PI { w - TAU } else { w }
}
