//! The region constraint treated as a constraint: a Lagrange multiplier λ learned in place of
//! the hand-set penalty P_1 (`reward.region_multiplier`; docs/model.md section 9).
//!
//! The training reward charges λ for each ARIS and slot outside the region, as (35) charges
//! P_1, and λ follows the constraint by projected gradient ascent on the Lagrangian, once per
//! episode: λ ← clamp(λ + η (C − d), 0, λ_max), with C the episode's slots outside the region
//! (summed over the ARIS) and d the violations per episode the constraint allows. This is the
//! penalized-reward form of the Lagrangian methods (Tessler et al. 2019, RCPO; Ray, Achiam and
//! Amodei 2019): λ rises while the flights break the constraint more than d and falls, down
//! to zero, while they keep it. Only a training environment learns it; an evaluation charges
//! P_1, so evaluated returns stay comparable between runs.

use crate::config::RewardConfig;

/// λ of the region constraint and its update rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegionMultiplier {
    value: f64,
    lr: f64,
    cost_limit: f64,
    max: f64,
}

impl RegionMultiplier {
    /// The multiplier of `reward.multiplier_*`, at its initial value.
    pub fn new(r: &RewardConfig) -> Self {
        Self {
            value: r.multiplier_initial,
            lr: r.multiplier_lr,
            cost_limit: r.multiplier_cost_limit,
            max: r.multiplier_max,
        }
    }

    /// λ, the penalty per ARIS and slot outside the region now.
    pub fn value(&self) -> f64 {
        self.value
    }

    /// Sets λ (a resumed run's), within [0, λ_max]; a value that is not finite is ignored.
    pub fn set_value(&mut self, value: f64) {
        if value.is_finite() {
            self.value = value.clamp(0.0, self.max);
        }
    }

    /// One ascent step after an episode with `cost` slots outside the region.
    pub fn update(&mut self, cost: f64) {
        self.set_value(self.value + self.lr * (cost - self.cost_limit));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ArisEnv, EnvConfig, EnvRole, PhaseDesign};

    fn config() -> RewardConfig {
        RewardConfig {
            region_multiplier: true,
            multiplier_lr: 0.5,
            multiplier_cost_limit: 0.1,
            multiplier_initial: 3.0,
            multiplier_max: 50.0,
            ..RewardConfig::default()
        }
    }

    #[test]
    fn the_multiplier_rises_while_broken_and_falls_to_zero_while_kept() {
        let mut m = RegionMultiplier::new(&config());
        assert_eq!(m.value(), 3.0);
        // Broken: 4 slots outside an episode, 0.1 allowed.
        let mut last = m.value();
        for _ in 0..10 {
            m.update(4.0);
            assert!(m.value() > last, "{} after {last}", m.value());
            last = m.value();
        }
        assert!((m.value() - (3.0 + 10.0 * 0.5 * 3.9)).abs() < 1e-9);
        // Never above λ_max.
        for _ in 0..100 {
            m.update(40.0);
        }
        assert_eq!(m.value(), 50.0);
        // Kept: it falls by η d = 0.05 an episode, to zero (from 50: after 1000 episodes) and no
        // further.
        for _ in 0..1100 {
            let before = m.value();
            m.update(0.0);
            assert!(m.value() < before || m.value() == 0.0);
        }
        assert_eq!(m.value(), 0.0);
        m.update(0.0);
        assert_eq!(m.value(), 0.0);
    }

    /// Flies east at full pitch from near the east wall, so most slots end outside.
    fn flight(config: &EnvConfig, role: EnvRole, episodes: usize) -> (ArisEnv, Vec<Vec<f64>>, usize) {
        let mut env = ArisEnv::with_role(config.clone(), role).unwrap();
        let (mut rewards, mut outside) = (Vec::new(), 0);
        for e in 0..episodes {
            env.reset(Some(e as u64));
            let mut episode = Vec::new();
            loop {
                // Roll, pitch and yaw changes, then the phases (where they are actions).
                let mut action = vec![0.0; env.action_dim()];
                action[1] = 1.0;
                let s = env.step(&action).unwrap();
                episode.push(s.reward);
                outside += s.info.aris[0].left_region as usize;
                if s.truncated {
                    break;
                }
            }
            rewards.push(episode);
        }
        (env, rewards, outside)
    }

