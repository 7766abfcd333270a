//! The error type of `aris-channel`.

/// Invalid channel parameters or inputs, naming the field and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChannelError {
    /// A number is NaN, infinite or outside its range.
    #[error("`{field}` ({value}) {rule}")]
    InvalidParameter {
        /// Name of the field or argument.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The rule, phrased to follow the value.
        rule: &'static str,
    },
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
    /// An attitude is invalid.
    #[error(transparent)]
    Dynamics(#[from] aris_dynamics::DynamicsError),
}

pub(crate) fn check_finite(field: &'static str, value: f64) -> Result<f64, ChannelError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ChannelError::InvalidParameter {
            field,
            value,
            rule: "must be finite",
        })
    }
}

pub(crate) fn check_non_negative(field: &'static str, value: f64) -> Result<f64, ChannelError> {
    check_finite(field, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(ChannelError::InvalidParameter {
            field,
            value,
            rule: "must not be negative",
        })
    }
}

pub(crate) fn check_positive(field: &'static str, value: f64) -> Result<f64, ChannelError> {
    check_finite(field, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(ChannelError::InvalidParameter {
            field,
            value,
            rule: "must be positive",
        })
    }
}

pub(crate) fn check_vec3(field: &'static str, index: usize, p: &aris_dynamics::Vec3) -> Result<(), ChannelError> {
    match p.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(ChannelError::InvalidPosition { field, index, value }),
        None => Ok(()),
    }
}
