//! What SAC's and DDPG's host updates share: the population's stacked minibatch, the critics'
//! regression onto their targets, the backward passes into actors and critics, their optimizer
//! steps and the value diagnostics. Each learner's own part (SAC's squashed Gaussian head and
//! temperature, DDPG's tanh, target-policy noise and policy delay) stays in its file.

use super::{HostMlp, Input, Scratch, Tape, critic_input, min_critic};
use crate::UpdateMetrics;
use crate::adam::Adam;
use crate::error::{RlError, check_losses};
use crate::nets::polyak;
use crate::offpolicy::Core;

/// The buffers of one update, sized on first use: no allocation once they have their sizes.
#[derive(Clone, Debug, Default)]
pub(crate) struct Step {
    /// Every member's minibatch, stacked `[S, batch, ·]` in member order.
    pub batch: crate::replay::Batch,
    /// The critics' input `[S, batch, obs + act]`.
    x: Vec<f32>,
    /// The critics' targets `[S, batch]`.
    y: Vec<f32>,
    /// Per row: the critics' mean |Q − y| (what prioritized replay reads) …
    pub td: Vec<f32>,
    /// … and the smallest critic's Q (the value diagnostics).
    q_min: Vec<f32>,
    /// ∂L/∂Q, `[S·n, batch]`.
    dq: Vec<f32>,
    /// ∂L/∂x of the critics' input, `[S·n, batch, obs + act]`.
    pub dx: Vec<f32>,
    /// The actors' forward pass (also what acting uses).
    pub actor_tape: Tape,
    critic_tape: Tape,
    actor_grads: Vec<Vec<f32>>,
    critic_grads: Vec<Vec<f32>>,
    scratch: Scratch,
    /// Members, minibatch rows, observation and action widths, critics per member.
    dims: (usize, usize, usize, usize, usize),
}

impl Step {
    /// The buffers of a population with these actors and critics.
    pub fn new(actor: &HostMlp, critic: &HostMlp) -> Self {
        Self {
            actor_grads: vec![Vec::new(); actor.params.len()],
            critic_grads: vec![Vec::new(); critic.params.len()],
            ..Self::default()
        }
    }

    /// Stacks every member's minibatch (already sampled into `core`) for an update of `s`
    /// members with `n` critics each, observations of width `o` and actions of width `a`.
    pub fn begin(&mut self, core: &Core, s: usize, n: usize, o: usize, a: usize) {
        self.batch.stack(core.members.iter().map(|m| &m.batch));
        self.dims = (s, core.batch_size, o, a, n);
    }

    /// `actor`'s output at the minibatch's next observations (`next`) or its observations.
    pub fn actor_forward(&mut self, actor: &HostMlp, next: bool) -> &[f32] {
        let data = if next { &self.batch.next_obs } else { &self.batch.obs };
        actor.forward(Input { data, share: 1 }, self.dims.1, &mut self.actor_tape);
        self.actor_tape.output()
    }

    /// `critic`'s output `[S·n, batch]` at the minibatch's next observations (`next`) or its
    /// observations, and `actions` (`[S, batch, act]`; `None`: the minibatch's).
    pub fn critic_forward(&mut self, critic: &HostMlp, next: bool, actions: Option<&[f32]>) -> &[f32] {
        let (_, b, o, a, n) = self.dims;
        let obs = if next { &self.batch.next_obs } else { &self.batch.obs };
        critic_input(&mut self.x, obs, actions.unwrap_or(&self.batch.actions), o, a);
        critic.forward(
            Input {
                data: &self.x,
                share: n,
            },
            b,
            &mut self.critic_tape,
        );
        self.critic_tape.output()
    }

    /// The targets y = r + γ (1 − d) (min_k Q'_k(s', a') − α log π(a'|s')) from the last
    /// [`critic_forward`](Self::critic_forward) (the target critics at the next observations);
    /// `entropy` gives each row's log π and each member's α, `None` drops the term (DDPG).
    pub fn targets(&mut self, gamma: f64, entropy: Option<(&[f32], &[f32])>) {
        let (s, b, _, _, n) = self.dims;
        let (tq, mb, gamma) = (self.critic_tape.output(), &self.batch, gamma as f32);
        self.y.resize(s * b, 0.0);
        for m in 0..s {
            for r in 0..b {
                let row = m * b + r;
                let mut q = min_critic(tq, m, r, n, b).1;
                if let Some((logp, alphas)) = entropy {
                    q -= logp[row] * alphas[m];
                }
                // (1 − d) is 0 or 1, so the product is exact in either order.
                self.y[row] = mb.rewards[row] + (1.0 - mb.dones[row]) * (q * gamma);
            }
        }
    }

