//! Soft actor-critic (Haarnoja et al. 2018) with automatic temperature, over a uniform or a
//! prioritized replay buffer: SAC and the paper's SAC-PER are this one agent with a different
//! [`Replay`].
//!
//! A [`Sac`] is a population of S members trained in lockstep (a single run is S = 1): every
//! network, target, optimizer state and temperature has a leading member dimension, so each
//! layer of all members is one batched matmul, while each member keeps its own replay buffer,
//! generator and noise. Member i computes bit for bit what a single agent of seed i computes
//! (`tests/population.rs`).

use crate::adam::Adam;
use crate::checkpoint::{Reader, read_stacked};
use crate::error::{RlError, check_loss};
use crate::fused::UpdatePath;
use crate::fused::sac::{FusedSac, Optimizers, Rates};
use crate::nets::{
    Critics, Scalars, SquashedGaussian, host3, init_rng, module_values, soft_update, tensor3, with_values,
};
use crate::noise::Ar1Noise;
use crate::offpolicy::{
    Core, Header, OffPolicy, PolicyFiles, check_members, debug_via_core, host_values, open_members,
    policy_files_via_fields, population_via_core, read_headers, read_optimizers,
};
use crate::replay::{PerConfig, Replay};
use crate::train::uniform_action;
use crate::{Backend, UpdateMetrics};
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

/// The tag of a SAC checkpoint whose configuration is a named-field header ([`SacHeader`]) and
/// whose optimizer states are [`Adam`]'s. The earlier tags: `sac.json` (the same header, burn's
/// optimizer records) and `sac` (the fields by position).
const SAC_V3: &[u8] = b"sac.v3";
/// The tag of a policy file (the actor alone).
const SAC_POLICY: &[u8] = b"sac.policy.v1";
const SAC_JSON: &[u8] = b"sac.json";

/// What a SAC checkpoint stores before the networks (the off-policy learners' header).
type SacHeader = Header<SacConfig>;

impl Header<SacConfig> {
    /// The header of the first format (`sac`): nine floats, six integers, the widths and the
    /// counters, by position.
    fn read_positional(r: &mut Reader) -> Result<Self, RlError> {
        let f = r.f64_array::<9>()?;
        let u = r.u64_array::<6>()?;
        let hidden = r.usizes()?;
        let config = SacConfig {
            lr_actor: f[0],
            lr_critic: f[1],
            lr_alpha: f[2],
            gamma: f[3],
            tau: f[4],
            init_alpha: f[5],
            log_std_range: (f[6], f[7]),
            noise_correlation: 0.0,
            update: UpdatePath::legacy(),
            target_entropy: if f[8].is_nan() { None } else { Some(f[8]) },
            batch_size: u[0] as usize,
            buffer_size: u[1] as usize,
            learning_starts: u[2],
            seed: u[3],
            hidden,
            replay: ReplayKind::Uniform,
        };
        Ok(SacHeader {
            config,
            seed: u[3],
            obs_dim: u[4] as usize,
            act_dim: u[5] as usize,
            steps: r.u64()?,
            episodes: r.u64()?,
            updates: r.u64()?,
            last_actor_loss: None,
        })
    }
}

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

/// The SAC agent: a population of [`members`](Sac::members) members (one for a single run).
pub struct Sac {
    config: SacConfig,
    core: Core,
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
    /// were built or loaded with, and [`modules`](Sac::modules) gives the current ones).
    fused: Option<Box<FusedSac>>,
}

impl Sac {
    /// A fresh agent for the given dimensions on a CPU backend (a population of one, seeded by
    /// `config.seed`).
    pub fn new(obs_dim: usize, act_dim: usize, config: SacConfig, backend: Backend) -> Result<Self, RlError> {
        let seed = config.seed;
        Self::population(obs_dim, act_dim, config, &[seed], backend)
    }

