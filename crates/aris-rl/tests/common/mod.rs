//! Helpers shared by the learning tests.

use aris_rl::*;

#[allow(dead_code)]
/// The normalized score (R - R_random) / (R_best - R_random) of a deterministic policy on 20
/// evaluation episodes of the point task.
pub fn point_score(agent: &mut dyn Agent) -> f64 {
    let mut env = PointTarget::new(0);
    let (mut best, mut random, mut got) = (0.0, 0.0, 0.0);
    let mut obs = [0.0f32; 2];
    for e in 0..20u64 {
        env.reset(Some(10_000 + e), &mut obs);
        best += PointTarget::best_return(env.position());
        // A uniform random policy's expected return, estimated on the same start.
        let mut probe = env.clone();
        let mut rng_obs = obs;
        for k in 0..10 {
            let a = [
                ((k * 37 + e as usize * 11) as f32 * 0.61).sin(),
                ((k * 53 + e as usize * 7) as f32 * 0.37).cos(),
            ];
            random += probe.step(&a, &mut rng_obs).unwrap().reward;
        }
        let mut action = [0.0f32; 2];
        loop {
            agent.act(&obs, true, &mut action).unwrap();
            let s = env.step(&action, &mut obs).unwrap();
            got += s.reward;
            if s.truncated {
                break;
            }
        }
    }
    (got - random) / (best - random)
}

/// FNV-1a over the bits of every value: a stable 64-bit fingerprint of parameters.
#[allow(dead_code)]
pub fn fingerprint(values: &[f32]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// A small SAC (32×32, batch 32, 100 warm-up steps) for short exact-comparison runs.
#[allow(dead_code)]
pub fn small_sac(replay: ReplayKind, noise_correlation: f64, seed: u64) -> SacConfig {
    SacConfig {
        hidden: vec![32, 32],
        batch_size: 32,
        buffer_size: 1000,
        learning_starts: 100,
        noise_correlation,
        replay,
        seed,
        ..SacConfig::default()
    }
}

/// A small DDPG (as [`small_sac`]); `td3` switches on TD3's remedies, otherwise the
/// pre-activation penalty is on.
#[allow(dead_code)]
pub fn small_ddpg(td3: bool, seed: u64) -> DdpgConfig {
    DdpgConfig {
        hidden: vec![32, 32],
        batch_size: 32,
        buffer_size: 1000,
        learning_starts: 100,
        twin_critics: td3,
        target_noise_std: if td3 { 0.2 } else { 0.0 },
        policy_delay: if td3 { 2 } else { 1 },
        preactivation_penalty: if td3 { 0.0 } else { 3.0 },
        seed,
        ..DdpgConfig::default()
    }
}
