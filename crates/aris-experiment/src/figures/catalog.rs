//! The paper's figures as data: [`FigureId`] lists them, [`figure`] defines each as points,
//! every point a [`Series`] at an x value with its [`Source`]: training runs, one per seed (a
//! [`RunConfig`]: the recipe at the budget with typed [`Edit`]s) or a non-learning
//! [`Reference`] on a run configuration's environment.
//!
//! Invariant: a point's configuration is the budget's recipe with its edits applied in order
//! and validated; two points with equal configurations are one run (the cache keys them).
//! Every series a claim compares has [`Budget::compared_seeds`] training seeds per point, any
//! other learned series [`Budget::plotted_seeds`].

use crate::budget::Budget;
use crate::config::{Algo, RunConfig};
use crate::error::ExpError;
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
                if c.sac.buffer_size as u64 == c.run.steps {
                    c.sac.buffer_size = n as usize;
                }
                if c.ddpg.buffer_size as u64 == c.run.steps {
                    c.ddpg.buffer_size = n as usize;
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
    if base.run.hyperparameters == crate::Hyperparameters::Tuned && c.run.algo != base.run.algo {
        c = apply(base.tuned_for(c.run.algo)?);
    }
    c.validate()?;
    Ok(c)
}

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

/// fig4a's algorithms, in the paper's order.
const ALGORITHMS: [Algo; 4] = [Algo::SacPer, Algo::Sac, Algo::Ppo, Algo::Ddpg];

/// The definition of figure `id` at `budget`.
pub fn figure(id: FigureId, budget: Budget) -> Result<Figure, ExpError> {
    figure_on(id, budget, &[])
}

/// The definition of figure `id` at `budget` on the recipe with `sets` read over it
/// (`figure --set`, as `train --set` takes them): a figure on a changed parameter, its runs
/// keyed by what they train. The figure's own edits (its sweep, its arms) go over the sets; a
/// set of a tuned hyperparameter holds for the recipe's learner only, since the figures give
/// each learner its tuned line.
pub fn figure_on(id: FigureId, budget: Budget, sets: &[String]) -> Result<Figure, ExpError> {
    let b = Builder {
        id,
        budget,
        base: RunConfig::resolve(&RunConfig::recipe(budget), None, sets)?,
        compared: budget.compared_seeds(),
        plotted: budget.plotted_seeds(),
    };
    Ok(match id {
        FigureId::Fig4a => b.fig4a()?,
        FigureId::Fig4b => b.fig4b()?,
        FigureId::Fig4c => b.fig4c()?,
        FigureId::Fig5 => b.fig5()?,
        FigureId::Fig6 => b.sweep_figure(&FIG6)?,
        FigureId::Fig7a => b.sweep_figure(&FIG7A)?,
        FigureId::Fig7b => b.sweep_figure(&FIG7B)?,
        FigureId::Fig8 => b.sweep_figure(&FIG8)?,
        FigureId::Fig9 => b.fig9()?,
        FigureId::Fig10 | FigureId::Fig10b => b.fig10()?,
        FigureId::Fig11 | FigureId::Fig11b => b.fig11()?,
        FigureId::Fig12 => b.fig12()?,
    })
}

/// A sweep of the phase designs over one parameter ([`Builder::sweep`]).
struct SweepSpec {
    title: &'static str,
    x_label: &'static str,
    edit: fn(f64) -> Edit,
    values: &'static [f64],
    /// Edits every point shares.
    fixed: &'static [Edit],
    /// SAC-PER against PPO, and the learned flight with fixed phases against hover, are judged
    /// here (fig6 alone): those series get the compared seeds.
    judges_learners: bool,
    /// Adds SAC-PER starting at the fixed RIS's hover point.
    from_hover_point: bool,
}

const FIG6: SweepSpec = SweepSpec {
    title: "Sum-rate vs N (M = K = 8)",
    x_label: "RIS elements N",
    edit: |v| Edit::Elements(v as usize),
    values: &[20.0, 40.0, 80.0, 120.0, 160.0, 200.0],
    fixed: &[],
    judges_learners: true,
    from_hover_point: true,
};

const FIG7A: SweepSpec = SweepSpec {
    title: "Sum-rate vs M (N = 200, K = 8)",
    x_label: "BS antennas M",
    edit: |v| Edit::Antennas(v as usize),
    values: &[8.0, 10.0, 12.0, 14.0, 16.0],
    fixed: &[Edit::Elements(200)],
    judges_learners: false,
    from_hover_point: false,
};

