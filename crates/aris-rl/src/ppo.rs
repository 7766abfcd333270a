//! PPO (Schulman et al. 2017): a Gaussian policy and a value network trained on on-policy
//! rollouts with the clipped surrogate objective and generalized advantage estimation.

use crate::checkpoint::{Reader, Writer, read_adam, write_optimizer};
use crate::error::RlError;
use crate::nets::{GaussianActor, Mlp, host, init_rng, scalar, tensor2};
use crate::train::{check_length, check_transition};
use crate::{Backend, Population, Transition, UpdateMetrics};
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::Device;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

/// PPO hyperparameters (Stable-Baselines3's defaults).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Learning rate of policy and value networks.
    pub lr: f64,
    /// Discount γ.
    pub gamma: f64,
    /// GAE λ.
    pub gae_lambda: f64,
    /// Clip range ε of the probability ratio.
    pub clip: f64,
    /// Steps per rollout.
    pub n_steps: usize,
    /// Minibatch size.
    pub batch_size: usize,
    /// Passes over each rollout.
    pub n_epochs: usize,
    /// Weight of the value loss.
    pub vf_coef: f64,
    /// Weight of the entropy bonus.
    pub ent_coef: f64,
    /// Hidden widths.
    pub hidden: Vec<usize>,
    /// Seed.
    #[serde(skip)]
    pub seed: u64,
}

/// The tag of a PPO checkpoint whose configuration is a named-field header ([`PpoHeader`]);
/// the first format's tag, `ppo`, stored the fields by position.
const PPO_JSON: &[u8] = b"ppo.json";
/// The tag of a PPO policy file: the header and the actor alone (no value network, optimizer
/// state or rollout). Earlier PPO policy files were whole checkpoints; [`Ppo::load_policy`]
/// reads both.
const PPO_POLICY: &[u8] = b"ppo.policy.v1";

/// What a PPO checkpoint stores before the networks.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct PpoHeader {
    config: PpoConfig,
    seed: u64,
    obs_dim: usize,
    act_dim: usize,
    steps: u64,
    episodes: u64,
}

impl PpoHeader {
    /// The header of the first format (`ppo`), by position.
    fn read_positional(r: &mut Reader) -> Result<Self, RlError> {
        let f = r.f64_array::<6>()?;
        let u = r.u64_array::<5>()?.map(|x| x as usize);
        let seed = r.u64()?;
        let hidden = r.usizes()?;
        let config = PpoConfig {
            lr: f[0],
            gamma: f[1],
            gae_lambda: f[2],
            clip: f[3],
            vf_coef: f[4],
            ent_coef: f[5],
            n_steps: u[0],
            batch_size: u[1],
            n_epochs: u[2],
            hidden,
            seed,
        };
        Ok(PpoHeader {
            config,
            seed,
            obs_dim: u[3],
            act_dim: u[4],
            steps: r.u64()?,
            episodes: r.u64()?,
        })
    }
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            lr: 3e-4,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip: 0.2,
            n_steps: 2048,
            batch_size: 64,
            n_epochs: 10,
            vf_coef: 0.5,
            ent_coef: 0.0,
            hidden: vec![256, 256],
            seed: 0,
        }
    }
}

/// Policy and value networks, optimized together.
#[derive(Module, Debug)]
pub struct PpoNets {
    actor: GaussianActor,
    value: Mlp,
}

/// The PPO agent.
pub struct Ppo {
    config: PpoConfig,
    device: Device,
    inner: Device,
    obs_dim: usize,
    act_dim: usize,
    nets: PpoNets,
    opt: ModuleOptimizer,
    rng: ChaCha8Rng,
    // The rollout.
    obs: Vec<f32>,
    actions: Vec<f32>,
    logp: Vec<f32>,
    values: Vec<f32>,
    rewards: Vec<f32>,
    dones: Vec<f32>,
    last_next_obs: Vec<f32>,
    // The last sampled action's pre-clip value, log-probability and value estimate, kept for
    // the transition `observe` stores next (reused: no allocation per step).
    pending_raw: Vec<f32>,
    pending_logp: f32,
    pending_value: f32,
    steps: u64,
    episodes: u64,
}

impl std::fmt::Debug for Ppo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Ppo")
            .field("config", &self.config)
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}

