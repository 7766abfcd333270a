//! A recorder of what each slot of an episode did, for CSV files and plots.

use crate::env::{ArisEnv, RewardTerms, StepInfo};
use aris_dynamics::{EulerAngles, Vec2, Vec3};

/// One slot of a recorded episode.
#[derive(Debug, Clone, PartialEq)]
pub struct SlotRecord {
    /// Slot number, 1..=L.
    pub slot: usize,
    /// Per ARIS: position, metres.
    pub positions_m: Vec<Vec3>,
    /// Per ARIS: velocity, m/s.
    pub velocities_mps: Vec<Vec2>,
    /// Per ARIS: attitude.
    pub attitudes: Vec<EulerAngles>,
    /// Per ARIS: flight power, watts.
    pub flight_power_w: Vec<f64>,
    /// Per ARIS: energy left, joules.
    pub energy_left_j: Vec<f64>,
    /// Phases used, N̄ per ARIS, radians.
    pub phases_rad: Vec<f64>,
    /// Rate of each user, bits/s/Hz.
    pub rates_bps_hz: Vec<f64>,
    /// The reward and its terms.
    pub terms: RewardTerms,
    /// The reward (35) (no shaping term).
    pub reward: f64,
}

/// The slots of one episode, with the scenario's fixed points for plotting.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Ground users, metres.
    pub users_m: Vec<Vec3>,
    /// The BS, metres.
    pub bs_m: Vec3,
    /// Start position of each ARIS, metres.
    pub start_m: Vec<Vec3>,
    /// The recorded slots, in order.
    pub slots: Vec<SlotRecord>,
}

impl Trajectory {
    /// An empty recording for `env`'s scenario (call after `reset` to capture the start).
    pub fn new(env: &ArisEnv) -> Self {
        Self {
            users_m: env.users().to_vec(),
            bs_m: Vec3::from(env.config().scenario.bs_position_m),
            start_m: env.flight_states().iter().map(|s| s.position_m).collect(),
            slots: Vec::with_capacity(env.episode_slots()),
        }
    }

    /// Appends the slot described by a step's reward and info.
    pub fn record(&mut self, reward: f64, info: &StepInfo) {
        self.slots.push(SlotRecord {
            slot: info.slot,
            positions_m: info.aris.iter().map(|a| a.position_m).collect(),
            velocities_mps: info.aris.iter().map(|a| a.velocity_mps).collect(),
            attitudes: info.aris.iter().map(|a| a.attitude).collect(),
            flight_power_w: info.aris.iter().map(|a| a.flight_power_w).collect(),
            energy_left_j: info.aris.iter().map(|a| a.energy_left_j).collect(),
            phases_rad: info.phases_rad.clone(),
            rates_bps_hz: info.rates_bps_hz.clone(),
            terms: info.terms,
            reward,
        });
    }

    /// Σ of the slots' sum-rates, bits/s/Hz.
    pub fn total_sum_rate(&self) -> f64 {
        self.slots.iter().map(|s| s.terms.sum_rate).sum()
    }

    /// Σ of the rewards.
    pub fn total_reward(&self) -> f64 {
        self.slots.iter().map(|s| s.reward).sum()
    }
}