const FIG7B: SweepSpec = SweepSpec {
    title: "Sum-rate vs P_max (M = 8, N = 40)",
    x_label: "BS power P_max (W)",
    edit: Edit::BsPowerW,
    values: &[5.0, 10.0, 15.0, 20.0, 25.0, 30.0],
    fixed: &[],
    judges_learners: false,
    from_hover_point: true,
};

const FIG8: SweepSpec = SweepSpec {
    title: "Sum-rate vs K (N = 40, M = 8, user seed 2019)",
    x_label: "ground users K",
    edit: |v| Edit::Users(v as usize),
    values: &[2.0, 4.0, 6.0, 8.0],
    fixed: &[Edit::ScenarioSeed(2019)],
    judges_learners: false,
    from_hover_point: false,
};

/// Edits followed by more.
fn with(edits: &[Edit], more: &[Edit]) -> Vec<Edit> {
    edits.iter().chain(more).cloned().collect()
}

fn point(series: Series, x: f64, source: Source) -> Point {
    Point { series, x, source }
}

/// What a figure's points are made of: the budget's recipe (under the user's sets) and its
/// seed lists. A series a claim of the figure compares (report/claims.rs) gets the compared
/// seeds, any other the plotted ones.
struct Builder {
    id: FigureId,
    budget: Budget,
    base: RunConfig,
    compared: &'static [u64],
    plotted: &'static [u64],
}

impl Builder {
    /// A point's runs: the recipe with `edits`, once per seed.
    fn runs(&self, edits: &[Edit], seeds: &[u64]) -> Result<Source, ExpError> {
        let configs = seeds
            .iter()
            .map(|&seed| edited(&self.base, &with(edits, &[Edit::Seed(seed)])))
            .collect::<Result<_, _>>()?;
        Ok(Source::Runs(configs))
    }

    fn fig(&self, kind: FigureKind, title: &str, x_label: &'static str, points: Vec<Point>) -> Figure {
        Figure {
            id: self.id,
            title: title.into(),
            kind,
            x_label,
            points,
        }
    }

    /// The phase designs compared at each value (fig6, 7a, 7b, 8): SAC-PER and PPO with phases
    /// searched per slot, random phase, the fixed RIS with searched phases (nothing to learn),
    /// and the best design without channel state beside them; then the references (the
    /// seeds each gets: [`SweepSpec`]).
    fn sweep(&self, spec: &SweepSpec) -> Result<Vec<Point>, ExpError> {
        let only_fig6 = if spec.judges_learners {
            self.compared
        } else {
            self.plotted
        };
        let mut arms = vec![
            (Algo::SacPer, Arm::PROPOSED, self.compared),
            (Algo::Ppo, Arm::PROPOSED, only_fig6),
            (Algo::SacPer, Arm::RANDOM_PHASE, self.compared),
            (Algo::SacPer, Arm::PROPOSED_FIXED, only_fig6),
        ];
        if spec.from_hover_point {
            arms.push((Algo::SacPer, Arm::FromHoverPoint(PhaseDesign::Optimized), self.compared));
        }
        let mut pts = Vec::new();
        for &v in spec.values {
            let edits = with(spec.fixed, &[(spec.edit)(v)]);
            for &(algo, arm, seeds) in &arms {
                let e = with(&edits, &arm.edits());
                pts.push(point(
                    Series::Learned(algo, arm),
                    v,
                    self.runs(&with(&e, &[Edit::Algo(algo)]), seeds)?,
                ));
            }
            let fixed_ris = edited(
                &self.base,
                &with(&edits, &Arm::Scheme(Scheme::Fixed, PhaseDesign::Learned).edits()),
            )?;
            pts.push(point(
                Series::Unlearned(Arm::Scheme(Scheme::Fixed, PhaseDesign::Optimized)),
                v,
                Source::Reference(Reference::HoverPhaseOptimized, Box::new(fixed_ris)),
            ));
            let config = edited(&self.base, &edits)?;
            for r in FIGURE_REFERENCES {
                pts.push(point(
                    Series::Reference(r),
                    v,
                    Source::Reference(r, Box::new(config.clone())),
                ));
            }
        }
        Ok(pts)
    }

