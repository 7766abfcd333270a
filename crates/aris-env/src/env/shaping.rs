//! Potential-based shaping (`mdp.shaping_slots`): Φ(s) from a hover-rate map of the region.

use super::{ArisEnv, PhaseSearch};
use crate::error::EnvError;
use aris_dynamics::Vec2;

impl ArisEnv {
    /// Φ(s) of the shaping term: κ times the sum of the hover-rate map at each ARIS's position
    /// (0 without shaping).
    pub(super) fn potential(&self) -> f64 {
        match &self.rate_map {
            Some(map) => {
                let region = self.dynamics.region();
                let k = self.config.mdp.shaping_slots;
                self.states.iter().map(|s| k * map.at(region, s.position_m.xy())).sum()
            }
            None => 0.0,
        }
    }

    /// The shaping term of a slot that started at potential `before`: γΦ(s') − Φ(s), with
    /// Φ of the final state 0, so the episode's shaping telescopes to −Φ(s_0); 0 without
    /// shaping.
    pub(super) fn shaping(&self, before: f64) -> f64 {
        if self.rate_map.is_none() {
            return 0.0;
        }
        let last = self.slot + 1 >= self.config.scenario.slots;
        let after = if last { 0.0 } else { self.potential() };
        self.config.mdp.shaping_gamma * after - before
    }
}

/// The expected slot sum-rate of hovering level with fixed phases over a grid of the region,
/// for the shaping potential.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct RateMap {
    n: usize,
    values: Vec<f64>,
}

impl RateMap {
    const GRID: usize = 16;
    const DRAWS: usize = 4;
    const SEED: u64 = 0x5a4e_d1ce;

    /// Hovers ARIS 1 at every grid point (any others at their starts); the potential applies
    /// the same map to every ARIS, an approximation when I > 1.
    pub(super) fn build(env: &mut ArisEnv) -> Result<Self, EnvError> {
        let n = Self::GRID;
        let region = *env.dynamics.region();
        let starts: Vec<Vec2> = env.states.iter().map(|s| s.position_m.xy()).collect();
        let fixed = PhaseSearch::grid(1, 0);
        let mut values = vec![0.0; n * n];
        for gx in 0..n {
            for gy in 0..n {
                let p = region.lattice_point(gx, gy, n);
                let mut at = starts.clone();
                at[0] = p;
                values[gx * n + gy] = env.hover_sum_rate(&at, Self::DRAWS, fixed, Self::SEED)?;
            }
        }
        Ok(Self { n, values })
    }

    /// Bilinear interpolation at `q` (clamped to the region).
    fn at(&self, region: &aris_dynamics::Region, q: Vec2) -> f64 {
        let u = (q - region.min_m).component_div(&region.size_m()) * (self.n - 1) as f64;
        let (x, y) = (u.x.clamp(0.0, (self.n - 1) as f64), u.y.clamp(0.0, (self.n - 1) as f64));
        let (i, j) = ((x as usize).min(self.n - 2), (y as usize).min(self.n - 2));
        let (fx, fy) = (x - i as f64, y - j as f64);
        let v = |a: usize, b: usize| self.values[a * self.n + b];
        (1.0 - fx) * ((1.0 - fy) * v(i, j) + fy * v(i, j + 1)) + fx * ((1.0 - fy) * v(i + 1, j) + fy * v(i + 1, j + 1))
    }
}
