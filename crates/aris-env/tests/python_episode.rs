//! The episode the Python package's determinism test replays: the paper's environment, fading
//! seed 7, and the fixed action sequence `a[t][k] = ((7t + 3k) mod 9) / 4 - 1` (exact in f32
//! and f64). The rewards, bit for bit, are committed in
//! `crates/aris-py/tests/fixtures/paper_seed7_rewards.txt`, which `test_env.py` compares the
//! Python side with; this test keeps the file true to the Rust side. Regenerate it (after a
//! model change that bumps `MODEL_VERSION`) with `ARIS_WRITE_FIXTURES=1 cargo test -p
//! aris-env --test python_episode`.

use aris_env::{ArisEnv, EnvConfig};

/// The action entry k at slot t.
fn action(t: usize, k: usize) -> f32 {
    ((7 * t + 3 * k) % 9) as f32 / 4.0 - 1.0
}

#[test]
fn the_python_fixture_episode_matches_the_rust_env() {
    let mut env = ArisEnv::new(EnvConfig::default()).unwrap();
    env.reset(Some(7));
    let d = env.action_dim();
    let mut lines = vec![format!("# aris model version {}", aris_env::MODEL_VERSION)];
    for t in 0..env.episode_slots() {
        let a: Vec<f64> = (0..d).map(|k| f64::from(action(t, k))).collect();
        let s = env.step(&a).unwrap();
        lines.push(format!("{:016x}", s.reward.to_bits()));
    }
    let text = lines.join("\n") + "\n";
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../aris-py/tests/fixtures/paper_seed7_rewards.txt"
    );
    if std::env::var_os("ARIS_WRITE_FIXTURES").is_some() {
        std::fs::write(path, &text).unwrap();
    }
    let committed = std::fs::read_to_string(path).expect("the fixture is committed");
    assert_eq!(committed, text, "the Rust env no longer gives the committed episode");
}