impl PpoConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), RlError> {
        use crate::error::{check_hidden, check_non_negative, check_positive, check_unit, ensure};
        check_positive("lr", self.lr)?;
        for (field, v) in [("gamma", self.gamma), ("gae_lambda", self.gae_lambda)] {
            check_unit(field, v)?;
        }
        check_positive("clip", self.clip)?;
        check_hidden(&self.hidden)?;
        let batch_ok = self.n_steps > 0 && self.batch_size > 0 && self.batch_size <= self.n_steps;
        ensure(
            batch_ok,
            "batch_size",
            self.batch_size,
            "must be positive and at most n_steps",
        )?;
        ensure(self.n_epochs > 0, "n_epochs", self.n_epochs, "must be at least 1")?;
        for (field, v) in [("vf_coef", self.vf_coef), ("ent_coef", self.ent_coef)] {
            check_non_negative(field, v)?;
        }
        Ok(())
    }
}

impl Ppo {
    /// A fresh agent.
    pub fn new(obs_dim: usize, act_dim: usize, config: PpoConfig, backend: Backend) -> Result<Self, RlError> {
        config.validate()?;
        let inner = backend.device();
        let device = inner.clone().autodiff();
        let mut init = init_rng(config.seed);
        let mut vs = vec![obs_dim];
        vs.extend_from_slice(&config.hidden);
        vs.push(1);
        let nets = PpoNets {
            actor: GaussianActor::new(obs_dim, act_dim, &config.hidden, (-5.0, 1.0), &device, &mut init),
            value: Mlp::new(&vs, &device, &mut init),
        };
        Ok(Self {
            opt: AdamConfig::new().init(),
            rng: aris_env::rng::AGENT.generator(config.seed),
            obs: Vec::new(),
            actions: Vec::new(),
            logp: Vec::new(),
            values: Vec::new(),
            rewards: Vec::new(),
            dones: Vec::new(),
            last_next_obs: vec![0.0; obs_dim],
            pending_raw: vec![0.0; act_dim],
            pending_logp: 0.0,
            pending_value: 0.0,
            steps: 0,
            episodes: 0,
            nets,
            config,
            device,
            inner,
            obs_dim,
            act_dim,
        })
    }

    fn value_of(&self, obs: &[f32]) -> f32 {
        host(
            self.nets
                .value
                .valid()
                .forward(tensor2(obs, 1, self.obs_dim, &self.inner)),
        )[0]
    }

    /// Gaussian log-density of `a` under (mean, log_std), summed over dimensions, `[b, 1]`.
    fn log_prob(
        mean: burn::tensor::Tensor<2>,
        log_std: burn::tensor::Tensor<2>,
        a: burn::tensor::Tensor<2>,
    ) -> burn::tensor::Tensor<2> {
        let z = (a - mean) / log_std.clone().exp();
        let d = log_std.dims()[1] as f64;
        (z.square().mul_scalar(-0.5) - log_std)
            .sum_dim(1)
            .add_scalar(-0.5 * d * (2.0 * std::f64::consts::PI).ln())
    }

