//! Zero forcing over the covered users with water-filling power (32)-(34).

use crate::error::{BeamformingError, check_matrix, check_noise, check_power};
use crate::linalg::{LaneScratch, cholesky, cholesky_inverse, cholesky_inverse_diag, cholesky_inverse_diag2, norm1};
use crate::water::{bisect_into, water_fill_into};
use nalgebra::DMatrix;
use num_complex::Complex64 as C;

/// How the power is split among the served users.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PowerSolver {
    /// Exact water-filling by sorting the floors (the default).
    Exact,
    /// Bisection on the water level (Algorithm 1) to the relative tolerance `tol`.
    Bisection {
        /// Relative width of the final bracket on the water level.
        tol: f64,
    },
}

/// Options of the zero-forcing solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZfOptions {
    /// Largest accepted 1-norm condition number `‖A‖₁ ‖A⁻¹‖₁` of the Gram matrix
    /// `A = V_C V_Cᴴ`. Above it the weakest served user is dropped and the solve retried.
    /// The default 1e10 keeps the zero-forcing residual (about κ·ε ≈ 1e-6 in amplitude, 1e-12
    /// in power) negligible while accepting every practically useful user set.
    pub max_condition: f64,
    /// The water-filling solver.
    pub solver: PowerSolver,
}

impl Default for ZfOptions {
    fn default() -> Self {
        Self {
            max_condition: 1e10,
            solver: PowerSolver::Exact,
        }
    }
}

/// The zero-forcing precoder and its power split.
#[derive(Debug, Clone, PartialEq)]
pub struct ZfSolution {
    /// Precoder W ∈ C^{M×K}; column k is zero for a user that is not served.
    pub w: DMatrix<C>,
    /// Transmit power spent on each user, `q_k = ‖w_k‖² = ν_k p_k`, watts; sums to the budget
    /// whenever at least one user is served.
    pub powers: Vec<f64>,
    /// Rate of each user `log2(1 + p_k / σ²)`, bits/s/Hz (0 for a user not served).
    pub rates: Vec<f64>,
    /// Which users are served: covered, and kept by the conditioning fallback.
    pub served: Vec<bool>,
    /// Σ rates, bits/s/Hz.
    pub sum_rate: f64,
}

impl ZfSolution {
    fn zeroed(m: usize, k: usize) -> Self {
        Self {
            w: DMatrix::zeros(m, k),
            powers: vec![0.0; k],
            rates: vec![0.0; k],
            served: vec![false; k],
            sum_rate: 0.0,
        }
    }
}

/// Zero forcing with water-filling over the covered users, allocating its result.
///
/// `v` is K×M (K users, M antennas, K <= M), `covered[k]` says whether user k can be served
/// (e.g. the RIS gain κ_k exceeds κ_min), `noise` is σ² and `power` the budget P_max (same
/// units as |v w|²). Uncovered users get a zero precoder column and rate 0; if no user is
/// covered the sum-rate is 0. See [`ZfWorkspace`] for the allocation-free form.
pub fn zf_water_filling(
    v: &DMatrix<C>,
    covered: &[bool],
    noise: f64,
    power: f64,
) -> Result<ZfSolution, BeamformingError> {
    let mut ws = ZfWorkspace::new(ZfOptions::default());
    ws.solve(v, covered, noise, power)?;
    Ok(ws.solution)
}

/// Reusable buffers for [`zf_water_filling`]: after the first call with a given K and M,
/// `solve` allocates nothing.
#[derive(Debug, Clone)]
pub struct ZfWorkspace {
    options: ZfOptions,
    active: Vec<usize>,
    row_energy: Vec<f64>,
    gram: Vec<C>,
    chol: Vec<C>,
    scratch: Vec<C>,
    inv: Vec<C>,
    /// The diagonal of the inverse Gram matrix, ν_k, and the reciprocals of the Cholesky
    /// pivots (`gram_sum_rate`).
    nu: Vec<f64>,
    pivots: Vec<f64>,
    /// The lockstep factorizations of `gram_sum_rates2`.
    lanes: LaneScratch,
    floors: Vec<f64>,
    alloc: Vec<f64>,
    order: Vec<usize>,
    solution: ZfSolution,
}

