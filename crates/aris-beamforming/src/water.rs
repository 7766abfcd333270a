//! Water-filling power allocation (33)-(34): exact, and by bisection as in Algorithm 1.
//!
//! Users have floors `f_k = ν_k σ²` (the noise seen through the zero-forcing precoder); the
//! power `q_k` spent on user k maximizes `Σ log2(1 + q_k / f_k)` subject to `Σ q_k = P`, which
//! gives `q_k = (λ - f_k)^+` with one water level `λ = 1/μ` shared by every active user.

use crate::error::{BeamformingError, check_power};

/// Exact water-filling: the transmit power of each user, `(λ - f_k)^+` with `Σ = power` (33, 34).
///
/// Sorts the floors once and finds the water level in O(K log K). A zero `power` gives all
/// zeros. Errors on an empty slice, a NaN, infinite or negative floor, or a negative power.
///
/// ```
/// let q = aris_beamforming::water_filling(&[1.0, 2.0, 10.0], 3.0).unwrap();
/// assert_eq!(q, vec![2.0, 1.0, 0.0]); // water level 3: the third user stays dry
/// ```
pub fn water_filling(floors: &[f64], power: f64) -> Result<Vec<f64>, BeamformingError> {
    check_floors(floors)?;
    check_power(power)?;
    let mut order: Vec<usize> = (0..floors.len()).collect();
    let mut out = vec![0.0; floors.len()];
    water_fill_into(floors, power, &mut order, &mut out);
    Ok(out)
}

/// Water-filling by bisection on the water level, Algorithm 1 of the paper with every user
/// eligible. Stops when the bracket is narrower than `tol` relative to the level (or after
/// 200 halvings). Kept beside [`water_filling`] for fidelity to the paper and as a check.
pub fn water_filling_bisection(floors: &[f64], power: f64, tol: f64) -> Result<Vec<f64>, BeamformingError> {
    check_floors(floors)?;
    let mut out = vec![0.0; floors.len()];
    bisect_into(floors, None, power, tol, &mut out)?;
    Ok(out)
}

/// Algorithm 1 with its service-factor guard: only users with `service[k] > kappa_min`
/// (κ_k of (35), the RIS gain) shape the bisection bounds and receive power; the others get 0.
///
/// Departure from the paper: Algorithm 1 brackets μ between `1/max f_k` and `1/min f_k`,
/// which does not contain the solution when the power exceeds `Σ (max f - f_k)` (then every
/// user is active and the level lies above the largest floor). Here the water level
/// `λ = 1/μ` is bracketed by `[min f, max f + P]` over the guarded users, which always holds
/// the solution; bisecting on λ or on μ finds the same allocation.
pub fn water_filling_bisection_guarded(
    floors: &[f64],
    service: &[f64],
    kappa_min: f64,
    power: f64,
    tol: f64,
) -> Result<Vec<f64>, BeamformingError> {
    check_floors(floors)?;
    if service.len() != floors.len() {
        return Err(BeamformingError::ShapeMismatch {
            field: "service",
            found: (service.len(), 1),
            expected: (floors.len(), 1),
        });
    }
    for (index, &value) in service.iter().enumerate() {
        if !value.is_finite() {
            return Err(BeamformingError::InvalidEntry {
                field: "service",
                index,
                value,
                rule: "must be finite",
            });
        }
    }
    if !kappa_min.is_finite() {
        return Err(BeamformingError::InvalidScalar {
            field: "kappa_min",
            value: kappa_min,
            rule: "must be finite",
        });
    }
    let mut out = vec![0.0; floors.len()];
    bisect_into(floors, Some((service, kappa_min)), power, tol, &mut out)?;
    Ok(out)
}

/// Checks floors: non-empty, each finite and not negative.
pub(crate) fn check_floors(floors: &[f64]) -> Result<(), BeamformingError> {
    if floors.is_empty() {
        return Err(BeamformingError::Empty { field: "floors" });
    }
    for (index, &value) in floors.iter().enumerate() {
        if !value.is_finite() || value < 0.0 {
            return Err(BeamformingError::InvalidEntry {
                field: "floors",
                index,
                value,
                rule: "must be finite and not negative",
            });
        }
    }
    Ok(())
}

