//! Tuning every learner alike (issue 34): the same search budget for each — a number of
//! configurations, each trained on the same training seeds at one budget — chosen on fading
//! seeds of their own, never the evaluation seeds nor the selection seeds that pick
//! `best.ckpt`.
//!
//! A learner's search space is a table ([`search_space`]): each dimension a configuration key
//! and the values it may take. Candidate 0 is the configuration as given (the recipe, the
//! incumbent); candidates 1.. draw every dimension from a fixed stream, so a search is the same
//! on every machine. Each candidate's seeds train as one population into
//! `OUT/runs/c{index}/seed{seed}/`, a run directory that is a function of the candidate (a run
//! already finished there is not trained again, so an interrupted search resumes), and its
//! policy (best.ckpt, as `cargo xtask eval` takes it) is scored by its mean return over
//! `episodes` deterministic episodes on the tuning seeds [`TUNING_SEED_BASE`] + i. The chosen
//! candidate is the feasible one (every seed within the figures' rule, `config::feasible`:
//! ≤ 0.1 violations per episode and the energy budget) with the highest mean score over its seeds; `OUT/tuning.csv` holds every candidate.

use crate::config::{Algo, RunConfig};
use crate::error::ExpError;
use crate::policy_eval::evaluate_on_seeds;
use crate::run::{Progress, Start, train_many};
use crate::run_dir::RunDir;
use crate::tables::write_atomic;
use aris_rl::AnyAgent;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// Fading seeds of the tuning evaluations start here: outside the training seeds (`seed + e`),
/// the evaluation seeds (`EVAL_SEED_BASE`), the selection seeds (`SELECTION_SEED_BASE`) and the
/// fresh seeds from 3 000 000 on which the recipe was checked once (docs/rl.md, "Protocol").
pub const TUNING_SEED_BASE: u64 = 4_000_000;

/// The values a dimension may take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Values {
    /// Log-uniform between the two bounds.
    LogUniform(f64, f64),
    /// One of the listed values, each as likely.
    OneOf(&'static [f64]),
}

/// One dimension of a search space: a configuration key and its values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dimension {
    /// The key as `--set` takes it, e.g. `sac.lr_actor`.
    pub key: &'static str,
    /// Its values.
    pub values: Values,
    /// Whether the key takes an integer.
    pub integer: bool,
}

const fn real(key: &'static str, values: Values) -> Dimension {
    Dimension {
        key,
        values,
        integer: false,
    }
}

const GAMMAS: Values = Values::OneOf(&[0.95, 0.98, 0.99, 0.995]);
const TAUS: Values = Values::OneOf(&[0.002, 0.005, 0.01, 0.02]);
const LR: Values = Values::LogUniform(1e-4, 1e-3);

/// SAC and SAC-PER: the learning rates, γ and τ (and PER's priority exponent).
const SAC: &[Dimension] = &[
    real("sac.lr_actor", LR),
    real("sac.lr_critic", LR),
    real("sac.gamma", GAMMAS),
    real("sac.tau", TAUS),
];
const SAC_PER: &[Dimension] = &[
    real("sac.lr_actor", LR),
    real("sac.lr_critic", LR),
    real("sac.gamma", GAMMAS),
    real("sac.tau", TAUS),
    real("per.beta1", Values::OneOf(&[0.2, 0.4, 0.6, 0.8])),
];
/// DDPG: the learning rates, γ, τ, the exploration noise and the pre-activation penalty.
const DDPG: &[Dimension] = &[
    real("ddpg.lr_actor", LR),
    real("ddpg.lr_critic", LR),
    real("ddpg.gamma", GAMMAS),
    real("ddpg.tau", TAUS),
    real("ddpg.noise_std", Values::OneOf(&[0.1, 0.2, 0.3])),
    real("ddpg.preactivation_penalty", Values::LogUniform(0.3, 10.0)),
];
/// PPO: the learning rate, γ, GAE's λ, the clip, the epochs and the entropy coefficient.
const PPO: &[Dimension] = &[
    real("ppo.lr", LR),
    real("ppo.gamma", GAMMAS),
    real("ppo.gae_lambda", Values::OneOf(&[0.9, 0.95, 0.98])),
    real("ppo.clip", Values::OneOf(&[0.1, 0.2, 0.3])),
    Dimension {
        key: "ppo.n_epochs",
        values: Values::OneOf(&[5.0, 10.0, 20.0]),
        integer: true,
    },
    real("ppo.ent_coef", Values::OneOf(&[0.0, 0.001, 0.01])),
];

/// The search space of `algo` (docs/rl.md, "Tuning every learner alike").
pub fn search_space(algo: Algo) -> &'static [Dimension] {
    match algo {
        Algo::SacPer => SAC_PER,
        Algo::Sac => SAC,
        Algo::Ddpg => DDPG,
        Algo::Ppo => PPO,
    }
}

