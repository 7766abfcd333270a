//! The error type of `aris-experiment`.

/// What can go wrong while setting up, running or evaluating an experiment. Every message is
/// one line naming the field, file or value at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExpError {
    /// A configuration value breaks its rule.
    #[error("`{field}` ({value}) {rule}")]
    Invalid {
        /// The dotted field or command-line option.
        field: String,
        /// The value as given.
        value: String,
        /// The rule it breaks.
        rule: String,
    },
    /// A configuration file or override is not valid TOML for the run configuration.
    #[error("configuration: {0}")]
    Parse(String),
    /// The environment's configuration breaks a rule (the user's input).
    #[error("environment: {0}")]
    Config(aris_env::ConfigError),
    /// A value outside its physical range, refused unless `run.allow_unphysical` (the user's
    /// input).
    #[error("environment: {0}; to run it anyway: --allow-unphysical (or run.allow_unphysical = true)")]
    Unphysical(aris_env::ConfigError),
    /// The environment failed while running (a physics failure in a slot).
    #[error("environment: {0}")]
    Env(aris_env::EnvError),
    /// Training, evaluating or checkpointing failed (a non-finite loss, a corrupted file).
    #[error("{0}")]
    Rl(aris_rl::RlError),
    /// A policy that does not fit the environment or figure it is used with.
    #[error("{0}")]
    Mismatch(String),
    /// A file could not be read or written.
    #[error("`{path}`: {message}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

impl ExpError {
    /// An I/O error on `path`.
    pub fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        ExpError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }

    /// Whether the error is the user's input (exit code 2) rather than a failure while running.
    pub fn is_usage(&self) -> bool {
        match self {
            ExpError::Invalid { .. } | ExpError::Parse(_) | ExpError::Config(_) | ExpError::Unphysical(_) => true,
            // An environment error reached through training is a runtime failure too.
            ExpError::Env(_) | ExpError::Rl(_) | ExpError::Mismatch(_) | ExpError::Io { .. } => false,
        }
    }
}

impl From<aris_env::ConfigError> for ExpError {
    fn from(e: aris_env::ConfigError) -> Self {
        ExpError::Config(e)
    }
}

impl From<aris_env::UnknownName> for ExpError {
    fn from(e: aris_env::UnknownName) -> Self {
        ExpError::Invalid {
            field: e.field.into(),
            value: e.value.clone(),
            rule: e.rule(),
        }
    }
}

impl From<aris_env::EnvError> for ExpError {
    fn from(e: aris_env::EnvError) -> Self {
        ExpError::Env(e)
    }
}

impl From<aris_rl::RlError> for ExpError {
    fn from(e: aris_rl::RlError) -> Self {
        match e {
            // A hyperparameter's rule is the user's input, named as the configuration names it.
            aris_rl::RlError::Config { field, value, rule } => ExpError::Invalid {
                field: field.into(),
                value,
                rule: rule.into(),
            },
            other => ExpError::Rl(other),
        }
    }
}
