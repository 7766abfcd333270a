//! Non-learning references and the episode runner: what a learned policy must beat.
//!
//! - [`Hover`]: stays level at the start point.
//! - `phase-optimized`: a post-processor, not a policy: [`PhaseMode::Optimized`] on the
//!   environment replaces any policy's phases by a per-slot coordinate descent.
//! - [`GoToBest`]: grid-searches the region for the hover point with the best expected
//!   phase-optimized sum-rate, flies there with a simple attitude controller that respects
//!   every limit, and hovers. [`GoToBestOptions::fixed_phases`] searches and flies the same way
//!   with the phases left fixed: what flight alone attains without channel knowledge.
//!
//! Phase-optimized phases see each slot's realized fading (instantaneous channel knowledge at
//! the RIS). The MDP's observation carries no channel state, so no policy of the paper's
//! design can match them. On the default scenario no constant phase vector gains more than a
//! few percent over action 0's, so the gap between the two go-to-best flights is the value of
//! that knowledge, not of flight.
//! - [`plan_cem`]: the cross-entropy method over the whole open-loop attitude sequence of an
//!   episode, scored by the simulator over a few fading seeds, with phase-optimized phases; a
//!   near-optimal plan, replayed by [`OpenLoop`].

use crate::env::{ATTITUDE_ACTIONS, ArisEnv, PhaseMode, PhaseSearch, wrap_pi};
use crate::error::EnvError;
use crate::trajectory::Trajectory;
use aris_dynamics::{EulerAngles, Vec2};

/// A policy: fills the action for the environment's current state.
pub trait Policy {
    /// A short name for tables.
    fn name(&self) -> &str;
    /// Called after `reset`, before the first `act` of an episode.
    fn begin_episode(&mut self, _env: &ArisEnv) {}
    /// Writes the action (length `env.action_dim()`, entries in [-1, 1]).
    fn act(&mut self, env: &ArisEnv, action: &mut [f64]);
}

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

/// Replays a fixed action sequence (L × action_dim, slot by slot).
#[derive(Debug, Clone)]
pub struct OpenLoop {
    name: String,
    actions: Vec<f64>,
    slot: usize,
}

impl OpenLoop {
    /// A replay of `actions` (row l = the action of slot l).
    pub fn new(name: impl Into<String>, actions: Vec<f64>) -> Self {
        Self {
            name: name.into(),
            actions,
            slot: 0,
        }
    }
    /// The actions.
    pub fn actions(&self) -> &[f64] {
        &self.actions
    }
}

impl Policy for OpenLoop {
    fn name(&self) -> &str {
        &self.name
    }
    fn begin_episode(&mut self, _env: &ArisEnv) {
        self.slot = 0;
    }
    fn act(&mut self, env: &ArisEnv, action: &mut [f64]) {
        let d = action.len();
        let row = self.slot.min(env.episode_slots().saturating_sub(1));
        match self.actions.get(row * d..(row + 1) * d) {
            Some(a) => action.copy_from_slice(a),
            None => action.fill(0.0),
        }
        self.slot += 1;
    }
}

/// What one episode produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeStats {
    /// Σ rewards.
    pub episode_return: f64,
    /// Σ of the slots' sum-rates, bits/s/Hz (the paper's sum-rate of an episode).
    pub sum_rate: f64,
    /// Energy used by all ARIS, joules.
    pub energy_j: f64,
    /// Constraint violations: region, speed, acceleration (per ARIS and slot), separation
    /// (per pair and slot), and slots flown over the energy budget (per ARIS).
    pub violations: usize,
}

