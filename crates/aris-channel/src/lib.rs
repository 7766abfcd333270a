//! Tilt-aware channels of an aerial RIS (ARIS): incidence angles, the Lambertian RIS gain,
//! Rician BS-RIS and RIS-user links, and the cascaded channel `V` seen by the base station.
//!
//! This crate implements sections II-D and II-E of the paper (eqs. 19-27): the RIS normal
//! tilts with the UAV's attitude, which changes both the angle-dependent gain (26) and the
//! phase progression of the LoS array responses. The result is the K×M matrix `V` (27) that
//! `aris-beamforming` precodes for. Several ARIS and a level (gimballed) RIS are supported.
//!
//! Main design decision: a [`ChannelWorkspace`] owns every buffer. [`ChannelWorkspace::realize`]
//! draws one slot's fading for given poses and users (the random part), and
//! [`ChannelWorkspace::cascade`] combines it with phase shifts into `V` (cheap, repeatable:
//! phase search re-uses one draw). After the first call neither allocates.
//!
//! Dependencies: `nalgebra` and `num-complex` (matrices of complex gains), `rand` and
//! `rand_chacha` (the seeded fading stream), `thiserror`, `aris-dynamics` for attitudes, and
//! `aris-normal` for normals: the workspace's own ziggurat rather than `rand_distr`, since the
//! per-slot draw of normals dominates a slot's cost and the ziggurat is the faster sampler
//! (`docs/benchmarks.md` has the measurement).
//!
//! ```
//! use aris_channel::{ArisPose, ChannelModel, ChannelParams, ChannelWorkspace, RisMount, channel_rng};
//! use aris_dynamics::{EulerAngles, Vec3};
//!
//! let model = ChannelModel::new(ChannelParams::default()).unwrap(); // paper defaults
//! let users = [Vec3::new(30.0, 40.0, 0.0), Vec3::new(120.0, 90.0, 0.0)];
//! let pose = ArisPose { position_m: Vec3::new(60.0, 60.0, 100.0), attitude: EulerAngles::LEVEL };
//! let mut ws = ChannelWorkspace::new(&model, users.len(), 1);
//! let mut rng = channel_rng(7);
//! let phases = [0.0; 4]; // one phase per sub-surface (N / Ñ = 40 / 10)
//! let slot = ws.draw(&model, &[pose], &users, &phases, RisMount::Tilted, &mut rng).unwrap();
//! assert_eq!(slot.v.shape(), (2, 8)); // K × M
//! assert!(slot.covered.iter().all(|&c| c)); // a level RIS above the users covers both
//! ```
#![deny(missing_docs)]

mod arrays;
mod error;
mod gain;
mod geometry;
mod model;

/// One N(0, 1) sample of the fading's sampler (re-exported from `aris-normal`).
pub use aris_normal::sample_standard_normal;
pub use arrays::{ula_response, upa_response};
pub use error::ChannelError;
pub use gain::ris_gain;
pub use geometry::{azimuth_elevation, cos_incidence, cos_incidence_closed_form, unit_direction};
pub use model::{
    ArisPose, CascadedChannel, ChannelModel, ChannelParams, ChannelRng, ChannelWorkspace, DirectLink, RisMount,
    cascaded_channel, channel_rng, fill_complex_normal,
};

/// Complex scalar type of channels.
pub use num_complex::Complex64;