/// The first `count` candidates of `algo`'s search: candidate 0 no override (the incumbent),
/// the others one `KEY=VALUE` per dimension, drawn from a stream fixed by the learner.
pub fn candidates(algo: Algo, count: usize) -> Vec<Vec<String>> {
    let space = search_space(algo);
    let stream = match algo {
        Algo::SacPer => 1,
        Algo::Sac => 2,
        Algo::Ddpg => 3,
        Algo::Ppo => 4,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(0x7E5E_A4C8_0000 + stream);
    let mut out = vec![Vec::new()];
    for _ in 1..count {
        let sets = space
            .iter()
            .map(|d| {
                let v = match d.values {
                    Values::LogUniform(lo, hi) => (lo.ln() + rng.random::<f64>() * (hi / lo).ln()).exp(),
                    Values::OneOf(list) => list[rng.random_range(0..list.len())],
                };
                // Three significant digits: the value a reader would write.
                let v = if d.integer { v.round() } else { round3(v) };
                if d.integer {
                    format!("{}={}", d.key, v as i64)
                } else {
                    format!("{}={v}", d.key)
                }
            })
            .collect();
        out.push(sets);
    }
    out
}

fn round3(v: f64) -> f64 {
    if v == 0.0 {
        return 0.0;
    }
    let scale = 10f64.powi(2 - v.abs().log10().floor() as i32);
    (v * scale).round() / scale
}

/// What a search needs: the learner's configuration as given (the incumbent), the overrides
/// of each candidate, the training seeds, the tuning episodes and the output folder.
#[derive(Debug, Clone)]
pub struct Search {
    /// The incumbent's configuration (seed and algorithm included).
    pub base: RunConfig,
    /// Each candidate's `KEY=VALUE` overrides ([`candidates`]).
    pub candidates: Vec<Vec<String>>,
    /// Training seeds of every candidate.
    pub seeds: Vec<u64>,
    /// Tuning episodes per run.
    pub episodes: usize,
    /// Where the candidates' runs and `tuning.csv` go.
    pub out: PathBuf,
}

/// One candidate's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Scored {
    /// Its overrides.
    pub sets: Vec<String>,
    /// Each seed's mean return, sum-rate and violations per episode on the tuning seeds.
    pub seeds: Vec<(f64, f64, f64)>,
    /// The mean over seeds of the return.
    pub mean_return: f64,
    /// Every seed kept the limits ([`crate::config::feasible`]: ≤ 0.1 violations per episode,
    /// energy within the budget).
    pub feasible: bool,
    /// The population's training wall time, s.
    pub wall_s: f64,
}

/// What a search leaves: every candidate scored so far, and the chosen one once all are.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchOutcome {
    /// The candidates scored, in order.
    pub scored: Vec<Scored>,
    /// The chosen candidate ([`choose`]); `None` when interrupted before the last.
    pub chosen: Option<usize>,
}

/// Runs (or resumes) the search and writes `tuning.csv` after every candidate. `stop`
/// interrupts training as it does `cargo xtask train` (the interrupted candidate's runs keep
/// their checkpoints and resume on the next call).
pub fn run_search(
    search: &Search,
    stop: &AtomicBool,
    on_progress: &mut dyn FnMut(usize, &Progress),
) -> Result<SearchOutcome, ExpError> {
    let mut scored = Vec::with_capacity(search.candidates.len());
    for (c, sets) in search.candidates.iter().enumerate() {
        let config = RunConfig::resolve(&search.base, None, sets)?;
        let dirs: Vec<PathBuf> = search
            .seeds
            .iter()
            .map(|s| search.out.join("runs").join(format!("c{c}")).join(format!("seed{s}")))
            .collect();
        let starts = search
            .seeds
            .iter()
            .zip(&dirs)
            .filter(|(_, d)| !finished(d))
            .map(|(&seed, d)| {
                let mut config = config.clone();
                config.run.seed = seed;
                Start::At {
                    config: Box::new(config),
                    run_dir: d.clone(),
                }
            })
            .collect::<Vec<_>>();
        let outcomes = train_many(starts, stop, on_progress)?;
        if outcomes.iter().any(|o| o.interrupted) {
            return Ok(SearchOutcome { scored, chosen: None });
        }
        scored.push(score(&config, sets, &dirs, search)?);
        write_table(&search.out.join("tuning.csv"), &scored, None)?;
    }
    let chosen = choose(&scored);
    write_table(&search.out.join("tuning.csv"), &scored, Some(chosen))?;
    Ok(SearchOutcome {
        scored,
        chosen: Some(chosen),
    })
}

/// Whether `dir` holds a finished run.
fn finished(dir: &Path) -> bool {
    RunDir::new(dir).read_summary().is_ok_and(|s| s.finished)
}

