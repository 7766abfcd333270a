//! The training loop shared by every agent, its metrics, and evaluation.

use crate::error::RlError;
use crate::task::{ContinuousEnv, StepOutcome};
use std::ops::ControlFlow;
use std::time::Instant;

/// Losses and temperature of one gradient update.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UpdateMetrics {
    /// `train/critic_loss`: the critics' (or value function's) loss.
    pub critic_loss: f64,
    /// `train/actor_loss`: the policy loss.
    pub actor_loss: f64,
    /// `train/ent_coef`: SAC's temperature α (0 for other agents).
    pub ent_coef: f64,
    /// `train/ent_coef_loss`: the temperature loss (0 for other agents).
    pub ent_coef_loss: f64,
    /// `train/q_mean`: the mean over the minibatch of the critics' estimate at the replayed
    /// state and action (the smaller of twin critics); PPO: of the value function over the
    /// rollout. Against the returns an episode can reach, it shows an overestimating critic.
    pub q_mean: f64,
    /// `train/td_abs_mean`: the mean over the minibatch of |δ|, the critics' mean |Q − y| (what
    /// prioritized replay's priorities take, (52)); PPO: |return − value| over the rollout.
    pub td_abs_mean: f64,
    /// `train/td_abs_max`: the largest of those |δ| (a rare large penalty shows here).
    pub td_abs_max: f64,
}

impl UpdateMetrics {
    /// These metrics with the value diagnostics of one member's rows: the estimates `q` and
    /// the errors `td` (|δ|), one per row.
    pub(crate) fn with_values(self, q: &[f32], td: &[f32]) -> Self {
        let mean = |x: &[f32]| x.iter().map(|&v| v as f64).sum::<f64>() / x.len().max(1) as f64;
        Self {
            q_mean: mean(q),
            td_abs_mean: mean(td),
            td_abs_max: td.iter().fold(0.0f64, |m, &v| m.max(v as f64)),
            ..self
        }
    }

    /// Every member's metrics of one update: `losses(m)` with the value diagnostics of member
    /// m's `b` rows of `q` and `td` (`[S, b]`, member order).
    pub(crate) fn per_member(q: &[f32], td: &[f32], b: usize, losses: impl Fn(usize) -> Self) -> Vec<Self> {
        debug_assert_eq!(q.len(), td.len(), "one TD error per Q value");
        let rows = |m: usize| m * b..(m + 1) * b;
        (0..q.len() / b.max(1))
            .map(|m| losses(m).with_values(&q[rows(m)], &td[rows(m)]))
            .collect()
    }
}

/// One environment step as an agent records it.
#[derive(Debug, Clone, Copy)]
pub struct Transition<'a> {
    /// The observation the action was chosen on.
    pub obs: &'a [f32],
    /// The action taken.
    pub action: &'a [f32],
    /// The reward the step returned.
    pub reward: f64,
    /// The observation after the step.
    pub next_obs: &'a [f32],
    /// The episode ended in a terminal state (no bootstrap).
    pub terminated: bool,
    /// The episode ended at its time limit (bootstrapped).
    pub truncated: bool,
}

impl<'a> Transition<'a> {
    /// The transition of a step from `obs` with `action` to `next_obs`.
    pub fn new(obs: &'a [f32], action: &'a [f32], step: &StepOutcome, next_obs: &'a [f32]) -> Self {
        Self {
            obs,
            action,
            reward: step.reward,
            next_obs,
            terminated: step.terminated,
            truncated: step.truncated,
        }
    }
}

/// Ok when a slice has the agent's length, else [`RlError::Length`] naming it.
pub(crate) fn check_length(what: &'static str, len: usize, expected: usize) -> Result<(), RlError> {
    if len == expected {
        Ok(())
    } else {
        Err(RlError::Length { what, len, expected })
    }
}

