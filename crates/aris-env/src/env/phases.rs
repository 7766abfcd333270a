//! The phases of a slot: learned (from the action), fixed, random, or searched on the slot's
//! channel (`PhaseSearch`), and the slot's channel and sum-rate.

use super::phase_terms::SlotTerms;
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

/// Settings of the phase coordinate descent of the `optimized` design (`mdp.phase_search`):
/// per slot, coordinate descent over a grid of the N̄ phases of every ARIS, starting from π,
/// maximizing the slot's sum-rate with zero forcing and water-filling.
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
    /// How each candidate is evaluated; both give the same rates (to rounding), at different
    /// costs.
    pub evaluation: PhaseEvaluation,
    /// The order of the grid and the refinement.
    pub order: SearchOrder,
}

/// In which order a start's coordinate descent takes the grid and the refinement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SearchOrder {
    /// `sweeps` passes of the grid over every coordinate (stopping early when a pass changes
    /// nothing), then `refine` passes of ± δ over every coordinate, δ halving per pass (issue
    /// 21's search).
    #[default]
    GridThenRefine,
    /// Each pass visits every coordinate once and gives it the grid, then `refine` ± δ steps
    /// with δ halving, while its candidates share one structured setup; `sweeps` passes,
    /// stopping early when a pass changes nothing.
    PerCoordinate,
    /// As `GridThenRefine`, but only the given number of starts, those with the best rates
    /// after their grid sweeps, get the refinement (most of a start's evaluations): the other
    /// starts only screen the landscape.
    RefineBest(usize),
    /// Every start gets one sweep of the grid; the given number of best starts then get the
    /// remaining `sweeps − 1` sweeps and the refinement.
    ScreenBest(usize),
}

/// How a phase search evaluates its candidate phases. Both give every candidate the sum-rate
/// of zero forcing and water-filling on the slot's channel, equal to within rounding, so the
/// search visits the same candidates either way; they differ in cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PhaseEvaluation {
    /// Each candidate from scratch: its V (27), Gram matrix, factorization, precoder and
    /// water-filling (issue 21's search).
    Full,
    /// The candidates of one coordinate share all but one term of V, so the Gram matrix is a
    /// rank-2 update in that phase, `V Vᴴ = G0 + θ C + conj(θ) Cᴴ`; each candidate costs a
    /// K×K sum, a K×K factorization and the water-filling (`phase_terms.rs`).
    #[default]
    Structured,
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
            evaluation: PhaseEvaluation::Structured,
            order: SearchOrder::GridThenRefine,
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
            evaluation: PhaseEvaluation::Structured,
            order: SearchOrder::GridThenRefine,
        }
    }
}

impl PhaseSearch {
    /// Issue 21's default, each candidate evaluated from scratch ([`PhaseEvaluation::Full`]):
    /// four starts (the given phases π, the previous slot's phases and two random ones), each
    /// 6 levels × 1 sweep and 5 rounds of ± δ refinement.
    pub const fn issue_21() -> Self {
        Self {
            levels: 6,
            sweeps: 1,
            refine: 5,
            starts: 2,
            warm: true,
            evaluation: PhaseEvaluation::Full,
            order: SearchOrder::GridThenRefine,
        }
    }
}

impl PhaseSearch {
    /// The structured search (`mdp.phase_search = "structured"`, the default): ten starts
    /// (the given phases, the previous slot's and eight random ones) each given one sweep of
    /// the 6-level grid; the three best then get two more sweeps and issue 21's 5 rounds of
    /// ± δ refinement ([`SearchOrder::ScreenBest`]); every candidate evaluated by the rank-2
    /// Gram update ([`PhaseEvaluation::Structured`]). It reaches ≥ 0.99× the fine yardstick
    /// at (90, 80), (60, 60) and (20, 20), N = 40 and 200, on tuning and held-out draws,
    /// where issue 21's reached 0.974× at (20, 20) with N = 200 (docs/model.md section 8).
    pub const fn structured() -> Self {
        Self {
            levels: 6,
            sweeps: 3,
            refine: 5,
            starts: 8,
            warm: true,
            evaluation: PhaseEvaluation::Structured,
            order: SearchOrder::ScreenBest(3),
        }
    }
}

