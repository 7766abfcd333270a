//! Tests of `cache.rs`.

use super::*;
use crate::budget::Budget;
use crate::config::Algo;
use crate::figures::{FigureId, figure};

#[test]
fn a_points_seeds_form_one_population_job_unless_its_networks_are_wide() {
    let base = RunConfig::recipe(Budget::Quick);
    let with = |seed: u64, algo: Algo| {
        let mut c = base.clone();
        c.run.seed = seed;
        c.run.algo = algo;
        (PathBuf::from(format!("{algo}-{seed}")), c)
    };
    let jobs = population_jobs(vec![
        with(1, Algo::SacPer),
        with(2, Algo::SacPer),
        with(1, Algo::Ddpg),
        with(3, Algo::SacPer),
    ]);
    let names: Vec<Vec<String>> = jobs
        .iter()
        .map(|g| g.iter().map(|(d, _)| d.display().to_string()).collect())
        .collect();
    assert_eq!(names, [vec!["sac-per-1", "sac-per-2", "sac-per-3"], vec!["ddpg-1"]]);
    // The paper's 256x256 networks train one run per job (stacking made them slower).
    let paper = RunConfig::recipe(Budget::Paper);
    let wide: Vec<_> = (1..=3)
        .map(|seed| {
            let mut c = paper.clone();
            c.run.seed = seed;
            (PathBuf::from(seed.to_string()), c)
        })
        .collect();
    assert_eq!(population_jobs(wide).len(), 3);
}

#[test]
fn run_keys_follow_the_configuration() {
    let a = RunConfig::recipe(Budget::Smoke);
    let mut b = a.clone();
    assert_eq!(run_key(&a), run_key(&b));
    b.env.scenario.n_elements = 80;
    assert_ne!(run_key(&a), run_key(&b));
    // A learner's settings key its runs only.
    let mut c = a.clone();
    c.ddpg.preactivation_penalty = 7.0;
    c.ppo.lr = 1e-2;
    assert_eq!(run_key(&a), run_key(&c));
    c.sac.lr_actor = 1e-2;
    assert_ne!(run_key(&a), run_key(&c));
    let mut d = a.clone();
    d.run.algo = Algo::Ddpg;
    let mut e = d.clone();
    e.sac.lr_actor = 1e-2;
    assert_eq!(run_key(&d), run_key(&e));
    e.ddpg.preactivation_penalty = 7.0;
    assert_ne!(run_key(&d), run_key(&e));
    // The shared default point of two sweeps is one run.
    let f6 = figure(FigureId::Fig6, Budget::Smoke).unwrap();
    let f7b = figure(FigureId::Fig7b, Budget::Smoke).unwrap();
    let key = |f: &Figure, x: f64| match &f.points.iter().find(|p| p.x == x).unwrap().source {
        Source::Runs(c) => run_key(&c[0]),
        Source::Reference(..) => unreachable!(),
    };
    assert_eq!(key(&f6, 40.0), key(&f7b, 20.0));
}

#[test]
fn the_phase_search_keys_only_the_runs_that_search() {
    use aris_env::{PhaseDesign, PhaseSearch};
    let a = RunConfig::recipe(Budget::Smoke);
    let mut b = a.clone();
    b.env.mdp.phase_search = PhaseSearch::issue_21();
    assert_eq!(run_key(&a), run_key(&b), "learned phases do not search");
    let (mut h, mut h21) = (a.clone(), b.clone());
    h.env.mdp.phases = PhaseDesign::Optimized;
    h21.env.mdp.phases = PhaseDesign::Optimized;
    assert_ne!(run_key(&h), run_key(&h21));
    // A hybrid run written before the key existed was trained by issue 21's search.
    let dir = crate::testing::scratch("aris-phase-search-key");
    let older: String = config_file_text(&h)
        .lines()
        .filter(|l| !l.starts_with("phase_search"))
        .map(|l| format!("{l}\n"))
        .collect();
    assert_ne!(older, config_file_text(&h), "the test drops a line that exists");
    std::fs::write(dir.join("config.toml"), older).unwrap();
    let (_, read) = read_run_file(&dir).unwrap();
    assert_eq!(read.env.mdp.phase_search, PhaseSearch::issue_21());
    assert_eq!(run_key(&read), run_key(&h21));
    std::fs::write(dir.join("config.toml"), config_file_text(&h)).unwrap();
    assert_eq!(run_key(&read_run_file(&dir).unwrap().1), run_key(&h));
}

#[test]
fn the_update_path_keys_the_sac_and_ddpg_runs() {
    let mut d = RunConfig::recipe(Budget::Smoke);
    d.run.algo = Algo::Ddpg;
    let mut e = d.clone();
    e.ddpg.update = aris_rl::UpdatePath::Autodiff;
    assert_ne!(run_key(&d), run_key(&e));
    e.sac.update = aris_rl::UpdatePath::Autodiff;
    e.ddpg.update = d.ddpg.update;
    assert_eq!(run_key(&d), run_key(&e), "SAC's path does not key a DDPG run");
    let a = RunConfig::recipe(Budget::Smoke);
    assert_eq!(a.sac.update, aris_rl::UpdatePath::Fused, "the default path");
    let mut b = a.clone();
    b.sac.update = aris_rl::UpdatePath::Autodiff;
    assert_ne!(run_key(&a), run_key(&b));
    // A run written before the key existed was trained by autodiff.
    let dir = crate::testing::scratch("aris-update-key");
    let text = config_file_text(&a);
    let older: String = text
        .lines()
        .filter(|l| !l.starts_with("update = "))
        .map(|l| format!("{l}\n"))
        .collect();
    assert_eq!(
        text.lines().count(),
        older.lines().count() + 2,
        "the test drops sac's and ddpg's line"
    );
    std::fs::write(dir.join("config.toml"), older).unwrap();
    let (_, read) = read_run_file(&dir).unwrap();
    assert_eq!(read.sac.update, aris_rl::UpdatePath::Autodiff);
    assert_eq!(read.ddpg.update, aris_rl::UpdatePath::Autodiff);
    assert_eq!(run_key(&read), run_key(&b));
}

