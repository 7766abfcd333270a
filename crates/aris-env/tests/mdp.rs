//! The MDP's departures from the paper (`[mdp]`): the safe action layer, the energy-margin
//! observation and the hybrid scheme with optimized phases; each is off by default and the
//! paper's behaviour stays one switch away.

use aris_env::references::{CemOptions, Hover, Reference, run_episode};
use aris_env::*;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};

fn with(f: impl FnOnce(&mut MdpConfig)) -> EnvConfig {
    let mut c = EnvConfig::default();
    f(&mut c.mdp);
    c
}

fn safe() -> EnvConfig {
    with(|m| m.action_layer = ActionLayer::Safe)
}

/// Full pitch change every slot: the paper's layer reaches 45° of tilt, far beyond a_max.
fn full_pitch(env: &mut ArisEnv, seed: u64) -> (usize, usize, usize) {
    env.reset(Some(seed));
    let mut a = vec![0.0; env.action_dim()];
    a[1] = 1.0;
    let (mut accel, mut speed, mut region) = (0, 0, 0);
    loop {
        let s = env.step(&a).unwrap();
        let i = &s.info.aris[0];
        accel += i.over_accel as usize;
        speed += i.over_speed as usize;
        region += i.left_region as usize;
        if s.truncated {
            return (accel, speed, region);
        }
    }
}

#[test]
fn the_paper_switch_keeps_the_penalty_path() {
    let mut paper = ArisEnv::new(EnvConfig::default()).unwrap();
    assert_eq!(EnvConfig::default().mdp, MdpConfig::default());
    let (accel, _, region) = full_pitch(&mut paper, 3);
    assert!(
        accel > 20 && region > 10,
        "the paper's layer lets violations through: {accel}, {region}"
    );
    // The penalties are charged on them.
    paper.reset(Some(3));
    let mut a = vec![0.0; paper.action_dim()];
    a[1] = 1.0;
    let (mut charged, mut over) = (0.0, 0);
    for _ in 0..10 {
        let s = paper.step(&a).unwrap();
        charged += s.info.terms.accel;
        over += s.info.aris[0].over_accel as usize;
    }
    assert!(
        over >= 2 && charged == 10.0 * over as f64,
        "P_3 charged: {charged} for {over} slots"
    );

    let mut layered = ArisEnv::new(safe()).unwrap();
    assert_eq!(full_pitch(&mut layered, 3), (0, 0, 0));
}

#[test]
fn the_safe_layer_is_the_identity_on_safe_actions() {
    // Hovering and gentle changes are safe slots: same bits with and without the layer.
    let gentle = |l: usize, a: &mut [f64]| {
        a.fill(0.0);
        // Tilt out and back so that the velocity returns to about zero: +, +, −, −, −, −, +, +.
        let wave = |k: usize| match k {
            0 | 1 | 6 | 7 => 1.0,
            2..=5 => -1.0,
            _ => 0.0,
        };
        a[0] = 0.3 * wave(l.wrapping_sub(10));
        a[1] = 0.5 * wave(l);
    };
    let run = |cfg: EnvConfig| {
        let mut env = ArisEnv::new(cfg).unwrap();
        env.reset(Some(11));
        let mut a = vec![0.0; env.action_dim()];
        let mut bits = Vec::new();
        for l in 0..60 {
            gentle(l, &mut a);
            let s = env.step(&a).unwrap();
            assert_eq!(s.info.violations(), 0, "slot {l}: {:?}", s.info.aris[0]);
            bits.push(s.reward.to_bits());
            bits.extend(s.observation.iter().map(|x| x.to_bits()));
        }
        bits
    };
    assert_eq!(run(EnvConfig::default()), run(safe()));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// Over random action sequences, the safe layer leaves no speed or acceleration violation
    /// in the paper scenario.
    #[test]
    fn random_flights_under_the_safe_layer_keep_speed_and_acceleration(seed in 0u64..1000) {
        let (accel, speed, _) = random_flight(seed);
        prop_assert_eq!((accel, speed), (0, 0));
    }
}