impl Default for PhaseSearch {
    /// [`PhaseSearch::structured`], the default of `mdp.phase_search`.
    fn default() -> Self {
        Self::structured()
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
    /// with the slot's phases, searched first under the `optimized` design.
    pub(super) fn slot_sum_rate(&mut self) -> Result<f64, EnvError> {
        let p_max = self.config.channel.bs_power_w;
        let optimized = self.design == PhaseDesign::Optimized;
        // The generator state of the slot's draw, for ignore-tilt's level-RIS copy of it.
        let same_draw = (optimized && self.ws_level.is_some()).then(|| self.fading.clone());
        self.ws
            .realize(&self.channel, &self.poses, &self.users, self.mount, &mut self.fading)?;
        if !optimized {
            return self.rate_of_phases();
        }
        // Ignoring tilt, a phase designer searches the level-RIS channel of the same fading
        // draw; the slot then gets the rate of those phases on the true, tilted channel.
        let designer = match (self.ws_level.as_mut(), same_draw) {
            (Some(level), Some(mut draw)) => {
                level.realize(&self.channel, &self.poses, &self.users, RisMount::Level, &mut draw)?;
                level
            }
            _ => &mut self.ws,
        };
        let search = self.config.mdp.phase_search;
        let mut slot = SlotSolver::new(designer, &mut self.zf, &self.channel, self.noise_w, p_max);
        let rate = search_phases(&mut slot, &mut self.phases, &mut self.search, search)?;
        if self.ws_level.is_some() {
            self.rate_of_phases()
        } else {
            Ok(rate)
        }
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
            return Err(EnvError::PositionsLength {
                found: positions_xy.len(),
                expected: self.n_aris,
            });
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
                .realize(&self.channel, &poses, &self.users, self.mount, &mut rng)?;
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
        let ch = self.ws.cascade(self.model, phases)?;
        Ok(self.zf.solve(&ch.v, &ch.covered, self.noise_w, self.p_max)?.sum_rate)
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
    /// The slot's V term by term, for [`PhaseEvaluation::Structured`].
    terms: SlotTerms,
    /// [`SearchOrder::RefineBest`]: every start's phases after its grid, then its rate.
    pool: Vec<f64>,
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
            terms: SlotTerms::default(),
            pool: Vec::new(),
        }
    }
}

/// How a search evaluates its candidates: the one search algorithm ([`descend`]) over either.
trait Candidates {
    /// The rate of `phases` as they are.
    fn rate_of(&mut self, phases: &[f64]) -> Result<f64, EnvError>;
    /// Coordinate `idx` is about to be varied, the others staying as in `phases`.
    fn open(&mut self, phases: &[f64], idx: usize);
    /// The rate of `phases` with entry `idx` (the open one) replaced by `phase`.
    fn rate_with(&mut self, phases: &[f64], idx: usize, phase: f64) -> Result<f64, EnvError>;
    /// [`rate_with`](Candidates::rate_with) of two phases (both candidates of the open
    /// coordinate, independent of each other).
    fn rate_with2(&mut self, phases: &[f64], idx: usize, two: [f64; 2]) -> Result<[f64; 2], EnvError> {
        Ok([
            self.rate_with(phases, idx, two[0])?,
            self.rate_with(phases, idx, two[1])?,
        ])
    }
    /// Coordinate `idx` settled at `phases[idx]`.
    fn close(&mut self, phases: &[f64], idx: usize);
    /// A pass over the coordinates begins at `phases` (where an evaluator that updates its
    /// state coordinate by coordinate drops its rounding).
    fn refresh(&mut self, phases: &[f64]);
}

/// [`PhaseEvaluation::Full`]: every candidate's V, Gram matrix, zero forcing and water-filling.
struct FullCandidates<'s, 'a> {
    slot: &'s mut SlotSolver<'a>,
    trial: &'s mut [f64],
}

