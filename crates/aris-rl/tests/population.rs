//! Populations: member i of a population trains bit for bit as the single run of seed i, no
//! member's data reaches another, and a population resumes exactly from its members'
//! checkpoints.

use aris_rl::*;
use std::ops::ControlFlow;

mod common;
use common::{Altered, small_ddpg, small_sac};

/// Trains `pop` for `steps` on one point task per member (offsets `offsets[i]`); returns each
/// member's episode returns.
fn train(pop: &mut dyn Population, seeds: &[u64], offsets: &[u64], steps: u64) -> Vec<Vec<f64>> {
    let keep = |_: u64, _: &mut StepOutcome| {};
    let mut envs: Vec<_> = offsets.iter().map(|&o| Altered::new(0, o, keep)).collect();
    let mut refs: Vec<&mut _> = envs.iter_mut().collect();
    let mut returns = vec![Vec::new(); seeds.len()];
    learn_population(pop, &mut refs, steps, seeds, &mut |i, m| {
        returns[i].push(m.episode_return);
        ControlFlow::Continue(())
    })
    .unwrap();
    returns
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The learners under test: a population of `seeds` and, for comparison, the single agent of
/// one seed, with their parameter readers.
enum Kind {
    Sac(SacConfig),
    Ddpg(DdpgConfig),
}

impl Kind {
    fn all() -> Vec<(&'static str, Kind)> {
        let per = ReplayKind::Prioritized(PerConfig::default());
        vec![
            ("sac-per", Kind::Sac(small_sac(per, 0.0, 0))),
            ("sac", Kind::Sac(small_sac(ReplayKind::Uniform, 0.0, 0))),
            ("sac-per-ar1", Kind::Sac(small_sac(per, 0.9, 0))),
            ("ddpg", Kind::Ddpg(small_ddpg(false, 0))),
            ("td3", Kind::Ddpg(small_ddpg(true, 0))),
        ]
    }

    fn population(&self, seeds: &[u64]) -> AnyAgent {
        let b = Backend::default_cpu();
        match self {
            Kind::Sac(c) => AnyAgent::Sac(Box::new(Sac::population(2, 2, c.clone(), seeds, b).unwrap())),
            Kind::Ddpg(c) => AnyAgent::Ddpg(Box::new(Ddpg::population(2, 2, c.clone(), seeds, b).unwrap())),
        }
    }
}

fn member_parameters(a: &AnyAgent, i: usize) -> Vec<f32> {
    match a {
        AnyAgent::Sac(s) => s.member_parameters(i),
        AnyAgent::Ddpg(d) => d.member_parameters(i),
        _ => unreachable!(),
    }
}

#[test]
fn member_i_of_a_population_trains_as_the_single_run_of_seed_i() {
    let seeds = [3, 1, 2];
    for (name, kind) in Kind::all() {
        let mut pop = kind.population(&seeds);
        let returns = train(&mut pop, &seeds, &[0; 3], 400);
        for (i, &seed) in seeds.iter().enumerate() {
            let mut one = kind.population(&[seed]);
            let single = train(&mut one, &[seed], &[0], 400);
            assert_eq!(returns[i], single[0], "{name}: member {i}'s episode returns");
            assert_eq!(
                bits(&member_parameters(&pop, i)),
                bits(&member_parameters(&one, 0)),
                "{name}: member {i}'s parameters differ from the single run of seed {seed}"
            );
        }
    }
}

#[test]
fn another_members_fading_does_not_change_a_member() {
    let seeds = [5, 6];
    for (name, kind) in Kind::all() {
        let mut a = kind.population(&seeds);
        let mut b = kind.population(&seeds);
        let ra = train(&mut a, &seeds, &[0, 0], 300);
        let rb = train(&mut b, &seeds, &[0, 777], 300);
        assert_eq!(ra[0], rb[0], "{name}: member 0's returns moved with member 1's fading");
        assert_eq!(
            bits(&member_parameters(&a, 0)),
            bits(&member_parameters(&b, 0)),
            "{name}: member 0's parameters moved with member 1's fading"
        );
        assert_ne!(ra[1], rb[1], "{name}: member 1 saw other fading");
    }
}

#[test]
fn a_population_resumes_exactly_from_its_members_checkpoints() {
    let dir = std::env::temp_dir().join(format!("aris-rl-population-{}", std::process::id()));
    let seeds = [4, 9];
    let b = Backend::default_cpu();
    for (name, kind) in Kind::all() {
        let mut straight = kind.population(&seeds);
        train(&mut straight, &seeds, &[0, 0], 600);
        let mut first = kind.population(&seeds);
        train(&mut first, &seeds, &[0, 0], 300);
        let paths: Vec<_> = (0..2).map(|i| dir.join(format!("{name}-{i}.ckpt"))).collect();
        for (i, p) in paths.iter().enumerate() {
            first.save_member(i, p).unwrap();
        }
        drop(first);
        let refs: Vec<&std::path::Path> = paths.iter().map(|p| p.as_path()).collect();
        let algo = match kind {
            Kind::Sac(_) => Algo::Sac,
            Kind::Ddpg(_) => Algo::Ddpg,
        };
        let mut resumed = AnyAgent::load_members(algo, &refs, b).unwrap();
        assert_eq!(resumed.members(), 2);
        train(&mut resumed, &seeds, &[0, 0], 300);
        for i in 0..2 {
            assert_eq!(
                bits(&member_parameters(&straight, i)),
                bits(&member_parameters(&resumed, i)),
                "{name}: member {i} resumed differs from the straight run"
            );
        }
        // A member's checkpoint is an ordinary single agent's.
        let single = AnyAgent::load(algo, &paths[1], b).unwrap();
        assert_eq!(single.members(), 1);
        assert_eq!(Population::steps(&single), 300);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_population_is_not_a_single_agent_and_seeds_are_checked() {
    let b = Backend::default_cpu();
    let mut pop = Sac::population(2, 2, SacConfig::default(), &[1, 2], b).unwrap();
    let mut out = [0.0f32; 2];
    let e = Population::act(&mut pop, &[0.0, 0.0], true, &mut out)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`members` (2)"), "{e}");
    let e = Sac::population(2, 2, SacConfig::default(), &[1, 2, 1], b)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`seeds` (1) must be distinct"), "{e}");
    let e = Ddpg::population(2, 2, DdpgConfig::default(), &[], b)
        .unwrap_err()
        .to_string();
    assert!(e.contains("`seeds`"), "{e}");
    // A population acts for all members at once.
    let mut out = [0.0f32; 4];
    pop.act_all(&[0.1, 0.2, 0.3, 0.4], true, &mut out).unwrap();
    let e = pop.act_all(&[0.1, 0.2], true, &mut out).unwrap_err().to_string();
    assert!(e.contains("observations"), "{e}");
}
