//! The CEM planner: the cross-entropy method over an episode's open-loop attitude sequence,
//! and `OpenLoop`, which replays a plan.

use super::*;
use crate::config::PhaseDesign;
use crate::env::{ATTITUDE_ACTIONS, ArisEnv, PhaseSearch, wrap_pi};
use crate::error::EnvError;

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
    /// A plan is a plan for one action layout: replaying it on an environment of another
    /// (another phase design, so another action length) is refused, not misread.
    fn begin_episode(&mut self, env: &ArisEnv) {
        assert_eq!(
            self.actions.len(),
            env.episode_slots() * env.action_dim(),
            "an open-loop plan of {} entries replayed on an environment of {} slots × {} actions \
             (a plan is for the phase design it was made on, `plan_design`)",
            self.actions.len(),
            env.episode_slots(),
            env.action_dim()
        );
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
    /// Plan the flight alone: every sub-surface keeps phase π (the `fixed` design) in the
    /// scoring episodes, and the warm start is go-to-best with fixed phases. The best open-loop
    /// flight without channel knowledge; evaluate its plan on the `fixed` design.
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
    /// L × action_dim actions of the design planned on (`optimized` or `fixed`: attitudes only).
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
/// `fading_seeds`, with phase-optimized phases (`opts.search`), or fixed ones with
/// `opts.fixed_phases`. The best plan ever seen is returned. The episodes run on an
/// environment of that design built from `env`'s configuration, so `env` is untouched; the plan
/// is a plan for `env.with_design(plan_design(opts), None)`.
pub fn plan_cem(env: &ArisEnv, opts: &CemOptions) -> Result<Plan, EnvError> {
    let design = plan_design(opts);
    let mut sim = env.with_design(design, (design == PhaseDesign::Optimized).then_some(opts.search))?;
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
        // Phases do not change a flight: the probe flies with fixed ones, the cheapest design.
        let mut probe = sim.with_design(PhaseDesign::Fixed, None)?;
        let warm = if opts.fixed_phases {
            GoToBestOptions::fixed_phases()
        } else {
            GoToBestOptions {
                search: opts.search,
                ..Default::default()
            }
        };
        let mut g = GoToBest::search(&mut probe, warm)?;
        // Fly the controller once and keep its attitudes as the base.
        probe.reset(Some(seeds[0]));
        g.begin_episode(&probe);
        let mut a = vec![0.0; probe.action_dim()];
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

/// The phase design [`plan_cem`] plans for: `fixed` with `opts.fixed_phases`, else
/// `optimized`.
pub const fn plan_design(opts: &CemOptions) -> PhaseDesign {
    if opts.fixed_phases {
        PhaseDesign::Fixed
    } else {
        PhaseDesign::Optimized
    }
}

/// Plans with [`plan_cem`] and evaluates the plan open loop on `seeds`, on an environment of
/// the design the plan was made for ([`plan_design`]; phase-optimized with the search
/// `mdp.phase_search` configures). `env` is untouched.
pub fn evaluate_plan(env: &ArisEnv, opts: &CemOptions, seeds: &[u64]) -> Result<(Plan, Evaluation), EnvError> {
    let mut env = env.with_design(plan_design(opts), None)?;
    let plan = plan_cem(&env, opts)?;
    let e = evaluate(&mut env, &mut OpenLoop::new("planned", plan.actions.clone()), seeds)?;
    Ok((plan, e))
}
