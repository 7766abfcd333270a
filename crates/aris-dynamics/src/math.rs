//! Scalar and vector types shared by every `aris` physics crate.
//!
//! All physics runs in `f64` ([`Real`]); `nalgebra` is re-exported once here so that downstream
//! crates name the same version.

pub use nalgebra;

/// The scalar type of the physics.
pub type Real = f64;
/// A horizontal vector (x, y), metres or metres per second.
pub type Vec2 = nalgebra::Vector2<Real>;
/// A vector in the global frame (x east, y north, z up), metres.
pub type Vec3 = nalgebra::Vector3<Real>;
/// A proper rotation (body frame to global frame).
pub type Rot3 = nalgebra::Rotation3<Real>;

/// Wraps an angle into `[0, 2π)`.
///
/// Returns exactly `0.0` for inputs that would round to `2π`, so that the result is always
/// strictly below `2π`.
pub fn wrap_two_pi(angle_rad: Real) -> Real {
    let two_pi = std::f64::consts::TAU;
    let wrapped = angle_rad.rem_euclid(two_pi);
    if wrapped >= two_pi { 0.0 } else { wrapped }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, TAU};

    #[test]
    fn wrap_keeps_range() {
        for a in [-TAU, -PI, -1e-18, 0.0, 1.0, TAU, 3.0 * TAU + 0.5, 1e9] {
            let w = wrap_two_pi(a);
            assert!((0.0..TAU).contains(&w), "{a} -> {w}");
        }
        approx::assert_relative_eq!(wrap_two_pi(TAU + 0.5), 0.5, epsilon = 1e-12);
        approx::assert_relative_eq!(wrap_two_pi(-0.5), TAU - 0.5, epsilon = 1e-12);
    }
}