/// Runs one episode of `policy` from `seed`, optionally recording it.
pub fn run_episode(
    env: &mut ArisEnv,
    policy: &mut dyn Policy,
    seed: u64,
    mut trajectory: Option<&mut Trajectory>,
) -> Result<EpisodeStats, EnvError> {
    env.reset(Some(seed));
    if let Some(t) = trajectory.as_deref_mut() {
        *t = Trajectory::new(env);
    }
    policy.begin_episode(env);
    let mut action = vec![0.0; env.action_dim()];
    let mut stats = EpisodeStats {
        episode_return: 0.0,
        sum_rate: 0.0,
        energy_j: 0.0,
        violations: 0,
    };
    loop {
        policy.act(env, &mut action);
        let step = env.step(&action)?;
        stats.episode_return += step.info.terms.paper_reward();
        stats.sum_rate += step.info.terms.sum_rate;
        stats.violations += step.info.violations();
        if let Some(t) = trajectory.as_deref_mut() {
            t.record(step.info.terms.paper_reward(), step.info);
        }
        if step.truncated {
            stats.energy_j = step.info.energy_used_j();
            return Ok(stats);
        }
    }
}

/// Mean and standard deviation over evaluation episodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// Episodes run.
    pub episodes: usize,
    /// Mean episode sum-rate, bits/s/Hz.
    pub mean_sum_rate: f64,
    /// Standard deviation of the episode sum-rate (population).
    pub std_sum_rate: f64,
    /// Mean episode return.
    pub mean_return: f64,
    /// Mean energy, joules.
    pub mean_energy_j: f64,
    /// Mean violations per episode.
    pub mean_violations: f64,
}

/// Runs `policy` once per seed and summarizes.
pub fn evaluate(env: &mut ArisEnv, policy: &mut dyn Policy, seeds: &[u64]) -> Result<Evaluation, EnvError> {
    let mut runs = Vec::with_capacity(seeds.len());
    for &s in seeds {
        runs.push(run_episode(env, policy, s, None)?);
    }
    let n = runs.len().max(1) as f64;
    let mean = |f: &dyn Fn(&EpisodeStats) -> f64| runs.iter().map(f).sum::<f64>() / n;
    let mean_sum_rate = mean(&|r| r.sum_rate);
    let var = runs.iter().map(|r| (r.sum_rate - mean_sum_rate).powi(2)).sum::<f64>() / n;
    Ok(Evaluation {
        episodes: runs.len(),
        mean_sum_rate,
        std_sum_rate: var.sqrt(),
        mean_return: mean(&|r| r.episode_return),
        mean_energy_j: mean(&|r| r.energy_j),
        mean_violations: mean(&|r| r.violations as f64),
    })
}

/// Settings of [`GoToBest::search`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoToBestOptions {
    /// Grid points per axis over the region.
    pub grid: usize,
    /// Fading draws per grid point.
    pub draws: usize,
    /// Phase search at each grid point.
    pub search: PhaseSearch,
    /// Seed of the fading draws of the search.
    pub seed: u64,
    /// Fraction of a_max the controller may command.
    pub accel_fraction: f64,
    /// Score each grid point by the episode that flies there and hovers (`draws` episodes from
    /// episode seeds `seed`, `seed + 1`, ..., in the environment's phase mode) rather than by
    /// the hover sum-rate there: a far point then pays for its transit.
    pub score_flight: bool,
}

impl Default for GoToBestOptions {
    fn default() -> Self {
        Self {
            grid: 16,
            draws: 3,
            search: PhaseSearch::grid(8, 1),
            seed: 0x6070_be57,
            accel_fraction: 0.8,
            score_flight: false,
        }
    }
}

impl GoToBestOptions {
    /// The search for a flight whose phases stay fixed (every sub-surface at the same phase, as
    /// with action 0), to be run and evaluated in [`PhaseMode::FromAction`](crate::PhaseMode):
    /// each grid point is scored by flying there (8 episodes). This is what flying alone
    /// attains with no channel knowledge at the RIS: the fair yardstick for a policy that, like
    /// the paper's, observes no channel state (phase-optimized phases follow each slot's
    /// fading, which no observation carries).
    pub fn fixed_phases() -> Self {
        Self {
            draws: 8,
            search: PhaseSearch::grid(1, 0),
            score_flight: true,
            ..Self::default()
        }
    }
}

/// Flies each ARIS to its best hover point and hovers there.
#[derive(Debug, Clone)]
pub struct GoToBest {
    targets: Vec<Vec2>,
    expected_sum_rate: f64,
    accel_fraction: f64,
}

