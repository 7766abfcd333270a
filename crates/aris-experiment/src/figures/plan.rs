//! The cost of what is missing, before the spend (`cargo xtask reproduce --plan`): per figure
//! the runs still to train and their estimated core-hours from measured training speeds.

use super::cache::{finished, missing_points, run_key};
use super::carry::recorded_runs;
use super::points::{Figure, FigureId};
use super::seeds_csv;
use crate::config::{Algo, RunConfig};
use crate::error::ExpError;
use crate::rows::{SeedRow, population_sizes, read_rows};
use aris_env::PhaseDesign;
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The benchmark file the speeds come from (one `cargo xtask bench --json` run on the 2-core
/// machine, one core per job).
pub const SPEED_SOURCE: &str = "results/bench/bench-2026-12-18-fused-3.json";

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
    /// N̄ = 4 and M = 8; scaled linearly with the sub-surfaces, and with the antennas by
    /// [`antenna_factor`](Self::antenna_factor)).
    pub search_extra_s: f64,
    /// What the search adds to a step at N̄ = 20 and M = 16
    /// (`env/step/hybrid-phase-search/N200/M16` − `env/step/paper/N200/M16`) over what it adds
    /// at N̄ = 20 and M = 8: the antennas' factor at M = 16.
    pub search_m16_factor: f64,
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
        let n200 = get("env/step/hybrid-phase-search/N200")? - get("env/step/paper/N200")?;
        let m16 = get("env/step/hybrid-phase-search/N200/M16")? - get("env/step/paper/N200/M16")?;
        Ok(Self {
            quick_seed_step_s: get("rl/population_step/64x64_b64/S5")? / 5.0,
            paper_seed_step_s: get("rl/population_step/256x256_b256/S1")?,
            search_extra_s: get("env/step/hybrid-phase-search")? - get("env/step/paper")?,
            search_m16_factor: m16 / n200,
        })
    }

    /// The search's cost at `m` antennas relative to M = 8: linear in M between the measured
    /// M = 8 (1) and M = 16 ([`search_m16_factor`](Self::search_m16_factor)).
    pub fn antenna_factor(&self, m: usize) -> f64 {
        1.0 + (self.search_m16_factor - 1.0) * (m as f64 - 8.0) / 8.0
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
            let subsurfaces = (c.env.n_subsurfaces() * c.env.scheme.n_aris) as f64;
            step += self.search_extra_s * subsurfaces / 4.0 * self.antenna_factor(c.env.scenario.m_antennas);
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
        let members = population_sizes(walls.values().copied());
        let share = |w: f64| w / members[&w.to_bits()] as f64;
        let mut costs = Self::default();
        for (src, &w) in &walls {
            costs.per_run.insert(src.to_string(), share(w));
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

    /// The core-seconds of the run filed as `source` (`runs/{key}`: its key hashes its whole
    /// configuration, so a run of this code's configuration, the same update path and phase
    /// search included), when the tables record it.
    pub fn of_run(&self, source: &str) -> Option<f64> {
        self.per_run.get(source).copied()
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

/// Per figure, the runs still missing under `results` and, where given, the carry folder
/// (`--carry`: a run kept there finished is not missing, nor one a sweep's committed tables
/// record, which `--carry` rebuilds from them; each run counted once, by the first figure that
/// needs it) and their estimated core-hours: a run the committed seed tables record under
/// the same key (the same configuration, so the same code paths: update path, phase search)
/// costs what it took then (the phase search's cost depends on the flight and the channel,
/// which no benchmark row captures), any other from `speeds`. A table row of another key (a
/// run of an earlier configuration, such as the autodiff update or issue 21's search) does not
/// cost a run of this one.
pub fn plan(figs: &[Figure], results: &Path, carry: Option<&Path>, speeds: &Speeds, past: &PastCosts) -> Vec<PlanRow> {
    let carried = |dir: &Path| carry.is_some_and(|c| finished(&c.join(dir.file_name().unwrap_or_default())));
    let mut seen = BTreeSet::new();
    figs.iter()
        .map(|f| {
            let mut row = PlanRow {
                figure: f.id.to_string(),
                runs: 0,
                core_hours: 0.0,
                from_tables: 0,
            };
            let recorded: BTreeSet<String> = match carry {
                Some(_) => recorded_runs(f, results).into_iter().map(|(c, _)| run_key(c)).collect(),
                None => BTreeSet::new(),
            };
            for (dir, c, _) in missing_points(f, results) {
                if recorded.contains(&run_key(c)) {
                    continue;
                }
                let source = dir
                    .strip_prefix(results)
                    .map(|d| d.to_string_lossy().into_owned())
                    .unwrap_or_default();
                if carried(&dir) || !seen.insert(dir) {
                    continue;
                }
                row.runs += 1;
                let recorded = past.of_run(&source);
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
            search_m16_factor: 1.5,
        };
        let mut c = RunConfig::recipe(Budget::Quick);
        assert!((speeds.run_seconds(&c) - 30.0).abs() < 1e-9, "30 000 steps at 1 ms");
        c.env.mdp.phases = PhaseDesign::Optimized;
        assert!(
            (speeds.run_seconds(&c) - 60.0).abs() < 1e-9,
            "the search doubles it at N = 40"
        );
        c.env.scenario.m_antennas = 16;
        c.env.scenario.k_users = 8;
        assert!(
            (speeds.run_seconds(&c) - 75.0).abs() < 1e-9,
            "M = 16 costs the search 1.5 times M = 8's"
        );
        assert!((speeds.antenna_factor(12) - 1.25).abs() < 1e-12);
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
        let rows = plan(&figs, &empty, None, &speeds, &PastCosts::default());
        let missing = missing_runs(&figs[0], &empty);
        assert_eq!(rows[0].runs, missing.len());
        assert_eq!(rows[1].runs, 0, "fig4c's seeds are fig4a's SAC-PER runs");
        assert!(rows[0].core_hours > 0.0);
        assert_eq!(rows[0].from_tables, 0);

        // A run kept finished in the carry folder is not missing; an unfinished one is.
        let carry = empty.join("carried");
        let keep = |dir: &Path, finished: bool| {
            crate::testing::write_summary(&carry.join(dir.file_name().unwrap()), finished);
        };
        keep(&missing[0].0, true);
        keep(&missing[1].0, false);
        let rows = plan(&figs, &empty, Some(&carry), &speeds, &PastCosts::default());
        assert_eq!(
            rows[0].runs,
            missing.len() - 1,
            "the finished carried run is not missing"
        );
        let _ = std::fs::remove_dir_all(&empty);
    }

    #[test]
    fn past_costs_count_a_population_once_and_cost_only_runs_of_the_same_key() {
        let dir = std::env::temp_dir().join(format!("aris-past-costs-{}", std::process::id()));
        let fig = figure(FigureId::Fig4a, Budget::Smoke).unwrap();
        let empty = dir.join("empty");
        let missing = crate::figures::cache::missing_points(&fig, &empty);
        let source = |d: &std::path::Path| d.strip_prefix(&empty).unwrap().to_string_lossy().into_owned();
        let row = |series: &str, seed: u64, wall: f64, src: String| SeedRow {
            figure: "fig4a".into(),
            series: series.into(),
            x: 0.0,
            seed,
            steps: 600,
            wall_time_s: wall,
            source: src,
            ..SeedRow::default()
        };
        // Three of fig4a's own runs trained as a population (90 s), and a run of another key
        // (an earlier configuration of the same point) alone (50 s).
        let mut rows: Vec<SeedRow> = missing[..3]
            .iter()
            .enumerate()
            .map(|(i, (d, ..))| row("SAC-PER", i as u64 + 1, 90.0, source(d)))
            .collect();
        rows.push(row("SAC-PER", 9, 50.0, "runs/00000000000000ff".into()));
        std::fs::create_dir_all(seeds_csv(&dir, FigureId::Fig4a).parent().unwrap()).unwrap();
        crate::rows::write_rows(&seeds_csv(&dir, FigureId::Fig4a), &rows).unwrap();
        let past = PastCosts::read(&dir);
        assert_eq!(past.runs(), 4);
        assert!((past.core_seconds() - 140.0).abs() < 1e-9, "{}", past.core_seconds());
        assert_eq!(past.of_run(&source(&missing[0].0)), Some(30.0));
        assert_eq!(past.of_run("runs/00000000000000ff"), Some(50.0));
        // The plan costs the three recorded runs from the tables, the rest from the speeds.
        let speeds = Speeds {
            quick_seed_step_s: 1.0,
            paper_seed_step_s: 1.0,
            search_extra_s: 1.0,
            search_m16_factor: 1.0,
        };
        let row = &plan(std::slice::from_ref(&fig), &empty, None, &speeds, &past)[0];
        assert_eq!(row.from_tables, 3, "{row:?}");
        assert!(row.runs > 3);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// `--plan` against a measured rebuild of fig7a, the costliest figure of the quick
    /// reproduction: its 100 runs trained from scratch on 2026-12-18 by the plan's own job lines
    /// (`figure fig7a --emit-jobs`, two at a time on the 2-core machine that measured
    /// `SPEED_SOURCE`), their summaries' core-seconds in `results/bench/fig7a-rebuild-2026-12-18.csv`.
    /// The plan from the benchmark alone must lie within 25% of what they took. Since issue 35
    /// fig7a's PPO and fixed-phase series, which no claim of fig7a compares, have 3 seeds: their
    /// seeds 4 and 5 of the rebuild are left out.
    #[test]
    fn the_plan_of_fig7a_is_within_a_quarter_of_its_measured_rebuild() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let speeds = Speeds::read(&root.join(SPEED_SOURCE)).unwrap();
        let fig = figure(FigureId::Fig7a, Budget::Quick).unwrap();
        let empty = std::env::temp_dir().join(format!("aris-plan-fig7a-{}", std::process::id()));
        let planned = plan(std::slice::from_ref(&fig), &empty, None, &speeds, &PastCosts::default())[0].clone();
        let text = std::fs::read_to_string(root.join("results/bench/fig7a-rebuild-2026-12-18.csv")).unwrap();
        let mut lines = text.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
        let (wall, pop, steps) = (col("wall_time_s"), col("population"), col("steps"));
        let (algo, phases, seed) = (col("algo"), col("phases"), col("seed"));
        let (mut measured, mut runs) = (0.0, 0);
        for line in lines {
            let f: Vec<&str> = line.split(',').collect();
            let plotted = f[algo] == "ppo" || f[phases] == "fixed";
            if plotted && f[seed].parse::<u64>().unwrap() > 3 {
                continue;
            }
            assert_eq!(
                f[steps].parse::<u64>().unwrap(),
                RunConfig::recipe(Budget::Quick).run.steps,
                "{line}"
            );
            measured += f[wall].parse::<f64>().unwrap() / f[pop].parse::<f64>().unwrap();
            runs += 1;
        }
        assert_eq!(runs, planned.runs, "the rebuild trained every run of the figure");
        let estimate = planned.core_hours * 3600.0;
        let off = (estimate - measured) / measured;
        assert!(
            off.abs() <= 0.25,
            "the plan says {estimate:.0} core-seconds for fig7a, its rebuild took {measured:.0} ({:+.1}%)",
            100.0 * off
        );
    }
}