    /// PPO epochs over the collected rollout; clears it.
    fn train_rollout(&mut self) -> Result<UpdateMetrics, RlError> {
        let n = self.rewards.len();
        let (o, a) = (self.obs_dim, self.act_dim);
        // GAE (λ) with bootstrapping from the value of the observation after the rollout.
        let mut adv = vec![0.0f32; n];
        let mut next_value = self.value_of(&self.last_next_obs.clone());
        let mut gae = 0.0f32;
        let (g, l) = (self.config.gamma as f32, self.config.gae_lambda as f32);
        for t in (0..n).rev() {
            let nonterminal = 1.0 - self.dones[t];
            let delta = self.rewards[t] + g * next_value * nonterminal - self.values[t];
            gae = delta + g * l * nonterminal * gae;
            adv[t] = gae;
            next_value = self.values[t];
        }
        let returns: Vec<f32> = adv.iter().zip(&self.values).map(|(a, v)| a + v).collect();
        // The value diagnostics: |return − value| over the rollout.
        let td: Vec<f32> = adv.iter().map(|a| a.abs()).collect();
        let mut idx: Vec<usize> = (0..n).collect();
        let bs = self.config.batch_size;
        let mut last = UpdateMetrics::default();
        let (mut ob, mut ab, mut lb, mut advb, mut rb) = (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for _ in 0..self.config.n_epochs {
            idx.shuffle(&mut self.rng);
            for chunk in idx.chunks(bs) {
                let m = chunk.len();
                ob.clear();
                ab.clear();
                lb.clear();
                advb.clear();
                rb.clear();
                for &i in chunk {
                    ob.extend_from_slice(&self.obs[i * o..(i + 1) * o]);
                    ab.extend_from_slice(&self.actions[i * a..(i + 1) * a]);
                    lb.push(self.logp[i]);
                    advb.push(adv[i]);
                    rb.push(returns[i]);
                }
                let mean = advb.iter().sum::<f32>() / m as f32;
                let std = (advb.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / m as f32).sqrt() + 1e-8;
                for x in advb.iter_mut() {
                    *x = (*x - mean) / std;
                }
                let obs_t = tensor2(&ob, m, o, &self.device);
                let (mu, log_std) = self.nets.actor.distribution(obs_t.clone());
                let new_logp = Self::log_prob(mu, log_std.clone(), tensor2(&ab, m, a, &self.device));
                let ratio = (new_logp - tensor2(&lb, m, 1, &self.device)).exp();
                let adv_t = tensor2(&advb, m, 1, &self.device);
                let clip = self.config.clip;
                let surrogate = (ratio.clone() * adv_t.clone()).min_pair(ratio.clamp(1.0 - clip, 1.0 + clip) * adv_t);
                let policy_loss = surrogate.mean().neg();
                let value_loss = (self.nets.value.forward(obs_t) - tensor2(&rb, m, 1, &self.device))
                    .square()
                    .mean();
                let entropy = log_std
                    .sum_dim(1)
                    .mean()
                    .add_scalar(0.5 * a as f64 * (1.0 + (2.0 * std::f64::consts::PI).ln()));
                let loss = policy_loss.clone() + value_loss.clone().mul_scalar(self.config.vf_coef)
                    - entropy.mul_scalar(self.config.ent_coef);
                let pl = scalar(policy_loss.inner());
                let vl = scalar(value_loss.inner());
                if !(pl.is_finite() && vl.is_finite()) {
                    return Err(RlError::NonFinite {
                        what: "train/loss",
                        value: pl + vl,
                        step: self.steps,
                    });
                }
                let grads = GradientsParams::from_grads(loss.backward(), &self.nets);
                self.nets = self.opt.step(self.config.lr, self.nets.clone(), grads);
                last = UpdateMetrics {
                    critic_loss: vl,
                    actor_loss: pl,
                    ..UpdateMetrics::default()
                };
            }
        }
        // The value diagnostics of the whole rollout, once.
        let last = last.with_values(&self.values, &td);
        for v in [
            &mut self.obs,
            &mut self.actions,
            &mut self.logp,
            &mut self.values,
            &mut self.rewards,
            &mut self.dones,
        ] {
            v.clear();
        }
        Ok(last)
    }

    /// Writes everything needed to resume exactly (networks, optimizer state, the rollout
    /// collected so far, generator, counters, configuration), atomically.
    pub fn save(&self, path: &std::path::Path) -> Result<(), RlError> {
        let mut w = Writer::new();
        w.bytes(PPO_JSON);
        w.json(&self.header());
        w.rng(&self.rng);
        w.module(&self.nets);
        write_optimizer(&mut w, &self.opt, path)?;
        for v in [
            &self.obs,
            &self.actions,
            &self.logp,
            &self.values,
            &self.rewards,
            &self.dones,
            &self.last_next_obs,
        ] {
            w.f32s(v);
        }
        w.save(path)
    }

    /// Writes the policy file (atomically): the header and the actor alone, a third of the
    /// networks and none of the optimizer state or rollout. [`Ppo::load_policy`] reads it back
    /// and acts deterministically as this agent does; it cannot resume training.
    pub fn save_policy(&self, path: &std::path::Path) -> Result<(), RlError> {
        let mut w = Writer::new();
        w.bytes(PPO_POLICY);
        w.json(&self.header());
        w.module(&self.nets.actor);
        w.save(path)
    }

    /// Reads a policy file of [`Ppo::save_policy`], or a whole checkpoint (what PPO's policy
    /// files were before).
    pub fn load_policy(path: &std::path::Path, backend: Backend) -> Result<Self, RlError> {
        let mut r = Reader::open(path)?;
        match r.bytes()?.as_slice() {
            PPO_POLICY => {}
            PPO_JSON | b"ppo" => return Self::load(path, backend),
            _ => return Err(r.fail("not a PPO policy file")),
        }
        let header = r.json::<PpoHeader>()?;
        let mut agent = Self::shell(header, backend)?;
        let PpoNets { actor, value } = agent.nets;
        let actor = r.module(actor, &agent.device)?;
        agent.nets = PpoNets { actor, value };
        Ok(agent)
    }

    /// A fresh agent with the configuration and counters of `header`, its networks and state
    /// to be read.
    fn shell(header: PpoHeader, backend: Backend) -> Result<Self, RlError> {
        let config = PpoConfig {
            seed: header.seed,
            ..header.config
        };
        let mut agent = Ppo::new(header.obs_dim, header.act_dim, config, backend)?;
        agent.steps = header.steps;
        agent.episodes = header.episodes;
        Ok(agent)
    }

    /// What a checkpoint or policy file stores first.
    fn header(&self) -> PpoHeader {
        PpoHeader {
            config: self.config.clone(),
            seed: self.config.seed,
            obs_dim: self.obs_dim,
            act_dim: self.act_dim,
            steps: self.steps,
            episodes: self.episodes,
        }
    }

    /// Restores an agent saved by [`Ppo::save`].
    pub fn load(path: &std::path::Path, backend: Backend) -> Result<Self, RlError> {
        let mut r = Reader::open(path)?;
        let header = match r.bytes()?.as_slice() {
            PPO_JSON => r.json::<PpoHeader>()?,
            b"ppo" => PpoHeader::read_positional(&mut r)?,
            _ => return Err(r.fail("not a PPO checkpoint")),
        };
        let mut agent = Self::shell(header, backend)?;
        agent.rng = r.rng()?;
        agent.nets = r.module(agent.nets, &agent.device)?;
        agent.opt = read_adam(&mut r)?;
        agent.obs = r.f32s()?;
        agent.actions = r.f32s()?;
        agent.logp = r.f32s()?;
        agent.values = r.f32s()?;
        agent.rewards = r.f32s()?;
        agent.dones = r.f32s()?;
        agent.last_next_obs = r.f32s()?;
        Ok(agent)
    }

    /// All parameter values, flattened.
    pub fn parameters(&self) -> Vec<f32> {
        crate::checkpoint::param_values(&self.nets)
    }
}

/// A single PPO agent, a population of one.
impl Population for Ppo {
    fn members(&self) -> usize {
        1
    }