/// Exact water-filling into `out`, with `order` (len = floors.len()) as sorting scratch.
/// Inputs are already validated. Allocates nothing.
pub(crate) fn water_fill_into(floors: &[f64], power: f64, order: &mut [usize], out: &mut [f64]) {
    let n = floors.len();
    for (i, o) in order.iter_mut().enumerate() {
        *o = i;
    }
    order.sort_unstable_by(|&a, &b| floors[a].total_cmp(&floors[b]));
    // Work on floors shifted by the lowest one: the allocation only depends on differences of
    // floors, and when the floors dwarf the power (weak channels) the level minus a floor
    // would otherwise cancel catastrophically.
    let base = floors[order[0]];
    // Fill the c lowest floors: level = (P + Σ_{i<c} f_(i)) / c. The first c for which the
    // level does not reach the next floor is the answer (33, 34).
    let mut sum = 0.0;
    let mut level = 0.0;
    for c in 1..=n {
        sum += floors[order[c - 1]] - base;
        level = (power + sum) / c as f64;
        if c == n || level <= floors[order[c]] - base {
            break;
        }
    }
    for (q, &f) in out.iter_mut().zip(floors) {
        *q = (level - (f - base)).max(0.0);
    }
}

pub(crate) fn bisect_into(
    floors: &[f64],
    guard: Option<(&[f64], f64)>,
    power: f64,
    tol: f64,
    out: &mut [f64],
) -> Result<(), BeamformingError> {
    check_power(power)?;
    if !tol.is_finite() || tol <= 0.0 {
        return Err(BeamformingError::InvalidScalar {
            field: "tol",
            value: tol,
            rule: "must be finite and positive",
        });
    }
    let eligible = |k: usize| guard.is_none_or(|(s, kmin)| s[k] > kmin);
    out.fill(0.0);
    // Step 2 of Algorithm 1: bounds from the guarded users only. As in the exact solver the
    // level is measured from the lowest floor, so small powers over large floors stay exact.
    let (mut base, mut top) = (f64::INFINITY, f64::NEG_INFINITY);
    for (k, &f) in floors.iter().enumerate() {
        if eligible(k) {
            base = base.min(f);
            top = top.max(f);
        }
    }
    if base > top {
        return Ok(()); // nobody is covered: no power is spent
    }
    let (mut lo, mut hi) = (0.0, top - base + power);
    let filled = |level: f64| -> f64 {
        floors
            .iter()
            .enumerate()
            .filter(|&(k, _)| eligible(k))
            .map(|(_, &f)| (level - (f - base)).max(0.0))
            .sum()
    };
    // Step 3: bisection. `filled` grows with the level, so the solution stays in [lo, hi].
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        let s = filled(mid);
        if s > power {
            hi = mid;
        } else if s < power {
            lo = mid;
        } else {
            lo = mid;
            hi = mid;
        }
        if hi - lo <= tol * hi {
            break;
        }
    }
    let level = 0.5 * (lo + hi);
    for (k, (q, &f)) in out.iter_mut().zip(floors).enumerate() {
        if eligible(k) {
            *q = (level - (f - base)).max(0.0);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn floors() -> impl Strategy<Value = Vec<f64>> {
        proptest::collection::vec(0.0f64..10.0, 1..12)
    }

    proptest! {
        #[test]
        fn exact_solution_is_kkt(f in floors(), p in 0.0f64..50.0) {
            let q = water_filling(&f, p).unwrap();
            let total: f64 = q.iter().sum();
            prop_assert!((total - p).abs() <= 1e-12 * p.max(1.0));
            prop_assert!(q.iter().all(|&x| x >= 0.0));
            if p > 0.0 {
                // One water level over the active users; inactive floors lie at or above it.
                let level = q.iter().zip(&f).filter(|(x, _)| **x > 0.0).map(|(x, f)| x + f).next().unwrap();
                for (x, fl) in q.iter().zip(&f) {
                    if *x > 0.0 {
                        prop_assert!((x + fl - level).abs() <= 1e-12 * level.max(1.0));
                    } else {
                        prop_assert!(*fl >= level - 1e-12 * level.max(1.0));
                    }
                }
            }
        }

        #[test]
        fn bisection_matches_exact(f in floors(), p in 0.0f64..50.0) {
            let q = water_filling(&f, p).unwrap();
            let b = water_filling_bisection(&f, p, 1e-15).unwrap();
            for (x, y) in q.iter().zip(&b) {
                prop_assert!((x - y).abs() <= 1e-9 * p.max(1e-300), "{x} vs {y}");
            }
        }

        #[test]
        fn allocation_grows_with_power(f in floors(), p in 0.0f64..50.0, dp in 0.01f64..10.0) {
            let q1 = water_filling(&f, p).unwrap();
            let q2 = water_filling(&f, p + dp).unwrap();
            for (a, b) in q1.iter().zip(&q2) {
                prop_assert!(*b >= *a - 1e-12);
            }
            // And the objective grows.
            let obj = |q: &[f64]| -> f64 { q.iter().zip(&f).map(|(q, f)| if *f > 0.0 { (1.0 + q / f).log2() } else { 0.0 }).sum() };
            prop_assert!(obj(&q2) >= obj(&q1) - 1e-12);
        }
    }

    #[test]
    fn hand_cases() {
        assert_eq!(water_filling(&[1.0, 2.0, 10.0], 3.0).unwrap(), vec![2.0, 1.0, 0.0]);
        assert_eq!(water_filling(&[1.0, 1.0], 0.0).unwrap(), vec![0.0, 0.0]);
        // All active: level = (12 + 3) / 3 = 5.
        let q = water_filling(&[1.0, 2.0, 0.0], 12.0).unwrap();
        assert_relative_eq!(q.as_slice(), [4.0, 3.0, 5.0].as_slice(), epsilon = 1e-12);
        // Floors that dwarf the power (weak channels) must not cancel catastrophically.
        let q = water_filling(&[1e16, 1e16 + 2.0, 5e16], 4.0).unwrap();
        assert_relative_eq!(q.as_slice(), [3.0, 1.0, 0.0].as_slice(), epsilon = 1e-12);
        let b = water_filling_bisection(&[1e16, 1e16 + 2.0, 5e16], 4.0, 1e-15).unwrap();
        assert_relative_eq!(b.as_slice(), [3.0, 1.0, 0.0].as_slice(), epsilon = 1e-9);
    }

    #[test]
    fn guard_excludes_uncovered_users() {
        let q = water_filling_bisection_guarded(&[1.0, 0.5, 2.0], &[1.0, 0.0, 1.0], 1e-4, 3.0, 1e-14).unwrap();
        assert_eq!(q[1], 0.0);
        assert_relative_eq!(q[0], 2.0, epsilon = 1e-10);
        assert_relative_eq!(q[2], 1.0, epsilon = 1e-10);
        let none = water_filling_bisection_guarded(&[1.0], &[0.0], 1e-4, 3.0, 1e-9).unwrap();
        assert_eq!(none, vec![0.0]);
    }

    #[test]
    fn rejects_bad_input() {
        assert_eq!(
            water_filling(&[], 1.0).unwrap_err().to_string(),
            "`floors` is empty: at least one user is needed"
        );
        assert_eq!(
            water_filling(&[1.0, -2.0], 1.0).unwrap_err().to_string(),
            "`floors[1]` (-2) must be finite and not negative"
        );
        assert!(water_filling(&[f64::NAN], 1.0).is_err());
        assert_eq!(
            water_filling(&[1.0], -1.0).unwrap_err().to_string(),
            "`power` (-1) must be finite and not negative (watts)"
        );
        assert!(
            water_filling_bisection(&[1.0], 1.0, 0.0)
                .unwrap_err()
                .to_string()
                .contains("`tol`")
        );
        assert!(water_filling_bisection_guarded(&[1.0], &[1.0, 2.0], 1e-4, 1.0, 1e-9).is_err());
    }
}