/// Ok when a transition's slices have one member's lengths.
pub(crate) fn check_transition(t: &Transition<'_>, obs_dim: usize, act_dim: usize) -> Result<(), RlError> {
    check_length("observation", t.obs.len(), obs_dim)?;
    check_length("action", t.action.len(), act_dim)?;
    check_length("next observation", t.next_obs.len(), obs_dim)
}

/// The error of a single-agent call on a population of several members.
pub(crate) fn not_one(members: usize) -> RlError {
    RlError::Config {
        field: "members",
        value: members.to_string(),
        rule: "must be 1 for a single agent's calls (act, observe, update); a population uses act_all, observe_member and update_all",
    }
}

/// The warm-up action of the off-policy agents: every entry uniform in [-1, 1].
pub(crate) fn uniform_action(rng: &mut rand_chacha::ChaCha8Rng, out: &mut [f32]) {
    use rand::Rng;
    for x in out.iter_mut() {
        *x = rng.random_range(-1.0f32..=1.0);
    }
}

/// Metrics reported at the end of every episode, with the names SB3 and CleanRL users know,
/// and the task's own [`ContinuousEnv::Info`] about the episode.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EpisodeMetrics<I = ()> {
    /// `time/total_timesteps`: environment steps so far.
    pub step: u64,
    /// `time/episodes`: episodes finished so far.
    pub episode: u64,
    /// `rollout/ep_rew`: the return of this episode.
    pub episode_return: f64,
    /// `rollout/ep_rew_mean`: the mean return of the last 10 episodes.
    pub ep_rew_mean: f64,
    /// `rollout/ep_len`: steps in this episode.
    pub length: u64,
    /// `time/fps`: environment steps per second since `learn` started.
    pub fps: f64,
    /// The last update's metrics (`train/*`).
    pub train: UpdateMetrics,
    /// What the task reports about the episode (the ARIS task: Σ sum-rate, energy,
    /// violations).
    pub info: I,
}

/// What [`learn_population`] calls after each member's episode: the member's index and its
/// metrics; `Break` stops training at the next step where every member is at an episode end.
pub type OnMemberEpisode<'a, I> = dyn FnMut(usize, &EpisodeMetrics<I>) -> ControlFlow<()> + 'a;

