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
}

/// What an agent must do for [`learn`].
///
/// Callers use [`act`](Agent::act) and [`observe`](Agent::observe), which check the slices'
/// lengths against [`obs_dim`](Agent::obs_dim) and [`act_dim`](Agent::act_dim) and return
/// [`RlError::Length`] on a mismatch; an agent implements [`write_action`](Agent::write_action)
/// and [`store_transition`](Agent::store_transition), which may assume the lengths.
pub trait Agent {
    /// The observation length the agent was built for.
    fn obs_dim(&self) -> usize;
    /// The action length.
    fn act_dim(&self) -> usize;
    /// Writes an action for `obs` into `out`: sampled (exploring) or the policy's mode
    /// (`deterministic`). An error names the slice whose length is not the agent's.
    fn act(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) -> Result<(), RlError> {
        check_length("observation", obs.len(), self.obs_dim())?;
        check_length("action buffer", out.len(), self.act_dim())?;
        self.write_action(obs, deterministic, out);
        Ok(())
    }
    /// Records a transition. An error names the slice whose length is not the agent's.
    fn observe(&mut self, t: Transition<'_>) -> Result<(), RlError> {
        check_length("observation", t.obs.len(), self.obs_dim())?;
        check_length("action", t.action.len(), self.act_dim())?;
        check_length("next observation", t.next_obs.len(), self.obs_dim())?;
        self.store_transition(t);
        Ok(())
    }
    /// [`act`](Agent::act) once the lengths are checked (`obs.len() == obs_dim`,
    /// `out.len() == act_dim`).
    fn write_action(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]);
    /// [`observe`](Agent::observe) once the lengths are checked.
    fn store_transition(&mut self, t: Transition<'_>);
    /// Learns after a step if it is time to; the metrics of the last update, if any.
    fn update(&mut self) -> Result<Option<UpdateMetrics>, RlError>;
    /// Environment steps observed so far.
    fn steps(&self) -> u64;
    /// Episodes finished so far (the loop seeds episode e with `seed + e`).
    fn episodes(&self) -> u64;
    /// Called by the loop when an episode ends.
    fn end_episode(&mut self);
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
fn check_length(what: &'static str, len: usize, expected: usize) -> Result<(), RlError> {
    if len == expected {
        Ok(())
    } else {
        Err(RlError::Length { what, len, expected })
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

/// Trains `agent` on `env` for `total_steps` environment steps. `on_episode` sees the metrics
/// after each episode and may stop training early with `ControlFlow::Break`.
///
/// Episode e (counted over the agent's life, so across resumed runs) starts from
/// `env.reset(Some(seed + e))`: a run saved at an episode end and resumed continues exactly as
/// if it had never stopped.
pub fn learn<E: ContinuousEnv + ?Sized>(
    agent: &mut dyn Agent,
    env: &mut E,
    total_steps: u64,
    seed: u64,
    on_episode: &mut dyn FnMut(&EpisodeMetrics<E::Info>) -> ControlFlow<()>,
) -> Result<(), RlError> {
    let (od, ad) = (env.observation_dim(), env.action_dim());
    let mut obs = vec![0.0f32; od];
    let mut next = vec![0.0f32; od];
    let mut action = vec![0.0f32; ad];
    env.reset(Some(seed.wrapping_add(agent.episodes())), &mut obs);
    let start = Instant::now();
    let start_steps = agent.steps();
    let mut m = EpisodeMetrics::default();
    let mut recent: Vec<f64> = Vec::new();
    let (mut ret, mut len) = (0.0, 0u64);
    for _ in 0..total_steps {
        agent.act(&obs, false, &mut action)?;
        let s = env.step(&action, &mut next)?;
        agent.observe(Transition::new(&obs, &action, &s, &next))?;
        if let Some(u) = agent.update()? {
            m.train = u;
        }
        ret += s.reward;
        len += 1;
        std::mem::swap(&mut obs, &mut next);
        if s.terminated || s.truncated {
            agent.end_episode();
            m.episode = agent.episodes();
            m.step = agent.steps();
            m.episode_return = ret;
            m.info = env.episode_info();
            m.length = len;
            recent.push(ret);
            if recent.len() > 10 {
                recent.remove(0);
            }
            m.ep_rew_mean = recent.iter().sum::<f64>() / recent.len() as f64;
            m.fps = (agent.steps() - start_steps) as f64 / start.elapsed().as_secs_f64().max(1e-9);
            (ret, len) = (0.0, 0);
            env.reset(Some(seed.wrapping_add(agent.episodes())), &mut obs);
            if on_episode(&m).is_break() {
                break;
            }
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
    agent: &mut dyn Agent,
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
            ret += s.reward;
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
