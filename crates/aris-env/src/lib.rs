//! The Markov decision process of the paper, shaped the way RL users expect (Gymnasium):
//! `reset(seed) -> (observation, info)` and `step(action) -> {observation, reward,
//! terminated, truncated, info}`, with every scheme the paper compares, several ARIS,
//! position uncertainty, and non-learning references that a learned policy must beat.
//!
//! One step flies one time slot: the action's attitude change goes through the dynamics
//! (36)-(38), the flight power (13) is drawn from the energy budget, the channel of the tilted
//! (or level) RIS is drawn, and zero forcing with water-filling gives the slot's sum-rate;
//! the reward (35) subtracts the penalties, all of which `info` reports.
//!
//! Main design decision: the environment owns every buffer (channel and beamforming
//! workspaces, observation, info) and `step` returns borrows of them, so a step allocates
//! nothing; the configuration is validated once at construction and carried as validated
//! physics types. Randomness: the scenario seed fixes the users; each episode seed drives two
//! independent ChaCha8 streams, one for the fading and one for the scheme's own draws (random
//! phases, position errors), so schemes compared on one seed see the same fading.
//!
//! Dependencies: the four physics crates, `rand`/`rand_chacha` (seeds), `thiserror`; with
//! feature `serde`, also `serde` and `toml` for configuration files. No `burn`.
#![deny(missing_docs)]

/// The version of the model: the physics and the MDP as this code computes them. It is
/// bumped whenever a change makes a seed give another episode (a formula, a default, the
/// order of random draws, an observation or a reward term), and it is part of every cached
/// run's and reference's key (`aris-experiment`), so a result of an older model is never
/// reused. Version 1 is the model of the first published figures.
pub const MODEL_VERSION: u32 = 2;

mod config;
mod env;
mod error;
mod names;
#[cfg(feature = "serde")]
pub mod overrides;
pub mod references;
pub mod rng;
mod scheme;
mod trajectory;

pub use config::{
    ActionLayer, AttitudeAction, ChannelConfig, DirectLinkKind, EnergyObservation, EnvConfig, MEMORY_LIMIT_VAR,
    MdpConfig, MemoryEstimate, MemoryLimit, MemoryPart, PLAUSIBLE_RANGES, PhaseDesign, PhaseSearchPreset,
    PlausibleRange, RewardConfig, ScenarioConfig, SchemeConfig, SeedConfig, UavConfig, human_bytes, memory_limit,
    parse_bytes,
};
pub use env::{
    ATTITUDE_ACTIONS, ArisEnv, ArisInfo, OBS_PER_ARIS, ObsEntry, PhaseEvaluation, PhaseSearch, RewardTerms,
    SearchOrder, Step, StepInfo,
};
pub use error::{ConfigError, EnvError, MemoryRefusal, PhysicsError};
pub use names::UnknownName;
pub use scheme::{EnvRole, Scheme};
pub use trajectory::{SlotRecord, Trajectory};
