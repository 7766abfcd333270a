//! The phases of a slot: learned (from the action), fixed, random, or searched on the slot's
//! channel (`PhaseSearch`), and the slot's channel and sum-rate.

use super::{ATTITUDE_ACTIONS, ArisEnv};
use crate::config::PhaseDesign;
use crate::error::EnvError;
use crate::rng;
use aris_beamforming::ZfWorkspace;
use aris_channel::{ArisPose, ChannelModel, ChannelWorkspace, RisMount};
use aris_dynamics::math::wrap_two_pi;
use aris_dynamics::{EulerAngles, Vec2, Vec3};
use rand::Rng;
use std::f64::consts::{PI, TAU};

/// How phases are chosen in `step`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum PhaseMode {
    /// As the phase design gives them: from the action (`learned`), π (`fixed`, and where
    /// `optimized` starts), or uniform at random (`random`).
    #[default]
    FromAction,
    /// The `phase-optimized` reference: per slot, coordinate descent over a grid of the N̄
    /// phases of every ARIS, starting from the action's phases, maximizing the slot's sum-rate
    /// with zero forcing and water-filling. Overrides the action's (and random) phases.
    Optimized(PhaseSearch),
}

/// Settings of the phase coordinate descent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PhaseSearch {
    /// Grid points per phase over [0, 2π).
    pub levels: usize,
    /// Passes over all sub-surfaces on the grid.
    pub sweeps: usize,
    /// Rounds of continuous refinement after the grid: each tries every phase ± δ, δ starting
    /// at half the grid spacing and halving every round.
    pub refine: usize,
    /// Random starting phases searched besides the given ones (drawn from a fixed stream, the
    /// same every slot); the best result is kept.
    pub starts: usize,
    /// Also start from the previous slot's chosen phases (an episode's first slot has none).
    pub warm: bool,
}

impl PhaseSearch {
    /// A grid search without refinement or extra starts.
    pub const fn grid(levels: usize, sweeps: usize) -> Self {
        Self {
            levels,
            sweeps,
            refine: 0,
            starts: 0,
            warm: false,
        }
    }

    /// The much finer yardstick of issue 21: 64 levels × 6 sweeps, the best of the given start
    /// and 7 random ones.
    pub const fn fine() -> Self {
        Self {
            levels: 64,
            sweeps: 6,
            refine: 0,
            starts: 7,
            warm: false,
        }
    }
}

impl Default for PhaseSearch {
    /// Four starts (the given phases π, the previous slot's phases and two random ones), each
    /// 6 levels × 1 sweep and 5 rounds of ± δ refinement: about 1.9× the
    /// evaluations of the former 16 × 2 grid (130 per slot with N̄ = 4) for 99.1–99.4% of a
    /// 64 × 6, eight-start search's rate at go-to-best's hover points, against 93–97% before
    /// (`examples/phase_search.rs`, docs/model.md section 8).
    fn default() -> Self {
        Self {
            levels: 6,
            sweeps: 1,
            refine: 5,
            starts: 2,
            warm: true,
        }
    }
}

impl ArisEnv {
    /// ARIS i's phases from its action entries `a` under the phase design (random phases draw
    /// from the scheme's own stream).
    pub(super) fn set_phases(&mut self, i: usize, a: &[f64]) {
        let phases = &mut self.phases[i * self.n_sub..(i + 1) * self.n_sub];
        match self.design {
            PhaseDesign::Learned => {
                let off = if self.config.scheme.name.controls_attitude() {
                    ATTITUDE_ACTIONS
                } else {
                    0
                };
                for (ph, &x) in phases.iter_mut().zip(&a[off..]) {
                    *ph = PI * (x + 1.0);
                }
            }
            // Action 0's phase: kept, or where the search starts.
            PhaseDesign::Fixed | PhaseDesign::Optimized => phases.fill(PI),
            PhaseDesign::Random => {
                for ph in phases.iter_mut() {
                    *ph = self.extra.random_range(0.0..TAU);
                }
            }
        }
    }

