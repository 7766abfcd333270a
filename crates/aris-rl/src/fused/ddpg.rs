//! DDPG's (and TD3's) update on the host: the same losses as the autodiff path of
//! [`Ddpg::train_step`](crate::Ddpg::train_step), with their gradients written out.
//!
//! The actor's output u goes through a = tanh u (∂a/∂u = 1 − a²); the pre-activation penalty
//! λ mean(u²) adds 2λu / (batch · act) to ∂L/∂u.

use super::step::{Step, track};
use super::{HostMlp, Input};
use crate::UpdateMetrics;
use crate::adam::Adam;
use crate::error::{RlError, check_losses};
use crate::offpolicy::Core;

/// The hyperparameters one update reads.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rates {
    pub lr_actor: f64,
    pub lr_critic: f64,
    pub gamma: f64,
    pub tau: f64,
    pub policy_delay: u64,
    pub preactivation_penalty: f64,
}

/// A DDPG population's trained values on the host, and the buffers of its update.
#[derive(Clone, Debug)]
pub(crate) struct FusedDdpg {
    /// The actors (`S` networks, `obs → hidden… → act`, before the tanh).
    pub actor: HostMlp,
    /// The critics (`S · n` networks, member s's critic k at `s·n + k`).
    pub critic: HostMlp,
    pub target_actor: HostMlp,
    pub target_critic: HostMlp,
    step: Step,
    /// The target policy's actions, then the actor's (tanh of its output), `[S, batch, act]`.
    action: Vec<f32>,
    /// ∂L/∂u of the actor's output.
    du: Vec<f32>,
}

impl FusedDdpg {
    /// The state of a population whose networks hold these values.
    pub fn new(actor: HostMlp, critic: HostMlp, target_actor: HostMlp, target_critic: HostMlp) -> Self {
        Self {
            step: Step::new(&actor, &critic),
            actor,
            critic,
            target_actor,
            target_critic,
            action: Vec::new(),
            du: Vec::new(),
        }
    }

    /// Members.
    fn members(&self) -> usize {
        self.actor.nets
    }

    /// Every member's deterministic action tanh(actor(obs)) for its observation (`[S, obs]`),
    /// into `out` (`[S, act]`).
    pub fn act(&mut self, obs: &[f32], out: &mut [f32]) {
        let tape = &mut self.step.actor_tape;
        self.actor.forward(Input { data: obs, share: 1 }, 1, tape);
        for (d, &u) in out.iter_mut().zip(tape.output()) {
            *d = u.tanh();
        }
    }

    /// One gradient step of every member's critics (minibatches already sampled into `core`,
    /// and `core.updates` counting this one), and of the actors and both targets when
    /// `core.updates` is a multiple of the policy delay: the autodiff path's order. `noise` is
    /// the clipped target-policy noise `[S, batch, act]`, or empty (none). Returns each
    /// member's critic loss and, where the actor was stepped, its actor loss.
    pub fn update(
        &mut self,
        core: &mut Core,
        opt_actor: &mut Adam,
        opt_critic: &mut Adam,
        rates: Rates,
        noise: &[f32],
        last_actor_loss: &mut [f64],
    ) -> Result<Vec<UpdateMetrics>, RlError> {
        let s = self.members();
        let (b, o, a, n) = (core.batch_size, core.obs_dim, core.act_dim, self.critic.nets / s);
        let step = &mut self.step;
        step.begin(core, s, n, o, a);

        // Target: y = r + γ (1 − d) min_k Q'_k(s', clip(tanh(μ'(s')) + noise)).
        let u = step.actor_forward(&self.target_actor, true);
        self.action.clear();
        self.action.extend(u.iter().map(|&u| u.tanh()));
        if !noise.is_empty() {
            for (x, &e) in self.action.iter_mut().zip(noise) {
                *x = (*x + e).clamp(-1.0, 1.0);
            }
        }
        step.critic_forward(&self.target_critic, true, Some(&self.action));
        step.targets(rates.gamma, None);

        // Critics: mean_rows Σ_k (Q_k − y)², divided by n when n > 1.
        let scale = if n > 1 { 1.0 / n as f32 } else { 1.0 };
        let critic_values = step.regress_critics(&mut self.critic, opt_critic, rates.lr_critic, scale, core.steps())?;

        if core.updates.is_multiple_of(rates.policy_delay) {
            // Actor: −mean_rows Q_1(s, tanh u) + λ mean(u²), u = μ(s), through the updated
            // first critic.
            let u = step.actor_forward(&self.actor, false);
            self.action.clear();
            self.action.extend(u.iter().map(|&u| u.tanh()));
            step.critic_forward(&self.critic, false, Some(&self.action));
            let lambda = rates.preactivation_penalty as f32;
            let (u, q, dq) = step.actor_loss();
            for m in 0..s {
                let mut sum = 0.0f32;
                for r in 0..b {
                    sum += q[m * n * b + r];
                    dq[m * n * b + r] = -1.0 / b as f32;
                }
                let mut loss = -(sum / b as f32);
                if lambda > 0.0 {
                    let rows = &u[m * b * a..(m + 1) * b * a];
                    let sq = rows.iter().map(|&x| x * x).sum::<f32>() / (b * a) as f32;
                    loss += sq * lambda;
                }
                last_actor_loss[m] = loss as f64;
            }
            check_losses("train/actor_loss", last_actor_loss, core.steps())?;
            step.critic_input_gradient(&self.critic);
            self.du.resize(s * b * a, 0.0);
            let penalty = 2.0 * lambda / (b * a) as f32;
            let u = step.actor_tape.output();
            for m in 0..s {
                for r in 0..b {
                    for j in 0..a {
                        let k = (m * b + r) * a + j;
                        // The first critic's input gradient alone (net m·n).
                        let da = step.dx[(m * n * b + r) * (o + a) + o + j];
                        let t = self.action[k];
                        self.du[k] = da * (1.0 - t * t) + if lambda > 0.0 { penalty * u[k] } else { 0.0 };
                    }
                }
            }
            step.step_actor(&mut self.actor, &self.du, opt_actor, rates.lr_actor);
            track(&mut self.target_actor, &self.actor, rates.tau);
            track(&mut self.target_critic, &self.critic, rates.tau);
        }
        Ok(step.metrics(|m| UpdateMetrics {
            critic_loss: critic_values[m],
            actor_loss: last_actor_loss[m],
            ..UpdateMetrics::default()
        }))
    }
}
