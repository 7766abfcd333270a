//! What every off-policy population shares, as Stable-Baselines3's `OffPolicyAlgorithm` does
//! for its learners: the members' replay buffers and generators, the warm-up, the update gate,
//! the counters, the minibatches stacked into `[members, batch, ·]` tensors, and the common
//! part of a member's checkpoint (generator, replay). [`Sac`](crate::Sac) and
//! [`Ddpg`](crate::Ddpg) hold one [`Core`] and add only their networks and losses.
//!
//! Nothing couples two members: each samples its own buffer with its own generator, and the
//! stacked tensors only carry the members side by side.

use crate::UpdateMetrics;
use crate::backend::Backend;
use crate::checkpoint::Reader;
use crate::checkpoint::Writer;
use crate::error::RlError;
use crate::nets::tensor3;
use crate::replay::{Batch, Replay};
use crate::train::Transition;
use burn::tensor::{Device, Tensor};
use rand_chacha::ChaCha8Rng;

/// One member's own state.
#[derive(Debug, Clone)]
pub struct Member {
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
pub struct Core {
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
    pub(crate) fn new(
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
    pub(crate) fn len(&self) -> usize {
        self.members.len()
    }

    /// Environment steps (every member observes one per step).
    pub(crate) fn steps(&self) -> u64 {
        self.members[0].steps
    }

    /// Whether actions are still the warm-up's random ones (exploring).
    pub(crate) fn warming_up(&self) -> bool {
        self.steps() < self.learning_starts
    }

    /// Whether the next update may run: warm-up over and every buffer holds a minibatch.
    pub(crate) fn ready(&self) -> bool {
        !self.warming_up() && self.members.iter().all(|m| m.replay.len() >= self.batch_size)
    }

    /// Stores member `i`'s transition.
    pub(crate) fn store(&mut self, i: usize, t: Transition<'_>) {
        let m = &mut self.members[i];
        m.replay
            .push(t.obs, t.action, t.reward as f32, t.next_obs, t.terminated);
        m.steps += 1;
    }

    /// Every member samples its minibatch with its own generator, then `draw(member)` draws
    /// whatever noise the algorithm needs from the same generator (in this order, as a single
    /// agent draws them). Returns the stacked tensors.
    pub(crate) fn sample(&mut self, draw: impl FnMut(usize, &mut ChaCha8Rng)) -> StackedBatch {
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
    pub(crate) fn sample_host(&mut self, mut draw: impl FnMut(usize, &mut ChaCha8Rng)) {
        let b = self.batch_size;
        for (i, m) in self.members.iter_mut().enumerate() {
            m.replay.sample(b, &mut m.rng, &mut m.batch);
            draw(i, &mut m.rng);
        }
    }

    /// Sets each member's sampled rows' priorities from its TD errors (`td` is
    /// `members × batch`, member-major); uniform buffers ignore it.
    pub(crate) fn update_priorities(&mut self, td: &[f32]) {
        let b = self.batch_size;
        for (m, td) in self.members.iter_mut().zip(td.chunks_exact(b)) {
            m.replay.update_priorities(&m.batch.indices, td);
        }
    }

    /// A tensor `[members, 1, 1]` of one value per member.
    pub(crate) fn per_member(&self, values: &[f32], device: &Device) -> Tensor<3> {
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

impl Core {
    /// Restores member `i`'s replay, generator and counters read from its checkpoint.
    pub(crate) fn restore(&mut self, i: usize, replay: Replay, rng: ChaCha8Rng, steps: u64, episodes: u64) {
        let m = &mut self.members[i];
        (m.replay, m.rng, m.steps, m.episodes) = (replay, rng, steps, episodes);
    }

    /// Member `member`'s share of a stacked module, as a stack of one on this core's autodiff
    /// device (for a member's policy alone).
    pub(crate) fn slice<M: burn::module::Module>(&self, m: &M, member: usize, device: &Device) -> M {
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
pub struct Header<C> {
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

/// What [`OffPolicy`] needs of a learner's configuration.
pub trait LearnerConfig: Clone + PartialEq + std::fmt::Debug + serde::Serialize + serde::de::DeserializeOwned {
    /// The seed (member 0's in a population's configuration).
    fn seed(&self) -> u64;
    /// This configuration with `seed`.
    fn with_seed(&self, seed: u64) -> Self;
    /// This configuration for a policy alone: a replay of one minibatch (it is never trained).
    fn for_policy(&self) -> Self;
    /// This configuration as a checkpoint's population is first built with, before its state
    /// is read (SAC: a uniform replay, which the checkpoint's then replaces).
    fn for_loading(&self) -> Self {
        self.clone()
    }
    /// Minibatch size.
    fn batch_size(&self) -> usize;
    /// Steps of warm-up before learning starts.
    fn learning_starts(&self) -> u64;
    /// Checks every field.
    fn validate(&self) -> Result<(), RlError>;
    /// One member's empty replay buffer.
    fn replay(&self, obs_dim: usize, act_dim: usize) -> Replay;
}

/// One off-policy algorithm on an [`OffPolicy`] core: its networks, optimizers and losses, and
/// its part of a member's checkpoint. The core owns the members' replay, generators, warm-up,
/// update gate and counters.
pub trait Learner: Sized {
    /// The hyperparameters.
    type Config: LearnerConfig;
    /// The stacked actor (what a policy file holds).
    type Actor: burn::module::Module;
    /// The algorithm's name in errors.
    const NAME: &'static str;
    /// The tag of this version's checkpoints.
    const TAG: &'static [u8];
    /// Every checkpoint tag the reader accepts (this version's and the earlier formats').
    const TAGS: &'static [&'static [u8]];
    /// The tag of a policy file.
    const POLICY_TAG: &'static [u8];

    /// The networks of `core`'s members, each drawn from its member's seed.
    fn build(core: &mut Core, config: Self::Config) -> Self;
    /// The configuration (its seed is member 0's).
    fn config(&self) -> &Self::Config;
    /// Member `member`'s warm-up action (uniform in [−1, 1] unless the learner says otherwise).
    fn warm_up(&mut self, core: &mut Core, member: usize, out: &mut [f32]) {
        crate::train::uniform_action(&mut core.members[member].rng, out);
    }
    /// Every member's action from its policy once warm-up is over (or deterministic): `obs`
    /// is `members × obs_dim`, `out` `members × act_dim`, lengths checked.
    fn act(&mut self, core: &mut Core, obs: &[f32], deterministic: bool, out: &mut [f32]);
    /// One gradient update of every member; member i's metrics at index i.
    fn update(&mut self, core: &mut Core) -> Result<Vec<UpdateMetrics>, RlError>;
    /// Called after member `member`'s episode counter advanced.
    fn episode_ended(&mut self, _core: &mut Core, _member: usize) {}
    /// The stacked actor with its current values.
    fn actor(&self) -> Self::Actor;
    /// Replaces the stacked actor.
    fn set_actor(&mut self, actor: Self::Actor);
    /// What a member's header carries beyond the core's counters (DDPG's last actor loss).
    fn header_extra(&self, _member: usize) -> Option<f64> {
        None
    }
    /// Writes member `member`'s networks but the actor, and its optimizer states: what a
    /// checkpoint holds between the actor and the replay.
    fn write_networks(&self, w: &mut Writer, member: usize, members: usize);
    /// Writes what a checkpoint holds after the replay.
    fn write_tail(&self, _w: &mut Writer, _member: usize) {}
    /// The header of a checkpoint of tag `tag` (the earlier formats' are read by
    /// [`crate::legacy`]).
    fn read_header(r: &mut Reader, tag: &[u8]) -> Result<Header<Self::Config>, RlError>;
    /// Reads every member's [`write_networks`](Self::write_networks) (or an earlier format's,
    /// by `tag`), stacked; `actor_ids` are each member's actor parameter ids as stored (the
    /// earlier formats key their optimizer states by them).
    fn read_networks(
        &mut self,
        readers: &mut [Reader],
        tag: &[u8],
        actor_ids: Vec<Vec<u64>>,
        core: &Core,
    ) -> Result<(), RlError>;
    /// Reads member `member`'s [`write_tail`](Self::write_tail) (its replay already restored
    /// into `core`), and whatever its header says of the learner.
    fn read_tail(
        &mut self,
        r: &mut Reader,
        core: &Core,
        member: usize,
        tag: &[u8],
        header: &Header<Self::Config>,
    ) -> Result<(), RlError>;
    /// Called once a checkpoint's state is all read.
    fn loaded(&mut self) {}
    /// Every float parameter of member `member`, flattened (for tests comparing runs).
    fn member_parameters(&self, member: usize, members: usize) -> Vec<f32>;
}

/// An off-policy learner L (SAC, DDPG) as a population of S members on one shared [`Core`],
/// as Stable-Baselines3's `OffPolicyAlgorithm` serves its learners. [`Sac`](crate::Sac) and
/// [`Ddpg`](crate::Ddpg) are this type.
pub struct OffPolicy<L: Learner> {
    pub(crate) core: Core,
    pub(crate) learner: L,
}

impl<L: Learner> std::fmt::Debug for OffPolicy<L> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OffPolicy")
            .field("algorithm", &L::NAME)
            .field("config", self.learner.config())
            .field("members", &self.core.len())
            .field("steps", &self.core.steps())
            .finish_non_exhaustive()
    }
}

impl<L: Learner> OffPolicy<L> {
    /// A fresh agent for the given dimensions on a CPU backend (a population of one, seeded by
    /// `config`'s seed).
    pub fn new(obs_dim: usize, act_dim: usize, config: L::Config, backend: Backend) -> Result<Self, RlError> {
        let seed = config.seed();
        Self::population(obs_dim, act_dim, config, &[seed], backend)
    }

    /// A population of `seeds.len()` fresh agents with the same hyperparameters; member i is
    /// seeded by `seeds[i]` (its networks, exploration and sampling), exactly as `new` with
    /// the configuration's seed `seeds[i]` seeds a single agent.
    pub fn population(
        obs_dim: usize,
        act_dim: usize,
        config: L::Config,
        seeds: &[u64],
        backend: Backend,
    ) -> Result<Self, RlError> {
        config.validate()?;
        let mut core = Core::new(
            obs_dim,
            act_dim,
            seeds,
            config.batch_size(),
            config.learning_starts(),
            || config.replay(obs_dim, act_dim),
            backend,
        )?;
        let learner = L::build(&mut core, config.with_seed(seeds[0]));
        Ok(Self { core, learner })
    }

    /// The configuration (its seed is member 0's).
    pub fn config(&self) -> &L::Config {
        self.learner.config()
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

    /// Gradient updates done.
    pub fn updates(&self) -> u64 {
        self.core.updates
    }

    /// One gradient step of every member, each from its own sampled minibatch; member i's
    /// metrics at index i.
    pub fn train_step(&mut self) -> Result<Vec<UpdateMetrics>, RlError> {
        self.learner.update(&mut self.core)
    }

    /// All float parameters of member 0 (for tests comparing two runs bit for bit).
    pub fn parameters(&self) -> Vec<f32> {
        self.member_parameters(0)
    }

    /// [`parameters`](Self::parameters) of member `member`.
    pub fn member_parameters(&self, member: usize) -> Vec<f32> {
        self.learner.member_parameters(member, self.core.len())
    }

    /// Member `member`'s header: the configuration with its seed, and its counters.
    fn header(&self, member: usize) -> Header<L::Config> {
        let (core, m) = (&self.core, &self.core.members[member]);
        Header {
            config: self.learner.config().with_seed(m.seed),
            seed: m.seed,
            obs_dim: core.obs_dim,
            act_dim: core.act_dim,
            steps: m.steps,
            episodes: m.episodes,
            updates: core.updates,
            last_actor_loss: self.learner.header_extra(member),
        }
    }

    /// Writes everything member `member` needs to resume exactly, as a single agent's
    /// checkpoint: the tag, its header (configuration with its seed, counters), its generator,
    /// its actor, the learner's other networks and optimizer states, its replay (with the
    /// priorities and the sum tree), and what the learner keeps after it. Atomic (temporary
    /// file, then rename).
    pub fn save_member(&self, member: usize, path: &std::path::Path) -> Result<(), RlError> {
        let s = self.core.len();
        let mut w = crate::checkpoint::Writer::new();
        w.bytes(L::TAG);
        w.json(&self.header(member));
        w.rng(&self.core.members[member].rng);
        w.member_module(&self.learner.actor(), member, s);
        self.learner.write_networks(&mut w, member, s);
        self.core.members[member].replay.write(&mut w);
        self.learner.write_tail(&mut w, member);
        w.save(path)
    }

    /// Writes everything member 0 needs to resume exactly (see
    /// [`save_member`](Self::save_member)).
    pub fn save(&self, path: &std::path::Path) -> Result<(), RlError> {
        self.save_member(0, path)
    }

    /// Restores a population from one checkpoint per member (written by
    /// [`save_member`](Self::save_member), or by a single agent of an earlier format), in
    /// member order. The members must share every hyperparameter but the seed, and their step
    /// and update counts.
    pub fn load_population(paths: &[&std::path::Path], backend: Backend) -> Result<Self, RlError> {
        let (mut readers, tag) = open_members(paths, L::TAGS)?;
        let (headers, rngs) = read_headers(&mut readers, |r| L::read_header(r, &tag))?;
        check_members(&headers, &readers, |h| {
            (h.config.with_seed(0), h.obs_dim, h.act_dim, h.steps, h.updates)
        })?;
        let first = &headers[0];
        let seeds: Vec<u64> = headers.iter().map(|h| h.seed).collect();
        let config = first.config.with_seed(first.seed).for_loading();
        let mut agent = Self::population(first.obs_dim, first.act_dim, config, &seeds, backend)?;
        let device = agent.core.device.clone();
        let (actor, actor_ids) = crate::checkpoint::read_stacked(&mut readers, agent.learner.actor(), &device)?;
        agent.learner.set_actor(actor);
        agent
            .learner
            .read_networks(&mut readers, &tag, actor_ids, &agent.core)?;
        for (i, r) in readers.iter_mut().enumerate() {
            let replay = Replay::read(r)?;
            let h = &headers[i];
            agent.core.restore(i, replay, rngs[i].clone(), h.steps, h.episodes);
            agent.learner.read_tail(r, &agent.core, i, &tag, h)?;
        }
        agent.core.updates = first.updates;
        agent.learner.loaded();
        Ok(agent)
    }

    /// Restores an agent saved by [`save`](Self::save), a population of one (see
    /// [`load_population`](Self::load_population) for the formats it reads).
    pub fn load(path: &std::path::Path, backend: Backend) -> Result<Self, RlError> {
        Self::load_population(&[path], backend)
    }

    /// A population of one for a member's policy alone: the member's configuration and
    /// counters, a replay of one minibatch; the caller sets the actor.
    fn policy_shell(h: &Header<L::Config>, backend: Backend) -> Result<Self, RlError> {
        let mut one = Self::population(h.obs_dim, h.act_dim, h.config.for_policy(), &[h.seed], backend)?;
        let m = &mut one.core.members[0];
        (m.steps, m.episodes) = (h.steps, h.episodes);
        Ok(one)
    }

    /// Writes member `member`'s policy alone (a policy file: the header and the actor, no
    /// critics, optimizers or replay): what deterministic evaluation needs, a few hundred KB.
    /// Atomic.
    pub fn save_policy(&self, member: usize, path: &std::path::Path) -> Result<(), RlError> {
        let mut w = crate::checkpoint::Writer::new();
        w.bytes(L::POLICY_TAG);
        w.json(&self.header(member));
        w.member_module(&self.learner.actor(), member, self.core.len());
        w.save(path)
    }

    /// Reads a policy file of [`save_policy`](Self::save_policy): an agent whose actor (and so
    /// every deterministic action) is the saved member's; it cannot resume training.
    pub fn load_policy(path: &std::path::Path, backend: Backend) -> Result<Self, RlError> {
        let (mut r, h) = open_policy::<Header<L::Config>>(path, L::POLICY_TAG, L::NAME)?;
        let mut one = Self::policy_shell(&h, backend)?;
        let device = one.core.device.clone();
        let actor = r.module(one.learner.actor(), &device)?;
        one.learner.set_actor(actor);
        Ok(one)
    }

    /// Member `member` alone, for acting (deterministic evaluation): its actor and its
    /// counters, an empty replay of one minibatch, no optimizer state. Not a checkpoint to
    /// resume from.
    pub fn member_policy(&self, member: usize) -> Result<Self, RlError> {
        let mut one = Self::policy_shell(&self.header(member), self.core.backend)?;
        let device = one.core.device.clone();
        let actor = self.core.slice(&self.learner.actor(), member, &device);
        one.learner.set_actor(actor);
        Ok(one)
    }
}

impl<L: Learner> crate::Population for OffPolicy<L> {
    fn members(&self) -> usize {
        self.core.len()
    }
    fn member_obs_dim(&self) -> usize {
        self.core.obs_dim
    }
    fn member_act_dim(&self) -> usize {
        self.core.act_dim
    }
    fn act_all(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) -> Result<(), RlError> {
        let core = &self.core;
        let (s, o, a) = (core.len(), core.obs_dim, core.act_dim);
        let what = if s == 1 { "observation" } else { "observations" };
        crate::train::check_length(what, obs.len(), s * o)?;
        crate::train::check_length("action buffer", out.len(), s * a)?;
        if !deterministic && core.warming_up() {
            for (i, out) in out.chunks_exact_mut(a).enumerate() {
                self.learner.warm_up(&mut self.core, i, out);
            }
        } else {
            self.learner.act(&mut self.core, obs, deterministic, out);
        }
        Ok(())
    }
    fn observe_member(&mut self, member: usize, t: crate::Transition<'_>) -> Result<(), RlError> {
        crate::train::check_transition(&t, self.core.obs_dim, self.core.act_dim)?;
        self.core.store(member, t);
        Ok(())
    }
    fn update_all(&mut self, out: &mut [UpdateMetrics]) -> Result<bool, RlError> {
        if !self.core.ready() {
            return Ok(false);
        }
        for (o, m) in out.iter_mut().zip(self.train_step()?) {
            *o = m;
        }
        Ok(true)
    }
    fn population_steps(&self) -> u64 {
        self.core.steps()
    }
    fn member_episodes(&self, member: usize) -> u64 {
        self.core.members[member].episodes
    }
    fn end_member_episode(&mut self, member: usize) {
        self.core.members[member].episodes += 1;
        self.learner.episode_ended(&mut self.core, member);
    }
}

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