    /// The slot's channel at the poses set, and its sum-rate by zero forcing and water-filling
    /// with the slot's phases, searched first under [`PhaseMode::Optimized`].
    pub(super) fn slot_sum_rate(&mut self) -> Result<f64, EnvError> {
        let p_max = self.config.channel.bs_power_w;
        let optimized = matches!(self.phase_mode, PhaseMode::Optimized(_));
        // The generator state of the slot's draw, for ignore-tilt's level-RIS copy of it.
        let same_draw = (optimized && self.ws_level.is_some()).then(|| self.fading.clone());
        self.ws
            .realize(&self.channel, &self.poses, &self.users, self.mount, &mut self.fading)
            .map_err(|e| EnvError::Physics(e.to_string()))?;
        Ok(match self.phase_mode {
            PhaseMode::FromAction => self.rate_of_phases()?,
            PhaseMode::Optimized(search) => {
                // Ignoring tilt, a phase designer searches the level-RIS channel of the same
                // fading draw; the slot then gets the rate of those phases on the true, tilted
                // channel.
                let designer = match (self.ws_level.as_mut(), same_draw) {
                    (Some(level), Some(mut draw)) => {
                        level
                            .realize(&self.channel, &self.poses, &self.users, RisMount::Level, &mut draw)
                            .map_err(|e| EnvError::Physics(e.to_string()))?;
                        level
                    }
                    _ => &mut self.ws,
                };
                let mut slot = SlotSolver::new(designer, &mut self.zf, &self.channel, self.noise_w, p_max);
                let rate = search_phases(&mut slot, &mut self.phases, &mut self.search, search)?;
                if self.ws_level.is_some() {
                    self.rate_of_phases()?
                } else {
                    rate
                }
            }
        })
    }

    /// The sum-rate of the slot's realized channel with the slot's phases as they are.
    fn rate_of_phases(&mut self) -> Result<f64, EnvError> {
        let p_max = self.config.channel.bs_power_w;
        SlotSolver::new(&mut self.ws, &mut self.zf, &self.channel, self.noise_w, p_max).rate(&self.phases)
    }

    /// Slot evaluations (one zero-forcing and water-filling solve each) that this
    /// environment's phase searches have made, in `step` and [`ArisEnv::hover_sum_rate`]: the
    /// search's cost, counted.
    pub fn phase_evaluations(&self) -> u64 {
        self.search.evaluations
    }

    /// Expected sum-rate of ARIS hovering level at `positions_xy` (height H), averaged over
    /// `draws` fading draws from `seed`, with phases from `search` (the phase-optimized
    /// reference). Used by the `go-to-best` reference; does not touch the episode state.
    pub fn hover_sum_rate(
        &mut self,
        positions_xy: &[Vec2],
        draws: usize,
        search: PhaseSearch,
        seed: u64,
    ) -> Result<f64, EnvError> {
        if positions_xy.len() != self.n_aris {
            return Err(EnvError::Physics(format!(
                "`positions_xy` has {} entries, expected {}",
                positions_xy.len(),
                self.n_aris
            )));
        }
        let h = self.config.scenario.height_m;
        let mut poses = self.poses.clone();
        for (p, xy) in poses.iter_mut().zip(positions_xy) {
            *p = ArisPose {
                position_m: Vec3::new(xy.x, xy.y, h),
                attitude: EulerAngles::LEVEL,
            };
        }
        let mut rng = rng::REFERENCE.generator(seed);
        let mut phases = vec![0.0; self.phases.len()];
        let mut scratch = SearchScratch::new(phases.len());
        let (mut total, p_max) = (0.0, self.config.channel.bs_power_w);
        for _ in 0..draws.max(1) {
            self.ws
                .realize(&self.channel, &poses, &self.users, self.mount, &mut rng)
                .map_err(|e| EnvError::Physics(e.to_string()))?;
            phases.fill(0.0);
            let mut slot = SlotSolver::new(&mut self.ws, &mut self.zf, &self.channel, self.noise_w, p_max);
            total += search_phases(&mut slot, &mut phases, &mut scratch, search)?;
        }
        self.search.evaluations += scratch.evaluations;
        Ok(total / draws.max(1) as f64)
    }
}

/// What evaluating a slot's phases needs: the slot's realized channel (its workspace), the
/// zero-forcing workspace, the channel model, the noise power and the BS power budget.
pub(super) struct SlotSolver<'a> {
    pub(super) ws: &'a mut ChannelWorkspace,
    pub(super) zf: &'a mut ZfWorkspace,
    pub(super) model: &'a ChannelModel,
    pub(super) noise_w: f64,
    pub(super) p_max: f64,
}

impl<'a> SlotSolver<'a> {
    pub(super) fn new(
        ws: &'a mut ChannelWorkspace,
        zf: &'a mut ZfWorkspace,
        model: &'a ChannelModel,
        noise_w: f64,
        p_max: f64,
    ) -> Self {
        Self {
            ws,
            zf,
            model,
            noise_w,
            p_max,
        }
    }

