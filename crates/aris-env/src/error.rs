//! Errors of `aris-env`: configuration errors (at load) and environment errors (per call).
//! A physics crate's error is carried whole ([`PhysicsError`]), so `source()` reaches it and a
//! caller can match on the field it names.

use aris_beamforming::BeamformingError;
use aris_channel::ChannelError;
use aris_dynamics::DynamicsError;
use aris_energy::EnergyError;

/// An error of one of the physics crates.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PhysicsError {
    /// Flight dynamics (`aris-dynamics`).
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// Rotor power and energy (`aris-energy`).
    #[error(transparent)]
    Energy(#[from] EnergyError),
    /// The channel (`aris-channel`).
    #[error(transparent)]
    Channel(#[from] ChannelError),
    /// Zero forcing and water-filling (`aris-beamforming`).
    #[error(transparent)]
    Beamforming(#[from] BeamformingError),
}

/// A configuration value that breaks its rule, or a configuration file that cannot be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A field breaks its rule. `field` is the dotted path in the TOML file.
    #[error("`{field}` ({value}) {rule}")]
    Invalid {
        /// Dotted path of the field, e.g. `scenario.k_users`.
        field: &'static str,
        /// The value given, as written.
        value: String,
        /// The rule, phrased to follow the value.
        rule: String,
    },
    /// A physics crate rejected the values of one section.
    #[error("in [{section}]: {source}")]
    Physics {
        /// The TOML section.
        section: &'static str,
        /// The physics crate's error (it names the field and the value).
        source: PhysicsError,
    },
    /// The shaping potential's hover-rate map (`mdp.shaping_slots`) could not be built.
    #[error("`mdp.shaping_slots`: building the hover-rate map of the shaping potential: {0}")]
    RateMap(#[source] Box<EnvError>),
    /// The configuration needs more memory than the limit allows (refused before anything is
    /// allocated; [`crate::MemoryEstimate`]).
    #[error("{0}")]
    TooLarge(Box<MemoryRefusal>),
    /// The TOML text could not be parsed or holds an unknown field.
    #[error("config file: {0}")]
    Parse(String),
    /// The file could not be read or written.
    #[error("config file `{path}`: {message}")]
    Io {
        /// The path.
        path: String,
        /// What went wrong.
        message: String,
    },
}

/// What [`ConfigError::TooLarge`] says: the field that sizes the largest part of a
/// configuration's memory most, the estimate, the part and the limit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "`{field}` ({value}): the configuration needs about {estimate} of memory, over the limit of {limit} \
     ({limit_from}; set ARIS_MEMORY_LIMIT, e.g. ARIS_MEMORY_LIMIT=64GiB, to change it); its largest part is {part}"
)]
pub struct MemoryRefusal {
    /// The dotted field that sizes the largest part most.
    pub field: &'static str,
    /// Its value.
    pub value: String,
    /// The whole estimate, e.g. `640.0 GB`.
    pub estimate: String,
    /// The largest part, its sizes and bytes.
    pub part: String,
    /// The limit, e.g. `22.1 GB`.
    pub limit: String,
    /// Where the limit comes from (`available memory`, `ARIS_MEMORY_LIMIT`).
    pub limit_from: &'static str,
}

/// An invalid call to the environment.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnvError {
    /// The action has the wrong length.
    #[error("`action` has length {found}, expected {expected} for this scheme")]
    ActionLength {
        /// Its length.
        found: usize,
        /// The action dimension.
        expected: usize,
    },
    /// An action entry is NaN, infinite or outside [-1, 1].
    #[error("`action[{index}]` ({value}) must be finite and lie in [-1, 1]")]
    ActionRange {
        /// Position in the action vector.
        index: usize,
        /// The value.
        value: f64,
    },
    /// `step` was called before `reset` or after the episode ended.
    #[error("the episode is over or was never started: call `reset` first")]
    NeedsReset,
    /// The physics rejected a state (should not happen with a validated config).
    #[error("physics: {0}")]
    Physics(#[from] PhysicsError),
    /// An environment built for another phase design (`ArisEnv::with_design`) was refused.
    #[error("an environment of another phase design: {0}")]
    Config(#[source] Box<ConfigError>),
    /// A list of positions of the wrong length.
    #[error("`positions_xy` has {found} entries, expected {expected} (one per ARIS)")]
    PositionsLength {
        /// Its length.
        found: usize,
        /// The number of ARIS.
        expected: usize,
    },
}

macro_rules! physics_into_env_error {
    ($($t:ty),*) => {
        $(impl From<$t> for EnvError {
            fn from(e: $t) -> Self {
                EnvError::Physics(e.into())
            }
        })*
    };
}
physics_into_env_error!(DynamicsError, EnergyError, ChannelError, BeamformingError);
