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
        let ppo = |seed| {
            let config = aris_rl::PpoConfig {
                seed,
                ..self.ppo.clone()
            };
            Ppo::new(obs_dim, act_dim, config, backend)
        };
        Ok(match self.run.algo {
            Algo::SacPer | Algo::Sac => {
                let sac = Sac::population(obs_dim, act_dim, self.sac_config(), seeds, backend)?;
                AnyAgent::Sac(Box::new(sac))
            }
            Algo::Ddpg => {
                let ddpg = Ddpg::population(obs_dim, act_dim, self.ddpg.clone(), seeds, backend)?;
                AnyAgent::Ddpg(Box::new(ddpg))
            }
            Algo::Ppo if seeds.len() == 1 => AnyAgent::Ppo(Box::new(ppo(seeds[0])?)),
            Algo::Ppo => AnyAgent::Ppos(seeds.iter().map(|&s| ppo(s)).collect::<Result<_, _>>()?),
        })
    }

    /// A fresh agent for `run.algo` with the environment's dimensions, seeded by `run.seed`: a
    /// population of one.
    pub fn agent(&self, obs_dim: usize, act_dim: usize) -> Result<AnyAgent, ExpError> {
        self.population(obs_dim, act_dim, &[self.run.seed])
    }
}
