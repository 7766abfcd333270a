//! The error type of `aris-channel`.

/// Invalid channel parameters or inputs, naming the field and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChannelError {
    /// A count is outside its range.
    #[error("`{field}` ({value}) {rule}")]
    InvalidCount {
        /// Name of the field or argument.
        field: &'static str,
        /// The value given.
        value: usize,
        /// The rule, phrased to follow the value.
        rule: &'static str,
    },
    /// N is not a multiple of Ñ.
    #[error("`n_elements` ({n_elements}) must be a multiple of `elements_per_subsurface` ({per_subsurface})")]
    Subsurfaces {
        /// N, RIS elements.
        n_elements: usize,
        /// Ñ, elements per sub-surface.
        per_subsurface: usize,
    },
    /// A slice argument has the wrong length.
    #[error("`{field}` has length {found}, expected {expected}")]
    LengthMismatch {
        /// Name of the argument.
        field: &'static str,
        /// Its length.
        found: usize,
        /// The length it must have.
        expected: usize,
    },
    /// A node sits exactly at the ARIS, so the direction between them is undefined.
    #[error("`{field}[{index}]` is at distance 0 from the ARIS; directions are undefined")]
    Coincident {
        /// Name of the argument holding the node.
        field: &'static str,
        /// Index of the node.
        index: usize,
    },
    /// A position has a NaN or infinite coordinate.
    #[error("`{field}[{index}]` has a coordinate {value}; positions must be finite")]
    InvalidPosition {
        /// Name of the argument holding the position.
        field: &'static str,
        /// Index of the position in that argument.
        index: usize,
        /// The offending coordinate.
        value: f64,
    },
    /// `cascade` was called before any successful `realize`.
    #[error("no channel has been realized yet: call `realize` before `cascade`")]
    NotRealized,
    /// `cascade` was given a model with other array sizes than the one `realize` used.
    #[error("the model passed to `cascade` has other array sizes than the one passed to `realize`")]
    ModelMismatch,
    /// A number or an attitude breaks its rule (NaN, infinite, out of range); the message
    /// names the field and the value.
    #[error(transparent)]
    Invalid(#[from] aris_dynamics::DynamicsError),
}

pub(crate) use aris_dynamics::check::{
    finite as check_finite, non_negative as check_non_negative, positive as check_positive,
};

pub(crate) fn check_vec3(field: &'static str, index: usize, p: &aris_dynamics::Vec3) -> Result<(), ChannelError> {
    match p.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(ChannelError::InvalidPosition { field, index, value }),
        None => Ok(()),
    }
}
