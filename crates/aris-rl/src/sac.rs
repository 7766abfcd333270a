//! Soft actor-critic (Haarnoja et al. 2018) with automatic temperature, over a uniform or a
//! prioritized replay buffer: SAC and the paper's SAC-PER are this one learner with a different
//! [`Replay`].
//!
//! A [`Sac`] is a population of S members trained in lockstep on the off-policy core (a single
//! run is S = 1): every network, target, optimizer state and temperature has a leading member
//! dimension, while each member keeps its own replay buffer, generator and noise. Member i
//! computes bit for bit what a single agent of seed i computes (`tests/population.rs`).
//!
//! Read top to bottom: the configuration, the learner's state, one update (the fused path by
//! default, `fused::sac`; burn's autodiff below), acting, and the learner's part of a
//! checkpoint (the earlier formats' readers are in `legacy.rs`).

use crate::UpdateMetrics;
use crate::adam::Adam;
use crate::checkpoint::{Reader, Writer, read_stacked};
use crate::error::{RlError, check_losses};
use crate::fused::UpdatePath;
use crate::fused::sac::{FusedSac, Optimizers, Rates};
use crate::nets::{
    Critics, Scalars, SquashedGaussian, host3, init_rng, module_values, soft_update, tensor3, with_values,
};
use crate::noise::Ar1Noise;
use crate::offpolicy::{Core, Header, Learner, LearnerConfig, OffPolicy, host_values};
use crate::replay::{PerConfig, Replay};
use crate::train::uniform_action;
use burn::module::Module;
use burn::optim::GradientsParams;
use burn::tensor::Tensor;
use rand_chacha::ChaCha8Rng;

/// Which replay SAC draws from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReplayKind {
    /// Uniform replay (plain SAC).
    Uniform,
    /// Prioritized replay (SAC-PER).
    Prioritized(PerConfig),
}

/// SAC hyperparameters; `Default` is spec section 11.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SacConfig {
    /// Learning rate of the actor.
    pub lr_actor: f64,
    /// Learning rate of the critics.
    pub lr_critic: f64,
    /// Learning rate of the log-temperature.
    pub lr_alpha: f64,
    /// Discount γ.
    pub gamma: f64,
    /// Polyak coefficient τ of the target critics.
    pub tau: f64,
    /// Minibatch size.
    pub batch_size: usize,
    /// Replay capacity.
    pub buffer_size: usize,
    /// Hidden layer widths of actor and critics.
    pub hidden: Vec<usize>,
    /// Steps of uniform random actions before learning starts.
    pub learning_starts: u64,
    /// Initial temperature α.
    pub init_alpha: f64,
    /// Target entropy; `None` means -dim(A).
    pub target_entropy: Option<f64>,
    /// Clamp of the actor's log-std.
    pub log_std_range: (f64, f64),
    /// Lag-1 correlation ρ of the sampling noise, an AR(1) process per action dimension
    /// ([`Ar1Noise`](crate::Ar1Noise)), restarted every episode; 0 is white noise (the paper's
    /// SAC). With ρ > 0 the warm-up actions are tanh of the same process (coherent random
    /// flights) instead of uniform.
    pub noise_correlation: f64,
    /// How the gradient step is computed: `fused` (by hand on the host, the default) or
    /// `autodiff` (burn's backward pass, which every run before the fused path used, and what a
    /// checkpoint or configuration without the setting reads as). The two paths compute the same
    /// update to rounding, so a seed gives another trajectory on each.
    #[serde(default = "UpdatePath::legacy")]
    pub update: UpdatePath,
    /// Replay kind.
    #[serde(skip)]
    pub replay: ReplayKind,
    /// Seed of networks, exploration and sampling.
    #[serde(skip)]
    pub seed: u64,
}

/// The tag of a SAC checkpoint whose configuration is a named-field header and whose optimizer
/// states are [`Adam`]'s. The earlier tags (`legacy.rs`): `sac.json` (the same header, burn's
/// optimizer records) and `sac` (the fields by position).
const SAC_V3: &[u8] = b"sac.v3";

