//! Tests of `config.rs`.

use super::*;

const LEARNERS: [Algo; 4] = [Algo::SacPer, Algo::Sac, Algo::Ddpg, Algo::Ppo];

#[test]
fn tuned_toml_holds_each_learners_chosen_candidate() {
    for algo in LEARNERS {
        let line = tuned_line(algo).unwrap_or_else(|| panic!("configs/tuned.toml has no [{algo}]"));
        let path = format!(
            "{}/../../results/tuning/{}/tuning.csv",
            env!("CARGO_MANIFEST_DIR"),
            algo.name()
        );
        let mut r = csv::Reader::from_path(&path).unwrap();
        let header = r.headers().unwrap().clone();
        let col = |name: &str| header.iter().position(|h| h == name).unwrap();
        let (candidate, sets, chosen) = (col("candidate"), col("sets"), col("chosen"));
        let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
        let picked: Vec<_> = rows.iter().filter(|row| &row[chosen] == "true").collect();
        assert_eq!(picked.len(), 1, "{path}: one chosen candidate");
        assert_eq!(picked[0][candidate].parse::<usize>().unwrap(), line.candidate, "{path}");
        let given: Vec<&str> = picked[0][sets].split_whitespace().collect();
        assert_eq!(given, line.sets, "{path}");
    }
}

#[test]
fn each_learner_trains_with_its_tuned_values_and_spec_is_one_switch_away() {
    let recipe = RunConfig::recipe(crate::Budget::Quick);
    let spec = RunConfig::default();
    assert_eq!(recipe.run.hyperparameters, Hyperparameters::Tuned);
    assert_eq!((recipe.sac.lr_actor, recipe.per.beta1), (0.000325, 0.4));
    let with = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        RunConfig::resolve(&recipe, None, &sets).unwrap()
    };
    // Another learner's own values replace SAC-PER's in the section they share.
    let sac = with(&["run.algo=\"sac\""]);
    assert_eq!((sac.sac.lr_actor, sac.sac.gamma), (0.000209, 0.95));
    let ddpg = with(&["run.algo=\"ddpg\""]);
    assert_eq!((ddpg.ddpg.noise_std, ddpg.ddpg.preactivation_penalty), (0.3, 2.64));
    let ppo = with(&["run.algo=\"ppo\""]);
    assert_eq!((ppo.ppo.n_epochs, ppo.ppo.ent_coef), (20, 0.001));
    // The user's values still win.
    assert_eq!(with(&["run.algo=\"sac\"", "sac.lr_actor=1e-3"]).sac.lr_actor, 1e-3);
    // One switch: spec section 11's values, the recipe's departures kept.
    let back = with(&["run.hyperparameters=\"spec\""]);
    assert_eq!(
        (back.sac.lr_actor, back.sac.tau, back.per.beta1),
        (spec.sac.lr_actor, spec.sac.tau, spec.per.beta1)
    );
    let ddpg_spec = with(&["run.algo=\"ddpg\"", "run.hyperparameters=\"spec\""]);
    assert_eq!(
        (ddpg_spec.ddpg.lr_actor, ddpg_spec.ddpg.preactivation_penalty),
        (spec.ddpg.lr_actor, 3.0)
    );
    assert_eq!(back.env, recipe.env);
    // A learner's tuned run is the same run whichever learner's values it started from.
    let mut untuned = RunConfig::untuned_recipe().unwrap();
    crate::Budget::Quick.apply(&mut untuned);
    for algo in LEARNERS {
        for from in LEARNERS {
            let started = untuned.tuned_for(from).unwrap();
            assert_eq!(
                started.tuned_for(algo).unwrap().keyed(),
                untuned.tuned_for(algo).unwrap().keyed(),
                "{algo} from {from}"
            );
        }
    }
    // The choice is written to config.toml and read back, and keys no run.
    let text = sac.to_toml_string();
    assert!(text.contains("hyperparameters = \"tuned\""), "{text}");
    assert_eq!(
        RunConfig::resolve(&RunConfig::default(), Some(&text), &[]).unwrap(),
        sac
    );
    assert!(!sac.keyed().to_toml_string().contains("hyperparameters"));
    // The figures' typed edits choose the same values.
    let edited = crate::figures::edited(&recipe, &[crate::figures::Edit::Algo(Algo::Ppo)]).unwrap();
    assert_eq!(edited, ppo);
}