    /// A population of `seeds.len()` fresh agents with the same hyperparameters; member i is
    /// seeded by `seeds[i]` (its networks, exploration and sampling), exactly as
    /// `Sac::new` with `config.seed = seeds[i]` seeds a single agent.
    pub fn population(
        obs_dim: usize,
        act_dim: usize,
        config: SacConfig,
        seeds: &[u64],
        backend: Backend,
    ) -> Result<Self, RlError> {
        config.validate()?;
        let replay = || match config.replay {
            ReplayKind::Uniform => Replay::uniform(config.buffer_size, obs_dim, act_dim),
            ReplayKind::Prioritized(per) => Replay::prioritized(config.buffer_size, obs_dim, act_dim, per),
        };
        let mut core = Core::new(
            obs_dim,
            act_dim,
            seeds,
            config.batch_size,
            config.learning_starts,
            replay,
            backend,
        )?;
        let device = core.device.clone();
        let mut init: Vec<ChaCha8Rng> = seeds.iter().map(|&s| init_rng(s)).collect();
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
        let log_alpha = Scalars::new(config.init_alpha.ln() as f32, seeds.len(), &device);
        let noise = core
            .members
            .iter_mut()
            .map(|m| {
                let mut n = Ar1Noise::new(act_dim, config.noise_correlation);
                n.reset(&mut m.rng);
                n
            })
            .collect();
        let config = SacConfig {
            seed: seeds[0],
            ..config
        };
        let mut sac = Self {
            target_entropy: config.target_entropy.unwrap_or(-(act_dim as f64)),
            noise,
            eps: vec![0.0; seeds.len() * act_dim],
            eps_next: Vec::new(),
            eps_now: Vec::new(),
            fused: None,
            opt_actor: Adam::new(),
            opt_critic: Adam::new(),
            opt_alpha: Adam::new(),
            config,
            core,
            actor,
            critic,
            target,
            log_alpha,
        };
        sac.refresh_fused();
        Ok(sac)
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

    /// The stacked actor with its current values.
    fn actor_module(&self) -> SquashedGaussian {
        match &self.fused {
            None => self.actor.clone(),
            Some(f) => self.actor.clone().with_host(&f.actor),
        }
    }

    /// Replaces the stacked actor (a policy file's, or one member's).
    fn set_actor(&mut self, actor: SquashedGaussian) {
        if let Some(f) = &mut self.fused {
            f.actor = actor.to_host();
        }
        self.actor = actor;
    }

    /// The configuration (its `seed` is member 0's).
    pub fn config(&self) -> &SacConfig {
        &self.config
    }

    /// Members of the population.
    pub fn members(&self) -> usize {
        self.core.len()
    }

    /// Each member's seed.
    pub fn seeds(&self) -> Vec<u64> {
        self.core.members.iter().map(|m| m.seed).collect()
    }

    /// Member 0's replay buffer.
    pub fn replay(&self) -> &Replay {
        &self.core.members[0].replay
    }

    /// Member 0's temperature α.
    pub fn alpha(&self) -> f64 {
        self.alphas()[0]
    }

    /// Every member's temperature α.
    pub fn alphas(&self) -> Vec<f64> {
        let log_alphas = match &self.fused {
            Some(f) => f.log_alpha.iter().map(|&x| x as f64).collect(),
            None => host_values(self.log_alpha.value.val().inner()),
        };
        log_alphas.into_iter().map(f64::exp).collect()
    }

    /// One gradient step of every member on critics, actor and temperature, each from its own
    /// sampled minibatch; member i's metrics at index i.
    pub fn train_step(&mut self) -> Result<Vec<UpdateMetrics>, RlError> {
        if self.fused.is_some() {
            return self.train_step_fused();
        }
        let (s, b, a) = (self.members(), self.core.batch_size, self.core.act_dim);
        let (device, inner) = (self.core.device.clone(), self.core.inner.clone());
        let mut eps_next = vec![0.0f32; s * b * a];
        let mut eps_now = vec![0.0f32; s * b * a];
        let n = b * a;
        let batch = self.core.sample(|i, rng| {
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
        let alpha_inner = self.core.per_member(&alpha_f32, &inner);
        let y = batch.rewards + batch.not_done * (tq - next_logp * alpha_inner).mul_scalar(self.config.gamma);
        let y = Tensor::from_inner(y);

        // Critics: 0.5 Σ_i mean(w (Q_i - y)²), w the importance weights (1 for uniform replay).
        let q = self.critic.forward(batch.obs.clone(), batch.actions);
        let (d1, d2) = (q[0].clone() - y.clone(), q[1].clone() - y);
        let td = (d1.clone().abs() + d2.clone().abs()).mul_scalar(0.5); // |δ| of (52)
        let critic_loss = ((d1.square() + d2.square()) * batch.weights)
            .mean_dim(1)
            .mul_scalar(0.5);
        let critic_values = host_values(critic_loss.clone().inner());
        for &v in &critic_values {
            check_loss("train/critic_loss", v, self.core.steps())?;
        }
        let grads = GradientsParams::from_grads(critic_loss.sum().backward(), &self.critic);
        self.critic = self.opt_critic.step(self.config.lr_critic, self.critic.clone(), grads);
        self.core.update_priorities(&host3(td.inner()));

        // Actor: mean(α log π(a|s) - min Q(s, a)), critics frozen.
        let (new_a, logp) = self
            .actor
            .sample(batch.obs.clone(), tensor3(&eps_now, s, b, a, &device));
        let p = self.critic.clone().no_grad().min(batch.obs, new_a);
        let alpha_device = self.core.per_member(&alpha_f32, &device);
        let actor_loss = (logp.clone() * alpha_device - p).mean_dim(1);
        let actor_values = host_values(actor_loss.clone().inner());
        for &v in &actor_values {
            check_loss("train/actor_loss", v, self.core.steps())?;
        }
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
        for &v in &alpha_values {
            check_loss("train/ent_coef_loss", v, self.core.steps())?;
        }
        let alpha_loss = (self.log_alpha.value.val() * self.core.per_member(&neg_gaps, &device)).sum();
        let grads = GradientsParams::from_grads(alpha_loss.backward(), &self.log_alpha);
        self.log_alpha = self.opt_alpha.step(self.config.lr_alpha, self.log_alpha.clone(), grads);

        self.target = soft_update(
            std::mem::replace(&mut self.target, self.critic.valid()),
            &self.critic,
            self.config.tau,
        );
        self.core.updates += 1;
        Ok((0..s)
            .map(|i| UpdateMetrics {
                critic_loss: critic_values[i],
                actor_loss: actor_values[i],
                ent_coef: alphas[i],
                ent_coef_loss: alpha_values[i],
            })
            .collect())
    }

    /// [`train_step`](Self::train_step) on the fused path: the same losses and draws, their
    /// gradients by hand (`fused::sac`).
    fn train_step_fused(&mut self) -> Result<Vec<UpdateMetrics>, RlError> {
        let (s, b, a) = (self.members(), self.core.batch_size, self.core.act_dim);
        let n = b * a;
        let (eps_next, eps_now) = (&mut self.eps_next, &mut self.eps_now);
        eps_next.resize(s * n, 0.0);
        eps_now.resize(s * n, 0.0);
        self.core.sample_host(|i, rng| {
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
        let metrics = fused.update(&mut self.core, opt, rates, &self.eps_next, &self.eps_now)?;
        self.core.updates += 1;
        Ok(metrics)
    }

    /// Writes everything member `member` needs to resume exactly, as a single agent's
    /// checkpoint: its networks, targets, temperature, optimizer states, replay (with
    /// priorities and the sum tree), generator state, noise, counters and the configuration
    /// (with its seed). Atomic (temporary file, then rename).
    pub fn save_member(&self, member: usize, path: &std::path::Path) -> Result<(), RlError> {
        let (s, m) = (self.members(), &self.core.members[member]);
        let (_, critic, target, log_alpha) = self.modules();
        let mut w = self.checkpoint_writer(SAC_V3, member);
        w.member_module(&critic, member, s);
        w.member_module(&target, member, s);
        w.member_module(&log_alpha, member, s);
        for opt in [&self.opt_actor, &self.opt_critic, &self.opt_alpha] {
            opt.write_member(&mut w, member, s);
        }
        m.replay.write(&mut w);
        w.f64s(self.noise[member].state());
        w.save(path)
    }

    /// Restores a population from one checkpoint per member (written by
    /// [`save_member`](Self::save_member), or by a single agent of any earlier format), in
    /// member order. The members must share every hyperparameter but the seed, and their step
    /// and update counts.
    pub fn load_population(paths: &[&std::path::Path], backend: Backend) -> Result<Self, RlError> {
        let (mut readers, tag) = open_members(paths, &[SAC_V3, SAC_JSON, b"sac"])?;
        let (headers, rngs) = read_headers(&mut readers, |r| match tag.as_slice() {
            b"sac" => SacHeader::read_positional(r),
            _ => r.json::<SacHeader>(),
        })?;
        check_members(&headers, &readers, |h| {
            let c = SacConfig {
                seed: 0,
                ..h.config.clone()
            };
            (c, h.obs_dim, h.act_dim, h.steps, h.updates)
        })?;
        let first = &headers[0];
        let seeds: Vec<u64> = headers.iter().map(|h| h.seed).collect();
        let (obs_dim, act_dim) = (first.obs_dim, first.act_dim);
        let mut config = SacConfig {
            seed: first.seed,
            replay: ReplayKind::Uniform,
            ..first.config.clone()
        };
        let mut agent = Sac::population(obs_dim, act_dim, config.clone(), &seeds, backend)?;
        let (device, inner) = (agent.core.device.clone(), agent.core.inner.clone());
        let (actor, actor_ids) = read_stacked(&mut readers, agent.actor, &device)?;
        let (critic, critic_ids) = read_stacked(&mut readers, agent.critic, &device)?;
        let (target, _) = read_stacked(&mut readers, agent.target, &inner)?;
        let (log_alpha, alpha_ids) = read_stacked(&mut readers, agent.log_alpha, &device)?;
        (agent.actor, agent.critic, agent.target, agent.log_alpha) = (actor, critic, target, log_alpha);
        let ids = [&actor_ids, &critic_ids, &alpha_ids];
        [agent.opt_actor, agent.opt_critic, agent.opt_alpha] = read_optimizers(&mut readers, tag == SAC_V3, &ids)?
            .try_into()
            .expect("three optimizers");
        for (i, r) in readers.iter_mut().enumerate() {
            let replay = Replay::read(r)?;
            if let Replay::Prioritized(p) = &replay {
                config.replay = ReplayKind::Prioritized(p.config);
            }
            let h = &headers[i];
            agent.core.restore(i, replay, rngs[i].clone(), h.steps, h.episodes);
            // The noise state: always in the named-field formats, appended to the positional
            // one only by its later writers (an older file loads as white noise).
            let has_noise = if tag != b"sac" {
                true
            } else if !r.at_end() {
                config.noise_correlation = r.f64()?;
                true
            } else {
                false
            };
            agent.noise[i] = Ar1Noise::new(act_dim, config.noise_correlation);
            if has_noise {
                let state = r.f64s()?;
                if state.len() != act_dim {
                    return Err(r.fail("noise state of the wrong length"));
                }
                agent.noise[i].set_state(&state);
            }
        }
        agent.core.updates = first.updates;
        agent.config = config;
        agent.refresh_fused();
        Ok(agent)
    }

    /// Gradient updates done.
    pub fn updates(&self) -> u64 {
        self.core.updates
    }

    /// All float parameters of actor, critics, targets and temperature, flattened (for tests
    /// comparing two runs bit for bit), of member 0.
    pub fn parameters(&self) -> Vec<f32> {
        self.member_parameters(0)
    }

    /// [`parameters`](Self::parameters) of member `member`.
    pub fn member_parameters(&self, member: usize) -> Vec<f32> {
        let s = self.members();
        let (actor, critic, target, log_alpha) = self.modules();
        let mut out = crate::checkpoint::member_values(&actor, member, s);
        out.extend(crate::checkpoint::member_values(&critic, member, s));
        out.extend(crate::checkpoint::member_values(&target, member, s));
        out.extend(crate::checkpoint::member_values(&log_alpha, member, s));
        out
    }
}

/// Fills `out` with standard normals from `rng`.
fn normals(rng: &mut ChaCha8Rng, out: &mut [f32]) {
    for x in out.iter_mut() {
        *x = aris_normal::sample_standard_normal(rng) as f32;
    }
}

debug_via_core!(Sac);

policy_files_via_fields!(Sac, SacConfig, SquashedGaussian, SAC_POLICY, "SAC");

impl OffPolicy for Sac {
    fn core(&self) -> &Core {
        &self.core
    }

    fn core_mut(&mut self) -> &mut Core {
        &mut self.core
    }

    /// With correlated noise, the warm-up actions are tanh of the same AR(1) process (coherent
    /// random flights).
    fn warm_up(&mut self, member: usize, out: &mut [f32]) {
        let (m, noise) = (&mut self.core.members[member], &mut self.noise[member]);
        if noise.correlation() > 0.0 {
            noise.next(&mut m.rng, out);
            out.iter_mut().for_each(|x| *x = x.tanh());
        } else {
            uniform_action(&mut m.rng, out);
        }
    }

    fn act_members(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) {
        let (s, o, a) = (self.members(), self.core.obs_dim, self.core.act_dim);
        if let Some(fused) = &mut self.fused {
            if !deterministic {
                let members = self.core.members.iter_mut().zip(&mut self.noise);
                for ((m, noise), eps) in members.zip(self.eps.chunks_exact_mut(a)) {
                    noise.next(&mut m.rng, eps);
                }
            }
            fused.act(obs, (!deterministic).then_some(&self.eps[..]), out);
            return;
        }
        let actor = self.actor.valid();
        let obs = tensor3(obs, s, 1, o, &self.core.inner);
        let act = if deterministic {
            actor.mode(obs)
        } else {
            let members = self.core.members.iter_mut().zip(&mut self.noise);
            for ((m, noise), eps) in members.zip(self.eps.chunks_exact_mut(a)) {
                noise.next(&mut m.rng, eps);
            }
            actor.sample(obs, tensor3(&self.eps, s, 1, a, &self.core.inner)).0
        };
        for (d, x) in out.iter_mut().zip(host3(act)) {
            *d = x.clamp(-1.0, 1.0);
        }
    }

    fn train(&mut self) -> Result<Vec<UpdateMetrics>, RlError> {
        self.train_step()
    }

    fn episode_ended(&mut self, member: usize) {
        self.noise[member].reset(&mut self.core.members[member].rng);
    }
}

population_via_core!(Sac);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Population, Transition};
    use rand::{Rng, SeedableRng};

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
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        for step in 0..200 {
            for m in 0..2 {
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
                sac.observe_member(m, t).unwrap();
            }
        }
        sac
    }

    /// Every element of `got` within 1e-5 of `want`, relative to the largest magnitude of the
    /// parameter (a sum's rounding is relative to its terms, not to a cancelled result).
    fn assert_close(got: &[f32], want: &[f32], what: &str) {
        assert_eq!(got.len(), want.len(), "{what}");
        let scale = want.iter().fold(0.0f32, |m, x| m.max(x.abs())).max(f32::MIN_POSITIVE);
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            assert!((g - w).abs() <= 1e-5 * scale, "{what}[{i}]: fused {g} against autodiff {w} (scale {scale})");
        }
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
                fused.actor = auto.actor.clone();
                fused.critic = auto.critic.clone();
                fused.target = auto.target.clone();
                fused.log_alpha = auto.log_alpha.clone();
                (fused.opt_actor, fused.opt_critic, fused.opt_alpha) =
                    (auto.opt_actor.clone(), auto.opt_critic.clone(), auto.opt_alpha.clone());
                fused.core = auto.core.clone();
                fused.refresh_fused();
                let want = auto.train_step().unwrap();
                let got = fused.train_step().unwrap();
                for (g, w) in got.iter().zip(&want) {
                    for (x, y, what) in [
                        (g.critic_loss, w.critic_loss, "critic loss"),
                        (g.actor_loss, w.actor_loss, "actor loss"),
                        (g.ent_coef, w.ent_coef, "alpha"),
                        (g.ent_coef_loss, w.ent_coef_loss, "alpha loss"),
                    ] {
                        assert!((x - y).abs() <= 1e-5 * y.abs().max(1e-3), "round {round} {what}: {x} vs {y}");
                    }
                }
                for (opt_f, opt_a, name) in [
                    (&fused.opt_critic, &auto.opt_critic, "critic"),
                    (&fused.opt_actor, &auto.opt_actor, "actor"),
                    (&fused.opt_alpha, &auto.opt_alpha, "log alpha"),
                ] {
                    assert_eq!(opt_f.last_grads.len(), opt_a.last_grads.len(), "{name}");
                    for (j, (g, w)) in opt_f.last_grads.iter().zip(&opt_a.last_grads).enumerate() {
                        assert_close(g, w, &format!("{replay:?} round {round}: {name} parameter {j}"));
                    }
                }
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
            fused.actor = auto.actor.clone();
            fused.refresh_fused();
            let obs: Vec<f32> = (0..10).map(|i| (i as f32 * 0.7).sin()).collect();
            for deterministic in [true, false] {
                let (mut x, mut y) = ([0.0f32; 4], [0.0f32; 4]);
                let (mf, ma) = (fused.core.members.clone(), auto.core.members.clone());
                fused.act_members(&obs, deterministic, &mut x);
                auto.act_members(&obs, deterministic, &mut y);
                assert_close(&x, &y, &format!("actions (deterministic: {deterministic})"));
                (fused.core.members, auto.core.members) = (mf, ma);
            }
        }
    }
}
