//! One time slot of the fixed-height kinematics (36)-(38).

use crate::airframe::Airframe;
use crate::attitude::{AngleRole, AttitudeLimits, EulerAngles};
use crate::error::{DynamicsError, finite, positive};
use crate::math::{Real, Vec2, Vec3};
use crate::region::Region;

/// The flight state of one ARIS at the start of a slot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightState {
    /// Position q = (x, y, H), metres. The height z stays fixed.
    pub position_m: Vec3,
    /// Horizontal velocity (v_x, v_y), m/s (v_z = 0 at fixed height).
    pub velocity_mps: Vec2,
    /// Attitude Φ.
    pub attitude: EulerAngles,
}

impl FlightState {
    /// Level, at rest, at `position_m`.
    pub fn at_rest(position_m: Vec3) -> Self {
        Self {
            position_m,
            velocity_mps: Vec2::zeros(),
            attitude: EulerAngles::LEVEL,
        }
    }

    /// Checks that every component is finite.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        finite("position_x_m", self.position_m.x)?;
        finite("position_y_m", self.position_m.y)?;
        finite("position_z_m", self.position_m.z)?;
        finite("velocity_x_mps", self.velocity_mps.x)?;
        finite("velocity_y_mps", self.velocity_mps.y)?;
        self.attitude.validate(AngleRole::Attitude)
    }
}

/// What one slot produced: the next state and the quantities the reward's penalties need.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlotOutcome {
    /// The state at the start of the next slot (position projected into the region).
    pub state: FlightState,
    /// The acceleration `a[l]` applied during the slot, m/s².
    pub acceleration_mps2: Vec2,
    /// The velocity v[l+1] before the region projection zeroed any component, m/s; the speed
    /// constraint ‖v‖ <= v_max is judged on it.
    pub unprojected_velocity_mps: Vec2,
    /// Whether the unprojected position q[l+1] left the region.
    pub left_region: bool,
}

/// The slot-by-slot flight model: airframe, attitude limits, region and slot length, all
/// validated at construction.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotDynamics {
    airframe: Airframe,
    limits: AttitudeLimits,
    region: Region,
    slot_s: Real,
}

impl SlotDynamics {
    /// Validates the parameters and builds the model.
    pub fn new(
        airframe: Airframe,
        limits: AttitudeLimits,
        region: Region,
        slot_s: Real,
    ) -> Result<Self, DynamicsError> {
        airframe.validate()?;
        limits.validate()?;
        region.validate()?;
        positive("slot_s", slot_s)?;
        Ok(Self {
            airframe,
            limits,
            region,
            slot_s,
        })
    }

    /// The paper's model: default airframe, limits and region, δ = T/L = 30 s / 60 = 0.5 s.
    pub fn paper_default() -> Self {
        Self {
            airframe: Airframe::default(),
            limits: AttitudeLimits::default(),
            region: Region::default(),
            slot_s: 0.5,
        }
    }

    /// The airframe.
    pub fn airframe(&self) -> &Airframe {
        &self.airframe
    }
    /// The attitude limits.
    pub fn limits(&self) -> &AttitudeLimits {
        &self.limits
    }
    /// The flight region.
    pub fn region(&self) -> &Region {
        &self.region
    }
    /// The slot length δ, seconds.
    pub fn slot_s(&self) -> Real {
        self.slot_s
    }

