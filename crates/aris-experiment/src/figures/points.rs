//! What a figure is made of: its points ([`Point`]), each a [`Series`] (a learner on an
//! [`Arm`], an arm with nothing to learn, or a reference) at an x value with its [`Source`],
//! and the figure's id and kind.

use super::edit::Edit;
use crate::config::{Algo, RunConfig};
use aris_env::references::Reference;
use aris_env::{PhaseDesign, Scheme};

/// What a figure draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FigureKind {
    /// Episode return against steps, one curve per run.
    Convergence,
    /// Evaluated sum-rate (mean ± std) against a swept parameter, one line per series.
    Sweep,
    /// Evaluation flights over the region.
    Trajectories,
}

/// The references a sweep compares with, in the order figures list them (hover with
/// phase-optimized phases is in `cargo xtask eval`'s table, not in the figures).
pub const FIGURE_REFERENCES: [Reference; 5] = [
    Reference::Hover,
    Reference::GoToBest,
    Reference::GoToBestFixed,
    Reference::Planned,
    Reference::PlannedFixed,
];

/// One arm of a comparison: a scheme under a phase design, or two ARIS.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Arm {
    /// A scheme of the environment under a phase design.
    Scheme(Scheme, PhaseDesign),
    /// The proposed scheme with two ARIS under a phase design, with the separation penalty
    /// P_4 = 100 (`reward.penalty_separation`; 20 by default), which keeps the pair apart where
    /// 20 did not (docs/rl.md has the runs).
    TwoAris(PhaseDesign),
    /// The proposed scheme under a phase design, starting at the fixed RIS's hover point
    /// (`scheme.fixed_position_m`, (60, 60)) instead of (20, 20): flying against hovering from
    /// the same start (issue 35; the paper's comparison starts the two apart).
    FromHoverPoint(PhaseDesign),
}

/// P_4 of the two-ARIS arm (see [`Arm::TwoAris`]).
pub const TWO_ARIS_PENALTY_SEPARATION: f64 = 100.0;

impl Arm {
    /// The paper's method as the recipe flies it, phases searched per slot.
    pub const PROPOSED: Arm = Arm::Scheme(Scheme::Proposed, PhaseDesign::Optimized);
    /// The best design without channel state: flight alone, all phases π.
    pub const PROPOSED_FIXED: Arm = Arm::Scheme(Scheme::Proposed, PhaseDesign::Fixed);
    /// The paper's random-phase baseline: learned flight, phases uniform each slot.
    pub const RANDOM_PHASE: Arm = Arm::Scheme(Scheme::Proposed, PhaseDesign::Random);

    /// The name in series ("proposed + optimized phases", "random phase", "fixed RIS + learned
    /// phases", ...).
    pub fn label(self) -> String {
        let scheme = |s: Scheme| match s {
            Scheme::Proposed => "proposed",
            Scheme::NoTilt => "no-tilt",
            Scheme::IgnoreTilt => "ignore-tilt",
            Scheme::Fixed => "fixed RIS",
        };
        match self {
            Arm::RANDOM_PHASE => "random phase".into(),
            Arm::Scheme(s, d) => format!("{} + {d} phases", scheme(s)),
            Arm::TwoAris(d) => format!("two ARIS + {d} phases"),
            Arm::FromHoverPoint(d) => format!("proposed + {d} phases from the hover point"),
        }
    }

    /// The edits that make the recipe this arm.
    pub fn edits(self) -> Vec<Edit> {
        match self {
            Arm::Scheme(s, d) => vec![Edit::Scheme(s), Edit::Phases(d)],
            Arm::TwoAris(d) => vec![
                Edit::NAris(2),
                Edit::Phases(d),
                Edit::PenaltySeparation(TWO_ARIS_PENALTY_SEPARATION),
            ],
            Arm::FromHoverPoint(d) => vec![Edit::Scheme(Scheme::Proposed), Edit::Phases(d), Edit::StartAtHoverPoint],
        }
    }
}

