//! A fresh learner for a run configuration ([`RunConfig::agent`]); the agents themselves,
//! [`AnyAgent`] among them, live in aris-rl.

use crate::config::{Algo, RunConfig};
use crate::error::ExpError;
use aris_rl::{AnyAgent, Ddpg, Ppo, Sac};

impl RunConfig {
    /// A fresh population of `run.algo` with the environment's dimensions, member i seeded by
    /// `seeds[i]` (SAC and DDPG batched; PPO's members separate agents in lockstep).
    pub fn population(&self, obs_dim: usize, act_dim: usize, seeds: &[u64]) -> Result<AnyAgent, ExpError> {
        let backend = self.backend()?;
        Ok(match self.run.algo {
            Algo::SacPer | Algo::Sac => AnyAgent::Sac(Box::new(Sac::population(
                obs_dim,
                act_dim,
                self.sac_config(),
                seeds,
                backend,
            )?)),
            Algo::Ddpg => AnyAgent::Ddpg(Box::new(Ddpg::population(
                obs_dim,
                act_dim,
                self.ddpg.clone(),
                seeds,
                backend,
            )?)),
            Algo::Ppo => AnyAgent::Ppos(
                seeds
                    .iter()
                    .map(|&seed| {
                        Ppo::new(
                            obs_dim,
                            act_dim,
                            aris_rl::PpoConfig {
                                seed,
                                ..self.ppo.clone()
                            },
                            backend,
                        )
                    })
                    .collect::<Result<_, _>>()?,
            ),
        })
    }

    /// A fresh agent for `run.algo` with the environment's dimensions, seeded by `run.seed`.
    pub fn agent(&self, obs_dim: usize, act_dim: usize) -> Result<AnyAgent, ExpError> {
        let backend = self.backend()?;
        let seed = self.run.seed;
        Ok(match self.run.algo {
            Algo::SacPer | Algo::Sac => {
                AnyAgent::Sac(Box::new(Sac::new(obs_dim, act_dim, self.sac_config(), backend)?))
            }
            Algo::Ppo => AnyAgent::Ppo(Box::new(Ppo::new(
                obs_dim,
                act_dim,
                aris_rl::PpoConfig {
                    seed,
                    ..self.ppo.clone()
                },
                backend,
            )?)),
            Algo::Ddpg => AnyAgent::Ddpg(Box::new(Ddpg::new(
                obs_dim,
                act_dim,
                aris_rl::DdpgConfig {
                    seed,
                    ..self.ddpg.clone()
                },
                backend,
            )?)),
        })
    }
}