    /// One step of every member's critics towards the targets: L = `scale` · mean_rows
    /// Σ_k w (Q_k − y)², w the minibatch's importance weights (1 for uniform replay), through
    /// `opt` at rate `lr`. Sets the value diagnostics; returns each member's loss.
    pub fn regress_critics(
        &mut self,
        critic: &mut HostMlp,
        opt: &mut Adam,
        lr: f64,
        scale: f32,
        steps: u64,
    ) -> Result<Vec<f64>, RlError> {
        let (s, b, _, _, n) = self.dims;
        self.critic_forward(critic, false, None);
        let (q, mb) = (self.critic_tape.output(), &self.batch);
        self.dq.resize(s * n * b, 0.0);
        self.td.resize(s * b, 0.0);
        self.q_min.resize(s * b, 0.0);
        let mut losses = vec![0.0f64; s];
        for m in 0..s {
            let mut sum = 0.0f32;
            for r in 0..b {
                let row = m * b + r;
                let (w, y) = (mb.weights[row], self.y[row]);
                let (mut sq, mut abs) = (0.0f32, 0.0f32);
                for k in 0..n {
                    let d = q[(m * n + k) * b + r] - y;
                    sq += d * d;
                    abs += d.abs();
                    self.dq[(m * n + k) * b + r] = 2.0 * (w * d) / b as f32 * scale;
                }
                sum += sq * w;
                self.td[row] = abs / n as f32;
                self.q_min[row] = min_critic(q, m, r, n, b).1;
            }
            losses[m] = ((sum / b as f32) * scale) as f64;
        }
        check_losses("train/critic_loss", &losses, steps)?;
        self.critic_backward(critic, true);
        opt.step_host(lr, &mut critic.params, &self.critic_grads);
        Ok(losses)
    }

    /// `critic`'s backward pass (as last run forward) from ∂L/∂Q: into its parameters'
    /// gradients (`params`) or its input's ([`dx`](Self::dx)).
    fn critic_backward(&mut self, critic: &HostMlp, params: bool) {
        let x = Input {
            data: &self.x,
            share: self.dims.4,
        };
        let (grads, dx) = if params {
            (Some(&mut self.critic_grads[..]), None)
        } else {
            (None, Some(&mut self.dx[..]))
        };
        critic.backward(x, &self.critic_tape, &self.dq, grads, dx, &mut self.scratch);
    }

    /// For an actor loss to fill: the last [`actor_forward`](Self::actor_forward)'s output,
    /// the last [`critic_forward`](Self::critic_forward)'s, and ∂L/∂Q, zeroed.
    pub fn actor_loss(&mut self) -> (&[f32], &[f32], &mut [f32]) {
        self.dq.fill(0.0);
        (self.actor_tape.output(), self.critic_tape.output(), &mut self.dq)
    }

    /// ∂L/∂x of the critics' input (into [`dx`](Self::dx)) for the ∂L/∂Q that
    /// [`actor_loss`](Self::actor_loss) gave, through `critic` as last run forward.
    pub fn critic_input_gradient(&mut self, critic: &HostMlp) {
        let (s, b, o, a, n) = self.dims;
        self.dx.resize(s * n * b * (o + a), 0.0);
        self.critic_backward(critic, false);
    }

    /// One step of every member's actor on ∂L/∂(its output) `d_out`, at the minibatch's
    /// observations (the last [`actor_forward`](Self::actor_forward) with `next` false).
    pub fn step_actor(&mut self, actor: &mut HostMlp, d_out: &[f32], opt: &mut Adam, lr: f64) {
        let obs = Input {
            data: &self.batch.obs,
            share: 1,
        };
        let grads = Some(&mut self.actor_grads[..]);
        actor.backward(obs, &self.actor_tape, d_out, grads, None, &mut self.scratch);
        opt.step_host(lr, &mut actor.params, &self.actor_grads);
    }

    /// Each member's metrics: `losses(m)` with the value diagnostics of this update.
    pub fn metrics(&self, losses: impl Fn(usize) -> UpdateMetrics) -> Vec<UpdateMetrics> {
        let (s, b, ..) = self.dims;
        UpdateMetrics::per_member(&self.q_min[..s * b], &self.td[..s * b], b, losses)
    }
}

/// Moves every value of `target` a fraction `tau` of the way to `source`'s (Polyak averaging).
pub(crate) fn track(target: &mut HostMlp, source: &HostMlp, tau: f64) {
    let (keep, take) = ((1.0 - tau) as f32, tau as f32);
    for (t, c) in target.params.iter_mut().zip(&source.params) {
        polyak(t, c, keep, take);
    }
}