impl Default for SacConfig {
    fn default() -> Self {
        Self {
            lr_actor: 5e-4,
            lr_critic: 5e-4,
            lr_alpha: 5e-4,
            gamma: 0.99,
            tau: 0.005,
            batch_size: 256,
            buffer_size: 500_000,
            hidden: vec![256, 256],
            learning_starts: 1000,
            init_alpha: 1.0,
            target_entropy: None,
            log_std_range: (-20.0, 2.0),
            noise_correlation: 0.0,
            update: UpdatePath::default(),
            replay: ReplayKind::Prioritized(PerConfig::default()),
            seed: 0,
        }
    }
}

impl SacConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), RlError> {
        use crate::error::{check_hidden, check_positive, check_unit, ensure};
        for (field, v) in [
            ("lr_actor", self.lr_actor),
            ("lr_critic", self.lr_critic),
            ("lr_alpha", self.lr_alpha),
        ] {
            check_positive(field, v)?;
        }
        check_positive("init_alpha", self.init_alpha)?;
        check_unit("gamma", self.gamma)?;
        ensure(self.tau > 0.0 && self.tau <= 1.0, "tau", self.tau, "must lie in (0, 1]")?;
        ensure(self.batch_size > 0, "batch_size", self.batch_size, "must be at least 1")?;
        let buffer = self.buffer_size;
        ensure(
            buffer >= self.batch_size,
            "buffer_size",
            buffer,
            "must be at least batch_size",
        )?;
        check_hidden(&self.hidden)?;
        if let ReplayKind::Prioritized(per) = &self.replay {
            per.validate()?;
        }
        let rho = self.noise_correlation;
        ensure(
            (0.0..1.0).contains(&rho),
            "noise_correlation",
            rho,
            "must lie in [0, 1)",
        )?;
        Ok(())
    }
}

impl LearnerConfig for SacConfig {
    fn seed(&self) -> u64 {
        self.seed
    }
    fn with_seed(&self, seed: u64) -> Self {
        SacConfig { seed, ..self.clone() }
    }
    fn for_policy(&self) -> Self {
        SacConfig {
            buffer_size: self.batch_size,
            ..self.clone()
        }
    }
    /// A uniform replay: the checkpoint's own buffer replaces it, and its kind sets `replay`.
    fn for_loading(&self) -> Self {
        SacConfig {
            replay: ReplayKind::Uniform,
            ..self.clone()
        }
    }
    fn batch_size(&self) -> usize {
        self.batch_size
    }
    fn learning_starts(&self) -> u64 {
        self.learning_starts
    }
    fn validate(&self) -> Result<(), RlError> {
        SacConfig::validate(self)
    }
    fn replay(&self, obs_dim: usize, act_dim: usize) -> Replay {
        match self.replay {
            ReplayKind::Uniform => Replay::uniform(self.buffer_size, obs_dim, act_dim),
            ReplayKind::Prioritized(per) => Replay::prioritized(self.buffer_size, obs_dim, act_dim, per),
        }
    }
}

/// The SAC agent: a population of [`members`](OffPolicy::members) members (one for a single
/// run) on the off-policy core.
pub type Sac = OffPolicy<SacLearner>;

/// SAC's networks, temperature, optimizers and noise for every member of a population (the
/// learner of [`Sac`]).
pub struct SacLearner {
    config: SacConfig,
    target_entropy: f64,
    actor: SquashedGaussian,
    critic: Critics,
    target: Critics,
    log_alpha: Scalars,
    opt_actor: Adam,
    opt_critic: Adam,
    opt_alpha: Adam,
    noise: Vec<Ar1Noise>,
    eps: Vec<f32>,
    /// The reparameterization noise of an update's target and actor actions.
    eps_next: Vec<f32>,
    eps_now: Vec<f32>,
    /// On the fused path, the trained values (the modules above then hold the values they
    /// were built or loaded with, and [`modules`](SacLearner::modules) gives the current ones).
    fused: Option<Box<FusedSac>>,
}

