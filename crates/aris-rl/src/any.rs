//! One type for the four learners, [`AnyAgent`], so that training loops, checkpoints and
//! evaluations handle them alike, and the names of the algorithms, [`Algo`].

use crate::backend::Backend;
use crate::ddpg::Ddpg;
use crate::error::RlError;
use crate::ppo::Ppo;
use crate::sac::Sac;
use crate::train::{Population, Transition, UpdateMetrics};
use std::path::Path;

/// The learning algorithms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algo {
    /// SAC with prioritized experience replay (the paper's method).
    SacPer,
    /// SAC with uniform replay.
    Sac,
    /// PPO.
    Ppo,
    /// DDPG.
    Ddpg,
}

aris_env::named_enum!(
    Algo,
    field = "run.algo",
    { SacPer => "sac-per", Sac => "sac", Ppo => "ppo", Ddpg => "ddpg" }
);

impl Algo {
    /// The name in plot titles and tables.
    pub fn label(self) -> &'static str {
        match self {
            Algo::SacPer => "SAC-PER",
            Algo::Sac => "SAC",
            Algo::Ppo => "PPO",
            Algo::Ddpg => "DDPG",
        }
    }
}

/// A SAC(-PER), PPO or DDPG agent, or a population of them. Each learner owns its checkpoint
/// format ([`Sac::save`], [`Sac::load`], ...); this type dispatches on the algorithm.
///
/// SAC and DDPG populations are batched ([`Sac::population`]); PPO's members are separate agents
/// stepped in lockstep (`Ppos`): its on-policy rollouts and epochs of minibatches would batch
/// the same way, but that is not built yet.
#[allow(missing_debug_implementations)]
pub enum AnyAgent {
    /// SAC or SAC-PER (any number of members).
    Sac(Box<Sac>),
    /// PPO.
    Ppo(Box<Ppo>),
    /// DDPG (any number of members).
    Ddpg(Box<Ddpg>),
    /// Several PPO agents stepped in lockstep, one per member.
    Ppos(Vec<Ppo>),
}

impl AnyAgent {
    /// Writes member `member`'s checkpoint, an ordinary single agent's (atomically).
    pub fn save_member(&self, member: usize, path: &Path) -> Result<(), RlError> {
        match self {
            AnyAgent::Sac(a) => a.save_member(member, path),
            AnyAgent::Ddpg(a) => a.save_member(member, path),
            AnyAgent::Ppo(a) => a.save(path),
            AnyAgent::Ppos(a) => a[member].save(path),
        }
    }

    /// Reads a population of `algo` from one checkpoint per member (member order).
    pub fn load_members(algo: Algo, paths: &[&Path], backend: Backend) -> Result<Self, RlError> {
        Ok(match algo {
            Algo::SacPer | Algo::Sac => AnyAgent::Sac(Box::new(Sac::load_population(paths, backend)?)),
            Algo::Ddpg => AnyAgent::Ddpg(Box::new(Ddpg::load_population(paths, backend)?)),
            Algo::Ppo if paths.len() == 1 => AnyAgent::Ppo(Box::new(Ppo::load(paths[0], backend)?)),
            Algo::Ppo => AnyAgent::Ppos(paths.iter().map(|p| Ppo::load(p, backend)).collect::<Result<_, _>>()?),
        })
    }

    /// Writes member `member`'s policy file (atomically): its actor alone.
    /// [`AnyAgent::load_policy`] reads it back; every deterministic action equals the member's.
    pub fn save_policy(&self, member: usize, path: &Path) -> Result<(), RlError> {
        match self {
            AnyAgent::Sac(a) => a.save_policy(member, path),
            AnyAgent::Ddpg(a) => a.save_policy(member, path),
            AnyAgent::Ppo(a) => a.save_policy(path),
            AnyAgent::Ppos(a) => a[member].save_policy(path),
        }
    }

    /// Reads a policy file of `algo` written by [`AnyAgent::save_policy`].
    pub fn load_policy(algo: Algo, path: &Path, backend: Backend) -> Result<Self, RlError> {
        Ok(match algo {
            Algo::SacPer | Algo::Sac => AnyAgent::Sac(Box::new(Sac::load_policy(path, backend)?)),
            Algo::Ppo => AnyAgent::Ppo(Box::new(Ppo::load_policy(path, backend)?)),
            Algo::Ddpg => AnyAgent::Ddpg(Box::new(Ddpg::load_policy(path, backend)?)),
        })
    }

    /// Writes member 0's checkpoint (atomically): a single agent's whole state.
    pub fn save(&self, path: &Path) -> Result<(), RlError> {
        self.save_member(0, path)
    }

    /// Reads a checkpoint of `algo`'s agent.
    pub fn load(algo: Algo, path: &Path, backend: Backend) -> Result<Self, RlError> {
        Ok(match algo {
            Algo::SacPer | Algo::Sac => AnyAgent::Sac(Box::new(Sac::load(path, backend)?)),
            Algo::Ppo => AnyAgent::Ppo(Box::new(Ppo::load(path, backend)?)),
            Algo::Ddpg => AnyAgent::Ddpg(Box::new(Ddpg::load(path, backend)?)),
        })
    }

