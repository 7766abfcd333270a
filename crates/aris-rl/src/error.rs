//! The error type of `aris-rl`.

/// What can go wrong while training, evaluating or checkpointing.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RlError {
    /// The environment refused a call or failed in a slot.
    #[error("environment: {0}")]
    Env(aris_env::EnvError),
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
    /// A slice given to an agent has another length than the agent was built for.
    #[error("the {what} has {len} entries; the agent was built for {expected}")]
    Length {
        /// Which slice.
        what: &'static str,
        /// Its length.
        len: usize,
        /// The agent's.
        expected: usize,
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

/// Ok when every member's loss in `values` is finite, else [`RlError::NonFinite`] naming the
/// loss, the first bad value and the step: every loss is checked before its optimizer step.
pub(crate) fn check_losses(what: &'static str, values: &[f64], step: u64) -> Result<(), RlError> {
    match values.iter().find(|v| !v.is_finite()) {
        None => Ok(()),
        Some(&value) => Err(RlError::NonFinite { what, value, step }),
    }
}

/// `Ok` when `ok`, else a [`RlError::Config`] naming `field`, its `value` and the `rule` it
/// breaks: the one shape of every configuration check.
pub(crate) fn ensure(
    ok: bool,
    field: &'static str,
    value: impl std::fmt::Display,
    rule: &'static str,
) -> Result<(), RlError> {
    if ok {
        Ok(())
    } else {
        Err(RlError::Config {
            field,
            value: value.to_string(),
            rule,
        })
    }
}

/// `Ok` when `v` is finite and positive, else a [`RlError::Config`] naming `field`.
pub(crate) fn check_positive(field: &'static str, v: f64) -> Result<(), RlError> {
    ensure(v.is_finite() && v > 0.0, field, v, "must be finite and positive")
}

/// `Ok` when `v` is finite and not negative.
pub(crate) fn check_non_negative(field: &'static str, v: f64) -> Result<(), RlError> {
    ensure(v.is_finite() && v >= 0.0, field, v, "must be finite and not negative")
}

/// `Ok` when `v` lies in `[0, 1]`.
pub(crate) fn check_unit(field: &'static str, v: f64) -> Result<(), RlError> {
    ensure((0.0..=1.0).contains(&v), field, v, "must lie in [0, 1]")
}

/// `Ok` when every width is positive and there is at least one.
pub(crate) fn check_hidden(hidden: &[usize]) -> Result<(), RlError> {
    let ok = !hidden.is_empty() && !hidden.contains(&0);
    ensure(
        ok,
        "hidden",
        format!("{hidden:?}"),
        "must list at least one positive width",
    )
}
