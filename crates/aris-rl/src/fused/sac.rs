//! SAC's update on the host: the same losses as [`Sac::train_step`](crate::Sac::train_step)'s
//! autodiff path, with their gradients written out.
//!
//! The squashed Gaussian head, for one action dimension of one row (ℓ the clamped log-std,
//! σ = e^ℓ, ε the noise, sp the softplus):
//!
//! - u = μ + σ ε, a = tanh u;
//! - log π = Σ_j (−½ ε_j² − ℓ_j) − (d/2) ln 2π − Σ_j 2 (ln 2 − u_j − sp(−2 u_j));
//! - ∂ log π/∂u = 2 − 4 sp′(−2u) (= 2 tanh u), ∂ log π/∂ℓ = −1 directly, ∂u/∂μ = 1,
//!   ∂u/∂ℓ = σ ε, ∂a/∂u = 1 − a²; the clamp passes the gradient where lo ≤ ℓ ≤ hi.

use super::step::{Step, track};
use super::{HostMlp, Input, action_gradient, min_critic};
use crate::UpdateMetrics;
use crate::adam::Adam;
use crate::error::{RlError, check_losses};
use crate::offpolicy::Core;

/// burn's softplus (threshold 20: the identity above it) and its derivative.
fn softplus(x: f32) -> (f32, f32) {
    if x > 20.0 {
        (x, 1.0)
    } else {
        let e = x.exp();
        (e.ln_1p(), e / (1.0 + e))
    }
}

/// The squashed Gaussian head over `rows` rows of the trunk's output (`[rows, 2·act]`: the
/// means, then the raw log-stds) and the noise `[rows, act]`.
#[derive(Clone, Debug, Default)]
pub(crate) struct Head {
    /// u = μ + σ ε.
    pub u: Vec<f32>,
    /// σ ε (∂u/∂ℓ).
    pub std_eps: Vec<f32>,
    /// Whether the clamp passed ℓ's gradient.
    pub pass: Vec<bool>,
    /// tanh u.
    pub action: Vec<f32>,
    /// log π per row.
    pub logp: Vec<f32>,
    /// ∂ log π/∂u.
    pub dlogp_du: Vec<f32>,
}

impl Head {
    /// Evaluates the head (burn's operations in burn's order, in f32).
    pub fn eval(&mut self, out: &[f32], eps: &[f32], act: usize, log_std: (f64, f64), rows: usize) {
        let n = rows * act;
        for v in [&mut self.u, &mut self.std_eps, &mut self.action, &mut self.dlogp_du] {
            v.resize(n, 0.0);
        }
        self.pass.resize(n, false);
        self.logp.resize(rows, 0.0);
        let (lo, hi) = (log_std.0 as f32, log_std.1 as f32);
        let constant = (-0.5 * (2.0 * std::f64::consts::PI).ln() * act as f64) as f32;
        let ln2 = std::f64::consts::LN_2 as f32;
        for r in 0..rows {
            let (mut gauss, mut squash) = (0.0f32, 0.0f32);
            for j in 0..act {
                let (k, raw) = (r * act + j, out[r * 2 * act + act + j]);
                let ls = raw.max(lo).min(hi);
                let se = ls.exp() * eps[k];
                let u = out[r * 2 * act + j] + se;
                let (sp, dsp) = softplus(u * -2.0);
                gauss += eps[k] * eps[k] * -0.5 - ls;
                squash += ((-u - sp) + ln2) * 2.0;
                self.u[k] = u;
                self.std_eps[k] = se;
                self.pass[k] = (lo..=hi).contains(&raw);
                self.action[k] = u.tanh();
                self.dlogp_du[k] = 2.0 - 4.0 * dsp;
            }
            self.logp[r] = (gauss + constant) - squash;
        }
    }

