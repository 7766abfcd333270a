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

/// Children per inner node: eight f64 sums fill one 64-byte cache line, so a search or an
/// update touches one line per level, and a tree over 5e5 leaves has 7 levels instead of a
/// binary tree's 19.
const FANOUT: usize = 8;

/// Eight sibling nodes, aligned to a cache line.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(align(64))]
struct Group([f64; FANOUT]);

/// A tree whose leaves hold non-negative priorities and whose inner nodes hold the sums of
/// their (eight) children. Leaves are `0..capacity`.
#[derive(Debug, Clone, PartialEq)]
pub struct SumTree {
    capacity: usize,
    /// All levels' groups, the leaves' first; the last level is one group (the root's
    /// children).
    groups: Vec<Group>,
    /// Index in `groups` of each level's first group.
    starts: Vec<usize>,
}

impl SumTree {
    /// A tree of `capacity` leaves, all zero. `capacity` must be at least 1.
    ///
    /// # Panics
    /// If `capacity` is 0 (a programming error: a buffer always has room).
    pub fn new(capacity: usize) -> Self {
        assert!(capacity > 0, "a sum tree needs at least one leaf");
        let mut starts = vec![0];
        let mut n_groups = capacity.div_ceil(FANOUT);
        let mut total = n_groups;
        while n_groups > 1 {
            starts.push(total);
            n_groups = n_groups.div_ceil(FANOUT);
            total += n_groups;
        }
        Self {
            capacity,
            groups: vec![Group::default(); total],
            starts,
        }
    }

    /// Number of leaves.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Σ of all priorities.
    pub fn total(&self) -> f64 {
        self.groups[self.groups.len() - 1].0.iter().sum()
    }

    /// The priority of leaf `i`.
    pub fn get(&self, i: usize) -> f64 {
        self.groups[i / FANOUT].0[i % FANOUT]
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
        self.groups[i / FANOUT].0[i % FANOUT] = priority;
        let mut node = i / FANOUT; // index of the group within its level = node in the level above
        for level in 1..self.starts.len() {
            let below = self.groups[self.starts[level - 1] + node].0.iter().sum();
            self.groups[self.starts[level] + node / FANOUT].0[node % FANOUT] = below;
            node /= FANOUT;
        }
    }

    /// The leaf whose prefix-sum interval `[Σ_{j<i} p_j, Σ_{j<=i} p_j)` contains `mass`
    /// (clamped into `[0, total)`), O(log n). Leaves of zero priority are never returned
    /// while the total is positive.
    pub fn find(&self, mass: f64) -> usize {
        let mut out = [0];
        self.find_many(&[mass], &mut out);
        out[0]
    }

    /// [`SumTree::find`] for many masses at once. The searches advance level by level in
    /// lanes of eight, so that their cache misses overlap instead of queueing.
    pub fn find_many(&self, masses: &[f64], out: &mut [usize]) {
        const LANES: usize = 8;
        let total = self.total();
        for (ms, os) in masses.chunks(LANES).zip(out.chunks_mut(LANES)) {
            let mut m = [0.0; LANES];
            let mut node = [0usize; LANES];
            for (x, &mass) in m.iter_mut().zip(ms) {
                *x = mass.clamp(0.0, total);
            }
            for &start in self.starts.iter().rev() {
                for l in 0..ms.len() {
                    let (c, rest) = Self::child(&self.groups[start + node[l]].0, m[l]);
                    m[l] = rest;
                    node[l] = node[l] * FANOUT + c;
                }
            }
            for (o, &n) in os.iter_mut().zip(&node) {
                *o = n.min(self.capacity - 1);
            }
        }
    }

    /// The child of a group holding `mass` and the mass left inside it: the first child
    /// whose prefix sum exceeds the mass (never an empty one, whose prefix sum equals the one
    /// before), found without branches; when rounding carries the mass past the group's sum,
    /// the last child of positive sum.
    #[inline(always)]
    fn child(g: &[f64; FANOUT], mass: f64) -> (usize, f64) {
        let (mut acc, mut below, mut c) = (0.0, 0.0, 0);
        for &v in g {
            acc += v;
            let passed = acc <= mass;
            c += passed as usize;
            below += if passed { v } else { 0.0 };
        }
        if c < FANOUT {
            return (c, mass - below);
        }
        let last = g.iter().rposition(|&v| v > 0.0).unwrap_or(0);
        (last, g[last])
    }

    /// Stratified sampling: one leaf per equal slice of the total, `out.len()` slices.
    /// `uniform()` must return values in [0, 1).
    pub fn sample_stratified(&self, out: &mut [usize], mut uniform: impl FnMut() -> f64) {
        let slice = self.total() / out.len() as f64;
        let mut masses = [0.0; 64];
        for (k, chunk) in out.chunks_mut(masses.len()).enumerate() {
            let first = k * masses.len();
            for (j, m) in masses[..chunk.len()].iter_mut().enumerate() {
                *m = ((first + j) as f64 + uniform()) * slice;
            }
            self.find_many(&masses[..chunk.len()], chunk);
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
        fn totals_equal_the_sum_after_any_updates(cap in 1usize..1200, ops in prop::collection::vec((0usize..1200, 0.0f64..100.0), 1..400)) {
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
            for level in 1..t.starts.len() {
                let n_below = t.starts[level] - t.starts[level - 1];
                for g in 0..n_below {
                    let sum: f64 = t.groups[t.starts[level - 1] + g].0.iter().sum();
                    prop_assert_eq!(t.groups[t.starts[level] + g / FANOUT].0[g % FANOUT], sum);
                }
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

    /// Draws `rounds` stratified batches of `batch` leaves from a tree of priorities `p` (the
    /// generator seeded with `seed`), handing each drawn leaf to `drawn`; returns the draws.
    fn stratified_draws(p: &[f64], seed: u64, batch: usize, rounds: usize, mut drawn: impl FnMut(usize)) -> usize {
        let mut t = SumTree::new(p.len());
        for (i, &x) in p.iter().enumerate() {
            t.set(i, x);
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut out = vec![0usize; batch];
        for _ in 0..rounds {
            t.sample_stratified(&mut out, || rng.random::<f64>());
            out.iter().for_each(|&i| drawn(i));
        }
        rounds * batch
    }

    #[test]
    fn sampling_frequencies_match_priorities_chi_square() {
        let p = [1.0, 2.0, 0.0, 4.0, 8.0, 0.5, 3.5, 1.0];
        let mut counts = [0usize; 8];
        let n = stratified_draws(&p, 7, 64, 2000, |i| counts[i] += 1) as f64;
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
    fn sampling_over_several_levels_matches_priorities_chi_square() {
        // 1000 leaves (four levels), every seventh empty; counts pooled into ten ranges of 100.
        let p: Vec<f64> = (0..1000)
            .map(|i| (i % 7) as f64 * (1.0 + (i as f64 * 0.37).sin().abs()))
            .collect();
        let mut counts = [0usize; 10];
        let n = stratified_draws(&p, 11, 256, 400, |i| {
            assert!(p[i] > 0.0, "leaf {i} of zero priority drawn");
            counts[i / 100] += 1;
        }) as f64;
        let total: f64 = p.iter().sum();
        let chi2: f64 = (0..10)
            .map(|r| {
                let e = n * p[r * 100..(r + 1) * 100].iter().sum::<f64>() / total;
                (counts[r] as f64 - e).powi(2) / e
            })
            .sum();
        // 9 degrees of freedom; the 99.9% quantile is 27.88.
        assert!(chi2 < 27.88, "chi-square {chi2}, counts {counts:?}");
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
