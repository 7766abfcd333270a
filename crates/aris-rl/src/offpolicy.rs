//! What every off-policy population shares, as Stable-Baselines3's `OffPolicyAlgorithm` does
//! for its learners: the members' replay buffers and generators, the warm-up, the update gate,
//! the counters, the minibatches stacked into `[members, batch, ·]` tensors, and the common
//! part of a member's checkpoint (generator, replay). [`Sac`](crate::Sac) and
//! [`Ddpg`](crate::Ddpg) hold one [`Core`] and add only their networks and losses.
//!
//! Nothing couples two members: each samples its own buffer with its own generator, and the
//! stacked tensors only carry the members side by side.

use crate::adam::Adam;
use crate::backend::Backend;
use crate::checkpoint::Reader;
use crate::error::RlError;
use crate::nets::tensor3;
use crate::replay::{Batch, Replay};
use crate::train::Transition;
use burn::tensor::{Device, Tensor};
use rand_chacha::ChaCha8Rng;

/// One member's own state.
#[derive(Debug, Clone)]
pub(crate) struct Member {
    /// Its seed (networks, exploration, sampling; its training episodes' fading).
    pub seed: u64,
    /// Its replay buffer.
    pub replay: Replay,
    /// Its generator: exploration, minibatches, reparameterization noise.
    pub rng: ChaCha8Rng,
    /// Its last minibatch (buffers reused).
    pub batch: Batch,
    /// Environment steps it has observed.
    pub steps: u64,
    /// Episodes it has finished.
    pub episodes: u64,
}

/// The members' minibatches as tensors `[members, batch, ·]`: the inputs of the losses on the
/// autodiff device, the target's on the plain device.
#[derive(Debug)]
pub(crate) struct StackedBatch {
    pub obs: Tensor<3>,
    pub actions: Tensor<3>,
    pub weights: Tensor<3>,
    pub next_obs: Tensor<3>,
    pub rewards: Tensor<3>,
    pub not_done: Tensor<3>,
}

/// The shared core of an off-policy population.
#[derive(Debug, Clone)]
pub(crate) struct Core {
    pub members: Vec<Member>,
    pub obs_dim: usize,
    pub act_dim: usize,
    pub batch_size: usize,
    pub learning_starts: u64,
    /// Gradient updates done (every member does each one).
    pub updates: u64,
    /// The autodiff device and the plain one beneath it.
    pub device: Device,
    pub inner: Device,
    pub backend: Backend,
    scratch: Vec<f32>,
}

impl Core {
    /// Members with the given seeds, each with an empty buffer built by `replay` and the
    /// generator `ChaCha8Rng::seed_from_u64(seed)`.
    pub fn new(
        obs_dim: usize,
        act_dim: usize,
        seeds: &[u64],
        batch_size: usize,
        learning_starts: u64,
        replay: impl Fn() -> Replay,
        backend: Backend,
    ) -> Result<Self, RlError> {
        check_seeds(seeds)?;
        let inner = backend.device();
        Ok(Self {
            members: seeds
                .iter()
                .map(|&seed| Member {
                    seed,
                    replay: replay(),
                    rng: aris_env::rng::AGENT.generator(seed),
                    batch: Batch::default(),
                    steps: 0,
                    episodes: 0,
                })
                .collect(),
            obs_dim,
            act_dim,
            batch_size,
            learning_starts,
            updates: 0,
            device: inner.clone().autodiff(),
            inner,
            backend,
            scratch: Vec::new(),
        })
    }

    /// Members.
    pub fn len(&self) -> usize {
        self.members.len()
    }

    /// Environment steps (every member observes one per step).
    pub fn steps(&self) -> u64 {
        self.members[0].steps
    }

    /// Whether actions are still the warm-up's random ones (exploring).
    pub fn warming_up(&self) -> bool {
        self.steps() < self.learning_starts
    }

    /// Whether the next update may run: warm-up over and every buffer holds a minibatch.
    pub fn ready(&self) -> bool {
        !self.warming_up() && self.members.iter().all(|m| m.replay.len() >= self.batch_size)
    }

