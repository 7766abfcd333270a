//! Checkpoints of the second format (`sac.json`, `ddpg.json`: named-field header, burn's
//! optimizer records), written by the learners before the population code, resume exactly:
//! the committed fixtures `tests/fixtures/{sac-per,td3}-v2.ckpt` were saved after 300 steps on
//! the point task, and 200 more steps from them must end where the writers' own continuation
//! ended (the fingerprints in `tests/fixtures/v2-resume.txt`, written with the fixtures).
//! `ARIS_BLESS_GOLDEN=1` rewrites both (only for a deliberate change).

use aris_rl::*;
use std::ops::ControlFlow;
use std::path::PathBuf;

mod common;
use common::{Size, ddpg_of, fingerprint, sac_of, with_td3};

/// The fixtures' learners: 16×16, batch 16, a buffer of 400, 50 warm-up steps.
const TINY: Size = Size {
    width: 16,
    batch: 16,
    buffer: 400,
    starts: 50,
};

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

fn go(agent: &mut dyn Agent, steps: u64) {
    learn(agent, &mut PointTarget::new(5), steps, 5, &mut |_| {
        ControlFlow::Continue(())
    })
    .unwrap();
}

#[test]
fn second_format_checkpoints_resume_exactly() {
    let b = Backend::default_cpu();
    let bless = std::env::var_os("ARIS_BLESS_GOLDEN").is_some();
    let sac_path = fixtures().join("sac-per-v2.ckpt");
    let td3_path = fixtures().join("td3-v2.ckpt");
    if bless {
        let mut a = Sac::new(
            2,
            2,
            SacConfig {
                noise_correlation: 0.5,
                ..sac_of(TINY, 11)
            },
            b,
        )
        .unwrap();
        go(&mut a, 300);
        a.save(&sac_path).unwrap();
        let mut d = Ddpg::new(2, 2, with_td3(ddpg_of(TINY, 12), true), b).unwrap();
        go(&mut d, 300);
        d.save(&td3_path).unwrap();
    }
    let mut sac = Sac::load(&sac_path, b).unwrap();
    go(&mut sac, 200);
    let mut td3 = Ddpg::load(&td3_path, b).unwrap();
    go(&mut td3, 200);
    let got = format!(
        "sac-per-v2 {:016x}\ntd3-v2 {:016x}\n",
        fingerprint(&sac.parameters()),
        fingerprint(&td3.parameters())
    );
    let want = fixtures().join("v2-resume.txt");
    if bless {
        std::fs::write(&want, &got).unwrap();
        return;
    }
    assert_eq!(got, std::fs::read_to_string(want).unwrap());
}