    /// The gradient at the trunk's output (`[rows, 2·act]`) of a loss whose gradients with
    /// respect to the action (`d_action`, `[rows, act]`) and to log π (`d_logp`, one per
    /// row) are given.
    pub fn backward(&self, d_action: &[f32], d_logp: impl Fn(usize) -> f32, act: usize, d_out: &mut [f32]) {
        let rows = self.logp.len();
        for r in 0..rows {
            let dl = d_logp(r);
            for j in 0..act {
                let k = r * act + j;
                let a = self.action[k];
                let du = d_action[k] * (1.0 - a * a) + dl * self.dlogp_du[k];
                d_out[r * 2 * act + j] = du;
                d_out[r * 2 * act + act + j] = if self.pass[k] { du * self.std_eps[k] - dl } else { 0.0 };
            }
        }
    }
}

/// The hyperparameters one update reads.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rates {
    pub lr_actor: f64,
    pub lr_critic: f64,
    pub lr_alpha: f64,
    pub gamma: f64,
    pub tau: f64,
    pub target_entropy: f64,
}

/// The optimizers of actor, critics and temperature.
pub(crate) struct Optimizers<'a> {
    pub actor: &'a mut Adam,
    pub critic: &'a mut Adam,
    pub alpha: &'a mut Adam,
}

/// A SAC population's trained values on the host, and the buffers of its update.
#[derive(Clone, Debug)]
pub(crate) struct FusedSac {
    /// The actors (`S` networks, `obs → hidden… → 2·act`).
    pub actor: HostMlp,
    /// The critics (`S · n` networks, member s's critic k at `s·n + k`).
    pub critic: HostMlp,
    /// The target critics.
    pub target: HostMlp,
    /// Each member's log-temperature.
    pub log_alpha: Vec<f32>,
    pub log_std: (f64, f64),
    pub obs_dim: usize,
    pub act_dim: usize,
    step: Step,
    head: Head,
    /// ∂L/∂a of the actions, then ∂L/∂(the actor's output).
    d_action: Vec<f32>,
    d_out: Vec<f32>,
}

impl FusedSac {
    /// The state of a population whose actor trunk, critics and targets hold these values.
    pub fn new(actor: HostMlp, critic: HostMlp, target: HostMlp, log_alpha: Vec<f32>, log_std: (f64, f64)) -> Self {
        let obs_dim = actor.sizes[0];
        let act_dim = actor.sizes[actor.sizes.len() - 1] / 2;
        Self {
            step: Step::new(&actor, &critic),
            head: Head::default(),
            d_action: Vec::new(),
            d_out: Vec::new(),
            actor,
            critic,
            target,
            log_alpha,
            log_std,
            obs_dim,
            act_dim,
        }
    }

    /// Members.
    pub fn members(&self) -> usize {
        self.actor.nets
    }

    /// Critics per member.
    fn critics(&self) -> usize {
        self.critic.nets / self.members()
    }

    /// Every member's action for its observation (`[S, obs]`): `tanh(μ + σ ε)` with the noise
    /// `eps` (`[S, act]`), or `tanh(μ)` when `eps` is `None`; written into `out`, clamped to
    /// [−1, 1].
    pub fn act(&mut self, obs: &[f32], eps: Option<&[f32]>, out: &mut [f32]) {
        let (s, a) = (self.members(), self.act_dim);
        let tape = &mut self.step.actor_tape;
        self.actor.forward(Input { data: obs, share: 1 }, 1, tape);
        let trunk = tape.output();
        match eps {
            Some(eps) => {
                self.head.eval(trunk, eps, a, self.log_std, s);
                for (d, &x) in out.iter_mut().zip(&self.head.action) {
                    *d = x.clamp(-1.0, 1.0);
                }
            }
            None => {
                for (m, row) in out.chunks_exact_mut(a).zip(trunk.chunks_exact(2 * a)) {
                    for (d, &mu) in m.iter_mut().zip(&row[..a]) {
                        *d = mu.tanh().clamp(-1.0, 1.0);
                    }
                }
            }
        }
    }

