//! SAC and SAC-PER: learning on a task with a known best return, on the ARIS environment,
//! exact resume from a checkpoint, and the NaN guard.

use aris_rl::*;
use std::ops::ControlFlow;

fn small(replay: ReplayKind, seed: u64) -> SacConfig {
    SacConfig {
        hidden: vec![64, 64],
        batch_size: 64,
        buffer_size: 20_000,
        learning_starts: 200,
        lr_actor: 3e-3,
        lr_critic: 3e-3,
        lr_alpha: 3e-3,
        gamma: 0.9,
        tau: 0.02,
        replay,
        seed,
        ..SacConfig::default()
    }
}

mod common;
use common::{Altered, assert_steers};

#[test]
fn sac_and_sac_per_learn_to_steer_a_point() {
    for replay in [ReplayKind::Uniform, ReplayKind::Prioritized(PerConfig::default())] {
        let mut agent = Sac::new(2, 2, small(replay, 1), Backend::default_cpu()).unwrap();
        assert_steers(&format!("{replay:?}"), &mut agent, 1, 3000, 5);
    }
}

#[test]
fn resume_from_a_checkpoint_equals_training_straight() {
    resume_equals_straight(0.0);
}

#[test]
fn resume_with_correlated_noise_equals_training_straight() {
    // The AR(1) noise state and its correlation travel in the checkpoint.
    resume_equals_straight(0.9);
}

fn resume_equals_straight(noise_correlation: f64) {
    let dir = std::env::temp_dir().join(format!("aris-rl-resume-{}-{noise_correlation}", std::process::id()));
    let path = dir.join("sac.ckpt");
    let cfg = SacConfig {
        noise_correlation,
        ..small(ReplayKind::Prioritized(PerConfig::default()), 3)
    };
    let backend = Backend::default_cpu();
    let go = |agent: &mut Sac, steps: u64| {
        let mut env = PointTarget::new(99);
        learn(agent, &mut env, steps, 7, &mut |_| ControlFlow::Continue(())).unwrap();
    };
    let mut straight = Sac::new(2, 2, cfg.clone(), backend).unwrap();
    go(&mut straight, 600);
    let mut first = Sac::new(2, 2, cfg, backend).unwrap();
    go(&mut first, 300);
    first.save(&path).unwrap();
    drop(first);
    let mut resumed = Sac::load(&path, backend).unwrap();
    assert_eq!(resumed.steps(), 300);
    assert_eq!(resumed.config().noise_correlation, noise_correlation);
    go(&mut resumed, 300);
    assert_eq!(resumed.updates(), straight.updates());
    let (a, b) = (straight.parameters(), resumed.parameters());
    assert_eq!(a.len(), b.len());
    let same = a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits());
    assert!(same, "resumed parameters differ from the straight run");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_nan_loss_stops_training_with_a_clear_error() {
    let mut agent = Sac::new(2, 2, small(ReplayKind::Uniform, 4), Backend::default_cpu()).unwrap();
    // A task whose rewards turn NaN after 400 steps.
    let mut env = Altered::new(1, 0, |steps, s: &mut StepOutcome| {
        if steps > 400 {
            s.reward = f64::NAN;
        }
    });
    let err = learn(&mut agent, &mut env, 5000, 1, &mut |_| ControlFlow::Continue(())).unwrap_err();
    assert!(
        matches!(
            err,
            RlError::NonFinite {
                what: "train/critic_loss",
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("training stopped"));
    assert!(
        agent.parameters().iter().all(|x| x.is_finite()),
        "no NaN reached the networks"
    );
}

#[test]
fn bad_hyperparameters_are_named() {
    let refused = |c: SacConfig| Sac::new(2, 2, c, Backend::default_cpu()).unwrap_err().to_string();
    let gamma = SacConfig {
        gamma: 1.5,
        ..SacConfig::default()
    };
    assert_eq!(refused(gamma), "`gamma` (1.5) must lie in [0, 1]");
    let batch = SacConfig {
        batch_size: 0,
        ..SacConfig::default()
    };
    assert_eq!(refused(batch), "`batch_size` (0) must be at least 1");
}

#[test]
fn short_sac_per_run_beats_random_on_the_aris_env() {
    use aris_env::{ArisEnv, EnvConfig};
    let make = || ArisTask::new(ArisEnv::new(EnvConfig::default()).unwrap());
    // The random policy's mean sum-rate over 5 episodes.
    let mut env = make();
    let mut random = Sac::new(
        11,
        7,
        SacConfig {
            learning_starts: u64::MAX,
            ..small(ReplayKind::Uniform, 9)
        },
        Backend::default_cpu(),
    )
    .unwrap();
    let mut obs = vec![0.0f32; 11];
    let mut a = vec![0.0f32; 7];
    let mut random_rate = 0.0;
    for e in 0..5 {
        env.reset(Some(500 + e), &mut obs);
        loop {
            random.act(&obs, false, &mut a).unwrap();
            let s = env.step(&a, &mut obs).unwrap();
            if s.truncated {
                break;
            }
        }
        random_rate += env.episode_info().sum_rate;
    }
    random_rate /= 5.0;
    let cfg = SacConfig {
        learning_starts: 600,
        gamma: 0.95,
        ..small(ReplayKind::Prioritized(PerConfig::default()), 9)
    };
    let mut agent = Sac::new(11, 7, cfg, Backend::default_cpu()).unwrap();
    let mut env = make();
    learn(&mut agent, &mut env, 6000, 1, &mut |_| ControlFlow::Continue(())).unwrap();
    let eval = evaluate(&mut agent, &mut make(), 5, 500).unwrap();
    let mean_sum_rate = eval.infos.iter().map(|i| i.sum_rate).sum::<f64>() / eval.infos.len() as f64;
    eprintln!("SAC-PER {mean_sum_rate:.1} vs random {random_rate:.1}");
    assert!(
        mean_sum_rate > random_rate,
        "SAC-PER after 6000 steps: {mean_sum_rate:.1} vs random {random_rate:.1}"
    );
}
