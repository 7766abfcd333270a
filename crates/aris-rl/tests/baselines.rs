//! DDPG and PPO reach a stated fraction of the best return on the point task.

use aris_rl::*;
use std::ops::ControlFlow;

mod common;
use common::{Size, assert_steers, ddpg_of, ppo_of};

/// The point task's off-policy learners: 64×64, batch 64, a buffer of 20 000, 200 warm-up steps.
const POINT: Size = Size {
    width: 64,
    batch: 64,
    buffer: 20_000,
    starts: 200,
};

/// DDPG's point-task settings; `td3` switches on TD3's three remedies.
fn point_ddpg(td3: bool) -> DdpgConfig {
    let config = DdpgConfig {
        lr_actor: 1e-3,
        lr_critic: 2e-3,
        gamma: 0.9,
        tau: 0.02,
        noise_std: 0.2,
        ..ddpg_of(POINT, 2)
    };
    common::with_td3(config, td3)
}

fn ddpg_steers_a_point(name: &str, cfg: DdpgConfig) {
    let mut agent = Ddpg::new(2, 2, cfg, Backend::default_cpu()).unwrap();
    assert_steers(name, &mut agent, 2, 3000, 11);
}

#[test]
fn ddpg_learns_to_steer_a_point() {
    ddpg_steers_a_point("DDPG", point_ddpg(false));
}

/// DDPG with all three TD3 switches on learns the same task in the same steps.
#[test]
fn td3_learns_to_steer_a_point() {
    ddpg_steers_a_point("TD3", point_ddpg(true));
}

/// A checkpoint of the first DDPG format (`ddpg`, committed as written before the TD3 switches
/// existed) loads with the paper's DDPG settings and the same parameters, bit for bit.
#[test]
fn ddpg_first_format_checkpoint_still_loads() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let agent = Ddpg::load(&dir.join("ddpg-v1.ckpt"), Backend::default_cpu()).unwrap();
    assert_eq!(agent.steps(), 20);
    let c = agent.config();
    assert_eq!(
        (c.hidden.as_slice(), c.batch_size, c.buffer_size, c.seed),
        (&[4][..], 8, 32, 5)
    );
    assert!(!c.twin_critics && c.target_noise_std == 0.0 && c.policy_delay == 1);
    let want: Vec<u32> = std::fs::read_to_string(dir.join("ddpg-v1.params"))
        .unwrap()
        .lines()
        .map(|l| u32::from_str_radix(l, 16).unwrap())
        .collect();
    let got: Vec<u32> = agent.parameters().iter().map(|x| x.to_bits()).collect();
    assert_eq!(got, want);
}

#[test]
fn ppo_learns_to_steer_a_point() {
    let cfg = PpoConfig {
        // 5e-4: seeds 3 to 6 score 0.93 to 0.99 here; at 1e-3 PPO oscillates (0.72 to 0.91).
        lr: 5e-4,
        gamma: 0.9,
        ..ppo_of(64, 500, 50, 10, 3)
    };
    let mut agent = Ppo::new(2, 2, cfg, Backend::default_cpu()).unwrap();
    assert_steers("PPO", &mut agent, 3, 20_000, 13);
}

fn resume_matches<A: Population>(
    make: &dyn Fn() -> A,
    save: &dyn Fn(&A, &std::path::Path),
    load: &dyn Fn(&std::path::Path) -> A,
    params: &dyn Fn(&A) -> Vec<f32>,
    name: &str,
) {
    let path = std::env::temp_dir().join(format!("aris-rl-{name}-{}.ckpt", std::process::id()));
    let go = |agent: &mut A, steps: u64| {
        learn(agent, &mut PointTarget::new(5), steps, 21, &mut |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
    };
    let mut straight = make();
    go(&mut straight, 700);
    let mut first = make();
    go(&mut first, 350);
    save(&first, &path);
    let mut resumed = load(&path);
    assert_eq!(resumed.steps(), 350);
    go(&mut resumed, 350);
    let (a, b) = (params(&straight), params(&resumed));
    assert!(
        a.len() == b.len() && a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
        "{name}: resumed run differs"
    );
    std::fs::remove_file(&path).ok();
}

/// [`resume_matches`] for a learner type with `new(2, 2, config, backend)`, `save`, `load` and
/// `parameters`.
macro_rules! resume_matches_of {
    ($learner:ident, $config:expr, $backend:expr, $name:expr) => {{
        let (config, backend) = ($config, $backend);
        resume_matches(
            &|| $learner::new(2, 2, config.clone(), backend).unwrap(),
            &|a, p| a.save(p).unwrap(),
            &|p| $learner::load(p, backend).unwrap(),
            &|a| a.parameters(),
            $name,
        )
    }};
}

#[test]
fn ddpg_and_ppo_resume_exactly() {
    let backend = Backend::default_cpu();
    let size = Size {
        width: 32,
        batch: 32,
        buffer: 5000,
        starts: 100,
    };
    let dcfg = ddpg_of(size, 8);
    resume_matches_of!(Ddpg, dcfg.clone(), backend, "ddpg");
    // TD3: the delay's counter and the target noise's draws are resumed too (350 steps leave
    // an odd number of updates).
    let tcfg = DdpgConfig {
        twin_critics: true,
        target_noise_std: 0.2,
        policy_delay: 2,
        preactivation_penalty: 0.1,
        learning_starts: 101,
        ..dcfg
    };
    resume_matches_of!(Ddpg, tcfg, backend, "td3");
    // 350 steps leave PPO mid-rollout (rollouts of 200): the rollout is saved too.
    resume_matches_of!(Ppo, ppo_of(32, 200, 50, 2, 9), backend, "ppo");
}