/// `max_j √d_j · Σ_i √d_i` over a positive definite matrix's diagonal `d`: a bound on its
/// 1-norm, as `|a_ij| ≤ √(a_ii a_jj)`.
fn condition_bound(diag: impl Iterator<Item = f64>) -> f64 {
    let (mut max, mut sum) = (0.0f64, 0.0);
    for d in diag {
        let r = d.max(0.0).sqrt();
        max = max.max(r);
        sum += r;
    }
    max * sum
}

/// Every entry of a Gram matrix finite, or the first that is not, named.
fn check_gram(gram: &[C]) -> Result<(), BeamformingError> {
    for (index, z) in gram.iter().enumerate() {
        for part in [z.re, z.im] {
            if !part.is_finite() {
                return Err(BeamformingError::InvalidEntry {
                    field: "gram",
                    index,
                    value: part,
                    rule: "must be finite",
                });
            }
        }
    }
    Ok(())
}

impl ZfWorkspace {
    /// An empty workspace; buffers grow on the first solve.
    pub fn new(options: ZfOptions) -> Self {
        Self {
            options,
            active: Vec::new(),
            row_energy: Vec::new(),
            gram: Vec::new(),
            chol: Vec::new(),
            scratch: Vec::new(),
            inv: Vec::new(),
            nu: Vec::new(),
            pivots: Vec::new(),
            lanes: LaneScratch::default(),
            floors: Vec::new(),
            alloc: Vec::new(),
            order: Vec::new(),
            solution: ZfSolution::zeroed(0, 0),
        }
    }

    /// The options in use.
    pub fn options(&self) -> &ZfOptions {
        &self.options
    }

    /// The last solution.
    pub fn solution(&self) -> &ZfSolution {
        &self.solution
    }

    /// Solves (32)-(34) for `v`; see [`zf_water_filling`] for the arguments.
    ///
    /// If the Gram matrix of the served users is singular or its condition number exceeds
    /// [`ZfOptions::max_condition`], the served user with the smallest channel norm ‖v_k‖ is
    /// dropped and the solve repeated, so the result never holds NaN or infinity.
    pub fn solve(
        &mut self,
        v: &DMatrix<C>,
        covered: &[bool],
        noise: f64,
        power: f64,
    ) -> Result<&ZfSolution, BeamformingError> {
        let (k, m) = v.shape();
        if k == 0 {
            return Err(BeamformingError::Empty { field: "v" });
        }
        if k > m {
            return Err(BeamformingError::TooManyUsers { users: k, antennas: m });
        }
        if covered.len() != k {
            return Err(BeamformingError::ShapeMismatch {
                field: "covered",
                found: (covered.len(), 1),
                expected: (k, 1),
            });
        }
        check_noise(noise)?;
        check_power(power)?;
        check_matrix("v", v)?;
        if let PowerSolver::Bisection { tol } = self.options.solver
            && (!tol.is_finite() || tol <= 0.0)
        {
            return Err(BeamformingError::InvalidScalar {
                field: "tol",
                value: tol,
                rule: "must be finite and positive",
            });
        }

        self.reset_solution(m, k);
        self.row_energy.clear();
        self.row_energy
            .extend((0..k).map(|r| v.row(r).iter().map(|z| z.norm_sqr()).sum::<f64>()));
        self.active.clear();
        self.active.extend((0..k).filter(|&r| covered[r]));

        while !self.active.is_empty() {
            if self.factor(v) {
                self.finish(v, noise, power);
                return Ok(&self.solution);
            }
            // Singular or ill-conditioned: drop the weakest served user and retry.
            let weakest = (0..self.active.len())
                .min_by(|&a, &b| self.row_energy[self.active[a]].total_cmp(&self.row_energy[self.active[b]]))
                .expect("active is not empty");
            self.active.remove(weakest);
        }
        Ok(&self.solution)
    }

