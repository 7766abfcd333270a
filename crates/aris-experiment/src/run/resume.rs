//! How a sitting starts: a fresh run directory (its `config.toml` and an empty `metrics.csv`),
//! or a run directory's checkpoint with the rows logged up to it (rows and evaluations logged
//! after it, by a sitting killed between checkpoints, are dropped and trained again).

use super::Start;
use crate::config::RunConfig;
use crate::error::ExpError;
use crate::rows::{MetricsRow, write_rows};
use crate::run_dir::{RunDir, check_model_version, read_run_file};
use aris_env::ArisEnv;
use aris_rl::{AnyAgent, Population};
use std::path::PathBuf;

/// One run opened for training: its configuration and directory, its metrics so far, and its
/// agent when it resumes from a checkpoint (a fresh run's agent is built with its group).
pub(super) struct Opened {
    pub(super) config: RunConfig,
    pub(super) run_dir: PathBuf,
    pub(super) agent: Option<AnyAgent>,
    pub(super) rows: Vec<MetricsRow>,
}

impl Opened {
    /// A new run in the (created, empty) `run_dir`: its `config.toml` and an empty metrics file.
    fn fresh(config: RunConfig, run_dir: PathBuf) -> Result<Self, ExpError> {
        RunDir::new(&run_dir).write_config(&config)?;
        write_rows::<MetricsRow>(&RunDir::new(&run_dir).metrics_file(), &[])?;
        Ok(Opened {
            config,
            run_dir,
            agent: None,
            rows: Vec::new(),
        })
    }
}

/// Checks a start's configuration (or, to resume, its run directory's) without writing.
pub(super) fn check_start(start: &Start) -> Result<(), ExpError> {
    match start {
        // Its memory is checked with the runs trained beside it (`train_many`).
        Start::Fresh { config, .. } | Start::At { config, .. } => config.validate(),
        Start::Resume { run_dir, steps } => {
            let (version, _) = read_run_file(run_dir)?;
            check_model_version(run_dir, version)?;
            if *steps == Some(0) {
                return Err(ExpError::Invalid {
                    field: "--steps".into(),
                    value: "0".into(),
                    rule: "must be at least 1".into(),
                });
            }
            Ok(())
        }
    }
}

/// Sets up a fresh run directory or reopens one to resume.
pub(super) fn open(start: Start) -> Result<Opened, ExpError> {
    match start {
        Start::Fresh { config, out_root } => {
            let config = *config;
            config.validate()?;
            ArisEnv::new(config.env.clone())?;
            let name = format!(
                "{}__{}__{}__{}",
                config.env.scheme.name,
                config.run.algo,
                config.run.seed,
                utc_timestamp()
            );
            std::fs::create_dir_all(&out_root).map_err(|e| ExpError::io(&out_root, e))?;
            let mut run_dir = out_root.join(&name);
            let mut k = 2;
            while run_dir.exists() {
                run_dir = out_root.join(format!("{name}-{k}"));
                k += 1;
            }
            std::fs::create_dir(&run_dir).map_err(|e| ExpError::io(&run_dir, e))?;
            Opened::fresh(config, run_dir)
        }
        Start::At { config, run_dir } => {
            let config = *config;
            config.validate()?;
            if RunDir::new(&run_dir).checkpoint_file().exists() {
                let (version, existing) = read_run_file(&run_dir)?;
                check_model_version(&run_dir, version)?;
                if existing.keyed() != config.keyed() {
                    return Err(ExpError::io(
                        &run_dir,
                        "holds a run of another configuration; remove it or choose another directory",
                    ));
                }
                return open(Start::Resume { run_dir, steps: None });
            }
            ArisEnv::new(config.env.clone())?;
            std::fs::create_dir_all(&run_dir).map_err(|e| ExpError::io(&run_dir, e))?;
            Opened::fresh(config, run_dir)
        }
        Start::Resume { run_dir, steps } => {
            let (version, mut config) = read_run_file(&run_dir)?;
            check_model_version(&run_dir, version)?;
            if let Some(steps) = steps {
                if steps == 0 {
                    return Err(ExpError::Invalid {
                        field: "--steps".into(),
                        value: "0".into(),
                        rule: "must be at least 1".into(),
                    });
                }
                config.run.steps = steps;
            }
            let checkpoint = RunDir::new(&run_dir).checkpoint_file();
            if !checkpoint.exists() {
                return Err(ExpError::io(&checkpoint, "no checkpoint to resume from"));
            }
            let agent = AnyAgent::load(config.run.algo, &checkpoint, config.backend()?)?;
            eprintln!(
                "{}: resuming from its checkpoint at step {} of {}",
                run_dir.display(),
                agent.steps(),
                config.run.steps
            );
            // Episodes logged after the checkpoint (a crash between two checkpoints) are
            // trained again, so their rows go.
            let mut rows = RunDir::new(&run_dir).read_metrics()?;
            rows.retain(|r| r.episode <= agent.episodes());
            write_rows(&RunDir::new(&run_dir).metrics_file(), &rows)?;
            let mut evals = RunDir::new(&run_dir).read_evals()?;
            if evals.iter().any(|e| e.step > agent.steps()) {
                evals.retain(|e| e.step <= agent.steps());
                write_rows(&RunDir::new(&run_dir).evals_file(), &evals)?;
            }
            if steps.is_some() {
                RunDir::new(&run_dir).write_config(&config)?;
            }
            Ok(Opened {
                config,
                run_dir,
                agent: Some(agent),
                rows,
            })
        }
    }
}

/// `YYYYMMDDTHHMMSSZ` for now.
fn utc_timestamp() -> String {
    let t = time::OffsetDateTime::now_utc();
    format!(
        "{:04}{:02}{:02}T{:02}{:02}{:02}Z",
        t.year(),
        u8::from(t.month()),
        t.day(),
        t.hour(),
        t.minute(),
        t.second()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_timestamps_are_compact_iso_utc() {
        let t = utc_timestamp();
        assert_eq!(t.len(), 16, "{t}");
        assert!(
            t.starts_with("20") && t.as_bytes()[8] == b'T' && t.ends_with('Z'),
            "{t}"
        );
        assert!(
            t[..8].bytes().chain(t[9..15].bytes()).all(|b| b.is_ascii_digit()),
            "{t}"
        );
    }
}
