//! The figures' caches: a run directory per resolved configuration (`results/runs/{key}`),
//! a reference evaluation per everything it depends on (`results/refs/{key}.csv`), re-filing
//! runs under the keys of this version, and the job lines of the runs still missing.
//!
//! Invariant: a key hashes the model version ([`aris_env::MODEL_VERSION`]) and everything the
//! result depends on, so a cached result is reused only where recomputing it would give the
//! same numbers.

use super::points::{Figure, Point, Source};
use crate::config::RunConfig;
use crate::error::ExpError;
use crate::policy_eval::eval_seeds;
use crate::rows::{ReferenceCacheRow, read_rows, write_rows};
use crate::run::{config_file_text, read_run_file};
use crate::run_dir::RunDir;
use crate::tables::write_atomic;
use aris_env::references::{CemOptions, Evaluation, GoToBestOptions, Reference};
use aris_env::{ArisEnv, EnvRole, PhaseSearch};
use std::path::{Path, PathBuf};

/// The stable name of a run: 16 hex digits of the FNV-1a hash of its `config.toml` text (the
/// model version line, [`aris_env::MODEL_VERSION`], and the resolved configuration) with the
/// sections of the learners it does not train at their defaults, so that one learner's
/// settings (the recipe's `[ddpg]`, say) do not change the other learners' runs, and a run of
/// an older model is never found.
pub fn run_key(config: &RunConfig) -> String {
    fnv(&config_file_text(&config.keyed()))
}

/// 64-bit FNV-1a of `text`, as 16 hex digits.
fn fnv(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Where a reference's evaluation is cached: `results/refs/{key}.csv`, the key hashing
/// everything the evaluation depends on (the model version, the reference and its search
/// settings, the environment, the evaluation episodes and the planner's settings).
pub fn reference_cache(results: &Path, r: Reference, config: &RunConfig, cem: &CemOptions) -> PathBuf {
    let text = format!(
        "model {}\n{}\n{:?}\n{:?}\n{:?}\n{:?}\n{}\n{}",
        aris_env::MODEL_VERSION,
        r.id(),
        GoToBestOptions::default(),
        GoToBestOptions::fixed_phases(),
        PhaseSearch::default(),
        cem,
        config.run.eval_episodes,
        config.env.to_toml_string()
    );
    results.join("refs").join(format!("{}.csv", fnv(&text)))
}

/// The cached evaluation at `path`, if it is one of reference `r` (a damaged or foreign file
/// is recomputed, not trusted).
fn read_reference(path: &Path, r: Reference) -> Option<Evaluation> {
    let rows: Vec<ReferenceCacheRow> = read_rows(path).ok()?;
    match rows.as_slice() {
        [row] if row.reference == r.id() => Some(Evaluation {
            episodes: row.episodes,
            mean_sum_rate: row.mean_sum_rate,
            std_sum_rate: row.std_sum_rate,
            mean_return: row.mean_return,
            mean_energy_j: row.mean_energy_j,
            mean_violations: row.mean_violations,
        }),
        _ => None,
    }
}

fn write_reference(path: &Path, r: Reference, e: &Evaluation) -> Result<(), ExpError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| ExpError::io(dir, e))?;
    }
    let row = ReferenceCacheRow {
        reference: r.id().to_string(),
        episodes: e.episodes,
        mean_sum_rate: e.mean_sum_rate,
        std_sum_rate: e.std_sum_rate,
        mean_return: e.mean_return,
        mean_energy_j: e.mean_energy_j,
        mean_violations: e.mean_violations,
    };
    write_rows(path, &[row])
}

/// Evaluates reference `r` on `config`'s environment (in its evaluation role, on the run's
/// evaluation seeds), or reads it from the cache.
pub(crate) fn reference_evaluation(
    results: &Path,
    r: Reference,
    config: &RunConfig,
    cem: &CemOptions,
) -> Result<Evaluation, ExpError> {
    let cache = reference_cache(results, r, config, cem);
    if let Some(e) = read_reference(&cache, r) {
        return Ok(e);
    }
    let env = ArisEnv::with_role(config.env.clone(), EnvRole::Evaluate)?;
    let seeds = eval_seeds(config.run.eval_episodes);
    let e = r.evaluate(&env, &seeds, cem)?.evaluation;
    write_reference(&cache, r, &e)?;
    Ok(e)
}

/// The run directory of `config` under `results`.
pub fn run_dir(results: &Path, config: &RunConfig) -> PathBuf {
    results.join("runs").join(run_key(config))
}

/// What [`rekey_runs`] did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rekeyed {
    /// Runs moved to the key of their configuration as this version reads it.
    pub moved: usize,
    /// Runs already under that key.
    pub kept: usize,
    /// Directories left where they are, with the reason.
    pub skipped: Vec<String>,
}