/// A line or curve of a figure. Its [`Display`](std::fmt::Display) is the name in the figure
/// CSV's `series` column and the plot's legend, so a claim names the series it judges by value,
/// not by retyping the text.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Series {
    /// fig4a: one algorithm on the recipe ("SAC-PER", "SAC", "PPO", "DDPG").
    Algorithm(Algo),
    /// fig4a: SAC-PER on the paper's exact MDP (`configs/paper.toml`).
    PaperMdp,
    /// An algorithm on one arm of a comparison ("SAC-PER / proposed + optimized phases",
    /// "SAC-PER / random phase", "SAC-PER / two ARIS + optimized phases", ...).
    Learned(Algo, Arm),
    /// An arm with nothing to learn, evaluated hovering at its point: the fixed RIS with
    /// phases searched per slot ("fixed RIS + optimized phases").
    Unlearned(Arm),
    /// A non-learning reference ("hover (reference)", ...).
    Reference(Reference),
    /// A labelled variant of the default run ("lr 1e-4", "seed 2", "E_max = 8500 J", ...).
    Variant(String),
}

impl std::fmt::Display for Series {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Series::Algorithm(a) => f.write_str(a.label()),
            Series::PaperMdp => f.write_str("SAC-PER (paper MDP)"),
            Series::Learned(a, arm) => write!(f, "{} / {}", a.label(), arm.label()),
            Series::Unlearned(arm) => f.write_str(&arm.label()),
            Series::Reference(r) => write!(f, "{} (reference)", r.label()),
            Series::Variant(name) => f.write_str(name),
        }
    }
}

/// SAC-PER on the proposed scheme, phases searched per slot: the line every sweep is about.
pub const SAC_PER: Series = Series::Learned(Algo::SacPer, Arm::PROPOSED);
/// SAC-PER flying the proposed scheme with all phases π: the best design without channel
/// state, beside every comparison.
pub const SAC_PER_FIXED: Series = Series::Learned(Algo::SacPer, Arm::PROPOSED_FIXED);

/// Where a point's numbers come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// Training runs, one per training seed: equal configurations but `run.seed`.
    Runs(Vec<RunConfig>),
    /// A reference on a run configuration's environment.
    Reference(Reference, Box<RunConfig>),
}

/// One point of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// The curve or line it belongs to.
    pub series: Series,
    /// The swept value (0 for convergence and trajectory figures).
    pub x: f64,
    /// Its source.
    pub source: Source,
}

/// A figure: what to compute and how to draw it.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Which figure.
    pub id: FigureId,
    /// The paper's caption, shortened.
    pub title: String,
    /// What it draws.
    pub kind: FigureKind,
    /// The swept quantity with its unit (sweeps).
    pub x_label: &'static str,
    /// Its points.
    pub points: Vec<Point>,
}

impl Figure {
    /// The figure with at most `k` training seeds per point (the first `k` of each): a big
    /// budget built in stages (`--max-seeds`), its runs the same as the full figure's first
    /// seeds, so a later stage reuses them.
    pub fn first_seeds(mut self, k: usize) -> Self {
        for p in &mut self.points {
            if let Source::Runs(configs) = &mut p.source {
                configs.truncate(k.max(1));
            }
        }
        self
    }
}

/// A figure of the paper's Section V. Every id is listed once, here ([`FigureId::ALL`]);
/// [`figure`] defines each, and its name (`fig4a`, ...) names its directory and CSV.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FigureId {
    /// `fig4a`.
    Fig4a,
    /// `fig4b`.
    Fig4b,
    /// `fig4c`.
    Fig4c,
    /// `fig5`.
    Fig5,
    /// `fig6`.
    Fig6,
    /// `fig7a`.
    Fig7a,
    /// `fig7b`.
    Fig7b,
    /// `fig8`.
    Fig8,
    /// `fig9`.
    Fig9,
    /// `fig10`.
    Fig10,
    /// `fig10b`.
    Fig10b,
    /// `fig11`.
    Fig11,
    /// `fig11b`.
    Fig11b,
    /// `fig12`.
    Fig12,
}

aris_env::named_enum!(
    FigureId,
    field = "figure",
    {
        Fig4a => "fig4a",
        Fig4b => "fig4b",
        Fig4c => "fig4c",
        Fig5 => "fig5",
        Fig6 => "fig6",
        Fig7a => "fig7a",
        Fig7b => "fig7b",
        Fig8 => "fig8",
        Fig9 => "fig9",
        Fig10 => "fig10",
        Fig10b => "fig10b",
        Fig11 => "fig11",
        Fig11b => "fig11b",
        Fig12 => "fig12",
    }
);

impl FigureId {
    /// The id as the paper numbers it (`fig4a`): the name of its directory and files.
    pub const fn as_str(self) -> &'static str {
        self.name()
    }
}
