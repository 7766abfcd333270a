//! Errors of `aris-env`: configuration errors (at load) and environment errors (per call).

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
    #[error("in [{section}]: {message}")]
    Physics {
        /// The TOML section.
        section: &'static str,
        /// The physics crate's message (it names the field and the value).
        message: String,
    },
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
    Physics(String),
}
