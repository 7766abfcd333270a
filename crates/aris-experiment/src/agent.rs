//! One type for the four learners, so that runs, checkpoints and evaluation handle them alike.

use crate::config::{Algo, RunConfig};
use crate::error::ExpError;
use aris_rl::{Agent, Backend, Ddpg, Ppo, RlError, Sac, Transition, UpdateMetrics};
use std::path::Path;

/// A SAC(-PER), PPO or DDPG agent.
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
    /// A fresh agent for `config.run.algo` with the environment's dimensions.
    pub fn new(config: &RunConfig, obs_dim: usize, act_dim: usize) -> Result<Self, ExpError> {
        let backend = config.backend()?;
        let seed = config.run.seed;
        Ok(match config.run.algo {
            Algo::SacPer | Algo::Sac => {
                AnyAgent::Sac(Box::new(Sac::new(obs_dim, act_dim, config.sac_config(), backend)?))
            }
            Algo::Ppo => AnyAgent::Ppo(Box::new(Ppo::new(
                obs_dim,
                act_dim,
                aris_rl::PpoConfig {
                    seed,
                    ..config.ppo.clone()
                },
                backend,
            )?)),
            Algo::Ddpg => AnyAgent::Ddpg(Box::new(Ddpg::new(
                obs_dim,
                act_dim,
                aris_rl::DdpgConfig {
                    seed,
                    ..config.ddpg.clone()
                },
                backend,
            )?)),
        })
    }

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
