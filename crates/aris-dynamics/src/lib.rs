//! Attitude and fixed-height flight of the quadrotor that carries the aerial RIS (ARIS).
//!
//! This crate is the first physics layer of `aris`: it turns Euler angles into a rotation and
//! a RIS normal (paper eqs. 15-19), attitude into horizontal acceleration at a fixed flight
//! height H (eqs. 4-8), and advances one time slot of the kinematics (eqs. 36-38), keeping the
//! attitude inside its safety limits and the position inside the flight region.
//!
//! Main design decision: the state is split into *parameters* ([`Airframe`],
//! [`AttitudeLimits`], [`Region`]) that are validated once when a [`SlotDynamics`] is built, and
//! a small `Copy` [`FlightState`] that the hot path advances without allocating or
//! re-validating. The crate knows nothing of channels, energy, learning or files.
//!
//! Dependencies: `nalgebra` (vectors and rotations, re-exported from [`math`]) and `thiserror`.
//!
//! ```
//! use aris_dynamics::{EulerAngles, FlightState, SlotDynamics, Vec2, Vec3};
//!
//! let dynamics = SlotDynamics::paper_default();
//! let start = FlightState::at_rest(Vec3::new(20.0, 20.0, 100.0));
//! // Pitch forward by the largest allowed step (pi/12) and fly one 0.5 s slot.
//! let out = dynamics
//!     .step(&start, &EulerAngles::new(0.0, std::f64::consts::PI / 12.0, 0.0))
//!     .unwrap();
//! assert!(out.state.position_m.x > 20.0); // positive pitch accelerates along +x (yaw 0)
//! assert_eq!(out.state.position_m.z, 100.0); // the height never changes
//! ```
#![deny(missing_docs)]

mod airframe;
mod attitude;
mod error;
mod kinematics;
pub mod math;
mod region;
mod safety;

pub use airframe::Airframe;
pub use attitude::{AngleRole, AttitudeLimits, EulerAngles, MIN_TILT_COSINE};
pub use error::DynamicsError;

/// Scalar checks shared by the physics crates: each returns the value or a [`DynamicsError`]
/// that names the field, the value and the rule.
pub mod check {
    pub use crate::error::{finite, non_negative, positive};
}
pub use kinematics::{FlightState, SlotDynamics, SlotOutcome};
pub use math::{Real, Rot3, Vec2, Vec3};
pub use region::{Projection, Region};
pub use safety::{BRAKE_FRACTION, MotionLimits, REACTION_SLOTS, SafeChange};
