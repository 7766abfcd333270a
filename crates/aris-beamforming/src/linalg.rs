//! Small dense complex linear algebra on row-major slices: the Hermitian Gram matrix, its
//! Cholesky factor and inverse. Sizes are the number of served users (at most M, a few tens),
//! so straightforward loops beat a general library and allocate nothing.

use num_complex::Complex64 as C;

/// Factors the Hermitian positive-definite `a` (n×n, row-major) as `L Lᴴ` into `l` (lower
/// triangle filled, upper zeroed). Returns `false` when a pivot is not safely positive, that
/// is when `a` is singular or indefinite to working precision.
pub(crate) fn cholesky(a: &[C], n: usize, l: &mut [C]) -> bool {
    let max_diag = (0..n).map(|i| a[i * n + i].re).fold(0.0f64, f64::max);
    // A pivot this small relative to the largest diagonal entry means rank loss.
    let tiny = max_diag * 1e-15;
    // Written so that NaN also fails the test.
    if max_diag.is_nan() || max_diag <= 0.0 {
        return false;
    }
    l[..n * n].fill(C::new(0.0, 0.0));
    for j in 0..n {
        let mut d = a[j * n + j].re;
        for k in 0..j {
            d -= l[j * n + k].norm_sqr();
        }
        if d.is_nan() || d <= tiny {
            return false;
        }
        let ljj = d.sqrt();
        l[j * n + j] = C::new(ljj, 0.0);
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= l[i * n + k] * l[j * n + k].conj();
            }
            l[i * n + j] = s / ljj;
        }
    }
    true
}

/// Computes `a⁻¹ = L⁻ᴴ L⁻¹` from the Cholesky factor `l`, using `x` as scratch for `L⁻¹`.
pub(crate) fn cholesky_inverse(l: &[C], n: usize, x: &mut [C], inv: &mut [C]) {
    x[..n * n].fill(C::new(0.0, 0.0));
    for j in 0..n {
        x[j * n + j] = C::new(1.0 / l[j * n + j].re, 0.0);
        for i in j + 1..n {
            let mut s = C::new(0.0, 0.0);
            for k in j..i {
                s += l[i * n + k] * x[k * n + j];
            }
            x[i * n + j] = -s / l[i * n + i].re;
        }
    }
    // The inverse is Hermitian: compute the upper triangle and mirror it.
    for i in 0..n {
        for j in i..n {
            let mut s = C::new(0.0, 0.0);
            for k in j..n {
                s += x[k * n + i].conj() * x[k * n + j];
            }
            inv[i * n + j] = s;
            inv[j * n + i] = s.conj();
        }
    }
}

/// The diagonal of `a⁻¹` for the Hermitian positive-definite `a` (n×n, row-major; only its
/// diagonal and lower triangle are read) into `diag`, the Gram-only path's fused form of
/// [`cholesky`] and [`cholesky_inverse`]: row i of the factor L (into `l`), then row i of
/// `X = L⁻¹` (into `x`), `X_i = (e_i − Σ_{k<i} L_ik X_k) / L_ii`, and `[a⁻¹]_jj = Σ_i |X_ij|²`,
/// every inner loop over a contiguous row, dividing by the pivots through their reciprocals
/// (`rinv`). About half the work of the two, and the same rank test: `false` when a pivot is
/// not safely positive; `l` then holds no factor.
pub(crate) fn cholesky_inverse_diag(
    a: &[C],
    n: usize,
    l: &mut [C],
    x: &mut [C],
    rinv: &mut [f64],
    diag: &mut [f64],
) -> bool {
    // The sizes of a few users get their own copy of the body, n a constant there, so that
    // its short loops unroll (the loop overhead otherwise costs as much as the arithmetic).
    match n {
        1 => inverse_diag_body(a, 1, l, x, rinv, diag),
        2 => inverse_diag_body(a, 2, l, x, rinv, diag),
        3 => inverse_diag_body(a, 3, l, x, rinv, diag),
        4 => inverse_diag_body(a, 4, l, x, rinv, diag),
        5 => inverse_diag_body(a, 5, l, x, rinv, diag),
        6 => inverse_diag_body(a, 6, l, x, rinv, diag),
        7 => inverse_diag_body(a, 7, l, x, rinv, diag),
        8 => inverse_diag_body(a, 8, l, x, rinv, diag),
        _ => inverse_diag_body(a, n, l, x, rinv, diag),
    }
}