impl Candidates for FullCandidates<'_, '_> {
    fn rate_of(&mut self, phases: &[f64]) -> Result<f64, EnvError> {
        self.slot.rate(phases)
    }
    fn open(&mut self, phases: &[f64], _idx: usize) {
        self.trial.copy_from_slice(phases);
    }
    fn rate_with(&mut self, _phases: &[f64], idx: usize, phase: f64) -> Result<f64, EnvError> {
        self.trial[idx] = phase;
        self.slot.rate(self.trial)
    }
    fn close(&mut self, _phases: &[f64], _idx: usize) {}
    fn refresh(&mut self, _phases: &[f64]) {}
}

/// [`PhaseEvaluation::Structured`]: a coordinate's candidates by the rank-2 update of its Gram
/// matrix ([`SlotTerms`]).
struct StructuredCandidates<'s> {
    terms: &'s mut SlotTerms,
    zf: &'s mut ZfWorkspace,
    noise_w: f64,
    p_max: f64,
}

impl Candidates for StructuredCandidates<'_> {
    fn rate_of(&mut self, phases: &[f64]) -> Result<f64, EnvError> {
        self.terms.rate_at_phases(self.zf, phases, self.noise_w, self.p_max)
    }
    fn open(&mut self, phases: &[f64], idx: usize) {
        self.terms.open(idx, phases[idx]);
    }
    fn rate_with(&mut self, _phases: &[f64], idx: usize, phase: f64) -> Result<f64, EnvError> {
        debug_assert_eq!(idx, self.terms.open_coordinate());
        self.terms.rate_at(self.zf, phase, self.noise_w, self.p_max)
    }
    fn rate_with2(&mut self, _phases: &[f64], idx: usize, two: [f64; 2]) -> Result<[f64; 2], EnvError> {
        debug_assert_eq!(idx, self.terms.open_coordinate());
        self.terms.rate_at2(self.zf, two, self.noise_w, self.p_max)
    }
    fn close(&mut self, phases: &[f64], idx: usize) {
        self.terms.close(phases[idx]);
    }
    fn refresh(&mut self, phases: &[f64]) {
        self.terms.set_phases(phases);
    }
}

/// The phase search of a slot: from `phases`, the previous slot's phases (`search.warm`) and
/// `search.starts` random starts, each given coordinate descent over a grid and `search.refine`
/// rounds of ± δ refinement. Leaves the best phases in `phases` and the workspaces holding
/// their solution. Only improvements are accepted, so the result is never worse than the
/// starting phases. The rate returned is always that of a full evaluation of the chosen phases.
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
        terms,
        pool,
    } = scratch;
    let warm = (search.warm && *has_previous).then_some(&*previous);
    match search.evaluation {
        PhaseEvaluation::Full => {
            let mut eval = FullCandidates {
                slot: &mut *slot,
                trial,
            };
            let bufs = StartBuffers {
                start,
                best_phases,
                pool,
            };
            starts(&mut eval, phases, bufs, warm, evaluations, search)?;
        }
        PhaseEvaluation::Structured => {
            terms.load(slot.ws, slot.model)?;
            let mut eval = StructuredCandidates {
                terms,
                zf: &mut *slot.zf,
                noise_w: slot.noise_w,
                p_max: slot.p_max,
            };
            let bufs = StartBuffers {
                start,
                best_phases,
                pool,
            };
            starts(&mut eval, phases, bufs, warm, evaluations, search)?;
        }
    }
    previous.copy_from_slice(phases);
    *has_previous = true;
    // Leave the workspaces holding the chosen phases' solution.
    *evaluations += 1;
    slot.rate(phases)
}

/// The buffers of [`starts`].
struct StartBuffers<'b> {
    start: &'b mut [f64],
    best_phases: &'b mut [f64],
    pool: &'b mut Vec<f64>,
}

