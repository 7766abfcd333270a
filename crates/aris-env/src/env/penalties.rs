//! The penalties of the reward (35): region, speed, acceleration, energy and separation, and
//! the per-ARIS info they are read from.

use super::flight::Flight;
use super::{ArisEnv, ArisInfo, RewardTerms};
use aris_dynamics::Vec3;

impl ArisEnv {
    /// Adds ARIS i's penalties for its `flight` to `terms` and records its info (`q_hat`: the
    /// position the channel saw).
    pub(super) fn penalize(&mut self, i: usize, flight: &Flight, q_hat: Vec3, terms: &mut RewardTerms) {
        let (u, r) = (&self.config.uav, &self.config.reward);
        let left_budget = u.energy_budget_j - self.energy_used[i];
        let over_speed = flight.unprojected_velocity_mps.norm() > u.max_speed_mps;
        let over_accel = flight.acceleration_mps2.norm() > u.max_accel_mps2;
        if flight.left_region {
            // (35)'s P_1, or the learned multiplier in its place.
            terms.region += self.multiplier.map_or(r.penalty_region, |m| m.value());
            self.region_cost += 1;
        }
        terms.speed += if over_speed { r.penalty_speed } else { 0.0 };
        terms.accel += if over_accel { r.penalty_accel } else { 0.0 };
        if left_budget < 0.0 && self.slot + 1 < self.config.scenario.slots {
            terms.energy -= r.energy_weight_per_j * left_budget;
        }
        let state = flight.state;
        self.info.aris[i] = ArisInfo {
            position_m: state.position_m,
            channel_position_m: q_hat,
            velocity_mps: state.velocity_mps,
            attitude: state.attitude,
            acceleration_mps2: flight.acceleration_mps2,
            flight_power_w: flight.power_w,
            energy_used_j: self.energy_used[i],
            energy_left_j: left_budget,
            left_region: flight.left_region,
            over_speed,
            over_accel,
        };
    }

    /// The rate-relative part of the region penalty (`reward.penalty_region_per_rate`, κ):
    /// κ R̄\[l\] more for each ARIS outside, so that a slot at the wall costs in proportion to
    /// what the slot earns, whatever N, M and P_max make of the sum-rate. Nothing when κ = 0
    /// (the paper).
    pub(super) fn penalize_region_by_rate(&self, terms: &mut RewardTerms) {
        let kappa = self.config.reward.penalty_region_per_rate;
        if kappa > 0.0 {
            let outside = self.info.aris.iter().filter(|a| a.left_region).count();
            terms.region += kappa * terms.sum_rate * outside as f64;
        }
    }

    /// The separation penalty of the slot (pairs of ARIS closer than the minimum separation)
    /// into `terms`; returns the pairs.
    pub(super) fn penalize_separation(&self, terms: &mut RewardTerms) -> usize {
        let mut pairs = 0;
        for i in 0..self.n_aris {
            for j in i + 1..self.n_aris {
                if (self.states[i].position_m - self.states[j].position_m).norm() < self.config.scheme.min_separation_m
                {
                    pairs += 1;
                }
            }
        }
        terms.separation = pairs as f64 * self.config.reward.penalty_separation;
        pairs
    }
}
