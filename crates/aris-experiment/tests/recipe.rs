//! The learning test of the aris recipe (`configs/aris.toml`): short SAC-PER runs of three seeds
//! on the paper scenario must fly well beyond hovering, on average. It fails if the recipe regresses towards the paper's
//! MDP, which at the same budget learns "don't move".

use aris_env::references::{Hover, evaluate};
use aris_env::{ArisEnv, EnvRole};
use aris_experiment::{Budget, EVAL_SEED_BASE, RunConfig, Start, train_many};
use std::sync::atomic::AtomicBool;

#[test]
fn recipe_sac_per_flies_far_beyond_hover_in_12k_steps() {
    // Measured in release on 2026-12-21 (5 evaluation episodes, seeds EVAL_SEED_BASE + i, hover
    // 524.9), training seeds 1 to 5 at this budget as one population, the recipe as it is
    // (SAC-PER's tuned hyperparameters, configs/tuned.toml; the region penalty P_1 + 2 R̄[l]; the
    // fused update): 1167.2, 1327.0, 1203.7, 1215.9, 1288.2 (2.22× to 2.53×), the mean of seeds
    // 1 to 3 1232.6 (2.35×; results/ablation/issue34/ci-12k_seeds.csv). With P_1 = 100 and the
    // tuned values seeds 1 to 3 gave 2.05×, with the spec values (2026-12-18) 1.84×, and one seed
    // in five fell below 1.6× then. The paper's MDP reaches 785 ± 43 (1.50×) even at 30K steps
    // (docs/rl.md), so a mean below 1.6× fails if the recipe regresses towards it.
    let seeds = [1u64, 2, 3];
    let out = std::env::temp_dir().join(format!("aris-recipe-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let mut base = RunConfig::recipe(Budget::Quick);
    base.run.steps = 12_000;
    base.run.eval_episodes = 5;
    base.run.eval_every_steps = 0;
    base.run.checkpoint_every_episodes = 1_000;
    let starts: Vec<Start> = seeds
        .iter()
        .map(|&seed| {
            let mut config = base.clone();
            config.run.seed = seed;
            Start::Fresh {
                config: Box::new(config),
                out_root: out.clone(),
            }
        })
        .collect();
    let outcomes = train_many(starts, &AtomicBool::new(false), &mut |_, _| {}).unwrap();
    let mut env = ArisEnv::with_role(base.env, EnvRole::Evaluate).unwrap();
    let eval_seeds: Vec<u64> = (0..5).map(|i| EVAL_SEED_BASE + i).collect();
    let hover = evaluate(&mut env, &mut Hover, &eval_seeds).unwrap().mean_sum_rate;
    let rates: Vec<f64> = outcomes.iter().map(|o| o.summary.mean_sum_rate).collect();
    let mean = rates.iter().sum::<f64>() / rates.len() as f64;
    eprintln!(
        "recipe, 12K steps, seeds {seeds:?}: sum-rates {rates:.1?}, mean {mean:.1} (hover {hover:.1}, {:.2}×)",
        mean / hover
    );
    assert!(
        mean >= 1.6 * hover,
        "the recipe's SAC-PER reached {mean:.1} over seeds {seeds:?} ({rates:.1?}), below 1.6 × hover ({:.1})",
        1.6 * hover
    );
    for o in &outcomes {
        let v = o.summary.mean_violations;
        assert!(v <= 1.0, "{v} violations per episode");
    }
    std::fs::remove_dir_all(&out).unwrap();
}
