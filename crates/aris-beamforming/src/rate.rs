//! The achievable rate (28) of any precoder.

use crate::error::{BeamformingError, check_matrix, check_noise};
use nalgebra::DMatrix;
use num_complex::Complex64 as C;

/// Rate of each user for channel `v` (K×M) and precoder `w` (M×K), bits/s/Hz (28):
///
/// ```text
/// R_k = log2(1 + |v_k w_k|² / (Σ_{j≠k} |v_k w_j|² + σ²))
/// ```
pub fn rates(v: &DMatrix<C>, w: &DMatrix<C>, noise: f64) -> Result<Vec<f64>, BeamformingError> {
    check_shapes(v, w, noise)?;
    let mut out = vec![0.0; v.nrows()];
    rates_into(v, w, noise, &mut out);
    Ok(out)
}

/// Sum of the rates (28) over the users, bits/s/Hz.
pub fn sum_rate(v: &DMatrix<C>, w: &DMatrix<C>, noise: f64) -> Result<f64, BeamformingError> {
    Ok(rates(v, w, noise)?.iter().sum())
}

fn check_shapes(v: &DMatrix<C>, w: &DMatrix<C>, noise: f64) -> Result<(), BeamformingError> {
    let (k, m) = v.shape();
    if k == 0 {
        return Err(BeamformingError::Empty { field: "v" });
    }
    if w.shape() != (m, k) {
        return Err(BeamformingError::ShapeMismatch {
            field: "w",
            found: w.shape(),
            expected: (m, k),
        });
    }
    check_noise(noise)?;
    check_matrix("v", v)?;
    check_matrix("w", w)
}

/// (28) into `out` (len K); inputs already validated.
pub(crate) fn rates_into(v: &DMatrix<C>, w: &DMatrix<C>, noise: f64, out: &mut [f64]) {
    let (k, m) = v.shape();
    for (row, r) in out.iter_mut().enumerate() {
        let mut signal = 0.0;
        let mut interference = 0.0;
        for col in 0..k {
            let mut s = C::new(0.0, 0.0);
            for a in 0..m {
                s += v[(row, a)] * w[(a, col)];
            }
            if col == row {
                signal = s.norm_sqr()
            } else {
                interference += s.norm_sqr()
            }
        }
        *r = (1.0 + signal / (interference + noise)).log2(); // (28)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn hand_rates() {
        // Identity channel, matched-filter precoder with cross-talk 0.5 into user 1.
        let v = DMatrix::from_row_slice(
            2,
            2,
            &[C::new(1.0, 0.0), C::new(0.0, 0.0), C::new(0.5, 0.0), C::new(1.0, 0.0)],
        );
        let w = DMatrix::from_row_slice(
            2,
            2,
            &[C::new(1.0, 0.0), C::new(0.0, 0.0), C::new(0.0, 0.0), C::new(1.0, 0.0)],
        );
        let r = rates(&v, &w, 0.25).unwrap();
        assert_relative_eq!(r[0], (1.0f64 + 1.0 / 0.25).log2(), epsilon = 1e-12);
        assert_relative_eq!(r[1], (1.0f64 + 1.0 / (0.25 + 0.25)).log2(), epsilon = 1e-12);
        assert_relative_eq!(sum_rate(&v, &w, 0.25).unwrap(), r[0] + r[1], epsilon = 1e-12);
    }

    #[test]
    fn rejects_bad_shapes() {
        let v = DMatrix::from_element(2, 3, C::new(1.0, 0.0));
        let w = DMatrix::from_element(2, 3, C::new(1.0, 0.0));
        assert_eq!(
            rates(&v, &w, 1.0).unwrap_err().to_string(),
            "`w` has shape (2, 3), expected (3, 2)"
        );
        assert!(rates(&v, &w.transpose(), f64::NAN).is_err());
    }
}