    /// The sum-rate that [`solve`](Self::solve) returns for a channel `V` whose Gram matrix
    /// `gram = V Vᴴ` (K×K, row-major, Hermitian) is given: the same served users, the same
    /// conditioning fallback (the weakest user by `‖v_k‖² = gram[k][k]`) and the same
    /// water-filling, without V or the precoder. A search that changes V by a few terms can
    /// update the Gram matrix instead of rebuilding it (`aris-env`'s phase search does).
    ///
    /// The condition test first tries the bound `‖A‖₁ ≤ max_j √a_jj · Σ_i √a_ii` (as
    /// `|a_ij| ≤ √(a_ii a_jj)` for a positive definite A) on A and A⁻¹, which needs only the
    /// diagonal of A⁻¹; only where the bound exceeds [`ZfOptions::max_condition`] is the full
    /// inverse formed, so the users served are those of `solve`. The factorization reads the
    /// diagonal and lower triangle of the served users' block; a non-finite entry there is an
    /// error. Allocates nothing after the first call with a given K.
    pub fn gram_sum_rate(
        &mut self,
        gram: &[C],
        covered: &[bool],
        noise: f64,
        power: f64,
    ) -> Result<f64, BeamformingError> {
        let k = covered.len();
        if k == 0 {
            return Err(BeamformingError::Empty { field: "covered" });
        }
        if gram.len() != k * k {
            return Err(BeamformingError::ShapeMismatch {
                field: "gram",
                found: (gram.len(), 1),
                expected: (k * k, 1),
            });
        }
        check_noise(noise)?;
        check_power(power)?;
        self.active.clear();
        self.active.extend((0..k).filter(|&r| covered[r]));
        let mut checked = false;
        while !self.active.is_empty() {
            if self.factor_gram(gram, k) {
                return Ok(self.gram_rate(noise, power));
            }
            // A non-finite entry makes the factorization fail (it reaches a pivot), so the
            // entries are checked only here, off the hot path.
            if !checked {
                check_gram(gram)?;
                checked = true;
            }
            let weakest = (0..self.active.len())
                .min_by(|&a, &b| {
                    let (ra, rb) = (self.active[a], self.active[b]);
                    gram[ra * k + ra].re.total_cmp(&gram[rb * k + rb].re)
                })
                .expect("active is not empty");
            self.active.remove(weakest);
        }
        Ok(0.0)
    }

    /// [`gram_sum_rate`](Self::gram_sum_rate) of two Gram matrices of the same users, the
    /// two factorizations in lockstep (about half the instructions a matrix where every user
    /// is covered, K ≤ 8); the same results as two calls, to rounding. A matrix whose
    /// factorization fails or whose condition bound is not enough takes the one-matrix path.
    pub fn gram_sum_rates2(
        &mut self,
        grams: [&[C]; 2],
        covered: &[bool],
        noise: f64,
        power: f64,
    ) -> Result<[f64; 2], BeamformingError> {
        let k = covered.len();
        let all = k > 0 && k <= 8 && covered.iter().all(|&c| c);
        if !all || grams.iter().any(|g| g.len() != k * k) {
            return Ok([
                self.gram_sum_rate(grams[0], covered, noise, power)?,
                self.gram_sum_rate(grams[1], covered, noise, power)?,
            ]);
        }
        check_noise(noise)?;
        check_power(power)?;
        let ok = cholesky_inverse_diag2(grams, k, &mut self.lanes);
        let mut out = [0.0; 2];
        for lane in 0..2 {
            let nu_ok = ok[lane] && {
                self.nu.clear();
                self.nu.extend(self.lanes.diag.iter().map(|d| d[lane]));
                self.bound_accepts(grams[lane], k)
            };
            out[lane] = if nu_ok {
                self.active.clear();
                self.active.extend(0..k);
                self.gram_rate(noise, power)
            } else {
                self.gram_sum_rate(grams[lane], covered, noise, power)?
            };
        }
        Ok(out)
    }