/// Violations (acceleration, speed, region) of a flight of uniformly random actions.
fn random_flight(seed: u64) -> (usize, usize, usize) {
    let mut env = ArisEnv::new(safe()).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    env.reset(Some(seed));
    let mut a = vec![0.0; env.action_dim()];
    let mut v = (0, 0, 0);
    loop {
        for x in a.iter_mut() {
            *x = rng.random_range(-1.0..=1.0);
        }
        let s = env.step(&a).unwrap();
        let i = &s.info.aris[0];
        v.0 += i.over_accel as usize;
        v.1 += i.over_speed as usize;
        v.2 += i.left_region as usize;
        if s.truncated {
            return v;
        }
    }
}

#[test]
fn region_keeping_leaves_random_flights_inside_nearly_always() {
    // Random yaw keeps turning the thrust direction, so a fast ARIS cannot always turn its
    // tilt round in time; the layer plans braking at 0.6 a_max after two slots of reaction.
    let seeds = 0..100u64;
    let left: usize = seeds.clone().map(|s| random_flight(s).2).sum();
    let mut paper = ArisEnv::new(EnvConfig::default()).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let mut paper_left = 0;
    for s in seeds {
        paper.reset(Some(s));
        let mut a = vec![0.0; paper.action_dim()];
        loop {
            a.iter_mut().for_each(|x| *x = rng.random_range(-1.0..=1.0));
            let st = paper.step(&a).unwrap();
            paper_left += st.info.aris[0].left_region as usize;
            if st.truncated {
                break;
            }
        }
    }
    assert!(
        left * 100 <= 6000 / 100,
        "{left} of 6000 slots outside the region (paper layer: {paper_left})"
    );
    assert!(paper_left > 10 * left.max(1), "paper layer {paper_left}, safe {left}");
}

#[test]
fn energy_margin_starts_at_one_and_is_zero_when_only_hovering_fits() {
    let mut env = ArisEnv::new(with(|m| m.energy_observation = EnergyObservation::Margin)).unwrap();
    let (obs, _) = env.reset(Some(1));
    assert!((obs[9] - 1.0).abs() < 1e-12, "{}", obs[9]);
    // Hovering level spends exactly P_hover per second, so the margin stays at 1.
    let a = vec![0.0; env.action_dim()];
    for _ in 0..30 {
        env.step(&a).unwrap();
    }
    assert!((env.observation()[9] - 1.0).abs() < 1e-9, "{}", env.observation()[9]);
    // The paper's entry falls instead.
    let mut paper = ArisEnv::new(EnvConfig::default()).unwrap();
    paper.reset(Some(1));
    for _ in 0..30 {
        paper.step(&a).unwrap();
    }
    assert!(paper.observation()[9] < 0.6);
}

#[test]
fn ignoring_tilt_the_phase_search_designs_on_the_level_channel() {
    // Evaluated, ignore-tilt flies the tilted physics but its phase search sees the level-RIS
    // channel of the same fading draw: it chooses exactly the no-tilt scheme's phases, and
    // gets their rate on the tilted channel.
    let config = |scheme| {
        let mut c = with(|m| m.phases = PhaseDesign::Optimized);
        c.scheme.name = scheme;
        c
    };
    let mut ignore = ArisEnv::with_role(config(Scheme::IgnoreTilt), EnvRole::Evaluate).unwrap();
    let mut level = ArisEnv::with_role(config(Scheme::NoTilt), EnvRole::Evaluate).unwrap();
    let mut aware = ArisEnv::with_role(config(Scheme::Proposed), EnvRole::Evaluate).unwrap();
    let a = [0.4, -0.3, 0.1];
    let (mut r_ignore, mut r_aware) = (0.0, 0.0);
    for env in [&mut ignore, &mut level, &mut aware] {
        env.reset(Some(8));
    }
    for _ in 0..12 {
        let p_level = level.step(&a).unwrap().info.phases_rad.clone();
        let s = ignore.step(&a).unwrap();
        assert_eq!(s.info.phases_rad, p_level);
        r_ignore += s.info.terms.sum_rate;
        let s = aware.step(&a).unwrap();
        assert_eq!(s.info.aris[0].position_m, ignore.info().aris[0].position_m);
        r_aware += s.info.terms.sum_rate;
    }
    assert!(
        r_ignore < r_aware,
        "designing on the wrong channel costs rate: {r_ignore} vs {r_aware}"
    );
}