/// S agents of one algorithm stepped in lockstep: every member acts on its own observation,
/// observes its own transition, and learns from its own replay; one call serves them all, so a
/// batched learner ([`Sac`](crate::Sac), [`Ddpg`](crate::Ddpg)) runs one network pass for the
/// whole population. A single agent is a population of one: [`learn`] trains it, and the
/// provided calls [`act`](Population::act), [`observe`](Population::observe) and
/// [`update`](Population::update) serve it (an error naming `members` on several).
pub trait Population {
    /// Members.
    fn members(&self) -> usize;
    /// One member's observation length.
    fn member_obs_dim(&self) -> usize;
    /// One member's action length.
    fn member_act_dim(&self) -> usize;
    /// Every member's action for its observation: `obs` is `members × obs_dim`, `out`
    /// `members × act_dim`, member-major. An error names a slice of the wrong length.
    fn act_all(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) -> Result<(), RlError>;
    /// Records member `member`'s transition of this step.
    fn observe_member(&mut self, member: usize, t: Transition<'_>) -> Result<(), RlError>;
    /// After every member observed the step: learns if it is time to, writing each member's
    /// metrics into `out` (length `members`); whether an update ran.
    fn update_all(&mut self, out: &mut [UpdateMetrics]) -> Result<bool, RlError>;
    /// Environment steps each member has observed.
    fn population_steps(&self) -> u64;
    /// Episodes member `member` has finished.
    fn member_episodes(&self, member: usize) -> u64;
    /// Called when member `member`'s episode ends.
    fn end_member_episode(&mut self, member: usize);

    // A population of one is a single agent: the calls below serve it, and are an error
    // naming `members` on a population of several.

    /// The observation length of one member (a single agent's).
    fn obs_dim(&self) -> usize {
        self.member_obs_dim()
    }
    /// The action length of one member.
    fn act_dim(&self) -> usize {
        self.member_act_dim()
    }
    /// A single agent's action for `obs`, into `out`: sampled (exploring) or the policy's mode
    /// (`deterministic`). An error names the slice whose length is not the agent's.
    fn act(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) -> Result<(), RlError> {
        one(self.members())?;
        self.act_all(obs, deterministic, out)
    }
    /// Records a single agent's transition. An error names the slice whose length is not the
    /// agent's.
    fn observe(&mut self, t: Transition<'_>) -> Result<(), RlError> {
        one(self.members())?;
        self.observe_member(0, t)
    }
    /// Learns after a single agent's step if it is time to; the metrics of the update, if one
    /// ran.
    fn update(&mut self) -> Result<Option<UpdateMetrics>, RlError> {
        one(self.members())?;
        let mut out = [UpdateMetrics::default()];
        Ok(self.update_all(&mut out)?.then_some(out[0]))
    }
    /// Environment steps observed so far.
    fn steps(&self) -> u64 {
        self.population_steps()
    }
    /// Episodes a single agent has finished (the loop seeds episode e with `seed + e`).
    fn episodes(&self) -> u64 {
        self.member_episodes(0)
    }
    /// Called by the loop when a single agent's episode ends.
    fn end_episode(&mut self) {
        self.end_member_episode(0)
    }
}

/// Ok for a population of one, else the error of a single-agent call on several members.
fn one(members: usize) -> Result<(), RlError> {
    if members == 1 { Ok(()) } else { Err(not_one(members)) }
}

/// Trains `agent` on `env` for `total_steps` environment steps. `on_episode` sees the metrics
/// after each episode and may stop training early with `ControlFlow::Break`.
///
/// Episode e (counted over the agent's life, so across resumed runs) starts from
/// `env.reset(Some(seed + e))`: a run saved at an episode end and resumes continues exactly as
/// if it had never stopped. This is [`learn_population`] with a population of one.
pub fn learn<E: ContinuousEnv + ?Sized>(
    agent: &mut dyn Population,
    env: &mut E,
    total_steps: u64,
    seed: u64,
    on_episode: &mut dyn FnMut(&EpisodeMetrics<E::Info>) -> ControlFlow<()>,
) -> Result<(), RlError> {
    one(agent.members())?;
    learn_population(agent, &mut [env], total_steps, &[seed], &mut |_, m| on_episode(m))
}

/// Trains a population for `total_steps` steps of every member: member i acts in `envs[i]`,
/// whose episode e starts from `reset(Some(seeds[i] + e))`. `on_episode(i, metrics)` sees
/// member i's metrics after each of its episodes; a `Break` from it stops training at the
/// first step after which every member is at an episode boundary (at once when the episodes
/// have one length, as the ARIS task's do), so a checkpoint there resumes exactly.
pub fn learn_population<E: ContinuousEnv + ?Sized>(
    pop: &mut dyn Population,
    envs: &mut [&mut E],
    total_steps: u64,
    seeds: &[u64],
    on_episode: &mut OnMemberEpisode<'_, E::Info>,
) -> Result<(), RlError> {
    let s = pop.members();
    if envs.len() != s || seeds.len() != s {
        return Err(RlError::Length {
            what: if envs.len() != s { "environments" } else { "seeds" },
            len: if envs.len() != s { envs.len() } else { seeds.len() },
            expected: s,
        });
    }
    let (od, ad) = (pop.member_obs_dim(), pop.member_act_dim());
    let mut obs = vec![0.0f32; s * od];
    let mut next = vec![0.0f32; s * od];
    let mut action = vec![0.0f32; s * ad];
    let mut train = vec![UpdateMetrics::default(); s];
    let mut outcomes = vec![StepOutcome::default(); s];
    for (i, env) in envs.iter_mut().enumerate() {
        env.reset(
            Some(seeds[i].wrapping_add(pop.member_episodes(i))),
            &mut obs[i * od..(i + 1) * od],
        );
    }
    let start = Instant::now();
    let start_steps = pop.population_steps();
    let mut m = vec![EpisodeMetrics::<E::Info>::default(); s];
    let mut recent: Vec<Vec<f64>> = vec![Vec::new(); s];
    let (mut ret, mut len) = (vec![0.0; s], vec![0u64; s]);
    let mut stop = false;
    for _ in 0..total_steps {
        pop.act_all(&obs, false, &mut action)?;
        for (i, env) in envs.iter_mut().enumerate() {
            let (o, n) = (&obs[i * od..(i + 1) * od], &mut next[i * od..(i + 1) * od]);
            let a = &action[i * ad..(i + 1) * ad];
            outcomes[i] = env.step(a, n)?;
            pop.observe_member(i, Transition::new(o, a, &outcomes[i], n))?;
        }
        if pop.update_all(&mut train)? {
            for (mi, t) in m.iter_mut().zip(&train) {
                mi.train = *t;
            }
        }
        std::mem::swap(&mut obs, &mut next);
        for (i, env) in envs.iter_mut().enumerate() {
            let o = &outcomes[i];
            ret[i] += o.reward;
            len[i] += 1;
            if !(o.terminated || o.truncated) {
                continue;
            }
            pop.end_member_episode(i);
            let mi = &mut m[i];
            mi.episode = pop.member_episodes(i);
            mi.step = pop.population_steps();
            mi.episode_return = ret[i];
            mi.info = env.episode_info();
            mi.length = len[i];
            recent[i].push(ret[i]);
            if recent[i].len() > 10 {
                recent[i].remove(0);
            }
            mi.ep_rew_mean = recent[i].iter().sum::<f64>() / recent[i].len() as f64;
            mi.fps = (pop.population_steps() - start_steps) as f64 / start.elapsed().as_secs_f64().max(1e-9);
            (ret[i], len[i]) = (0.0, 0);
            env.reset(
                Some(seeds[i].wrapping_add(pop.member_episodes(i))),
                &mut obs[i * od..(i + 1) * od],
            );
            if on_episode(i, mi).is_break() {
                stop = true;
            }
        }
        if stop && len.iter().all(|&l| l == 0) {
            break;
        }
    }
    Ok(())
}

/// The outcome of deterministic evaluation episodes: each episode's return and the task's
/// info about it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EvalEpisodes<I = ()> {
    /// The return of each episode.
    pub returns: Vec<f64>,
    /// The task's info about each episode.
    pub infos: Vec<I>,
}

