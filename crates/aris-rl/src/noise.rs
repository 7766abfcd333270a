//! Temporally correlated exploration noise: a unit-variance AR(1) (discrete Ornstein–Uhlenbeck)
//! process per action dimension, for SAC's sampling noise (see Eberhard et al., ICLR 2023, on
//! colored noise for exploration).
//!
//! With correlation ρ the process is `ε_t = ρ ε_{t−1} + sqrt(1 − ρ²) n_t`, `n_t ~ N(0, 1)`, so
//! every ε_t is standard normal and the lag-k autocorrelation is ρ^k. At ρ = 0 it is white
//! noise and draws exactly what independent normals would (the paper's SAC, bit for bit).

use rand_chacha::ChaCha8Rng;

/// One AR(1) process per action dimension.
#[derive(Debug, Clone, PartialEq)]
pub struct Ar1Noise {
    rho: f64,
    state: Vec<f64>,
}

impl Ar1Noise {
    /// A process of `dim` dimensions with lag-1 correlation `rho` (in [0, 1)); its state is
    /// drawn from the stationary law by [`reset`](Self::reset) (zero until then).
    pub fn new(dim: usize, rho: f64) -> Self {
        Self {
            rho,
            state: vec![0.0; dim],
        }
    }

    /// The lag-1 correlation ρ.
    pub fn correlation(&self) -> f64 {
        self.rho
    }

    /// The current state ε_{t−1}.
    pub fn state(&self) -> &[f64] {
        &self.state
    }

    /// Restores a saved state (its length must be the dimension).
    pub fn set_state(&mut self, state: &[f64]) {
        self.state.copy_from_slice(state);
    }

    /// Starts a new trajectory: the state is drawn from N(0, 1) (nothing is drawn at ρ = 0).
    pub fn reset(&mut self, rng: &mut ChaCha8Rng) {
        if self.rho > 0.0 {
            for s in self.state.iter_mut() {
                *s = aris_normal::sample_standard_normal(rng);
            }
        }
    }

    /// Advances one step and writes ε_t into `out`.
    pub fn next(&mut self, rng: &mut ChaCha8Rng, out: &mut [f32]) {
        let keep = self.rho;
        let fresh = (1.0 - keep * keep).sqrt();
        for (s, o) in self.state.iter_mut().zip(out.iter_mut()) {
            let n = aris_normal::sample_standard_normal(rng);
            *s = if keep > 0.0 { keep * *s + fresh * n } else { n };
            *o = *s as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn series(rho: f64, n: usize) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut p = Ar1Noise::new(1, rho);
        p.reset(&mut rng);
        let mut out = [0.0f32];
        (0..n)
            .map(|_| {
                p.next(&mut rng, &mut out);
                out[0] as f64
            })
            .collect()
    }

    fn lag1(x: &[f64]) -> (f64, f64) {
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        let var = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n;
        let cov = x.windows(2).map(|w| (w[0] - m) * (w[1] - m)).sum::<f64>() / (n - 1.0);
        (var, cov / var)
    }

    #[test]
    fn autocorrelation_and_variance_match_the_configuration() {
        for rho in [0.0, 0.5, 0.9, 0.97] {
            let (var, r1) = lag1(&series(rho, 200_000));
            // Standard error of the lag-1 estimate ≈ sqrt((1 − ρ²)/n) < 0.003; of the variance
            // ≈ sqrt(2 (1 + ρ²)/((1 − ρ²) n)) < 0.03 at ρ = 0.97.
            assert!((r1 - rho).abs() < 0.015, "rho {rho}: lag-1 {r1}");
            assert!((var - 1.0).abs() < 0.08, "rho {rho}: variance {var}");
        }
    }

    #[test]
    fn white_noise_draws_what_independent_normals_draw() {
        let mut a = ChaCha8Rng::seed_from_u64(3);
        let mut b = a.clone();
        let mut p = Ar1Noise::new(4, 0.0);
        p.reset(&mut a);
        let mut out = [0.0f32; 4];
        p.next(&mut a, &mut out);
        let direct: Vec<f32> = (0..4)
            .map(|_| aris_normal::sample_standard_normal(&mut b) as f32)
            .collect();
        assert_eq!(out.to_vec(), direct);
    }
}