#[test]
fn the_hybrid_scheme_takes_attitude_only_and_optimizes_phases() {
    let cfg = with(|m| m.phases = PhaseDesign::Optimized);
    let mut hybrid = ArisEnv::new(cfg.clone()).unwrap();
    assert_eq!(hybrid.action_dim(), 3);
    assert_eq!(hybrid.config().mdp.phase_search, PhaseSearch::default());
    // Hovering: the hybrid equals the phase-optimized reference, bit for bit.
    let reference = Reference::HoverPhaseOptimized
        .evaluate(
            &ArisEnv::new(EnvConfig::default()).unwrap(),
            &[5],
            &CemOptions::default(),
        )
        .unwrap();
    let h = run_episode(&mut hybrid, &mut Hover, 5, None).unwrap();
    assert_eq!(h.sum_rate.to_bits(), reference.evaluation.mean_sum_rate.to_bits());
    // The same seed gives the same episode whatever came before (the search starts at π).
    let again = run_episode(&mut hybrid, &mut Hover, 5, None).unwrap();
    assert_eq!(h.sum_rate.to_bits(), again.sum_rate.to_bits());
    // The fixed design holds action 0's phases: hover with fixed phases, the paper's hover.
    let mut fixed = hybrid.with_design(PhaseDesign::Fixed, None).unwrap();
    let fixed = run_episode(&mut fixed, &mut Hover, 5, None).unwrap();
    let paper = run_episode(&mut ArisEnv::new(EnvConfig::default()).unwrap(), &mut Hover, 5, None).unwrap();
    assert_eq!(fixed.sum_rate.to_bits(), paper.sum_rate.to_bits());

    // The fixed RIS under a design without phase actions has nothing to act on.
    let mut fixed_ris = cfg;
    fixed_ris.scheme.name = Scheme::Fixed;
    assert_eq!(ArisEnv::new(fixed_ris).unwrap().action_dim(), 0);
    assert!(
        "random-phase"
            .parse::<Scheme>()
            .unwrap_err()
            .to_string()
            .contains("mdp.phases = \"random\"")
    );
    let bad = with(|m| m.safety_margin = 0.7);
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .starts_with("`mdp.safety_margin` (0.7)")
    );
    for (bad, field) in [
        (
            with(|m| m.region_brake_fraction = 0.0),
            "`mdp.region_brake_fraction` (0)",
        ),
        (
            with(|m| m.region_brake_fraction = 1.5),
            "`mdp.region_brake_fraction` (1.5)",
        ),
        (
            with(|m| m.region_reaction_slots = -1.0),
            "`mdp.region_reaction_slots` (-1)",
        ),
    ] {
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.starts_with(field), "{e}");
    }
}

/// A lighter region rule (braking at a larger fraction of a_max, after fewer slots of
/// reaction) lets a flight at the wall come closer to it than the default rule, and neither
/// leaves the region.
#[test]
fn a_lighter_region_rule_flies_closer_to_the_wall() {
    let closest_gap = |brake: f64, reaction: f64| {
        let mut env = ArisEnv::new(with(|m| {
            m.action_layer = ActionLayer::Safe;
            m.keep_region = true;
            m.region_brake_fraction = brake;
            m.region_reaction_slots = reaction;
        }))
        .unwrap();
        let east = env.config().region().max_m[0];
        env.reset(Some(3));
        let mut a = vec![0.0; env.action_dim()];
        a[1] = 1.0; // pitch forward as far as allowed, every slot: towards +x, the east wall
        let (mut gap, mut left) = (f64::INFINITY, false);
        loop {
            let s = env.step(&a).unwrap();
            let aris = &s.info.aris[0];
            gap = gap.min(east - aris.position_m.x);
            left |= aris.left_region;
            if s.truncated {
                break;
            }
        }
        (gap, left)
    };
    let (default_gap, default_left) = closest_gap(0.6, 2.0);
    let (light_gap, light_left) = closest_gap(0.9, 1.0);
    assert!(!default_left && !light_left, "{default_gap} {light_gap}");
    assert!(light_gap < default_gap, "light {light_gap} m, default {default_gap} m");
}