    /// [`factor`](Self::factor) from a given Gram matrix: factors the active users' block and
    /// leaves the diagonal of its inverse in `nu`; `false` if singular or ill-conditioned.
    fn factor_gram(&mut self, gram: &[C], k: usize) -> bool {
        let n = self.active.len();
        for buf in [&mut self.gram, &mut self.chol, &mut self.scratch, &mut self.inv] {
            buf.resize(n * n, C::new(0.0, 0.0));
        }
        // The active users' block (the whole matrix when every user is active).
        let block: &[C] = if n == k {
            gram
        } else {
            for (i, &ri) in self.active.iter().enumerate() {
                for (j, &rj) in self.active.iter().enumerate() {
                    self.gram[i * n + j] = gram[ri * k + rj];
                }
            }
            &self.gram
        };
        self.nu.resize(n, 0.0);
        self.pivots.resize(n, 0.0);
        if !cholesky_inverse_diag(
            block,
            n,
            &mut self.chol,
            &mut self.scratch,
            &mut self.pivots,
            &mut self.nu,
        ) {
            return false;
        }
        if self.bound_accepts(block, n) {
            return true;
        }
        // The bound is not enough: the exact test of `factor`.
        cholesky_inverse(&self.chol, n, &mut self.scratch, &mut self.inv);
        let cond = norm1(block, n) * norm1(&self.inv, n);
        cond.is_finite() && cond <= self.options.max_condition
    }

    /// Whether the bound `max √a_jj Σ √a_ii` on ‖A‖₁ and ‖A⁻¹‖₁ (A the n×n `block`, A⁻¹'s
    /// diagonal in `nu`) keeps the condition number under [`ZfOptions::max_condition`]; where
    /// it does not, the exact test decides.
    fn bound_accepts(&self, block: &[C], n: usize) -> bool {
        let a_bound = condition_bound((0..n).map(|i| block[i * n + i].re));
        let cond = a_bound * condition_bound(self.nu.iter().copied());
        cond.is_finite() && cond <= self.options.max_condition
    }

