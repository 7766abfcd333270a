//! DDPG and PPO reach a stated fraction of the best return on the point task.

use aris_rl::*;
use std::ops::ControlFlow;

mod common;
use common::point_score;

#[test]
fn ddpg_learns_to_steer_a_point() {
    let cfg = DdpgConfig {
        hidden: vec![64, 64],
        batch_size: 64,
        buffer_size: 20_000,
        learning_starts: 200,
        lr_actor: 1e-3,
        lr_critic: 2e-3,
        gamma: 0.9,
        tau: 0.02,
        noise_std: 0.2,
        seed: 2,
    };
    let mut agent = Ddpg::new(2, 2, cfg, Backend::default_cpu()).unwrap();
    learn(&mut agent, &mut PointTarget::new(2), 3000, 11, &mut |_| {
        ControlFlow::Continue(())
    })
    .unwrap();
    let score = point_score(&mut agent);
    eprintln!("DDPG: normalized score {score:.3} after 3000 steps");
    assert!(
        score >= 0.8,
        "DDPG: normalized score {score:.3} after 3000 steps (need 0.8)"
    );
}

#[test]
fn ppo_learns_to_steer_a_point() {
    let cfg = PpoConfig {
        hidden: vec![64, 64],
        n_steps: 500,
        batch_size: 50,
        n_epochs: 10,
        lr: 1e-3,
        gamma: 0.9,
        seed: 3,
        ..PpoConfig::default()
    };
    let mut agent = Ppo::new(2, 2, cfg, Backend::default_cpu()).unwrap();
    learn(&mut agent, &mut PointTarget::new(3), 20_000, 13, &mut |_| {
        ControlFlow::Continue(())
    })
    .unwrap();
    let score = point_score(&mut agent);
    eprintln!("PPO: normalized score {score:.3} after 20000 steps");
    assert!(
        score >= 0.8,
        "PPO: normalized score {score:.3} after 20000 steps (need 0.8)"
    );
}
