//! The cost of what is missing, before the spend (`cargo xtask reproduce --plan`): per figure
//! the runs still to train and their estimated core-hours from measured training speeds.

use super::cache::missing_points;
use super::catalog::{Figure, FigureId};
use super::seeds_csv;
use crate::config::{Algo, RunConfig};
use crate::error::ExpError;
use crate::rows::{SeedRow, read_rows};
use aris_env::PhaseDesign;
use std::collections::{BTreeMap, BTreeSet};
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

/// What training cost, from the seed tables a build committed (`results/{id}/{id}_seeds.csv`):
/// each run's share of its population's wall time. A population's members carry its wall time
/// (bit for bit the same value), so a population of S runs that took T seconds on its one core
/// costs T / S per run and T once in all, however many figures use it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PastCosts {
    /// Per run directory (relative to the results folder): core-seconds.
    per_run: BTreeMap<String, f64>,
    /// Per (figure, series, x bits, steps): the runs' core-seconds, summed, and their count.
    per_point: BTreeMap<(String, String, u64, u64), (f64, usize)>,
}

impl PastCosts {
    /// The costs the seed tables under `results` record (figures without one are skipped).
    pub fn read(results: &Path) -> Self {
        let rows: Vec<SeedRow> = FigureId::ALL
            .iter()
            .filter_map(|&id| read_rows::<SeedRow>(&seeds_csv(results, id)).ok())
            .flatten()
            .collect();
        // Distinct runs, then the members of each population (equal wall times).
        let walls: BTreeMap<&str, f64> = rows.iter().map(|r| (r.source.as_str(), r.wall_time_s)).collect();
        let mut members: BTreeMap<u64, usize> = BTreeMap::new();
        for w in walls.values() {
            *members.entry(w.to_bits()).or_default() += 1;
        }
        let share = |w: f64| w / members[&w.to_bits()] as f64;
        let mut costs = Self::default();
        for (src, &w) in &walls {
            costs.per_run.insert(src.to_string(), share(w));
        }
        for r in &rows {
            let e = costs
                .per_point
                .entry((r.figure.clone(), r.series.clone(), r.x.to_bits(), r.steps))
                .or_default();
            e.0 += share(r.wall_time_s);
            e.1 += 1;
        }
        costs
    }

    /// Distinct runs recorded.
    pub fn runs(&self) -> usize {
        self.per_run.len()
    }

    /// Core-seconds of training all recorded runs (each population once).
    pub fn core_seconds(&self) -> f64 {
        self.per_run.values().sum()
    }

    /// The mean core-seconds of one run of a point, when the tables have it at `steps`.
    pub fn run_seconds(&self, figure: FigureId, series: &str, x: f64, steps: u64) -> Option<f64> {
        self.per_point
            .get(&(figure.to_string(), series.to_string(), x.to_bits(), steps))
            .map(|&(sum, n)| sum / n as f64)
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
    /// How many of them are costed from the seed tables (the rest from the benchmark).
    pub from_tables: usize,
}

/// Per figure, the runs still missing under `results` (each counted once, by the first figure
/// that needs it) and their estimated core-hours: a point the committed seed tables record at
/// the same steps costs what its runs took then (the phase search's cost depends on the flight
/// and the channel, which no benchmark row captures), any other from `speeds`.
pub fn plan(figs: &[Figure], results: &Path, speeds: &Speeds, past: &PastCosts) -> Vec<PlanRow> {
    let mut seen = BTreeSet::new();
    figs.iter()
        .map(|f| {
            let mut row = PlanRow {
                figure: f.id.to_string(),
                runs: 0,
                core_hours: 0.0,
                from_tables: 0,
            };
            for (dir, c, p) in missing_points(f, results) {
                if !seen.insert(dir) {
                    continue;
                }
                row.runs += 1;
                let recorded = past.run_seconds(f.id, &p.series.to_string(), p.x, c.run.steps);
                row.from_tables += usize::from(recorded.is_some());
                row.core_hours += recorded.unwrap_or_else(|| speeds.run_seconds(c)) / 3600.0;
            }
            row
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::budget::Budget;
    use crate::figures::{FigureId, figure, missing_runs};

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
        let rows = plan(&figs, &empty, &speeds, &PastCosts::default());
        assert_eq!(rows[0].runs, missing_runs(&figs[0], &empty).len());
        assert_eq!(rows[1].runs, 0, "fig4c's seeds are fig4a's SAC-PER runs");
        assert!(rows[0].core_hours > 0.0);
        assert_eq!(rows[0].from_tables, 0);
    }

    #[test]
    fn past_costs_count_a_population_once_and_cost_its_points_by_share() {
        let dir = std::env::temp_dir().join(format!("aris-past-costs-{}", std::process::id()));
        let row = |figure: &str, series: &str, x: f64, seed: u64, wall: f64, src: &str| SeedRow {
            figure: figure.into(),
            series: series.into(),
            x,
            seed,
            steps: 600,
            wall_time_s: wall,
            source: src.into(),
            ..SeedRow::default()
        };
        // A population of three (90 s) that fig4a and fig4c share, and a run alone (50 s).
        let pop = |figure: &str| {
            (1..=3)
                .map(|s| row(figure, "SAC-PER", 0.0, s, 90.0, &format!("runs/p{s}")))
                .collect::<Vec<_>>()
        };
        let mut fig4a = pop("fig4a");
        fig4a.push(row("fig4a", "DDPG", 0.0, 1, 50.0, "runs/d1"));
        for (id, rows) in [(FigureId::Fig4a, fig4a), (FigureId::Fig4c, pop("fig4c"))] {
            std::fs::create_dir_all(seeds_csv(&dir, id).parent().unwrap()).unwrap();
            crate::rows::write_rows(&seeds_csv(&dir, id), &rows).unwrap();
        }
        let past = PastCosts::read(&dir);
        assert_eq!(past.runs(), 4);
        assert!((past.core_seconds() - 140.0).abs() < 1e-9, "{}", past.core_seconds());
        assert_eq!(past.run_seconds(FigureId::Fig4a, "SAC-PER", 0.0, 600), Some(30.0));
        assert_eq!(past.run_seconds(FigureId::Fig4a, "DDPG", 0.0, 600), Some(50.0));
        assert_eq!(
            past.run_seconds(FigureId::Fig4a, "DDPG", 0.0, 30_000),
            None,
            "other steps"
        );
        assert_eq!(past.run_seconds(FigureId::Fig4b, "DDPG", 0.0, 600), None);
        // The plan costs fig4a's missing SAC-PER and DDPG runs from the tables.
        let speeds = Speeds {
            quick_seed_step_s: 1.0,
            paper_seed_step_s: 1.0,
            search_extra_s: 1.0,
        };
        let figs = [figure(FigureId::Fig4a, Budget::Smoke).unwrap()];
        let row = &plan(&figs, &dir.join("empty"), &speeds, &past)[0];
        assert!(row.from_tables > 0 && row.from_tables < row.runs, "{row:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
