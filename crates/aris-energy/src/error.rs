//! The error type of `aris-energy`.

use aris_dynamics::DynamicsError;

/// An invalid parameter or input, naming the field, its value and the rule it breaks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnergyError {
    /// A value breaks its rule (NaN, infinite, out of range); the message names the field.
    #[error(transparent)]
    Invalid(#[from] DynamicsError),
}

pub(crate) use aris_dynamics::check::{non_negative, positive};

/// An error for a value that breaks a rule specific to this crate.
pub(crate) fn rule(field: &'static str, value: f64, rule: &'static str) -> EnergyError {
    EnergyError::Invalid(DynamicsError::OutOfRange { field, value, rule })
}
