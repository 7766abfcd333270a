//! Mass and drag of the quadrotor, and its horizontal acceleration at fixed height.

use crate::attitude::EulerAngles;
use crate::error::{DynamicsError, finite, non_negative, positive};
use crate::math::{Real, Vec2};

/// Mass, gravity and drag of the airframe (paper Table II).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Airframe {
    /// Total mass m, kilograms (UAV and RIS).
    pub mass_kg: Real,
    /// Gravitational acceleration g, m/s².
    pub gravity_mps2: Real,
    /// Drag coefficient C_dx along x, kg/m (force = C_d v |v|).
    pub drag_x: Real,
    /// Drag coefficient C_dy along y, kg/m.
    pub drag_y: Real,
    /// Drag coefficient C_dz along z, kg/m. Unused at fixed height (v_z = 0), kept for
    /// completeness of the parameter set.
    pub drag_z: Real,
}

impl Default for Airframe {
    /// The paper's airframe: m = 3 kg, g = 9.81 m/s², C_dx = C_dy = 0.11, C_dz = 0.2.
    fn default() -> Self {
        Self {
            mass_kg: 3.0,
            gravity_mps2: 9.81,
            drag_x: 0.11,
            drag_y: 0.11,
            drag_z: 0.2,
        }
    }
}

impl Airframe {
    /// Checks that mass and gravity are positive and the drag coefficients non-negative.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        positive("mass_kg", self.mass_kg)?;
        positive("gravity_mps2", self.gravity_mps2)?;
        non_negative("drag_x", self.drag_x)?;
        non_negative("drag_y", self.drag_y)?;
        non_negative("drag_z", self.drag_z)?;
        Ok(())
    }

    /// Weight m·g, newtons.
    pub fn weight_n(&self) -> Real {
        self.mass_kg * self.gravity_mps2
    }

    /// Total thrust that holds the height at this attitude, `F_tot = m g / (cφ cθ)` (6), newtons.
    /// An error for a non-finite attitude or one outside the models' domain
    /// ([`MIN_TILT_COSINE`](crate::MIN_TILT_COSINE)).
    pub fn hover_thrust_n(&self, attitude: &EulerAngles) -> Result<Real, DynamicsError> {
        Ok(self.weight_n() / attitude.checked_tilt_cosine()?)
    }

    /// Horizontal acceleration at fixed height with quadratic drag, m/s² (7, 8 corrected):
    ///
    /// ```text
    /// a_x = g (cψ tanθ + sψ tanφ / cθ) - C_dx v_x |v_x| / m
    /// a_y = g (sψ tanθ - cψ tanφ / cθ) - C_dy v_y |v_y| / m
    /// ```
    ///
    /// The paper's (7) carries `- g tanθ cosψ`; its own (4) gives `+`, as does (8)
    /// (specification section 12, item 2). Positive pitch at yaw 0 accelerates along +x.
    /// An error for a non-finite attitude or velocity, or an attitude outside the models'
    /// domain ([`MIN_TILT_COSINE`](crate::MIN_TILT_COSINE)).
    pub fn horizontal_acceleration(&self, attitude: &EulerAngles, velocity_mps: Vec2) -> Result<Vec2, DynamicsError> {
        attitude.checked_tilt_cosine()?;
        finite("velocity_mps.x", velocity_mps.x)?;
        finite("velocity_mps.y", velocity_mps.y)?;
        Ok(self.acceleration(attitude, velocity_mps))
    }

    /// [`Airframe::horizontal_acceleration`] without the checks, for attitudes that valid
    /// [`AttitudeLimits`](crate::AttitudeLimits) produced and finite velocities (the slot
    /// step and the safe layer check both).
    pub(crate) fn acceleration(&self, attitude: &EulerAngles, velocity_mps: Vec2) -> Vec2 {
        let g = self.gravity_mps2;
        let (sy, cy) = attitude.yaw.sin_cos();
        let tan_p = attitude.pitch.tan();
        let tan_r_over_cp = attitude.roll.tan() / attitude.pitch.cos();
        let m = self.mass_kg;
        Vec2::new(
            g * (cy * tan_p + sy * tan_r_over_cp) - self.drag_x * velocity_mps.x * velocity_mps.x.abs() / m, // (7)
            g * (sy * tan_p - cy * tan_r_over_cp) - self.drag_y * velocity_mps.y * velocity_mps.y.abs() / m, // (8)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    proptest! {
        /// Without drag the horizontal acceleration is the horizontal part of the thrust
        /// vector F_tot · R · e_z divided by m (4), given the vertical part cancels gravity.
        #[test]
        fn acceleration_is_thrust_direction(r in -0.78f64..0.78, p in -0.78f64..0.78, y in 0.0f64..std::f64::consts::TAU) {
            let air = Airframe::default();
            let att = EulerAngles::new(r, p, y);
            let thrust = att.rotation() * Vec3::z() * air.hover_thrust_n(&att).unwrap() / air.mass_kg;
            let a = air.horizontal_acceleration(&att, Vec2::zeros()).unwrap();
            prop_assert!((a.x - thrust.x).abs() < 1e-9);
            prop_assert!((a.y - thrust.y).abs() < 1e-9);
            prop_assert!((thrust.z - air.gravity_mps2).abs() < 1e-9);
        }

        /// The checked models answer inside their domain and refuse outside it: an error,
        /// never an unbounded number.
        #[test]
        fn acceleration_and_thrust_refuse_outside_the_domain(r in -1.6f64..1.6, p in -1.6f64..1.6, y in -7.0f64..7.0) {
            let air = Airframe::default();
            let att = EulerAngles::new(r, p, y);
            let inside = att.tilt_cosine() >= crate::MIN_TILT_COSINE;
            let a = air.horizontal_acceleration(&att, Vec2::new(3.0, -4.0));
            prop_assert_eq!(a.is_ok(), inside);
            prop_assert_eq!(air.hover_thrust_n(&att).is_ok(), inside);
            if let Ok(a) = a {
                // ‖a‖ ≤ g tan(tilt) + drag, with cos(tilt) ≥ 0.05.
                prop_assert!(a.norm() < 9.81 * 20.0 + 10.0);
            }
        }

        /// Drag always opposes the velocity.
        #[test]
        fn drag_opposes_motion(vx in -20.0f64..20.0, vy in -20.0f64..20.0) {
            let air = Airframe::default();
            let a = air.horizontal_acceleration(&EulerAngles::LEVEL, Vec2::new(vx, vy)).unwrap();
            prop_assert!(a.x * vx <= 0.0 && a.y * vy <= 0.0);
        }
    }

    #[test]
    fn bad_inputs_are_errors() {
        let air = Airframe::default();
        let half_pi = EulerAngles::new(0.0, std::f64::consts::FRAC_PI_2, 0.0);
        let e = air.horizontal_acceleration(&half_pi, Vec2::zeros()).unwrap_err();
        assert!(e.to_string().starts_with("`tilt_cosine`"), "{e}");
        assert!(air.hover_thrust_n(&half_pi).is_err());
        let e = air
            .horizontal_acceleration(&EulerAngles::LEVEL, Vec2::new(f64::NAN, 0.0))
            .unwrap_err();
        assert_eq!(e.to_string(), "`velocity_mps.x` (NaN) must be finite");
        let e = air
            .horizontal_acceleration(&EulerAngles::new(0.0, f64::INFINITY, 0.0), Vec2::zeros())
            .unwrap_err();
        assert_eq!(e.to_string(), "`pitch_rad` (inf) must be finite");
        // Limits whose corner leaves the domain are refused.
        let limits = crate::AttitudeLimits {
            max_roll_rad: 1.5,
            max_pitch_rad: 1.5,
            ..crate::AttitudeLimits::default()
        };
        assert!(limits.validate().unwrap_err().to_string().starts_with("`max_roll_rad`"));
    }

    #[test]
    fn hand_values() {
        let air = Airframe::default();
        // Pitch π/12 at yaw 0: a_x = g tan(π/12) = 2.6286 m/s².
        let a = air
            .horizontal_acceleration(&EulerAngles::new(0.0, std::f64::consts::PI / 12.0, 0.0), Vec2::zeros())
            .unwrap();
        assert_relative_eq!(a.x, 9.81 * (std::f64::consts::PI / 12.0).tan(), epsilon = 1e-12);
        assert_relative_eq!(a.y, 0.0, epsilon = 1e-12);
        // Level at 10 m/s along x: drag 0.11 · 100 / 3 = 3.6667 m/s².
        let a = air
            .horizontal_acceleration(&EulerAngles::LEVEL, Vec2::new(10.0, 0.0))
            .unwrap();
        assert_relative_eq!(a.x, -0.11 * 100.0 / 3.0, epsilon = 1e-12);
        assert_relative_eq!(air.hover_thrust_n(&EulerAngles::LEVEL).unwrap(), 29.43, epsilon = 1e-12);
    }

    #[test]
    fn rejects_bad_airframe() {
        let e = Airframe {
            mass_kg: -3.0,
            ..Default::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.to_string(), "`mass_kg` (-3) must be positive");
        let e = Airframe {
            drag_y: f64::INFINITY,
            ..Default::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.to_string(), "`drag_y` (inf) must be finite");
    }
}