    fn member_obs_dim(&self) -> usize {
        self.obs_dim
    }

    fn member_act_dim(&self) -> usize {
        self.act_dim
    }

    fn act_all(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) -> Result<(), RlError> {
        check_length("observation", obs.len(), self.obs_dim)?;
        check_length("action buffer", out.len(), self.act_dim)?;
        let nets = self.nets.valid();
        let o = tensor2(obs, 1, self.obs_dim, &self.inner);
        let (mu, log_std) = nets.actor.distribution(o);
        if deterministic {
            for (d, m) in out.iter_mut().zip(host(mu)) {
                *d = m.clamp(-1.0, 1.0);
            }
            return Ok(());
        }
        let (mu, log_std) = (host(mu), host(log_std));
        let mut logp = 0.0f64;
        for i in 0..self.act_dim {
            let e = aris_normal::sample_standard_normal(&mut self.rng);
            let raw = mu[i] + (log_std[i] as f64).exp() as f32 * e as f32;
            logp += -0.5 * e * e - log_std[i] as f64 - 0.5 * (2.0 * std::f64::consts::PI).ln();
            self.pending_raw[i] = raw;
            out[i] = raw.clamp(-1.0, 1.0);
        }
        self.pending_logp = logp as f32;
        self.pending_value = self.value_of(obs);
        Ok(())
    }

    fn observe_member(&mut self, _member: usize, t: Transition<'_>) -> Result<(), RlError> {
        check_transition(&t, self.obs_dim, self.act_dim)?;
        let Transition {
            obs,
            action: _,
            reward,
            next_obs,
            terminated,
            truncated,
        } = t;
        let mut r = reward as f32;
        // A time limit is not a terminal state: bootstrap it into the reward (as SB3 does).
        if truncated && !terminated {
            r += self.config.gamma as f32 * self.value_of(next_obs);
        }
        self.obs.extend_from_slice(obs);
        self.actions.extend_from_slice(&self.pending_raw);
        self.logp.push(self.pending_logp);
        self.values.push(self.pending_value);
        self.rewards.push(r);
        self.dones.push(if terminated || truncated { 1.0 } else { 0.0 });
        self.last_next_obs.copy_from_slice(next_obs);
        self.steps += 1;
        self.pending_raw.fill(0.0);
        (self.pending_logp, self.pending_value) = (0.0, 0.0);
        Ok(())
    }

    fn update_all(&mut self, out: &mut [UpdateMetrics]) -> Result<bool, RlError> {
        if self.rewards.len() < self.config.n_steps {
            return Ok(false);
        }
        out[0] = self.train_rollout()?;
        Ok(true)
    }

    fn population_steps(&self) -> u64 {
        self.steps
    }

    fn member_episodes(&self, _member: usize) -> u64 {
        self.episodes
    }

    fn end_member_episode(&mut self, _member: usize) {
        self.episodes += 1;
    }
}
