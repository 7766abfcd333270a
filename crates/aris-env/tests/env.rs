//! The environment: determinism, invariants under random actions and configs, schemes,
//! check values, and bad input.

use aris_env::references::{GoToBest, GoToBestOptions, Hover, Policy, evaluate, run_episode};
use aris_env::*;
use proptest::prelude::*;

fn episode_bits(env: &mut ArisEnv, seed: u64, actions: &dyn Fn(usize, &mut [f64])) -> Vec<u64> {
    let mut bits = Vec::new();
    let (obs, _) = env.reset(Some(seed));
    bits.extend(obs.iter().map(|x| x.to_bits()));
    let mut a = vec![0.0; env.action_dim()];
    for l in 0.. {
        actions(l, &mut a);
        let s = env.step(&a).unwrap();
        bits.extend(s.observation.iter().map(|x| x.to_bits()));
        bits.push(s.reward.to_bits());
        bits.extend(s.info.rates_bps_hz.iter().map(|x| x.to_bits()));
        bits.extend(s.info.aris.iter().flat_map(|a| {
            [
                a.energy_left_j.to_bits(),
                a.position_m.x.to_bits(),
                a.position_m.y.to_bits(),
            ]
        }));
        if s.truncated {
            break;
        }
    }
    bits
}

fn wiggle(l: usize, a: &mut [f64]) {
    for (i, x) in a.iter_mut().enumerate() {
        *x = ((l * 7 + i * 3) as f64 * 0.37).sin() * 0.9;
    }
}

#[test]
fn same_seed_same_bits_other_seed_differs() {
    for scheme in Scheme::ALL {
        let mut cfg = EnvConfig::default();
        cfg.scheme.name = scheme;
        cfg.scheme.position_error_std_m = 1.0;
        let mut env = ArisEnv::new(cfg.clone()).unwrap();
        let a = episode_bits(&mut env, 5, &wiggle);
        let b = episode_bits(&mut env, 5, &wiggle);
        let mut fresh = ArisEnv::new(cfg).unwrap();
        let c = episode_bits(&mut fresh, 5, &wiggle);
        let d = episode_bits(&mut env, 6, &wiggle);
        assert_eq!(a, b, "{scheme}: same env, same seed");
        assert_eq!(a, c, "{scheme}: fresh env, same seed");
        assert_ne!(a, d, "{scheme}: another seed must change the fading");
    }
}

#[test]
fn reset_without_seed_continues_a_seeded_stream() {
    let mut env = ArisEnv::new(EnvConfig::default()).unwrap();
    env.reset(Some(3));
    env.reset(None);
    let s1 = env.info().episode_seed;
    env.reset(Some(3));
    env.reset(None);
    assert_eq!(env.info().episode_seed, s1);
    env.reset(None);
    assert_ne!(env.info().episode_seed, s1);
}

#[test]
fn scenario_seed_fixes_users_episode_seed_the_fading() {
    let env_a = ArisEnv::new(EnvConfig::default()).unwrap();
    let mut cfg = EnvConfig::default();
    cfg.seeds.scenario = 2020;
    let env_b = ArisEnv::new(cfg).unwrap();
    assert_ne!(env_a.users(), env_b.users());
    let mut env_c = ArisEnv::new(EnvConfig::default()).unwrap();
    env_c.reset(Some(99));
    assert_eq!(env_a.users(), env_c.users());
    for u in env_a.users() {
        assert!((0.0..=150.0).contains(&u.x) && (0.0..=150.0).contains(&u.y) && u.z == 0.0);
    }
}

#[test]
fn hover_episode_uses_the_check_value_energy() {
    let mut env = ArisEnv::new(EnvConfig::default()).unwrap();
    let st = run_episode(&mut env, &mut Hover, 1, None).unwrap();
    assert!((st.energy_j - 8234.0).abs() < 1.0, "{}", st.energy_j);
    assert_eq!(st.violations, 0);
    let info = env.info();
    assert_eq!(info.slot, 60);
    assert!((info.aris[0].energy_left_j - (9000.0 - 8234.0)).abs() < 1.0);
    assert_eq!(info.aris[0].position_m, aris_dynamics::Vec3::new(20.0, 20.0, 100.0));
}

