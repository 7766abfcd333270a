//! Flight and energy of a slot: the dynamics (36)-(38), the flight power (13), and the pose
//! the channel sees (with the position uncertainty (54, 55)).

use super::ArisEnv;
use crate::error::EnvError;
use aris_channel::{ArisPose, sample_standard_normal};
use aris_dynamics::{EulerAngles, FlightState, Vec2};

/// What one ARIS's flight in a slot gives the penalties and the info.
#[derive(Debug, Clone, Copy)]
pub(super) struct Flight {
    /// The state at the slot's end.
    pub state: FlightState,
    /// The acceleration flown.
    pub acceleration_mps2: Vec2,
    /// The velocity before the projection onto the speed limit (for the speed check).
    pub unprojected_velocity_mps: Vec2,
    /// Whether the flight left the region (and was held at its wall).
    pub left_region: bool,
    /// The flight power of the slot's attitude, (13).
    pub power_w: f64,
}

impl ArisEnv {
    /// Flies ARIS i through the slot with attitude change `delta` (the fixed RIS, `None`,
    /// hovers level) and draws the slot's energy.
    pub(super) fn fly(&mut self, i: usize, delta: Option<EulerAngles>) -> Result<Flight, EnvError> {
        let (state, acceleration_mps2, unprojected_velocity_mps, left_region) = match delta {
            Some(delta) => {
                let out = self.dynamics.step(&self.states[i], &delta)?;
                (
                    out.state,
                    out.acceleration_mps2,
                    out.unprojected_velocity_mps,
                    out.left_region,
                )
            }
            None => (self.states[i], Vec2::zeros(), Vec2::zeros(), false),
        };
        self.states[i] = state;
        let power_w = self.power.flight_power_w(&state.attitude)?; // (13)
        self.energy_used[i] += power_w * self.dynamics.slot_s();
        Ok(Flight {
            state,
            acceleration_mps2,
            unprojected_velocity_mps,
            left_region,
            power_w,
        })
    }

    /// Places ARIS i where the channel sees it: q̂ = q + Δq, Δq ~ N(0, ε0² I) (54, 55), drawn
    /// from the scheme's own stream. Returns q̂.
    pub(super) fn place_on_channel(&mut self, i: usize, flight: &Flight) -> aris_dynamics::Vec3 {
        let eps = self.config.scheme.position_error_std_m;
        let mut q_hat = flight.state.position_m;
        if eps > 0.0 {
            for c in q_hat.iter_mut() {
                *c += eps * sample_standard_normal(&mut self.extra);
            }
        }
        self.poses[i] = ArisPose {
            position_m: q_hat,
            attitude: flight.state.attitude,
        };
        q_hat
    }
}
