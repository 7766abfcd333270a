//! DDPG (Lillicrap et al. 2016): a deterministic tanh actor, one Q critic, target copies of
//! both with Polyak averaging, Gaussian exploration noise.
//!
//! Three switches, all off by default (the paper's DDPG), turn it into TD3 (Fujimoto et al.
//! 2018), whose remedies address DDPG's overestimated values: `twin_critics` (the target takes
//! the smaller of two critics), `target_noise_std` (clipped noise on the target action) and
//! `policy_delay` (critic updates per actor and target update).

use crate::checkpoint::{Reader, Writer, read_adam, write_optimizer};
use crate::error::{RlError, check_loss};
use crate::nets::{Mlp, TwinCritic, host, init_rng, scalar, soft_update_mlp, soft_update_twin, tensor2};
use crate::replay::{Batch, Replay};
use crate::train::uniform_action;
use crate::{Agent, Backend, Transition, UpdateMetrics};
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// DDPG hyperparameters.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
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
    /// Two critics, the target taking the smaller value (TD3's clipped double Q); the actor
    /// follows the first. `false` is DDPG's single critic.
    pub twin_critics: bool,
    /// Standard deviation of the Gaussian noise added to the target actor's action before the
    /// target critic values it (TD3's target policy smoothing); 0 is off (DDPG).
    pub target_noise_std: f64,
    /// The target noise is clipped to ±this (action units).
    pub target_noise_clip: f64,
    /// Critic updates per actor and target update (TD3's delayed policy update); 1 is DDPG.
    pub policy_delay: u64,
    /// Weight λ of a penalty λ·mean(u²) on the actor's pre-tanh outputs u, added to the actor
    /// loss: it keeps the tanh out of saturation, where its gradient vanishes and a
    /// deterministic actor stays at a bound (bang-bang flight). 0 is DDPG.
    pub preactivation_penalty: f64,
    /// Seed.
    #[serde(skip)]
    pub seed: u64,
}

/// The tag of a DDPG checkpoint whose configuration is a named-field header ([`DdpgHeader`]).
const DDPG_JSON: &[u8] = b"ddpg.json";

/// What a DDPG checkpoint stores before the networks.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct DdpgHeader {
    config: DdpgConfig,
    seed: u64,
    obs_dim: usize,
    act_dim: usize,
    steps: u64,
    episodes: u64,
    updates: u64,
    last_actor_loss: f64,
}

impl DdpgHeader {
    /// The header of a positional format: `ddpg` (`td3` false) or `ddpg2`. Both begin with
    /// lr_actor, lr_critic, gamma, tau, noise_std and batch_size, buffer_size,
    /// learning_starts, seed, obs_dim, act_dim; the second appends its fields.
    fn read_positional(r: &mut Reader, td3: bool) -> Result<Self, RlError> {
        let common = |f: &[f64], u: &[u64], hidden: Vec<usize>| DdpgConfig {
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
            ..DdpgConfig::default()
        };
        let (config, u, updates, last_actor_loss) = if td3 {
            let f = r.f64_array::<9>()?;
            let u = r.u64_array::<9>()?;
            if u[7] > 1 {
                return Err(r.fail("twin_critics flag is neither 0 nor 1"));
            }
            let config = DdpgConfig {
                target_noise_std: f[5],
                target_noise_clip: f[6],
                preactivation_penalty: f[7],
                policy_delay: u[6],
                twin_critics: u[7] == 1,
                ..common(&f, &u, r.usizes()?)
            };
            (config, u.to_vec(), u[8], f[8])
        } else {
            let f = r.f64_array::<5>()?;
            let u = r.u64_array::<6>()?;
            (common(&f, &u, r.usizes()?), u.to_vec(), 0, 0.0)
        };
        Ok(DdpgHeader {
            seed: config.seed,
            config,
            obs_dim: u[4] as usize,
            act_dim: u[5] as usize,
            steps: r.u64()?,
            episodes: r.u64()?,
            updates,
            last_actor_loss,
        })
    }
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
            twin_critics: false,
            target_noise_std: 0.0,
            target_noise_clip: 0.5,
            policy_delay: 1,
            preactivation_penalty: 0.0,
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
    critic: Critic,
    target_actor: Mlp,
    target_critic: Critic,
    opt_actor: ModuleOptimizer,
    opt_critic: ModuleOptimizer,
    replay: Replay,
    rng: ChaCha8Rng,
    batch: Batch,
    steps: u64,
    episodes: u64,
    /// Critic updates done (the policy delay counts them).
    updates: u64,
    /// The last actor loss, reported on the updates that skip the actor.
    last_actor_loss: f64,
}

