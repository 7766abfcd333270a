//! DDPG (Lillicrap et al. 2016): a deterministic tanh actor, one Q critic, target copies of
//! both with Polyak averaging, Gaussian exploration noise.

use crate::checkpoint::{Reader, Writer, read_adam, write_optimizer};
use crate::error::RlError;
use crate::nets::{Mlp, host, init_rng, scalar, soft_update_mlp, tensor2};
use crate::replay::{Batch, Replay};
use crate::train::uniform_action;
use crate::{Agent, Backend, UpdateMetrics};
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// DDPG hyperparameters.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct DdpgConfig {
    /// Actor learning rate.
    pub lr_actor: f64,
    /// Critic learning rate.
    pub lr_critic: f64,
    /// Discount γ.
    pub gamma: f64,
    /// Polyak τ.
    pub tau: f64,
    /// Minibatch size.
    pub batch_size: usize,
    /// Replay capacity (uniform replay).
    pub buffer_size: usize,
    /// Hidden widths.
    pub hidden: Vec<usize>,
    /// Random steps before learning.
    pub learning_starts: u64,
    /// Standard deviation of the Gaussian exploration noise (action units).
    pub noise_std: f64,
    /// Seed.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub seed: u64,
}

impl Default for DdpgConfig {
    fn default() -> Self {
        Self {
            lr_actor: 5e-4,
            lr_critic: 5e-4,
            gamma: 0.99,
            tau: 0.005,
            batch_size: 256,
            buffer_size: 500_000,
            hidden: vec![256, 256],
            learning_starts: 1000,
            noise_std: 0.1,
            seed: 0,
        }
    }
}

/// The DDPG agent.
pub struct Ddpg {
    config: DdpgConfig,
    device: Device,
    inner: Device,
    obs_dim: usize,
    act_dim: usize,
    actor: Mlp,
    critic: Mlp,
    target_actor: Mlp,
    target_critic: Mlp,
    opt_actor: ModuleOptimizer,
    opt_critic: ModuleOptimizer,
    replay: Replay,
    rng: ChaCha8Rng,
    batch: Batch,
    steps: u64,
    episodes: u64,
}

impl std::fmt::Debug for Ddpg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Ddpg")
            .field("config", &self.config)
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}

fn sizes(input: usize, hidden: &[usize], output: usize) -> Vec<usize> {
    let mut s = vec![input];
    s.extend_from_slice(hidden);
    s.push(output);
    s
}

impl DdpgConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), RlError> {
        use crate::error::{check_hidden, check_positive, check_unit};
        check_positive("lr_actor", self.lr_actor)?;
        check_positive("lr_critic", self.lr_critic)?;
        check_unit("gamma", self.gamma)?;
        check_positive("tau", self.tau)?;
        check_unit("tau", self.tau)?;
        check_hidden(&self.hidden)?;
        if self.batch_size == 0 || self.buffer_size < self.batch_size {
            return Err(RlError::Config {
                field: "batch_size",
                value: self.batch_size.to_string(),
                rule: "must be positive and at most buffer_size",
            });
        }
        if !(self.noise_std.is_finite() && self.noise_std >= 0.0) {
            return Err(RlError::Config {
                field: "noise_std",
                value: self.noise_std.to_string(),
                rule: "must be finite and not negative",
            });
        }
        Ok(())
    }
}

impl Ddpg {
    /// A fresh agent.
    pub fn new(obs_dim: usize, act_dim: usize, config: DdpgConfig, backend: Backend) -> Result<Self, RlError> {
        config.validate()?;
        let inner = backend.device();
        let device = inner.clone().autodiff();
        let mut init = init_rng(config.seed);
        let actor = Mlp::new(&sizes(obs_dim, &config.hidden, act_dim), &device, &mut init);
        let critic = Mlp::new(&sizes(obs_dim + act_dim, &config.hidden, 1), &device, &mut init);
        Ok(Self {
            target_actor: actor.valid(),
            target_critic: critic.valid(),
            replay: Replay::uniform(config.buffer_size, obs_dim, act_dim),
            rng: ChaCha8Rng::seed_from_u64(config.seed),
            opt_actor: AdamConfig::new().init(),
            opt_critic: AdamConfig::new().init(),
            batch: Batch::default(),
            steps: 0,
            episodes: 0,
            actor,
            critic,
            config,
            device,
            inner,
            obs_dim,
            act_dim,
        })
    }

