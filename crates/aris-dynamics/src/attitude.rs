//! Euler angles, the body-to-global rotation, the RIS normal and the attitude limits.

use crate::error::{DynamicsError, finite, non_negative, positive};
use crate::math::{Real, Rot3, Vec3, wrap_two_pi};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// The smallest `cos φ · cos θ` the thrust (6), acceleration (7)-(8) and power (13) models
/// accept: a tilt of 87°, where holding the height takes 20 times the weight in thrust. No
/// multirotor flies there, and beyond it the formulas give numbers without physical meaning
/// (at f64's π/2 pitch, 1.6e17 m/s²); the checked functions return an error instead, and
/// [`AttitudeLimits::validate`] keeps every reachable attitude inside.
pub const MIN_TILT_COSINE: Real = 0.05;

/// Attitude of the ARIS: roll φ, pitch θ and yaw ψ in radians (paper Section II-B).
///
/// The rotation applies roll about x, then pitch about y, then yaw about z, all about the
/// global axes: `R = Rz(ψ) · Ry(θ) · Rx(φ)` (18).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EulerAngles {
    /// Roll φ about the x axis, radians.
    pub roll: Real,
    /// Pitch θ about the y axis, radians.
    pub pitch: Real,
    /// Yaw ψ about the z axis, radians.
    pub yaw: Real,
}

impl EulerAngles {
    /// Level attitude, heading along +x.
    pub const LEVEL: EulerAngles = EulerAngles {
        roll: 0.0,
        pitch: 0.0,
        yaw: 0.0,
    };

    /// Creates an attitude from roll, pitch and yaw in radians.
    pub const fn new(roll: Real, pitch: Real, yaw: Real) -> Self {
        Self { roll, pitch, yaw }
    }

    /// The body-to-global rotation `R = Rz(ψ) Ry(θ) Rx(φ)` (18).
    ///
    /// The paper's (15) and (16) swap the names of Rx and Ry (specification section 12,
    /// item 3); the product itself, (18), is the standard Z-Y-X one used here, which is
    /// `nalgebra`'s `Rotation3::from_euler_angles(roll, pitch, yaw)`.
    pub fn rotation(&self) -> Rot3 {
        Rot3::from_euler_angles(self.roll, self.pitch, self.yaw)
    }

    /// The unit normal of the RIS in the global frame, `e⊥ = R · (0, 0, -1)ᵀ` (19).
    ///
    /// Written out (with the misprint of (19) corrected: its second terms carry sin φ):
    /// `-(cψ sθ cφ + sψ sφ, sψ sθ cφ - cψ sφ, cφ cθ)`. A level RIS faces straight down.
    pub fn ris_normal(&self) -> Vec3 {
        let (sr, cr) = self.roll.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        let (sy, cy) = self.yaw.sin_cos();
        // (19), corrected.
        -Vec3::new(cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cr * cp)
    }

    /// `cos φ · cos θ`, the factor by which tilt reduces the vertical thrust (6).
    pub fn tilt_cosine(&self) -> Real {
        self.roll.cos() * self.pitch.cos()
    }

    /// `cos φ · cos θ` when the attitude is finite and inside the models' domain
    /// ([`MIN_TILT_COSINE`]), an error naming the field otherwise.
    pub fn checked_tilt_cosine(&self) -> Result<Real, DynamicsError> {
        self.validate(AngleRole::Attitude)?;
        let tilt = self.tilt_cosine();
        if tilt < MIN_TILT_COSINE {
            return Err(DynamicsError::OutOfRange {
                field: "tilt_cosine",
                value: tilt,
                rule: "(cos roll * cos pitch) must be at least 0.05: holding the height would take over 20 times the weight in thrust",
            });
        }
        Ok(tilt)
    }

    /// Checks that every angle is finite; names the offending field otherwise.
    pub fn validate(&self, what: AngleRole) -> Result<(), DynamicsError> {
        let [r, p, y] = what.fields();
        finite(r, self.roll)?;
        finite(p, self.pitch)?;
        finite(y, self.yaw)?;
        Ok(())
    }
}

