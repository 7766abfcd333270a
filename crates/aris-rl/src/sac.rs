//! Soft actor-critic (Haarnoja et al. 2018) with automatic temperature, over a uniform or a
//! prioritized replay buffer: SAC and the paper's SAC-PER are this one agent with a different
//! [`Replay`].

use crate::checkpoint::{Reader, Writer, read_adam, write_optimizer};
use crate::error::{RlError, check_loss};
use crate::nets::{GaussianActor, Scalar, TwinCritic, host, init_rng, scalar, soft_update_twin, tensor2};
use crate::noise::Ar1Noise;
use crate::replay::{Batch, PerConfig, Replay};
use crate::train::uniform_action;
use crate::{Agent, Backend, Transition, UpdateMetrics};
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor};
use rand::SeedableRng;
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
    /// Replay kind.
    #[serde(skip)]
    pub replay: ReplayKind,
    /// Seed of networks, exploration and sampling.
    #[serde(skip)]
    pub seed: u64,
}

/// The tag of a SAC checkpoint whose configuration is a named-field header ([`SacHeader`]);
/// the first format's tag, `sac`, stored the fields by position.
const SAC_JSON: &[u8] = b"sac.json";

/// What a SAC checkpoint stores before the networks: the configuration by name, the
/// dimensions and the counters.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct SacHeader {
    config: SacConfig,
    seed: u64,
    obs_dim: usize,
    act_dim: usize,
    steps: u64,
    episodes: u64,
    updates: u64,
}

impl SacHeader {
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
            replay: ReplayKind::Prioritized(PerConfig::default()),
            seed: 0,
        }
    }
}

impl SacConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), RlError> {
        use crate::error::{check_hidden, check_positive, check_unit};
        check_positive("lr_actor", self.lr_actor)?;
        check_positive("lr_critic", self.lr_critic)?;
        check_positive("lr_alpha", self.lr_alpha)?;
        check_positive("init_alpha", self.init_alpha)?;
        check_unit("gamma", self.gamma)?;
        if !(self.tau > 0.0 && self.tau <= 1.0) {
            return Err(RlError::Config {
                field: "tau",
                value: self.tau.to_string(),
                rule: "must lie in (0, 1]",
            });
        }
        if self.batch_size == 0 {
            return Err(RlError::Config {
                field: "batch_size",
                value: "0".into(),
                rule: "must be at least 1",
            });
        }
        if self.buffer_size < self.batch_size {
            return Err(RlError::Config {
                field: "buffer_size",
                value: self.buffer_size.to_string(),
                rule: "must be at least batch_size",
            });
        }
        check_hidden(&self.hidden)?;
        if !(0.0..1.0).contains(&self.noise_correlation) {
            return Err(RlError::Config {
                field: "noise_correlation",
                value: self.noise_correlation.to_string(),
                rule: "must lie in [0, 1)",
            });
        }
        Ok(())
    }
}

/// The SAC agent.
pub struct Sac {
    config: SacConfig,
    device: Device,
    inner: Device,
    obs_dim: usize,
    act_dim: usize,
    target_entropy: f64,
    actor: GaussianActor,
    critic: TwinCritic,
    target: TwinCritic,
    log_alpha: Scalar,
    opt_actor: ModuleOptimizer,
    opt_critic: ModuleOptimizer,
    opt_alpha: ModuleOptimizer,
    replay: Replay,
    rng: ChaCha8Rng,
    noise: Ar1Noise,
    eps: Vec<f32>,
    batch: Batch,
    steps: u64,
    episodes: u64,
    updates: u64,
}