    /// Advances one slot, in the order of (36)-(38):
    ///
    /// ```text
    /// Φ[l+1] = clamp(Φ[l] + clip(ΔΦ[l]))          (36), (30e)-(30g)
    /// a[l]   = accel(Φ[l+1], v[l])                 (7), (8)
    /// q[l+1] = q[l] + v[l] δ + ½ a[l] δ²           (37)
    /// v[l+1] = v[l] + a[l] δ                       (38)
    /// ```
    ///
    /// then projects q[l+1] back into the region (zeroing the velocity normal to a crossed
    /// boundary). Errors only on a non-finite state or change.
    pub fn step(&self, state: &FlightState, delta: &EulerAngles) -> Result<SlotOutcome, DynamicsError> {
        state.validate()?;
        delta.validate(AngleRole::Change)?;
        let attitude = self.limits.apply(&state.attitude, delta); // (36)
        let a = self.airframe.acceleration(&attitude, state.velocity_mps); // (7), (8)
        let dt = self.slot_s;
        let p = state.position_m.xy() + state.velocity_mps * dt + a * (0.5 * dt * dt); // (37)
        let v = state.velocity_mps + a * dt; // (38)
        let proj = self.region.project(p, v);
        Ok(SlotOutcome {
            state: FlightState {
                position_m: Vec3::new(proj.position_m.x, proj.position_m.y, state.position_m.z),
                velocity_mps: proj.velocity_mps,
                attitude,
            },
            acceleration_mps2: a,
            unprojected_velocity_mps: v,
            left_region: proj.left_region,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    #[test]
    fn one_slot_by_hand() {
        let d = SlotDynamics::paper_default();
        let s0 = FlightState::at_rest(Vec3::new(20.0, 20.0, 100.0));
        // Ask for more than the limit: the pitch change is clipped to π/12.
        let out = d.step(&s0, &EulerAngles::new(0.0, 1.0, 0.0)).unwrap();
        let a = 9.81 * (PI / 12.0).tan();
        assert_relative_eq!(out.state.attitude.pitch, PI / 12.0, epsilon = 1e-15);
        assert_relative_eq!(out.acceleration_mps2.x, a, epsilon = 1e-12);
        assert_relative_eq!(out.state.position_m.x, 20.0 + 0.5 * a * 0.25, epsilon = 1e-12);
        assert_relative_eq!(out.state.velocity_mps.x, a * 0.5, epsilon = 1e-12);
        assert_eq!(out.state.position_m.y, 20.0);
        assert_eq!(out.state.position_m.z, 100.0);
        assert!(!out.left_region);
    }

    #[test]
    fn leaving_the_region_is_flagged_and_projected() {
        let d = SlotDynamics::paper_default();
        let s0 = FlightState {
            velocity_mps: Vec2::new(-10.0, 0.0),
            ..FlightState::at_rest(Vec3::new(1.0, 50.0, 100.0))
        };
        let out = d.step(&s0, &EulerAngles::LEVEL).unwrap();
        assert!(out.left_region);
        assert_eq!(out.state.position_m.x, 0.0);
        assert_eq!(out.state.velocity_mps.x, 0.0);
        assert!(out.unprojected_velocity_mps.x < 0.0);
    }

    #[test]
    fn rejects_non_finite_input() {
        let d = SlotDynamics::paper_default();
        let s0 = FlightState::at_rest(Vec3::new(20.0, 20.0, 100.0));
        let e = d.step(&s0, &EulerAngles::new(f64::NAN, 0.0, 0.0)).unwrap_err();
        assert_eq!(e.to_string(), "`delta_roll_rad` (NaN) must be finite");
        let bad = FlightState {
            velocity_mps: Vec2::new(0.0, f64::INFINITY),
            ..s0
        };
        assert_eq!(
            d.step(&bad, &EulerAngles::LEVEL).unwrap_err().to_string(),
            "`velocity_y_mps` (inf) must be finite"
        );
        let e = SlotDynamics::new(Airframe::default(), AttitudeLimits::default(), Region::default(), 0.0).unwrap_err();
        assert_eq!(e.to_string(), "`slot_s` (0) must be positive");
    }

    proptest! {
        #[test]
        fn random_flights_stay_valid(deltas in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0), 1..80)) {
            let d = SlotDynamics::paper_default();
            let mut s = FlightState::at_rest(Vec3::new(20.0, 20.0, 100.0));
            for (r, p, y) in deltas {
                let out = d.step(&s, &EulerAngles::new(r, p, y)).unwrap();
                let n = out.state;
                prop_assert!(n.attitude.roll.abs() <= PI / 4.0 && n.attitude.pitch.abs() <= PI / 4.0);
                prop_assert!((n.attitude.roll - s.attitude.roll).abs() <= PI / 12.0 + 1e-12);
                prop_assert!((0.0..std::f64::consts::TAU).contains(&n.attitude.yaw));
                prop_assert!(d.region().contains(n.position_m.xy()));
                prop_assert_eq!(n.position_m.z, 100.0);
                prop_assert!(n.velocity_mps.iter().all(|v| v.is_finite()));
                s = n;
            }
        }
    }
}
