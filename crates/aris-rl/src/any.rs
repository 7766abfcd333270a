//! One type for the four learners, [`AnyAgent`], so that training loops, checkpoints and
//! evaluations handle them alike, and the names of the algorithms, [`Algo`].

use crate::backend::Backend;
use crate::ddpg::Ddpg;
use crate::error::RlError;
use crate::ppo::Ppo;
use crate::sac::Sac;
use crate::train::{Agent, Transition, UpdateMetrics};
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

impl Algo {
    /// Every algorithm.
    pub const ALL: [Algo; 4] = [Algo::SacPer, Algo::Sac, Algo::Ppo, Algo::Ddpg];

    /// The command-line name (`sac-per`, `sac`, `ppo`, `ddpg`).
    pub fn name(self) -> &'static str {
        match self {
            Algo::SacPer => "sac-per",
            Algo::Sac => "sac",
            Algo::Ppo => "ppo",
            Algo::Ddpg => "ddpg",
        }
    }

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

impl std::fmt::Display for Algo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Algo {
    type Err = RlError;
    fn from_str(s: &str) -> Result<Self, RlError> {
        Algo::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| RlError::Config {
                field: "run.algo",
                value: s.into(),
                rule: "must be one of sac-per, sac, ppo, ddpg",
            })
    }
}

/// A SAC(-PER), PPO or DDPG agent. Each learner owns its checkpoint format
/// ([`Sac::save`], [`Sac::load`], ...); this type dispatches on the algorithm.
#[allow(missing_debug_implementations)]
pub enum AnyAgent {
    /// SAC or SAC-PER.
    Sac(Box<Sac>),
    /// PPO.
    Ppo(Box<Ppo>),
    /// DDPG.
    Ddpg(Box<Ddpg>),
}

impl AnyAgent {
    /// Writes a checkpoint (atomically).
    pub fn save(&self, path: &Path) -> Result<(), RlError> {
        match self {
            AnyAgent::Sac(a) => a.save(path),
            AnyAgent::Ppo(a) => a.save(path),
            AnyAgent::Ddpg(a) => a.save(path),
        }
    }

    /// Reads a checkpoint of `algo`'s agent.
    pub fn load(algo: Algo, path: &Path, backend: Backend) -> Result<Self, RlError> {
        Ok(match algo {
            Algo::SacPer | Algo::Sac => AnyAgent::Sac(Box::new(Sac::load(path, backend)?)),
            Algo::Ppo => AnyAgent::Ppo(Box::new(Ppo::load(path, backend)?)),
            Algo::Ddpg => AnyAgent::Ddpg(Box::new(Ddpg::load(path, backend)?)),
        })
    }

    fn inner(&mut self) -> &mut dyn Agent {
        match self {
            AnyAgent::Sac(a) => a.as_mut(),
            AnyAgent::Ppo(a) => a.as_mut(),
            AnyAgent::Ddpg(a) => a.as_mut(),
        }
    }

    fn inner_ref(&self) -> &dyn Agent {
        match self {
            AnyAgent::Sac(a) => a.as_ref(),
            AnyAgent::Ppo(a) => a.as_ref(),
            AnyAgent::Ddpg(a) => a.as_ref(),
        }
    }
}

impl Agent for AnyAgent {
    fn obs_dim(&self) -> usize {
        self.inner_ref().obs_dim()
    }
    fn act_dim(&self) -> usize {
        self.inner_ref().act_dim()
    }
    fn write_action(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) {
        self.inner().write_action(obs, deterministic, out)
    }
    fn store_transition(&mut self, t: Transition<'_>) {
        self.inner().store_transition(t)
    }
    fn update(&mut self) -> Result<Option<UpdateMetrics>, RlError> {
        self.inner().update()
    }
    fn steps(&self) -> u64 {
        self.inner_ref().steps()
    }
    fn episodes(&self) -> u64 {
        self.inner_ref().episodes()
    }
    fn end_episode(&mut self) {
        self.inner().end_episode()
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