impl OffPolicy<SacLearner> {
    /// Member 0's temperature α.
    pub fn alpha(&self) -> f64 {
        self.alphas()[0]
    }

    /// Every member's temperature α.
    pub fn alphas(&self) -> Vec<f64> {
        self.learner.alphas()
    }
}

impl std::fmt::Debug for SacLearner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SacLearner")
            .field("config", &self.config)
            .field("fused", &self.fused.is_some())
            .finish_non_exhaustive()
    }
}

impl SacLearner {
    /// Every member's temperature α.
    fn alphas(&self) -> Vec<f64> {
        let log_alphas = match &self.fused {
            Some(f) => f.log_alpha.iter().map(|&x| x as f64).collect(),
            None => host_values(self.log_alpha.value.val().inner()),
        };
        log_alphas.into_iter().map(f64::exp).collect()
    }

    /// On the fused path, the host state from the modules' values (after building or loading
    /// them); the Adam states are shared by both paths.
    fn refresh_fused(&mut self) {
        self.fused = (self.config.update == UpdatePath::Fused).then(|| {
            Box::new(FusedSac::new(
                self.actor.to_host(),
                self.critic.to_host(),
                self.target.to_host(),
                module_values(&self.log_alpha).remove(0),
                self.actor.log_std_range(),
            ))
        });
    }

    /// The networks with their current values: actor, critics, targets, log-temperatures.
    fn modules(&self) -> (SquashedGaussian, Critics, Critics, Scalars) {
        match &self.fused {
            None => (
                self.actor.clone(),
                self.critic.clone(),
                self.target.clone(),
                self.log_alpha.clone(),
            ),
            Some(f) => (
                self.actor.clone().with_host(&f.actor),
                self.critic.clone().with_host(&f.critic),
                self.target.clone().with_host(&f.target),
                with_values(self.log_alpha.clone(), std::slice::from_ref(&f.log_alpha)),
            ),
        }
    }

    /// One gradient step on the fused path: the draws of the autodiff path below, the losses'
    /// gradients by hand (`fused::sac`).
    fn update_fused(&mut self, core: &mut Core) -> Result<Vec<UpdateMetrics>, RlError> {
        let (s, b, a) = (core.len(), core.batch_size, core.act_dim);
        let n = b * a;
        let (eps_next, eps_now) = (&mut self.eps_next, &mut self.eps_now);
        eps_next.resize(s * n, 0.0);
        eps_now.resize(s * n, 0.0);
        core.sample_host(|i, rng| {
            normals(rng, &mut eps_next[i * n..(i + 1) * n]);
            normals(rng, &mut eps_now[i * n..(i + 1) * n]);
        });
        let c = &self.config;
        let rates = Rates {
            lr_actor: c.lr_actor,
            lr_critic: c.lr_critic,
            lr_alpha: c.lr_alpha,
            gamma: c.gamma,
            tau: c.tau,
            target_entropy: self.target_entropy,
        };
        let opt = Optimizers {
            actor: &mut self.opt_actor,
            critic: &mut self.opt_critic,
            alpha: &mut self.opt_alpha,
        };
        let fused = self.fused.as_mut().expect("the fused path");
        let metrics = fused.update(core, opt, rates, &self.eps_next, &self.eps_now)?;
        core.updates += 1;
        Ok(metrics)
    }

