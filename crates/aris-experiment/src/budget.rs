//! The training budgets: one type for `cargo xtask train --budget` and the figures.
//!
//! A budget sets the effort fields of a [`RunConfig`] (steps, network widths, batches,
//! evaluation episodes) and the planner's effort of the references; everything else comes from
//! the recipe and the user's file and `--set`s, which are read over it.

use crate::config::{Hyperparameters, RunConfig};
use aris_env::references::CemOptions;

/// How much training a run (or every run of a figure) gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Budget {
    /// For tests, seconds a run: 600 steps, 32×32 networks, 2 evaluation episodes, a
    /// one-iteration planner. Nothing is learned.
    Smoke,
    /// About a minute a run on 2 cores, every figure within two hours: 30 000 steps
    /// (500 episodes), 64×64 networks, batch 64, 5 evaluation episodes, the default planner.
    /// SAC-PER learns to beat hovering and to respect the constraints, not to converge.
    Quick,
    /// The paper's length on the quick budget's networks: 150 000 steps (400 000 for two ARIS),
    /// 64×64 networks, batch 64, a replay buffer as long as the run (as the paper budget's
    /// holds its whole run), 10 evaluation episodes. The budget the report judges the paper's
    /// claims at (docs/rl.md, "The long budget", validates it against the paper budget on
    /// fig4a).
    Long,
    /// The paper's: 150 000 steps (400 000 for two ARIS), 256×256 networks, batch 256,
    /// 10 evaluation episodes.
    Paper,
}

aris_env::named_enum!(Budget, field = "--budget", { Smoke => "smoke", Quick => "quick", Long => "long", Paper => "paper" });

impl Budget {
    /// Sets the effort fields of `c` to this budget's (the paper's defaults are the paper
    /// budget, so [`Budget::Paper`] changes nothing).
    pub fn apply(self, c: &mut RunConfig) {
        // Steps, evaluation episodes, checkpoint interval, hidden width, minibatch, warm-up
        // steps of the off-policy learners, PPO's rollout.
        let (steps, episodes, every, width, batch, starts, rollout) = match self {
            Budget::Paper => return,
            Budget::Long => (crate::config::PAPER_STEPS, 10, 50, 64, 64, 500, 600),
            Budget::Quick => (30_000, 5, 25, 64, 64, 500, 600),
            Budget::Smoke => (600, 2, 10, 32, 32, 200, 300),
        };
        (c.run.steps, c.run.eval_episodes, c.run.checkpoint_every_episodes) = (steps, episodes, every);
        (c.sac.hidden, c.ddpg.hidden, c.ppo.hidden) = (vec![width; 2], vec![width; 2], vec![width; 2]);
        // The buffer holds the whole run (the quick budget's 30K is its run; at 150K steps a
        // 30K buffer made 1-2 seeds in 5 of SAC-PER forget, docs/rl.md "Dips").
        let buffer = steps.max(30_000) as usize;
        (c.sac.batch_size, c.sac.buffer_size, c.sac.learning_starts) = (batch, buffer, starts);
        (c.ddpg.batch_size, c.ddpg.buffer_size, c.ddpg.learning_starts) = (batch, buffer, starts);
        (c.ppo.n_steps, c.ppo.batch_size) = (rollout, 60);
        if self == Budget::Smoke {
            (c.run.eval_every_steps, c.run.selection_episodes) = (300, 1);
        }
    }

    /// The training seeds of every point of a series that a claim compares: 10 at the long
    /// budget, 5 at the quick and paper budgets (2 at the smoke budget, which learns nothing).
    pub const fn compared_seeds(self) -> &'static [u64] {
        match self {
            Budget::Smoke => &[1, 2],
            Budget::Quick | Budget::Paper => &[1, 2, 3, 4, 5],
            Budget::Long => &[1, 2, 3, 4, 5, 6, 7, 8, 9, 10],
        }
    }

    /// The training seeds of any other learned series: 5 at the long budget, 3 at the quick
    /// and paper budgets (1 at the smoke budget).
    pub const fn plotted_seeds(self) -> &'static [u64] {
        match self {
            Budget::Smoke => &[1],
            Budget::Quick | Budget::Paper => &[1, 2, 3],
            Budget::Long => &[1, 2, 3, 4, 5],
        }
    }

    /// The planner's effort for the CEM references at this budget.
    pub fn cem(self) -> CemOptions {
        match self {
            Budget::Smoke => CemOptions {
                iterations: 1,
                population: 8,
                elites: 2,
                ..CemOptions::default()
            },
            Budget::Quick | Budget::Long | Budget::Paper => CemOptions::default(),
        }
    }
}