/// The starts of [`search_phases`]: `phases` itself, the warm start and the random ones, each
/// descended (under [`SearchOrder::RefineBest`], each given its grid and the best refined);
/// leaves the best in `phases`.
fn starts<E: Candidates>(
    eval: &mut E,
    phases: &mut [f64],
    bufs: StartBuffers<'_>,
    warm: Option<&Vec<f64>>,
    evaluations: &mut u64,
    search: PhaseSearch,
) -> Result<(), EnvError> {
    let StartBuffers {
        start,
        best_phases,
        pool,
    } = bufs;
    // Under RefineBest every start first gets the grid alone, under ScreenBest one sweep;
    // the best `m` then get the rest (`second_sweeps` sweeps and the refinement).
    let (refine_best, first_stage, second_sweeps) = match search.order {
        SearchOrder::RefineBest(m) => (
            Some(m.max(1)),
            PhaseSearch {
                refine: 0,
                order: SearchOrder::GridThenRefine,
                ..search
            },
            0,
        ),
        SearchOrder::ScreenBest(m) => (
            Some(m.max(1)),
            PhaseSearch {
                sweeps: search.sweeps.min(1),
                refine: 0,
                order: SearchOrder::GridThenRefine,
                ..search
            },
            search.sweeps.saturating_sub(1),
        ),
        _ => (None, search, 0),
    };
    let n = phases.len();
    pool.clear();
    let mut best = descend(eval, phases, evaluations, first_stage)?;
    best_phases.copy_from_slice(phases);
    if refine_best.is_some() {
        pool.extend_from_slice(phases);
        pool.push(best);
    }
    let mut rng = rng::PHASE_STARTS.generator(0x5EA2_C4E5);
    for k in 0..search.starts + usize::from(warm.is_some()) {
        match (k, warm) {
            (0, Some(w)) => start.copy_from_slice(w),
            _ => start.iter_mut().for_each(|p| *p = rng.random_range(0.0..TAU)),
        }
        let r = descend(eval, start, evaluations, first_stage)?;
        if refine_best.is_some() {
            pool.extend_from_slice(start);
            pool.push(r);
        }
        if r > best {
            best = r;
            best_phases.copy_from_slice(start);
        }
    }
    if let Some(m) = refine_best {
        // The m best starts after the grid (the earlier start on a tie), each refined.
        let mut best_refined = f64::NEG_INFINITY;
        for _ in 0..m.min(pool.len() / (n + 1)) {
            let chosen = (0..pool.len() / (n + 1))
                .filter(|&s| pool[s * (n + 1) + n] > f64::NEG_INFINITY)
                .max_by(|&a, &b| pool[a * (n + 1) + n].total_cmp(&pool[b * (n + 1) + n]).then(b.cmp(&a)))
                .expect("a start is left");
            start.copy_from_slice(&pool[chosen * (n + 1)..chosen * (n + 1) + n]);
            let rate = std::mem::replace(&mut pool[chosen * (n + 1) + n], f64::NEG_INFINITY);
            eval.refresh(start);
            let r = finish_from(eval, start, rate, evaluations, search, second_sweeps)?;
            if r > best_refined {
                best_refined = r;
                best_phases.copy_from_slice(start);
            }
        }
    }
    phases.copy_from_slice(best_phases);
    Ok(())
}

/// The second stage of [`SearchOrder::RefineBest`] and [`SearchOrder::ScreenBest`]: `sweeps`
/// more grid sweeps and the refinement, from `phases` at rate `rate` (the evaluator refreshed
/// at them); returns the rate of the phases it leaves.
fn finish_from<E: Candidates>(
    eval: &mut E,
    phases: &mut [f64],
    rate: f64,
    evaluations: &mut u64,
    search: PhaseSearch,
    sweeps: usize,
) -> Result<f64, EnvError> {
    let mut d = Descent {
        eval,
        phases,
        evaluations,
        best: rate,
        levels: search.levels.max(1),
    };
    d.sweeps(sweeps)?;
    d.refine(search.refine)?;
    Ok(d.best)
}

