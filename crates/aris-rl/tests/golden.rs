//! Training trajectories pinned bit for bit: each learner trains a few hundred steps on the
//! point task and on the ARIS recipe's environment, and the fingerprint of every parameter it
//! ends with (actor, critics, targets, temperature) must equal the one committed in
//! `tests/fixtures/golden.txt`.
//!
//! The fixture was written by the learners as they were before the population code (issue 20),
//! so this test is the proof that a single run is a population of one without a changed bit:
//! every run, figure and cached result trained before still reproduces. Set
//! `ARIS_BLESS_GOLDEN=1` to rewrite the fixture (only for a deliberate change, stated in the
//! commit).

use aris_rl::*;
use std::ops::ControlFlow;
use std::path::PathBuf;

mod common;
use common::{fingerprint, small_ddpg as ddpg, small_sac as sac};

fn fixture() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/golden.txt")
}

fn recipe_env() -> ArisTask {
    ArisTask::new(aris_env::ArisEnv::new(common::recipe_flight_env()).unwrap())
}

/// `(name, steps, fingerprint)` of every pinned run.
fn runs() -> Vec<(String, u64)> {
    let b = Backend::default_cpu();
    let per = ReplayKind::Prioritized(PerConfig::default());
    let mut out = Vec::new();
    let point = |agent: &mut dyn Agent, seed: u64| {
        learn(agent, &mut PointTarget::new(seed), 500, seed, &mut |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
    };
    let aris = |agent: &mut dyn Agent, seed: u64| {
        learn(agent, &mut recipe_env(), 400, seed, &mut |_| ControlFlow::Continue(())).unwrap();
    };
    for (name, replay, rho) in [
        ("sac-per", per, 0.0),
        ("sac", ReplayKind::Uniform, 0.0),
        ("sac-per-ar1", per, 0.9),
    ] {
        for seed in [1, 2] {
            let mut a = Sac::new(2, 2, sac(replay, rho, seed), b).unwrap();
            point(&mut a, seed);
            out.push((format!("point/{name}/{seed}"), fingerprint(&a.parameters())));
        }
    }
    for (name, td3) in [("ddpg", false), ("td3", true)] {
        for seed in [1, 2] {
            let mut a = Ddpg::new(2, 2, ddpg(td3, seed), b).unwrap();
            point(&mut a, seed);
            out.push((format!("point/{name}/{seed}"), fingerprint(&a.parameters())));
        }
    }
    let env = recipe_env();
    let (o, ad) = (env.observation_dim(), env.action_dim());
    let mut a = Sac::new(o, ad, sac(per, 0.0, 3), b).unwrap();
    aris(&mut a, 3);
    out.push(("aris/sac-per/3".into(), fingerprint(&a.parameters())));
    let mut a = Ddpg::new(o, ad, ddpg(false, 3), b).unwrap();
    aris(&mut a, 3);
    out.push(("aris/ddpg/3".into(), fingerprint(&a.parameters())));
    out
}

#[test]
fn learners_reproduce_their_pinned_trajectories_bit_for_bit() {
    let got: String = runs().iter().map(|(n, f)| format!("{n} {f:016x}\n")).collect();
    if std::env::var_os("ARIS_BLESS_GOLDEN").is_some() {
        std::fs::write(fixture(), &got).unwrap();
        return;
    }
    let want = std::fs::read_to_string(fixture()).unwrap();
    assert_eq!(
        got, want,
        "a learner no longer trains as it did when the fixture was written"
    );
}