    /// A sweep figure (fig6, 7a, 7b, 8).
    fn sweep_figure(&self, spec: &SweepSpec) -> Result<Figure, ExpError> {
        Ok(self.fig(FigureKind::Sweep, spec.title, spec.x_label, self.sweep(spec)?))
    }

    /// SAC-PER runs per value, each its own labelled series (the trajectory figures and their
    /// sweeps), on the recipe (flight alone, phases π).
    fn variants(
        &self,
        values: &[f64],
        label: fn(f64) -> String,
        edit: fn(f64) -> Edit,
        seeds: &[u64],
    ) -> Result<Vec<Point>, ExpError> {
        values
            .iter()
            .map(|&v| Ok(point(Series::Variant(label(v)), v, self.runs(&[edit(v)], seeds)?)))
            .collect()
    }

    /// The tilt-handling comparison (fig5, fig9): proposed, no-tilt and ignore-tilt, phases
    /// searched per slot, and the proposed scheme with phases π beside them.
    fn tilt_arms(&self) -> [(Arm, &'static [u64]); 4] {
        [
            (Arm::PROPOSED, self.compared),
            (Arm::Scheme(Scheme::NoTilt, PhaseDesign::Optimized), self.compared),
            (Arm::Scheme(Scheme::IgnoreTilt, PhaseDesign::Optimized), self.compared),
            (Arm::PROPOSED_FIXED, self.plotted),
        ]
    }

    /// The recipe (flight alone) for each algorithm, the paper's exact MDP, and SAC-PER under
    /// the other phase designs, with the yardsticks of flight alone and of searched phases.
    fn fig4a(&self) -> Result<Figure, ExpError> {
        let mut pts = ALGORITHMS
            .iter()
            .map(|&a| {
                Ok(point(
                    Series::Algorithm(a),
                    0.0,
                    self.runs(&[Edit::Algo(a)], self.compared)?,
                ))
            })
            .collect::<Result<Vec<_>, ExpError>>()?;
        pts.push(point(
            Series::PaperMdp,
            0.0,
            self.runs(&[Edit::PaperMdp], self.compared)?,
        ));
        // Searched phases get the compared seeds: at the default point it is fig6's N = 40
        // series, and its ratio to go-to-best is a claim (issue 21's 0.98x target), which
        // this figure judges at the paper budget.
        for (design, seeds) in [
            (PhaseDesign::Optimized, self.compared),
            (PhaseDesign::Random, self.plotted),
            (PhaseDesign::Learned, self.plotted),
        ] {
            let arm = Arm::Scheme(Scheme::Proposed, design);
            pts.push(point(
                Series::Learned(Algo::SacPer, arm),
                0.0,
                self.runs(&arm.edits(), seeds)?,
            ));
        }
        for r in [Reference::GoToBest, Reference::GoToBestFixed] {
            pts.push(point(
                Series::Reference(r),
                0.0,
                Source::Reference(r, Box::new(self.base.clone())),
            ));
        }
        Ok(self.fig(
            FigureKind::Convergence,
            "Convergence: four learners, the paper's MDP, SAC-PER per phase design",
            "",
            pts,
        ))
    }

    fn fig4b(&self) -> Result<Figure, ExpError> {
        let pts = [("1e-4", 1e-4), ("1e-3", 1e-3), ("1e-2", 1e-2)]
            .iter()
            .map(|&(name, lr)| {
                Ok(point(
                    Series::Variant(format!("lr {name}")),
                    0.0,
                    self.runs(&[Edit::SacLearningRate(lr)], self.plotted)?,
                ))
            })
            .collect::<Result<_, ExpError>>()?;
        Ok(self.fig(
            FigureKind::Convergence,
            "SAC-PER at learning rates 1e-4, 1e-3, 1e-2",
            "",
            pts,
        ))
    }

    fn fig4c(&self) -> Result<Figure, ExpError> {
        let pts = self
            .compared
            .iter()
            .map(|&seed| {
                Ok(point(
                    Series::Variant(format!("seed {seed}")),
                    0.0,
                    self.runs(&[], &[seed])?,
                ))
            })
            .collect::<Result<_, ExpError>>()?;
        Ok(self.fig(FigureKind::Convergence, "SAC-PER over training seeds", "", pts))
    }

    fn fig5(&self) -> Result<Figure, ExpError> {
        let mut pts = Vec::new();
        for h in [100.0, 150.0] {
            for users in [2019, 2020] {
                for (arm, _) in self.tilt_arms() {
                    pts.push(point(
                        Series::Variant(format!("{} / H = {h} m / users {users}", arm.label())),
                        h,
                        self.runs(
                            &with(&[Edit::HeightM(h), Edit::ScenarioSeed(users)], &arm.edits()),
                            self.plotted,
                        )?,
                    ));
                }
            }
        }
        Ok(self.fig(
            FigureKind::Trajectories,
            "Trajectories, proposed vs no-tilt vs ignore-tilt, H = 100 / 150 m, user seeds 2019 / 2020",
            "",
            pts,
        ))
    }

    fn fig9(&self) -> Result<Figure, ExpError> {
        let mut pts = Vec::new();
        for h in [20.0, 50.0, 100.0, 150.0] {
            for (arm, seeds) in self.tilt_arms() {
                pts.push(point(
                    Series::Learned(Algo::SacPer, arm),
                    h,
                    self.runs(
                        &with(&[Edit::HeightM(h), Edit::ScenarioSeed(2018)], &arm.edits()),
                        seeds,
                    )?,
                ));
            }
        }
        Ok(self.fig(
            FigureKind::Sweep,
            "Sum-rate vs flight height H (user seed 2018)",
            "flight height H (m)",
            pts,
        ))
    }

    /// fig10 (trajectories) and fig10b (the sweep) share their runs; fig10b's "grows with the
    /// energy budget" compares them: the compared seeds.
    fn fig10(&self) -> Result<Figure, ExpError> {
        let pts = self.variants(
            &[8500.0, 9000.0, 9500.0],
            |e| format!("E_max = {e} J"),
            Edit::EnergyBudgetJ,
            self.compared,
        )?;
        let (kind, title) = if self.id == FigureId::Fig10 {
            (
                FigureKind::Trajectories,
                "Trajectories under energy budgets 8500 / 9000 / 9500 J",
            )
        } else {
            (FigureKind::Sweep, "Sum-rate vs energy budget")
        };
        Ok(self.fig(kind, title, "energy budget E_max (J)", pts))
    }

    /// fig11 (trajectories) and fig11b (the sweep) share their runs.
    fn fig11(&self) -> Result<Figure, ExpError> {
        let pts = self.variants(
            &[0.0, 1.0, 2.0, 5.0],
            |e| format!("ε0 = {e} m"),
            Edit::PositionErrorStdM,
            self.plotted,
        )?;
        let (kind, title) = if self.id == FigureId::Fig11 {
            (FigureKind::Trajectories, "Trajectories under position uncertainty ε0")
        } else {
            (FigureKind::Sweep, "Sum-rate vs position uncertainty ε0")
        };
        Ok(self.fig(kind, title, "position error ε0 (m, per axis)", pts))
    }

    /// Two ARIS; they train for 400 000 steps at the paper's length (the long and paper
    /// budgets).
    fn fig12(&self) -> Result<Figure, ExpError> {
        let steps = if matches!(self.budget, Budget::Long | Budget::Paper) {
            400_000
        } else {
            self.base.run.steps
        };
        let arm = Arm::TwoAris(PhaseDesign::Fixed);
        Ok(self.fig(
            FigureKind::Convergence,
            "Two ARIS with d_min = 10 m",
            "",
            vec![point(
                Series::Learned(Algo::SacPer, arm),
                0.0,
                self.runs(&with(&arm.edits(), &[Edit::Steps(steps)]), self.plotted)?,
            )],
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_long_budget_gives_compared_series_ten_seeds_and_stages_them() {
        let seeds = |f: &Figure, series: &Series| -> Vec<u64> {
            let p = f.points.iter().find(|p| &p.series == series).unwrap();
            match &p.source {
                Source::Runs(c) => c.iter().map(|c| c.run.seed).collect(),
                Source::Reference(..) => vec![],
            }
        };
        let f6 = figure(FigureId::Fig6, Budget::Long).unwrap();
        assert_eq!(seeds(&f6, &SAC_PER), (1..=10).collect::<Vec<u64>>());
        // fig6 compares PPO; fig7b does not, and gives it the plotted seeds.
        let ppo = Series::Learned(Algo::Ppo, Arm::PROPOSED);
        assert_eq!(seeds(&f6, &ppo).len(), 10);
        let f7b = figure(FigureId::Fig7b, Budget::Long).unwrap();
        assert_eq!(seeds(&f7b, &ppo), vec![1, 2, 3, 4, 5]);
        // The start at the hover point: fig6 and fig7b, not fig7a; its runs start at (60, 60).
        let from = Series::Learned(Algo::SacPer, Arm::FromHoverPoint(PhaseDesign::Optimized));
        assert!(f7b.points.iter().any(|p| p.series == from));
        assert!(
            !figure(FigureId::Fig7a, Budget::Long)
                .unwrap()
                .points
                .iter()
                .any(|p| p.series == from)
        );
        let p = f6.points.iter().find(|p| p.series == from).unwrap();
        let Source::Runs(c) = &p.source else { panic!("learned") };
        assert_eq!(c[0].env.scenario.start_positions_m[0], c[0].env.scheme.fixed_position_m);
        assert_eq!(c[0].env.mdp.phases, PhaseDesign::Optimized);
        assert_eq!(
            from.to_string(),
            "SAC-PER / proposed + optimized phases from the hover point"
        );
        // `--max-seeds 5`: the first five of each point, the same configurations.
        let staged = f6.clone().first_seeds(5);
        assert_eq!(seeds(&staged, &SAC_PER), vec![1, 2, 3, 4, 5]);
        let (Source::Runs(a), Source::Runs(b)) = (&f6.points[0].source, &staged.points[0].source) else {
            panic!("learned")
        };
        assert_eq!(a[..5], b[..]);
    }

    #[test]
    fn every_figure_is_defined_at_every_budget() {
        for b in Budget::ALL {
            for id in FigureId::ALL {
                let f = figure(id, b).unwrap();
                assert!(!f.points.is_empty(), "{id}");
                assert_eq!(f.id, id);
                // A reference builds the environment of its own design from the point's
                // configuration, so one of random phases would give the cached rows (keyed by
                // that configuration) a meaning they had not had; no figure asks for one.
                for p in &f.points {
                    if let Source::Reference(_, c) = &p.source {
                        assert_ne!(c.env.mdp.phases, aris_env::PhaseDesign::Random, "{id}");
                    }
                }
            }
        }
        // Names round-trip; an unknown one is refused naming it and the list.
        for id in FigureId::ALL {
            assert_eq!(id.as_str().parse::<FigureId>().unwrap(), id);
        }
        let e = "fig99".parse::<FigureId>().unwrap_err().to_string();
        assert!(e.contains("fig99") && e.contains("fig4a, fig4b"), "{e}");
    }

    #[test]
    fn series_names_are_the_csv_names() {
        assert_eq!(SAC_PER.to_string(), "SAC-PER / proposed + optimized phases");
        assert_eq!(SAC_PER_FIXED.to_string(), "SAC-PER / proposed + fixed phases");
        assert_eq!(
            Series::Unlearned(Arm::Scheme(Scheme::Fixed, PhaseDesign::Optimized)).to_string(),
            "fixed RIS + optimized phases"
        );
        assert_eq!(Series::PaperMdp.to_string(), "SAC-PER (paper MDP)");
        assert_eq!(Series::Algorithm(Algo::Ddpg).to_string(), "DDPG");
        assert_eq!(
            Series::Learned(Algo::SacPer, Arm::RANDOM_PHASE).to_string(),
            "SAC-PER / random phase"
        );
        assert_eq!(
            Series::Reference(Reference::GoToBestFixed).to_string(),
            "go-to-best with fixed phases (reference)"
        );
    }

    #[test]
    fn edits_change_only_their_field() {
        let base = RunConfig::recipe(Budget::Quick);
        let e = edited(&base, &[Edit::Elements(80), Edit::ScenarioSeed(2019)]).unwrap();
        assert_eq!((e.env.scenario.n_elements, e.env.seeds.scenario), (80, 2019));
        let mut back = e.clone();
        back.env.scenario = base.env.scenario.clone();
        back.env.seeds = base.env.seeds.clone();
        assert_eq!(back, base);
        // An edit that breaks a rule is refused, naming the field.
        let err = edited(&base, &[Edit::Users(0)]).unwrap_err().to_string();
        assert!(err.contains("scenario.k_users"), "{err}");
    }
}