impl GoToBest {
    /// Searches a `grid × grid` lattice of the region for the hover points with the best
    /// expected phase-optimized slot sum-rate (ARIS chosen one after another, each given the
    /// ones before; points closer than d_min to a chosen one are skipped). With
    /// `score_flight`, a point's score is the mean slot sum-rate of flying there instead.
    pub fn search(env: &mut ArisEnv, opts: GoToBestOptions) -> Result<Self, EnvError> {
        let region = *env.dynamics().region();
        let n = opts.grid.max(2);
        let d_min = env.config().scheme.min_separation_m;
        let mut chosen: Vec<Vec2> = env.flight_states().iter().map(|s| s.position_m.xy()).collect();
        let mut best_rate = 0.0;
        for i in 0..env.n_aris() {
            let mut best = (f64::NEG_INFINITY, chosen[i]);
            for gx in 0..n {
                for gy in 0..n {
                    let p = region.lattice_point(gx, gy, n);
                    if chosen[..i].iter().any(|c| (c - p).norm() < d_min) {
                        continue;
                    }
                    let mut trial = chosen.clone();
                    trial[i] = p;
                    let r = if opts.score_flight {
                        let mut fly = GoToBest {
                            targets: trial,
                            expected_sum_rate: f64::NAN,
                            accel_fraction: opts.accel_fraction,
                        };
                        let draws = opts.draws.max(1);
                        let mut total = 0.0;
                        for d in 0..draws {
                            total += run_episode(env, &mut fly, opts.seed.wrapping_add(d as u64), None)?.sum_rate;
                        }
                        total / (draws * env.episode_slots()) as f64
                    } else {
                        env.hover_sum_rate(&trial, opts.draws, opts.search, opts.seed)?
                    };
                    if r > best.0 {
                        best = (r, p);
                    }
                }
            }
            chosen[i] = best.1;
            best_rate = best.0;
        }
        Ok(Self {
            targets: chosen,
            expected_sum_rate: best_rate,
            accel_fraction: opts.accel_fraction,
        })
    }

    /// A controller towards given targets (no search).
    pub fn with_targets(targets: Vec<Vec2>) -> Self {
        Self {
            targets,
            expected_sum_rate: f64::NAN,
            accel_fraction: 0.8,
        }
    }

    /// The hover point of each ARIS, metres.
    pub fn targets(&self) -> &[Vec2] {
        &self.targets
    }

    /// The search's score of the targets: the expected slot sum-rate of hovering there
    /// (phase-optimized), or of flying there with `score_flight`.
    pub fn expected_slot_sum_rate(&self) -> f64 {
        self.expected_sum_rate
    }
}

impl Policy for GoToBest {
    fn name(&self) -> &str {
        "go-to-best"
    }

