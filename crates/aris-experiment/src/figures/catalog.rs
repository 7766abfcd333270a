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

use super::edit::{Edit, edited};
use super::points::*;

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
mod tests;
