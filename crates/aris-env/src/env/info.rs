//! What a step reports: the reward's terms, the per-ARIS and per-step info, and `Step`.

use aris_dynamics::{EulerAngles, Vec2, Vec3};

/// The reward's terms: `reward = sum_rate - region - speed - accel - energy - separation
/// + shaping`. Every penalty is the (non-negative) amount subtracted; `shaping` is 0 unless
/// `mdp.shaping_slots` is set, and [`RewardTerms::paper_reward`] leaves it out.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RewardTerms {
    /// R̄\[l\], the slot's sum-rate, bits/s/Hz.
    pub sum_rate: f64,
    /// P_1 (or the learned multiplier λ, `reward.region_multiplier`) plus κ R̄\[l\]
    /// (`reward.penalty_region_per_rate`) for each ARIS that left the region.
    pub region: f64,
    /// P_2 × ARIS faster than v_max.
    pub speed: f64,
    /// P_3 × ARIS accelerating harder than a_max.
    pub accel: f64,
    /// -ω Σ_i E_rem,i over the ARIS with E_rem < 0, before the last slot.
    pub energy: f64,
    /// P_4 × pairs of ARIS closer than d_min.
    pub separation: f64,
    /// The potential-based shaping term γΦ(s') − Φ(s) (0 unless `mdp.shaping_slots` > 0).
    pub shaping: f64,
}

impl RewardTerms {
    /// The reward the learner sees: (35) plus the shaping term.
    pub fn reward(&self) -> f64 {
        self.paper_reward() + self.shaping
    }

    /// The reward (35), without shaping: what evaluations sum.
    pub fn paper_reward(&self) -> f64 {
        self.sum_rate - self.region - self.speed - self.accel - self.energy - self.separation
    }
}

/// Per-ARIS part of the info.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArisInfo {
    /// True position q, metres.
    pub position_m: Vec3,
    /// Position the channel was computed at, q̂ = q + Δq (equals q when ε_0 = 0), metres.
    pub channel_position_m: Vec3,
    /// Velocity, m/s.
    pub velocity_mps: Vec2,
    /// Attitude.
    pub attitude: EulerAngles,
    /// Acceleration applied in the slot, m/s².
    pub acceleration_mps2: Vec2,
    /// Flight power of the slot, watts.
    pub flight_power_w: f64,
    /// Energy used since reset, joules.
    pub energy_used_j: f64,
    /// E_rem = E_max - used, joules (negative once over budget).
    pub energy_left_j: f64,
    /// Left the region in this slot (P_1).
    pub left_region: bool,
    /// ‖v‖ > v_max in this slot (P_2).
    pub over_speed: bool,
    /// ‖a‖ > a_max in this slot (P_3).
    pub over_accel: bool,
}

/// Everything a step reports beside observation and reward. Buffers are reused between steps.
#[derive(Debug, Clone, PartialEq)]
pub struct StepInfo {
    /// Slots flown since reset (0 after `reset`, L after the last step).
    pub slot: usize,
    /// The reward's terms.
    pub terms: RewardTerms,
    /// R_k of each user in this slot, bits/s/Hz.
    pub rates_bps_hz: Vec<f64>,
    /// Whether each user was covered (κ > κ_min for some ARIS).
    pub covered: Vec<bool>,
    /// RIS gain κ_{i,k} (26) of ARIS i for user k, at index `i·K + k`.
    pub gains: Vec<f64>,
    /// The phases used in this slot, N̄ per ARIS, radians.
    pub phases_rad: Vec<f64>,
    /// Per ARIS.
    pub aris: Vec<ArisInfo>,
    /// Pairs of ARIS closer than d_min in this slot (P_4).
    pub separation_violations: usize,
    /// Σ of the sum-rates of the slots flown, bits/s/Hz.
    pub cumulative_sum_rate: f64,
    /// The seed of the current episode's random streams.
    pub episode_seed: u64,
}

impl StepInfo {
    /// Constraint violations of this slot: region, speed and acceleration per ARIS, pairs
    /// closer than d_min, and ARIS flying over their energy budget.
    pub fn violations(&self) -> usize {
        let per_aris: usize = self
            .aris
            .iter()
            .map(|a| {
                a.left_region as usize
                    + a.over_speed as usize
                    + a.over_accel as usize
                    + (a.energy_left_j < 0.0) as usize
            })
            .sum();
        per_aris + self.separation_violations
    }

    /// Energy used by all ARIS since reset, joules.
    pub fn energy_used_j(&self) -> f64 {
        self.aris.iter().map(|a| a.energy_used_j).sum()
    }
}

impl Step<'_> {
    /// What a learner trains on: the reward (35) plus the shaping term.
    pub fn learning_reward(&self) -> f64 {
        self.reward + self.shaping
    }
}

/// The result of a step, borrowing the environment's buffers (no allocation).
#[derive(Debug, Clone, Copy)]
pub struct Step<'a> {
    /// The next observation.
    pub observation: &'a [f64],
    /// The reward (35): the slot's sum-rate minus its penalties, the paper's reward, which
    /// every evaluation sums.
    pub reward: f64,
    /// The potential-based shaping term γΦ(s') − Φ(s), apart from the reward (0 unless
    /// `mdp.shaping_slots` > 0); a learner trains on [`Step::learning_reward`].
    pub shaping: f64,
    /// Always false: the MDP has no terminal state before L.
    pub terminated: bool,
    /// True after the L-th slot.
    pub truncated: bool,
    /// The reward's terms and the state.
    pub info: &'a StepInfo,
}
