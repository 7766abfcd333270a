//! Tests of `catalog.rs`.

use super::*;

#[test]
fn the_long_budget_gives_compared_series_ten_seeds_and_stages_them() {
    let seeds = |f: &Figure, series: &Series| -> Vec<u64> {
        let p = f.points.iter().find(|p| &p.series == series).unwrap();
        match &p.source {
            Source::Runs(c) => c.iter().map(|c| c.run.seed).collect(),
            Source::Reference(..) => vec![],
        }
    };
    let f6 = figure(FigureId::Fig6, Budget::Long).unwrap();
    assert_eq!(seeds(&f6, &SAC_PER), (1..=10).collect::<Vec<u64>>());
    // fig6 compares PPO; fig7b does not, and gives it the plotted seeds.
    let ppo = Series::Learned(Algo::Ppo, Arm::PROPOSED);
    assert_eq!(seeds(&f6, &ppo).len(), 10);
    let f7b = figure(FigureId::Fig7b, Budget::Long).unwrap();
    assert_eq!(seeds(&f7b, &ppo), vec![1, 2, 3, 4, 5]);
    // The start at the hover point: fig6 and fig7b, not fig7a; its runs start at (60, 60).
    let from = Series::Learned(Algo::SacPer, Arm::FromHoverPoint(PhaseDesign::Optimized));
    assert!(f7b.points.iter().any(|p| p.series == from));
    assert!(
        !figure(FigureId::Fig7a, Budget::Long)
            .unwrap()
            .points
            .iter()
            .any(|p| p.series == from)
    );
    let p = f6.points.iter().find(|p| p.series == from).unwrap();
    let Source::Runs(c) = &p.source else { panic!("learned") };
    assert_eq!(c[0].env.scenario.start_positions_m[0], c[0].env.scheme.fixed_position_m);
    assert_eq!(c[0].env.mdp.phases, PhaseDesign::Optimized);
    assert_eq!(
        from.to_string(),
        "SAC-PER / proposed + optimized phases from the hover point"
    );
    // `--max-seeds 5`: the first five of each point, the same configurations.
    let staged = f6.clone().first_seeds(5);
    assert_eq!(seeds(&staged, &SAC_PER), vec![1, 2, 3, 4, 5]);
    let (Source::Runs(a), Source::Runs(b)) = (&f6.points[0].source, &staged.points[0].source) else {
        panic!("learned")
    };
    assert_eq!(a[..5], b[..]);
}

#[test]
fn every_figure_is_defined_at_every_budget() {
    for b in Budget::ALL {
        for id in FigureId::ALL {
            let f = figure(id, b).unwrap();
            assert!(!f.points.is_empty(), "{id}");
            assert_eq!(f.id, id);
            // A reference builds the environment of its own design from the point's
            // configuration, so one of random phases would give the cached rows (keyed by
            // that configuration) a meaning they had not had; no figure asks for one.
            for p in &f.points {
                if let Source::Reference(_, c) = &p.source {
                    assert_ne!(c.env.mdp.phases, aris_env::PhaseDesign::Random, "{id}");
                }
            }
        }
    }
    // Names round-trip; an unknown one is refused naming it and the list.
    for id in FigureId::ALL {
        assert_eq!(id.as_str().parse::<FigureId>().unwrap(), id);
    }
    let e = "fig99".parse::<FigureId>().unwrap_err().to_string();
    assert!(e.contains("fig99") && e.contains("fig4a, fig4b"), "{e}");
}

#[test]
fn series_names_are_the_csv_names() {
    assert_eq!(SAC_PER.to_string(), "SAC-PER / proposed + optimized phases");
    assert_eq!(SAC_PER_FIXED.to_string(), "SAC-PER / proposed + fixed phases");
    assert_eq!(
        Series::Unlearned(Arm::Scheme(Scheme::Fixed, PhaseDesign::Optimized)).to_string(),
        "fixed RIS + optimized phases"
    );
    assert_eq!(Series::PaperMdp.to_string(), "SAC-PER (paper MDP)");
    assert_eq!(Series::Algorithm(Algo::Ddpg).to_string(), "DDPG");
    assert_eq!(
        Series::Learned(Algo::SacPer, Arm::RANDOM_PHASE).to_string(),
        "SAC-PER / random phase"
    );
    assert_eq!(
        Series::Reference(Reference::GoToBestFixed).to_string(),
        "go-to-best with fixed phases (reference)"
    );
}

#[test]
fn edits_change_only_their_field() {
    let base = RunConfig::recipe(Budget::Quick);
    let e = edited(&base, &[Edit::Elements(80), Edit::ScenarioSeed(2019)]).unwrap();
    assert_eq!((e.env.scenario.n_elements, e.env.seeds.scenario), (80, 2019));
    let mut back = e.clone();
    back.env.scenario = base.env.scenario.clone();
    back.env.seeds = base.env.seeds.clone();
    assert_eq!(back, base);
    // An edit that breaks a rule is refused, naming the field.
    let err = edited(&base, &[Edit::Users(0)]).unwrap_err().to_string();
    assert!(err.contains("scenario.k_users"), "{err}");
}