    /// One gradient step by burn's autodiff: critics, actor, temperature, then the targets.
    fn update_autodiff(&mut self, core: &mut Core) -> Result<Vec<UpdateMetrics>, RlError> {
        let (s, b, a) = (core.len(), core.batch_size, core.act_dim);
        let (device, inner) = (core.device.clone(), core.inner.clone());
        let mut eps_next = vec![0.0f32; s * b * a];
        let mut eps_now = vec![0.0f32; s * b * a];
        let n = b * a;
        let batch = core.sample(|i, rng| {
            normals(rng, &mut eps_next[i * n..(i + 1) * n]);
            normals(rng, &mut eps_now[i * n..(i + 1) * n]);
        });
        let alphas = self.alphas();
        let alpha_f32: Vec<f32> = alphas.iter().map(|&x| x as f32).collect();

        // Target: y = r + γ (1 - d) (min Q'(s', a') - α log π(a'|s')), without gradients.
        let (next_a, next_logp) = self
            .actor
            .valid()
            .sample(batch.next_obs.clone(), tensor3(&eps_next, s, b, a, &inner));
        let tq = self.target.min(batch.next_obs, next_a);
        let alpha_inner = core.per_member(&alpha_f32, &inner);
        let y = batch.rewards + batch.not_done * (tq - next_logp * alpha_inner).mul_scalar(self.config.gamma);
        let y = Tensor::from_inner(y);

        // Critics: 0.5 Σ_i mean(w (Q_i - y)²), w the importance weights (1 for uniform replay).
        let q = self.critic.forward(batch.obs.clone(), batch.actions);
        let q_min = host3(q[0].clone().min_pair(q[1].clone()).detach().inner());
        let (d1, d2) = (q[0].clone() - y.clone(), q[1].clone() - y);
        let td = (d1.clone().abs() + d2.clone().abs()).mul_scalar(0.5); // |δ| of (52)
        let critic_loss = ((d1.square() + d2.square()) * batch.weights)
            .mean_dim(1)
            .mul_scalar(0.5);
        let critic_values = host_values(critic_loss.clone().inner());
        check_losses("train/critic_loss", &critic_values, core.steps())?;
        let grads = GradientsParams::from_grads(critic_loss.sum().backward(), &self.critic);
        self.critic = self.opt_critic.step(self.config.lr_critic, self.critic.clone(), grads);
        let td = host3(td.inner());
        core.update_priorities(&td);

        // Actor: mean(α log π(a|s) - min Q(s, a)), critics frozen.
        let (new_a, logp) = self
            .actor
            .sample(batch.obs.clone(), tensor3(&eps_now, s, b, a, &device));
        let p = self.critic.clone().no_grad().min(batch.obs, new_a);
        let alpha_device = core.per_member(&alpha_f32, &device);
        let actor_loss = (logp.clone() * alpha_device - p).mean_dim(1);
        let actor_values = host_values(actor_loss.clone().inner());
        check_losses("train/actor_loss", &actor_values, core.steps())?;
        let grads = GradientsParams::from_grads(actor_loss.sum().backward(), &self.actor);
        self.actor = self.opt_actor.step(self.config.lr_actor, self.actor.clone(), grads);

        // Temperature: -mean(log α (log π + H_target)), log π detached. Each member's mean is
        // taken over its own rows alone, as a single agent takes it.
        let logp = logp.detach().inner();
        let means: Vec<Tensor<1>> = (0..s).map(|i| logp.clone().narrow(0, i, 1).mean()).collect();
        let means = crate::nets::host(Tensor::cat(means, 0).reshape([s, 1]));
        let gaps: Vec<f64> = means.iter().map(|&m| m as f64 + self.target_entropy).collect();
        let neg_gaps: Vec<f32> = gaps.iter().map(|&g| (-g) as f32).collect();
        let log_alphas = host_values(self.log_alpha.value.val().inner());
        let alpha_values: Vec<f64> = log_alphas
            .iter()
            .zip(&neg_gaps)
            .map(|(&la, &g)| (la as f32 * g) as f64)
            .collect();
        check_losses("train/ent_coef_loss", &alpha_values, core.steps())?;
        let alpha_loss = (self.log_alpha.value.val() * core.per_member(&neg_gaps, &device)).sum();
        let grads = GradientsParams::from_grads(alpha_loss.backward(), &self.log_alpha);
        self.log_alpha = self.opt_alpha.step(self.config.lr_alpha, self.log_alpha.clone(), grads);

        self.target = soft_update(
            std::mem::replace(&mut self.target, self.critic.valid()),
            &self.critic,
            self.config.tau,
        );
        core.updates += 1;
        Ok(UpdateMetrics::per_member(&q_min, &td, b, |i| UpdateMetrics {
            critic_loss: critic_values[i],
            actor_loss: actor_values[i],
            ent_coef: alphas[i],
            ent_coef_loss: alpha_values[i],
            ..UpdateMetrics::default()
        }))
    }
}

