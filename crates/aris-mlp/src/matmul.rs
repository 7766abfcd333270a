//! The one matrix product of the fused update: `C = A·B`, then an optional bias and ReLU, for
//! the small products of a network layer (depth and width ≤ a few hundred, all in L1 or L2).
//!
//! Every element of C is summed in the order p = 0, 1, …, k−1 by fused multiply-adds, starting
//! from 0: `c = fma(a(i,p), b(p,j), c)`. The AVX2 kernel vectorizes over the columns j (eight
//! independent sums a register) and never reorders a sum, and the portable kernel does the same
//! sums one at a time with [`f32::mul_add`], so both compute the same bits, on every machine:
//! the fused path's training runs do not depend on the CPU's vector width (unlike gemm's, see
//! aris-rl's `kernels` module).
//!
//! A is read through strides (`a[i·ars + p·acs]`, one broadcast per element), so Xᵀ costs
//! nothing; B is row-major (`b[p·ldb + j]`, contiguous in j), as are C and the bias.

/// What is done to a sum before it is stored.
#[derive(Clone, Copy, Debug)]
pub enum Epilogue<'a> {
    /// `c = Σ`.
    Store,
    /// `c = Σ + bias[j]`.
    Bias(&'a [f32]),
    /// `c = max(Σ + bias[j], 0)`.
    BiasRelu(&'a [f32]),
}

/// The operand A of [`matmul`]: element (i, p) at `data[i·rs + p·cs]`.
#[derive(Clone, Copy, Debug)]
pub struct Strided<'a> {
    /// The values.
    pub data: &'a [f32],
    /// The stride between rows.
    pub rs: usize,
    /// The stride between columns.
    pub cs: usize,
}

impl<'a> Strided<'a> {
    /// A row-major `rows × cols` matrix.
    pub fn rows(data: &'a [f32], cols: usize) -> Self {
        Self { data, rs: cols, cs: 1 }
    }

    /// The transpose of a row-major matrix with `cols` columns: element (i, p) is `data[p·cols + i]`.
    pub fn transposed(data: &'a [f32], cols: usize) -> Self {
        Self { data, rs: 1, cs: cols }
    }
}

/// One product `C = epilogue(A·B)`: its shape (A is m × k, B k × n, C m × n), its operands
/// and the leading dimensions of B and C (their row lengths in memory, at least n).
#[derive(Clone, Copy, Debug)]
pub struct Product<'a> {
    /// Rows of A and C.
    pub m: usize,
    /// Columns of B and C.
    pub n: usize,
    /// Columns of A, rows of B: the length of each sum.
    pub k: usize,
    /// A, through its strides.
    pub a: Strided<'a>,
    /// B, row-major: `b[p·ldb + j]`.
    pub b: &'a [f32],
    /// B's leading dimension.
    pub ldb: usize,
    /// C's leading dimension: [`matmul`] writes `c[i·ldc + j]`.
    pub ldc: usize,
    /// What is done to each sum before it is stored.
    pub epilogue: Epilogue<'a>,
}

impl<'a> Product<'a> {
    /// `A·B` with A `[m, k]` and B and C dense (`ldb = ldc = n`), `[m, n, k] = shape`.
    pub fn dense(shape: [usize; 3], a: Strided<'a>, b: &'a [f32], epilogue: Epilogue<'a>) -> Self {
        let [m, n, k] = shape;
        Self {
            m,
            n,
            k,
            a,
            b,
            ldb: n,
            ldc: n,
            epilogue,
        }
    }
}

/// `c[i·ldc + j] = epilogue(Σ_p a(i,p) · b[p·ldb + j])` for i < m, j < n, p < k (see the module
/// docs for the order of the sums). Panics if a slice is too short for its shape.
pub fn matmul(op: Product<'_>, c: &mut [f32]) {
    let Product { m, n, k, a, b, .. } = op;
    let (ldb, ldc) = (op.ldb, op.ldc);
    if m == 0 || n == 0 {
        return;
    }
    assert!(ldb >= n && ldc >= n, "leading dimensions below the width");
    if k > 0 {
        assert!(a.data.len() > (m - 1) * a.rs + (k - 1) * a.cs, "A too short");
        assert!(b.len() >= (k - 1) * ldb + n, "B too short");
    }
    assert!(c.len() >= (m - 1) * ldc + n, "C too short");
    if let Epilogue::Bias(bias) | Epilogue::BiasRelu(bias) = op.epilogue {
        assert!(bias.len() >= n, "bias too short");
    }
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") && std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has the features the kernel is compiled for, and every index the
        // kernel forms is within the lengths checked above (`rows` and `block` stay inside
        // i < m, j < n, p < k, and a masked block touches only its first `last` lanes).
        #[allow(unsafe_code)]
        unsafe {
            avx2::matmul(op, c)
        };
        return;
    }
    matmul_portable(op, c);
}

