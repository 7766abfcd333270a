//! The learning test of the aris recipe (`configs/aris.toml`): a short SAC-PER run on the paper
//! scenario must fly well beyond hovering. It fails if the recipe regresses towards the paper's
//! MDP, which at the same budget learns "don't move".

use aris_env::references::{Hover, evaluate};
use aris_env::{ArisEnv, EnvRole};
use aris_experiment::{Budget, EVAL_SEED_BASE, RunConfig, Start, train_to_end};

#[test]
fn recipe_sac_per_flies_far_beyond_hover_in_12k_steps() {
    // Measured in release on 2026-12-15 (5 evaluation episodes, seeds EVAL_SEED_BASE + i),
    // training seeds 1 to 5 at this budget, the recipe with the safe layer: 811, 1212, 1218,
    // 1200, 1332 (hover 523, so 1.55× to 2.54×; this seed, 2, at 2.32×). Before the layer:
    // 1075, 1243, 1243, 954, 1246. The paper's MDP reaches 785 ± 43 (1.50×) even at 30K steps
    // (docs/rl.md), so 1.6× fails if the recipe regresses towards it. With the energy guard
    // in the recipe (issue 21, 2026-12-17) this seed reached 967 against hover's 525, 1.84×
    // (0 violations), and with P_1 = 100 in the recipe 1104.0 against 524.9, 2.10× (debug
    // build, 0 violations); the other seeds are not re-measured yet.
    let mut config = RunConfig::recipe(Budget::Quick);
    config.run.steps = 12_000;
    config.run.seed = 2;
    config.run.eval_episodes = 5;
    config.run.eval_every_steps = 0;
    config.run.checkpoint_every_episodes = 1_000;
    let out = std::env::temp_dir().join(format!("aris-recipe-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let env_config = config.env.clone();
    let outcome = train_to_end(Start::Fresh {
        config: Box::new(config),
        out_root: out.clone(),
    })
    .unwrap();
    let mut env = ArisEnv::with_role(env_config, EnvRole::Evaluate).unwrap();
    let seeds: Vec<u64> = (0..5).map(|i| EVAL_SEED_BASE + i).collect();
    let hover = evaluate(&mut env, &mut Hover, &seeds).unwrap().mean_sum_rate;
    let s = &outcome.summary;
    eprintln!(
        "recipe, 12K steps: sum-rate {:.1} (hover {hover:.1}, {:.2}×), {:.2} violations/episode",
        s.mean_sum_rate,
        s.mean_sum_rate / hover,
        s.mean_violations
    );
    assert!(
        s.mean_sum_rate >= 1.6 * hover,
        "the recipe's SAC-PER reached {:.1}, below 1.6 × hover ({:.1})",
        s.mean_sum_rate,
        1.6 * hover
    );
    assert!(s.mean_violations <= 1.0, "{} violations per episode", s.mean_violations);
    std::fs::remove_dir_all(&out).unwrap();
}
