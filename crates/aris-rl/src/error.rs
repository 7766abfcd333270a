//! The error type of `aris-rl`.

/// What can go wrong while training, evaluating or checkpointing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RlError {
    /// The environment refused a call.
    #[error("environment: {0}")]
    Env(String),
    /// A loss became NaN or infinite; training stopped. The last good checkpoint is kept.
    #[error("non-finite {what} ({value}) at step {step}: training stopped; the last good checkpoint is kept")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The environment step.
        step: u64,
    },
    /// A hyperparameter breaks its rule.
    #[error("`{field}` ({value}) {rule}")]
    Config {
        /// The field.
        field: &'static str,
        /// The value as written.
        value: String,
        /// The rule.
        rule: &'static str,
    },
    /// A checkpoint could not be written or read.
    #[error("checkpoint `{path}`: {message}")]
    Checkpoint {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}
