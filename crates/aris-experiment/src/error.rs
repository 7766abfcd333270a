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
    /// The environment configuration is invalid or the environment refused a call.
    #[error("environment: {0}")]
    Env(String),
    /// Training or checkpointing failed.
    #[error("{0}")]
    Rl(String),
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
        matches!(self, ExpError::Invalid { .. } | ExpError::Parse(_) | ExpError::Env(_))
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
            other => ExpError::Rl(other.to_string()),
        }
    }
}