#[inline(always)]
fn inverse_diag_body(a: &[C], n: usize, l: &mut [C], x: &mut [C], rinv: &mut [f64], diag: &mut [f64]) -> bool {
    let (a, l, x, rinv, diag) = (
        &a[..n * n],
        &mut l[..n * n],
        &mut x[..n * n],
        &mut rinv[..n],
        &mut diag[..n],
    );
    let max_diag = (0..n).map(|i| a[i * n + i].re).fold(0.0f64, f64::max);
    let tiny = max_diag * 1e-15; // as in `cholesky`
    if max_diag.is_nan() || max_diag <= 0.0 {
        return false;
    }
    diag.fill(0.0);
    for i in 0..n {
        let (prev, rest) = l.split_at_mut(i * n);
        let row = &mut rest[..n];
        for j in 0..i {
            let mut s = a[i * n + j];
            for (p, q) in row[..j].iter().zip(&prev[j * n..j * n + j]) {
                s -= p * q.conj();
            }
            row[j] = s * rinv[j];
        }
        let mut d = a[i * n + i].re;
        for z in &row[..i] {
            d -= z.norm_sqr();
        }
        if d.is_nan() || d <= tiny {
            return false;
        }
        let lii = d.sqrt();
        row[i] = C::new(lii, 0.0);
        row[i + 1..].fill(C::new(0.0, 0.0));
        rinv[i] = 1.0 / lii;
        let (done, xrest) = x.split_at_mut(i * n);
        let xr = &mut xrest[..n];
        xr.fill(C::new(0.0, 0.0));
        for (k, lik) in row[..i].iter().enumerate() {
            for (r, xk) in xr[..=k].iter_mut().zip(&done[k * n..k * n + k + 1]) {
                *r -= lik * xk;
            }
        }
        xr[i] = C::new(1.0, 0.0);
        for (r, dd) in xr[..=i].iter_mut().zip(diag.iter_mut()) {
            *r *= rinv[i];
            *dd += r.norm_sqr();
        }
    }
    true
}

/// Two lanes of f64, one per matrix of [`cholesky_inverse_diag2`].
pub(crate) type Lanes = [f64; 2];

/// The buffers of [`cholesky_inverse_diag2`], lane by lane: the real and imaginary parts of
/// L (`lr`, `li`) and of L⁻¹ (`xr`, `xi`), n×n each; the pivots' reciprocals; and the
/// inverse's diagonal, the result.
#[derive(Debug, Clone, Default)]
pub(crate) struct LaneScratch {
    lr: Vec<Lanes>,
    li: Vec<Lanes>,
    xr: Vec<Lanes>,
    xi: Vec<Lanes>,
    rinv: Vec<Lanes>,
    pub(crate) diag: Vec<Lanes>,
}

/// [`cholesky_inverse_diag`] of two n×n matrices at once, in lockstep: the real and
/// imaginary parts of both factors kept apart, lane by lane, so that every operation works on
/// both matrices (one SIMD instruction for two) and their dependent chains overlap. Leaves
/// the inverses' diagonals in `w.diag`; whether each lane's factorization succeeded, under
/// the same pivot test (a failed lane's diagonal is garbage). Allocates only when n grows.
pub(crate) fn cholesky_inverse_diag2(a: [&[C]; 2], n: usize, w: &mut LaneScratch) -> [bool; 2] {
    for buf in [&mut w.lr, &mut w.li, &mut w.xr, &mut w.xi] {
        buf.resize(n * n, [0.0; 2]);
    }
    w.rinv.resize(n, [0.0; 2]);
    w.diag.resize(n, [0.0; 2]);
    match n {
        1 => inverse_diag2_body(a, 1, w),
        2 => inverse_diag2_body(a, 2, w),
        3 => inverse_diag2_body(a, 3, w),
        4 => inverse_diag2_body(a, 4, w),
        5 => inverse_diag2_body(a, 5, w),
        6 => inverse_diag2_body(a, 6, w),
        7 => inverse_diag2_body(a, 7, w),
        8 => inverse_diag2_body(a, 8, w),
        _ => inverse_diag2_body(a, n, w),
    }
}