impl Sac {
    /// A fresh agent for the given dimensions on a CPU backend.
    pub fn new(obs_dim: usize, act_dim: usize, config: SacConfig, backend: Backend) -> Result<Self, RlError> {
        config.validate()?;
        let inner = backend.device();
        let device = inner.clone().autodiff();
        let mut init = init_rng(config.seed);
        let actor = GaussianActor::new(
            obs_dim,
            act_dim,
            &config.hidden,
            config.log_std_range,
            &device,
            &mut init,
        );
        let critic = TwinCritic::new(obs_dim, act_dim, &config.hidden, &device, &mut init);
        let target = critic.valid();
        let log_alpha = Scalar::new(config.init_alpha.ln() as f32, &device);
        let replay = match config.replay {
            ReplayKind::Uniform => Replay::uniform(config.buffer_size, obs_dim, act_dim),
            ReplayKind::Prioritized(per) => Replay::prioritized(config.buffer_size, obs_dim, act_dim, per),
        };
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let mut noise = Ar1Noise::new(act_dim, config.noise_correlation);
        noise.reset(&mut rng);
        Ok(Self {
            target_entropy: config.target_entropy.unwrap_or(-(act_dim as f64)),
            rng,
            noise,
            eps: vec![0.0; act_dim],
            opt_actor: AdamConfig::new().init(),
            opt_critic: AdamConfig::new().init(),
            opt_alpha: AdamConfig::new().init(),
            batch: Batch::default(),
            steps: 0,
            episodes: 0,
            updates: 0,
            config,
            device,
            inner,
            obs_dim,
            act_dim,
            actor,
            critic,
            target,
            log_alpha,
            replay,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SacConfig {
        &self.config
    }

    /// The replay buffer.
    pub fn replay(&self) -> &Replay {
        &self.replay
    }

    /// The temperature α.
    pub fn alpha(&self) -> f64 {
        scalar(self.log_alpha.value.val().inner()).exp()
    }

    fn normals(&mut self, n: usize) -> Vec<f32> {
        (0..n)
            .map(|_| aris_normal::sample_standard_normal(&mut self.rng) as f32)
            .collect()
    }

    /// One gradient step on critics, actor and temperature from a sampled minibatch.
    pub fn train_step(&mut self) -> Result<UpdateMetrics, RlError> {
        let (b, o, a) = (self.config.batch_size, self.obs_dim, self.act_dim);
        let mut batch = std::mem::take(&mut self.batch);
        self.replay.sample(b, &mut self.rng, &mut batch);
        let eps_next = self.normals(b * a);
        let eps_now = self.normals(b * a);
        let alpha = self.alpha();

        // Target: y = r + γ (1 - d) (min Q'(s', a') - α log π(a'|s')), without gradients.
        let next_obs = tensor2(&batch.next_obs, b, o, &self.inner);
        let (next_a, next_logp) = self
            .actor
            .valid()
            .sample(next_obs.clone(), tensor2(&eps_next, b, a, &self.inner));
        let (tq1, tq2) = self.target.forward(next_obs, next_a);
        let rewards = tensor2(&batch.rewards, b, 1, &self.inner);
        let not_done = tensor2(&batch.dones, b, 1, &self.inner).neg().add_scalar(1.0);
        let y = rewards + not_done * (tq1.min_pair(tq2) - next_logp.mul_scalar(alpha)).mul_scalar(self.config.gamma);
        let y = Tensor::from_inner(y);

        // Critics: 0.5 Σ_i mean(w (Q_i - y)²), w the importance weights (1 for uniform replay).
        let obs = tensor2(&batch.obs, b, o, &self.device);
        let act = tensor2(&batch.actions, b, a, &self.device);
        let w = tensor2(&batch.weights, b, 1, &self.device);
        let (q1, q2) = self.critic.forward(obs.clone(), act);
        let (d1, d2) = (q1 - y.clone(), q2 - y);
        let td = (d1.clone().abs() + d2.clone().abs()).mul_scalar(0.5); // |δ| of (52)
        let critic_loss = ((d1.square() + d2.square()) * w).mean().mul_scalar(0.5);
        let critic_loss_value = scalar(critic_loss.clone().inner());
        check_loss("train/critic_loss", critic_loss_value, self.steps)?;
        let grads = GradientsParams::from_grads(critic_loss.backward(), &self.critic);
        self.critic = self.opt_critic.step(self.config.lr_critic, self.critic.clone(), grads);
        self.replay.update_priorities(&batch.indices, &host(td.inner()));

        // Actor: mean(α log π(a|s) - min Q(s, a)), critics frozen.
        let (new_a, logp) = self.actor.sample(obs.clone(), tensor2(&eps_now, b, a, &self.device));
        let (p1, p2) = self.critic.clone().no_grad().forward(obs, new_a);
        let actor_loss = (logp.clone().mul_scalar(alpha) - p1.min_pair(p2)).mean();
        let actor_loss_value = scalar(actor_loss.clone().inner());
        check_loss("train/actor_loss", actor_loss_value, self.steps)?;
        let grads = GradientsParams::from_grads(actor_loss.backward(), &self.actor);
        self.actor = self.opt_actor.step(self.config.lr_actor, self.actor.clone(), grads);

        // Temperature: -mean(log α (log π + H_target)), log π detached.
        let logp_mean = logp.detach().inner().mean();
        let entropy_gap = scalar(logp_mean) + self.target_entropy;
        let alpha_loss = self.log_alpha.value.val().mul_scalar(-entropy_gap).mean();
        let alpha_loss_value = scalar(alpha_loss.clone().inner());
        check_loss("train/ent_coef_loss", alpha_loss_value, self.steps)?;
        let grads = GradientsParams::from_grads(alpha_loss.backward(), &self.log_alpha);
        self.log_alpha = self.opt_alpha.step(self.config.lr_alpha, self.log_alpha.clone(), grads);

        self.target = soft_update_twin(
            std::mem::replace(&mut self.target, self.critic.valid()),
            &self.critic,
            self.config.tau,
        );
        self.batch = batch;
        self.updates += 1;
        Ok(UpdateMetrics {
            critic_loss: critic_loss_value,
            actor_loss: actor_loss_value,
            ent_coef: alpha,
            ent_coef_loss: alpha_loss_value,
        })
    }

    /// Writes everything needed to resume exactly: networks, targets, temperature, optimizer
    /// states, replay (with priorities and the sum tree), generator state, counters and the
    /// configuration. Atomic (temporary file, then rename).
    pub fn save(&self, path: &std::path::Path) -> Result<(), RlError> {
        let mut w = Writer::new();
        w.bytes(SAC_JSON);
        w.json(&SacHeader {
            config: self.config.clone(),
            seed: self.config.seed,
            obs_dim: self.obs_dim,
            act_dim: self.act_dim,
            steps: self.steps,
            episodes: self.episodes,
            updates: self.updates,
        });
        w.rng(&self.rng);
        w.module(&self.actor);
        w.module(&self.critic);
        w.module(&self.target);
        w.module(&self.log_alpha);
        for opt in [&self.opt_actor, &self.opt_critic, &self.opt_alpha] {
            write_optimizer(&mut w, opt, path)?;
        }
        self.replay.write(&mut w);
        w.f64s(self.noise.state());
        w.save(path)
    }

    /// Restores an agent saved by [`Sac::save`] on `backend`.
    pub fn load(path: &std::path::Path, backend: Backend) -> Result<Self, RlError> {
        let mut r = Reader::open(path)?;
        let tag = r.bytes()?;
        let header = match tag.as_slice() {
            SAC_JSON => r.json::<SacHeader>()?,
            b"sac" => SacHeader::read_positional(&mut r)?,
            _ => {
                return Err(RlError::Checkpoint {
                    path: path.display().to_string(),
                    message: "not a SAC checkpoint".into(),
                });
            }
        };
        let rng = r.rng()?;
        let (obs_dim, act_dim) = (header.obs_dim, header.act_dim);
        let mut config = SacConfig {
            seed: header.seed,
            replay: ReplayKind::Uniform,
            ..header.config
        };
        let mut agent = Sac::new(obs_dim, act_dim, config.clone(), backend)?;
        agent.actor = r.module(agent.actor, &agent.device)?;
        agent.critic = r.module(agent.critic, &agent.device)?;
        agent.target = r.module(agent.target, &agent.inner)?;
        agent.log_alpha = r.module(agent.log_alpha, &agent.device)?;
        agent.opt_actor = read_adam(&mut r)?;
        agent.opt_critic = read_adam(&mut r)?;
        agent.opt_alpha = read_adam(&mut r)?;
        agent.replay = Replay::read(&mut r)?;
        if let Replay::Prioritized(p) = &agent.replay {
            config.replay = ReplayKind::Prioritized(p.config);
        }
        // The noise state: always in the named-field format, appended to the positional one
        // only by its later writers (an older file loads as white noise).
        let has_noise = if tag.as_slice() == SAC_JSON {
            true
        } else if !r.at_end() {
            config.noise_correlation = r.f64()?;
            true
        } else {
            false
        };
        if has_noise {
            let state = r.f64s()?;
            if state.len() != act_dim {
                return Err(r.fail("noise state of the wrong length"));
            }
            agent.noise = Ar1Noise::new(act_dim, config.noise_correlation);
            agent.noise.set_state(&state);
        }
        agent.config = config;
        agent.rng = rng;
        agent.steps = header.steps;
        agent.episodes = header.episodes;
        agent.updates = header.updates;
        Ok(agent)
    }

    /// Gradient updates done.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// All float parameters of actor, critics, targets and temperature, flattened (for tests
    /// comparing two runs bit for bit).
    pub fn parameters(&self) -> Vec<f32> {
        let mut out = crate::checkpoint::param_values(&self.actor);
        out.extend(crate::checkpoint::param_values(&self.critic));
        out.extend(crate::checkpoint::param_values(&self.target));
        out.extend(crate::checkpoint::param_values(&self.log_alpha));
        out
    }
}

impl std::fmt::Debug for Sac {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sac")
            .field("config", &self.config)
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}

impl Agent for Sac {
    fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    fn act_dim(&self) -> usize {
        self.act_dim
    }

    fn write_action(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) {
        if !deterministic && self.steps < self.config.learning_starts {
            if self.noise.correlation() > 0.0 {
                self.noise.next(&mut self.rng, out);
                return out.iter_mut().for_each(|x| *x = x.tanh());
            }
            return uniform_action(&mut self.rng, out);
        }
        let actor = self.actor.valid();
        let o = tensor2(obs, 1, self.obs_dim, &self.inner);
        let a = if deterministic {
            actor.mode(o)
        } else {
            self.noise.next(&mut self.rng, &mut self.eps);
            actor.sample(o, tensor2(&self.eps, 1, self.act_dim, &self.inner)).0
        };
        for (d, s) in out.iter_mut().zip(host(a)) {
            *d = s.clamp(-1.0, 1.0);
        }
    }

    fn store_transition(&mut self, t: Transition<'_>) {
        let Transition {
            obs,
            action,
            reward,
            next_obs,
            terminated,
            truncated: _,
        } = t;
        self.replay.push(obs, action, reward as f32, next_obs, terminated);
        self.steps += 1;
    }

    fn update(&mut self) -> Result<Option<UpdateMetrics>, RlError> {
        if self.steps < self.config.learning_starts || self.replay.len() < self.config.batch_size {
            return Ok(None);
        }
        self.train_step().map(Some)
    }

    fn steps(&self) -> u64 {
        self.steps
    }

    fn episodes(&self) -> u64 {
        self.episodes
    }

    fn end_episode(&mut self) {
        self.episodes += 1;
        self.noise.reset(&mut self.rng);
    }
}
