//! Checkpoints of every learner: files of the positional formats (committed under
//! `tests/fixtures`, written by this crate before checkpoints stored their configuration by
//! name) still load with their settings and parameters bit for bit, and the named-field format
//! round-trips them.

use aris_rl::*;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

fn params(name: &str) -> Vec<u32> {
    std::fs::read_to_string(fixture(name))
        .unwrap()
        .lines()
        .map(|l| u32::from_str_radix(l, 16).unwrap())
        .collect()
}

fn bits(p: &[f32]) -> Vec<u32> {
    p.iter().map(|x| x.to_bits()).collect()
}

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("aris-ckpt-{name}-{}.ckpt", std::process::id()))
}

#[test]
fn sac_per_positional_checkpoint_loads_and_round_trips_by_name() {
    let agent = Sac::load(&fixture("sac-per-v1.ckpt"), Backend::default_cpu()).unwrap();
    assert_eq!((agent.steps(), agent.obs_dim(), agent.act_dim()), (20, 2, 2));
    let c = agent.config().clone();
    assert_eq!(
        (c.hidden.as_slice(), c.batch_size, c.buffer_size, c.seed),
        (&[4][..], 8, 32, 5)
    );
    assert!(matches!(c.replay, ReplayKind::Prioritized(_)), "{:?}", c.replay);
    assert_eq!(bits(&agent.parameters()), params("sac-per-v1.params"));
    let path = temp("sac");
    agent.save(&path).unwrap();
    let again = Sac::load(&path, Backend::default_cpu()).unwrap();
    assert_eq!(again.config(), &c);
    assert_eq!(again.steps(), 20);
    assert_eq!(bits(&again.parameters()), params("sac-per-v1.params"));
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn ppo_positional_checkpoint_loads_and_round_trips_by_name() {
    let agent = Ppo::load(&fixture("ppo-v1.ckpt"), Backend::default_cpu()).unwrap();
    assert_eq!((agent.steps(), agent.obs_dim(), agent.act_dim()), (20, 2, 2));
    assert_eq!(bits(&agent.parameters()), params("ppo-v1.params"));
    let path = temp("ppo");
    agent.save(&path).unwrap();
    let again = Ppo::load(&path, Backend::default_cpu()).unwrap();
    assert_eq!((again.steps(), again.episodes()), (agent.steps(), agent.episodes()));
    assert_eq!(bits(&again.parameters()), params("ppo-v1.params"));
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn td3_positional_checkpoint_loads_and_round_trips_by_name() {
    let agent = Ddpg::load(&fixture("td3-v1.ckpt"), Backend::default_cpu()).unwrap();
    let c = agent.config().clone();
    assert!(c.twin_critics && c.policy_delay == 2 && c.target_noise_std == 0.2);
    assert_eq!((c.preactivation_penalty, c.seed), (3.0, 5));
    assert_eq!(bits(&agent.parameters()), params("td3-v1.params"));
    let path = temp("td3");
    agent.save(&path).unwrap();
    let again = Ddpg::load(&path, Backend::default_cpu()).unwrap();
    assert_eq!(again.config(), &c);
    assert_eq!(bits(&again.parameters()), params("td3-v1.params"));
    // The header is JSON with named fields, readable by eye.
    let bytes = std::fs::read(&path).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    assert!(text.contains("\"preactivation_penalty\":3.0") && text.contains("\"twin_critics\":true"));
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn any_agent_dispatches_on_the_algorithm() {
    let a = AnyAgent::load(Algo::SacPer, &fixture("sac-per-v1.ckpt"), Backend::default_cpu()).unwrap();
    assert_eq!(a.steps(), 20);
    let err = AnyAgent::load(Algo::Ppo, &fixture("sac-per-v1.ckpt"), Backend::default_cpu())
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("not a PPO checkpoint"), "{err}");
}