    /// One gradient step of critic and actor.
    pub fn train_step(&mut self) -> Result<UpdateMetrics, RlError> {
        let (b, o, a) = (self.config.batch_size, self.obs_dim, self.act_dim);
        let mut batch = std::mem::take(&mut self.batch);
        self.replay.sample(b, &mut self.rng, &mut batch);
        let next_obs = tensor2(&batch.next_obs, b, o, &self.inner);
        let next_a = self.target_actor.forward(next_obs.clone()).tanh();
        let tq = self.target_critic.forward(Tensor::cat(vec![next_obs, next_a], 1));
        let not_done = tensor2(&batch.dones, b, 1, &self.inner).neg().add_scalar(1.0);
        let y = tensor2(&batch.rewards, b, 1, &self.inner) + (not_done * tq).mul_scalar(self.config.gamma);
        let y = Tensor::from_inner(y);
        let obs = tensor2(&batch.obs, b, o, &self.device);
        let act = tensor2(&batch.actions, b, a, &self.device);
        let q = self.critic.forward(Tensor::cat(vec![obs.clone(), act], 1));
        let critic_loss = (q - y).square().mean();
        let cl = scalar(critic_loss.clone().inner());
        if !cl.is_finite() {
            return Err(RlError::NonFinite {
                what: "train/critic_loss",
                value: cl,
                step: self.steps,
            });
        }
        let grads = GradientsParams::from_grads(critic_loss.backward(), &self.critic);
        self.critic = self.opt_critic.step(self.config.lr_critic, self.critic.clone(), grads);

        let pi = self.actor.forward(obs.clone()).tanh();
        let actor_loss = self
            .critic
            .clone()
            .no_grad()
            .forward(Tensor::cat(vec![obs, pi], 1))
            .mean()
            .neg();
        let al = scalar(actor_loss.clone().inner());
        if !al.is_finite() {
            return Err(RlError::NonFinite {
                what: "train/actor_loss",
                value: al,
                step: self.steps,
            });
        }
        let grads = GradientsParams::from_grads(actor_loss.backward(), &self.actor);
        self.actor = self.opt_actor.step(self.config.lr_actor, self.actor.clone(), grads);

        let tau = self.config.tau;
        self.target_actor = soft_update_mlp(self.target_actor.clone(), &self.actor, tau);
        self.target_critic = soft_update_mlp(self.target_critic.clone(), &self.critic, tau);
        self.batch = batch;
        Ok(UpdateMetrics {
            critic_loss: cl,
            actor_loss: al,
            ent_coef: 0.0,
            ent_coef_loss: 0.0,
        })
    }

    /// Writes everything needed to resume exactly (networks, targets, optimizer states, replay,
    /// generator, counters, configuration), atomically.
    pub fn save(&self, path: &std::path::Path) -> Result<(), RlError> {
        let mut w = Writer::new();
        w.bytes(b"ddpg");
        let c = &self.config;
        for v in [c.lr_actor, c.lr_critic, c.gamma, c.tau, c.noise_std] {
            w.f64(v);
        }
        for v in [
            c.batch_size as u64,
            c.buffer_size as u64,
            c.learning_starts,
            c.seed,
            self.obs_dim as u64,
            self.act_dim as u64,
        ] {
            w.u64(v);
        }
        w.usizes(&c.hidden);
        w.u64(self.steps);
        w.u64(self.episodes);
        w.rng(&self.rng);
        w.module(&self.actor);
        w.module(&self.critic);
        w.module(&self.target_actor);
        w.module(&self.target_critic);
        write_optimizer(&mut w, &self.opt_actor, path)?;
        write_optimizer(&mut w, &self.opt_critic, path)?;
        self.replay.write(&mut w);
        w.save(path)
    }

    /// Restores an agent saved by [`Ddpg::save`].
    pub fn load(path: &std::path::Path, backend: Backend) -> Result<Self, RlError> {
        let mut r = Reader::open(path)?;
        if r.bytes()? != b"ddpg" {
            return Err(r.fail("not a DDPG checkpoint"));
        }
        let f = r.f64_array::<5>()?;
        let u = r.u64_array::<6>()?;
        let hidden = r.usizes()?;
        let config = DdpgConfig {
            lr_actor: f[0],
            lr_critic: f[1],
            gamma: f[2],
            tau: f[3],
            noise_std: f[4],
            batch_size: u[0] as usize,
            buffer_size: u[1] as usize,
            learning_starts: u[2],
            seed: u[3],
            hidden,
        };
        let mut agent = Ddpg::new(u[4] as usize, u[5] as usize, config, backend)?;
        agent.steps = r.u64()?;
        agent.episodes = r.u64()?;
        agent.rng = r.rng()?;
        agent.actor = r.module(agent.actor, &agent.device)?;
        agent.critic = r.module(agent.critic, &agent.device)?;
        agent.target_actor = r.module(agent.target_actor, &agent.inner)?;
        agent.target_critic = r.module(agent.target_critic, &agent.inner)?;
        agent.opt_actor = read_adam(&mut r)?;
        agent.opt_critic = read_adam(&mut r)?;
        agent.replay = Replay::read(&mut r)?;
        Ok(agent)
    }

    /// All parameter values (actor, critic, targets), flattened.
    pub fn parameters(&self) -> Vec<f32> {
        let mut v = crate::checkpoint::param_values(&self.actor);
        v.extend(crate::checkpoint::param_values(&self.critic));
        v.extend(crate::checkpoint::param_values(&self.target_actor));
        v.extend(crate::checkpoint::param_values(&self.target_critic));
        v
    }
}

impl Agent for Ddpg {
    fn act(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) {
        if !deterministic && self.steps < self.config.learning_starts {
            return uniform_action(&mut self.rng, out);
        }
        let a = host(
            self.actor
                .valid()
                .forward(tensor2(obs, 1, self.obs_dim, &self.inner))
                .tanh(),
        );
        for (d, s) in out.iter_mut().zip(a) {
            let noise = if deterministic {
                0.0
            } else {
                self.config.noise_std as f32 * aris_channel::sample_standard_normal(&mut self.rng) as f32
            };
            *d = (s + noise).clamp(-1.0, 1.0);
        }
    }

    fn observe(
        &mut self,
        obs: &[f32],
        action: &[f32],
        reward: f64,
        next_obs: &[f32],
        terminated: bool,
        _truncated: bool,
    ) {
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
    }
}