    /// One gradient step of every member (minibatches already sampled into `core`): critics,
    /// actor, temperature, then the targets, as the autodiff path orders them. `eps_next` and
    /// `eps_now` are the reparameterization noise of the target's and the actor's actions,
    /// `[S, batch, act]`.
    pub fn update(
        &mut self,
        core: &mut Core,
        opt: Optimizers<'_>,
        rates: Rates,
        eps_next: &[f32],
        eps_now: &[f32],
    ) -> Result<Vec<UpdateMetrics>, RlError> {
        let (s, b, o, a, n) = (
            self.members(),
            core.batch_size,
            self.obs_dim,
            self.act_dim,
            self.critics(),
        );
        let alphas64: Vec<f64> = self.log_alpha.iter().map(|&la| (la as f64).exp()).collect();
        let alphas: Vec<f32> = alphas64.iter().map(|&x| x as f32).collect();
        let (step, head) = (&mut self.step, &mut self.head);
        step.begin(core, s, n, o, a);

        // Target: y = r + γ (1 − d) (min_k Q'_k(s', a') − α log π(a'|s')).
        let trunk = step.actor_forward(&self.actor, true);
        head.eval(trunk, eps_next, a, self.log_std, s * b);
        step.critic_forward(&self.target, true, Some(&head.action));
        step.targets(rates.gamma, Some((&head.logp, &alphas)));

        // Critics: ½ Σ_k mean_rows(w (Q_k − y)²), w the importance weights.
        let critic_values = step.regress_critics(&mut self.critic, opt.critic, rates.lr_critic, 0.5, core.steps())?;
        core.update_priorities(&step.td);

        // Actor: mean_rows(α log π(a|s) − min_k Q_k(s, a)), through the updated critics.
        let trunk = step.actor_forward(&self.actor, false);
        head.eval(trunk, eps_now, a, self.log_std, s * b);
        step.critic_forward(&self.critic, false, Some(&head.action));
        let (_, q, dq) = step.actor_loss();
        let mut actor_values = vec![0.0f64; s];
        for m in 0..s {
            let mut sum = 0.0f32;
            for r in 0..b {
                let (k, p) = min_critic(q, m, r, n, b);
                sum += head.logp[m * b + r] * alphas[m] - p;
                dq[(m * n + k) * b + r] = -1.0 / b as f32;
            }
            actor_values[m] = (sum / b as f32) as f64;
        }
        check_losses("train/actor_loss", &actor_values, core.steps())?;
        step.critic_input_gradient(&self.critic);
        action_gradient(&step.dx, s, n, b, o, a, &mut self.d_action);
        self.d_out.resize(s * b * 2 * a, 0.0);
        head.backward(&self.d_action, |row| alphas[row / b] / b as f32, a, &mut self.d_out);
        step.step_actor(&mut self.actor, &self.d_out, opt.actor, rates.lr_actor);

        // Temperature: −log α (mean log π + H_target), log π detached, per member.
        let mut neg_gaps = vec![0.0f32; s];
        let mut alpha_values = vec![0.0f64; s];
        for m in 0..s {
            let mean = head.logp[m * b..(m + 1) * b].iter().sum::<f32>() / b as f32;
            neg_gaps[m] = (-(mean as f64 + rates.target_entropy)) as f32;
            alpha_values[m] = (self.log_alpha[m] * neg_gaps[m]) as f64;
        }
        check_losses("train/ent_coef_loss", &alpha_values, core.steps())?;
        opt.alpha
            .step_host(rates.lr_alpha, std::slice::from_mut(&mut self.log_alpha), &[neg_gaps]);

        track(&mut self.target, &self.critic, rates.tau);
        Ok(step.metrics(|m| UpdateMetrics {
            critic_loss: critic_values[m],
            actor_loss: actor_values[m],
            ent_coef: alphas64[m],
            ent_coef_loss: alpha_values[m],
            ..UpdateMetrics::default()
        }))
    }
}
