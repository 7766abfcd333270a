//! DDPG's (and TD3's) update on the host: the same losses as the autodiff path of
//! [`Ddpg::train_step`](crate::Ddpg::train_step), with their gradients written out.
//!
//! The actor's output u goes through a = tanh u (∂a/∂u = 1 − a²); the pre-activation penalty
//! λ mean(u²) adds 2λu / (batch · act) to ∂L/∂u.

use super::{HostMlp, Input, Scratch, Tape, critic_input, min_critic};
use crate::UpdateMetrics;
use crate::adam::Adam;
use crate::error::{RlError, check_losses};
use crate::nets::polyak;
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
    buf: Buffers,
}

/// Everything an update writes before it reads it (sized on first use).
#[derive(Clone, Debug, Default)]
struct Buffers {
    /// Every member's minibatch, stacked `[S, batch, ·]` in member order.
    batch: crate::replay::Batch,
    next_action: Vec<f32>,
    action: Vec<f32>,
    x: Vec<f32>,
    y: Vec<f32>,
    /// Per row: the critics' mean |Q − y| and the smaller critic's Q (the value diagnostics).
    td: Vec<f32>,
    q_min: Vec<f32>,
    dq: Vec<f32>,
    dx: Vec<f32>,
    du: Vec<f32>,
    actor_tape: Tape,
    critic_tape: Tape,
    actor_grads: Vec<Vec<f32>>,
    critic_grads: Vec<Vec<f32>>,
    scratch: Scratch,
}

impl FusedDdpg {
    /// The state of a population whose networks hold these values.
    pub fn new(actor: HostMlp, critic: HostMlp, target_actor: HostMlp, target_critic: HostMlp) -> Self {
        let buf = Buffers {
            actor_grads: vec![Vec::new(); actor.params.len()],
            critic_grads: vec![Vec::new(); critic.params.len()],
            ..Buffers::default()
        };
        Self {
            actor,
            critic,
            target_actor,
            target_critic,
            buf,
        }
    }

    /// Members.
    fn members(&self) -> usize {
        self.actor.nets
    }

