//! A user feeds an agent slices of the wrong length: every agent answers with
//! `RlError::Length` naming the slice, before burn sees it, and is unchanged by the refused call.

use aris_rl::{Backend, Ddpg, DdpgConfig, Population, Ppo, PpoConfig, RlError, Sac, SacConfig, Transition};

fn step<'a>(obs: &'a [f32], action: &'a [f32], next_obs: &'a [f32]) -> Transition<'a> {
    Transition {
        obs,
        action,
        reward: 1.0,
        next_obs,
        terminated: false,
        truncated: false,
    }
}

fn agents() -> Vec<(&'static str, Box<dyn Population>)> {
    let backend = Backend::default_cpu;
    vec![
        (
            "sac",
            Box::new(Sac::new(3, 2, SacConfig::default(), backend()).unwrap()),
        ),
        (
            "ppo",
            Box::new(Ppo::new(3, 2, PpoConfig::default(), backend()).unwrap()),
        ),
        (
            "ddpg",
            Box::new(Ddpg::new(3, 2, DdpgConfig::default(), backend()).unwrap()),
        ),
    ]
}

fn length_of(e: RlError) -> (&'static str, usize, usize) {
    match e {
        RlError::Length { what, len, expected } => (what, len, expected),
        other => panic!("expected a length error, got {other}"),
    }
}

#[test]
fn a_wrong_length_is_an_error_naming_the_slice() {
    for (name, mut agent) in agents() {
        assert_eq!((agent.obs_dim(), agent.act_dim()), (3, 2), "{name}");
        let mut out = [0.0f32; 2];
        for deterministic in [true, false] {
            let e = agent.act(&[0.1; 4], deterministic, &mut out).unwrap_err();
            assert_eq!(length_of(e), ("observation", 4, 3), "{name}");
            let e = agent.act(&[0.1; 3], deterministic, &mut [0.0; 3]).unwrap_err();
            assert_eq!(length_of(e), ("action buffer", 3, 2), "{name}");
        }
        let msg = agent.act(&[], true, &mut out).unwrap_err().to_string();
        assert_eq!(
            msg, "the observation has 0 entries; the agent was built for 3",
            "{name}"
        );
        let e = agent.observe(step(&[0.0; 3], &[0.0; 1], &[0.0; 3])).unwrap_err();
        assert_eq!(length_of(e), ("action", 1, 2), "{name}");
        let e = agent.observe(step(&[0.0; 3], &[0.0; 2], &[0.0; 5])).unwrap_err();
        assert_eq!(length_of(e), ("next observation", 5, 3), "{name}");
        // Refused calls store nothing; right lengths still work.
        assert_eq!(agent.steps(), 0, "{name}");
        agent.act(&[0.1; 3], false, &mut out).unwrap();
        agent.observe(step(&[0.1; 3], &out, &[0.2; 3])).unwrap();
        assert_eq!(agent.steps(), 1, "{name}");
        assert!(out.iter().all(|a| (-1.0..=1.0).contains(a)), "{name}: {out:?}");
    }
}
