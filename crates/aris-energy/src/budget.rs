//! The flight-energy budget E_max and what is left of it.

use crate::error::{EnergyError, non_negative, positive};

/// Tracks the energy used against the budget E_max: `E_rem[l+1] = E_rem[l] - P_fly δ`.
///
/// The remaining energy may go negative (the reward then carries the energy penalty of (35));
/// the tracker never clamps it, so reports show how far over budget a policy flew.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyBudget {
    capacity_j: f64,
    used_j: f64,
}

impl EnergyBudget {
    /// A full budget of `capacity_j` joules (must be positive).
    pub fn new(capacity_j: f64) -> Result<Self, EnergyError> {
        positive("energy_budget_j", capacity_j)?;
        Ok(Self {
            capacity_j,
            used_j: 0.0,
        })
    }

    /// Spends `power_w` for `duration_s` and returns the energy of this step, joules.
    pub fn consume(&mut self, power_w: f64, duration_s: f64) -> Result<f64, EnergyError> {
        non_negative("power_w", power_w)?;
        non_negative("duration_s", duration_s)?;
        let e = power_w * duration_s;
        self.used_j += e;
        Ok(e)
    }

    /// The budget E_max, joules.
    pub fn capacity_j(&self) -> f64 {
        self.capacity_j
    }
    /// Energy used so far, joules.
    pub fn used_j(&self) -> f64 {
        self.used_j
    }
    /// Energy left, `E_max - used`, joules; negative once over budget.
    pub fn remaining_j(&self) -> f64 {
        self.capacity_j - self.used_j
    }
    /// Whether the budget is spent (remaining < 0).
    pub fn is_exhausted(&self) -> bool {
        self.remaining_j() < 0.0
    }
    /// Refills the budget.
    pub fn reset(&mut self) {
        self.used_j = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn tracks_use() {
        let mut b = EnergyBudget::new(100.0).unwrap();
        assert_relative_eq!(b.consume(30.0, 2.0).unwrap(), 60.0);
        assert_relative_eq!(b.remaining_j(), 40.0);
        b.consume(30.0, 2.0).unwrap();
        assert!(b.is_exhausted());
        assert_relative_eq!(b.remaining_j(), -20.0);
        b.reset();
        assert_relative_eq!(b.remaining_j(), 100.0);
    }

    #[test]
    fn rejects_bad_input() {
        assert_eq!(
            EnergyBudget::new(-1.0).unwrap_err().to_string(),
            "`energy_budget_j` (-1) must be positive"
        );
        let mut b = EnergyBudget::new(1.0).unwrap();
        assert_eq!(
            b.consume(-5.0, 1.0).unwrap_err().to_string(),
            "`power_w` (-5) must not be negative"
        );
        assert!(b.consume(f64::NAN, 1.0).is_err());
        assert_eq!(b.used_j(), 0.0);
    }
}