    fn east_wall() -> EnvConfig {
        let mut c = EnvConfig::default();
        c.scenario.start_positions_m[0] = [140.0, 75.0];
        c.mdp.phases = PhaseDesign::Fixed;
        c
    }

    #[test]
    fn a_training_environment_learns_it_and_an_evaluation_charges_p1() {
        let mut c = east_wall();
        c.reward.region_multiplier = true;
        c.reward.multiplier_initial = 0.0;
        let (env, rewards, _) = flight(&c, EnvRole::Train, 3);
        // The first episode charged λ = 0 outside; λ rose after it, and the next charged it.
        let lambda = env.region_multiplier().unwrap();
        assert!(lambda > 0.0, "{lambda}");
        let (paper, paper_rewards, _) = flight(&east_wall(), EnvRole::Train, 3);
        assert_eq!(paper.region_multiplier(), None);
        let outside = |r: &[f64], p: &[f64]| r.iter().zip(p).filter(|(a, b)| a != b).count();
        assert!(outside(&rewards[0], &paper_rewards[0]) > 0);
        let (eval, eval_rewards, _) = flight(&c, EnvRole::Evaluate, 2);
        assert_eq!(eval.region_multiplier(), None);
        let (_, paper_eval, _) = flight(&east_wall(), EnvRole::Evaluate, 2);
        assert_eq!(eval_rewards, paper_eval, "an evaluation charges P_1");
    }

    #[test]
    fn off_or_held_at_p1_it_gives_the_papers_reward_bit_for_bit() {
        let (_, paper, outside) = flight(&east_wall(), EnvRole::Train, 2);
        assert!(outside > 10, "the flight leaves the region ({outside} slots)");
        // Off, with every other multiplier key moved: the paper's reward.
        let mut off = east_wall();
        off.reward.multiplier_lr = 7.0;
        off.reward.multiplier_initial = 1.0;
        off.reward.multiplier_cost_limit = 2.0;
        let (_, rewards, _) = flight(&off, EnvRole::Train, 2);
        let bits = |v: &[Vec<f64>]| v.iter().flatten().map(|r| r.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&rewards), bits(&paper));
        // On, held at λ = P_1 (η = 0): the same bits through the multiplier's path.
        let mut held = east_wall();
        held.reward.region_multiplier = true;
        held.reward.multiplier_lr = 0.0;
        held.reward.multiplier_initial = held.reward.penalty_region;
        let (env, rewards, _) = flight(&held, EnvRole::Train, 2);
        assert_eq!(env.region_multiplier(), Some(held.reward.penalty_region));
        assert_eq!(bits(&rewards), bits(&paper));
    }

    #[test]
    fn a_rate_relative_penalty_charges_kappa_times_the_slots_sum_rate() {
        let mut c = east_wall();
        c.reward.penalty_region_per_rate = 1.5;
        let (mut paper, mut relative) = (ArisEnv::new(east_wall()).unwrap(), ArisEnv::new(c).unwrap());
        paper.reset(Some(3));
        relative.reset(Some(3));
        let mut outside = 0;
        loop {
            let mut action = vec![0.0; paper.action_dim()];
            action[1] = 1.0;
            let p = paper.step(&action).unwrap();
            let (p_reward, left, rate, done) =
                (p.reward, p.info.aris[0].left_region, p.info.terms.sum_rate, p.truncated);
            let r = relative.step(&action).unwrap();
            let expected = if left { p_reward - 1.5 * rate } else { p_reward };
            assert!(
                (r.reward - expected).abs() < 1e-9,
                "left {left}: {} against {expected}",
                r.reward
            );
            outside += left as usize;
            if done {
                break;
            }
        }
        assert!(outside > 5, "{outside}");
    }
}
