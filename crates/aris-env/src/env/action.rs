//! The action: its checks, its decoding into an attitude change, the safe action layer and
//! the energy guard.

use super::{ArisEnv, wrap_pi};
use crate::config::{ActionLayer, AttitudeAction};
use crate::error::EnvError;
use aris_dynamics::{EulerAngles, MotionLimits};
use std::f64::consts::PI;

/// Which attitude entries an action carries per ARIS.
pub const ATTITUDE_ACTIONS: usize = 3;

impl ArisEnv {
    /// Refuses a step outside an episode and an action of the wrong length or with an entry
    /// outside [-1, 1].
    pub(super) fn check_action(&self, action: &[f64]) -> Result<(), EnvError> {
        if !self.started || self.slot >= self.config.scenario.slots {
            return Err(EnvError::NeedsReset);
        }
        if action.len() != self.action_dim() {
            return Err(EnvError::ActionLength {
                found: action.len(),
                expected: self.action_dim(),
            });
        }
        if let Some((index, &value)) = action
            .iter()
            .enumerate()
            .find(|(_, a)| !(a.is_finite() && a.abs() <= 1.0))
        {
            return Err(EnvError::ActionRange { index, value });
        }
        Ok(())
    }

    /// ARIS i's attitude change from its action entries `a` (`mdp.attitude_action`), through
    /// the safe layer and the energy guard when they are on; `None` for the fixed RIS, which
    /// does not fly.
    pub(super) fn attitude_change(&self, i: usize, a: &[f64]) -> Result<Option<EulerAngles>, EnvError> {
        if !self.config.scheme.name.controls_attitude() {
            return Ok(None);
        }
        let (lim, u) = (self.config.limits(), &self.config.uav);
        let now = self.states[i].attitude;
        let mut delta = match self.config.mdp.attitude_action {
            AttitudeAction::Change => EulerAngles::new(
                a[0] * lim.max_delta_roll_rad,
                a[1] * lim.max_delta_pitch_rad,
                a[2] * lim.max_delta_yaw_rad,
            ),
            AttitudeAction::Absolute => EulerAngles::new(
                a[0] * lim.max_roll_rad - now.roll,
                a[1] * lim.max_pitch_rad - now.pitch,
                wrap_pi(PI * a[2] - now.yaw),
            ),
        };
        if self.config.mdp.action_layer == ActionLayer::Safe {
            let keep = 1.0 - self.config.mdp.safety_margin;
            let motion = MotionLimits {
                max_speed_mps: keep * u.max_speed_mps,
                max_accel_mps2: keep * u.max_accel_mps2,
                keep_region: self.config.mdp.keep_region,
                brake_fraction: self.config.mdp.region_brake_fraction,
                reaction_slots: self.config.mdp.region_reaction_slots,
            };
            delta = self.dynamics.safe_change(&self.states[i], &delta, &motion).delta;
        }
        if self.config.mdp.energy_guard {
            delta = self.energy_guarded(i, delta)?;
        }
        Ok(Some(delta))
    }

    /// The energy guard (`mdp.energy_guard`): `delta` unless its attitude would leave ARIS i
    /// less energy than hovering level to the end needs, plus the extra of levelling out from
    /// it (the attitude turns at most Δ_max per slot); then roll and pitch head for level.
    fn energy_guarded(&self, i: usize, delta: EulerAngles) -> Result<EulerAngles, EnvError> {
        let (lim, u, dt) = (self.config.limits(), &self.config.uav, self.dynamics.slot_s());
        let now = self.states[i].attitude;
        let next = lim.apply(&now, &delta);
        let power = |a: &EulerAngles| self.power.flight_power_w(a).map_err(EnvError::from);
        let p = power(&next)?;
        let tilt_steps = (next.roll.abs() / lim.max_delta_roll_rad.max(1e-9))
            .max(next.pitch.abs() / lim.max_delta_pitch_rad.max(1e-9))
            .ceil();
        let slots_left = (self.config.scenario.slots - self.slot - 1) as f64;
        let left_after = u.energy_budget_j - self.energy_used[i] - p * dt;
        let needed =
            self.hover_power_w * slots_left * dt + (p - self.hover_power_w).max(0.0) * tilt_steps.min(slots_left) * dt;
        if left_after >= needed {
            return Ok(delta);
        }
        Ok(EulerAngles::new(-now.roll, -now.pitch, delta.yaw))
    }
}
