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
    fn singular_is_detected() {
        let a = [C::new(1.0, 0.0), C::new(1.0, 0.0), C::new(1.0, 0.0), C::new(1.0, 0.0)];
        let mut l = [C::default(); 4];
        assert!(!cholesky(&a, 2, &mut l));
        assert!(!cholesky(&[C::default(); 4], 2, &mut l));
    }
}