#[test]
fn shaping_telescopes_and_never_reaches_evaluations() {
    let cfg = with(|m| {
        m.shaping_slots = 10.0;
        m.shaping_gamma = 1.0;
    });
    let mut shaped = ArisEnv::new(cfg).unwrap();
    let mut plain = ArisEnv::new(EnvConfig::default()).unwrap();
    let mut a = vec![0.0; shaped.action_dim()];
    a[1] = 0.3; // pitch forward, then hold: the ARIS flies along +x
    let run = |env: &mut ArisEnv, a: &[f64]| {
        env.reset(Some(4));
        let (mut f, mut first, mut paper) = (0.0, None, 0.0);
        loop {
            let s = env.step(a).unwrap();
            first.get_or_insert(s.info.terms.shaping);
            f += s.info.terms.shaping;
            paper += s.info.terms.paper_reward();
            assert_eq!(s.reward, s.info.terms.paper_reward());
            assert_eq!(s.learning_reward(), s.info.terms.paper_reward() + s.info.terms.shaping);
            assert_eq!(s.shaping, s.info.terms.shaping);
            if s.truncated {
                return (f, first.unwrap(), paper);
            }
        }
    };
    let (total, first, paper_shaped) = run(&mut shaped, &a);
    let (none, _, paper_plain) = run(&mut plain, &a);
    assert_eq!(none, 0.0);
    assert_eq!(paper_shaped.to_bits(), paper_plain.to_bits());
    // γ = 1: the shaping telescopes to Φ(s_L) − Φ(s_0) = −κ m(q_0), and m is a positive rate.
    assert!(total < -10.0, "{total}");
    assert!(first.abs() < 5.0, "one slot's shaping is small: {first}");
    // Evaluations sum the paper's reward.
    let e = run_episode(&mut shaped, &mut Hover, 4, None).unwrap();
    let p = run_episode(&mut plain, &mut Hover, 4, None).unwrap();
    assert_eq!(e.episode_return.to_bits(), p.episode_return.to_bits());
}

#[test]
fn absolute_attitude_actions_head_for_the_commanded_attitude() {
    let mut env = ArisEnv::new(with(|m| m.attitude_action = AttitudeAction::Absolute)).unwrap();
    env.reset(Some(2));
    // Roll −1 asks for −φ_max = −45°: reached in three slots of at most 15°, then held.
    let a = [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let rolls: Vec<f64> = (0..4)
        .map(|_| env.step(&a).unwrap().info.aris[0].attitude.roll)
        .collect();
    let d = std::f64::consts::PI / 12.0;
    for (k, r) in rolls.iter().enumerate() {
        assert!(
            (r + (d * (k + 1) as f64).min(std::f64::consts::FRAC_PI_4)).abs() < 1e-12,
            "slot {k}: {r}"
        );
    }
    // Action 0 flies back to level; yaw −0.5 heads for −π/2 (= 3π/2), 15° per slot.
    let a = [0.0, 0.0, -0.5, 0.0, 0.0, 0.0, 0.0];
    let mut last = aris_dynamics::EulerAngles::LEVEL;
    for _ in 0..6 {
        last = env.step(&a).unwrap().info.aris[0].attitude;
    }
    assert!(last.roll.abs() < 1e-12);
    assert!((last.yaw - 1.5 * std::f64::consts::PI).abs() < 1e-9, "{}", last.yaw);
}

#[test]
fn the_energy_guard_keeps_the_budget_where_the_paper_overdraws() {
    // Tilt fully and keep wiggling the roll: the paper's MDP overdraws the 9000 J budget.
    let run = |guard: bool| {
        let mut env = ArisEnv::new(with(|m| m.energy_guard = guard)).unwrap();
        env.reset(Some(6));
        let mut a = vec![0.0; env.action_dim()];
        let mut worst: f64 = f64::INFINITY;
        for l in 0..60 {
            a[0] = if (l / 3) % 2 == 0 { 1.0 } else { -1.0 };
            let s = env.step(&a).unwrap();
            worst = worst.min(s.info.aris[0].energy_left_j);
        }
        worst
    };
    assert!(run(false) < 0.0, "the paper's MDP overdraws: {}", run(false));
    assert!(run(true) >= 0.0, "the guard keeps the budget: {}", run(true));
}