/// The portable kernel: the same sums as the AVX2 one, one at a time.
pub fn matmul_portable(op: Product<'_>, c: &mut [f32]) {
    let Product { a, b, ldb, ldc, .. } = op;
    for i in 0..op.m {
        for j in 0..op.n {
            let mut s = 0.0f32;
            for p in 0..op.k {
                s = a.data[i * a.rs + p * a.cs].mul_add(b[p * ldb + j], s);
            }
            c[i * ldc + j] = match op.epilogue {
                Epilogue::Store => s,
                Epilogue::Bias(bias) => s + bias[j],
                Epilogue::BiasRelu(bias) => relu(s + bias[j]),
            };
        }
    }
}

/// `max(x, 0)` as the AVX2 kernel takes it (`maxps(x, 0)`: 0 for NaN and for −0).
#[inline(always)]
fn relu(x: f32) -> f32 {
    if x > 0.0 { x } else { 0.0 }
}

/// The AVX2 + FMA kernel: the one place of the workspace's numerics with `unsafe` (the
/// intrinsics and unchecked pointer reads), behind the bounds [`matmul`] checks.
#[cfg(target_arch = "x86_64")]
#[allow(unsafe_code)]
mod avx2 {
    use super::{Epilogue, Product};
    use std::arch::x86_64::*;