/// One start of [`search_phases`]: the grid sweeps and the refinement in `search.order`;
/// returns the rate of the phases it leaves in `phases`.
fn descend<E: Candidates>(
    eval: &mut E,
    phases: &mut [f64],
    evaluations: &mut u64,
    search: PhaseSearch,
) -> Result<f64, EnvError> {
    *evaluations += 1;
    let best = eval.rate_of(phases)?;
    let mut d = Descent {
        eval,
        phases,
        evaluations,
        best,
        levels: search.levels.max(1),
    };
    let delta0 = PI / d.levels as f64;
    let n = d.phases.len();
    match search.order {
        SearchOrder::GridThenRefine => {
            d.sweeps(search.sweeps)?;
            d.refine(search.refine)?;
        }
        SearchOrder::RefineBest(_) | SearchOrder::ScreenBest(_) => {
            unreachable!("`starts` splits these into their stages")
        }
        SearchOrder::PerCoordinate => {
            for sweep in 0..search.sweeps {
                if sweep > 0 {
                    d.eval.refresh(d.phases);
                }
                let mut improved = false;
                for idx in 0..n {
                    d.eval.open(d.phases, idx);
                    improved |= d.grid(idx)?;
                    let mut delta = delta0;
                    for _ in 0..search.refine {
                        improved |= d.step(idx, delta)?;
                        delta *= 0.5;
                    }
                    d.eval.close(d.phases, idx);
                }
                if !improved {
                    break;
                }
            }
        }
    }
    Ok(d.best)
}

/// The state of one [`descend`]: the phases, the best rate so far, the count.
struct Descent<'d, E> {
    eval: &'d mut E,
    phases: &'d mut [f64],
    evaluations: &'d mut u64,
    best: f64,
    levels: usize,
}

impl<E: Candidates> Descent<'_, E> {
    /// Tries phase `candidate` at the open coordinate `idx`; keeps it if it improves the rate.
    fn try_phase(&mut self, idx: usize, candidate: f64) -> Result<bool, EnvError> {
        *self.evaluations += 1;
        let r = self.eval.rate_with(self.phases, idx, candidate)?;
        Ok(self.take(idx, candidate, r))
    }

    /// Keeps `candidate` at coordinate `idx` if its rate `r` improves on the best; whether it
    /// did.
    fn take(&mut self, idx: usize, candidate: f64, r: f64) -> bool {
        let better = r > self.best;
        if better {
            self.best = r;
            self.phases[idx] = candidate;
        }
        better
    }

    /// The grid of `levels` phases at coordinate `idx`; whether it moved.
    fn grid(&mut self, idx: usize) -> Result<bool, EnvError> {
        let levels = self.levels;
        let level = |g: usize| TAU * g as f64 / levels as f64;
        let mut moved = false;
        // The levels do not depend on each other's outcome: evaluated two at a time, then
        // taken in order, as one at a time would.
        let mut g = 0;
        while g + 1 < self.levels {
            let two = [level(g), level(g + 1)];
            *self.evaluations += 2;
            let rates = self.eval.rate_with2(self.phases, idx, two)?;
            for (candidate, r) in two.into_iter().zip(rates) {
                moved |= self.take(idx, candidate, r);
            }
            g += 2;
        }
        if g < self.levels {
            moved |= self.try_phase(idx, level(g))?;
        }
        Ok(moved)
    }

    /// `count` sweeps of the grid over every coordinate, ending at one that changes nothing.
    fn sweeps(&mut self, count: usize) -> Result<(), EnvError> {
        for sweep in 0..count {
            if sweep > 0 {
                self.eval.refresh(self.phases);
            }
            let mut improved = false;
            for idx in 0..self.phases.len() {
                self.eval.open(self.phases, idx);
                improved |= self.grid(idx)?;
                self.eval.close(self.phases, idx);
            }
            if !improved {
                break;
            }
        }
        Ok(())
    }

    /// `rounds` passes of ± δ over every coordinate, δ from half the grid spacing, halving.
    fn refine(&mut self, rounds: usize) -> Result<(), EnvError> {
        let mut delta = PI / self.levels as f64;
        for _ in 0..rounds {
            self.eval.refresh(self.phases);
            for idx in 0..self.phases.len() {
                self.eval.open(self.phases, idx);
                self.step(idx, delta)?;
                self.eval.close(self.phases, idx);
            }
            delta *= 0.5;
        }
        Ok(())
    }

    /// One ± δ step at coordinate `idx` (+δ first, −δ only where +δ fails); whether it moved.
    fn step(&mut self, idx: usize, delta: f64) -> Result<bool, EnvError> {
        for s in [delta, -delta] {
            if self.try_phase(idx, wrap_two_pi(self.phases[idx] + s))? {
                return Ok(true);
            }
        }
        Ok(false)
    }
}
