//! The typed changes of a run configuration a figure's point applies to the budget's recipe
//! ([`Edit`], [`edited`]).

use crate::config::{Algo, RunConfig};
use crate::error::ExpError;
use aris_env::{PhaseDesign, Scheme};

/// A typed change of a run configuration: what distinguishes a figure's point from the
/// budget's recipe.
#[derive(Debug, Clone, PartialEq)]
pub enum Edit {
    /// `run.algo`.
    Algo(Algo),
    /// `run.seed`.
    Seed(u64),
    /// `run.steps`.
    Steps(u64),
    /// SAC's three learning rates (`sac.lr_actor`, `lr_critic`, `lr_alpha`).
    SacLearningRate(f64),
    /// `scheme.name`.
    Scheme(Scheme),
    /// `scheme.n_aris`.
    NAris(usize),
    /// `scheme.position_error_std_m`.
    PositionErrorStdM(f64),
    /// `scenario.n_elements`.
    Elements(usize),
    /// `scenario.m_antennas`.
    Antennas(usize),
    /// `scenario.k_users`.
    Users(usize),
    /// `scenario.height_m`.
    HeightM(f64),
    /// `seeds.scenario`: the user positions.
    ScenarioSeed(u64),
    /// `channel.bs_power_w`.
    BsPowerW(f64),
    /// `uav.energy_budget_j`.
    EnergyBudgetJ(f64),
    /// `mdp.phases`: the phase design.
    Phases(PhaseDesign),
    /// `reward.penalty_separation` (P_4 of (35)).
    PenaltySeparation(f64),
    /// `scenario.start_positions_m[0]` = `scheme.fixed_position_m`: the first ARIS starts where
    /// the fixed RIS hovers.
    StartAtHoverPoint,
    /// The whole environment back to the paper's MDP (`configs/paper.toml` over the recipe:
    /// the run settings stay).
    PaperMdp,
}

impl Edit {
    /// Applies the edit to `c`.
    pub fn apply(&self, c: &mut RunConfig) {
        match *self {
            Edit::Algo(a) => c.run.algo = a,
            Edit::Seed(s) => c.run.seed = s,
            Edit::Steps(n) => {
                // A buffer that held the whole run still does (the long budget's).
                for buffer in [&mut c.sac.buffer_size, &mut c.ddpg.buffer_size] {
                    if *buffer as u64 == c.run.steps {
                        *buffer = n as usize;
                    }
                }
                c.run.steps = n;
            }
            Edit::SacLearningRate(lr) => {
                c.sac.lr_actor = lr;
                c.sac.lr_critic = lr;
                c.sac.lr_alpha = lr;
            }
            Edit::Scheme(s) => c.env.scheme.name = s,
            Edit::NAris(n) => c.env.scheme.n_aris = n,
            Edit::PositionErrorStdM(e) => c.env.scheme.position_error_std_m = e,
            Edit::Elements(n) => c.env.scenario.n_elements = n,
            Edit::Antennas(m) => c.env.scenario.m_antennas = m,
            Edit::Users(k) => c.env.scenario.k_users = k,
            Edit::HeightM(h) => c.env.scenario.height_m = h,
            Edit::ScenarioSeed(s) => c.env.seeds.scenario = s,
            Edit::BsPowerW(p) => c.env.channel.bs_power_w = p,
            Edit::EnergyBudgetJ(e) => c.env.uav.energy_budget_j = e,
            Edit::Phases(p) => c.env.mdp.phases = p,
            Edit::PenaltySeparation(p) => c.env.reward.penalty_separation = p,
            Edit::StartAtHoverPoint => c.env.scenario.start_positions_m[0] = c.env.scheme.fixed_position_m,
            Edit::PaperMdp => c.env = aris_env::EnvConfig::default(),
        }
    }
}

/// `base` with `edits` applied in order, validated. Where the edits choose another learner
/// and `base` trains with tuned hyperparameters, that learner's tuned values go over `base`
/// first ([`RunConfig::tuned_for`]).
pub fn edited(base: &RunConfig, edits: &[Edit]) -> Result<RunConfig, ExpError> {
    let apply = |mut c: RunConfig| {
        for e in edits {
            e.apply(&mut c);
        }
        c
    };
    let mut c = apply(base.clone());
    if base.run.hyperparameters == crate::config::Hyperparameters::Tuned && c.run.algo != base.run.algo {
        c = apply(base.tuned_for(c.run.algo)?);
    }
    c.validate()?;
    Ok(c)
}
