//! Corrupted checkpoints: a file changed after it was written is refused with a named error
//! (the trailing checksum), never loaded; and the readers behind the checksum, fed mutated
//! files whose checksum was made to match again (a crafted file), give an error, never a
//! panic, and never allocate more than the file justifies.

use aris_rl::*;
use proptest::prelude::*;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

mod common;

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("aris-corrupt-{name}-{}.ckpt", std::process::id()))
}

/// A SAC-PER, a DDPG and a PPO checkpoint of small agents after a few hundred steps.
fn checkpoints() -> &'static [(Algo, Vec<u8>)] {
    static FILES: std::sync::OnceLock<Vec<(Algo, Vec<u8>)>> = std::sync::OnceLock::new();
    FILES.get_or_init(|| {
        let backend = Backend::default_cpu();
        let mut out = Vec::new();
        let go = |agent: &mut dyn Population| {
            let mut env = PointTarget::new(5);
            learn(agent, &mut env, 160, 3, &mut |_| ControlFlow::Continue(())).unwrap();
        };
        let path = temp("source");
        let mut sac = Sac::new(
            2,
            2,
            common::small_sac(ReplayKind::Prioritized(PerConfig::default()), 0.0, 1),
            backend,
        )
        .unwrap();
        go(&mut sac);
        sac.save(&path).unwrap();
        out.push((Algo::SacPer, std::fs::read(&path).unwrap()));
        let mut ddpg = Ddpg::new(2, 2, common::small_ddpg(true, 2), backend).unwrap();
        go(&mut ddpg);
        ddpg.save(&path).unwrap();
        out.push((Algo::Ddpg, std::fs::read(&path).unwrap()));
        let mut ppo = Ppo::new(2, 2, common::ppo_of(8, 64, 16, 2, 3), backend).unwrap();
        go(&mut ppo);
        ppo.save(&path).unwrap();
        out.push((Algo::Ppo, std::fs::read(&path).unwrap()));
        std::fs::remove_file(&path).unwrap();
        out
    })
}

fn load(algo: Algo, bytes: &[u8], path: &Path) -> Result<AnyAgent, RlError> {
    std::fs::write(path, bytes).unwrap();
    AnyAgent::load(algo, path, Backend::default_cpu())
}

/// `bytes` with its trailing checksum made to match its (changed) contents again.
fn resigned(mut bytes: Vec<u8>) -> Vec<u8> {
    let body = bytes.len() - 8;
    let sum = xxhash_rust::xxh3::xxh3_64(&bytes[..body]);
    bytes[body..].copy_from_slice(&sum.to_le_bytes());
    bytes
}

#[test]
fn a_changed_byte_anywhere_is_refused_naming_the_file() {
    let path = temp("flips");
    let mut refused = 0;
    for (algo, good) in checkpoints() {
        assert!(load(*algo, good, &path).is_ok(), "{algo}: the file as written loads");
        // The pattern: flips 13 bytes apart from the middle of the file on.
        let mut flipped = good.clone();
        for i in (good.len() / 2..good.len()).step_by(13) {
            flipped[i] ^= 0x10;
        }
        // And single bit flips spread over the whole file, the header and trailer included.
        let singles = (0..good.len()).step_by((good.len() / 97).max(1)).map(|i| {
            let mut b = good.clone();
            b[i] ^= 1 << (i % 8);
            b
        });
        for bad in std::iter::once(flipped).chain(singles) {
            let err = load(*algo, &bad, &path)
                .err()
                .expect("a changed file is not loaded")
                .to_string();
            assert!(err.contains(&path.display().to_string()), "{err}");
            assert!(
                err.contains("corrupted") || err.contains("bad magic") || err.contains("format version"),
                "{err}"
            );
            refused += 1;
        }
        // Truncated anywhere.
        for cut in [0, 5, 12, good.len() / 3, good.len() - 9, good.len() - 1] {
            let err = load(*algo, &good[..cut], &path).err().expect("truncated").to_string();
            assert!(err.contains("truncated") || err.contains("corrupted"), "{err}");
            refused += 1;
        }
    }
    assert!(refused > 300, "{refused} corrupted files refused");
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn a_header_claiming_2_60_values_is_refused_before_allocating() {
    let path = temp("huge");
    let (algo, good) = &checkpoints()[0];
    // The configuration header's length is the first field after magic and version.
    let mut bad = good.clone();
    bad[12..20].copy_from_slice(&(1u64 << 60).to_le_bytes());
    let err = load(*algo, &resigned(bad), &path).err().expect("refused").to_string();
    assert!(err.contains("does not fit"), "{err}");
    std::fs::remove_file(&path).unwrap();
}

/// A mutation of a checkpoint: an arbitrary u64 written over 8 bytes (a length, a count, a
/// dimension), a flipped bit, or a cut, after the 12 header bytes.
#[derive(Debug, Clone)]
enum Mutation {
    Word(usize, u64),
    Flip(usize, u8),
    Cut(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (
            any::<usize>(),
            prop_oneof![any::<u64>(), 0u64..64, Just(u64::MAX), Just(1 << 60)]
        )
            .prop_map(|(p, v)| Mutation::Word(p, v)),
        (any::<usize>(), 0u8..8).prop_map(|(p, b)| Mutation::Flip(p, b)),
        any::<usize>().prop_map(Mutation::Cut),
    ]
}

fn mutate(good: &[u8], ms: &[Mutation]) -> Vec<u8> {
    let mut body = good[..good.len() - 8].to_vec();
    for m in ms {
        let n = body.len() - 12;
        match *m {
            Mutation::Word(p, v) if n >= 8 => {
                let at = 12 + p % (n - 7);
                body[at..at + 8].copy_from_slice(&v.to_le_bytes());
            }
            Mutation::Flip(p, b) if n > 0 => body[12 + p % n] ^= 1 << b,
            Mutation::Cut(p) if n > 0 => body.truncate(12 + p % n),
            _ => {}
        }
    }
    body.extend_from_slice(&[0; 8]);
    resigned(body)
}

proptest! {
    // 600 cases each in CI; ARIS_FUZZ_CASES=N runs more.
    #![proptest_config(ProptestConfig {
        cases: std::env::var("ARIS_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(600),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Behind the checksum: any mutated file loads or gives an error, and never panics.
    #[test]
    fn crafted_checkpoints_give_errors_not_panics(which in 0usize..3, ms in prop::collection::vec(mutation(), 1..4)) {
        let (algo, good) = &checkpoints()[which];
        let path = temp(&format!("fuzz-{which}"));
        let _ = load(*algo, &mutate(good, &ms), &path);
    }

    /// Arbitrary bytes after a valid magic and version, with a matching checksum.
    #[test]
    fn arbitrary_bodies_give_errors_not_panics(which in 0usize..3, body in prop::collection::vec(any::<u8>(), 0..256)) {
        let (algo, good) = &checkpoints()[which];
        let mut bytes = good[..12].to_vec();
        bytes.extend_from_slice(&body);
        bytes.extend_from_slice(&[0; 8]);
        let path = temp(&format!("arbitrary-{which}"));
        prop_assert!(load(*algo, &resigned(bytes), &path).is_err());
    }
}
