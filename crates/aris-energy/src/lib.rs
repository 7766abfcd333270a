//! Rotor power and flight energy of the quadrotor that carries the aerial RIS.
//!
//! The model is the paper's (9)-(13): at fixed height all four rotors spin at the same rate,
//! set by the thrust the attitude needs (6); each brushless motor's current and voltage follow
//! from its constants, and the flight power is a polynomial in `X = m g / (C_t cφ cθ)`. Tilting
//! costs power: the more the ARIS rolls or pitches, the more thrust holds the height.
//!
//! Main design decision: [`PowerModel`] folds the motor constants into the five coefficients
//! c0..c4 once (12), so the per-slot power (13) is a handful of multiplications; the per-rotor
//! path ([`PowerModel::rotor`]) is kept beside it as an independent check.
//!
//! Dependencies: `aris-dynamics` (attitude and airframe) and `thiserror`.
//!
//! ```
//! use aris_dynamics::EulerAngles;
//! use aris_energy::{EnergyBudget, PowerModel, flight_power};
//!
//! let model = PowerModel::paper_default();
//! let hover = flight_power(&model, &EulerAngles::LEVEL).unwrap();
//! assert!((hover - 274.46).abs() < 0.01); // watts
//!
//! let mut budget = EnergyBudget::new(9000.0).unwrap();
//! for _ in 0..60 {
//!     budget.consume(hover, 0.5).unwrap(); // 60 slots of 0.5 s
//! }
//! assert!((budget.used_j() - 8234.0).abs() < 1.0);
//! assert!(!budget.is_exhausted());
//! ```
#![deny(missing_docs)]

mod budget;
mod error;
mod power;

pub use budget::EnergyBudget;
pub use error::EnergyError;
pub use power::{MotorParams, PowerCoefficients, PowerModel, RotorState, flight_power};
