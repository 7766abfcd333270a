//! A sum tree over priorities: O(log n) update, O(log n) prefix-sum search, and stratified
//! sampling. The prioritized replay buffer is built on it; it is usable on its own.
//!
//! ```
//! use aris_rl::SumTree;
//! let mut t = SumTree::new(4);
//! t.set(0, 1.0);
//! t.set(2, 3.0);
//! assert_eq!(t.total(), 4.0);
//! assert_eq!(t.find(0.5), 0);  // prefix sums: [0, 1) -> leaf 0, [1, 4) -> leaf 2
//! assert_eq!(t.find(2.0), 2);
//! ```

/// A complete binary tree whose leaves hold non-negative priorities and whose inner nodes hold
/// the sums of their children. Leaves are `0..capacity`.
#[derive(Debug, Clone, PartialEq)]
pub struct SumTree {
    capacity: usize,
    /// Number of leaves rounded up to a power of two; node 1 is the root, leaves start here.
    base: usize,
    nodes: Vec<f64>,
}

impl SumTree {
    /// A tree of `capacity` leaves, all zero. `capacity` must be at least 1.
    ///
    /// # Panics
    /// If `capacity` is 0 (a programming error: a buffer always has room).
    pub fn new(capacity: usize) -> Self {
        assert!(capacity > 0, "a sum tree needs at least one leaf");
        let base = capacity.next_power_of_two();
        Self {
            capacity,
            base,
            nodes: vec![0.0; 2 * base],
        }
    }

    /// Number of leaves.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Σ of all priorities.
    pub fn total(&self) -> f64 {
        self.nodes[1]
    }

    /// The priority of leaf `i`.
    pub fn get(&self, i: usize) -> f64 {
        self.nodes[self.base + i]
    }

    /// Sets leaf `i` to `priority` (finite, non-negative) and updates the sums on its path,
    /// O(log n). Sums are recomputed from the children, not adjusted by differences, so
    /// rounding errors do not accumulate over many updates.
    ///
    /// # Panics
    /// If `i >= capacity` or the priority is negative or not finite (programming errors: the
    /// buffer computes priorities from finite TD errors).
    pub fn set(&mut self, i: usize, priority: f64) {
        assert!(i < self.capacity, "leaf {i} out of range (capacity {})", self.capacity);
        assert!(
            priority.is_finite() && priority >= 0.0,
            "priority {priority} must be finite and non-negative"
        );
        let mut n = self.base + i;
        self.nodes[n] = priority;
        while n > 1 {
            n /= 2;
            self.nodes[n] = self.nodes[2 * n] + self.nodes[2 * n + 1];
        }
    }

    /// The leaf whose prefix-sum interval `[Σ_{j<i} p_j, Σ_{j<=i} p_j)` contains `mass`
    /// (clamped into `[0, total)`), O(log n). Leaves of zero priority are never returned
    /// while the total is positive.
    pub fn find(&self, mass: f64) -> usize {
        let mut m = mass.clamp(0.0, self.total());
        let mut n = 1;
        while n < self.base {
            let left = self.nodes[2 * n];
            // Go right when the mass lies beyond the left subtree, or when the left subtree is
            // empty (guards against rounding sending a search into a zero-priority branch).
            if m >= left && self.nodes[2 * n + 1] > 0.0 || left <= 0.0 {
                m -= left;
                n = 2 * n + 1;
            } else {
                n *= 2;
            }
        }
        (n - self.base).min(self.capacity - 1)
    }

    /// Stratified sampling: one leaf per equal slice of the total, `out.len()` slices.
    /// `uniform()` must return values in [0, 1).
    pub fn sample_stratified(&self, out: &mut [usize], mut uniform: impl FnMut() -> f64) {
        let slice = self.total() / out.len() as f64;
        for (j, o) in out.iter_mut().enumerate() {
            *o = self.find((j as f64 + uniform()) * slice);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};

    proptest! {
        #[test]
        fn totals_equal_the_sum_after_any_updates(cap in 1usize..300, ops in prop::collection::vec((0usize..300, 0.0f64..100.0), 1..400)) {
            let mut t = SumTree::new(cap);
            let mut shadow = vec![0.0; cap];
            for (i, p) in ops {
                let i = i % cap;
                t.set(i, p);
                shadow[i] = p;
                let s: f64 = shadow.iter().sum();
                prop_assert!((t.total() - s).abs() <= 1e-9 * s.max(1.0));
            }
            // Every inner node is the sum of its children.
            for n in 1..t.base {
                prop_assert_eq!(t.nodes[n], t.nodes[2 * n] + t.nodes[2 * n + 1]);
            }
            // find() inverts the prefix sums.
            if t.total() > 0.0 {
                let mut acc = 0.0;
                for (i, &p) in shadow.iter().enumerate() {
                    if p > 0.0 {
                        prop_assert_eq!(t.find(acc + 0.5 * p), i);
                    }
                    acc += p;
                }
            }
        }
    }

    #[test]
    fn sampling_frequencies_match_priorities_chi_square() {
        let p = [1.0, 2.0, 0.0, 4.0, 8.0, 0.5, 3.5, 1.0];
        let mut t = SumTree::new(p.len());
        for (i, &x) in p.iter().enumerate() {
            t.set(i, x);
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut counts = [0usize; 8];
        let mut batch = [0usize; 64];
        let rounds = 2000;
        for _ in 0..rounds {
            t.sample_stratified(&mut batch, || rng.random::<f64>());
            for &i in &batch {
                counts[i] += 1;
            }
        }
        let n = (rounds * batch.len()) as f64;
        let total: f64 = p.iter().sum();
        assert_eq!(counts[2], 0, "a zero priority is never drawn");
        let chi2: f64 = p
            .iter()
            .zip(&counts)
            .filter(|(p, _)| **p > 0.0)
            .map(|(p, &c)| {
                let e = n * p / total;
                (c as f64 - e).powi(2) / e
            })
            .sum();
        // 6 degrees of freedom; the 99.9% quantile is 22.46. Stratification makes the
        // statistic smaller than for independent draws, never larger.
        assert!(chi2 < 22.46, "chi-square {chi2}, counts {counts:?}");
    }

    #[test]
    fn non_power_of_two_capacity_never_returns_padding() {
        let mut t = SumTree::new(5);
        for i in 0..5 {
            t.set(i, 1.0);
        }
        for k in 0..1000 {
            assert!(t.find(k as f64 * 0.005) < 5);
        }
        assert_eq!(t.find(10.0), 4);
    }
}