fn any_config() -> impl Strategy<Value = EnvConfig> {
    (
        prop::sample::select(Scheme::ALL.to_vec()),
        1usize..=2,
        1usize..=4,
        prop::sample::select(vec![(20usize, 10usize), (40, 10), (12, 4)]),
        0.0f64..3.0,
        prop::sample::select(vec![8000.0f64, 9000.0]),
        any::<u64>(),
    )
        .prop_map(|(scheme, n_aris, k, (n, nt), eps, budget, seed)| {
            let mut c = EnvConfig::default();
            c.scheme.name = scheme;
            c.scheme.n_aris = n_aris;
            c.scenario.k_users = k;
            c.scenario.m_antennas = 4;
            c.scenario.n_elements = n;
            c.scenario.elements_per_subsurface = nt;
            c.scenario.slots = 20;
            c.scenario.flight_time_s = 10.0;
            c.scheme.position_error_std_m = eps;
            c.uav.energy_budget_j = budget;
            c.seeds.scenario = seed;
            c
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn invariants_hold_after_every_step(cfg in any_config(), raw in prop::collection::vec(-1.0f64..=1.0, 20 * 2 * 13), seed in any::<u64>()) {
        let mut env = ArisEnv::new(cfg.clone()).unwrap();
        env.reset(Some(seed));
        let lim = cfg.limits();
        let region = cfg.region();
        let dim = env.action_dim();
        let mut prev: Vec<_> = env.flight_states().to_vec();
        let mut energy = vec![0.0; cfg.scheme.n_aris];
        let (lo, hi) = env.observation_bounds();
        let names = env.observation_names();
        for l in 0..cfg.scenario.slots {
            let a: Vec<f64> = (0..dim).map(|j| raw[(l * dim + j) % raw.len()]).collect();
            let s = env.step(&a).unwrap();
            let t = s.info.terms;
            prop_assert!((s.reward - (t.sum_rate - t.region - t.speed - t.accel - t.energy - t.separation)).abs() <= 1e-9 * (1.0 + s.reward.abs()));
            prop_assert!(s.reward.is_finite() && t.sum_rate >= 0.0);
            prop_assert!(t.region >= 0.0 && t.speed >= 0.0 && t.accel >= 0.0 && t.energy >= 0.0 && t.separation >= 0.0);
            prop_assert!(s.observation.iter().all(|x| x.is_finite()));
            // Inside the bounds the layout declares (a rounding's worth of slack).
            for (k, x) in s.observation.iter().enumerate() {
                let slack = 1e-9 * (1.0 + x.abs());
                prop_assert!(lo[k] - slack <= *x && *x <= hi[k] + slack, "entry {} ({}) = {} outside [{}, {}]", k, names[k], x, lo[k], hi[k]);
            }
            prop_assert!(s.info.rates_bps_hz.iter().all(|x| x.is_finite() && *x >= 0.0));
            prop_assert!((s.info.rates_bps_hz.iter().sum::<f64>() - t.sum_rate).abs() <= 1e-9 * (1.0 + t.sum_rate));
            for (i, a) in s.info.aris.iter().enumerate() {
                let att = a.attitude;
                prop_assert!(att.roll.abs() <= lim.max_roll_rad && att.pitch.abs() <= lim.max_pitch_rad);
                prop_assert!((att.roll - prev[i].attitude.roll).abs() <= lim.max_delta_roll_rad + 1e-12);
                prop_assert!((att.pitch - prev[i].attitude.pitch).abs() <= lim.max_delta_pitch_rad + 1e-12);
                prop_assert!((0.0..std::f64::consts::TAU).contains(&att.yaw));
                prop_assert!(region.contains(a.position_m.xy()));
                prop_assert!(a.position_m.z == cfg.scenario.height_m);
                energy[i] += a.flight_power_w * cfg.slot_s();
                prop_assert!((a.energy_used_j - energy[i]).abs() <= 1e-9 * energy[i]);
                prop_assert!((a.energy_left_j - (cfg.uav.energy_budget_j - energy[i])).abs() <= 1e-6);
                prop_assert!(a.velocity_mps.iter().chain(a.acceleration_mps2.iter()).all(|x| x.is_finite()));
            }
            prop_assert_eq!(s.truncated, l + 1 == cfg.scenario.slots);
            prop_assert!(!s.terminated);
            prev = env.flight_states().to_vec();
        }
        prop_assert!(matches!(env.step(&vec![0.0; dim]), Err(EnvError::NeedsReset)));
    }
}

/// The environment of the paper's configuration with `edit` applied.
fn edited_env(edit: impl FnOnce(&mut EnvConfig)) -> ArisEnv {
    let mut cfg = EnvConfig::default();
    edit(&mut cfg);
    ArisEnv::new(cfg).unwrap()
}

#[test]
fn fixed_ris_never_moves() {
    let mut env = edited_env(|c| c.scheme.name = Scheme::Fixed);
    assert_eq!(env.action_dim(), 4);
    env.reset(Some(1));
    for l in 0..60 {
        let a: Vec<f64> = (0..4).map(|i| ((l + i) as f64).sin()).collect();
        let s = env.step(&a).unwrap();
        let info = &s.info.aris[0];
        assert_eq!(info.position_m, aris_dynamics::Vec3::new(60.0, 60.0, 100.0));
        assert_eq!(info.attitude, aris_dynamics::EulerAngles::LEVEL);
        assert_eq!(info.velocity_mps, aris_dynamics::Vec2::zeros());
    }
}

#[test]
fn random_phase_ignores_phase_actions() {
    let mut env = edited_env(|c| c.mdp.phases = PhaseDesign::Random);
    assert_eq!(env.action_dim(), 3);
    env.reset(Some(4));
    let s = env.step(&[0.0, 0.0, 0.0]).unwrap();
    let phases = s.info.phases_rad.clone();
    assert!(phases.iter().all(|p| (0.0..std::f64::consts::TAU).contains(p)));
    let s = env.step(&[0.0, 0.0, 0.0]).unwrap();
    assert_ne!(phases, s.info.phases_rad, "fresh random phases each slot");
    // The same seed gives the same random phases and the same fading as the proposed scheme
    // flying the same attitudes with those phases.
    let mut cfg2 = EnvConfig::default();
    cfg2.scheme.name = Scheme::Proposed;
    let mut prop_env = ArisEnv::new(cfg2).unwrap();
    env.reset(Some(4));
    prop_env.reset(Some(4));
    for _ in 0..5 {
        let r = env.step(&[0.1, -0.2, 0.0]).unwrap();
        let (rate, phases) = (r.info.terms.sum_rate, r.info.phases_rad.clone());
        let mut a = vec![0.1, -0.2, 0.0];
        a.extend(phases.iter().map(|p| p / std::f64::consts::PI - 1.0));
        let p = prop_env.step(&a).unwrap();
        assert!((p.info.terms.sum_rate - rate).abs() <= 1e-9 * rate.max(1.0));
    }
}

#[test]
fn no_tilt_gain_ignores_attitude_and_ignore_tilt_switches_physics() {
    for scheme in [Scheme::NoTilt, Scheme::IgnoreTilt] {
        let mut cfg = EnvConfig::default();
        cfg.scheme.name = scheme;
        let mut train = ArisEnv::with_role(cfg.clone(), EnvRole::Train).unwrap();
        let mut eval = ArisEnv::with_role(cfg, EnvRole::Evaluate).unwrap();
        let mut level = EnvConfig::default();
        level.scheme.name = Scheme::Proposed;
        // Fly a tilted flight, then compare with the level-RIS physics at the same positions.
        train.reset(Some(2));
        eval.reset(Some(2));
        let mut max_diff = 0.0f64;
        for l in 0..20 {
            let mut a = vec![0.0; 7];
            a[0] = if l < 3 { 1.0 } else { 0.0 };
            a[1] = if l < 3 { -1.0 } else { 0.0 };
            let t = train.step(&a).unwrap().info.terms.sum_rate;
            let e = eval.step(&a).unwrap().info.terms.sum_rate;
            max_diff = max_diff.max((t - e).abs());
        }
        match scheme {
            Scheme::NoTilt => assert_eq!(max_diff, 0.0, "no-tilt uses the level RIS in both phases"),
            _ => assert!(
                max_diff > 0.0,
                "ignore-tilt must train and evaluate in different physics"
            ),
        }
        assert_eq!(train.mount(), aris_channel::RisMount::Level);
    }
    // Under no-tilt the gain is the level-RIS gain D_m² sin β_B sin β_k whatever the attitude.
    let mut env = edited_env(|c| c.scheme.name = Scheme::NoTilt);
    env.reset(Some(5));
    let users = env.users().to_vec();
    let bs = aris_dynamics::Vec3::new(100.0, 100.0, 10.0);
    let mut tilted = false;
    for l in 0..12 {
        let a = [
            if l < 3 { 1.0 } else { 0.0 },
            if l < 4 { -1.0 } else { 0.0 },
            0.5,
            0.0,
            0.0,
            0.0,
            0.0,
        ];
        let s = env.step(&a).unwrap();
        let q = s.info.aris[0].position_m;
        tilted |= s.info.aris[0].attitude.roll.abs() > 0.5;
        let sin_b = (q.z - bs.z) / (q - bs).norm();
        for (k, u) in users.iter().enumerate() {
            let expected = 16.0 * sin_b * (q.z - u.z) / (q - u).norm();
            assert!((s.info.gains[k] - expected).abs() < 1e-12, "slot {l} user {k}");
        }
    }
    assert!(tilted, "the test flight must tilt");
}

#[test]
fn one_aris_of_multi_equals_single_aris_bit_for_bit() {
    let single = EnvConfig::default();
    let mut multi = EnvConfig::default();
    multi.scheme.n_aris = 1;
    multi.scenario.start_positions_m = vec![[20.0, 20.0], [100.0, 100.0], [1.0, 1.0]];
    let mut a = ArisEnv::new(single).unwrap();
    let mut b = ArisEnv::new(multi).unwrap();
    assert_eq!(episode_bits(&mut a, 8, &wiggle), episode_bits(&mut b, 8, &wiggle));
}

#[test]
fn two_aris_concatenate_and_pay_for_separation() {
    let mut cfg = EnvConfig::default();
    cfg.scheme.n_aris = 2;
    cfg.scenario.start_positions_m = vec![[20.0, 20.0], [25.0, 20.0]];
    let mut env = ArisEnv::new(cfg).unwrap();
    assert_eq!(env.observation_dim(), 22);
    assert_eq!(env.action_dim(), 14);
    env.reset(Some(1));
    let s = env.step(&[0.0; 14]).unwrap();
    assert_eq!(s.info.separation_violations, 1);
    assert_eq!(s.info.terms.separation, 20.0);
    assert_eq!(s.info.phases_rad.len(), 8);
}

#[test]
fn phase_optimized_is_never_worse_than_the_policys_phases() {
    let mut env = ArisEnv::new(EnvConfig::default()).unwrap();
    let plain = run_episode(&mut env, &mut Hover, 3, None).unwrap();
    let mut env = env.with_design(PhaseDesign::Optimized, None).unwrap();
    let opt = run_episode(&mut env, &mut Hover, 3, None).unwrap();
    assert!(opt.sum_rate >= plain.sum_rate, "{} < {}", opt.sum_rate, plain.sum_rate);
    assert!(
        opt.sum_rate > 1.2 * plain.sum_rate,
        "the search should find much better phases than all-π"
    );
}

#[test]
fn the_phase_search_comes_within_a_few_percent_of_a_much_finer_one() {
    // Issue 21: at go-to-best's hover points the former 16 × 2 grid left 3.5–7% of a 64 × 6,
    // eight-start search's rate unused; the default search keeps within 1% on 30 draws, also
    // at (20, 20) where flights start (examples/phase_search.rs, docs/model.md section 8).
    // Here 6 draws of a seed that example did not tune on, with a margin.
    let mut env = ArisEnv::new(EnvConfig::default()).unwrap();
    for xy in [
        aris_dynamics::Vec2::new(90.0, 80.0),
        aris_dynamics::Vec2::new(60.0, 60.0),
        aris_dynamics::Vec2::new(20.0, 20.0),
    ] {
        let fine = env.hover_sum_rate(&[xy], 6, PhaseSearch::fine(), 13).unwrap();
        let before = env.phase_evaluations();
        let ours = env.hover_sum_rate(&[xy], 6, PhaseSearch::default(), 13).unwrap();
        let evaluations = env.phase_evaluations() - before;
        let former = env.hover_sum_rate(&[xy], 6, PhaseSearch::grid(16, 2), 13).unwrap();
        assert!(ours >= 0.985 * fine, "{ours} vs the fine search's {fine}");
        assert!(ours > former, "{ours} vs the former grid's {former}");
        assert!(evaluations <= 5 * 6 * 130, "{evaluations} slot evaluations for 6 draws");
    }
}

#[test]
fn the_structured_search_never_loses_to_its_start_and_repeats_itself() {
    // With the direct link blocked, every all-equal phase vector (all π, all 0) gives the same
    // V up to a common factor, so the same rate: `grid(1, 0)` evaluates only the start.
    let mut env = ArisEnv::new(EnvConfig::default()).unwrap();
    for (seed, xy) in [
        (3, (30.0, 40.0)),
        (4, (20.0, 20.0)),
        (5, (120.0, 90.0)),
        (6, (75.0, 140.0)),
    ] {
        let xy = [aris_dynamics::Vec2::new(xy.0, xy.1)];
        let start = env.hover_sum_rate(&xy, 1, PhaseSearch::grid(1, 0), seed).unwrap();
        let searched = env.hover_sum_rate(&xy, 1, PhaseSearch::default(), seed).unwrap();
        let again = env.hover_sum_rate(&xy, 1, PhaseSearch::default(), seed).unwrap();
        assert!(searched >= start, "seed {seed}: {searched} below the start's {start}");
        assert_eq!(searched.to_bits(), again.to_bits(), "seed {seed}: not deterministic");
        // The same search, every candidate from scratch: the same candidates, so the same
        // rate unless rounding flips a near-tie.
        let full = PhaseSearch {
            evaluation: aris_env::PhaseEvaluation::Full,
            ..PhaseSearch::default()
        };
        let by_full = env.hover_sum_rate(&xy, 1, full, seed).unwrap();
        assert!(
            (by_full - searched).abs() <= 1e-3 * by_full,
            "seed {seed}: {by_full} vs {searched}"
        );
    }
}

/// The paper's scenario with every slot's phases searched (the hybrid's design).
fn optimized() -> EnvConfig {
    let mut c = EnvConfig::default();
    c.mdp.phases = PhaseDesign::Optimized;
    c
}

#[test]
fn the_warm_start_begins_afresh_each_episode() {
    // The search starts from the previous slot's phases, but never across episodes: an
    // episode replays bit for bit whatever ran before it.
    let mut env = ArisEnv::new(optimized()).unwrap();
    let wiggle = |l: usize, a: &mut [f64]| {
        a.iter_mut()
            .enumerate()
            .for_each(|(i, x)| *x = ((l + i) as f64).sin() * 0.3)
    };
    let first = episode_bits(&mut env, 5, &wiggle);
    episode_bits(&mut env, 6, &wiggle);
    assert_eq!(episode_bits(&mut env, 5, &wiggle), first);
}

/// Hover with one constant phase vector.
struct HoverWithPhases(Vec<f64>);

impl Policy for HoverWithPhases {
    fn name(&self) -> &str {
        "hover, constant phases"
    }
    fn act(&mut self, _env: &ArisEnv, action: &mut [f64]) {
        action.fill(0.0);
        action[ATTITUDE_ACTIONS..].copy_from_slice(&self.0);
    }
}

#[test]
fn without_channel_knowledge_phases_barely_matter_and_flight_does() {
    let mut env = ArisEnv::new(EnvConfig::default()).unwrap();
    let seeds = [1_000_000, 1_000_001, 1_000_002];
    let hover = evaluate(&mut env, &mut Hover, &seeds).unwrap().mean_sum_rate;
    // No constant phase vector does much better than all sub-surfaces at one phase: the
    // observation carries no channel state, so fixed phases are all a policy can learn.
    for k in 0..6 {
        let phases: Vec<f64> = (0..4).map(|i| ((k * 4 + i) as f64 * 0.77).sin()).collect();
        let r = evaluate(&mut env, &mut HoverWithPhases(phases.clone()), &seeds)
            .unwrap()
            .mean_sum_rate;
        assert!(r < 1.10 * hover, "constant phases {phases:?} give {r}, hover {hover}");
    }
    // Flight alone, with fixed phases, attains far more than hovering...
    let mut fixed = GoToBest::search(&mut env, GoToBestOptions::fixed_phases()).unwrap();
    let flown = evaluate(&mut env, &mut fixed, &seeds).unwrap();
    assert_eq!(flown.mean_violations, 0.0);
    assert!(
        flown.mean_sum_rate > 2.0 * hover,
        "{} vs hover {hover}",
        flown.mean_sum_rate
    );
    // ...and per-slot phase optimization (which sees the fading) adds to it.
    let mut env = env.with_design(PhaseDesign::Optimized, None).unwrap();
    let mut best = GoToBest::search(&mut env, GoToBestOptions::default()).unwrap();
    let optimized = evaluate(&mut env, &mut best, &seeds).unwrap().mean_sum_rate;
    assert!(
        optimized > 1.2 * flown.mean_sum_rate,
        "{optimized} vs {}",
        flown.mean_sum_rate
    );
}

#[test]
fn bad_actions_are_refused_not_clamped() {
    let mut env = ArisEnv::new(EnvConfig::default()).unwrap();
    assert!(matches!(env.step(&[0.0; 7]), Err(EnvError::NeedsReset)));
    env.reset(Some(1));
    assert_eq!(
        env.step(&[0.0; 6]).unwrap_err().to_string(),
        "`action` has length 6, expected 7 for this scheme"
    );
    let mut a = [0.0; 7];
    a[4] = 1.5;
    assert_eq!(
        env.step(&a).unwrap_err().to_string(),
        "`action[4]` (1.5) must be finite and lie in [-1, 1]"
    );
    a[4] = f64::NAN;
    assert!(env.step(&a).is_err());
    assert_eq!(env.slot(), 0, "a refused action does not advance the episode");
}

/// The tables of invalid and implausible values are in tests/invalid_configs.rs.
#[test]
fn nan_is_never_plausible_and_every_range_holds_the_papers_value() {
    let mut c = EnvConfig::default();
    c.uav.drag_x = f64::NAN;
    assert!(c.check_plausible().unwrap_err().to_string().contains("uav.drag_x"));
    // Every range holds the paper's value.
    for r in PLAUSIBLE_RANGES {
        let v = r.value(&EnvConfig::default());
        assert!((r.min..=r.max).contains(&v), "{}: {v}", r.field);
    }
}

#[cfg(feature = "serde")]
mod toml_files {
    use super::*;

    fn paper_toml() -> String {
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/paper.toml")).unwrap()
    }

    #[test]
    fn paper_toml_is_the_built_in_default() {
        assert_eq!(EnvConfig::from_toml_str(&paper_toml()).unwrap(), EnvConfig::default());
    }

    #[test]
    fn a_subset_overrides_and_the_rest_stays_default() {
        let c = EnvConfig::from_toml_str("[scenario]\nn_elements = 200\n[scheme]\nname = \"no-tilt\"\n").unwrap();
        assert_eq!(c.scenario.n_elements, 200);
        assert_eq!(c.scheme.name, Scheme::NoTilt);
        assert_eq!(c.uav, UavConfig::default());
        let round = EnvConfig::from_toml_str(&c.to_toml_string()).unwrap();
        assert_eq!(round, c);
    }

    #[test]
    fn unknown_fields_and_bad_values_are_named() {
        let e = EnvConfig::from_toml_str("[scenario]\nn_elemnts = 200\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field `n_elemnts`"), "{e}");
        let e = EnvConfig::from_toml_str("[scheme]\nname = \"tilted\"\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("tilted"), "{e}");
        let e = EnvConfig::from_toml_str("[scenario]\nk_users = 9\n")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "`scenario.k_users` (9) must not exceed `scenario.m_antennas` (8): zero forcing needs K <= M"
        );
        let e = EnvConfig::from_toml_str("[bogus]\n").unwrap_err().to_string();
        assert!(e.contains("bogus"), "{e}");
    }
}

#[test]
fn the_observation_layout_names_every_entry_and_bounds_all_but_the_cumulative_rate() {
    for energy in [EnergyObservation::Remaining, EnergyObservation::Margin] {
        let mut c = EnvConfig::default();
        c.mdp.energy_observation = energy;
        let env = ArisEnv::new(c.clone()).unwrap();
        let names = env.observation_names();
        assert_eq!(names.len(), env.observation_dim());
        assert_eq!(names[..3], ["sin_yaw", "cos_yaw", "roll"]);
        let (lo, hi) = env.observation_bounds();
        for (k, name) in names.iter().enumerate() {
            assert!(lo[k].is_finite(), "{name}: {}", lo[k]);
            assert!(lo[k] < hi[k], "{name}");
            // Rician fading is unbounded: only the cumulative sum-rate has no finite maximum.
            assert_eq!(hi[k].is_finite(), name != "cumulative_sum_rate", "{name}: {}", hi[k]);
        }
        // Two ARIS: the names say which.
        c.scheme.n_aris = 2;
        let two = ArisEnv::new(c).unwrap().observation_names();
        assert_eq!(
            (two[0].as_str(), two[OBS_PER_ARIS].as_str()),
            ("sin_yaw_1", "sin_yaw_2")
        );
        let unique: std::collections::HashSet<_> = two.iter().collect();
        assert_eq!(unique.len(), two.len());
    }
    // Without drag nothing bounds the speed: no finite bound is claimed.
    let mut c = EnvConfig::default();
    c.uav.drag_x = 0.0;
    let env = ArisEnv::new(c).unwrap();
    let (lo, hi) = env.observation_bounds();
    let vx = env.observation_names().iter().position(|n| n == "vx").unwrap();
    assert!(lo[vx].is_infinite() && hi[vx].is_infinite());
}
