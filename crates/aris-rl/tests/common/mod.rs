//! Helpers shared by the learning tests.

use aris_rl::*;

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
