//! A policy directory (`cargo xtask eval RUN --export-policy DIR`: the run's config.toml and
//! its actor alone) evaluates exactly as the run it came from, at a fraction of the
//! checkpoint's size, for every learner.

use aris_env::references::CemOptions;
use aris_experiment::figures::{FigureId, export_policies, policies_dir};
use aris_experiment::{Algo, Budget, RunConfig, SeedRow, Start, evaluate_run, export_policy, train_to_end};

#[test]
fn a_policy_directory_evaluates_as_its_run() {
    let root = std::env::temp_dir().join(format!("aris-policy-file-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let cem = CemOptions {
        iterations: 1,
        population: 4,
        elites: 2,
        ..CemOptions::default()
    };
    let mut seeds = Vec::new();
    for algo in [Algo::SacPer, Algo::Ddpg, Algo::Ppo] {
        let mut config = RunConfig::recipe(Budget::Smoke);
        config.run.algo = algo;
        config.run.steps = 600;
        let run_dir = root.join("runs").join(algo.name());
        seeds.push(SeedRow {
            source: format!("runs/{}", algo.name()),
            ..Default::default()
        });
        train_to_end(Start::At {
            config: Box::new(config),
            run_dir: run_dir.clone(),
        })
        .unwrap();
        let out = root.join(format!("{}-policy", algo.name()));
        let file = export_policy(&run_dir, &out, false).unwrap();
        let run = evaluate_run(&run_dir, Some(2), &cem, false, None).unwrap();
        let policy = evaluate_run(&out, Some(2), &cem, false, None).unwrap();
        assert_eq!(
            run.policy.evaluation, policy.policy.evaluation,
            "{algo:?}: the policy file acts as the run's best checkpoint"
        );
        assert!(policy.policy.name.contains("policy file"), "{}", policy.policy.name);
        let (p, c) = (
            std::fs::metadata(&file).unwrap().len(),
            std::fs::metadata(run_dir.join("best.ckpt")).unwrap().len(),
        );
        assert!(5 * p < c, "{algo:?}: policy {p} B against checkpoint {c} B");
        if algo == Algo::Ppo {
            // PPO's policy files were whole checkpoints before: such a directory still evaluates.
            let old = root.join("ppo-policy-as-checkpoint");
            std::fs::create_dir_all(&old).unwrap();
            std::fs::copy(run_dir.join("config.toml"), old.join("config.toml")).unwrap();
            std::fs::copy(run_dir.join("best.ckpt"), old.join("policy.ckpt")).unwrap();
            let from_old = evaluate_run(&old, Some(2), &cem, false, None).unwrap();
            assert_eq!(from_old.policy.evaluation, run.policy.evaluation);
        }
    }
    // A paper-budget figure commits its seeds' policies under policies/{key}, rewritten whole.
    let dir = policies_dir(&root, FigureId::Fig4a);
    std::fs::create_dir_all(dir.join("stale")).unwrap();
    export_policies(&root, FigureId::Fig4a, &seeds).unwrap();
    assert!(!dir.join("stale").exists(), "an earlier build's policy does not stay");
    for algo in [Algo::SacPer, Algo::Ddpg, Algo::Ppo] {
        let exported = std::fs::read(dir.join(algo.name()).join("policy.ckpt")).unwrap();
        let direct = std::fs::read(root.join(format!("{}-policy", algo.name())).join("policy.ckpt")).unwrap();
        assert!(
            exported == direct,
            "{algo:?}: the figure's policy is the run's export, byte for byte"
        );
    }
    std::fs::remove_dir_all(&root).unwrap();
}