#[inline(always)]
fn inverse_diag2_body(a: [&[C]; 2], n: usize, w: &mut LaneScratch) -> [bool; 2] {
    let (a0, a1) = (&a[0][..n * n], &a[1][..n * n]);
    let (lr, li, xr, xi) = (
        &mut w.lr[..n * n],
        &mut w.li[..n * n],
        &mut w.xr[..n * n],
        &mut w.xi[..n * n],
    );
    let (rinv, diag) = (&mut w.rinv[..n], &mut w.diag[..n]);
    let mut ok = [true; 2];
    let mut tiny = [0.0; 2];
    for (l, a) in [a0, a1].into_iter().enumerate() {
        let max_diag = (0..n).map(|i| a[i * n + i].re).fold(0.0f64, f64::max);
        tiny[l] = max_diag * 1e-15; // as in `cholesky`
        ok[l] = max_diag > 0.0; // false for NaN too
    }
    if ok == [false, false] {
        return ok;
    }
    diag.fill([0.0; 2]);
    for i in 0..n {
        for j in 0..i {
            let (mut sr, mut si) = (
                [a0[i * n + j].re, a1[i * n + j].re],
                [a0[i * n + j].im, a1[i * n + j].im],
            );
            for k in 0..j {
                let (pr, pi, qr, qi) = (lr[i * n + k], li[i * n + k], lr[j * n + k], li[j * n + k]);
                for l in 0..2 {
                    // s −= p conj(q)
                    sr[l] -= pr[l] * qr[l] + pi[l] * qi[l];
                    si[l] -= pi[l] * qr[l] - pr[l] * qi[l];
                }
            }
            for l in 0..2 {
                lr[i * n + j][l] = sr[l] * rinv[j][l];
                li[i * n + j][l] = si[l] * rinv[j][l];
            }
        }
        let mut d = [a0[i * n + i].re, a1[i * n + i].re];
        for k in 0..i {
            let (pr, pi) = (lr[i * n + k], li[i * n + k]);
            for l in 0..2 {
                d[l] -= pr[l] * pr[l] + pi[l] * pi[l];
            }
        }
        for l in 0..2 {
            if d[l].is_nan() || d[l] <= tiny[l] {
                ok[l] = false; // carry on with a harmless pivot; the lane's result is dropped
                d[l] = 1.0;
            }
            let lii = d[l].sqrt();
            lr[i * n + i][l] = lii;
            li[i * n + i][l] = 0.0;
            rinv[i][l] = 1.0 / lii;
        }
        if ok == [false, false] {
            return ok;
        }
        // Row i of X = L⁻¹: X_i = (e_i − Σ_{k<i} L_ik X_k) / L_ii.
        xr[i * n..i * n + i + 1].fill([0.0; 2]);
        xi[i * n..i * n + i + 1].fill([0.0; 2]);
        for k in 0..i {
            let (pr, pi) = (lr[i * n + k], li[i * n + k]);
            for c in 0..=k {
                let (yr, yi) = (xr[k * n + c], xi[k * n + c]);
                for l in 0..2 {
                    xr[i * n + c][l] -= pr[l] * yr[l] - pi[l] * yi[l];
                    xi[i * n + c][l] -= pr[l] * yi[l] + pi[l] * yr[l];
                }
            }
        }
        xr[i * n + i] = [1.0; 2];
        for c in 0..=i {
            for l in 0..2 {
                xr[i * n + c][l] *= rinv[i][l];
                xi[i * n + c][l] *= rinv[i][l];
                diag[c][l] += xr[i * n + c][l] * xr[i * n + c][l] + xi[i * n + c][l] * xi[i * n + c][l];
            }
        }
    }
    ok
}

