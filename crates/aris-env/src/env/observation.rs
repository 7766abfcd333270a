//! The observation: its layout, its bounds and its writer (spec section 9).

use super::ArisEnv;
use crate::config::EnergyObservation;

/// Observation entries per ARIS. The layout of one ARIS's block (all roughly in [-1, 1]):
///
/// | index | entry |
/// |---|---|
/// | 0, 1 | sin ψ, cos ψ |
/// | 2, 3 | φ / φ_max, θ / θ_max |
/// | 4, 5 | x, y mapped to [-1, 1] over the region |
/// | 6, 7 | v_x / v_max, v_y / v_max |
/// | 8 | R_cum / (L · `reward.rate_scale_bps_hz`), R_cum the sum-rate of the slots flown |
/// | 9 | E_rem / E_max of this ARIS (negative once over budget); with `mdp.energy_observation = "margin"`, (E_rem − P_hover t_left) / (E_max − P_hover T) |
/// | 10 | l / L, slots flown over slots per episode |
///
/// With I ARIS the observation concatenates I such blocks (entries 8 and 10 repeat).
pub const OBS_PER_ARIS: usize = 11;

impl ArisEnv {
    /// Length of the observation: 11 per ARIS (see [`OBS_PER_ARIS`]).
    pub fn observation_dim(&self) -> usize {
        self.n_aris * OBS_PER_ARIS
    }
    /// The bounds of each observation entry (the table of docs/model.md section 8): sin ψ,
    /// cos ψ, the attitude over its limits and the position over the region (the dynamics
    /// project it into the region) lie in [-1, 1]; the velocity over v_max, the cumulative
    /// sum-rate and the energy entry are unbounded (a policy may fly faster than v_max or
    /// overdraw its budget); the slot counter lies in [0, 1].
    pub fn observation_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let inf = f64::INFINITY;
        let low = [-1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -inf, -inf, 0.0, -inf, 0.0];
        let high = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, inf, inf, inf, inf, 1.0];
        (low.repeat(self.n_aris), high.repeat(self.n_aris))
    }

    pub(super) fn write_observation(&mut self) {
        let (u, s) = (&self.config.uav, &self.config.scenario);
        let region = self.dynamics.region();
        let cum = self.r_cum / (s.slots as f64 * self.config.reward.rate_scale_bps_hz);
        let progress = self.slot as f64 / s.slots as f64;
        for (i, st) in self.states.iter().enumerate() {
            let o = &mut self.obs[i * OBS_PER_ARIS..(i + 1) * OBS_PER_ARIS];
            let (sy, cy) = st.attitude.yaw.sin_cos();
            let xy = region.normalize(st.position_m.xy());
            o[0] = sy;
            o[1] = cy;
            o[2] = st.attitude.roll / u.max_roll_rad;
            o[3] = st.attitude.pitch / u.max_pitch_rad;
            o[4] = xy.x;
            o[5] = xy.y;
            o[6] = st.velocity_mps.x / u.max_speed_mps;
            o[7] = st.velocity_mps.y / u.max_speed_mps;
            o[8] = cum;
            let left_j = u.energy_budget_j - self.energy_used[i];
            o[9] = match self.config.mdp.energy_observation {
                EnergyObservation::Remaining => left_j / u.energy_budget_j,
                EnergyObservation::Margin => {
                    let hover_j = |t: f64| self.hover_power_w * t;
                    let t_left = (s.slots - self.slot) as f64 * self.dynamics.slot_s();
                    let spare = (u.energy_budget_j - hover_j(s.flight_time_s)).max(0.05 * u.energy_budget_j);
                    (left_j - hover_j(t_left)) / spare
                }
            };
            o[10] = progress;
        }
    }
}
