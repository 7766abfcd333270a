//! Deep reinforcement learning for the aerial-RIS environment on `burn` (CPU): the paper's
//! SAC with prioritized experience replay and the baselines it is compared with.
//!
//! The agents work on any [`ContinuousEnv`] (continuous observations, actions in [-1, 1]);
//! [`ArisTask`] adapts `aris_env::ArisEnv`, [`PointTarget`] is a small task with a known best
//! return for tests. The prioritized buffer sits on this crate's own [`SumTree`].
//!
//! Main design decision: one [`Population`] trait (S members stepped in lockstep) and one
//! [`learn_population`] loop serve every algorithm; a single agent is a population of one
//! ([`learn`], and the trait's single-agent calls `act`, `observe`, `update`). [`Sac`] and [`Ddpg`] are populations with a leading member dimension in every
//! network and optimizer state, on one shared off-policy core (replay, warm-up, update gate,
//! counters); SAC and SAC-PER are the same [`Sac`] with a different [`Replay`]. All randomness the agent uses (exploration, minibatches, reparameterization
//! noise) comes from its own ChaCha8 generator, not burn's global one, so a run is reproducible
//! from its seed.
#![deny(missing_docs)]

mod adam;
mod any;
mod backend;
#[cfg(feature = "burn-rl")]
mod burn_env;
pub mod checkpoint;
mod ddpg;
mod error;
mod fpenv;
mod fused;
pub mod kernels;
mod legacy;
mod malloc;
pub mod nets;
mod noise;
mod offpolicy;
mod ppo;
mod replay;
mod sac;
mod sumtree;
mod task;
mod train;

pub use any::{Algo, AnyAgent};
pub use backend::Backend;
#[cfg(feature = "burn-rl")]
pub use burn_env::BurnArisEnv;
pub use ddpg::{Ddpg, DdpgConfig};
pub use error::RlError;
pub use fpenv::{flush_denormal, set_flush_denormal};
pub use fused::UpdatePath;
pub use kernels::kernel_path;
pub use malloc::keep_freed_memory;
pub use noise::Ar1Noise;
pub use offpolicy::OffPolicy;
pub use ppo::{Ppo, PpoConfig};
pub use replay::{Batch, PerConfig, Prioritized, Replay, Storage};
pub use sac::{ReplayKind, Sac, SacConfig};
pub use sumtree::SumTree;
pub use task::{ArisTask, ContinuousEnv, PointTarget, StepOutcome};
pub use train::{
    EpisodeMetrics, EvalEpisodes, OnMemberEpisode, Population, Transition, UpdateMetrics, evaluate, learn,
    learn_population,
};