    fn act(&mut self, env: &ArisEnv, action: &mut [f64]) {
        action.fill(0.0);
        if !env.scheme().controls_attitude() {
            return;
        }
        let cfg = env.config();
        let (u, lim) = (&cfg.uav, cfg.limits());
        let air = cfg.airframe();
        let per = env.action_dim_per_aris();
        for (i, (s, target)) in env.flight_states().iter().zip(&self.targets).enumerate() {
            // A critically damped approach, clipped to a fraction of a_max, plus drag compensation.
            let err = target - s.position_m.xy();
            let v = s.velocity_mps;
            let (kp, kd) = (0.25, 1.0);
            let mut a_des = err * kp - v * kd;
            let a_lim = self.accel_fraction * u.max_accel_mps2;
            if a_des.norm() > a_lim {
                a_des *= a_lim / a_des.norm();
            }
            // Speed guard: do not command acceleration along v beyond 90% of v_max.
            if v.norm() > 0.9 * u.max_speed_mps && a_des.dot(&v) > 0.0 {
                a_des -= v * (a_des.dot(&v) / v.norm_squared());
            }
            a_des.x += air.drag_x * v.x * v.x.abs() / air.mass_kg;
            a_des.y += air.drag_y * v.y * v.y.abs() / air.mass_kg;
            // Invert (7)-(8) at the current yaw: tanθ = (cψ a_x + sψ a_y)/g, tanφ/cθ = (sψ a_x - cψ a_y)/g.
            let g = air.gravity_mps2;
            let (sy, cy) = s.attitude.yaw.sin_cos();
            let pitch = ((cy * a_des.x + sy * a_des.y) / g)
                .atan()
                .clamp(-0.95 * lim.max_pitch_rad, 0.95 * lim.max_pitch_rad);
            let roll = (((sy * a_des.x - cy * a_des.y) / g) * pitch.cos())
                .atan()
                .clamp(-0.95 * lim.max_roll_rad, 0.95 * lim.max_roll_rad);
            let desired = EulerAngles::new(roll, pitch, 0.0);
            let a = &mut action[i * per..i * per + ATTITUDE_ACTIONS];
            a[0] = ((desired.roll - s.attitude.roll) / lim.max_delta_roll_rad).clamp(-1.0, 1.0);
            a[1] = ((desired.pitch - s.attitude.pitch) / lim.max_delta_pitch_rad).clamp(-1.0, 1.0);
            a[2] = (wrap_pi(-s.attitude.yaw) / lim.max_delta_yaw_rad).clamp(-1.0, 1.0);
        }
    }
}

/// Settings of the cross-entropy planner.
#[derive(Debug, Clone, PartialEq)]
pub struct CemOptions {
    /// Candidate plans per iteration.
    pub population: usize,
    /// Best candidates that refit the sampling distribution.
    pub elites: usize,
    /// Iterations.
    pub iterations: usize,
    /// Slots per piecewise-constant block of the plan (fewer parameters, smoother plans).
    pub block_slots: usize,
    /// Fading seeds each candidate is scored on (mean episode return).
    pub fading_seeds: Vec<u64>,
    /// Phase search inside the scoring episodes.
    pub search: PhaseSearch,
    /// Initial standard deviation of the attitude offsets, radians.
    pub init_std: f64,
    /// Seed of the planner's own sampling.
    pub seed: u64,
    /// Search offsets around the go-to-best flight (else around hovering).
    pub warm_start: bool,
    /// Plan the flight alone: every sub-surface keeps action 0's phase (`PhaseMode::FromAction`
    /// with zero phase actions) in the scoring episodes, and the warm start is go-to-best with
    /// fixed phases. The best open-loop flight without channel knowledge; evaluate its plan in
    /// `PhaseMode::FromAction`.
    pub fixed_phases: bool,
}

impl Default for CemOptions {
    fn default() -> Self {
        Self {
            population: 32,
            elites: 6,
            iterations: 12,
            block_slots: 10,
            fading_seeds: vec![9001, 9002],
            search: PhaseSearch::grid(8, 1),
            init_std: 0.1,
            seed: 0xce11,
            warm_start: true,
            fixed_phases: false,
        }
    }
}

/// A plan found by [`plan_cem`].
#[derive(Debug, Clone)]
pub struct Plan {
    /// L × action_dim actions (phases left at 0: the phase-optimized mode sets them).
    pub actions: Vec<f64>,
    /// Mean episode return of the plan over the planner's fading seeds.
    pub score: f64,
    /// Mean episode sum-rate of the plan over the planner's fading seeds.
    pub sum_rate: f64,
    /// Candidate episodes simulated.
    pub evaluations: usize,
}