/// A run filed under the key an older version gave it (its config.toml lacks a setting
/// added since) moves to its key now; a second pass moves nothing; a directory without a
/// readable configuration stays.
#[test]
fn rekey_refiles_runs_under_the_current_key() {
    let results = crate::testing::scratch("aris-rekey");
    // A DDPG run on the paper's settings, whose configuration predates the pre-tanh penalty.
    let mut config = RunConfig::default();
    config.run.algo = Algo::Ddpg;
    let text = config.to_toml_string();
    let older: String = text
        .lines()
        .filter(|l| !l.starts_with("preactivation_penalty"))
        .map(|l| format!("{l}\n"))
        .collect();
    assert_ne!(older, text, "the test drops a line that exists");
    let old = results.join("runs").join("00000000000000aa");
    std::fs::create_dir_all(&old).unwrap();
    std::fs::write(
        old.join("config.toml"),
        format!("# aris model version {}\n{older}", aris_env::MODEL_VERSION),
    )
    .unwrap();
    std::fs::write(old.join("summary.json"), "{}").unwrap();
    let broken = results.join("runs").join("00000000000000bb");
    std::fs::create_dir_all(&broken).unwrap();
    // A run of another model version: never re-filed, whatever its configuration.
    let stale = results.join("runs").join("00000000000000cc");
    std::fs::create_dir_all(&stale).unwrap();
    std::fs::write(stale.join("config.toml"), format!("# aris model version 999\n{text}")).unwrap();
    // The same old configuration in a run a process is training (it holds the lock).
    let busy = results.join("runs").join("00000000000000dd");
    std::fs::create_dir_all(&busy).unwrap();
    std::fs::copy(old.join("config.toml"), busy.join("config.toml")).unwrap();
    let lock = std::fs::File::create(busy.join(crate::run_dir::LOCK)).unwrap();
    lock.lock().unwrap();
    let r = rekey_runs(&results).unwrap();
    assert_eq!((r.moved, r.kept, r.skipped.len()), (1, 0, 3), "{r:?}");
    assert!(r.skipped[1].contains("trained by model version 999"), "{r:?}");
    assert!(
        r.skipped[2].contains("00000000000000dd: a process is training it"),
        "{r:?}"
    );
    drop(lock);
    std::fs::remove_dir_all(&busy).unwrap();
    let now = run_dir(&results, &config);
    assert_eq!(
        std::fs::read_to_string(now.join("config.toml")).unwrap(),
        config_file_text(&config)
    );
    assert!(now.join("summary.json").exists() && !old.exists() && broken.exists() && stale.exists());
    let again = rekey_runs(&results).unwrap();
    assert_eq!((again.moved, again.kept), (0, 1));
}

#[test]
fn reference_evaluations_are_cached_by_what_they_depend_on() {
    let dir = crate::testing::scratch("aris-refs");
    let config = RunConfig::recipe(Budget::Smoke);
    let cem = Budget::Smoke.cem();
    let first = reference_evaluation(&dir, Reference::Hover, &config, &cem).unwrap();
    let cache = reference_cache(&dir, Reference::Hover, &config, &cem);
    assert!(cache.exists(), "{cache:?}");
    // A second call reads the file: doctor it and see the doctored value come back.
    let text = std::fs::read_to_string(&cache).unwrap();
    let doctored = text.replace(&crate::rows::num(first.mean_sum_rate), "12345");
    assert_ne!(text, doctored);
    std::fs::write(&cache, doctored).unwrap();
    let again = reference_evaluation(&dir, Reference::Hover, &config, &cem).unwrap();
    assert_eq!(again.mean_sum_rate, 12345.0);
    assert_eq!(again.episodes, first.episodes);
    // Another reference, environment or episode count has another key.
    let mut other = config.clone();
    other.env.scenario.height_m = 150.0;
    let mut more = config.clone();
    more.run.eval_episodes += 1;
    for key in [
        reference_cache(&dir, Reference::GoToBestFixed, &config, &cem),
        reference_cache(&dir, Reference::Hover, &other, &cem),
        reference_cache(&dir, Reference::Hover, &more, &cem),
        reference_cache(&dir, Reference::Hover, &config, &CemOptions::default()),
    ] {
        assert_ne!(key, cache);
    }
    // A damaged cache file is recomputed, not trusted.
    std::fs::write(&cache, "garbage").unwrap();
    assert_eq!(
        reference_evaluation(&dir, Reference::Hover, &config, &cem).unwrap(),
        first
    );
}
