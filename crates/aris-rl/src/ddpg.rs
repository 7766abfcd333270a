//! DDPG (Lillicrap et al. 2016): a deterministic tanh actor, one Q critic, target copies of
//! both with Polyak averaging, Gaussian exploration noise.
//!
//! Three switches, all off by default (the paper's DDPG), turn it into TD3 (Fujimoto et al.
//! 2018), whose remedies address DDPG's overestimated values: `twin_critics` (the target takes
//! the smaller of two critics), `target_noise_std` (clipped noise on the target action) and
//! `policy_delay` (critic updates per actor and target update).

//!
//! Like [`Sac`](crate::Sac), a [`Ddpg`] is a population of S members trained in lockstep on the
//! shared off-policy core; its critic is `n` Q networks per member (SB3's `n_critics`: 1 for
//! DDPG, 2 for TD3).

use crate::adam::Adam;
use crate::checkpoint::{Reader, read_stacked};
use crate::error::{RlError, check_loss};
use crate::nets::{Critics, StackedMlp, draw_mlp, host3, init_rng, sizes, soft_update, tensor3};
use crate::offpolicy::{
    Core, Header, OffPolicy, PolicyFiles, check_members, debug_via_core, host_values, open_members,
    policy_files_via_fields, population_via_core, read_headers, read_optimizers,
};
use crate::replay::Replay;

use crate::{Backend, UpdateMetrics};
use burn::module::Module;
use burn::optim::GradientsParams;
use burn::tensor::Tensor;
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

/// The tag of a DDPG checkpoint whose configuration is a named-field header ([`DdpgHeader`]) and
/// whose optimizer states are [`Adam`]'s; `ddpg.json` had the same header and burn's optimizer
/// records, `ddpg` and `ddpg2` their fields by position.
const DDPG_V3: &[u8] = b"ddpg.v3";
/// The tag of a policy file (the actor alone).
const DDPG_POLICY: &[u8] = b"ddpg.policy.v1";
const DDPG_JSON: &[u8] = b"ddpg.json";

/// What a DDPG checkpoint stores before the networks (the off-policy learners' header, with
/// the last actor loss).
type DdpgHeader = Header<DdpgConfig>;

impl Header<DdpgConfig> {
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
            last_actor_loss: Some(last_actor_loss),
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

/// The DDPG agent: a population of [`members`](Ddpg::members) members (one for a single run).
pub struct Ddpg {
    config: DdpgConfig,
    core: Core,
    actor: StackedMlp,
    critic: Critics,
    target_actor: StackedMlp,
    target_critic: Critics,
    opt_actor: Adam,
    opt_critic: Adam,
    /// Each member's last actor loss, reported on the updates that skip the actor.
    last_actor_loss: Vec<f64>,
}

debug_via_core!(Ddpg);

impl DdpgConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), RlError> {
        use crate::error::{check_hidden, check_non_negative, check_positive, check_unit, ensure};
        for (field, v) in [("lr_actor", self.lr_actor), ("lr_critic", self.lr_critic)] {
            check_positive(field, v)?;
        }
        check_unit("gamma", self.gamma)?;
        check_positive("tau", self.tau).and(check_unit("tau", self.tau))?;
        check_hidden(&self.hidden)?;
        let batch_ok = self.batch_size > 0 && self.buffer_size >= self.batch_size;
        ensure(
            batch_ok,
            "batch_size",
            self.batch_size,
            "must be positive and at most buffer_size",
        )?;
        for (field, v) in [
            ("noise_std", self.noise_std),
            ("target_noise_std", self.target_noise_std),
            ("target_noise_clip", self.target_noise_clip),
            ("preactivation_penalty", self.preactivation_penalty),
        ] {
            check_non_negative(field, v)?;
        }
        ensure(
            self.policy_delay > 0,
            "policy_delay",
            self.policy_delay,
            "must be at least 1",
        )?;
        Ok(())
    }
}

impl Ddpg {
    /// A fresh agent (a population of one, seeded by `config.seed`).
    pub fn new(obs_dim: usize, act_dim: usize, config: DdpgConfig, backend: Backend) -> Result<Self, RlError> {
        let seed = config.seed;
        Self::population(obs_dim, act_dim, config, &[seed], backend)
    }

    /// A population of `seeds.len()` fresh agents with the same hyperparameters; member i is
    /// what `Ddpg::new` with `config.seed = seeds[i]` builds.
    pub fn population(
        obs_dim: usize,
        act_dim: usize,
        config: DdpgConfig,
        seeds: &[u64],
        backend: Backend,
    ) -> Result<Self, RlError> {
        config.validate()?;
        let core = Core::new(
            obs_dim,
            act_dim,
            seeds,
            config.batch_size,
            config.learning_starts,
            || Replay::uniform(config.buffer_size, obs_dim, act_dim),
            backend,
        )?;
        let mut init: Vec<ChaCha8Rng> = seeds.iter().map(|&s| init_rng(s)).collect();
        let actor_sizes = sizes(obs_dim, &config.hidden, act_dim);
        let nets: Vec<_> = init.iter_mut().map(|r| draw_mlp(&actor_sizes, r)).collect();
        let actor = StackedMlp::from_draws(&actor_sizes, &nets, &core.device);
        let n = if config.twin_critics { 2 } else { 1 };
        let critic = Critics::new(obs_dim, act_dim, &config.hidden, n, &core.device, &mut init);
        Ok(Self {
            target_actor: actor.valid(),
            target_critic: critic.valid(),
            opt_actor: Adam::new(),
            opt_critic: Adam::new(),
            last_actor_loss: vec![0.0; seeds.len()],
            actor,
            critic,
            config: DdpgConfig {
                seed: seeds[0],
                ..config
            },
            core,
        })
    }

