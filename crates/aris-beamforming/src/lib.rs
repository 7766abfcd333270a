//! Zero-forcing precoding with water-filling power allocation for a multi-antenna downlink.
//!
//! Given the effective channel `V ∈ C^{K×M}` (one row per single-antenna user, one column per
//! base-station antenna), this crate computes the zero-forcing precoder over a set of served
//! users, the optimal water-filling split of the transmit power among them (paper eqs. 32-34,
//! Algorithm 1), and the achievable rate (28) of any precoder. It depends on no other `aris`
//! crate: bring your own channel matrix.
//!
//! Main design decisions: the Gram matrix `V Vᴴ` is factored by a hand-written Cholesky
//! decomposition (users K <= M are few), its conditioning is checked on every call, and an
//! ill-conditioned set of users sheds its weakest user instead of returning NaN; the reusable
//! [`ZfWorkspace`] holds every buffer so that repeated solves allocate nothing.
//!
//! Dependencies: `nalgebra` (the channel and precoder matrices), `num-complex` and
//! `thiserror`; nothing else, so depending on this crate alone pulls in no RL, serde or burn.
//!
//! ```
//! use aris_beamforming::{zf_water_filling, sum_rate};
//! use aris_beamforming::nalgebra::DMatrix;
//! use num_complex::Complex64 as C;
//!
//! // Two users, three antennas, your own channel (any units consistent with the noise).
//! let v = DMatrix::from_row_slice(2, 3, &[
//!     C::new(1.0, 0.2), C::new(0.1, -0.3), C::new(0.0, 0.5),
//!     C::new(-0.2, 0.1), C::new(0.8, 0.0), C::new(0.3, 0.3),
//! ]);
//! let noise = 0.01;
//! let sol = zf_water_filling(&v, &[true, true], noise, 1.0).unwrap();
//! // The precoder spends exactly the power budget ...
//! let spent: f64 = sol.w.iter().map(|x| x.norm_sqr()).sum();
//! assert!((spent - 1.0).abs() < 1e-12);
//! // ... and rate (28) of the precoder equals the interference-free rates.
//! let total: f64 = sol.rates.iter().sum();
//! assert!((sum_rate(&v, &sol.w, noise).unwrap() - total).abs() < 1e-9);
//! ```
#![deny(missing_docs)]

mod error;
mod linalg;
mod rate;
mod water;
mod zf;

pub use error::BeamformingError;
pub use rate::{rates, sum_rate};
pub use water::{water_filling, water_filling_bisection, water_filling_bisection_guarded};
pub use zf::{PowerSolver, ZfOptions, ZfSolution, ZfWorkspace, zf_water_filling};

/// Complex scalar type of channels and precoders.
pub use num_complex::Complex64;

/// The `nalgebra` this crate's matrices come from, so that a downstream crate builds its
/// channel matrices with the same version without naming it in its own manifest.
pub use nalgebra;
