//! The fused update: SAC's and DDPG's gradient steps written by hand over the networks' values on the
//! host, a few passes per layer (one product with its bias and ReLU forward, two products
//! backward) over the population's `[members, batch, ·]` data, no allocation once its buffers
//! have their sizes.
//!
//! burn stays the definition, the initialization and the record of the networks: a learner
//! copies their values here when it is built or loaded (`aris_mlp::HostMlp`), trains them here, and
//! writes them back into its modules only to save them. The autodiff update (burn's backward
//! pass) is the other [`UpdatePath`], and the reference the tests hold this one to
//! (the unit tests `the_fused_update_equals_burns_autodiff` of `sac.rs` and `ddpg.rs`: the same
//! batch gives every parameter and loss within 1e-5). What SAC's and DDPG's updates share is
//! [`step`]: the stacked minibatch, the critics' regression, the backward passes, the steps.
//!
//! Its sums are its own (`aris_mlp::matmul`'s order, the same on every CPU), so a run on
//! the fused path is another trajectory than the same seed on the autodiff path: the path is
//! part of the learner's configuration, and so of every run's key.

pub(crate) mod ddpg;
pub(crate) mod sac;
mod step;

pub(crate) use aris_mlp::{HostMlp, Input, Scratch, Tape};

/// How a learner computes its gradient step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum UpdatePath {
    /// The update written by hand over the host values (this module).
    #[default]
    Fused,
    /// burn's autodiff: the losses as tensor expressions, their backward pass, then the
    /// optimizer. What every run before the fused path trained with, and what a configuration
    /// or checkpoint without the setting reads as.
    Autodiff,
}

impl UpdatePath {
    /// The path of a configuration that does not name one: written before the fused path
    /// existed, so trained by autodiff.
    pub fn legacy() -> Self {
        UpdatePath::Autodiff
    }
}

/// `x = [S, batch, obs + act]`: each row's observation, then its action (`actions`,
/// `[S, batch, act]`): the critics' input.
pub(crate) fn critic_input(x: &mut Vec<f32>, obs: &[f32], actions: &[f32], o: usize, a: usize) {
    let rows = obs.len() / o;
    x.resize(rows * (o + a), 0.0);
    for r in 0..rows {
        x[r * (o + a)..r * (o + a) + o].copy_from_slice(&obs[r * o..(r + 1) * o]);
        x[r * (o + a) + o..(r + 1) * (o + a)].copy_from_slice(&actions[r * a..(r + 1) * a]);
    }
}

/// The smallest of member m's n critics at row r of `q` (`[S·n, batch, 1]`), with its index:
/// the first unless a later one is strictly smaller (burn's `min_pair`).
pub(crate) fn min_critic(q: &[f32], m: usize, r: usize, n: usize, b: usize) -> (usize, f32) {
    let mut best = (0, q[m * n * b + r]);
    for k in 1..n {
        let v = q[(m * n + k) * b + r];
        if v < best.1 {
            best = (k, v);
        }
    }
    best
}

/// The sum over a member's n critics of their input gradients' action columns: `dx` is
/// `[S·n, batch, obs + act]`, `out` `[S, batch, act]`.
pub(crate) fn action_gradient(dx: &[f32], s: usize, n: usize, b: usize, o: usize, a: usize, out: &mut Vec<f32>) {
    out.resize(s * b * a, 0.0);
    for m in 0..s {
        for r in 0..b {
            for j in 0..a {
                let mut d = 0.0f32;
                for k in 0..n {
                    d += dx[((m * n + k) * b + r) * (o + a) + o + j];
                }
                out[(m * b + r) * a + j] = d;
            }
        }
    }
}

/// What the tests comparing the two update paths share.
#[cfg(test)]
pub(crate) mod testing {
    use crate::offpolicy::{Learner, OffPolicy};
    use crate::{Population, Transition};
    use rand::{Rng, SeedableRng};