/// The matrix 1-norm (largest column sum of moduli) of an n×n row-major matrix.
pub(crate) fn norm1(a: &[C], n: usize) -> f64 {
    // |z| as sqrt(re² + im²): `Complex::norm` calls `hypot`, several times slower, and the
    // entries here (Gram matrices and their inverses) neither overflow nor underflow in f64.
    (0..n)
        .map(|j| (0..n).map(|i| a[i * n + j].norm_sqr().sqrt()).sum::<f64>())
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn inverse_of_known_matrix() {
        // A = [[4, 1+i], [1-i, 3]] is Hermitian positive definite, det = 12 - 2 = 10.
        let a = [C::new(4.0, 0.0), C::new(1.0, 1.0), C::new(1.0, -1.0), C::new(3.0, 0.0)];
        let mut l = [C::default(); 4];
        let mut x = [C::default(); 4];
        let mut inv = [C::default(); 4];
        assert!(cholesky(&a, 2, &mut l));
        cholesky_inverse(&l, 2, &mut x, &mut inv);
        let expected = [
            C::new(0.3, 0.0),
            C::new(-0.1, -0.1),
            C::new(-0.1, 0.1),
            C::new(0.4, 0.0),
        ];
        for (g, e) in inv.iter().zip(expected) {
            assert_relative_eq!(g.re, e.re, epsilon = 1e-14);
            assert_relative_eq!(g.im, e.im, epsilon = 1e-14);
        }
        assert_relative_eq!(norm1(&a, 2), 4.0 + 2f64.sqrt());
    }

    #[test]
    fn inverse_diagonal_equals_the_inverse_s() {
        // A = B Bᴴ + I for a fixed complex B, 5×5.
        let n = 5;
        let b: Vec<C> = (0..n * n)
            .map(|i| {
                C::new(
                    ((i * 7 + 3) % 11) as f64 / 5.0 - 1.0,
                    ((i * 5 + 1) % 13) as f64 / 6.0 - 1.0,
                )
            })
            .collect();
        let mut a = vec![C::default(); n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = (0..n).map(|k| b[i * n + k] * b[j * n + k].conj()).sum::<C>()
                    + if i == j { C::new(1.0, 0.0) } else { C::default() };
            }
        }
        let (mut l, mut x, mut inv) = (
            vec![C::default(); n * n],
            vec![C::default(); n * n],
            vec![C::default(); n * n],
        );
        assert!(cholesky(&a, n, &mut l));
        cholesky_inverse(&l, n, &mut x, &mut inv);
        let (mut l2, mut rinv, mut diag) = (vec![C::default(); n * n], vec![0.0; n], vec![0.0; n]);
        assert!(cholesky_inverse_diag(&a, n, &mut l2, &mut x, &mut rinv, &mut diag));
        for i in 0..n {
            assert_relative_eq!(diag[i], inv[i * n + i].re, max_relative = 1e-13);
        }
        for (p, q) in l.iter().zip(&l2) {
            assert!((p - q).norm() <= 1e-14 * l[0].norm(), "the same factor");
        }
        // And A A⁻¹ = I.
        for i in 0..n {
            for j in 0..n {
                let e: C = (0..n).map(|k| a[i * n + k] * inv[k * n + j]).sum();
                assert!((e - if i == j { C::new(1.0, 0.0) } else { C::default() }).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn singular_is_detected() {
        let a = [C::new(1.0, 0.0), C::new(1.0, 0.0), C::new(1.0, 0.0), C::new(1.0, 0.0)];
        let mut l = [C::default(); 4];
        assert!(!cholesky(&a, 2, &mut l));
        assert!(!cholesky(&[C::default(); 4], 2, &mut l));
        let (mut x, mut r, mut d) = ([C::default(); 4], [0.0; 2], [0.0; 2]);
        assert!(!cholesky_inverse_diag(&a, 2, &mut l, &mut x, &mut r, &mut d));
    }
}