    /// Stores member `i`'s transition.
    pub fn store(&mut self, i: usize, t: Transition<'_>) {
        let m = &mut self.members[i];
        m.replay
            .push(t.obs, t.action, t.reward as f32, t.next_obs, t.terminated);
        m.steps += 1;
    }

    /// Every member samples its minibatch with its own generator, then `draw(member)` draws
    /// whatever noise the algorithm needs from the same generator (in this order, as a single
    /// agent draws them). Returns the stacked tensors.
    pub fn sample(&mut self, draw: impl FnMut(usize, &mut ChaCha8Rng)) -> StackedBatch {
        self.sample_host(draw);
        let b = self.batch_size;
        let s = self.members.len();
        let (o, a) = (self.obs_dim, self.act_dim);
        let mut stack = |f: fn(&Batch) -> &[f32], cols: usize, device: &Device| {
            self.scratch.clear();
            for m in &self.members {
                self.scratch.extend_from_slice(f(&m.batch));
            }
            tensor3(&self.scratch, s, b, cols, device)
        };
        let (device, inner) = (self.device.clone(), self.inner.clone());
        StackedBatch {
            obs: stack(|x| &x.obs, o, &device),
            actions: stack(|x| &x.actions, a, &device),
            weights: stack(|x| &x.weights, 1, &device),
            next_obs: stack(|x| &x.next_obs, o, &inner),
            rewards: stack(|x| &x.rewards, 1, &inner),
            not_done: stack(|x| &x.dones, 1, &inner).neg().add_scalar(1.0),
        }
    }

    /// [`sample`](Self::sample) without the tensors: each member's minibatch stays in its
    /// [`Member::batch`].
    pub fn sample_host(&mut self, mut draw: impl FnMut(usize, &mut ChaCha8Rng)) {
        let b = self.batch_size;
        for (i, m) in self.members.iter_mut().enumerate() {
            m.replay.sample(b, &mut m.rng, &mut m.batch);
            draw(i, &mut m.rng);
        }
    }

    /// Sets each member's sampled rows' priorities from its TD errors (`td` is
    /// `members × batch`, member-major); uniform buffers ignore it.
    pub fn update_priorities(&mut self, td: &[f32]) {
        let b = self.batch_size;
        for (m, td) in self.members.iter_mut().zip(td.chunks_exact(b)) {
            m.replay.update_priorities(&m.batch.indices, td);
        }
    }

    /// A tensor `[members, 1, 1]` of one value per member.
    pub fn per_member(&self, values: &[f32], device: &Device) -> Tensor<3> {
        tensor3(values, values.len(), 1, 1, device)
    }
}

/// Ok for a non-empty list of distinct seeds.
pub(crate) fn check_seeds(seeds: &[u64]) -> Result<(), RlError> {
    use crate::error::ensure;
    ensure(
        !seeds.is_empty(),
        "seeds",
        "[]",
        "a population needs at least one member",
    )?;
    let mut sorted = seeds.to_vec();
    sorted.sort_unstable();
    let twice = sorted.windows(2).find(|w| w[0] == w[1]).map(|w| w[0]);
    ensure(
        twice.is_none(),
        "seeds",
        twice.unwrap_or_default(),
        "must be distinct (two members with one seed would be one run twice)",
    )
}

/// The per-member values of a `[members, 1, 1]` (or any) tensor on the host, as f64.
pub(crate) fn host_values(t: Tensor<3>) -> Vec<f64> {
    crate::nets::host3(t).into_iter().map(|x| x as f64).collect()
}