/// Re-files the run directories under `results/runs` whose configuration, read by this
/// version, has another key, and rewrites their `config.toml` as this version writes it.
///
/// A key hashes the resolved configuration ([`run_key`]), so a version that adds a setting
/// changes every key although no run changes: a new setting's default keeps the behaviour before it
/// (docs/rl.md), and a stored `config.toml` lists every value the run used. Physics or MDP
/// changes bump [`aris_env::MODEL_VERSION`] instead, which is part of the key: a run of
/// another model version is never re-filed. A directory whose `config.toml` is missing or
/// does not parse, whose model version is not this build's, whose new key is taken, or which
/// a process is training (it holds the run's lock), stays where it is and is listed in
/// [`Rekeyed::skipped`].
pub fn rekey_runs(results: &Path) -> Result<Rekeyed, ExpError> {
    let runs = results.join("runs");
    let mut out = Rekeyed::default();
    let Ok(entries) = std::fs::read_dir(&runs) else {
        return Ok(out);
    };
    let mut dirs: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    for dir in dirs {
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        // Moving a run that a process is training would break that process's next write.
        if RunDir::new(&dir).in_training() {
            out.skipped.push(format!(
                "runs/{name}: a process is training it; rekey again when it stops"
            ));
            continue;
        }
        let config = match read_run_file(&dir) {
            Ok((v, c)) if v == aris_env::MODEL_VERSION => c,
            Ok((v, _)) => {
                out.skipped.push(format!(
                    "runs/{name}: trained by model version {v}, not this build's {}",
                    aris_env::MODEL_VERSION
                ));
                continue;
            }
            Err(e) => {
                out.skipped.push(format!("runs/{name}: {e}"));
                continue;
            }
        };
        let key = run_key(&config);
        if key == name {
            out.kept += 1;
            continue;
        }
        let target = runs.join(&key);
        if target.exists() {
            out.skipped.push(format!("runs/{name}: its key {key} is taken"));
            continue;
        }
        RunDir::new(&dir).write_config(&config)?;
        std::fs::rename(&dir, &target).map_err(|e| ExpError::io(&target, e))?;
        out.moved += 1;
    }
    Ok(out)
}

pub(crate) fn finished(dir: &Path) -> bool {
    RunDir::new(dir).read_summary().is_ok_and(|s| s.finished)
}

/// The training runs of `fig` that have not finished, without duplicates.
pub fn missing_runs(fig: &Figure, results: &Path) -> Vec<(PathBuf, RunConfig)> {
    missing_points(fig, results)
        .into_iter()
        .map(|(dir, c, _)| (dir, c.clone()))
        .collect()
}

/// [`missing_runs`] with the point each run belongs to (its first, where several share it).
pub(crate) fn missing_points<'f>(fig: &'f Figure, results: &Path) -> Vec<(PathBuf, &'f RunConfig, &'f Point)> {
    let mut out: Vec<(PathBuf, &RunConfig, &Point)> = Vec::new();
    for p in &fig.points {
        if let Source::Runs(configs) = &p.source {
            for c in configs {
                let dir = run_dir(results, c);
                if !finished(&dir) && !out.iter().any(|(d, ..)| *d == dir) {
                    out.push((dir, c, p));
                }
            }
        }
    }
    out
}

/// The missing runs grouped into population jobs: runs whose configurations differ only in
/// `run.seed` form one job (at most [`max_members`](crate::run::max_members) runs), in the order
/// their first run appears.
pub fn population_jobs(missing: Vec<(PathBuf, RunConfig)>) -> Vec<Vec<(PathBuf, RunConfig)>> {
    let mut groups: Vec<(String, Vec<(PathBuf, RunConfig)>)> = Vec::new();
    for (dir, config) in missing {
        let mut k = config.keyed();
        k.run.seed = 0;
        let k = k.to_toml_string();
        let most = crate::run::max_members(&config);
        match groups.iter_mut().find(|g| g.0 == k && g.1.len() < most) {
            Some(g) => g.1.push((dir, config)),
            None => groups.push((k, vec![(dir, config)])),
        }
    }
    groups.into_iter().map(|g| g.1).collect()
}

/// Writes one self-contained shell command per population job of the figures' missing runs to
/// `file`: each runs `program` (the built xtask binary, so a job needs neither cargo nor its
/// build lock) and trains a point's seeds as one population, every run into its own directory
/// (resuming where a checkpoint is there), so the lines can run in any order, in parallel, as
/// a Slurm array or as Ray tasks (docs/cluster.md). Returns the number of runs.
pub fn emit_jobs(figs: &[Figure], results: &Path, file: &Path, program: &Path) -> Result<usize, ExpError> {
    let jobs_dir = results.join("jobs");
    std::fs::create_dir_all(&jobs_dir).map_err(|e| ExpError::io(&jobs_dir, e))?;
    let mut missing: Vec<(PathBuf, RunConfig)> = Vec::new();
    for fig in figs {
        for (dir, config) in missing_runs(fig, results) {
            if !missing.iter().any(|(d, _)| *d == dir) {
                missing.push((dir, config));
            }
        }
    }
    let n = missing.len();
    let mut lines = String::new();
    for group in population_jobs(missing) {
        let (_, config) = &group[0];
        let key = run_key(config);
        let cfg = jobs_dir.join(format!("{key}.toml"));
        write_atomic(&cfg, config_file_text(config).as_bytes())?;
        lines += &format!("{} train --config {}", shell_path(program), shell_path(&cfg));
        if group.len() > 1 {
            let seeds: Vec<String> = group.iter().map(|(_, c)| c.run.seed.to_string()).collect();
            lines += &format!(" --seeds {}", seeds.join(","));
        }
        for (dir, _) in &group {
            lines += &format!(" --run-dir {}", shell_path(dir));
        }
        lines.push('\n');
    }
    write_atomic(file, lines.as_bytes())?;
    Ok(n)
}

fn shell_path(p: &Path) -> String {
    let s = p.display().to_string();
    if s.chars().all(|c| c.is_ascii_alphanumeric() || "/._-+".contains(c)) {
        s
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests;
