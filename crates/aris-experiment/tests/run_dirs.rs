//! A run directory is claimed by its configuration: `Start::At` resumes the run there when the
//! configuration is the same run (the sections of learners it does not train may differ, as
//! the figures' cache keys ignore them) and refuses one that is not.

use aris_experiment::{Budget, RunConfig, Start, train_to_end};

/// The quick recipe for runs of a few episodes: one evaluation episode, no periodic
/// evaluations, a checkpoint every episode.
fn short_runs() -> RunConfig {
    let mut config = RunConfig::recipe(Budget::Quick);
    config.run.eval_episodes = 1;
    config.run.eval_every_steps = 0;
    config.run.checkpoint_every_episodes = 1;
    config
}

#[test]
fn a_run_directory_resumes_the_same_run_and_refuses_another() {
    let mut config = short_runs();
    config.run.steps = 120;
    let dir = std::env::temp_dir().join(format!("aris-run-dirs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let at = |c: &RunConfig| {
        train_to_end(Start::At {
            config: Box::new(c.clone()),
            run_dir: dir.clone(),
        })
    };
    at(&config).unwrap();
    // The same SAC-PER run with other DDPG and PPO settings: resumed (nothing left to train).
    let mut other_learners = config.clone();
    other_learners.ddpg.preactivation_penalty += 1.0;
    other_learners.ppo.lr *= 2.0;
    let resumed = at(&other_learners).unwrap();
    assert_eq!(resumed.summary.steps, 120);
    // Its speed is over all sittings, not the empty last one.
    assert!(resumed.summary.steps_per_s > 0.0, "{}", resumed.summary.steps_per_s);
    // A setting SAC-PER reads: another run.
    let mut other_run = config.clone();
    other_run.sac.lr_actor *= 2.0;
    let e = at(&other_run).unwrap_err().to_string();
    assert!(e.contains("holds a run of another configuration"), "{e}");
    // Resuming with a new total rewrites config.toml and keeps its model version line.
    let longer = train_to_end(Start::Resume {
        run_dir: dir.clone(),
        steps: Some(180),
    })
    .unwrap();
    assert_eq!(longer.summary.steps, 180);
    // Every sitting names the kernel path it trained on: this machine's, and after a sitting on
    // another path (as a summary written there records it) both, in the order they ran.
    let here = aris_rl::kernel_path();
    assert_eq!(longer.summary.kernel_path, here);
    let summary = dir.join("summary.json");
    let text = std::fs::read_to_string(&summary).unwrap();
    let there = text.replace(
        &format!("\"kernel_path\": \"{here}\""),
        "\"kernel_path\": \"elsewhere\"",
    );
    assert_ne!(text, there, "summary.json names the kernel path");
    std::fs::write(&summary, there).unwrap();
    let mixed = train_to_end(Start::Resume {
        run_dir: dir.clone(),
        steps: Some(240),
    })
    .unwrap();
    assert_eq!(mixed.summary.kernel_path, format!("elsewhere+{here}"));
    // A summary written before runs recorded the path reads as `unrecorded`.
    let mut json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    json.as_object_mut().unwrap().remove("kernel_path");
    let old = json.to_string();
    std::fs::write(&summary, &old).unwrap();
    assert_eq!(
        aris_experiment::read_summary(&summary).unwrap().kernel_path,
        "unrecorded",
        "{old}"
    );
    // A run of another model version (the physics or the MDP changed since) is not continued.
    let cfg = dir.join("config.toml");
    let text = std::fs::read_to_string(&cfg).unwrap();
    let first = text.lines().next().unwrap();
    assert_eq!(first, format!("# aris model version {}", aris_env::MODEL_VERSION));
    std::fs::write(&cfg, text.replacen(first, "# aris model version 999", 1)).unwrap();
    let e = at(&config).unwrap_err().to_string();
    assert!(e.contains("was trained by model version 999"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The region multiplier is state of the training environment, not of the agent: a resumed run
/// takes it from its metrics file's last episode and goes on as the run would have.
#[test]
fn a_resumed_run_goes_on_from_its_region_multiplier() {
    let mut config = short_runs();
    config.env.reward.region_multiplier = true;
    config.env.reward.multiplier_initial = 10.0;
    config.env.reward.multiplier_lr = 0.5;
    // Start at the east wall: the first flights leave the region.
    config.env.scenario.start_positions_m[0] = [149.0, 75.0];
    let root = std::env::temp_dir().join(format!("aris-multiplier-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let lambdas = |dir: &std::path::Path| -> Vec<f64> {
        aris_experiment::read_metrics(&dir.join("metrics.csv"))
            .unwrap()
            .iter()
            .map(|r| r.region_multiplier)
            .collect()
    };
    let mut whole = config.clone();
    whole.run.steps = 300;
    let (a, b) = (root.join("whole"), root.join("resumed"));
    train_to_end(Start::At {
        config: Box::new(whole),
        run_dir: a.clone(),
    })
    .unwrap();
    let mut first = config.clone();
    first.run.steps = 120;
    train_to_end(Start::At {
        config: Box::new(first),
        run_dir: b.clone(),
    })
    .unwrap();
    train_to_end(Start::Resume {
        run_dir: b.clone(),
        steps: Some(300),
    })
    .unwrap();
    let (whole, resumed) = (lambdas(&a), lambdas(&b));
    assert_eq!(whole.len(), 5);
    assert!(whole.iter().all(|l| l.is_finite() && *l >= 0.0), "{whole:?}");
    assert!(whole.windows(2).any(|w| w[0] != w[1]), "λ moves: {whole:?}");
    assert_eq!(whole, resumed);
    std::fs::remove_dir_all(&root).unwrap();
}