/// Opens one checkpoint per member, checking each starts with one of the accepted tags;
/// returns the readers and the tag they share.
pub(crate) fn open_members(paths: &[&std::path::Path], tags: &[&[u8]]) -> Result<(Vec<Reader>, Vec<u8>), RlError> {
    let mut readers = Vec::with_capacity(paths.len());
    let mut tag: Option<Vec<u8>> = None;
    for p in paths {
        let mut r = Reader::open(p)?;
        let t = r.bytes()?;
        if !tags.contains(&t.as_slice()) {
            return Err(r.fail("not a checkpoint of this algorithm"));
        }
        if tag.as_ref().is_some_and(|x| *x != t) {
            return Err(r.fail("the members' checkpoints have different formats"));
        }
        tag = Some(t);
        readers.push(r);
    }
    if readers.is_empty() {
        check_seeds(&[])?;
    }
    Ok((readers, tag.unwrap_or_default()))
}

/// Opens a policy file: its tag must be `tag` (else a named error, `what`'s), then its JSON
/// header; the reader stands at the actor.
pub(crate) fn open_policy<H: serde::de::DeserializeOwned>(
    path: &std::path::Path,
    tag: &[u8],
    what: &str,
) -> Result<(Reader, H), RlError> {
    let mut r = Reader::open(path)?;
    if r.bytes()? != tag {
        return Err(r.fail(&format!("not a {what} policy file")));
    }
    let h = r.json()?;
    Ok((r, h))
}

/// Ok when every member's checkpoint agrees with the first in `shared` (its configuration
/// without the seed, its dimensions and its step and update counts: members train together).
pub(crate) fn check_members<H, K: PartialEq>(
    headers: &[H],
    readers: &[Reader],
    shared: impl Fn(&H) -> K,
) -> Result<(), RlError> {
    let first = shared(&headers[0]);
    match headers.iter().zip(readers).skip(1).find(|(h, _)| shared(h) != first) {
        Some((_, r)) => Err(r.fail("its member differs from the first in a hyperparameter or a counter")),
        None => Ok(()),
    }
}

/// Reads one optimizer state per entry of `ids` from every member's checkpoint and stacks
/// them: [`Adam`]'s own format (`own`), or burn's optimizer records of the earlier formats,
/// whose states are keyed by the parameter ids each member's modules were stored with.
pub(crate) fn read_optimizers(readers: &mut [Reader], own: bool, ids: &[&Vec<Vec<u64>>]) -> Result<Vec<Adam>, RlError> {
    let mut out = Vec::with_capacity(ids.len());
    for ids in ids {
        out.push(if own {
            Adam::read_members(readers)?
        } else {
            let parts = readers
                .iter_mut()
                .zip(ids.iter())
                .map(|(r, ids)| {
                    let bytes = r.bytes()?;
                    Adam::parts_from_burn_record(bytes, ids, r)
                })
                .collect::<Result<Vec<_>, RlError>>()?;
            Adam::stack(parts, readers[0].path().to_string())?
        });
    }
    Ok(out)
}

impl Core {
    /// Restores member `i`'s replay, generator and counters read from its checkpoint.
    pub fn restore(&mut self, i: usize, replay: Replay, rng: ChaCha8Rng, steps: u64, episodes: u64) {
        let m = &mut self.members[i];
        (m.replay, m.rng, m.steps, m.episodes) = (replay, rng, steps, episodes);
    }

    /// Member `member`'s share of a stacked module, as a stack of one on this core's autodiff
    /// device (for a member's policy alone).
    pub fn slice<M: burn::module::Module>(&self, m: &M, member: usize, device: &Device) -> M {
        m.clone().map(&mut crate::checkpoint::SliceMember {
            member,
            members: self.len(),
            device: device.clone(),
        })
    }
}

/// What an off-policy checkpoint or policy file stores before the networks: the learner's
/// configuration by name (with the member's seed), the dimensions and the counters. DDPG adds
/// its last actor loss (what a delayed actor update reports in between); SAC's files have none.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Header<C> {
    pub config: C,
    pub seed: u64,
    pub obs_dim: usize,
    pub act_dim: usize,
    pub steps: u64,
    pub episodes: u64,
    pub updates: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub last_actor_loss: Option<f64>,
}