    /// Blocks of 6 rows × 16 columns (twelve accumulators), then 4 and 1 rows and narrower
    /// blocks at the edges;
    /// a last block of fewer than 8 columns is masked.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn matmul(op: Product<'_>, c: &mut [f32]) {
        let m = op.m;
        let mut i = 0;
        while i + 6 <= m {
            unsafe { rows::<6>(op, i, c) };
            i += 6;
        }
        while i + 4 <= m {
            unsafe { rows::<4>(op, i, c) };
            i += 4;
        }
        while i < m {
            unsafe { rows::<1>(op, i, c) };
            i += 1;
        }
    }

    /// R rows of C from row i, across every column.
    #[inline(always)]
    unsafe fn rows<const R: usize>(op: Product<'_>, i: usize, c: &mut [f32]) {
        let mut j = 0;
        while j + 16 <= op.n {
            unsafe { block::<R, 2>(op, i, j, 8, c) };
            j += 16;
        }
        while j + 8 <= op.n {
            unsafe { block::<R, 1>(op, i, j, 8, c) };
            j += 8;
        }
        if j < op.n {
            unsafe { block::<R, 1>(op, i, j, op.n - j, c) };
        }
    }

    /// The mask of the first `lanes` of eight lanes.
    #[inline(always)]
    unsafe fn mask(lanes: usize) -> __m256i {
        let l = lanes as i32;
        unsafe {
            _mm256_setr_epi32(
                -((l > 0) as i32),
                -((l > 1) as i32),
                -((l > 2) as i32),
                -((l > 3) as i32),
                -((l > 4) as i32),
                -((l > 5) as i32),
                -((l > 6) as i32),
                -((l > 7) as i32),
            )
        }
    }

    /// R rows × V vectors of C at (i, j); with `last < 8` (V = 1) only the first `last`
    /// columns are read and written.
    #[inline(always)]
    unsafe fn block<const R: usize, const V: usize>(op: Product<'_>, i: usize, j: usize, last: usize, c: &mut [f32]) {
        let Product {
            k,
            a,
            b,
            ldb,
            ldc,
            epilogue,
            ..
        } = op;
        unsafe {
            let full = last == 8;
            let lanes = mask(last);
            let mut acc = [[_mm256_setzero_ps(); V]; R];
            let (ap, bp) = (a.data.as_ptr(), b.as_ptr());
            for p in 0..k {
                let row = bp.add(p * ldb + j);
                let mut bv = [_mm256_setzero_ps(); V];
                for (v, x) in bv.iter_mut().enumerate() {
                    *x = if full {
                        _mm256_loadu_ps(row.add(8 * v))
                    } else {
                        _mm256_maskload_ps(row, lanes)
                    };
                }
                for (r, acc) in acc.iter_mut().enumerate() {
                    let av = _mm256_broadcast_ss(&*ap.add((i + r) * a.rs + p * a.cs));
                    for v in 0..V {
                        acc[v] = _mm256_fmadd_ps(av, bv[v], acc[v]);
                    }
                }
            }
            let cp = c.as_mut_ptr();
            for (r, acc) in acc.iter().enumerate() {
                for (v, &s) in acc.iter().enumerate() {
                    let at = j + 8 * v;
                    let load_bias = |bias: &[f32]| {
                        if full {
                            _mm256_loadu_ps(bias.as_ptr().add(at))
                        } else {
                            _mm256_maskload_ps(bias.as_ptr().add(at), lanes)
                        }
                    };
                    let out = match epilogue {
                        Epilogue::Store => s,
                        Epilogue::Bias(bias) => _mm256_add_ps(s, load_bias(bias)),
                        Epilogue::BiasRelu(bias) => {
                            _mm256_max_ps(_mm256_add_ps(s, load_bias(bias)), _mm256_setzero_ps())
                        }
                    };
                    let dst = cp.add((i + r) * ldc + at);
                    if full {
                        _mm256_storeu_ps(dst, out);
                    } else {
                        _mm256_maskstore_ps(dst, lanes, out);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(n: usize, shift: f32) -> Vec<f32> {
        (0..n)
            .map(|i| ((i as f32 * 0.618 + shift).sin() * 1.7).round_ties_even() * 0.25 + (i as f32 * 0.37).cos())
            .collect()
    }

    /// The AVX2 kernel and the portable one compute the same bits, for every edge case of the
    /// blocking (rows mod 4, columns mod 16 and mod 8, masked tails, strided A) and every
    /// epilogue; and both agree with an f64 reference to rounding.
    #[test]
    fn the_kernels_agree_bit_for_bit() {
        for (m, n, k) in [
            (1, 1, 1),
            (3, 5, 7),
            (4, 16, 3),
            (5, 24, 14),
            (7, 33, 64),
            (64, 64, 64),
            (14, 64, 64),
            (64, 6, 64),
            (64, 1, 64),
            (2, 9, 0),
        ] {
            for transposed in [false, true] {
                let a_data = values(m * k.max(1), 0.3);
                let a = if transposed {
                    Strided::transposed(&a_data, m)
                } else {
                    Strided::rows(&a_data, k.max(1))
                };
                let (ldb, ldc) = (n + 3, n + 1);
                let b = values(k.max(1) * ldb, 1.1);
                let bias = values(n, 2.0);
                for epilogue in [Epilogue::Store, Epilogue::Bias(&bias), Epilogue::BiasRelu(&bias)] {
                    let mut fast = vec![f32::NAN; m * ldc];
                    let mut slow = fast.clone();
                    let op = Product {
                        ldb,
                        ldc,
                        ..Product::dense([m, n, k], a, &b, epilogue)
                    };
                    matmul(op, &mut fast);
                    matmul_portable(op, &mut slow);
                    for i in 0..m {
                        for j in 0..n {
                            let (x, y) = (fast[i * ldc + j], slow[i * ldc + j]);
                            assert_eq!(x.to_bits(), y.to_bits(), "({m},{n},{k}) at ({i},{j}) {epilogue:?}");
                            let mut s = 0.0f64;
                            for p in 0..k {
                                s += a.data[i * a.rs + p * a.cs] as f64 * b[p * ldb + j] as f64;
                            }
                            let want = match epilogue {
                                Epilogue::Store => s,
                                Epilogue::Bias(bb) => s + bb[j] as f64,
                                Epilogue::BiasRelu(bb) => (s + bb[j] as f64).max(0.0),
                            };
                            assert!(
                                (x as f64 - want).abs() <= 1e-5 * (1.0 + want.abs()) * (k as f64).max(1.0),
                                "{x} vs {want}"
                            );
                        }
                        // The padding between rows is never written.
                        for j in n..ldc {
                            if i * ldc + j < fast.len() {
                                assert!(fast[i * ldc + j].is_nan());
                            }
                        }
                    }
                }
            }
        }
    }
}
