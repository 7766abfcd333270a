//! Non-learning references and the episode runner: what a learned policy must beat.
//!
//! - [`Hover`]: stays level at the start point.
//! - `phase-optimized`: not a policy but a phase design: an environment of design
//!   [`PhaseDesign::Optimized`](crate::PhaseDesign::Optimized) searches every slot's phases
//!   on its realized channel (`mdp.phase_search`). A reference that needs another design than
//!   its environment's builds one of that design ([`ArisEnv::with_design`](crate::ArisEnv::with_design)).
//! - [`GoToBest`]: grid-searches the region for the hover point with the best expected
//!   phase-optimized sum-rate, flies there with a simple attitude controller that respects
//!   every limit, and hovers. [`GoToBestOptions::fixed_phases`] searches and flies the same way
//!   with the phases left fixed: what flight alone attains without channel knowledge.
//!
//! Phase-optimized phases see each slot's realized fading (instantaneous channel knowledge at
//! the RIS). The MDP's observation carries no channel state, so no policy of the paper's
//! design can match them. On the default scenario no constant phase vector gains more than a
//! few percent over action 0's, so the gap between the two go-to-best flights is the value of
//! that knowledge, not of flight.
//! - [`plan_cem`]: the cross-entropy method over the whole open-loop attitude sequence of an
//!   episode, scored by the simulator over a few fading seeds, with phase-optimized phases; a
//!   near-optimal plan, replayed by [`OpenLoop`].
//!
//! One file per part: `rollout.rs` (the `Policy` trait, `run_episode`, `evaluate`),
//! `go_to_best.rs`, `cem.rs` (the planner and `OpenLoop`) and `catalog.rs` (`Reference`,
//! `Hover`, `reference_table`).

mod catalog;
mod cem;
mod go_to_best;
mod rollout;

pub use catalog::*;
pub use cem::*;
pub use go_to_best::*;
pub use rollout::*;
