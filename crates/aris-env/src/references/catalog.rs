//! The catalogue of the non-learning references (`Reference`, one list for every table and
//! figure), `Hover`, and the reference table.

use super::*;
use crate::config::PhaseDesign;
use crate::env::ArisEnv;
use crate::error::EnvError;

/// Stays level where it starts: no attitude change, every phase action 0 (φ = π).
#[derive(Debug, Clone, Copy, Default)]
pub struct Hover;

impl Policy for Hover {
    fn name(&self) -> &str {
        "hover"
    }
    fn act(&mut self, _env: &ArisEnv, action: &mut [f64]) {
        action.fill(0.0);
    }
}

/// A non-learning reference: what a learned policy is measured against. Every table, figure
/// and evaluation report takes them from here ([`Reference::ALL`]), each evaluated the same
/// way by [`Reference::evaluate`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Reference {
    /// Stays level at the start point, phases of action 0 ([`Hover`]).
    Hover,
    /// [`Hover`] with each slot's phases chosen from its realized fading.
    HoverPhaseOptimized,
    /// The grid-searched best hover point, phase-optimized ([`GoToBest`]).
    GoToBest,
    /// The grid-searched best hover point with phases fixed: flight alone, without channel
    /// knowledge ([`GoToBestOptions::fixed_phases`]).
    GoToBestFixed,
    /// The CEM plan, phase-optimized ([`plan_cem`]).
    Planned,
    /// The CEM plan of the flight alone, phases fixed: the best open-loop flight without
    /// channel knowledge ([`CemOptions::fixed_phases`]).
    PlannedFixed,
}

impl Reference {
    /// Every reference, in the order tables list them.
    pub const ALL: [Reference; 6] = [
        Reference::Hover,
        Reference::HoverPhaseOptimized,
        Reference::GoToBest,
        Reference::GoToBestFixed,
        Reference::Planned,
        Reference::PlannedFixed,
    ];

    /// A stable identifier (cache keys, CSV `source` columns).
    pub const fn id(self) -> &'static str {
        match self {
            Reference::Hover => "hover",
            Reference::HoverPhaseOptimized => "hover-phase-optimized",
            Reference::GoToBest => "go-to-best",
            Reference::GoToBestFixed => "go-to-best-fixed-phases",
            Reference::Planned => "planned",
            Reference::PlannedFixed => "planned-fixed-phases",
        }
    }

    /// The name in tables and figure legends.
    pub const fn label(self) -> &'static str {
        match self {
            Reference::Hover => "hover",
            Reference::HoverPhaseOptimized => "hover + phase-optimized",
            Reference::GoToBest => "go-to-best",
            Reference::GoToBestFixed => "go-to-best with fixed phases",
            Reference::Planned => "planned",
            Reference::PlannedFixed => "planned with fixed phases",
        }
    }

    /// Whether the reference chooses every slot's phases from its realized fading (an upper
    /// bound for a policy that does not observe the channel).
    pub const fn optimizes_phases(self) -> bool {
        matches!(
            self,
            Reference::HoverPhaseOptimized | Reference::GoToBest | Reference::Planned
        )
    }

    /// The phase design the reference flies with: `optimized` (the search `mdp.phase_search`
    /// gives) where it chooses phases from the slot's channel, else `fixed` (every phase π,
    /// action 0's), whatever the design of the environment it is evaluated on.
    pub const fn design(self) -> PhaseDesign {
        if self.optimizes_phases() {
            PhaseDesign::Optimized
        } else {
            PhaseDesign::Fixed
        }
    }

    /// Evaluates the reference on `env`'s scenario and the fading `seeds`, on an environment
    /// of its own phase design ([`Reference::design`], built from `env`'s configuration);
    /// `cem` sets the planner's effort (its `fixed_phases` is the reference's). `env` is not
    /// touched. The row's name adds what the search found: go-to-best's hover point, the
    /// planner's episodes.
    pub fn evaluate(self, env: &ArisEnv, seeds: &[u64], cem: &CemOptions) -> Result<EvaluationRow, EnvError> {
        let started = std::time::Instant::now();
        let mut env = env.with_design(self.design(), None)?;
        let env = &mut env;
        let (detail, evaluation) = match self {
            Reference::Hover | Reference::HoverPhaseOptimized => (String::new(), evaluate(env, &mut Hover, seeds)?),
            Reference::GoToBest | Reference::GoToBestFixed => {
                let opts = if self == Reference::GoToBest {
                    GoToBestOptions::default()
                } else {
                    GoToBestOptions::fixed_phases()
                };
                let mut g = GoToBest::search(env, opts)?;
                let e = evaluate(env, &mut g, seeds)?;
                // A scheme that cannot fly (the fixed RIS) has no target to show.
                let targets: String = if env.scheme().controls_attitude() {
                    g.targets()
                        .iter()
                        .map(|p| format!(" ({:.0}, {:.0})", p.x, p.y))
                        .collect()
                } else {
                    String::new()
                };
                (targets, e)
            }
            Reference::Planned | Reference::PlannedFixed => {
                let opts = CemOptions {
                    fixed_phases: self == Reference::PlannedFixed,
                    ..cem.clone()
                };
                let (plan, e) = evaluate_plan(env, &opts, seeds)?;
                (format!(" (CEM, {} episodes)", plan.evaluations), e)
            }
        };
        Ok(EvaluationRow {
            name: format!("{}{detail}", self.label()),
            evaluation,
            seconds: started.elapsed().as_secs_f64(),
        })
    }
}

impl std::fmt::Display for Reference {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// One row of an evaluation table: a reference's (or a learned policy's) evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluationRow {
    /// What was evaluated, with what its search found.
    pub name: String,
    /// Its evaluation on the given seeds.
    pub evaluation: Evaluation,
    /// Wall time of the search (go-to-best, planner) and the evaluation, seconds.
    pub seconds: f64,
}

/// Evaluates every reference ([`Reference::ALL`]) on `env`'s scenario and the same fading
/// seeds, each on an environment of its own phase design.
pub fn reference_table(env: &ArisEnv, seeds: &[u64], cem: &CemOptions) -> Result<Vec<EvaluationRow>, EnvError> {
    Reference::ALL.iter().map(|r| r.evaluate(env, seeds, cem)).collect()
}
