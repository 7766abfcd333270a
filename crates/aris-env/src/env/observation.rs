//! The observation: one layout ([`ObsEntry`]: names, meanings, order) from which the
//! documentation's table, the bounds and the writer all come (spec section 9).

use super::ArisEnv;
use crate::config::EnergyObservation;
use aris_dynamics::EulerAngles;

/// One entry of an ARIS's observation block, in the block's order. With I ARIS the observation
/// concatenates I such blocks (the cumulative sum-rate and the progress repeat).
///
/// | index | name | entry | bounds |
/// |---|---|---|---|
/// | 0, 1 | `sin_yaw`, `cos_yaw` | sin ψ, cos ψ | [-1, 1] |
/// | 2, 3 | `roll`, `pitch` | φ / φ_max, θ / θ_max | [-1, 1] (the attitude limits) |
/// | 4, 5 | `x`, `y` | x, y mapped to [-1, 1] over the region | [-1, 1] (the dynamics project into the region) |
/// | 6, 7 | `vx`, `vy` | v_x / v_max, v_y / v_max | ± V / v_max per axis, V = √(g A m / c) the terminal speed of the axis's drag c at the largest thrust tilt A = tan θ_max + tan φ_max / cos θ_max, where the slot's Euler step keeps \|v\| ≤ V (2 δ c V / m ≤ 1); unbounded otherwise (no drag) |
/// | 8 | `cumulative_sum_rate` | R_cum / (L · `reward.rate_scale_bps_hz`), R_cum the sum-rate of the slots flown | [0, ∞): Rician fading is unbounded |
/// | 9 | `energy` | E_rem / E_max of this ARIS (negative once over budget); with `mdp.energy_observation = "margin"`, (E_rem − P_hover t_left) / max(E_max − P_hover T, 0.05 E_max) | [1 − P_max T / E_max, 1] with P_max the flight power at the largest tilt (margin: [(E_max − P_max T), (E_max − P_hover T)] / the spare) |
/// | 10 | `progress` | l / L, slots flown over slots per episode | [0, 1] |
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObsEntry {
    /// sin ψ.
    SinYaw,
    /// cos ψ.
    CosYaw,
    /// φ / φ_max.
    Roll,
    /// θ / θ_max.
    Pitch,
    /// x over the region, in [-1, 1].
    X,
    /// y over the region, in [-1, 1].
    Y,
    /// v_x / v_max.
    Vx,
    /// v_y / v_max.
    Vy,
    /// R_cum / (L · `reward.rate_scale_bps_hz`).
    CumulativeSumRate,
    /// This ARIS's energy entry (`mdp.energy_observation`).
    Energy,
    /// l / L.
    Progress,
}

impl ObsEntry {
    /// The block's entries in order.
    pub const ALL: [ObsEntry; 11] = [
        ObsEntry::SinYaw,
        ObsEntry::CosYaw,
        ObsEntry::Roll,
        ObsEntry::Pitch,
        ObsEntry::X,
        ObsEntry::Y,
        ObsEntry::Vx,
        ObsEntry::Vy,
        ObsEntry::CumulativeSumRate,
        ObsEntry::Energy,
        ObsEntry::Progress,
    ];

    /// The entry's name (also the Python package's).
    pub const fn name(self) -> &'static str {
        match self {
            ObsEntry::SinYaw => "sin_yaw",
            ObsEntry::CosYaw => "cos_yaw",
            ObsEntry::Roll => "roll",
            ObsEntry::Pitch => "pitch",
            ObsEntry::X => "x",
            ObsEntry::Y => "y",
            ObsEntry::Vx => "vx",
            ObsEntry::Vy => "vy",
            ObsEntry::CumulativeSumRate => "cumulative_sum_rate",
            ObsEntry::Energy => "energy",
            ObsEntry::Progress => "progress",
        }
    }
}

/// Observation entries per ARIS ([`ObsEntry::ALL`]).
pub const OBS_PER_ARIS: usize = ObsEntry::ALL.len();

impl ArisEnv {
    /// Length of the observation: 11 per ARIS (see [`OBS_PER_ARIS`]).
    pub fn observation_dim(&self) -> usize {
        self.n_aris * OBS_PER_ARIS
    }
    /// The names of the observation's entries: [`ObsEntry::name`] per block, suffixed with
    /// the ARIS's index when there are several (`x_1`, `x_2`, ...).
    pub fn observation_names(&self) -> Vec<String> {
        (0..self.n_aris)
            .flat_map(|i| {
                ObsEntry::ALL.iter().map(move |e| match self.n_aris {
                    1 => e.name().to_string(),
                    _ => format!("{}_{}", e.name(), i + 1),
                })
            })
            .collect()
    }

