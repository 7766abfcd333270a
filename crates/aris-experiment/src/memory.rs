//! What a run allocates, estimated from its configuration before anything is: the
//! environment's part ([`aris_env::EnvConfig::memory_estimate`]) and the learner's.

use crate::config::{Algo, RunConfig};
use aris_env::{MemoryEstimate, MemoryPart, OBS_PER_ARIS};

/// Bytes of one `f32`, the learners' number.
const FLOAT: f64 = 4.0;

/// Copies of each trained network's parameters a learner holds: the parameters, their gradient,
/// Adam's two moments and the fused update's working copy.
const COPIES_TRAINED: f64 = 5.0;

/// The parameters of a multilayer perceptron `input → hidden… → output` (weights and biases).
fn mlp_parameters(input: f64, hidden: &[usize], output: f64) -> f64 {
    let mut widths = vec![input];
    widths.extend(hidden.iter().map(|&w| w as f64));
    widths.push(output);
    widths.windows(2).map(|w| w[0] * w[1] + w[1]).sum()
}

/// The learner's dimensions: observations, actions, actions per ARIS, and the field that
/// sizes the actions most.
struct Dims {
    obs: f64,
    act: f64,
    per_aris: f64,
    act_field: (&'static str, f64),
}

fn part(what: &'static str, field: (&'static str, f64), sizes: String, bytes: f64) -> MemoryPart {
    MemoryPart {
        what,
        field: field.0,
        value: field.1,
        sizes,
        bytes,
    }
}

impl RunConfig {
    /// The memory one run of this configuration needs: its training and evaluation
    /// environments, its replay buffer (or PPO's rollout), and its networks with their
    /// gradients, optimizer moments and targets.
    pub fn memory_estimate(&self) -> MemoryEstimate {
        let env = &self.env;
        let dims = Dims {
            obs: (env.scheme.n_aris * OBS_PER_ARIS) as f64,
            act: (env.scheme.n_aris * env.action_dim_per_aris()) as f64,
            per_aris: env.action_dim_per_aris() as f64,
            act_field: if env.mdp.phases.in_action() {
                ("scenario.n_elements", env.scenario.n_elements as f64)
            } else {
                ("scheme.n_aris", env.scheme.n_aris as f64)
            },
        };
        let mut e = env
            .memory_estimate()
            .times(2, "the training and evaluation environments");
        self.network_parts(&dims, &mut e);
        e.push(self.buffer_part(&dims));
        e
    }

    /// The networks (trained ones with their copies, and targets) and a minibatch's
    /// activations.
    fn network_parts(&self, d: &Dims, e: &mut MemoryEstimate) {
        let (obs, act) = (d.obs, d.act);
        let (hidden, trained, frozen, batch) = match self.run.algo {
            Algo::SacPer | Algo::Sac => {
                let actor = mlp_parameters(obs, &self.sac.hidden, 2.0 * act);
                let critic = mlp_parameters(obs + act, &self.sac.hidden, 1.0);
                (
                    &self.sac.hidden,
                    actor + 2.0 * critic,
                    2.0 * critic,
                    self.sac.batch_size,
                )
            }
            Algo::Ddpg => {
                let actor = mlp_parameters(obs, &self.ddpg.hidden, act);
                let critic = mlp_parameters(obs + act, &self.ddpg.hidden, 1.0);
                (&self.ddpg.hidden, actor + critic, actor + critic, self.ddpg.batch_size)
            }
            Algo::Ppo => {
                let actor = mlp_parameters(obs, &self.ppo.hidden, act) + act;
                let critic = mlp_parameters(obs, &self.ppo.hidden, 1.0);
                (&self.ppo.hidden, actor + critic, 0.0, self.ppo.batch_size)
            }
        };
        let widest = hidden.iter().copied().max().unwrap_or(0) as f64;
        e.push(part(
            "the networks",
            d.act_field,
            format!(
                "{trained} parameters ({obs} observations, {act} actions = {} per ARIS, hidden {hidden:?}) \
                 × {COPIES_TRAINED} copies, and {frozen} of targets",
                d.per_aris
            ),
            (COPIES_TRAINED * trained + frozen) * FLOAT,
        ));
        // A minibatch's activations forward and backward (a few arrays of each layer's width).
        e.push(part(
            "a minibatch's activations",
            d.act_field,
            format!("8 × batch ({batch}) × (observations + actions + widest layer) floats"),
            8.0 * batch as f64 * (obs + act + widest) * FLOAT,
        ));
    }

    /// The replay buffer (with PER's sum tree), or PPO's rollout.
    fn buffer_part(&self, d: &Dims) -> MemoryPart {
        let stride = 2.0 * d.obs + d.act + 2.0;
        let (capacity, buffer) = match self.run.algo {
            Algo::Ppo => {
                let n = self.ppo.n_steps as f64;
                return part(
                    "the rollout",
                    ("ppo.n_steps", n),
                    format!("ppo.n_steps ({n}) × {} floats a step", stride + 4.0),
                    n * (stride + 4.0) * FLOAT,
                );
            }
            Algo::Ddpg => (self.ddpg.buffer_size as f64, "ddpg.buffer_size"),
            Algo::SacPer | Algo::Sac => (self.sac.buffer_size as f64, "sac.buffer_size"),
        };
        let tree = if self.run.algo == Algo::SacPer {
            2.0 * capacity * 8.0
        } else {
            0.0
        };
        let field = if capacity >= d.act_field.1 {
            (buffer, capacity)
        } else {
            d.act_field
        };
        part(
            "the replay buffer",
            field,
            format!("{buffer} ({capacity}) × {stride} floats a transition"),
            capacity * stride * FLOAT + tree,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::budget::Budget;
    use aris_env::MemoryLimit;

    #[test]
    fn the_recipes_fit_and_a_billion_elements_are_refused_before_anything_is_built() {
        for budget in [Budget::Smoke, Budget::Quick, Budget::Long, Budget::Paper] {
            let recipe = RunConfig::recipe(budget);
            let bytes = recipe.memory_estimate().bytes();
            assert!(bytes < 1e9, "{budget}: {bytes} bytes");
        }
        let mut huge = RunConfig::recipe(Budget::Smoke);
        huge.env.scenario.n_elements = 1_000_000_000;
        let limit = MemoryLimit {
            bytes: 16e9,
            source: "available memory",
        };
        let msg = huge.memory_estimate().check_against(&limit).unwrap_err().to_string();
        assert!(msg.starts_with("`scenario.n_elements` (1000000000)"), "{msg}");
        // One replay transition is 4 bytes a float; a SAC buffer of 10 000 rows with the
        // paper's 11 observations and 7 actions: 10 000 × (22 + 7 + 2) × 4 bytes.
        let mut c = RunConfig::default();
        c.sac.buffer_size = 10_000;
        let replay = c.memory_estimate();
        let part = replay.parts.iter().find(|p| p.what == "the replay buffer").unwrap();
        assert_eq!(part.bytes, 10_000.0 * 31.0 * 4.0 + 2.0 * 10_000.0 * 8.0);
    }
}
