//! The cost of what is missing, before the spend (`cargo xtask reproduce --plan`): per figure
//! the runs still to train and their estimated core-hours from measured training speeds.

use super::cache::missing_runs;
use super::catalog::Figure;
use crate::config::{Algo, RunConfig};
use crate::error::ExpError;
use aris_env::PhaseDesign;
use std::collections::BTreeSet;
use std::path::Path;

/// The benchmark file the speeds come from (one `cargo xtask bench --json` run on the 2-core
/// machine, one core per job).
pub const SPEED_SOURCE: &str = "results/bench/bench-2026-12-17-phase-search.json";

/// Measured costs, seconds: a seed-step of SAC-PER training on the recipe's environment at
/// each network size (environment step, prioritized sample and update), and an environment
/// step with and without the per-slot phase search.
#[derive(Debug, Clone, PartialEq)]
pub struct Speeds {
    /// `rl/population_step/64x64_b64/S5` ÷ 5: a member's step in a population of five.
    pub quick_seed_step_s: f64,
    /// `rl/population_step/256x256_b256/S1`: paper-size runs train one per population.
    pub paper_seed_step_s: f64,
    /// `env/step/hybrid-phase-search` − `env/step/paper`: what the search adds to a step (at
    /// N̄ = 4; scaled linearly with the sub-surfaces).
    pub search_extra_s: f64,
}

impl Speeds {
    /// The speeds of a `cargo xtask bench --json` file.
    pub fn read(path: &Path) -> Result<Self, ExpError> {
        let text = std::fs::read_to_string(path).map_err(|e| ExpError::io(path, e))?;
        let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| ExpError::io(path, e.to_string()))?;
        let get = |k: &str| {
            v["medians_s"][k]
                .as_f64()
                .ok_or_else(|| ExpError::io(path, format!("has no median `{k}`")))
        };
        Ok(Self {
            quick_seed_step_s: get("rl/population_step/64x64_b64/S5")? / 5.0,
            paper_seed_step_s: get("rl/population_step/256x256_b256/S1")?,
            search_extra_s: get("env/step/hybrid-phase-search")? - get("env/step/paper")?,
        })
    }

    /// The estimated training seconds of one run of `c` on one core (PPO is costed as SAC-PER
    /// of its width; evaluations during training are not counted).
    pub fn run_seconds(&self, c: &RunConfig) -> f64 {
        let wide = match c.run.algo {
            Algo::Ddpg => c.ddpg.hidden.iter().any(|&h| h > 128),
            Algo::Ppo => c.ppo.hidden.iter().any(|&h| h > 128),
            Algo::SacPer | Algo::Sac => c.sac.hidden.iter().any(|&h| h > 128),
        };
        let mut step = if wide {
            self.paper_seed_step_s
        } else {
            self.quick_seed_step_s
        };
        if c.env.mdp.phases == PhaseDesign::Optimized {
            step += self.search_extra_s * (c.env.n_subsurfaces() * c.env.scheme.n_aris) as f64 / 4.0;
        }
        c.run.steps as f64 * step
    }
}

/// One figure's missing work.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanRow {
    /// The figure.
    pub figure: String,
    /// Runs still to train (not counted again when an earlier figure of the plan has them).
    pub runs: usize,
    /// Their estimated core-hours.
    pub core_hours: f64,
}

/// Per figure, the runs still missing under `results` (each counted once, by the first figure
/// that needs it) and their estimated core-hours.
pub fn plan(figs: &[Figure], results: &Path, speeds: &Speeds) -> Vec<PlanRow> {
    let mut seen = BTreeSet::new();
    figs.iter()
        .map(|f| {
            let mut row = PlanRow {
                figure: f.id.to_string(),
                runs: 0,
                core_hours: 0.0,
            };
            for (dir, c) in missing_runs(f, results) {
                if seen.insert(dir) {
                    row.runs += 1;
                    row.core_hours += speeds.run_seconds(&c) / 3600.0;
                }
            }
            row
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::budget::Budget;
    use crate::figures::{FigureId, figure};

    #[test]
    fn a_plan_counts_each_missing_run_once_and_costs_it_by_size_and_design() {
        let speeds = Speeds {
            quick_seed_step_s: 1e-3,
            paper_seed_step_s: 1e-2,
            search_extra_s: 1e-3,
        };
        let mut c = RunConfig::recipe(Budget::Quick);
        assert!((speeds.run_seconds(&c) - 30.0).abs() < 1e-9, "30 000 steps at 1 ms");
        c.env.mdp.phases = PhaseDesign::Optimized;
        assert!(
            (speeds.run_seconds(&c) - 60.0).abs() < 1e-9,
            "the search doubles it at N = 40"
        );
        let paper = RunConfig::recipe(Budget::Paper);
        assert!(
            (speeds.run_seconds(&paper) - 1500.0).abs() < 1e-6,
            "150 000 steps at 10 ms"
        );
        let empty = std::env::temp_dir().join(format!("aris-plan-{}", std::process::id()));
        let figs = [
            figure(FigureId::Fig4a, Budget::Smoke).unwrap(),
            figure(FigureId::Fig4c, Budget::Smoke).unwrap(),
        ];
        let rows = plan(&figs, &empty, &speeds);
        assert_eq!(rows[0].runs, missing_runs(&figs[0], &empty).len());
        assert_eq!(rows[1].runs, 0, "fig4c's seeds are fig4a's SAC-PER runs");
        assert!(rows[0].core_hours > 0.0);
    }
}