/// Which kind of angle triple is being checked, to name the fields in errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AngleRole {
    /// An attitude Φ.
    Attitude,
    /// A per-slot change ΔΦ.
    Change,
}

impl AngleRole {
    fn fields(self) -> [&'static str; 3] {
        match self {
            AngleRole::Attitude => ["roll_rad", "pitch_rad", "yaw_rad"],
            AngleRole::Change => ["delta_roll_rad", "delta_pitch_rad", "delta_yaw_rad"],
        }
    }
}

/// Safety limits on the attitude (30d-30g): roll and pitch within ±max, each per-slot change
/// within ±its max; yaw is free and wraps to `[0, 2π)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeLimits {
    /// φ_max, largest |roll|, radians. Must lie in (0, π/2).
    pub max_roll_rad: Real,
    /// θ_max, largest |pitch|, radians. Must lie in (0, π/2).
    pub max_pitch_rad: Real,
    /// Δφ_max, largest |roll change| per slot, radians.
    pub max_delta_roll_rad: Real,
    /// Δθ_max, largest |pitch change| per slot, radians.
    pub max_delta_pitch_rad: Real,
    /// Δψ_max, largest |yaw change| per slot, radians. At most π.
    pub max_delta_yaw_rad: Real,
}

impl Default for AttitudeLimits {
    /// The paper's limits (Table II, (30d)-(30g)): φ_max = θ_max = π/4, every Δmax = π/12.
    fn default() -> Self {
        Self {
            max_roll_rad: FRAC_PI_4,
            max_pitch_rad: FRAC_PI_4,
            max_delta_roll_rad: PI / 12.0,
            max_delta_pitch_rad: PI / 12.0,
            max_delta_yaw_rad: PI / 12.0,
        }
    }
}

