//! Training trajectories pinned bit for bit: each learner trains a few hundred steps on the
//! point task and on the ARIS recipe's environment, and the fingerprint of every parameter it
//! ends with (actor, critics, targets, temperature) must equal the one committed for this
//! machine's kernel path, `tests/fixtures/golden.{path}.txt` (`aris_rl::kernel_path()`: gemm's
//! AVX-512 and AVX2 kernels sum in other orders, so each path has its own bits).
//!
//! The x86-64-v4 fixture was written by the learners as they were before the population code
//! (issue 20), so this test is the proof that a single run is a population of one without a
//! changed bit: every run, figure and cached result trained before still reproduces. On a path
//! without a fixture the test says so and checks what holds on every path: the same runs,
//! trained twice in one process, end with the same bits. `ARIS_GOLDEN_KERNEL_PATH=NAME`
//! compares with another path's fixture (a name without one runs the fallback), and
//! `ARIS_BLESS_GOLDEN=1` writes this path's fixture (only for a new path, or a deliberate change
//! stated in the commit).

use aris_rl::*;
use std::ops::ControlFlow;

mod common;
use common::{
    Golden, check_everywhere, fingerprint, fixture_kernel_path, fixture_paths, golden_or_twice, small_ddpg as ddpg,
    small_sac as sac,
};

fn recipe_env() -> ArisTask {
    ArisTask::new(aris_env::ArisEnv::new(common::recipe_flight_env()).unwrap())
}

