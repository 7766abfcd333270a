//! Every random stream of the workspace, in one table: which seed a ChaCha8 generator is built
//! from, on which stream id, and (in each constant's documentation) what it draws. Two generators from one seed are independent
//! only when their stream ids differ. So the ids of one seed source must be distinct (tested
//! below), and changing an id changes every result that depends on it (bump
//! [`MODEL_VERSION`](crate::MODEL_VERSION) for the environment's streams).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Where a generator's 64-bit seed comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SeedSource {
    /// An episode's seed (`reset(Some(seed))`, or the next draw of [`EPISODE_SEEDS`]).
    Episode,
    /// `seeds.episode` of the configuration, or the seed of the last `reset(Some(seed))`.
    EpisodeSequence,
    /// `seeds.scenario` of the configuration.
    Scenario,
    /// The agent's seed (`run.seed`).
    Agent,
    /// A constant of the code (the same in every run).
    Constant,
    /// A seed chosen by the caller of a function (a reference's options, a statistic's).
    Caller,
}

/// One random stream: the generator [`ChaCha8Rng::seed_from_u64`]`(seed)` moved to stream `id`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stream {
    /// A short name.
    pub name: &'static str,
    /// Where its seed comes from.
    pub source: SeedSource,
    /// The ChaCha stream id.
    pub id: u64,
}

impl Stream {
    const fn new(name: &'static str, source: SeedSource, id: u64) -> Self {
        Self { name, source, id }
    }

    /// This stream's generator for `seed`.
    pub fn generator(&self, seed: u64) -> ChaCha8Rng {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        if self.id != 0 {
            r.set_stream(self.id);
        }
        r
    }
}

/// The slot's fading: every small-scale draw of the channel (`aris_channel::channel_rng`).
pub const FADING: Stream = Stream::new("fading", SeedSource::Episode, 0);
/// The scheme's own draws, random phases (`mdp.phases = "random"`) and position errors, apart
/// from the fading, so that schemes compared on one seed see the same channel.
pub const SCHEME_DRAWS: Stream = Stream::new("scheme draws", SeedSource::Episode, 1);
/// The seed of each next episode of `reset(None)`.
pub const EPISODE_SEEDS: Stream = Stream::new("episode seeds", SeedSource::EpisodeSequence, 3);
/// The ground users' positions, when the configuration lists none.
pub const USERS: Stream = Stream::new("users", SeedSource::Scenario, 0);
/// The random starts of the per-slot phase search (seed 0x5EA2C4E5, the same in every slot
/// and run).
pub const PHASE_STARTS: Stream = Stream::new("phase-search starts", SeedSource::Constant, 0);
/// A reference's own draws: the fading of the hover-with-phases average and the CEM planner's
/// candidates.
pub const REFERENCE: Stream = Stream::new("reference", SeedSource::Caller, 0);
/// An agent's exploration noise, replay and minibatch sampling, and PPO's shuffles.
pub const AGENT: Stream = Stream::new("agent", SeedSource::Agent, 0);
/// An agent's initial network weights, apart from its exploration.
pub const NETWORK_INIT: Stream = Stream::new("network init", SeedSource::Agent, 7);

/// Every stream above.
pub const ALL: [Stream; 8] = [
    FADING,
    SCHEME_DRAWS,
    EPISODE_SEEDS,
    USERS,
    PHASE_STARTS,
    REFERENCE,
    AGENT,
    NETWORK_INIT,
];

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngCore;

    #[test]
    fn no_two_streams_of_one_seed_share_an_id() {
        for (i, a) in ALL.iter().enumerate() {
            for b in &ALL[i + 1..] {
                assert!(
                    a.source != b.source || a.id != b.id,
                    "{} and {} draw from the same stream",
                    a.name,
                    b.name
                );
            }
            assert!(
                ALL[i + 1..].iter().all(|b| b.name != a.name),
                "{} is listed twice",
                a.name
            );
        }
    }

    #[test]
    fn streams_of_one_seed_differ_and_stream_0_is_the_plain_generator() {
        let mut plain = ChaCha8Rng::seed_from_u64(42);
        assert_eq!(FADING.generator(42).next_u64(), plain.next_u64());
        let (mut a, mut b) = (FADING.generator(42), SCHEME_DRAWS.generator(42));
        assert_ne!(a.next_u64(), b.next_u64());
    }
}