    /// Members of the population.
    pub fn members(&self) -> usize {
        self.core.len()
    }

    /// One gradient step of the critics of every member, and of the actors and the targets
    /// every `policy_delay` calls; member i's metrics at index i.
    pub fn train_step(&mut self) -> Result<Vec<UpdateMetrics>, RlError> {
        let (s, b, a) = (self.members(), self.core.batch_size, self.core.act_dim);
        let inner = self.core.inner.clone();
        let (std, clip) = (self.config.target_noise_std, self.config.target_noise_clip);
        let mut eps = vec![0.0f32; if std > 0.0 { s * b * a } else { 0 }];
        let n = b * a;
        let batch = self.core.sample(|i, rng| {
            if std > 0.0 {
                for x in &mut eps[i * n..(i + 1) * n] {
                    *x = (std * aris_normal::sample_standard_normal(rng)).clamp(-clip, clip) as f32;
                }
            }
        });
        let mut next_a = self.target_actor.forward(batch.next_obs.clone()).tanh();
        if std > 0.0 {
            next_a = (next_a + tensor3(&eps, s, b, a, &inner)).clamp(-1.0, 1.0);
        }
        let tq = self.target_critic.min(batch.next_obs, next_a);
        let y = batch.rewards + (batch.not_done * tq).mul_scalar(self.config.gamma);
        let y = Tensor::from_inner(y);
        // Mean squared error against y, averaged over the critics.
        let q = self.critic.forward(batch.obs.clone(), batch.actions);
        let k = q.len();
        let mut sq = q.into_iter().map(|q| (q - y.clone()).square());
        let first = sq.next().expect("at least one critic");
        let mut critic_loss = sq.fold(first, |acc, x| acc + x).mean_dim(1);
        if k > 1 {
            critic_loss = critic_loss.mul_scalar(1.0 / k as f64);
        }
        let critic_values = host_values(critic_loss.clone().inner());
        for &v in &critic_values {
            check_loss("train/critic_loss", v, self.core.steps())?;
        }
        let grads = GradientsParams::from_grads(critic_loss.sum().backward(), &self.critic);
        self.critic = self.opt_critic.step(self.config.lr_critic, self.critic.clone(), grads);
        self.core.updates += 1;

        if self.core.updates.is_multiple_of(self.config.policy_delay) {
            let u = self.actor.forward(batch.obs.clone());
            let q1 = self
                .critic
                .clone()
                .no_grad()
                .forward(batch.obs, u.clone().tanh())
                .swap_remove(0);
            let mut actor_loss = q1.mean_dim(1).neg();
            if self.config.preactivation_penalty > 0.0 {
                let penalty = u.square().reshape([s, b * a]).mean_dim(1).reshape([s, 1, 1]);
                actor_loss = actor_loss + penalty.mul_scalar(self.config.preactivation_penalty);
            }
            let actor_values = host_values(actor_loss.clone().inner());
            for &v in &actor_values {
                check_loss("train/actor_loss", v, self.core.steps())?;
            }
            let grads = GradientsParams::from_grads(actor_loss.sum().backward(), &self.actor);
            self.actor = self.opt_actor.step(self.config.lr_actor, self.actor.clone(), grads);
            self.last_actor_loss = actor_values;

            let tau = self.config.tau;
            self.target_actor = soft_update(self.target_actor.clone(), &self.actor, tau);
            self.target_critic = soft_update(self.target_critic.clone(), &self.critic, tau);
        }
        Ok((0..s)
            .map(|i| UpdateMetrics {
                critic_loss: critic_values[i],
                actor_loss: self.last_actor_loss[i],
                ent_coef: 0.0,
                ent_coef_loss: 0.0,
            })
            .collect())
    }

    /// The stacked actor.
    fn actor_module(&self) -> StackedMlp {
        self.actor.clone()
    }

    /// Replaces the stacked actor (a policy file's, or one member's).
    fn set_actor(&mut self, actor: StackedMlp) {
        self.actor = actor;
    }

    /// Writes everything member `member` needs to resume exactly (networks, targets, optimizer
    /// states, replay, generator, counters, configuration with its seed) as a single agent's
    /// checkpoint, atomically. The configuration comes first, by name (the critic count decides
    /// what follows); [`Ddpg::load`] also reads the earlier formats `ddpg.json`, `ddpg2`, `ddpg`.
    pub fn save_member(&self, member: usize, path: &std::path::Path) -> Result<(), RlError> {
        let (s, m) = (self.members(), &self.core.members[member]);
        let mut w = self.checkpoint_writer(DDPG_V3, member);
        w.member_module(&self.critic, member, s);
        w.member_module(&self.target_actor, member, s);
        w.member_module(&self.target_critic, member, s);
        self.opt_actor.write_member(&mut w, member, s);
        self.opt_critic.write_member(&mut w, member, s);
        m.replay.write(&mut w);
        w.save(path)
    }