/// `(name, fingerprint)` of every pinned run of the autodiff path (`update = autodiff`).
fn runs() -> Vec<(String, u64)> {
    let b = Backend::default_cpu();
    let per = ReplayKind::Prioritized(PerConfig::default());
    let mut out = Vec::new();
    let point = |agent: &mut dyn Population, seed: u64| {
        learn(agent, &mut PointTarget::new(seed), 500, seed, &mut |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
    };
    let aris = |agent: &mut dyn Population, seed: u64| {
        learn(agent, &mut recipe_env(), 400, seed, &mut |_| ControlFlow::Continue(())).unwrap();
    };
    for (name, replay, rho) in [
        ("sac-per", per, 0.0),
        ("sac", ReplayKind::Uniform, 0.0),
        ("sac-per-ar1", per, 0.9),
    ] {
        for seed in [1, 2] {
            let mut a = Sac::new(2, 2, autodiff(sac(replay, rho, seed)), b).unwrap();
            point(&mut a, seed);
            out.push((format!("point/{name}/{seed}"), fingerprint(&a.parameters())));
        }
    }
    for (name, td3) in [("ddpg", false), ("td3", true)] {
        for seed in [1, 2] {
            let config = DdpgConfig {
                update: UpdatePath::Autodiff,
                ..ddpg(td3, seed)
            };
            let mut a = Ddpg::new(2, 2, config, b).unwrap();
            point(&mut a, seed);
            out.push((format!("point/{name}/{seed}"), fingerprint(&a.parameters())));
        }
    }
    let env = recipe_env();
    let (o, ad) = (env.observation_dim(), env.action_dim());
    let mut a = Sac::new(o, ad, autodiff(sac(per, 0.0, 3)), b).unwrap();
    aris(&mut a, 3);
    out.push(("aris/sac-per/3".into(), fingerprint(&a.parameters())));
    let config = DdpgConfig {
        update: UpdatePath::Autodiff,
        ..ddpg(false, 3)
    };
    let mut a = Ddpg::new(o, ad, config, b).unwrap();
    aris(&mut a, 3);
    out.push(("aris/ddpg/3".into(), fingerprint(&a.parameters())));
    out
}

/// A configuration on the autodiff path.
fn autodiff(config: SacConfig) -> SacConfig {
    SacConfig {
        update: UpdatePath::Autodiff,
        ..config
    }
}

/// `(name, fingerprint)` of the pinned runs of the fused path (SAC and DDPG). Its sums do not depend on the
/// kernel path (aris-mlp), so one fixture serves every machine: `golden.fused.txt`.
fn fused_runs() -> Vec<(String, u64)> {
    let b = Backend::default_cpu();
    let per = ReplayKind::Prioritized(PerConfig::default());
    let mut out = Vec::new();
    for (name, replay, rho) in [
        ("sac-per", per, 0.0),
        ("sac", ReplayKind::Uniform, 0.0),
        ("sac-per-ar1", per, 0.9),
    ] {
        let seed = 1;
        let mut a = Sac::new(2, 2, sac(replay, rho, seed), b).unwrap();
        assert_eq!(a.config().update, UpdatePath::Fused);
        learn(&mut a, &mut PointTarget::new(seed), 500, seed, &mut |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
        out.push((format!("point/{name}/{seed}"), fingerprint(&a.parameters())));
    }
    for (name, td3) in [("ddpg", false), ("td3", true)] {
        let seed = 1;
        let mut a = Ddpg::new(2, 2, ddpg(td3, seed), b).unwrap();
        assert_eq!(a.config().update, UpdatePath::Fused);
        learn(&mut a, &mut PointTarget::new(seed), 500, seed, &mut |_| {
            ControlFlow::Continue(())
        })
        .unwrap();
        out.push((format!("point/{name}/{seed}"), fingerprint(&a.parameters())));
    }
    let env = recipe_env();
    let (o, ad) = (env.observation_dim(), env.action_dim());
    let mut a = Sac::new(o, ad, sac(per, 0.0, 3), b).unwrap();
    learn(&mut a, &mut recipe_env(), 400, 3, &mut |_| ControlFlow::Continue(())).unwrap();
    out.push(("aris/sac-per/3".into(), fingerprint(&a.parameters())));
    let mut a = Ddpg::new(o, ad, ddpg(false, 3), b).unwrap();
    learn(&mut a, &mut recipe_env(), 400, 3, &mut |_| ControlFlow::Continue(())).unwrap();
    out.push(("aris/ddpg/3".into(), fingerprint(&a.parameters())));
    out
}

/// The fused path's runs end with the bits of `tests/fixtures/golden.fused.txt` on every
/// machine.
#[test]
fn the_fused_path_reproduces_its_pinned_trajectories_on_every_kernel_path() {
    let found = golden_or_twice("golden", "fused", || lines(&fused_runs()));
    assert_ne!(found, Golden::NoFixture, "tests/fixtures/golden.fused.txt is missing");
}

fn lines(runs: &[(String, u64)]) -> String {
    runs.iter().map(|(n, f)| format!("{n} {f:016x}\n")).collect()
}

/// The golden test against the fixture of `path`: the comparison where it exists, the fallback
/// otherwise. Returns which it was.
fn golden_for(path: &str) -> Golden {
    golden_or_twice("golden", path, || lines(&runs()))
}

#[test]
fn learners_reproduce_their_pinned_trajectories_bit_for_bit() {
    let path = fixture_kernel_path();
    let found = golden_for(&path);
    eprintln!("kernel path {path}: {found:?}");
}

/// The fallback is run, not only written: on a path no fixture exists for (as
/// `ARIS_GOLDEN_KERNEL_PATH` makes it on any machine), it compares two trainings.
#[test]
fn a_path_without_a_fixture_checks_what_holds_everywhere() {
    if std::env::var_os("ARIS_BLESS_GOLDEN").is_some() {
        return;
    }
    assert_eq!(golden_for("no-such-path"), Golden::NoFixture);
}

/// The fallback's comparison can fail: one changed bit in a fingerprint is caught.
#[test]
#[should_panic(expected = "ended with other bits")]
fn the_fallback_catches_a_changed_bit() {
    let first = "point/sac/1 d2f489bea69e63e9\n";
    check_everywhere(first, "point/sac/1 d2f489bea69e63e8\n");
}

/// Both kinds of x86-64 machine this project runs on have their fixture, each with the header
/// that names its path.
#[test]
fn fixtures_exist_for_both_x86_paths() {
    for stem in ["golden", "v2-resume"] {
        let paths = fixture_paths(stem);
        for want in [aris_rl::kernels::X86_64_V3, aris_rl::kernels::X86_64_V4] {
            assert!(
                paths.iter().any(|p| p == want),
                "no {stem} fixture for {want}: {paths:?}"
            );
        }
    }
}