/// A candidate's runs scored on the tuning seeds.
fn score(config: &RunConfig, sets: &[String], dirs: &[PathBuf], search: &Search) -> Result<Scored, ExpError> {
    let tuning: Vec<u64> = (0..search.episodes.max(1) as u64)
        .map(|i| TUNING_SEED_BASE + i)
        .collect();
    let mut seeds = Vec::with_capacity(dirs.len());
    let (mut wall_s, mut feasible) = (0.0f64, true);
    for dir in dirs {
        let best = RunDir::new(dir).best_checkpoint_file();
        let checkpoint = if best.exists() {
            best
        } else {
            RunDir::new(dir).checkpoint_file()
        };
        let mut agent = AnyAgent::load(config.run.algo, &checkpoint, config.backend()?)?;
        let e = evaluate_on_seeds(&mut agent, &config.env, &tuning)?;
        feasible &= crate::config::feasible(e.mean_violations, e.mean_energy_j, config);
        seeds.push((e.mean_return, e.mean_sum_rate, e.mean_violations));
        wall_s = wall_s.max(RunDir::new(dir).read_summary()?.wall_time_s);
    }
    let mean_return = seeds.iter().map(|s| s.0).sum::<f64>() / seeds.len().max(1) as f64;
    Ok(Scored {
        sets: sets.to_vec(),
        feasible,
        seeds,
        mean_return,
        wall_s,
    })
}

/// The feasible candidate with the highest mean return (the earlier on a tie), or the highest
/// of all while none is feasible.
pub fn choose(scored: &[Scored]) -> usize {
    let any_feasible = scored.iter().any(|s| s.feasible);
    let mut best = None::<usize>;
    for (i, s) in scored.iter().enumerate() {
        if any_feasible && !s.feasible {
            continue;
        }
        if best.is_none_or(|b| s.mean_return > scored[b].mean_return) {
            best = Some(i);
        }
    }
    best.unwrap_or(0)
}

/// `tuning.csv`: a row per candidate, its overrides, each seed's return, sum-rate and
/// violations, the mean return, feasibility, the wall time and whether it was chosen.
fn write_table(path: &Path, scored: &[Scored], chosen: Option<usize>) -> Result<(), ExpError> {
    let seeds = scored.first().map_or(0, |s| s.seeds.len());
    let mut header = vec!["candidate".to_string(), "sets".to_string()];
    for k in 0..seeds {
        header.extend([
            format!("return_{k}"),
            format!("sum_rate_{k}"),
            format!("violations_{k}"),
        ]);
    }
    header.extend(["mean_return", "feasible", "wall_s", "chosen"].map(String::from));
    let mut text = header.join(",") + "\n";
    for (i, s) in scored.iter().enumerate() {
        let mut row = vec![i.to_string(), format!("\"{}\"", s.sets.join(" "))];
        for &(r, rate, v) in &s.seeds {
            row.extend([format!("{r:.2}"), format!("{rate:.2}"), format!("{v:.2}")]);
        }
        row.extend([
            format!("{:.2}", s.mean_return),
            s.feasible.to_string(),
            format!("{:.0}", s.wall_s),
            (chosen == Some(i)).to_string(),
        ]);
        text += &(row.join(",") + "\n");
    }
    write_atomic(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn candidates_are_the_incumbent_then_draws_inside_the_space_the_same_every_time() {
        for algo in [Algo::SacPer, Algo::Sac, Algo::Ddpg, Algo::Ppo] {
            let c = candidates(algo, 12);
            assert_eq!(c.len(), 12);
            assert!(c[0].is_empty(), "candidate 0 is the incumbent");
            assert_eq!(c, candidates(algo, 12), "the same draws every time");
            let space = search_space(algo);
            for sets in &c[1..] {
                assert_eq!(sets.len(), space.len());
                for (set, d) in sets.iter().zip(space) {
                    let (key, value) = set.split_once('=').unwrap();
                    assert_eq!(key, d.key);
                    let v: f64 = value.parse().unwrap();
                    match d.values {
                        Values::LogUniform(lo, hi) => assert!(v >= lo * 0.995 && v <= hi * 1.005, "{set}"),
                        Values::OneOf(list) => assert!(list.contains(&v), "{set}"),
                    }
                }
            }
            // The draws differ from each other.
            assert_ne!(c[1], c[2]);
        }
    }

    #[test]
    fn every_key_of_every_space_resolves() {
        let base = RunConfig::recipe(crate::budget::Budget::Quick);
        for algo in [Algo::SacPer, Algo::Sac, Algo::Ddpg, Algo::Ppo] {
            for sets in candidates(algo, 4) {
                RunConfig::resolve(&base, None, &sets).unwrap_or_else(|e| panic!("{algo:?} {sets:?}: {e}"));
            }
        }
    }

    #[test]
    fn the_choice_is_the_best_feasible_candidate() {
        let s = |mean_return, feasible| Scored {
            sets: Vec::new(),
            seeds: Vec::new(),
            mean_return,
            feasible,
            wall_s: 0.0,
        };
        assert_eq!(choose(&[s(1.0, true), s(3.0, false), s(2.0, true)]), 2);
        assert_eq!(
            choose(&[s(1.0, false), s(3.0, false)]),
            1,
            "the best while none is feasible"
        );
        assert_eq!(choose(&[s(2.0, true), s(2.0, true)]), 0, "the earlier on a tie");
    }
}