/// Fills `out` with standard normals from `rng`.
fn normals(rng: &mut ChaCha8Rng, out: &mut [f32]) {
    for x in out.iter_mut() {
        *x = aris_normal::sample_standard_normal(rng) as f32;
    }
}

impl Learner for SacLearner {
    type Config = SacConfig;
    type Actor = SquashedGaussian;
    const NAME: &'static str = "SAC";
    const TAG: &'static [u8] = SAC_V3;
    const TAGS: &'static [&'static [u8]] = &[SAC_V3, crate::legacy::SAC_JSON, crate::legacy::SAC_POSITIONAL];
    const POLICY_TAG: &'static [u8] = b"sac.policy.v1";

    fn build(core: &mut Core, config: SacConfig) -> Self {
        let (obs_dim, act_dim) = (core.obs_dim, core.act_dim);
        let device = core.device.clone();
        let mut init: Vec<ChaCha8Rng> = core.members.iter().map(|m| init_rng(m.seed)).collect();
        let actor = SquashedGaussian::new(
            obs_dim,
            act_dim,
            &config.hidden,
            config.log_std_range,
            &device,
            &mut init,
        );
        let critic = Critics::new(obs_dim, act_dim, &config.hidden, 2, &device, &mut init);
        let target = critic.valid();
        let log_alpha = Scalars::new(config.init_alpha.ln() as f32, core.len(), &device);
        let noise = core
            .members
            .iter_mut()
            .map(|m| {
                let mut n = Ar1Noise::new(act_dim, config.noise_correlation);
                n.reset(&mut m.rng);
                n
            })
            .collect();
        let mut sac = Self {
            target_entropy: config.target_entropy.unwrap_or(-(act_dim as f64)),
            noise,
            eps: vec![0.0; core.len() * act_dim],
            eps_next: Vec::new(),
            eps_now: Vec::new(),
            fused: None,
            opt_actor: Adam::new(),
            opt_critic: Adam::new(),
            opt_alpha: Adam::new(),
            config,
            actor,
            critic,
            target,
            log_alpha,
        };
        sac.refresh_fused();
        sac
    }

    fn config(&self) -> &SacConfig {
        &self.config
    }

    /// With correlated noise, the warm-up actions are tanh of the same AR(1) process (coherent
    /// random flights).
    fn warm_up(&mut self, core: &mut Core, member: usize, out: &mut [f32]) {
        let (m, noise) = (&mut core.members[member], &mut self.noise[member]);
        if noise.correlation() > 0.0 {
            noise.next(&mut m.rng, out);
            out.iter_mut().for_each(|x| *x = x.tanh());
        } else {
            uniform_action(&mut m.rng, out);
        }
    }

    fn act(&mut self, core: &mut Core, obs: &[f32], deterministic: bool, out: &mut [f32]) {
        let (s, o, a) = (core.len(), core.obs_dim, core.act_dim);
        if !deterministic {
            let members = core.members.iter_mut().zip(&mut self.noise);
            for ((m, noise), eps) in members.zip(self.eps.chunks_exact_mut(a)) {
                noise.next(&mut m.rng, eps);
            }
        }
        if let Some(fused) = &mut self.fused {
            fused.act(obs, (!deterministic).then_some(&self.eps[..]), out);
            return;
        }
        let actor = self.actor.valid();
        let obs = tensor3(obs, s, 1, o, &core.inner);
        let act = if deterministic {
            actor.mode(obs)
        } else {
            actor.sample(obs, tensor3(&self.eps, s, 1, a, &core.inner)).0
        };
        for (d, x) in out.iter_mut().zip(host3(act)) {
            *d = x.clamp(-1.0, 1.0);
        }
    }

    fn update(&mut self, core: &mut Core) -> Result<Vec<UpdateMetrics>, RlError> {
        if self.fused.is_some() {
            self.update_fused(core)
        } else {
            self.update_autodiff(core)
        }
    }

    fn episode_ended(&mut self, core: &mut Core, member: usize) {
        self.noise[member].reset(&mut core.members[member].rng);
    }

    fn actor(&self) -> SquashedGaussian {
        match &self.fused {
            None => self.actor.clone(),
            Some(f) => self.actor.clone().with_host(&f.actor),
        }
    }

    fn set_actor(&mut self, actor: SquashedGaussian) {
        if let Some(f) = &mut self.fused {
            f.actor = actor.to_host();
        }
        self.actor = actor;
    }

    /// The critics, the targets, the temperature, and the three optimizer states.
    fn write_networks(&self, w: &mut Writer, member: usize, members: usize) {
        let (_, critic, target, log_alpha) = self.modules();
        w.member_module(&critic, member, members);
        w.member_module(&target, member, members);
        w.member_module(&log_alpha, member, members);
        for opt in [&self.opt_actor, &self.opt_critic, &self.opt_alpha] {
            opt.write_member(w, member, members);
        }
    }

    /// The exploration noise's state.
    fn write_tail(&self, w: &mut Writer, member: usize) {
        w.f64s(self.noise[member].state());
    }

    fn read_header(r: &mut Reader, tag: &[u8]) -> Result<Header<SacConfig>, RlError> {
        match tag {
            crate::legacy::SAC_POSITIONAL => crate::legacy::sac_header(r),
            _ => r.json(),
        }
    }

    fn read_networks(
        &mut self,
        readers: &mut [Reader],
        tag: &[u8],
        actor_ids: Vec<Vec<u64>>,
        core: &Core,
    ) -> Result<(), RlError> {
        let (device, inner) = (&core.device, &core.inner);
        let (critic, critic_ids) = read_stacked(readers, self.critic.clone(), device)?;
        let (target, _) = read_stacked(readers, self.target.clone(), inner)?;
        let (log_alpha, alpha_ids) = read_stacked(readers, self.log_alpha.clone(), device)?;
        (self.critic, self.target, self.log_alpha) = (critic, target, log_alpha);
        let ids = [&actor_ids, &critic_ids, &alpha_ids];
        [self.opt_actor, self.opt_critic, self.opt_alpha] =
            crate::legacy::read_optimizers(readers, tag == SAC_V3, &ids)?
                .try_into()
                .expect("three optimizers");
        Ok(())
    }

    /// The replay's kind (the configuration does not store it), and the noise state: always in
    /// the named-field formats, in the positional one only from its later writers (an older
    /// file loads as white noise).
    fn read_tail(
        &mut self,
        r: &mut Reader,
        core: &Core,
        member: usize,
        tag: &[u8],
        _: &Header<SacConfig>,
    ) -> Result<(), RlError> {
        if let Replay::Prioritized(p) = &core.members[member].replay {
            self.config.replay = ReplayKind::Prioritized(p.config);
        }
        let mut has_noise = true;
        if tag == crate::legacy::SAC_POSITIONAL {
            match crate::legacy::sac_noise_correlation(r)? {
                Some(rho) => self.config.noise_correlation = rho,
                None => has_noise = false,
            }
        }
        let act_dim = core.act_dim;
        self.noise[member] = Ar1Noise::new(act_dim, self.config.noise_correlation);
        if has_noise {
            let state = r.f64s()?;
            if state.len() != act_dim {
                return Err(r.fail("noise state of the wrong length"));
            }
            self.noise[member].set_state(&state);
        }
        Ok(())
    }

    fn loaded(&mut self) {
        self.refresh_fused();
    }

    /// Actor, critics, targets and temperature.
    fn member_parameters(&self, member: usize, members: usize) -> Vec<f32> {
        let (actor, critic, target, log_alpha) = self.modules();
        let mut out = crate::checkpoint::member_values(&actor, member, members);
        out.extend(crate::checkpoint::member_values(&critic, member, members));
        out.extend(crate::checkpoint::member_values(&target, member, members));
        out.extend(crate::checkpoint::member_values(&log_alpha, member, members));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Backend;
    use crate::fused::testing::{assert_acts_alike, assert_grads_close, fill_random};

    /// A population of two on `update`, its buffers filled with the same random transitions.
    fn filled(update: UpdatePath, replay: ReplayKind) -> Sac {
        let (o, a) = (5, 2);
        let config = SacConfig {
            hidden: vec![16, 12],
            batch_size: 32,
            buffer_size: 256,
            learning_starts: 0,
            init_alpha: 0.3,
            update,
            replay,
            ..SacConfig::default()
        };
        let mut sac = Sac::population(o, a, config, &[3, 9], Backend::default_cpu()).unwrap();
        fill_random(&mut sac, o, a);
        sac
    }

    /// The fused update's gradients of every parameter (critics, actor, temperature) and its
    /// losses equal the autodiff update's on the same minibatch and noise, within 1e-5
    /// relative, over several updates (each from the autodiff agent's state), with uniform and
    /// prioritized replay; the TD errors (PER's priorities) too, and the actions.
    #[test]
    fn the_fused_update_equals_burns_autodiff() {
        for replay in [ReplayKind::Uniform, ReplayKind::Prioritized(PerConfig::default())] {
            let mut auto = filled(UpdatePath::Autodiff, replay);
            let mut fused = filled(UpdatePath::Fused, replay);
            for round in 0..4 {
                // The fused agent starts from the autodiff agent's state.
                fused.learner.actor = auto.learner.actor.clone();
                fused.learner.critic = auto.learner.critic.clone();
                fused.learner.target = auto.learner.target.clone();
                fused.learner.log_alpha = auto.learner.log_alpha.clone();
                (
                    fused.learner.opt_actor,
                    fused.learner.opt_critic,
                    fused.learner.opt_alpha,
                ) = (
                    auto.learner.opt_actor.clone(),
                    auto.learner.opt_critic.clone(),
                    auto.learner.opt_alpha.clone(),
                );
                fused.core = auto.core.clone();
                fused.learner.refresh_fused();
                let want = auto.train_step().unwrap();
                let got = fused.train_step().unwrap();
                crate::fused::testing::assert_metrics_close(&got, &want, &format!("round {round}"));
                let (f, a) = (&fused.learner, &auto.learner);
                let optimizers = [
                    (&f.opt_critic, &a.opt_critic, "critic"),
                    (&f.opt_actor, &a.opt_actor, "actor"),
                    (&f.opt_alpha, &a.opt_alpha, "log alpha"),
                ];
                assert_grads_close(&optimizers, &format!("{replay:?} round {round}"));
                for m in 0..2 {
                    let (pf, pa) = (&fused.core.members[m].replay, &auto.core.members[m].replay);
                    if let (Replay::Prioritized(f), Replay::Prioritized(a)) = (pf, pa) {
                        let idx = &auto.core.members[m].batch.indices;
                        for &i in idx {
                            let (x, y) = (f.tree.get(i), a.tree.get(i));
                            assert!((x - y).abs() <= 1e-5 * y.abs(), "priority {i}: {x} vs {y}");
                        }
                    }
                }
            }
            // Acting, stochastic and deterministic, from the same state.
            fused.learner.actor = auto.learner.actor.clone();
            fused.learner.refresh_fused();
            assert_acts_alike(&mut fused, &mut auto);
        }
    }
}