    /// Sum-rate of the realized channel with the given phases (zero forcing and
    /// water-filling); leaves the workspaces holding that solution.
    pub(super) fn rate(&mut self, phases: &[f64]) -> Result<f64, EnvError> {
        let ch = self
            .ws
            .cascade(self.model, phases)
            .map_err(|e| EnvError::Physics(e.to_string()))?;
        Ok(self
            .zf
            .solve(&ch.v, &ch.covered, self.noise_w, self.p_max)
            .map_err(|e| EnvError::Physics(e.to_string()))?
            .sum_rate)
    }
}

/// Buffers of [`search_phases`], and the previous slot's chosen phases for its warm start.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct SearchScratch {
    pub(super) trial: Vec<f64>,
    pub(super) start: Vec<f64>,
    pub(super) best: Vec<f64>,
    /// The last chosen phases, valid when `has_previous` (not at the start of an episode).
    pub(super) previous: Vec<f64>,
    pub(super) has_previous: bool,
    /// Slot evaluations (zero forcing and water-filling) of every search so far.
    pub(super) evaluations: u64,
}

impl SearchScratch {
    pub(super) fn new(n: usize) -> Self {
        Self {
            trial: vec![0.0; n],
            start: vec![0.0; n],
            best: vec![0.0; n],
            previous: vec![0.0; n],
            has_previous: false,
            evaluations: 0,
        }
    }
}

/// The phase search of a slot: from `phases`, the previous slot's phases (`search.warm`) and
/// `search.starts` random starts, each given coordinate descent over a grid and `search.refine`
/// rounds of ± δ refinement. Leaves the best phases in `phases` and the workspaces holding
/// their solution. Only improvements are accepted, so the result is never worse than the
/// starting phases.
pub(super) fn search_phases(
    slot: &mut SlotSolver<'_>,
    phases: &mut [f64],
    scratch: &mut SearchScratch,
    search: PhaseSearch,
) -> Result<f64, EnvError> {
    let SearchScratch {
        trial,
        start,
        best: best_phases,
        previous,
        has_previous,
        evaluations,
    } = scratch;
    let mut best = descend(slot, phases, trial, evaluations, search)?;
    best_phases.copy_from_slice(phases);
    let warm = (search.warm && *has_previous).then_some(&*previous);
    let mut rng = rng::PHASE_STARTS.generator(0x5EA2_C4E5);
    for k in 0..search.starts + usize::from(warm.is_some()) {
        match (k, warm) {
            (0, Some(w)) => start.copy_from_slice(w),
            _ => start.iter_mut().for_each(|p| *p = rng.random_range(0.0..TAU)),
        }
        let r = descend(slot, start, trial, evaluations, search)?;
        if r > best {
            best = r;
            best_phases.copy_from_slice(start);
        }
    }
    phases.copy_from_slice(best_phases);
    previous.copy_from_slice(phases);
    *has_previous = true;
    // Leave the workspaces holding the chosen phases' solution.
    *evaluations += 1;
    slot.rate(phases)
}

/// One start of [`search_phases`]: the grid sweeps, then the refinement; returns the rate of
/// the phases it leaves in `phases`.
fn descend(
    slot: &mut SlotSolver<'_>,
    phases: &mut [f64],
    trial: &mut [f64],
    evaluations: &mut u64,
    search: PhaseSearch,
) -> Result<f64, EnvError> {
    let levels = search.levels.max(1);
    let mut rate = |trial: &[f64]| {
        *evaluations += 1;
        slot.rate(trial)
    };
    let mut best = rate(phases)?;
    trial.copy_from_slice(phases);
    for _ in 0..search.sweeps {
        let mut improved = false;
        for idx in 0..phases.len() {
            for g in 0..levels {
                trial[idx] = TAU * g as f64 / levels as f64;
                let r = rate(trial)?;
                if r > best {
                    best = r;
                    phases[idx] = trial[idx];
                    improved = true;
                }
            }
            trial[idx] = phases[idx];
        }
        if !improved {
            break;
        }
    }
    let mut delta = PI / levels as f64;
    for _ in 0..search.refine {
        for idx in 0..phases.len() {
            for step in [delta, -delta] {
                trial[idx] = wrap_two_pi(phases[idx] + step);
                let r = rate(trial)?;
                if r > best {
                    best = r;
                    phases[idx] = trial[idx];
                    break;
                }
            }
            trial[idx] = phases[idx];
        }
        delta *= 0.5;
    }
    Ok(best)
}
