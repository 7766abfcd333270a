//! The physics gives the same bits on every x86-64-v3 and v4 machine: unlike the learners
//! (whose matrix kernels differ between AVX-512 and AVX2 CPUs, aris-rl's `kernel_path`), the
//! environment and the references are plain f64 code compiled for the baseline x86-64, with no
//! run-time CPU dispatch of their own (glibc's math functions pick their FMA variants on both
//! kinds), so one fixture holds for both kernel paths.
//! `tests/fixtures/physics-bits.txt` pins, bit for bit, episodes of the paper's MDP and of the
//! recipe's (the safe layer, searched phases, the energy-margin observation), and every
//! reference (the CEM planner at a small effort) on two fading seeds. It was written on an
//! x86-64-v3 machine (AMD EPYC), and the fixtures written on x86-64-v4 machines agree with it
//! (the Python package's episode fixture, and the reference rows of the committed figures, see
//! docs/training.md). The lines of searched phases (`recipe-like`, `hover-phase-optimized`,
//! `go-to-best`, `planned`) were rewritten on the same v3 machine when `mdp.phase_search`'s
//! default became the structured search (issue 33); its lockstep pairs are baseline SSE2 code,
//! the same instructions on v3 and v4. `recipe-like-issue-21` keeps the bits from before, and
//! the test asserts them apart from the file. Rewrite it (after a model change that bumps
//! `MODEL_VERSION`, or a new default search) with
//! `ARIS_WRITE_FIXTURES=1 cargo test -p aris-env --test physics_bits`.

use aris_env::references::{CemOptions, Reference};
use aris_env::{ActionLayer, ArisEnv, EnvConfig, PhaseDesign, PhaseSearch};

/// FNV-1a over the bits of every value.
fn fingerprint(values: &[f64]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// The action entry k at slot t (exact in f32 and f64), as the Python fixture's.
fn action(t: usize, k: usize) -> f64 {
    ((7 * t + 3 * k) % 9) as f64 / 4.0 - 1.0
}

/// One episode on fading seed `seed`: every slot's reward, sum-rate, rates, gains, phases and
/// observation.
fn episode(config: EnvConfig, seed: u64) -> u64 {
    let mut env = ArisEnv::new(config).unwrap();
    env.reset(Some(seed));
    let d = env.action_dim();
    let mut values = Vec::new();
    for t in 0..env.episode_slots() {
        let a: Vec<f64> = (0..d).map(|k| action(t, k)).collect();
        let s = env.step(&a).unwrap();
        values.push(s.reward);
        values.push(s.info.cumulative_sum_rate);
        values.extend(&s.info.rates_bps_hz);
        values.extend(&s.info.gains);
        values.extend(&s.info.phases_rad);
        values.extend(s.observation);
    }
    fingerprint(&values)
}

fn recipe_like() -> EnvConfig {
    let mut c = EnvConfig::default();
    c.uav.max_roll_rad = 0.33;
    c.uav.max_pitch_rad = 0.33;
    c.mdp.action_layer = ActionLayer::Safe;
    c.mdp.keep_region = true;
    c.mdp.phases = PhaseDesign::Optimized;
    c
}

fn lines() -> String {
    let mut out = Vec::new();
    out.push(format!("episode/paper/7 {:016x}", episode(EnvConfig::default(), 7)));
    out.push(format!("episode/recipe-like/3 {:016x}", episode(recipe_like(), 3)));
    // The switch back to issue 21's phase search gives the bits of the runs before it existed.
    let mut legacy = recipe_like();
    legacy.mdp.phase_search = PhaseSearch::issue_21();
    out.push(format!("episode/recipe-like-issue-21/3 {:016x}", episode(legacy, 3)));
    let cem = CemOptions {
        population: 8,
        elites: 2,
        iterations: 2,
        search: PhaseSearch::grid(4, 1),
        ..CemOptions::default()
    };
    let env = ArisEnv::new(EnvConfig::default()).unwrap();
    for r in Reference::ALL {
        let e = r.evaluate(&env, &[1001, 1002], &cem).unwrap().evaluation;
        let bits = fingerprint(&[
            e.mean_sum_rate,
            e.std_sum_rate,
            e.mean_return,
            e.mean_energy_j,
            e.mean_violations,
        ]);
        out.push(format!("reference/{}/1001-1002 {bits:016x}", r.id()));
    }
    out.join("\n") + "\n"
}

#[test]
fn the_physics_gives_the_same_bits_on_every_kernel_path() {
    let got = format!("# aris model version {}\n{}", aris_env::MODEL_VERSION, lines());
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/physics-bits.txt");
    if std::env::var_os("ARIS_WRITE_FIXTURES").is_some() {
        std::fs::write(path, &got).unwrap();
    }
    // Before `mdp.phase_search` existed the recipe-like episode gave these bits (the
    // fixture's `episode/recipe-like/3` then); the switch back must keep giving them.
    assert!(
        got.contains("episode/recipe-like-issue-21/3 0170c1107293153a\n"),
        "`mdp.phase_search = \"issue-21\"` no longer gives the bits of the runs before it:\n{got}"
    );
    let want = std::fs::read_to_string(path).expect("the fixture is committed");
    assert_eq!(got, want, "the physics no longer gives the committed bits");
}