/// DDPG's single Q network, or TD3's two.
#[derive(Clone)]
enum Critic {
    One(Mlp),
    Two(TwinCritic),
}

impl Critic {
    fn new(
        obs_dim: usize,
        act_dim: usize,
        hidden: &[usize],
        twin: bool,
        device: &Device,
        rng: &mut ChaCha8Rng,
    ) -> Self {
        if twin {
            Critic::Two(TwinCritic::new(obs_dim, act_dim, hidden, device, rng))
        } else {
            Critic::One(Mlp::new(&sizes(obs_dim + act_dim, hidden, 1), device, rng))
        }
    }

    /// The value used in the target: Q, or min(Q1, Q2).
    fn target_value(&self, obs: Tensor<2>, act: Tensor<2>) -> Tensor<2> {
        match self {
            Critic::One(q) => q.forward(Tensor::cat(vec![obs, act], 1)),
            Critic::Two(q) => {
                let (q1, q2) = q.forward(obs, act);
                q1.min_pair(q2)
            }
        }
    }

    /// The value the actor climbs: Q, or Q1.
    fn actor_value(&self, obs: Tensor<2>, act: Tensor<2>) -> Tensor<2> {
        match self {
            Critic::One(q) => q.forward(Tensor::cat(vec![obs, act], 1)),
            Critic::Two(q) => q.forward(obs, act).0,
        }
    }

    /// Mean squared error against `y` (averaged over both critics for the twin).
    fn loss(&self, obs: Tensor<2>, act: Tensor<2>, y: Tensor<2>) -> Tensor<1> {
        match self {
            Critic::One(q) => (q.forward(Tensor::cat(vec![obs, act], 1)) - y).square().mean(),
            Critic::Two(q) => {
                let (q1, q2) = q.forward(obs, act);
                ((q1 - y.clone()).square() + (q2 - y).square()).mean().mul_scalar(0.5)
            }
        }
    }

    fn valid(&self) -> Self {
        match self {
            Critic::One(q) => Critic::One(q.valid()),
            Critic::Two(q) => Critic::Two(q.valid()),
        }
    }

    fn no_grad(self) -> Self {
        match self {
            Critic::One(q) => Critic::One(q.no_grad()),
            Critic::Two(q) => Critic::Two(q.no_grad()),
        }
    }

    /// One optimizer step from `loss`.
    fn step(self, loss: Tensor<1>, opt: &mut ModuleOptimizer, lr: f64) -> Self {
        let grads = loss.backward();
        match self {
            Critic::One(q) => {
                let g = GradientsParams::from_grads(grads, &q);
                Critic::One(opt.step(lr, q, g))
            }
            Critic::Two(q) => {
                let g = GradientsParams::from_grads(grads, &q);
                Critic::Two(opt.step(lr, q, g))
            }
        }
    }

    /// Polyak averaging of a target toward `source` (same kind).
    fn soft_update(self, source: &Critic, tau: f64) -> Self {
        match (self, source) {
            (Critic::One(t), Critic::One(s)) => Critic::One(soft_update_mlp(t, s, tau)),
            (Critic::Two(t), Critic::Two(s)) => Critic::Two(soft_update_twin(t, s, tau)),
            _ => unreachable!("a target critic has its source's kind"),
        }
    }

