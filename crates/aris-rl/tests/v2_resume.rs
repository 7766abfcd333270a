//! Checkpoints of the second format (`sac.json`, `ddpg.json`: named-field header, burn's
//! optimizer records), written by the learners before the population code, resume exactly:
//! the committed fixtures `tests/fixtures/{sac-per,td3}-v2.ckpt` were saved after 300 steps on
//! the point task (16×16, batch 16, a buffer of 400, 50 warm-up steps; SAC-PER with AR(1)
//! noise 0.5, seed 11, and TD3, seed 12), and 200 more steps from them must end where the
//! writers' own continuation ended on this machine's kernel path
//! (`tests/fixtures/v2-resume.{path}.txt`; see tests/golden.rs for the paths and the
//! fallback). `ARIS_BLESS_GOLDEN=1` writes this path's fingerprints; the checkpoints
//! themselves are of a format this code no longer writes, and are never rewritten.

use aris_rl::*;
use std::ops::ControlFlow;
use std::path::PathBuf;

mod common;
use common::{Golden, fingerprint, fixture_kernel_path, golden_or_twice};

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

fn go(agent: &mut dyn Population, steps: u64) {
    learn(agent, &mut PointTarget::new(5), steps, 5, &mut |_| {
        ControlFlow::Continue(())
    })
    .unwrap();
}

/// Both fixtures loaded and trained 200 steps on: their fingerprints, one line each.
fn resumed() -> String {
    let b = Backend::default_cpu();
    let mut sac = Sac::load(&fixtures().join("sac-per-v2.ckpt"), b).unwrap();
    go(&mut sac, 200);
    let mut td3 = Ddpg::load(&fixtures().join("td3-v2.ckpt"), b).unwrap();
    go(&mut td3, 200);
    assert_eq!((sac.steps(), td3.steps()), (500, 500), "each fixture holds 300 steps");
    format!(
        "sac-per-v2 {:016x}\ntd3-v2 {:016x}\n",
        fingerprint(&sac.parameters()),
        fingerprint(&td3.parameters())
    )
}

fn resume_for(path: &str) -> Golden {
    golden_or_twice("v2-resume", path, resumed)
}

#[test]
fn second_format_checkpoints_resume_exactly() {
    let path = fixture_kernel_path();
    let found = resume_for(&path);
    eprintln!("kernel path {path}: {found:?}");
}

#[test]
fn a_path_without_a_fixture_resumes_alike_twice() {
    if std::env::var_os("ARIS_BLESS_GOLDEN").is_some() {
        return;
    }
    assert_eq!(resume_for("no-such-path"), Golden::NoFixture);
}
