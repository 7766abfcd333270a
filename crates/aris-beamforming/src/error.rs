//! The error type of `aris-beamforming`.

/// Invalid input to a beamforming routine, naming the argument and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BeamformingError {
    /// A scalar argument is NaN, infinite or outside its range.
    #[error("`{field}` ({value}) {rule}")]
    InvalidScalar {
        /// Name of the argument.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The rule, phrased to follow the value.
        rule: &'static str,
    },
    /// An entry of a slice or matrix argument is NaN, infinite or outside its range.
    #[error("`{field}[{index}]` ({value}) {rule}")]
    InvalidEntry {
        /// Name of the argument.
        field: &'static str,
        /// Position of the entry (row-major for a matrix: `row * cols + col`).
        index: usize,
        /// The offending value (the real or imaginary part for a complex entry).
        value: f64,
        /// The rule, phrased to follow the value.
        rule: &'static str,
    },
    /// An argument that must hold at least one user holds none.
    #[error("`{field}` is empty: at least one user is needed")]
    Empty {
        /// Name of the argument.
        field: &'static str,
    },
    /// More users than antennas: zero forcing needs K <= M.
    #[error("`users` ({users}) must not exceed `antennas` ({antennas}) for zero forcing")]
    TooManyUsers {
        /// Rows of the channel matrix (K).
        users: usize,
        /// Columns of the channel matrix (M).
        antennas: usize,
    },
    /// Two arguments' shapes do not fit together.
    #[error("`{field}` has shape {found:?}, expected {expected:?}")]
    ShapeMismatch {
        /// Name of the argument with the wrong shape.
        field: &'static str,
        /// Its shape (rows, cols); a slice is (len, 1).
        found: (usize, usize),
        /// The shape it must have.
        expected: (usize, usize),
    },
}

pub(crate) fn check_noise(noise: f64) -> Result<(), BeamformingError> {
    if !noise.is_finite() || noise <= 0.0 {
        return Err(BeamformingError::InvalidScalar {
            field: "noise",
            value: noise,
            rule: "must be finite and positive (watts)",
        });
    }
    Ok(())
}

pub(crate) fn check_power(power: f64) -> Result<(), BeamformingError> {
    if !power.is_finite() || power < 0.0 {
        return Err(BeamformingError::InvalidScalar {
            field: "power",
            value: power,
            rule: "must be finite and not negative (watts)",
        });
    }
    Ok(())
}

pub(crate) fn check_matrix(
    field: &'static str,
    m: &nalgebra::DMatrix<num_complex::Complex64>,
) -> Result<(), BeamformingError> {
    let cols = m.ncols();
    for (i, z) in m.iter().enumerate() {
        // nalgebra stores column-major; report the row-major index users read.
        let (r, c) = (i % m.nrows(), i / m.nrows());
        for part in [z.re, z.im] {
            if !part.is_finite() {
                return Err(BeamformingError::InvalidEntry {
                    field,
                    index: r * cols + c,
                    value: part,
                    rule: "must be finite",
                });
            }
        }
    }
    Ok(())
}
