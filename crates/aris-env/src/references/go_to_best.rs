//! Go-to-best: the best hover point of a grid search, flown to with a simple attitude
//! controller that respects every limit.

use super::*;
use crate::env::{ATTITUDE_ACTIONS, ArisEnv, PhaseSearch, wrap_pi};
use crate::error::EnvError;
use aris_dynamics::{EulerAngles, Vec2};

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
    /// episode seeds `seed`, `seed + 1`, ..., in the environment's phase design) rather than by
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
    /// with action 0), to be run and evaluated on the `fixed` design:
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
