//! The readers of user-given and on-disk text, fed arbitrary and mutated input: the run
//! configuration (TOML and `--set`) and the CSV files (metrics, evaluations, figures, seeds,
//! curves, trajectories). Each gives a value or an error, never a panic.

use aris_experiment::{Budget, CurveRow, EvalPoint, FigureRow, MetricsRow, RunConfig, SeedRow, TrajectoryRow};
use aris_experiment::{read_csv, read_rows};
use proptest::prelude::*;
use std::path::PathBuf;

fn cases() -> u32 {
    std::env::var("ARIS_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(400)
}

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("aris-fuzz-{name}-{}.csv", std::process::id()))
}

/// The recipe's own TOML, the text every mutation starts from.
fn recipe_toml() -> String {
    RunConfig::recipe(Budget::Smoke).to_toml_string()
}

/// A valid CSV of each kind, as written by the crate's own writers (its header and a row).
fn csv_samples() -> Vec<String> {
    [
        "figure,series,x,mean_sum_rate,ci_low,ci_high,seeds,feasible,feasible_seeds,episodes,mean_return,mean_energy_j,mean_violations,steps,source\n\
         fig6,SAC-PER,40.0,1994.3,1935.3,2039.1,5,true,5,25,1994.3,8473.5,0.0,30000,runs/a\n",
        "episode,step,return,ep_rew_mean,sum_rate,energy_j,violations,critic_loss,actor_loss,ent_coef,ent_coef_loss,fps,wall_s\n\
         1,60,588.73,588.73,788.73,8981.51,10,0.0,0.0,0.0,0.0,10036.57,0.006\n",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// Replaces the `len` characters at `at` (wrapped to the text) with `with`.
fn splice(text: &str, at: usize, len: usize, with: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let at = at % (chars.len() + 1);
    let end = (at + len).min(chars.len());
    chars[..at]
        .iter()
        .chain(with.chars().collect::<Vec<_>>().iter())
        .chain(chars[end..].iter())
        .collect()
}

fn read_all(path: &std::path::Path) {
    let _ = read_csv(path);
    let _ = read_rows::<MetricsRow>(path);
    let _ = read_rows::<EvalPoint>(path);
    let _ = read_rows::<FigureRow>(path);
    let _ = read_rows::<SeedRow>(path);
    let _ = read_rows::<CurveRow>(path);
    let _ = read_rows::<TrajectoryRow>(path);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_configuration_text_gives_a_value_or_an_error(text in ".{0,400}") {
        let _ = RunConfig::resolve(&RunConfig::recipe(Budget::Smoke), Some(&text), &[]);
    }

    #[test]
    fn mutated_configuration_files_give_a_value_or_an_error(
        edits in prop::collection::vec((any::<usize>(), 0usize..12, "[-+.e0-9a-z\"\\[\\]={}, \n]{0,12}"), 1..5)
    ) {
        let mut text = recipe_toml();
        for (at, len, with) in &edits {
            text = splice(&text, *at, *len, with);
        }
        let _ = RunConfig::resolve(&RunConfig::recipe(Budget::Smoke), Some(&text), &[]);
    }

    #[test]
    fn arbitrary_overrides_give_a_value_or_an_error(
        sets in prop::collection::vec(
            prop_oneof![
                ".{0,40}",
                ("(run|sac|ddpg|ppo|env|scenario|uav|mdp|seeds)(\\.[a-z_]{1,16}){0,3}", ".{0,20}")
                    .prop_map(|(k, v)| format!("{k}={v}")),
            ],
            1..4,
        )
    ) {
        let _ = RunConfig::resolve(&RunConfig::recipe(Budget::Smoke), None, &sets);
    }

    #[test]
    fn arbitrary_and_mutated_csv_files_give_rows_or_an_error(
        which in 0usize..2,
        edits in prop::collection::vec((any::<usize>(), 0usize..8, "[,\"\n\r0-9a-z.eE+-]{0,8}"), 0..5),
        raw in prop::collection::vec(any::<u8>(), 0..200),
    ) {
        let path = temp(&format!("csv-{which}"));
        let mut text = csv_samples()[which].clone();
        for (at, len, with) in &edits {
            text = splice(&text, *at, *len, with);
        }
        std::fs::write(&path, &text).unwrap();
        read_all(&path);
        std::fs::write(&path, &raw).unwrap();
        read_all(&path);
    }
}