    /// The bounds of each observation entry, as the table of [`ObsEntry`] gives them: finite
    /// wherever the physics bounds the entry.
    pub fn observation_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let block: Vec<(f64, f64)> = ObsEntry::ALL.iter().map(|&e| self.entry_bounds(e)).collect();
        let low = block.iter().map(|b| b.0).collect::<Vec<_>>().repeat(self.n_aris);
        let high = block.iter().map(|b| b.1).collect::<Vec<_>>().repeat(self.n_aris);
        (low, high)
    }

    fn entry_bounds(&self, entry: ObsEntry) -> (f64, f64) {
        let (u, s) = (&self.config.uav, &self.config.scenario);
        let inf = f64::INFINITY;
        match entry {
            ObsEntry::SinYaw | ObsEntry::CosYaw | ObsEntry::Roll | ObsEntry::Pitch | ObsEntry::X | ObsEntry::Y => {
                (-1.0, 1.0)
            }
            ObsEntry::Vx | ObsEntry::Vy => {
                let drag = if entry == ObsEntry::Vx { u.drag_x } else { u.drag_y };
                let k = drag / u.mass_kg;
                let thrust = u.gravity_mps2 * (u.max_pitch_rad.tan() + u.max_roll_rad.tan() / u.max_pitch_rad.cos());
                let v = (thrust / k).sqrt();
                // The Euler step v' = v + δ (a − k v|v|) maps [−V, V] into itself when 2 δ k V ≤ 1.
                if k > 0.0 && v.is_finite() && 2.0 * self.dynamics.slot_s() * k * v <= 1.0 {
                    (-v / u.max_speed_mps, v / u.max_speed_mps)
                } else {
                    (-inf, inf)
                }
            }
            ObsEntry::CumulativeSumRate => (0.0, inf),
            ObsEntry::Energy => {
                let p_max = self.max_flight_power_w();
                let (e, t) = (u.energy_budget_j, s.flight_time_s);
                match self.config.mdp.energy_observation {
                    EnergyObservation::Remaining => (1.0 - p_max * t / e, 1.0),
                    EnergyObservation::Margin => {
                        let spare = (e - self.hover_power_w * t).max(0.05 * e);
                        ((e - p_max * t) / spare, (e - self.hover_power_w * t) / spare)
                    }
                }
            }
            ObsEntry::Progress => (0.0, 1.0),
        }
    }

    /// The largest flight power within the attitude limits: (13) grows with the rotors' thrust
    /// when its coefficients are non-negative (they are products of motor constants), so it is
    /// the power at the largest tilt; infinite otherwise (no bound claimed).
    fn max_flight_power_w(&self) -> f64 {
        let c = self.power.coefficients();
        let tilt = EulerAngles::new(self.config.uav.max_roll_rad, self.config.uav.max_pitch_rad, 0.0);
        match self.power.flight_power_w(&tilt) {
            Ok(p) if [c.c0, c.c1, c.c2, c.c3, c.c4].iter().all(|&x| x >= 0.0) => p,
            _ => f64::INFINITY,
        }
    }

    pub(super) fn write_observation(&mut self) {
        for i in 0..self.n_aris {
            for (k, &e) in ObsEntry::ALL.iter().enumerate() {
                self.obs[i * OBS_PER_ARIS + k] = self.entry(i, e);
            }
        }
    }

    /// ARIS i's value of `entry` now.
    fn entry(&self, i: usize, entry: ObsEntry) -> f64 {
        let (u, s) = (&self.config.uav, &self.config.scenario);
        let st = &self.states[i];
        let xy = || self.dynamics.region().normalize(st.position_m.xy());
        match entry {
            ObsEntry::SinYaw => st.attitude.yaw.sin(),
            ObsEntry::CosYaw => st.attitude.yaw.cos(),
            ObsEntry::Roll => st.attitude.roll / u.max_roll_rad,
            ObsEntry::Pitch => st.attitude.pitch / u.max_pitch_rad,
            ObsEntry::X => xy().x,
            ObsEntry::Y => xy().y,
            ObsEntry::Vx => st.velocity_mps.x / u.max_speed_mps,
            ObsEntry::Vy => st.velocity_mps.y / u.max_speed_mps,
            ObsEntry::CumulativeSumRate => self.r_cum / (s.slots as f64 * self.config.reward.rate_scale_bps_hz),
            ObsEntry::Energy => {
                let left_j = u.energy_budget_j - self.energy_used[i];
                match self.config.mdp.energy_observation {
                    EnergyObservation::Remaining => left_j / u.energy_budget_j,
                    EnergyObservation::Margin => {
                        let hover_j = |t: f64| self.hover_power_w * t;
                        let t_left = (s.slots - self.slot) as f64 * self.dynamics.slot_s();
                        let spare = (u.energy_budget_j - hover_j(s.flight_time_s)).max(0.05 * u.energy_budget_j);
                        (left_j - hover_j(t_left)) / spare
                    }
                }
            }
            ObsEntry::Progress => self.slot as f64 / s.slots as f64,
        }
    }
}