    /// Every member's deterministic action tanh(actor(obs)) for its observation (`[S, obs]`),
    /// into `out` (`[S, act]`).
    pub fn act(&mut self, obs: &[f32], out: &mut [f32]) {
        self.actor
            .forward(Input { data: obs, share: 1 }, 1, &mut self.buf.actor_tape);
        for (d, &u) in out.iter_mut().zip(self.buf.actor_tape.output()) {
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
        let buf = &mut self.buf;
        buf.batch.stack(core.members.iter().map(|m| &m.batch));
        let mb = &buf.batch;
        let gamma = rates.gamma as f32;

        // Target: y = r + γ (1 − d) min_k Q'_k(s', clip(tanh(μ'(s')) + noise)).
        self.target_actor.forward(
            Input {
                data: &mb.next_obs,
                share: 1,
            },
            b,
            &mut buf.actor_tape,
        );
        buf.next_action.clear();
        buf.next_action
            .extend(buf.actor_tape.output().iter().map(|&u| u.tanh()));
        if !noise.is_empty() {
            for (x, &e) in buf.next_action.iter_mut().zip(noise) {
                *x = (*x + e).clamp(-1.0, 1.0);
            }
        }
        critic_input(&mut buf.x, &mb.next_obs, &buf.next_action, o, a);
        self.target_critic
            .forward(Input { data: &buf.x, share: n }, b, &mut buf.critic_tape);
        let tq = buf.critic_tape.output();
        buf.y.resize(s * b, 0.0);
        for m in 0..s {
            for r in 0..b {
                let row = m * b + r;
                buf.y[row] = mb.rewards[row] + ((1.0 - mb.dones[row]) * min_critic(tq, m, r, n, b).1) * gamma;
            }
        }

        // Critics: mean_rows Σ_k (Q_k − y)², divided by n when n > 1.
        critic_input(&mut buf.x, &mb.obs, &mb.actions, o, a);
        self.critic
            .forward(Input { data: &buf.x, share: n }, b, &mut buf.critic_tape);
        let q = buf.critic_tape.output();
        buf.dq.resize(s * n * b, 0.0);
        buf.td.resize(s * b, 0.0);
        buf.q_min.resize(s * b, 0.0);
        let scale = if n > 1 { 1.0 / n as f32 } else { 1.0 };
        let mut critic_values = vec![0.0f64; s];
        for m in 0..s {
            let mut sum = 0.0f32;
            for r in 0..b {
                let (mut sq, mut abs) = (0.0f32, 0.0f32);
                for k in 0..n {
                    let d = q[(m * n + k) * b + r] - buf.y[m * b + r];
                    sq += d * d;
                    abs += d.abs();
                    buf.dq[(m * n + k) * b + r] = 2.0 * d / b as f32 * scale;
                }
                sum += sq;
                buf.td[m * b + r] = abs / n as f32;
                buf.q_min[m * b + r] = min_critic(q, m, r, n, b).1;
            }
            critic_values[m] = ((sum / b as f32) * scale) as f64;
        }
        check_losses("train/critic_loss", &critic_values, core.steps())?;
        let x = Input { data: &buf.x, share: n };
        self.critic.backward(
            x,
            &buf.critic_tape,
            &buf.dq,
            Some(&mut buf.critic_grads),
            None,
            &mut buf.scratch,
        );
        opt_critic.step_host(rates.lr_critic, &mut self.critic.params, &buf.critic_grads);

        if core.updates.is_multiple_of(rates.policy_delay) {
            // Actor: −mean_rows Q_1(s, tanh u) + λ mean(u²), u = μ(s), through the updated
            // first critic.
            self.actor.forward(
                Input {
                    data: &mb.obs,
                    share: 1,
                },
                b,
                &mut buf.actor_tape,
            );
            let u = buf.actor_tape.output();
            buf.action.clear();
            buf.action.extend(u.iter().map(|&u| u.tanh()));
            critic_input(&mut buf.x, &mb.obs, &buf.action, o, a);
            self.critic
                .forward(Input { data: &buf.x, share: n }, b, &mut buf.critic_tape);
            let q = buf.critic_tape.output();
            let lambda = rates.preactivation_penalty as f32;
            buf.dq.fill(0.0);
            for m in 0..s {
                let mut sum = 0.0f32;
                for r in 0..b {
                    sum += q[m * n * b + r];
                    buf.dq[m * n * b + r] = -1.0 / b as f32;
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
            buf.dx.resize(s * n * b * (o + a), 0.0);
            let x = Input { data: &buf.x, share: n };
            self.critic
                .backward(x, &buf.critic_tape, &buf.dq, None, Some(&mut buf.dx), &mut buf.scratch);
            buf.du.resize(s * b * a, 0.0);
            let penalty = 2.0 * lambda / (b * a) as f32;
            for m in 0..s {
                for r in 0..b {
                    for j in 0..a {
                        let k = (m * b + r) * a + j;
                        // The first critic's input gradient alone (net m·n).
                        let da = buf.dx[(m * n * b + r) * (o + a) + o + j];
                        let t = buf.action[k];
                        buf.du[k] = da * (1.0 - t * t) + if lambda > 0.0 { penalty * u[k] } else { 0.0 };
                    }
                }
            }
            let obs = Input {
                data: &mb.obs,
                share: 1,
            };
            self.actor.backward(
                obs,
                &buf.actor_tape,
                &buf.du,
                Some(&mut buf.actor_grads),
                None,
                &mut buf.scratch,
            );
            opt_actor.step_host(rates.lr_actor, &mut self.actor.params, &buf.actor_grads);
            let (keep, take) = ((1.0 - rates.tau) as f32, rates.tau as f32);
            for (t, c) in self.target_actor.params.iter_mut().zip(&self.actor.params) {
                polyak(t, c, keep, take);
            }
            for (t, c) in self.target_critic.params.iter_mut().zip(&self.critic.params) {
                polyak(t, c, keep, take);
            }
        }
        Ok((0..s)
            .map(|m| {
                UpdateMetrics {
                    critic_loss: critic_values[m],
                    actor_loss: last_actor_loss[m],
                    ..UpdateMetrics::default()
                }
                .with_values(&self.buf.q_min[m * b..(m + 1) * b], &self.buf.td[m * b..(m + 1) * b])
            })
            .collect())
    }
}
