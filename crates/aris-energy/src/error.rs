//! The error type of `aris-energy`.

/// An invalid parameter or input, naming the field, its value and the rule it breaks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnergyError {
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
        /// The rule, phrased to follow the value.
        rule: &'static str,
    },
    /// The airframe parameters are invalid.
    #[error(transparent)]
    Airframe(#[from] aris_dynamics::DynamicsError),
}

pub(crate) fn finite(field: &'static str, value: f64) -> Result<f64, EnergyError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(EnergyError::NonFinite { field, value })
    }
}

pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, EnergyError> {
    finite(field, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(EnergyError::OutOfRange {
            field,
            value,
            rule: "must be positive",
        })
    }
}

pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64, EnergyError> {
    finite(field, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(EnergyError::OutOfRange {
            field,
            value,
            rule: "must not be negative",
        })
    }
}
