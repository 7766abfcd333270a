//! The environment: reset, step, observation, info (spec section 9), one file per stage of a
//! step in the manner of a physics pipeline: `action.rs` (checks, decoding, the safe layer and
//! the energy guard), `flight.rs` (dynamics and energy, the pose the channel sees),
//! `phases.rs` (the phase design, the slot's channel and sum-rate, the phase search),
//! `penalties.rs`, `shaping.rs`, `observation.rs` and `info.rs` (what a step reports).
//! `step` reads as the list of these stages.

mod action;
mod flight;
mod info;
mod multiplier;
mod observation;
mod penalties;
mod phase_terms;
mod phases;
mod shaping;

pub use action::ATTITUDE_ACTIONS;
pub use info::{ArisInfo, RewardTerms, Step, StepInfo};
pub use multiplier::RegionMultiplier;
pub use observation::{OBS_PER_ARIS, ObsEntry};
pub use phases::{PhaseEvaluation, PhaseSearch, SearchOrder};

use crate::config::physics_error;
use crate::config::{EnvConfig, PhaseDesign};
use crate::error::{ConfigError, EnvError};
use crate::rng;
use crate::scheme::{EnvRole, Scheme};
use aris_beamforming::{ZfOptions, ZfWorkspace};
use aris_channel::{ArisPose, ChannelModel, ChannelWorkspace, RisMount};
use aris_dynamics::math::wrap_two_pi;
use aris_dynamics::{EulerAngles, FlightState, SlotDynamics, Vec2, Vec3};
use aris_energy::PowerModel;
use phases::SearchScratch;
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shaping::RateMap;
use std::f64::consts::{PI, TAU};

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
    /// λ of the region constraint (`reward.region_multiplier`, training only).
    multiplier: Option<RegionMultiplier>,
    /// Slots outside the region this episode, summed over the ARIS.
    region_cost: usize,
}

impl ArisEnv {
    /// Validates the configuration and builds the environment in its training physics.
    pub fn new(config: EnvConfig) -> Result<Self, ConfigError> {
        Self::with_role(config, EnvRole::Train)
    }

    /// Builds the environment for training or for evaluation (only `ignore-tilt` differs).
    pub fn with_role(config: EnvConfig, role: EnvRole) -> Result<Self, ConfigError> {
        config.validate()?;
        config.memory_estimate().check()?;
        let dynamics = config.dynamics()?;
        let power = config.power_model()?;
        let channel = ChannelModel::new(config.channel_params()).map_err(physics_error("channel"))?;
        let users = user_positions(&config);
        let (k, n_aris, n_sub) = (config.scenario.k_users, config.scheme.n_aris, config.n_subsurfaces());
        let scheme = config.scheme.name;
        let design = config.mdp.phases;
        let ws_level = (scheme == Scheme::IgnoreTilt && role == EnvRole::Evaluate)
            .then(|| ChannelWorkspace::new(&channel, k, n_aris));
        let per_aris_action = config.action_dim_per_aris();
        let hover_power_w = power
            .flight_power_w(&EulerAngles::LEVEL)
            .map_err(physics_error("uav"))?;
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
            multiplier: (config.reward.region_multiplier && role == EnvRole::Train)
                .then(|| RegionMultiplier::new(&config.reward)),
            region_cost: 0,
            config,
        };
        if env.config.mdp.shaping_slots > 0.0 {
            env.rate_map = Some(RateMap::build(&mut env).map_err(|e| ConfigError::RateMap(Box::new(e)))?);
        }
        env.place_at_start();
        Ok(env)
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

    /// λ, the learned penalty per ARIS and slot outside the region, where this environment
    /// learns one (`reward.region_multiplier` on, training role); `None` where it charges P_1.
    pub fn region_multiplier(&self) -> Option<f64> {
        self.multiplier.map(|m| m.value())
    }

    /// Sets λ (a resumed run's, within [0, `reward.multiplier_max`]); nothing where this
    /// environment learns none.
    pub fn set_region_multiplier(&mut self, value: f64) {
        if let Some(m) = self.multiplier.as_mut() {
            m.set_value(value);
        }
    }
    /// The slot dynamics in use.
    pub fn dynamics(&self) -> &SlotDynamics {
        &self.dynamics
    }
    /// This environment's configuration with phase design `design` (and the search `search`
    /// where it is `optimized`), built anew in the same role (fresh: none of this
    /// environment's episode state, λ or counters carries over, also where the design is its
    /// own): how a reference or a planner
    /// that needs phases of another design than the environment's gets an environment. The
    /// phase design is read from the configuration, once, when an environment is built.
    pub fn with_design(&self, design: PhaseDesign, search: Option<PhaseSearch>) -> Result<ArisEnv, EnvError> {
        let mut config = self.config.clone();
        config.mdp.phases = design;
        if let Some(search) = search {
            config.mdp.phase_search = search;
        }
        ArisEnv::with_role(config, self.role).map_err(|e| EnvError::Config(Box::new(e)))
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
        self.region_cost = 0;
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
        self.check_action(action)?;
        let mut terms = RewardTerms::default();
        let potential_before = self.potential();
        for i in 0..self.n_aris {
            let a = &action[i * self.per_aris_action..(i + 1) * self.per_aris_action];
            let delta = self.attitude_change(i, a)?;
            let flight = self.fly(i, delta)?;
            self.set_phases(i, a);
            let q_hat = self.place_on_channel(i, &flight);
            self.penalize(i, &flight, q_hat, &mut terms);
        }
        let pairs = self.penalize_separation(&mut terms);
        terms.shaping = self.shaping(potential_before);
        terms.sum_rate = self.slot_sum_rate()?;
        self.penalize_region_by_rate(&mut terms);
        Ok(self.close_slot(terms, pairs))
    }

    /// The slot's bookkeeping: the info's rates, coverage, gains and phases, the counters and
    /// the observation; then the step's result.
    fn close_slot(&mut self, terms: RewardTerms, pairs: usize) -> Step<'_> {
        self.info.rates_bps_hz.copy_from_slice(&self.zf.solution().rates);
        self.info.covered.copy_from_slice(&self.ws.channel().covered);
        self.info.gains.copy_from_slice(&self.ws.channel().gains);
        self.info.phases_rad.copy_from_slice(&self.phases);
        self.info.separation_violations = pairs;
        self.info.terms = terms;
        self.r_cum += terms.sum_rate;
        self.slot += 1;
        self.info.slot = self.slot;
        self.info.cumulative_sum_rate = self.r_cum;
        self.write_observation();
        let truncated = self.slot >= self.config.scenario.slots;
        if let (true, Some(m)) = (truncated, self.multiplier.as_mut()) {
            m.update(self.region_cost as f64);
        }
        Step {
            observation: &self.obs,
            reward: terms.paper_reward(),
            shaping: terms.shaping,
            terminated: false,
            truncated,
            info: &self.info,
        }
    }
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