/// What the shared checkpoint code needs of a learner's configuration.
pub(crate) trait LearnerConfig: Clone + serde::Serialize + serde::de::DeserializeOwned {
    /// This configuration with `seed`.
    fn with_seed(&self, seed: u64) -> Self;
    /// This configuration for a policy alone: a replay of one minibatch (it is never trained).
    fn for_policy(&self) -> Self;
}

/// An off-policy learner whose members' policies go to and come from policy files (the
/// header and the actor alone), shared by SAC and DDPG.
pub(crate) trait PolicyFiles: OffPolicy + Sized {
    type Config: LearnerConfig;
    type Actor: burn::module::Module;
    /// The policy file's tag, and the learner's name in its errors.
    const POLICY_TAG: &'static [u8];
    const NAME: &'static str;
    /// A population with these seeds (the learner's constructor).
    fn build(
        obs_dim: usize,
        act_dim: usize,
        config: Self::Config,
        seeds: &[u64],
        backend: Backend,
    ) -> Result<Self, RlError>;
    /// The configuration (its seed is member 0's).
    fn learner_config(&self) -> &Self::Config;
    /// Replaces the stacked actor.
    fn set_actor(&mut self, actor: Self::Actor);
    /// What the header carries beyond the core's counters (DDPG's last actor loss).
    fn header_extra(&self, _member: usize) -> Option<f64> {
        None
    }
    /// The stacked actor with its current values.
    fn actor(&self) -> Self::Actor;

    /// Member `member`'s header: the configuration with its seed, and its counters.
    fn header(&self, member: usize) -> Header<Self::Config> {
        let (core, m) = (self.core(), &self.core().members[member]);
        Header {
            config: self.learner_config().with_seed(m.seed),
            seed: m.seed,
            obs_dim: core.obs_dim,
            act_dim: core.act_dim,
            steps: m.steps,
            episodes: m.episodes,
            updates: core.updates,
            last_actor_loss: self.header_extra(member),
        }
    }

    /// A population of one for a member's policy alone: the member's configuration and
    /// counters, a replay of one minibatch; the caller sets the actor.
    fn policy_shell(h: &Header<Self::Config>, backend: Backend) -> Result<Self, RlError> {
        let mut one = Self::build(h.obs_dim, h.act_dim, h.config.for_policy(), &[h.seed], backend)?;
        let m = &mut one.core_mut().members[0];
        (m.steps, m.episodes) = (h.steps, h.episodes);
        Ok(one)
    }

    /// A checkpoint of member `member` begun: `tag`, its header, its generator and its actor;
    /// the learner writes the rest.
    fn checkpoint_writer(&self, tag: &[u8], member: usize) -> crate::checkpoint::Writer {
        let mut w = crate::checkpoint::Writer::new();
        w.bytes(tag);
        w.json(&self.header(member));
        w.rng(&self.core().members[member].rng);
        w.member_module(&self.actor(), member, self.core().len());
        w
    }

    /// Writes member `member`'s policy file, atomically.
    fn write_policy(&self, member: usize, path: &std::path::Path) -> Result<(), RlError> {
        let mut w = crate::checkpoint::Writer::new();
        w.bytes(Self::POLICY_TAG);
        w.json(&self.header(member));
        w.member_module(&self.actor(), member, self.core().len());
        w.save(path)
    }

    /// Reads a policy file of [`write_policy`](Self::write_policy).
    fn read_policy(path: &std::path::Path, backend: Backend) -> Result<Self, RlError> {
        let (mut r, h) = open_policy::<Header<Self::Config>>(path, Self::POLICY_TAG, Self::NAME)?;
        let mut one = Self::policy_shell(&h, backend)?;
        let device = one.core().device.clone();
        let actor = r.module(one.actor(), &device)?;
        one.set_actor(actor);
        Ok(one)
    }

    /// Member `member` alone, for acting: its actor and counters, no optimizer state.
    fn policy_of(&self, member: usize) -> Result<Self, RlError> {
        let mut one = Self::policy_shell(&self.header(member), self.core().backend)?;
        let device = one.core().device.clone();
        let actor = self.core().slice(&self.actor(), member, &device);
        one.set_actor(actor);
        Ok(one)
    }
}

