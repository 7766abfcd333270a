//! Array responses: the BS uniform linear array and the RIS uniform planar array.

use aris_dynamics::Vec3;
use num_complex::Complex64 as C;
use std::f64::consts::PI;

/// BS ULA response along global x with half-wavelength spacing:
/// `a_B(u)_m = exp(jπ m u_x)`, m = 0..M-1 (specification section 6, *assumption*).
pub fn ula_response(direction: &Vec3, out: &mut [C]) {
    progression(PI * direction.x, out);
}

/// RIS UPA response with half-wavelength spacing to a unit direction `u_body` given in the
/// RIS body frame (ũ = Rᵀ u): `a_R(ũ)_{r,c} = exp(jπ (c ũ_x + r ũ_y))` for sub-surface row
/// r = 0..rows-1 and column c = 0..cols-1, stored at index `r·cols + c`.
///
/// # Panics
///
/// When `out.len() != rows · cols` (checked in release builds too).
pub fn upa_response(direction_body: &Vec3, rows: usize, cols: usize, out: &mut [C]) {
    assert_eq!(
        out.len(),
        rows * cols,
        "upa_response: `out` holds {} entries, the {rows}x{cols} array needs {}",
        out.len(),
        rows * cols
    );
    let col_step = C::from_polar(1.0, PI * direction_body.x);
    let row_step = C::from_polar(1.0, PI * direction_body.y);
    // The response is separable: each row is the column progression times the row phase.
    let mut row_phase = C::new(1.0, 0.0);
    for r in 0..rows {
        let mut z = row_phase;
        for o in &mut out[r * cols..(r + 1) * cols] {
            *o = z;
            z *= col_step;
        }
        row_phase *= row_step;
    }
}

/// Fills `out[m] = exp(j m phase)` by repeated multiplication (one sin/cos in all).
fn progression(phase: f64, out: &mut [C]) {
    let step = C::from_polar(1.0, phase);
    let mut z = C::new(1.0, 0.0);
    for o in out {
        *o = z;
        z *= step;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    #[should_panic(expected = "`out` holds 7 entries, the 2x4 array needs 8")]
    fn upa_refuses_a_short_buffer() {
        upa_response(&Vec3::new(0.3, 0.2, 0.9), 2, 4, &mut [C::default(); 7]);
    }

    #[test]
    #[should_panic(expected = "`out` holds 9 entries, the 2x4 array needs 8")]
    fn upa_refuses_a_long_buffer() {
        upa_response(&Vec3::new(0.3, 0.2, 0.9), 2, 4, &mut [C::default(); 9]);
    }

    #[test]
    fn responses_match_direct_exponentials() {
        let u = Vec3::new(0.3, -0.7, 0.648_074_069_840_786);
        let mut a = vec![C::default(); 8];
        ula_response(&u, &mut a);
        for (m, z) in a.iter().enumerate() {
            let e = C::from_polar(1.0, PI * m as f64 * u.x);
            assert_relative_eq!(z.re, e.re, epsilon = 1e-13);
            assert_relative_eq!(z.im, e.im, epsilon = 1e-13);
        }
        let mut r = vec![C::default(); 20 * 10];
        upa_response(&u, 20, 10, &mut r);
        for row in 0..20 {
            for col in 0..10 {
                let e = C::from_polar(1.0, PI * (col as f64 * u.x + row as f64 * u.y));
                let z = r[row * 10 + col];
                assert_relative_eq!(z.re, e.re, epsilon = 1e-12);
                assert_relative_eq!(z.im, e.im, epsilon = 1e-12);
                assert_relative_eq!(z.norm(), 1.0, epsilon = 1e-12);
            }
        }
    }
}
