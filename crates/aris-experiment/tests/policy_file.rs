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

/// Evaluating a committed policy runs only its forward pass, and that gives the committed
/// number to the last bit on every kernel path: the paper-budget fig4a policies of SAC-PER
/// seed 1 (fixed phases) and of the hybrid (searched phases) seed 1, trained on an AVX-512
/// machine, on the 10 standard evaluation seeds against their rows of
/// `results/paper/fig4a/fig4a_seeds.csv`. (Their networks are 256×256; a batch-1 forward pass
/// through gemm's AVX2 or AVX-512 kernels gives the same bits, which this test shows on
/// whichever machine runs it.)
#[test]
fn committed_policies_evaluate_to_their_committed_numbers_bit_for_bit() {
    use aris_experiment::{AnyAgent, EVAL_SEED_BASE, evaluate_on_seeds, read_rows};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../results/paper/fig4a");
    let rows: Vec<SeedRow> = read_rows(&root.join("fig4a_seeds.csv")).unwrap();
    for series in ["SAC-PER", "SAC-PER / proposed + optimized phases"] {
        let row = rows.iter().find(|r| r.series == series && r.seed == 1).unwrap();
        let dir = root.join("policies").join(row.source.strip_prefix("runs/").unwrap());
        // As `cargo xtask eval` reads it: a file older than `mdp.phase_search` keeps the
        // search that trained it (issue 21's).
        let config = aris_experiment::read_run_config(&dir).unwrap();
        let mut agent =
            AnyAgent::load_policy(config.run.algo, &dir.join("policy.ckpt"), config.backend().unwrap()).unwrap();
        let seeds: Vec<u64> = (0..row.episodes as u64).map(|i| EVAL_SEED_BASE + i).collect();
        let e = evaluate_on_seeds(&mut agent, &config.env, &seeds).unwrap();
        assert_eq!(
            (e.mean_sum_rate.to_bits(), e.mean_energy_j.to_bits()),
            (row.mean_sum_rate.to_bits(), row.mean_energy_j.to_bits()),
            "{series}: {} against the committed {} on kernel path {}",
            e.mean_sum_rate,
            row.mean_sum_rate,
            aris_rl::kernel_path()
        );
    }
}