    fn write(&self, w: &mut Writer) {
        match self {
            Critic::One(q) => w.module(q),
            Critic::Two(q) => w.module(q),
        }
    }

    fn read(self, r: &mut Reader, device: &Device) -> Result<Self, RlError> {
        Ok(match self {
            Critic::One(q) => Critic::One(r.module(q, device)?),
            Critic::Two(q) => Critic::Two(r.module(q, device)?),
        })
    }

    fn parameters(&self) -> Vec<f32> {
        match self {
            Critic::One(q) => crate::checkpoint::param_values(q),
            Critic::Two(q) => crate::checkpoint::param_values(q),
        }
    }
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
        for (field, v) in [
            ("target_noise_std", self.target_noise_std),
            ("target_noise_clip", self.target_noise_clip),
            ("preactivation_penalty", self.preactivation_penalty),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(RlError::Config {
                    field,
                    value: v.to_string(),
                    rule: "must be finite and not negative",
                });
            }
        }
        if self.policy_delay == 0 {
            return Err(RlError::Config {
                field: "policy_delay",
                value: "0".into(),
                rule: "must be at least 1",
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
        let critic = Critic::new(
            obs_dim,
            act_dim,
            &config.hidden,
            config.twin_critics,
            &device,
            &mut init,
        );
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
            updates: 0,
            last_actor_loss: 0.0,
            actor,
            critic,
            config,
            device,
            inner,
            obs_dim,
            act_dim,
        })
    }

    /// One gradient step of the critic(s), and of the actor and the targets every
    /// `policy_delay` calls.
    pub fn train_step(&mut self) -> Result<UpdateMetrics, RlError> {
        let (b, o, a) = (self.config.batch_size, self.obs_dim, self.act_dim);
        let mut batch = std::mem::take(&mut self.batch);
        self.replay.sample(b, &mut self.rng, &mut batch);
        let next_obs = tensor2(&batch.next_obs, b, o, &self.inner);
        let mut next_a = self.target_actor.forward(next_obs.clone()).tanh();
        if self.config.target_noise_std > 0.0 {
            let (std, clip) = (self.config.target_noise_std, self.config.target_noise_clip);
            let eps: Vec<f32> = (0..b * a)
                .map(|_| (std * aris_normal::sample_standard_normal(&mut self.rng)).clamp(-clip, clip) as f32)
                .collect();
            next_a = (next_a + tensor2(&eps, b, a, &self.inner)).clamp(-1.0, 1.0);
        }
        let tq = self.target_critic.target_value(next_obs, next_a);
        let not_done = tensor2(&batch.dones, b, 1, &self.inner).neg().add_scalar(1.0);
        let y = tensor2(&batch.rewards, b, 1, &self.inner) + (not_done * tq).mul_scalar(self.config.gamma);
        let y = Tensor::from_inner(y);
        let obs = tensor2(&batch.obs, b, o, &self.device);
        let act = tensor2(&batch.actions, b, a, &self.device);
        let critic_loss = self.critic.loss(obs.clone(), act, y);
        let cl = scalar(critic_loss.clone().inner());
        check_loss("train/critic_loss", cl, self.steps)?;
        self.critic = self
            .critic
            .clone()
            .step(critic_loss, &mut self.opt_critic, self.config.lr_critic);
        self.updates += 1;

        if self.updates.is_multiple_of(self.config.policy_delay) {
            let u = self.actor.forward(obs.clone());
            let mut actor_loss = self
                .critic
                .clone()
                .no_grad()
                .actor_value(obs, u.clone().tanh())
                .mean()
                .neg();
            if self.config.preactivation_penalty > 0.0 {
                actor_loss = actor_loss + u.square().mean().mul_scalar(self.config.preactivation_penalty);
            }
            let al = scalar(actor_loss.clone().inner());
            check_loss("train/actor_loss", al, self.steps)?;
            let grads = GradientsParams::from_grads(actor_loss.backward(), &self.actor);
            self.actor = self.opt_actor.step(self.config.lr_actor, self.actor.clone(), grads);
            self.last_actor_loss = al;

            let tau = self.config.tau;
            self.target_actor = soft_update_mlp(self.target_actor.clone(), &self.actor, tau);
            self.target_critic = self.target_critic.clone().soft_update(&self.critic, tau);
        }
        self.batch = batch;
        Ok(UpdateMetrics {
            critic_loss: cl,
            actor_loss: self.last_actor_loss,
            ent_coef: 0.0,
            ent_coef_loss: 0.0,
        })
    }

    /// Writes everything needed to resume exactly (networks, targets, optimizer states, replay,
    /// generator, counters, configuration), atomically. The configuration comes first, by name
    /// (the critic's kind decides what follows); [`Ddpg::load`] also reads the older positional
    /// formats `ddpg` and `ddpg2`.
    pub fn save(&self, path: &std::path::Path) -> Result<(), RlError> {
        let mut w = Writer::new();
        w.bytes(DDPG_JSON);
        w.json(&DdpgHeader {
            config: self.config.clone(),
            seed: self.config.seed,
            obs_dim: self.obs_dim,
            act_dim: self.act_dim,
            steps: self.steps,
            episodes: self.episodes,
            updates: self.updates,
            last_actor_loss: self.last_actor_loss,
        });
        w.rng(&self.rng);
        w.module(&self.actor);
        self.critic.write(&mut w);
        w.module(&self.target_actor);
        self.target_critic.write(&mut w);
        write_optimizer(&mut w, &self.opt_actor, path)?;
        write_optimizer(&mut w, &self.opt_critic, path)?;
        self.replay.write(&mut w);
        w.save(path)
    }

    /// Restores an agent saved by [`Ddpg::save`], or one of the positional formats: `ddpg2`, or the
    /// first, `ddpg` (a single critic, no TD3 fields and no updates counter, which only a policy
    /// delay above 1 reads).
    pub fn load(path: &std::path::Path, backend: Backend) -> Result<Self, RlError> {
        let mut r = Reader::open(path)?;
        let header = match r.bytes()?.as_slice() {
            DDPG_JSON => r.json::<DdpgHeader>()?,
            b"ddpg" => DdpgHeader::read_positional(&mut r, false)?,
            b"ddpg2" => DdpgHeader::read_positional(&mut r, true)?,
            _ => return Err(r.fail("not a DDPG checkpoint")),
        };
        let config = DdpgConfig {
            seed: header.seed,
            ..header.config
        };
        let mut agent = Ddpg::new(header.obs_dim, header.act_dim, config, backend)?;
        agent.updates = header.updates;
        agent.last_actor_loss = header.last_actor_loss;
        agent.steps = header.steps;
        agent.episodes = header.episodes;
        agent.rng = r.rng()?;
        agent.actor = r.module(agent.actor, &agent.device)?;
        agent.critic = agent.critic.read(&mut r, &agent.device)?;
        agent.target_actor = r.module(agent.target_actor, &agent.inner)?;
        agent.target_critic = agent.target_critic.read(&mut r, &agent.inner)?;
        agent.opt_actor = read_adam(&mut r)?;
        agent.opt_critic = read_adam(&mut r)?;
        agent.replay = Replay::read(&mut r)?;
        Ok(agent)
    }

    /// The configuration.
    pub fn config(&self) -> &DdpgConfig {
        &self.config
    }

    /// All parameter values (actor, critic, targets), flattened.
    pub fn parameters(&self) -> Vec<f32> {
        let mut v = crate::checkpoint::param_values(&self.actor);
        v.extend(self.critic.parameters());
        v.extend(crate::checkpoint::param_values(&self.target_actor));
        v.extend(self.target_critic.parameters());
        v
    }
}

impl Agent for Ddpg {
    fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    fn act_dim(&self) -> usize {
        self.act_dim
    }

    fn write_action(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) {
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
                self.config.noise_std as f32 * aris_normal::sample_standard_normal(&mut self.rng) as f32
            };
            *d = (s + noise).clamp(-1.0, 1.0);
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
    }
}