    /// Restores a population from one checkpoint per member, in member order; the members must
    /// share every hyperparameter but the seed, and their step and update counts. Reads this
    /// version's format and the earlier ones: `ddpg.json`, `ddpg2`, and the first, `ddpg` (a
    /// single critic, no TD3 fields and no updates counter, which only a policy delay above 1
    /// reads).
    pub fn load_population(paths: &[&std::path::Path], backend: Backend) -> Result<Self, RlError> {
        let (mut readers, tag) = open_members(paths, &[DDPG_V3, DDPG_JSON, b"ddpg", b"ddpg2"])?;
        let (headers, rngs) = read_headers(&mut readers, |r| match tag.as_slice() {
            b"ddpg" => DdpgHeader::read_positional(r, false),
            b"ddpg2" => DdpgHeader::read_positional(r, true),
            _ => r.json::<DdpgHeader>(),
        })?;
        check_members(&headers, &readers, |h| {
            let c = DdpgConfig {
                seed: 0,
                ..h.config.clone()
            };
            (c, h.obs_dim, h.act_dim, h.steps, h.updates)
        })?;
        let first = &headers[0];
        let seeds: Vec<u64> = headers.iter().map(|h| h.seed).collect();
        let config = DdpgConfig {
            seed: first.seed,
            ..first.config.clone()
        };
        let mut agent = Ddpg::population(first.obs_dim, first.act_dim, config, &seeds, backend)?;
        let (device, inner) = (agent.core.device.clone(), agent.core.inner.clone());
        let (actor, actor_ids) = read_stacked(&mut readers, agent.actor, &device)?;
        let (critic, critic_ids) = read_stacked(&mut readers, agent.critic, &device)?;
        let (target_actor, _) = read_stacked(&mut readers, agent.target_actor, &inner)?;
        let (target_critic, _) = read_stacked(&mut readers, agent.target_critic, &inner)?;
        (agent.actor, agent.critic, agent.target_actor, agent.target_critic) =
            (actor, critic, target_actor, target_critic);
        [agent.opt_actor, agent.opt_critic] =
            read_optimizers(&mut readers, tag == DDPG_V3, &[&actor_ids, &critic_ids])?
                .try_into()
                .expect("two optimizers");
        for (i, r) in readers.iter_mut().enumerate() {
            let h = &headers[i];
            agent
                .core
                .restore(i, Replay::read(r)?, rngs[i].clone(), h.steps, h.episodes);
            agent.last_actor_loss[i] = h.last_actor_loss.unwrap_or(0.0);
        }
        agent.core.updates = first.updates;
        Ok(agent)
    }

    /// The configuration (its `seed` is member 0's).
    pub fn config(&self) -> &DdpgConfig {
        &self.config
    }

    /// All parameter values (actor, critic, targets) of member 0, flattened.
    pub fn parameters(&self) -> Vec<f32> {
        self.member_parameters(0)
    }

    /// [`parameters`](Self::parameters) of member `member`.
    pub fn member_parameters(&self, member: usize) -> Vec<f32> {
        let s = self.members();
        let mut v = crate::checkpoint::member_values(&self.actor, member, s);
        v.extend(crate::checkpoint::member_values(&self.critic, member, s));
        v.extend(crate::checkpoint::member_values(&self.target_actor, member, s));
        v.extend(crate::checkpoint::member_values(&self.target_critic, member, s));
        v
    }
}

policy_files_via_fields!(
    Ddpg,
    DdpgConfig,
    StackedMlp,
    DDPG_POLICY,
    "DDPG",
    extra = |d: &Ddpg, m: usize| Some(d.last_actor_loss[m])
);

impl OffPolicy for Ddpg {
    fn core(&self) -> &Core {
        &self.core
    }

    fn core_mut(&mut self) -> &mut Core {
        &mut self.core
    }

    fn act_members(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) {
        let (s, o, a) = (self.members(), self.core.obs_dim, self.core.act_dim);
        let act = host3(
            self.actor
                .valid()
                .forward(tensor3(obs, s, 1, o, &self.core.inner))
                .tanh(),
        );
        let noise_std = self.config.noise_std as f32;
        let members = self.core.members.iter_mut().zip(out.chunks_exact_mut(a));
        for ((m, out), act) in members.zip(act.chunks_exact(a)) {
            for (d, &x) in out.iter_mut().zip(act) {
                let noise = if deterministic {
                    0.0
                } else {
                    noise_std * aris_normal::sample_standard_normal(&mut m.rng) as f32
                };
                *d = (x + noise).clamp(-1.0, 1.0);
            }
        }
    }

    fn train(&mut self) -> Result<Vec<UpdateMetrics>, RlError> {
        self.train_step()
    }
}

population_via_core!(Ddpg);
