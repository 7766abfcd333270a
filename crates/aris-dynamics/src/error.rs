//! The error type of `aris-dynamics` and the scalar checks that every physics crate shares.

/// An invalid parameter or input, naming the field, its value and the rule it breaks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// A number that must be finite is NaN or infinite.
    #[error("`{field}` ({value}) must be finite")]
    NonFinite {
        /// Name of the offending field or argument.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A number breaks a range rule.
    #[error("`{field}` ({value}) {rule}")]
    OutOfRange {
        /// Name of the offending field or argument.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The rule, phrased to follow the value ("must be positive").
        rule: &'static str,
    },
}

/// Checks that `value` is finite.
pub fn finite(field: &'static str, value: f64) -> Result<f64, DynamicsError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(DynamicsError::NonFinite { field, value })
    }
}

/// Checks that `value` is finite and strictly positive.
pub fn positive(field: &'static str, value: f64) -> Result<f64, DynamicsError> {
    finite(field, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(DynamicsError::OutOfRange {
            field,
            value,
            rule: "must be positive",
        })
    }
}

/// Checks that `value` is finite and not negative.
pub fn non_negative(field: &'static str, value: f64) -> Result<f64, DynamicsError> {
    finite(field, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(DynamicsError::OutOfRange {
            field,
            value,
            rule: "must not be negative",
        })
    }
}