impl RunConfig {
    /// The paper's MDP and hyperparameters at a budget, with the recipe of
    /// [`RECIPE_TOML`](crate::config::RECIPE_TOML) on top and SAC-PER's tuned values
    /// (`configs/tuned.toml`) over that: the base of `cargo xtask train` and of every figure's
    /// runs. Resolving a file or `--set`s that choose another learner over it puts that
    /// learner's tuned values in their place ([`RunConfig::resolve`]).
    /// Reading `configs/paper.toml` over it gives the paper's MDP again.
    pub fn recipe(budget: Budget) -> Self {
        // The tuned values go over the recipe's sections (resolving the file over the defaults
        // would put them under).
        let mut c = Self::untuned_recipe()
            .and_then(|c| match c.run.hyperparameters {
                Hyperparameters::Tuned => c.tuned_for(c.run.algo),
                Hyperparameters::Spec => Ok(c),
            })
            .expect("configs/aris.toml and configs/tuned.toml are valid run configurations");
        budget.apply(&mut c);
        c
    }

    /// The paper defaults at a budget.
    pub fn with_budget(budget: Budget) -> Self {
        let mut c = RunConfig::default();
        budget.apply(&mut c);
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_recipe_departs_and_paper_toml_brings_the_paper_mdp_back() {
        use aris_env::{ActionLayer, PhaseDesign};
        let recipe = RunConfig::recipe(Budget::Paper);
        assert_eq!(recipe.env.mdp.phases, PhaseDesign::Fixed);
        assert_eq!(
            (recipe.env.mdp.action_layer, recipe.env.mdp.keep_region),
            (ActionLayer::Safe, false)
        );
        assert_eq!(recipe.env.uav.max_roll_rad, 0.33);
        assert_eq!(recipe.run.eval_every_steps, 5000);
        // best.ckpt among the feasible evaluations first; the paper defaults by return alone.
        assert!(recipe.run.select_feasible_first && !RunConfig::default().run.select_feasible_first);
        assert_eq!(
            (recipe.run.steps, recipe.sac.hidden.clone()),
            (crate::config::PAPER_STEPS, vec![256, 256])
        );
        let quick = RunConfig::recipe(Budget::Quick);
        assert_eq!((quick.run.steps, quick.env.mdp.phases), (30_000, PhaseDesign::Fixed));
        let paper_toml =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/paper.toml")).unwrap();
        let back = RunConfig::resolve(&recipe, Some(&paper_toml), &[]).unwrap();
        assert_eq!(back.env, aris_env::EnvConfig::default());
    }

    #[test]
    fn budgets_parse_by_name_and_grow() {
        for b in Budget::ALL {
            assert_eq!(b.name().parse::<Budget>().unwrap(), b);
        }
        let e = "huge".parse::<Budget>().unwrap_err().to_string();
        assert!(e.contains("`--budget` (huge)"), "{e}");
        let steps = Budget::ALL.map(|b| RunConfig::recipe(b).run.steps);
        assert_eq!(
            steps,
            [600, 30_000, crate::config::PAPER_STEPS, crate::config::PAPER_STEPS]
        );
        let long = RunConfig::recipe(Budget::Long);
        assert_eq!((long.sac.hidden.clone(), long.sac.batch_size), (vec![64, 64], 64));
        assert_eq!((long.sac.buffer_size, long.run.eval_episodes), (150_000, 10));
    }

    #[test]
    fn the_smoke_budget_keeps_the_recipe_but_not_its_evaluation_period() {
        let (smoke, quick) = (RunConfig::recipe(Budget::Smoke), RunConfig::recipe(Budget::Quick));
        assert_eq!(smoke.env, quick.env);
        assert_eq!((quick.run.eval_every_steps, smoke.run.eval_every_steps), (5000, 300));
        assert_eq!(smoke.sac.hidden, vec![32, 32]);
    }
}