    /// Member `member` alone, for deterministic evaluation (SAC and DDPG: its networks
    /// without the replay; PPO: a copy of its agent through a checkpoint round trip is not
    /// needed, it is borrowed).
    pub fn member_policy(&mut self, member: usize) -> Result<MemberPolicy<'_>, RlError> {
        Ok(match self {
            AnyAgent::Sac(a) if a.members() > 1 => MemberPolicy::Owned(Box::new(a.member_policy(member)?)),
            AnyAgent::Ddpg(a) if a.members() > 1 => MemberPolicy::Owned(Box::new(a.member_policy(member)?)),
            AnyAgent::Ppos(a) => MemberPolicy::Borrowed(&mut a[member]),
            other => MemberPolicy::Borrowed(other),
        })
    }

    fn population(&mut self) -> &mut dyn Population {
        match self {
            AnyAgent::Sac(a) => a.as_mut(),
            AnyAgent::Ddpg(a) => a.as_mut(),
            AnyAgent::Ppo(a) => a.as_mut(),
            AnyAgent::Ppos(a) => a,
        }
    }

    fn population_ref(&self) -> &dyn Population {
        match self {
            AnyAgent::Sac(a) => a.as_ref(),
            AnyAgent::Ddpg(a) => a.as_ref(),
            AnyAgent::Ppo(a) => a.as_ref(),
            AnyAgent::Ppos(a) => a,
        }
    }
}

/// One member of an [`AnyAgent`] as a single agent: an owned copy of its policy, or the agent
/// itself.
#[allow(missing_debug_implementations)]
pub enum MemberPolicy<'a> {
    /// A population's member cut out.
    Owned(Box<dyn Population + 'a>),
    /// The agent itself (a population of one, or one PPO member).
    Borrowed(&'a mut dyn Population),
}

impl MemberPolicy<'_> {
    /// The single agent.
    pub fn agent(&mut self) -> &mut dyn Population {
        match self {
            MemberPolicy::Owned(a) => a.as_mut(),
            MemberPolicy::Borrowed(a) => *a,
        }
    }
}

impl Population for AnyAgent {
    fn members(&self) -> usize {
        self.population_ref().members()
    }
    fn member_obs_dim(&self) -> usize {
        self.population_ref().member_obs_dim()
    }
    fn member_act_dim(&self) -> usize {
        self.population_ref().member_act_dim()
    }
    fn act_all(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) -> Result<(), RlError> {
        self.population().act_all(obs, deterministic, out)
    }
    fn observe_member(&mut self, member: usize, t: Transition<'_>) -> Result<(), RlError> {
        self.population().observe_member(member, t)
    }
    fn update_all(&mut self, out: &mut [UpdateMetrics]) -> Result<bool, RlError> {
        self.population().update_all(out)
    }
    fn population_steps(&self) -> u64 {
        self.population_ref().population_steps()
    }
    fn member_episodes(&self, member: usize) -> u64 {
        self.population_ref().member_episodes(member)
    }
    fn end_member_episode(&mut self, member: usize) {
        self.population().end_member_episode(member)
    }
}

/// Separate single agents stepped in lockstep (PPO's members).
impl Population for Vec<Ppo> {
    fn members(&self) -> usize {
        self.len()
    }
    fn member_obs_dim(&self) -> usize {
        self[0].obs_dim()
    }
    fn member_act_dim(&self) -> usize {
        self[0].act_dim()
    }
    fn act_all(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) -> Result<(), RlError> {
        let (o, a) = (self.member_obs_dim(), self.member_act_dim());
        crate::train::check_length("observations", obs.len(), self.len() * o)?;
        crate::train::check_length("action buffer", out.len(), self.len() * a)?;
        for ((p, obs), out) in self.iter_mut().zip(obs.chunks_exact(o)).zip(out.chunks_exact_mut(a)) {
            p.act(obs, deterministic, out)?;
        }
        Ok(())
    }
    fn observe_member(&mut self, member: usize, t: Transition<'_>) -> Result<(), RlError> {
        self[member].observe(t)
    }
    fn update_all(&mut self, out: &mut [UpdateMetrics]) -> Result<bool, RlError> {
        let mut any = false;
        for (p, o) in self.iter_mut().zip(out.iter_mut()) {
            if let Some(u) = p.update()? {
                *o = u;
                any = true;
            }
        }
        Ok(any)
    }
    fn population_steps(&self) -> u64 {
        self[0].steps()
    }
    fn member_episodes(&self, member: usize) -> u64 {
        self[member].episodes()
    }
    fn end_member_episode(&mut self, member: usize) {
        self[member].end_episode()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn algorithms_parse_by_name() {
        for a in Algo::ALL {
            assert_eq!(a.name().parse::<Algo>().unwrap(), a);
        }
        let e = "a2c".parse::<Algo>().unwrap_err().to_string();
        assert_eq!(e, "`run.algo` (a2c) must be one of sac-per, sac, ppo, ddpg");
    }
}