impl<I> EvalEpisodes<I> {
    /// The mean return.
    pub fn mean_return(&self) -> f64 {
        self.returns.iter().sum::<f64>() / self.returns.len().max(1) as f64
    }
}

/// Runs `n_episodes` deterministic episodes from seeds `seed, seed+1, ...`.
pub fn evaluate<E: ContinuousEnv + ?Sized>(
    agent: &mut dyn Population,
    env: &mut E,
    n_episodes: usize,
    seed: u64,
) -> Result<EvalEpisodes<E::Info>, RlError> {
    let (od, ad) = (env.observation_dim(), env.action_dim());
    let (mut obs, mut next, mut action) = (vec![0.0f32; od], vec![0.0f32; od], vec![0.0f32; ad]);
    let mut out = EvalEpisodes {
        returns: Vec::with_capacity(n_episodes),
        infos: Vec::with_capacity(n_episodes),
    };
    for e in 0..n_episodes {
        env.reset(Some(seed + e as u64), &mut obs);
        let mut ret = 0.0;
        loop {
            agent.act(&obs, true, &mut action)?;
            let s = env.step(&action, &mut next)?;
            ret += s.score;
            std::mem::swap(&mut obs, &mut next);
            if s.terminated || s.truncated {
                break;
            }
        }
        out.returns.push(ret);
        out.infos.push(env.episode_info());
    }
    Ok(out)
}