/// [`LearnerConfig`] for a configuration with `seed`, `batch_size` and `buffer_size` fields,
/// [`PolicyFiles`] for its learner, whose `config` and `actor` fields and `population`
/// constructor it uses (`extra` gives the header's last actor loss where the learner has one),
/// and the learner's public `save`, `load`, `save_policy`, `load_policy` and `member_policy`.
macro_rules! policy_files_via_fields {
    ($learner:ident, $config:ident, $actor:ty, $tag:expr, $name:literal $(, extra = $extra:expr)?) => {
        impl $crate::offpolicy::LearnerConfig for $config {
            fn with_seed(&self, seed: u64) -> Self {
                $config { seed, ..self.clone() }
            }
            fn for_policy(&self) -> Self {
                $config { buffer_size: self.batch_size, ..self.clone() }
            }
        }

        impl $crate::offpolicy::PolicyFiles for $learner {
            type Config = $config;
            type Actor = $actor;
            const POLICY_TAG: &'static [u8] = $tag;
            const NAME: &'static str = $name;
            fn build(o: usize, a: usize, c: $config, seeds: &[u64], backend: Backend) -> Result<Self, RlError> {
                $learner::population(o, a, c, seeds, backend)
            }
            fn learner_config(&self) -> &$config {
                &self.config
            }
            fn actor(&self) -> $actor {
                self.actor_module()
            }
            fn set_actor(&mut self, actor: $actor) {
                $learner::set_actor(self, actor)
            }
            $(fn header_extra(&self, member: usize) -> Option<f64> {
                ($extra)(self, member)
            })?
        }

        impl $learner {
            /// Writes everything member 0 needs to resume exactly (see
            /// [`save_member`](Self::save_member)).
            pub fn save(&self, path: &std::path::Path) -> Result<(), RlError> {
                self.save_member(0, path)
            }

            /// Restores an agent saved by [`save`](Self::save), a population of one (see
            /// [`load_population`](Self::load_population) for the formats it reads).
            pub fn load(path: &std::path::Path, backend: Backend) -> Result<Self, RlError> {
                Self::load_population(&[path], backend)
            }

            /// Writes member `member`'s policy alone (a policy file: the header and the actor, no
            /// critics, optimizers or replay): what deterministic evaluation needs, a few hundred KB.
            pub fn save_policy(&self, member: usize, path: &std::path::Path) -> Result<(), RlError> {
                $crate::offpolicy::PolicyFiles::write_policy(self, member, path)
            }

            /// Reads a policy file of [`save_policy`](Self::save_policy): an agent whose actor (and
            /// so every deterministic action) is the saved member's; it cannot resume training.
            pub fn load_policy(path: &std::path::Path, backend: Backend) -> Result<Self, RlError> {
                <Self as $crate::offpolicy::PolicyFiles>::read_policy(path, backend)
            }

            /// Member `member` alone, for acting (deterministic evaluation): its actor and its
            /// counters, an empty replay of one minibatch, no optimizer state. Not a checkpoint to
            /// resume from.
            pub fn member_policy(&self, member: usize) -> Result<Self, RlError> {
                $crate::offpolicy::PolicyFiles::policy_of(self, member)
            }
        }
    };
}
pub(crate) use policy_files_via_fields;

/// An off-policy population on a [`Core`]: what [`population_via_core!`] needs to implement
/// [`Population`](crate::Population) for it (the length checks, the warm-up, the update gate and
/// the counters are the core's).
pub(crate) trait OffPolicy {
    /// The shared core.
    fn core(&self) -> &Core;
    /// The shared core, mutably.
    fn core_mut(&mut self) -> &mut Core;
    /// Member `member`'s warm-up action (uniform in [-1, 1] unless the learner says otherwise).
    fn warm_up(&mut self, member: usize, out: &mut [f32]) {
        crate::train::uniform_action(&mut self.core_mut().members[member].rng, out);
    }
    /// Every member's action from its policy once warm-up is over (or deterministic):
    /// `obs` is `members × obs_dim`, `out` `members × act_dim`, lengths checked.
    fn act_members(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]);
    /// One gradient update of every member; member i's metrics at index i.
    fn train(&mut self) -> Result<Vec<crate::UpdateMetrics>, RlError>;
    /// Called after member `member`'s episode counter advanced.
    fn episode_ended(&mut self, _member: usize) {}
}