/// The cross-entropy method over the open-loop attitude sequence of a whole episode.
///
/// Each candidate is the go-to-best flight's attitude trajectory (or hovering level) plus
/// attitude offsets at the boundaries of blocks of `block_slots` slots, linearly interpolated;
/// its open-loop action sequence is scored by the simulator itself: the mean episode return over
/// `fading_seeds`, with phase-optimized phases. The best plan ever seen is returned.
/// `env` is cloned, so the caller's environment is untouched.
pub fn plan_cem(env: &ArisEnv, opts: &CemOptions) -> Result<Plan, EnvError> {
    let mut sim = env.clone();
    sim.set_phase_mode(if opts.fixed_phases {
        PhaseMode::FromAction
    } else {
        PhaseMode::Optimized(opts.search)
    });
    let slots = sim.episode_slots();
    let dim = sim.action_dim();
    let per = sim.action_dim_per_aris();
    let n_aris = sim.n_aris();
    let att = if sim.scheme().controls_attitude() {
        ATTITUDE_ACTIONS
    } else {
        0
    };
    let block = opts.block_slots.max(1);
    let blocks = slots.div_ceil(block);
    // A candidate is a base attitude trajectory (the go-to-best flight, or hovering level) plus
    // offsets of the attitude at block boundaries, interpolated linearly in between; its open-
    // loop action sequence is the slot-to-slot attitude change over the per-slot limits.
    // Searching attitude offsets rather than raw action offsets keeps the search well
    // conditioned: an action is a rate, and a constant action offset integrates into a drift.
    let lim = sim.config().limits();
    let max_delta = [lim.max_delta_roll_rad, lim.max_delta_pitch_rad, lim.max_delta_yaw_rad];
    let knots = blocks + 1;
    let params = knots * n_aris * att;
    let mut base_att = vec![[0.0f64; 3]; slots * n_aris];
    let expand = |base_att: &[[f64; 3]], x: &[f64]| -> Vec<f64> {
        let mut actions = vec![0.0; slots * dim];
        for i in 0..n_aris {
            let mut prev = [0.0f64; 3]; // every episode starts level
            for l in 0..slots {
                let (k0, w) = (l / block, (l % block) as f64 / block as f64);
                for c in 0..att {
                    let off = |k: usize| x[(k * n_aris + i) * att + c];
                    let target = base_att[l * n_aris + i][c] + (1.0 - w) * off(k0) + w * off(k0 + 1);
                    let mut d = target - prev[c];
                    if c == 2 {
                        d = wrap_pi(d);
                    }
                    let a = (d / max_delta[c]).clamp(-1.0, 1.0);
                    actions[l * dim + i * per + c] = a;
                    prev[c] += a * max_delta[c];
                }
            }
        }
        actions
    };
    let seeds = if opts.fading_seeds.is_empty() {
        vec![0]
    } else {
        opts.fading_seeds.clone()
    };
    let mut evaluations = 0;
    let mut score = |sim: &mut ArisEnv, actions: Vec<f64>| -> Result<(f64, f64, Vec<f64>), EnvError> {
        let mut policy = OpenLoop::new("planned", actions);
        let (mut ret, mut rate) = (0.0, 0.0);
        for &s in &seeds {
            let st = run_episode(sim, &mut policy, s, None)?;
            ret += st.episode_return;
            rate += st.sum_rate;
        }
        evaluations += seeds.len();
        let n = seeds.len() as f64;
        Ok((ret / n, rate / n, policy.actions))
    };

    if opts.warm_start && att > 0 {
        let mut probe = sim.clone();
        let warm = if opts.fixed_phases {
            GoToBestOptions::fixed_phases()
        } else {
            GoToBestOptions {
                search: opts.search,
                ..Default::default()
            }
        };
        let mut g = GoToBest::search(&mut probe, warm)?;
        // Fly the controller once (phases do not matter here) and keep its attitudes as the base.
        probe.set_phase_mode(PhaseMode::FromAction);
        probe.reset(Some(seeds[0]));
        g.begin_episode(&probe);
        let mut a = vec![0.0; dim];
        for l in 0..slots {
            g.act(&probe, &mut a);
            let step = probe.step(&a)?;
            for (i, info) in step.info.aris.iter().enumerate() {
                base_att[l * n_aris + i] = [info.attitude.roll, info.attitude.pitch, info.attitude.yaw];
            }
        }
    }
    let mut mean = vec![0.0; params];
    let mut std = vec![opts.init_std; params];
    let (s0, r0, a0) = score(&mut sim, expand(&base_att, &mean))?;
    let mut best = (s0, r0, a0);
    if params == 0 {
        return Ok(Plan {
            actions: best.2,
            score: best.0,
            sum_rate: best.1,
            evaluations,
        });
    }
    let mut rng = crate::rng::REFERENCE.generator(opts.seed);
    let elites = opts.elites.clamp(1, opts.population.max(1));
    for _ in 0..opts.iterations {
        let mut cands: Vec<(f64, Vec<f64>)> = Vec::with_capacity(opts.population);
        for _ in 0..opts.population.max(1) {
            let x: Vec<f64> = (0..params)
                .map(|k| (mean[k] + std[k] * aris_channel::sample_standard_normal(&mut rng)).clamp(-0.8, 0.8))
                .collect();
            let (sc, rate, actions) = score(&mut sim, expand(&base_att, &x))?;
            if sc > best.0 {
                best = (sc, rate, actions);
            }
            cands.push((sc, x));
        }
        cands.sort_by(|a, b| b.0.total_cmp(&a.0));
        for k in 0..params {
            let m = cands[..elites].iter().map(|c| c.1[k]).sum::<f64>() / elites as f64;
            let v = cands[..elites].iter().map(|c| (c.1[k] - m).powi(2)).sum::<f64>() / elites as f64;
            mean[k] = m;
            std[k] = v.sqrt().max(0.02);
        }
    }
    Ok(Plan {
        actions: best.2,
        score: best.0,
        sum_rate: best.1,
        evaluations,
    })
}