    /// Fills every member's buffer of `pop` (obs_dim `o`, act_dim `a`) with the same 200
    /// random transitions per member (a terminal one every 37 steps).
    pub fn fill_random(pop: &mut dyn Population, o: usize, a: usize) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        for step in 0..200 {
            for m in 0..pop.members() {
                let mut draw = |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random_range(-1.5f32..1.5)).collect() };
                let (obs, act, next) = (draw(o), draw(a), draw(o));
                let t = Transition {
                    obs: &obs,
                    action: &act,
                    reward: rng.random_range(-2.0..2.0),
                    next_obs: &next,
                    terminated: step % 37 == 36,
                    truncated: false,
                };
                pop.observe_member(m, t).unwrap();
            }
        }
    }

    /// Every metric of every member's update within 1e-5 of autodiff's, relative (with a floor
    /// of 1e-3 for values near zero); `context` names the round in a failure.
    pub fn assert_metrics_close(got: &[crate::UpdateMetrics], want: &[crate::UpdateMetrics], context: &str) {
        assert_eq!(got.len(), want.len(), "{context}");
        for (g, w) in got.iter().zip(want) {
            for (x, y, what) in [
                (g.critic_loss, w.critic_loss, "critic loss"),
                (g.actor_loss, w.actor_loss, "actor loss"),
                (g.ent_coef, w.ent_coef, "alpha"),
                (g.ent_coef_loss, w.ent_coef_loss, "alpha loss"),
                (g.q_mean, w.q_mean, "mean Q"),
                (g.td_abs_mean, w.td_abs_mean, "mean |δ|"),
                (g.td_abs_max, w.td_abs_max, "largest |δ|"),
            ] {
                assert!(
                    (x - y).abs() <= 1e-5 * y.abs().max(1e-3),
                    "{context} {what}: {x} vs {y}"
                );
            }
        }
    }

    /// The gradients each pair of optimizers `(fused, autodiff, name)` last stepped with, every
    /// parameter's within 1e-5 ([`assert_close`]); `context` names the round in a failure.
    pub fn assert_grads_close(pairs: &[(&crate::adam::Adam, &crate::adam::Adam, &str)], context: &str) {
        for (fused, auto, name) in pairs {
            assert_eq!(fused.last_grads.len(), auto.last_grads.len(), "{name}");
            for (j, (g, w)) in fused.last_grads.iter().zip(&auto.last_grads).enumerate() {
                assert_close(g, w, &format!("{context}: {name} parameter {j}"));
            }
        }
    }

    /// A population of two (observations of 5, actions of 2) acts alike on both paths,
    /// stochastic and deterministic, from the same state (each member's generator restored
    /// after).
    pub fn assert_acts_alike<L: Learner>(fused: &mut OffPolicy<L>, auto: &mut OffPolicy<L>) {
        let obs: Vec<f32> = (0..10).map(|i| (i as f32 * 0.7).sin()).collect();
        for deterministic in [true, false] {
            let (mut x, mut y) = ([0.0f32; 4], [0.0f32; 4]);
            let (mf, ma) = (fused.core.members.clone(), auto.core.members.clone());
            fused.learner.act(&mut fused.core, &obs, deterministic, &mut x);
            auto.learner.act(&mut auto.core, &obs, deterministic, &mut y);
            assert_close(&x, &y, &format!("actions (deterministic: {deterministic})"));
            (fused.core.members, auto.core.members) = (mf, ma);
        }
    }

    /// Every element of `got` within 1e-5 of `want`, relative to the largest magnitude of the
    /// parameter (a sum's rounding is relative to its terms, not to a cancelled result).
    pub fn assert_close(got: &[f32], want: &[f32], what: &str) {
        assert_eq!(got.len(), want.len(), "{what}");
        let scale = want.iter().fold(0.0f32, |m, x| m.max(x.abs())).max(f32::MIN_POSITIVE);
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                (g - w).abs() <= 1e-5 * scale,
                "{what}[{i}]: fused {g} against autodiff {w} (scale {scale})"
            );
        }
    }
}