/// `Population` for an [`OffPolicy`] learner.
macro_rules! population_via_core {
    ($t:ty) => {
        impl $crate::Population for $t {
            fn members(&self) -> usize {
                $crate::offpolicy::OffPolicy::core(self).len()
            }
            fn member_obs_dim(&self) -> usize {
                $crate::offpolicy::OffPolicy::core(self).obs_dim
            }
            fn member_act_dim(&self) -> usize {
                $crate::offpolicy::OffPolicy::core(self).act_dim
            }
            fn act_all(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) -> Result<(), $crate::RlError> {
                use $crate::offpolicy::OffPolicy;
                let core = self.core();
                let (s, o, a) = (core.len(), core.obs_dim, core.act_dim);
                let what = if s == 1 { "observation" } else { "observations" };
                $crate::train::check_length(what, obs.len(), s * o)?;
                $crate::train::check_length("action buffer", out.len(), s * a)?;
                if !deterministic && core.warming_up() {
                    for (i, out) in out.chunks_exact_mut(a).enumerate() {
                        self.warm_up(i, out);
                    }
                } else {
                    self.act_members(obs, deterministic, out);
                }
                Ok(())
            }
            fn observe_member(&mut self, member: usize, t: $crate::Transition<'_>) -> Result<(), $crate::RlError> {
                let core = $crate::offpolicy::OffPolicy::core_mut(self);
                $crate::train::check_transition(&t, core.obs_dim, core.act_dim)?;
                core.store(member, t);
                Ok(())
            }
            fn update_all(&mut self, out: &mut [$crate::UpdateMetrics]) -> Result<bool, $crate::RlError> {
                use $crate::offpolicy::OffPolicy;
                if !self.core().ready() {
                    return Ok(false);
                }
                for (o, m) in out.iter_mut().zip(self.train()?) {
                    *o = m;
                }
                Ok(true)
            }
            fn population_steps(&self) -> u64 {
                $crate::offpolicy::OffPolicy::core(self).steps()
            }
            fn member_episodes(&self, member: usize) -> u64 {
                $crate::offpolicy::OffPolicy::core(self).members[member].episodes
            }
            fn end_member_episode(&mut self, member: usize) {
                use $crate::offpolicy::OffPolicy;
                self.core_mut().members[member].episodes += 1;
                self.episode_ended(member);
            }
        }
    };
}
pub(crate) use population_via_core;

/// Reads every member's checkpoint header with `header` and the generator stored after it.
pub(crate) fn read_headers<H>(
    readers: &mut [Reader],
    mut header: impl FnMut(&mut Reader) -> Result<H, RlError>,
) -> Result<(Vec<H>, Vec<ChaCha8Rng>), RlError> {
    let (mut headers, mut rngs) = (Vec::with_capacity(readers.len()), Vec::with_capacity(readers.len()));
    for r in readers.iter_mut() {
        headers.push(header(r)?);
        rngs.push(r.rng()?);
    }
    Ok((headers, rngs))
}

/// `Debug` for an [`OffPolicy`] learner with a `config` field: the configuration, the members
/// and the steps.
macro_rules! debug_via_core {
    ($t:ty) => {
        impl std::fmt::Debug for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                use $crate::offpolicy::OffPolicy;
                f.debug_struct(stringify!($t))
                    .field("config", &self.config)
                    .field("members", &self.core().len())
                    .field("steps", &self.core().steps())
                    .finish_non_exhaustive()
            }
        }
    };
}
pub(crate) use debug_via_core;