    /// Water-filling over the users [`factor_gram`](Self::factor_gram) kept, whose inverse
    /// diagonal ν_k is in `nu`: the sum-rate of (32)-(34).
    fn gram_rate(&mut self, noise: f64, power: f64) -> f64 {
        let n = self.active.len();
        self.floors.clear();
        self.floors.extend(self.nu.iter().map(|nu| nu * noise));
        self.alloc.resize(n, 0.0);
        self.order.resize(n, 0);
        if self.options.solver == PowerSolver::Exact {
            // Every user above water, the common case: the level μ = (P + Σ f_k) / n clears
            // the highest floor, q_k = μ − f_k, and Σ log2(1 + q_k / f_k) = log2 Π (μ / f_k);
            // no sort (the floors shifted by the lowest, as `water_fill_into` does). Under a
            // bit the general path below keeps the precision. Not in `water_fill_into`
            // itself: `solve` keeps that function's exact operations, and with them the
            // committed bits of every step.
            let (lo, hi) = self
                .floors
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &f| {
                    (lo.min(f), hi.max(f))
                });
            let sum: f64 = self.floors.iter().map(|f| f - lo).sum();
            let level = (power + sum) / n as f64;
            if level > hi - lo {
                let product: f64 = self.floors.iter().map(|f| (level + lo) / f).product();
                if product.is_finite() && product > 2.0 {
                    return product.log2();
                }
            }
        }
        match self.options.solver {
            PowerSolver::Exact => water_fill_into(&self.floors, power, &mut self.order, &mut self.alloc), // (33), (34)
            PowerSolver::Bisection { tol } => {
                bisect_into(&self.floors, None, power, tol, &mut self.alloc).expect("inputs validated")
            }
        }
        // Σ log2(1 + p_k/σ²) as one logarithm of the product (one log instead of n); the sum
        // of ln_1p where the product would overflow, or where it is so near 1 (a sum-rate
        // under a bit) that its logarithm would cancel.
        let mut product = 1.0;
        for i in 0..n {
            let p = self.alloc[i] / self.nu[i]; // received power p_k (33)
            product *= 1.0 + p / noise;
        }
        if product.is_finite() && product > 2.0 {
            product.log2()
        } else {
            (0..n)
                .map(|i| (self.alloc[i] / self.nu[i] / noise).ln_1p())
                .sum::<f64>()
                / std::f64::consts::LN_2
        }
    }

    fn reset_solution(&mut self, m: usize, k: usize) {
        let s = &mut self.solution;
        if s.w.shape() != (m, k) {
            *s = ZfSolution::zeroed(m, k);
        } else {
            s.w.fill(C::new(0.0, 0.0));
            s.powers.fill(0.0);
            s.rates.fill(0.0);
            s.served.fill(false);
            s.sum_rate = 0.0;
        }
    }

    /// Builds `A = V_C V_Cᴴ`, factors and inverts it; `false` if singular or ill-conditioned.
    fn factor(&mut self, v: &DMatrix<C>) -> bool {
        let n = self.active.len();
        for buf in [&mut self.gram, &mut self.chol, &mut self.scratch, &mut self.inv] {
            buf.resize(n * n, C::new(0.0, 0.0));
        }
        let (k, m) = v.shape();
        let vs = v.as_slice(); // column-major: v[(r, c)] = vs[r + c·K]
        for (i, &ri) in self.active.iter().enumerate() {
            for (j, &rj) in self.active.iter().enumerate().skip(i) {
                let mut s = C::new(0.0, 0.0);
                for c in 0..m {
                    s += vs[ri + c * k] * vs[rj + c * k].conj();
                }
                self.gram[i * n + j] = s;
                self.gram[j * n + i] = s.conj();
            }
        }
        if !cholesky(&self.gram, n, &mut self.chol) {
            return false;
        }
        cholesky_inverse(&self.chol, n, &mut self.scratch, &mut self.inv);
        let cond = norm1(&self.gram, n) * norm1(&self.inv, n);
        cond.is_finite() && cond <= self.options.max_condition
    }

    /// Water-filling over the factored users and the precoder `W_C = V_Cᴴ A⁻¹ P^{1/2}` (32).
    fn finish(&mut self, v: &DMatrix<C>, noise: f64, power: f64) {
        let n = self.active.len();
        self.floors.clear();
        // ν_k = [A⁻¹]_kk, the power the precoder spends per unit received power (32).
        self.floors.extend((0..n).map(|i| self.inv[i * n + i].re * noise));
        self.alloc.resize(n, 0.0);
        self.order.resize(n, 0);
        match self.options.solver {
            PowerSolver::Exact => water_fill_into(&self.floors, power, &mut self.order, &mut self.alloc), // (33), (34)
            PowerSolver::Bisection { tol } => {
                bisect_into(&self.floors, None, power, tol, &mut self.alloc).expect("inputs validated in solve")
            }
        }
        let (k, m) = v.shape();
        let vs = v.as_slice();
        let sol = &mut self.solution;
        for (i, &ri) in self.active.iter().enumerate() {
            let nu = self.inv[i * n + i].re;
            let q = self.alloc[i];
            let p = q / nu; // received power p_k (33)
            let amp = p.sqrt();
            sol.served[ri] = true;
            sol.powers[ri] = q;
            sol.rates[ri] = (1.0 + p / noise).log2();
            if amp > 0.0 {
                // Column ri of W: Σ_j conj(v_j) [A⁻¹]_{j,i} sqrt(p_i).
                // Antennas in the inner loop: independent sums, no latency-bound reduction.
                let w_col = &mut sol.w.as_mut_slice()[ri * m..(ri + 1) * m];
                for (j, &rj) in self.active.iter().enumerate() {
                    let t = self.inv[j * n + i] * amp;
                    for (c, w) in w_col.iter_mut().enumerate() {
                        *w += vs[rj + c * k].conj() * t;
                    }
                }
            }
        }
        sol.sum_rate = sol.rates.iter().sum();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rate::{rates, sum_rate};
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn channel() -> impl Strategy<Value = DMatrix<C>> {
        (1usize..=8).prop_flat_map(|k| {
            (k..=8).prop_flat_map(move |m| {
                (
                    proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), k * m),
                    -12.0f64..0.0,
                )
                    .prop_map(move |(e, log_scale)| {
                        let s = 10f64.powf(log_scale);
                        DMatrix::from_iterator(k, m, e.into_iter().map(|(a, b)| C::new(a * s, b * s)))
                    })
            })
        })
    }

    proptest! {
        #[test]
        fn zero_forcing_laws(v in channel(), p in 0.1f64..100.0, noise_db in -140.0f64..-60.0) {
            let noise = 10f64.powf(noise_db / 10.0);
            let k = v.nrows();
            let sol = zf_water_filling(&v, &vec![true; k], noise, p).unwrap();
            let vw = &v * &sol.w;
            let served: Vec<usize> = (0..k).filter(|&i| sol.served[i]).collect();
            prop_assume!(!served.is_empty());
            // Power spent exactly: Tr(Wᴴ W) = P, to the rounding of A⁻¹ A A⁻¹ = A⁻¹, which
            // grows with the served Gram matrix's condition number κ (accepted up to 1e10).
            let spent: f64 = sol.w.iter().map(|z| z.norm_sqr()).sum();
            let vs = v.select_rows(&served);
            let sv = (&vs * vs.adjoint()).singular_values();
            let kappa = sv.max() / sv.min();
            prop_assert!((spent - p).abs() <= (1e-9 + 1e-14 * kappa) * p, "spent {spent} of {p}, κ {kappa:e}");
            for &i in &served {
                let signal = vw[(i, i)].norm_sqr();
                for j in 0..k {
                    if j != i {
                        prop_assert!(vw[(i, j)].norm_sqr() <= 1e-9 * signal.max(f64::MIN_POSITIVE) || signal == 0.0);
                    }
                }
                // Rate equals log2(1 + p/σ²) with p the received power |v_k w_k|².
                prop_assert!((sol.rates[i] - (1.0 + signal / noise).log2()).abs() <= 1e-6 * sol.rates[i].max(1.0));
            }
            // Rate (28) of the precoder equals the reported rates.
            let r = rates(&v, &sol.w, noise).unwrap();
            for i in 0..k {
                prop_assert!((r[i] - sol.rates[i]).abs() <= 1e-6 * sol.rates[i].max(1.0));
                prop_assert!(sol.rates[i].is_finite() && sol.rates[i] >= 0.0);
            }
        }

        #[test]
        fn gram_sum_rate_equals_solve(
            v in channel(),
            p in 0.1f64..100.0,
            noise_db in -140.0f64..-60.0,
            mask in proptest::collection::vec(proptest::bool::weighted(0.8), 8),
            rank_loss in proptest::bool::weighted(0.3),
        ) {
            let noise = 10f64.powf(noise_db / 10.0);
            let mut v = v;
            let k = v.nrows();
            // Sometimes two users with parallel channels: the conditioning fallback must drop
            // the same user in both paths.
            if rank_loss && k >= 2 {
                let row = v.row(0) * C::new(0.5, -0.25);
                v.set_row(1, &row);
            }
            let covered = &mask[..k];
            let gram = gram_of(&v);
            let mut ws = ZfWorkspace::new(ZfOptions::default());
            let full = ws.solve(&v, covered, noise, p).unwrap().sum_rate;
            let from_gram = ws.gram_sum_rate(&gram, covered, noise, p).unwrap();
            // Relative, with an absolute floor of 1e-12 bit/s/Hz: under it `solve`'s
            // log2(1 + p/σ²) rounds 1 + p/σ² to 1 where the Gram path's ln_1p does not.
            prop_assert!((full - from_gram).abs() <= 1e-9 * full + 1e-12, "{full} vs {from_gram}");
        }

        #[test]
        fn gram_sum_rates2_equals_two_calls(a in channel(), b_scale in 0.5f64..2.0, rank_loss in proptest::bool::weighted(0.3)) {
            let k = a.nrows();
            let mut b = a.map(|z| z * b_scale) + DMatrix::from_fn(k, a.ncols(), |r, c| C::new((r + 2 * c) as f64, 1.0) * 1e-3 * a.norm());
            if rank_loss && k >= 2 {
                let row = b.row(0).clone_owned();
                b.set_row(1, &row);
            }
            let (ga, gb) = (gram_of(&a), gram_of(&b));
            let covered = vec![true; k];
            let mut ws = ZfWorkspace::new(ZfOptions::default());
            let pair = ws.gram_sum_rates2([&ga, &gb], &covered, 1e-9, 3.0).unwrap();
            let singles = [
                ws.gram_sum_rate(&ga, &covered, 1e-9, 3.0).unwrap(),
                ws.gram_sum_rate(&gb, &covered, 1e-9, 3.0).unwrap(),
            ];
            for (p, s) in pair.iter().zip(singles) {
                prop_assert!((p - s).abs() <= 1e-9 * s + 1e-12, "{pair:?} vs {singles:?}");
            }
        }

        #[test]
        fn bisection_solver_agrees(v in channel(), p in 0.1f64..100.0) {
            let k = v.nrows();
            let exact = zf_water_filling(&v, &vec![true; k], 1e-3, p).unwrap();
            let mut ws = ZfWorkspace::new(ZfOptions { solver: PowerSolver::Bisection { tol: 1e-15 }, ..Default::default() });
            let bis = ws.solve(&v, &vec![true; k], 1e-3, p).unwrap();
            for i in 0..k {
                prop_assert!((exact.powers[i] - bis.powers[i]).abs() <= 1e-9 * p);
            }
        }
    }

    /// V Vᴴ, K×K row-major.
    fn gram_of(v: &DMatrix<C>) -> Vec<C> {
        let g = v * v.adjoint();
        let k = v.nrows();
        (0..k * k).map(|i| g[(i / k, i % k)]).collect()
    }

    #[test]
    fn gram_sum_rate_rejects_bad_input() {
        let mut ws = ZfWorkspace::new(ZfOptions::default());
        let g = vec![C::new(1.0, 0.0); 4];
        assert!(matches!(
            ws.gram_sum_rate(&g[..3], &[true, true], 1e-3, 1.0),
            Err(BeamformingError::ShapeMismatch { field: "gram", .. })
        ));
        let mut bad = g.clone();
        bad[2] = C::new(f64::NAN, 0.0);
        assert!(matches!(
            ws.gram_sum_rate(&bad, &[true, true], 1e-3, 1.0),
            Err(BeamformingError::InvalidEntry {
                field: "gram",
                index: 2,
                ..
            })
        ));
        assert!(ws.gram_sum_rate(&g, &[true, true], -1.0, 1.0).is_err());
        assert!(ws.gram_sum_rate(&[], &[], 1e-3, 1.0).is_err());
        assert_eq!(ws.gram_sum_rate(&g, &[false, false], 1e-3, 1.0).unwrap(), 0.0);
    }

    #[test]
    fn uncovered_users_get_nothing() {
        let v = DMatrix::from_row_slice(
            2,
            2,
            &[C::new(1.0, 0.0), C::new(0.0, 0.0), C::new(0.0, 0.0), C::new(1.0, 0.0)],
        );
        let sol = zf_water_filling(&v, &[true, false], 0.1, 1.0).unwrap();
        assert_eq!(sol.rates[1], 0.0);
        assert_eq!(sol.w.column(1).iter().map(|z| z.norm()).sum::<f64>(), 0.0);
        assert_relative_eq!(sol.rates[0], (1.0f64 + 10.0).log2(), epsilon = 1e-12);
        let none = zf_water_filling(&v, &[false, false], 0.1, 1.0).unwrap();
        assert_eq!(none.sum_rate, 0.0);
        assert!(none.w.iter().all(|z| *z == C::new(0.0, 0.0)));
        assert_eq!(sum_rate(&v, &none.w, 0.1).unwrap(), 0.0);
    }

    #[test]
    fn singular_channel_drops_weakest_user() {
        // Users 0 and 1 are parallel (1 is weaker); user 2 is independent; a zero row too.
        let v = DMatrix::from_row_slice(
            4,
            4,
            &[
                C::new(1.0, 0.0),
                C::new(1.0, 0.0),
                C::new(0.0, 0.0),
                C::new(0.0, 0.0),
                C::new(0.5, 0.0),
                C::new(0.5, 0.0),
                C::new(0.0, 0.0),
                C::new(0.0, 0.0),
                C::new(0.0, 0.0),
                C::new(0.0, 0.0),
                C::new(1.0, 0.0),
                C::new(0.0, 0.0),
                C::new(0.0, 0.0),
                C::new(0.0, 0.0),
                C::new(0.0, 0.0),
                C::new(0.0, 0.0),
            ],
        );
        let sol = zf_water_filling(&v, &[true; 4], 0.01, 1.0).unwrap();
        assert_eq!(sol.served, vec![true, false, true, false]);
        assert!(sol.rates.iter().all(|r| r.is_finite()));
        assert!(sol.rates[0] > 0.0 && sol.rates[2] > 0.0);
        let spent: f64 = sol.w.iter().map(|z| z.norm_sqr()).sum();
        assert_relative_eq!(spent, 1.0, epsilon = 1e-12);
    }

    #[test]
    fn workspace_reuse_gives_same_answer() {
        let v = DMatrix::from_fn(3, 4, |r, c| {
            C::new(
                (r * 4 + c) as f64 * 0.1 + 1.0 / (1.0 + r as f64),
                (r as f64 - c as f64) * 0.2,
            )
        });
        let mut ws = ZfWorkspace::new(ZfOptions::default());
        let first = ws.solve(&v, &[true; 3], 1e-2, 2.0).unwrap().clone();
        ws.solve(&v, &[true, false, true], 1e-2, 2.0).unwrap();
        let again = ws.solve(&v, &[true; 3], 1e-2, 2.0).unwrap();
        assert_eq!(&first, again);
    }

    #[test]
    fn rejects_bad_input() {
        let v = DMatrix::from_element(2, 3, C::new(1.0, 0.0));
        let err =
            |v: &DMatrix<C>, cov: &[bool], n: f64, p: f64| zf_water_filling(v, cov, n, p).unwrap_err().to_string();
        assert_eq!(
            err(&v, &[true], 1.0, 1.0),
            "`covered` has shape (1, 1), expected (2, 1)"
        );
        assert_eq!(
            err(&v, &[true, true], -1.0, 1.0),
            "`noise` (-1) must be finite and positive (watts)"
        );
        assert_eq!(
            err(&v, &[true, true], 0.0, 1.0),
            "`noise` (0) must be finite and positive (watts)"
        );
        assert_eq!(
            err(&v, &[true, true], 1.0, -2.0),
            "`power` (-2) must be finite and not negative (watts)"
        );
        assert_eq!(
            err(&v.transpose(), &[true; 3], 1.0, 1.0),
            "`users` (3) must not exceed `antennas` (2) for zero forcing"
        );
        assert_eq!(
            err(&DMatrix::zeros(0, 3), &[], 1.0, 1.0),
            "`v` is empty: at least one user is needed"
        );
        let mut bad = v.clone();
        bad[(1, 2)] = C::new(0.0, f64::NAN);
        assert_eq!(err(&bad, &[true, true], 1.0, 1.0), "`v[5]` (NaN) must be finite");
    }
}