#[test]
fn defaults_round_trip_through_toml() {
    let c = RunConfig::default();
    let back = RunConfig::resolve(&RunConfig::default(), Some(&c.to_toml_string()), &[]).unwrap();
    assert_eq!(back, c);
}

#[test]
fn implausible_values_need_allow_unphysical_which_keys_only_runs_that_set_it() {
    let base = RunConfig::default();
    let e = RunConfig::resolve(&base, None, &["uav.mass_kg=1000".into()])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`uav.mass_kg` (1000) lies outside the physical range [0.1, 100] kg"),
        "{e}"
    );
    assert!(e.contains("--allow-unphysical"), "{e}");
    let sets = ["uav.mass_kg=1000".to_string(), "run.allow_unphysical=true".into()];
    let c = RunConfig::resolve(&base, None, &sets).unwrap();
    assert_eq!(c.env.uav.mass_kg, 1000.0);
    // Off, it is not written (so no cached run's key moved); on, it is, and read back.
    assert!(!base.to_toml_string().contains("allow_unphysical"));
    let text = c.to_toml_string();
    assert!(text.contains("allow_unphysical = true"));
    assert_eq!(RunConfig::resolve(&base, Some(&text), &[]).unwrap(), c);
}

#[test]
fn an_environment_file_is_the_env_section() {
    let c = RunConfig::resolve(&RunConfig::default(), Some("[scenario]\nheight_m = 150.0\n"), &[]).unwrap();
    assert_eq!(c.env.scenario.height_m, 150.0);
    assert_eq!(c.run, RunSettings::default());
}

#[test]
fn overrides_reach_every_section() {
    let sets = [
        "run.algo=ppo",
        "sac.lr_actor=1e-3",
        "scenario.n_elements=80",
        "env.scheme.name=no-tilt",
        "ppo.hidden=[32, 32]",
    ]
    .map(String::from);
    let c = RunConfig::resolve(&RunConfig::default(), None, &sets).unwrap();
    assert_eq!(c.run.algo, Algo::Ppo);
    assert_eq!(c.sac.lr_actor, 1e-3);
    assert_eq!(c.env.scenario.n_elements, 80);
    assert_eq!(c.env.scheme.name, aris_env::Scheme::NoTilt);
    assert_eq!(c.ppo.hidden, vec![32, 32]);
}

#[test]
fn bad_fields_are_named() {
    let err = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        RunConfig::resolve(&RunConfig::default(), None, &sets)
            .unwrap_err()
            .to_string()
    };
    assert!(
        err(&["sac.lr_actorr=1"]).contains("lr_actorr"),
        "{}",
        err(&["sac.lr_actorr=1"])
    );
    assert!(err(&["run.algo=a2c"]).contains("a2c"));
    assert!(err(&["run.steps=-5"]).contains("steps"), "{}", err(&["run.steps=-5"]));
    assert!(err(&["sac.lr_actor=-1"]).contains("sac.lr_actor"));
    assert!(err(&["scenario.k_users=0"]).contains("scenario.k_users"));
    assert!(err(&["nosuch.key=1"]).contains("nosuch"));
    assert!(err(&["run.backend=cuda"]).contains("run.backend"));
    let file = RunConfig::resolve(&RunConfig::default(), Some("[sac]\nbogus = 1\n"), &[]).unwrap_err();
    assert!(file.to_string().contains("bogus"), "{file}");
}