impl AttitudeLimits {
    /// Checks the limits: roll and pitch maxima in (0, π/2) so that the thrust (6) stays
    /// finite, per-slot maxima positive, the yaw step at most π.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        for (field, value) in [
            ("max_roll_rad", self.max_roll_rad),
            ("max_pitch_rad", self.max_pitch_rad),
        ] {
            positive(field, value)?;
            if value >= FRAC_PI_2 {
                return Err(DynamicsError::OutOfRange {
                    field,
                    value,
                    rule: "must be below pi/2",
                });
            }
        }
        let corner = self.max_roll_rad.cos() * self.max_pitch_rad.cos();
        if corner < MIN_TILT_COSINE {
            return Err(DynamicsError::OutOfRange {
                field: "max_roll_rad",
                value: self.max_roll_rad,
                rule: "with max_pitch_rad, must keep cos(max_roll) * cos(max_pitch) at least 0.05 (MIN_TILT_COSINE)",
            });
        }
        for (field, value) in [
            ("max_delta_roll_rad", self.max_delta_roll_rad),
            ("max_delta_pitch_rad", self.max_delta_pitch_rad),
            ("max_delta_yaw_rad", self.max_delta_yaw_rad),
        ] {
            non_negative(field, value)?;
        }
        if self.max_delta_yaw_rad > PI {
            return Err(DynamicsError::OutOfRange {
                field: "max_delta_yaw_rad",
                value: self.max_delta_yaw_rad,
                rule: "must not exceed pi",
            });
        }
        Ok(())
    }

    /// Clips a requested change to its per-slot limits (30g).
    pub fn clip_change(&self, delta: &EulerAngles) -> EulerAngles {
        EulerAngles {
            roll: delta.roll.clamp(-self.max_delta_roll_rad, self.max_delta_roll_rad),
            pitch: delta.pitch.clamp(-self.max_delta_pitch_rad, self.max_delta_pitch_rad),
            yaw: delta.yaw.clamp(-self.max_delta_yaw_rad, self.max_delta_yaw_rad),
        }
    }

    /// The next attitude `Φ[l+1] = clamp(Φ[l] + clip(ΔΦ))` (36): the change is clipped per
    /// slot, roll and pitch are clamped to ±max (30e, 30f) and yaw wraps to `[0, 2π)`.
    pub fn apply(&self, current: &EulerAngles, delta: &EulerAngles) -> EulerAngles {
        let d = self.clip_change(delta);
        EulerAngles {
            roll: (current.roll + d.roll).clamp(-self.max_roll_rad, self.max_roll_rad),
            pitch: (current.pitch + d.pitch).clamp(-self.max_pitch_rad, self.max_pitch_rad),
            yaw: wrap_two_pi(current.yaw + d.yaw),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::Matrix3;
    use proptest::prelude::*;

    fn rx(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
    }
    fn ry(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
    }
    fn rz(a: f64) -> Matrix3<f64> {
        let (s, c) = a.sin_cos();
        Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }

    fn angles() -> impl Strategy<Value = EulerAngles> {
        (-PI..PI, -FRAC_PI_2..FRAC_PI_2, 0.0..std::f64::consts::TAU).prop_map(|(r, p, y)| EulerAngles::new(r, p, y))
    }

    proptest! {
        #[test]
        fn rotation_is_proper_orthonormal(a in angles()) {
            let r = a.rotation().into_inner();
            let eye = r.transpose() * r;
            prop_assert!((eye - Matrix3::identity()).abs().max() < 1e-12);
            prop_assert!((r.determinant() - 1.0).abs() < 1e-12);
        }

        #[test]
        fn rotation_is_zyx_product(a in angles()) {
            let hand = rz(a.yaw) * ry(a.pitch) * rx(a.roll);
            let nal = Rot3::from_euler_angles(a.roll, a.pitch, a.yaw).into_inner();
            let ours = a.rotation().into_inner();
            prop_assert!((ours - hand).abs().max() < 1e-12);
            prop_assert!((ours - nal).abs().max() < 1e-15);
        }

        #[test]
        fn normal_is_rotated_down_axis(a in angles()) {
            let expected = a.rotation() * Vec3::new(0.0, 0.0, -1.0);
            let n = a.ris_normal();
            prop_assert!((n - expected).abs().max() < 1e-12);
            prop_assert!((n.norm() - 1.0).abs() < 1e-12);
        }

        #[test]
        fn apply_respects_limits(a in angles(), d in angles(), big in -10.0f64..10.0) {
            let lim = AttitudeLimits::default();
            let cur = lim.apply(&EulerAngles::LEVEL, &EulerAngles::new(a.roll.clamp(-0.26, 0.26), a.pitch.clamp(-0.26, 0.26), a.yaw));
            let delta = EulerAngles::new(d.roll * big, d.pitch * big, d.yaw * big);
            let next = lim.apply(&cur, &delta);
            prop_assert!(next.roll.abs() <= lim.max_roll_rad);
            prop_assert!(next.pitch.abs() <= lim.max_pitch_rad);
            prop_assert!((0.0..std::f64::consts::TAU).contains(&next.yaw));
            prop_assert!((next.roll - cur.roll).abs() <= lim.max_delta_roll_rad + 1e-15);
            prop_assert!((next.pitch - cur.pitch).abs() <= lim.max_delta_pitch_rad + 1e-15);
            // The yaw change, measured the short way round, is within its limit.
            let dy = (next.yaw - cur.yaw + PI).rem_euclid(std::f64::consts::TAU) - PI;
            prop_assert!(dy.abs() <= lim.max_delta_yaw_rad + 1e-12);
        }
    }

    #[test]
    fn level_normal_points_down() {
        assert_relative_eq!(EulerAngles::LEVEL.ris_normal(), Vec3::new(0.0, 0.0, -1.0));
    }

    #[test]
    fn limits_reject_bad_values() {
        let bad = AttitudeLimits {
            max_roll_rad: 2.0,
            ..Default::default()
        };
        assert_eq!(
            bad.validate().unwrap_err().to_string(),
            "`max_roll_rad` (2) must be below pi/2"
        );
        let bad = AttitudeLimits {
            max_delta_pitch_rad: f64::NAN,
            ..Default::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("max_delta_pitch_rad"));
        let bad = AttitudeLimits {
            max_delta_yaw_rad: -0.1,
            ..Default::default()
        };
        assert!(bad.validate().is_err());
        assert!(AttitudeLimits::default().validate().is_ok());
    }
}
