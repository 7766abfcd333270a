//! Standard normal samples by the ziggurat method, written for the per-slot fading draw of
//! `aris-channel` and used as well by `aris-rl`'s exploration noise (one sampler, one home,
//! below both).
//!
//! Why not `rand_distr::StandardNormal`: one slot of the paper scenario needs about 1300
//! normals, and that draw dominated the slot's cost. This is the ziggurat of Marsaglia and
//! Tsang (J. Stat. Softw. 5(8), 2000) in the formulation of Doornik ("An improved ziggurat
//! method to generate normal random samples", 2005): 128 layers, one 64-bit word per attempt
//! (7 bits pick the layer, the top 53 bits give the uniform), the tail by Marsaglia's
//! exponential method. The `channel/normals_1280/ziggurat` benchmark (in `aris-channel`)
//! measures it against `rand_distr` (`channel/normals_1280/rand_distr`) in the same run.
//!
//! ```
//! use rand::SeedableRng;
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
//! let x = aris_normal::sample_standard_normal(&mut rng);
//! let zig = aris_normal::ziggurat(); // fetched once for a loop of draws
//! let y = zig.sample(&mut rng);
//! assert!(x.is_finite() && y.is_finite());
//! ```
#![deny(missing_docs)]

use rand::Rng;
use std::sync::OnceLock;

const LAYERS: usize = 128;
/// Start of the tail, r, for 128 layers.
const R: f64 = 3.442_619_855_899;
/// Area of each layer, v, for 128 layers.
const V: f64 = 9.912_563_035_262_17e-3;

/// The ziggurat's tables (built once per process); [`Ziggurat::sample`] draws from them.
pub struct Ziggurat {
    /// Layer edges X[0..=128]: X[0] = v / f(r) (the base layer's equivalent width), X[1] = r,
    /// decreasing to X[128] = 0.
    x: [f64; LAYERS + 1],
    /// X[i+1] / X[i]: a uniform below this ratio lies inside layer i's rectangle.
    ratio: [f64; LAYERS],
}

impl std::fmt::Debug for Ziggurat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Ziggurat")
            .field("layers", &LAYERS)
            .field("r", &R)
            .finish()
    }
}

/// The process's ziggurat tables, built on first use.
pub fn ziggurat() -> &'static Ziggurat {
    static TABLES: OnceLock<Ziggurat> = OnceLock::new();
    TABLES.get_or_init(|| {
        let mut x = [0.0; LAYERS + 1];
        let mut f = (-0.5 * R * R).exp();
        x[0] = V / f;
        x[1] = R;
        for i in 2..LAYERS {
            x[i] = (-2.0 * (V / x[i - 1] + f).ln()).sqrt();
            f = (-0.5 * x[i] * x[i]).exp();
        }
        x[LAYERS] = 0.0;
        let mut ratio = [0.0; LAYERS];
        for i in 0..LAYERS {
            ratio[i] = x[i + 1] / x[i];
        }
        Ziggurat { x, ratio }
    })
}

/// A uniform in [0, 1) from the top 53 bits of a word.
#[inline]
fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// One N(0, 1) sample (fetches the tables; in a loop, fetch [`ziggurat()`] once and call
/// [`Ziggurat::sample`]).
#[inline]
pub fn sample_standard_normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    ziggurat().sample(rng)
}

impl Ziggurat {
    /// One N(0, 1) sample. It consumes one 64-bit word of `rng` per attempt (about 1.01 per
    /// sample), more in the wedges and the tail.
    #[inline(always)]
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        loop {
            let bits = rng.next_u64();
            let i = (bits & (LAYERS as u64 - 1)) as usize;
            if let Some(x) = attempt(self, i, 2.0 * unit(bits) - 1.0, rng) {
                return x;
            }
        }
    }
}

/// One ziggurat attempt with layer `i` and uniform `u` in (-1, 1): the sample, or `None` when
/// the attempt is rejected and a new one must be drawn.
#[inline(always)]
fn attempt<R: Rng + ?Sized>(t: &Ziggurat, i: usize, u: f64, rng: &mut R) -> Option<f64> {
    if u.abs() < t.ratio[i] {
        return Some(u * t.x[i]); // inside the rectangle: about 99% of attempts
    }
    if i == 0 {
        return Some(tail(rng, u < 0.0));
    }
    // The wedge between the rectangle and the density.
    let x = u * t.x[i];
    let f0 = (-0.5 * (t.x[i] * t.x[i] - x * x)).exp();
    let f1 = (-0.5 * (t.x[i + 1] * t.x[i + 1] - x * x)).exp();
    (f1 + unit(rng.next_u64()) * (f0 - f1) < 1.0).then_some(x)
}

/// A sample from the normal tail beyond r (Marsaglia 1964).
#[cold]
fn tail<Rn: Rng + ?Sized>(rng: &mut Rn, negative: bool) -> f64 {
    loop {
        // 1 - unit lies in (0, 1], so the logarithms are finite.
        let x = -(1.0 - unit(rng.next_u64())).ln() / R;
        let y = -(1.0 - unit(rng.next_u64())).ln();
        if 2.0 * y > x * x {
            return if negative { -(R + x) } else { R + x };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// Standard normal CDF via the complementary error function's series-free bound-checked
    /// approximation (Abramowitz & Stegun 7.1.26, |error| < 1.5e-7).
    fn phi(x: f64) -> f64 {
        let z = x.abs() / std::f64::consts::SQRT_2;
        let t = 1.0 / (1.0 + 0.327_591_1 * z);
        let poly =
            t * (0.254_829_592 + t * (-0.284_496_736 + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
        let erfc = poly * (-z * z).exp();
        if x >= 0.0 { 1.0 - 0.5 * erfc } else { 0.5 * erfc }
    }

    #[test]
    fn tables_close_the_ziggurat() {
        let t = ziggurat();
        // The recurrence must land the last layer's top at the density's peak: the area of
        // the top layer x[127] (1 - f(x[127])) equals v.
        let top = t.x[LAYERS - 1] * (1.0 - (-0.5 * t.x[LAYERS - 1] * t.x[LAYERS - 1]).exp());
        assert!((top - V).abs() < 1e-9, "top layer area {top}");
        assert!(t.x.windows(2).all(|w| w[0] > w[1]));
    }

    #[test]
    fn single_samples_match_the_normal_cdf() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2020);
        check_normal(
            &(0..400_000)
                .map(|_| sample_standard_normal(&mut rng))
                .collect::<Vec<_>>(),
        );
    }

    fn check_normal(xs: &[f64]) {
        let n = xs.len();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        let kurt = xs.iter().map(|x| (x - mean).powi(4)).sum::<f64>() / n as f64 / (var * var);
        assert!(mean.abs() < 0.005, "mean {mean}");
        assert!((var - 1.0).abs() < 0.01, "variance {var}");
        assert!((kurt - 3.0).abs() < 0.05, "kurtosis {kurt}");
        // Empirical CDF at several points, tails included (binomial sd < 0.0008 here).
        for x in [-4.0, -3.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 3.0, 3.5, 4.0] {
            let emp = xs.iter().filter(|&&v| v <= x).count() as f64 / n as f64;
            assert!((emp - phi(x)).abs() < 0.0035, "CDF at {x}: {emp} vs {}", phi(x));
        }
        // The tail beyond r is reached and has the right mass (2 (1 - Φ(r)) ≈ 5.76e-4).
        let tail = xs.iter().filter(|v| v.abs() > R).count() as f64 / n as f64;
        assert!((tail - 2.0 * (1.0 - phi(R))).abs() < 1.7e-4, "tail mass {tail}");
    }
}
