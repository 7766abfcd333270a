//! The conversion of the validated configuration to the physics crates' parameter types.

use super::validate::physics_error;
use super::*;
use crate::error::ConfigError;
use aris_channel::{ChannelParams, DirectLink};
use aris_dynamics::{Airframe, AttitudeLimits, Region, SlotDynamics, Vec2, Vec3};
use aris_energy::{MotorParams, PowerModel};

impl EnvConfig {
    /// δ = T / L, seconds.
    pub fn slot_s(&self) -> f64 {
        self.scenario.flight_time_s / self.scenario.slots as f64
    }

    /// N̄ = N / Ñ.
    pub fn n_subsurfaces(&self) -> usize {
        self.scenario.n_elements / self.scenario.elements_per_subsurface.max(1)
    }

    /// σ², watts.
    pub fn noise_w(&self) -> f64 {
        10f64.powf((self.channel.noise_dbm - 30.0) / 10.0)
    }

    /// The flight region.
    pub fn region(&self) -> Region {
        let s = &self.scenario;
        Region {
            min_m: Vec2::new(s.region_min_m[0], s.region_min_m[1]),
            max_m: Vec2::new(s.region_max_m[0], s.region_max_m[1]),
        }
    }

    /// The airframe of the dynamics and energy crates.
    pub fn airframe(&self) -> Airframe {
        let u = &self.uav;
        Airframe {
            mass_kg: u.mass_kg,
            gravity_mps2: u.gravity_mps2,
            drag_x: u.drag_x,
            drag_y: u.drag_y,
            drag_z: u.drag_z,
        }
    }

    /// The attitude limits.
    pub fn limits(&self) -> AttitudeLimits {
        let u = &self.uav;
        AttitudeLimits {
            max_roll_rad: u.max_roll_rad,
            max_pitch_rad: u.max_pitch_rad,
            max_delta_roll_rad: u.max_delta_roll_rad,
            max_delta_pitch_rad: u.max_delta_pitch_rad,
            max_delta_yaw_rad: u.max_delta_yaw_rad,
        }
    }

    /// The motor constants.
    pub fn motor(&self) -> MotorParams {
        let u = &self.uav;
        MotorParams {
            thrust_coefficient: u.thrust_coefficient,
            torque_coefficient: u.torque_coefficient,
            no_load_current_a: u.no_load_current_a,
            no_load_voltage_v: u.no_load_voltage_v,
            resistance_ohm: u.resistance_ohm,
            kv_rpm_per_v: u.kv_rpm_per_v,
        }
    }

    /// The channel parameters.
    pub fn channel_params(&self) -> ChannelParams {
        let (s, c) = (&self.scenario, &self.channel);
        ChannelParams {
            m_antennas: s.m_antennas,
            n_elements: s.n_elements,
            elements_per_subsurface: s.elements_per_subsurface,
            bs_position_m: Vec3::from(s.bs_position_m),
            path_loss_1m_db: c.path_loss_1m_db,
            alpha_bs_ris: c.alpha_bs_ris,
            alpha_ris_gu: c.alpha_ris_gu,
            rician_bs_ris: c.rician_bs_ris,
            rician_ris_gu: c.rician_ris_gu,
            lambert_z: c.lambert_z,
            max_directivity: c.max_directivity,
            kappa_min: c.kappa_min,
            direct_link: match c.direct_link {
                DirectLinkKind::Blocked => DirectLink::Blocked,
                DirectLinkKind::Rayleigh => DirectLink::Rayleigh {
                    path_loss_exponent: c.direct_path_loss_exponent,
                    extra_loss_db: c.direct_extra_loss_db,
                },
            },
        }
    }

    /// The validated slot dynamics.
    pub(crate) fn dynamics(&self) -> Result<SlotDynamics, ConfigError> {
        SlotDynamics::new(self.airframe(), self.limits(), self.region(), self.slot_s()).map_err(physics_error("uav"))
    }

    /// The validated power model.
    pub(crate) fn power_model(&self) -> Result<PowerModel, ConfigError> {
        PowerModel::new(&self.airframe(), self.motor()).map_err(physics_error("uav"))
    }
}