/// Plans with [`plan_cem`] and evaluates the plan open loop on `seeds`, in the phase mode the
/// plan was made for: phase-optimized (the default search), or `PhaseMode::FromAction` with
/// `opts.fixed_phases`. `env`'s own phase mode is restored before it returns.
pub fn evaluate_plan(env: &mut ArisEnv, opts: &CemOptions, seeds: &[u64]) -> Result<(Plan, Evaluation), EnvError> {
    let mode = if opts.fixed_phases {
        PhaseMode::FromAction
    } else {
        PhaseMode::Optimized(PhaseSearch::default())
    };
    in_mode(env, mode, |env| {
        let plan = plan_cem(env, opts)?;
        let e = evaluate(env, &mut OpenLoop::new("planned", plan.actions.clone()), seeds)?;
        Ok((plan, e))
    })
}

/// Runs `f` with `env` in phase mode `mode`, and restores `env`'s mode afterwards (also when
/// `f` fails).
fn in_mode<T>(env: &mut ArisEnv, mode: PhaseMode, f: impl FnOnce(&mut ArisEnv) -> T) -> T {
    let before = env.phase_mode();
    env.set_phase_mode(mode);
    let out = f(env);
    env.set_phase_mode(before);
    out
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

    /// Evaluates the reference on `env`'s scenario and the fading `seeds`, in its own phase
    /// mode; `cem` sets the planner's effort (its `fixed_phases` is the reference's). `env`'s
    /// phase mode is restored before it returns. The row's name adds what the search found:
    /// go-to-best's hover point, the planner's episodes.
    pub fn evaluate(self, env: &mut ArisEnv, seeds: &[u64], cem: &CemOptions) -> Result<EvaluationRow, EnvError> {
        let started = std::time::Instant::now();
        let mode = if self.optimizes_phases() {
            PhaseMode::Optimized(PhaseSearch::default())
        } else {
            PhaseMode::FromAction
        };
        let (detail, evaluation) = match self {
            Reference::Hover | Reference::HoverPhaseOptimized => (
                String::new(),
                in_mode(env, mode, |env| evaluate(env, &mut Hover, seeds))?,
            ),
            Reference::GoToBest | Reference::GoToBestFixed => in_mode(env, mode, |env| {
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
                Ok::<_, EnvError>((targets, e))
            })?,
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
/// seeds. `env`'s phase mode is left as it was.
pub fn reference_table(env: &mut ArisEnv, seeds: &[u64], cem: &CemOptions) -> Result<Vec<EvaluationRow>, EnvError> {
    Reference::ALL.iter().map(|r| r.evaluate(env, seeds, cem)).collect()
}
