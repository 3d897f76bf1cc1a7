//! Small dense kernels on column-major slices, written so that the compiler vectorises their inner loops
//! (AXPY form: a column of the output is updated by a column of the left factor).
//!
//! The solvers' matrices are a dozen rows at most; a generic BLAS call costs more than the arithmetic.
//! Sums run in a fixed order, so results are deterministic.

/// `c = a b` (`beta_one == false`) or `c += a b` (`beta_one == true`); `a` is `m x k`, `b` is `k x n`,
/// `c` is `m x n`, all column-major.
#[inline]
pub(crate) fn gemm_nn(
    m: usize,
    k: usize,
    n: usize,
    a: &[f64],
    b: &[f64],
    c: &mut [f64],
    beta_one: bool,
) {
    if !beta_one {
        c[..m * n].fill(0.0);
    }
    gemm_dispatch(m, k, n, a, b, c, 1.0);
}

/// `c -= a b` with the shapes of [`gemm_nn`].
#[inline]
pub(crate) fn gemm_nn_sub(m: usize, k: usize, n: usize, a: &[f64], b: &[f64], c: &mut [f64]) {
    gemm_dispatch(m, k, n, a, b, c, -1.0);
}

/// Row counts with a register-blocked kernel (the paper's systems: 4 and 12 states, 1 and 4 controls);
/// other sizes take the generic loop. Every kernel sums in the same order, so results do not depend on
/// which one runs.
///
/// On x86-64 processors with AVX2 the same kernels run compiled for AVX2 (chosen at run time). Rust never
/// fuses multiplications and additions on its own, so both builds give bit-identical results.
#[inline]
fn gemm_dispatch(m: usize, k: usize, n: usize, a: &[f64], b: &[f64], c: &mut [f64], sign: f64) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[allow(unsafe_code)]
        // SAFETY: the CPU supports AVX2 (checked on the line above), the only requirement of a
        // `#[target_feature(enable = "avx2")]` function; the function itself is safe code.
        unsafe {
            gemm_dispatch_avx2(m, k, n, a, b, c, sign);
        }
        return;
    }
    gemm_dispatch_portable(m, k, n, a, b, c, sign);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn gemm_dispatch_avx2(
    m: usize,
    k: usize,
    n: usize,
    a: &[f64],
    b: &[f64],
    c: &mut [f64],
    sign: f64,
) {
    gemm_dispatch_portable(m, k, n, a, b, c, sign);
}

#[inline(always)]
fn gemm_dispatch_portable(
    m: usize,
    k: usize,
    n: usize,
    a: &[f64],
    b: &[f64],
    c: &mut [f64],
    sign: f64,
) {
    match m {
        4 => gemm_fixed::<4>(k, n, a, b, c, sign),
        12 => gemm_fixed::<12>(k, n, a, b, c, sign),
        _ => gemm_generic(m, k, n, a, b, c, sign),
    }
}

/// `c += sign * a b` (`sign` is +1 or -1, applied exactly as an addition or a subtraction).
#[inline(always)]
fn gemm_fixed<const M: usize>(k: usize, n: usize, a: &[f64], b: &[f64], c: &mut [f64], sign: f64) {
    for (cj, bj) in c.chunks_exact_mut(M).take(n).zip(b.chunks_exact(k)) {
        let mut acc = [0.0; M];
        acc.copy_from_slice(cj);
        for (al, &s) in a.chunks_exact(M).zip(bj) {
            if sign > 0.0 {
                for i in 0..M {
                    acc[i] += al[i] * s;
                }
            } else {
                for i in 0..M {
                    acc[i] -= al[i] * s;
                }
            }
        }
        cj.copy_from_slice(&acc);
    }
}

#[inline(always)]
fn gemm_generic(m: usize, k: usize, n: usize, a: &[f64], b: &[f64], c: &mut [f64], sign: f64) {
    for (cj, bj) in c.chunks_exact_mut(m).take(n).zip(b.chunks_exact(k)) {
        for (al, &s) in a.chunks_exact(m).zip(bj) {
            if sign > 0.0 {
                for (ci, &ai) in cj.iter_mut().zip(al) {
                    *ci += ai * s;
                }
            } else {
                for (ci, &ai) in cj.iter_mut().zip(al) {
                    *ci -= ai * s;
                }
            }
        }
    }
}

/// Whether every entry's magnitude is below `limit` (false for NaN); branch-free so it vectorises.
#[inline]
pub(crate) fn all_below(v: &[f64], limit: f64) -> bool {
    v.iter().fold(true, |ok, x| ok & (x.abs() < limit))
}

/// `y += a x`; `a` is `m x n` column-major.
#[inline]
pub(crate) fn gemv_n(m: usize, a: &[f64], x: &[f64], y: &mut [f64]) {
    for (al, &s) in a.chunks_exact(m).zip(x) {
        for (yi, &ai) in y.iter_mut().zip(al) {
            *yi += ai * s;
        }
    }
}

/// `y -= a x`; `a` is `m x n` column-major.
#[inline]
pub(crate) fn gemv_n_sub(m: usize, a: &[f64], x: &[f64], y: &mut [f64]) {
    for (al, &s) in a.chunks_exact(m).zip(x) {
        for (yi, &ai) in y.iter_mut().zip(al) {
            *yi -= ai * s;
        }
    }
}

/// `out = a^T`; `a` is `m x n` column-major, `out` is `n x m`.
#[inline]
pub(crate) fn transpose(m: usize, n: usize, a: &[f64], out: &mut [f64]) {
    // Column i of `out` is row i of `a`.
    for (i, out_col) in out.chunks_exact_mut(n).take(m).enumerate() {
        for (o, a_col) in out_col.iter_mut().zip(a.chunks_exact(m)) {
            *o = a_col[i];
        }
    }
}

/// Dot product in index order.
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn kernels_match_nalgebra() {
        let a = DMatrix::from_fn(5, 3, |i, j| (i as f64 + 1.0) * 0.3 - j as f64);
        let b = DMatrix::from_fn(3, 4, |i, j| (i * j) as f64 - 0.5);
        for m in [4, 5, 12] {
            let a = DMatrix::from_fn(m, 3, |i, j| (i as f64 + 1.0) * 0.3 - j as f64);
            let mut c = DMatrix::from_element(m, 4, 1.0);
            gemm_nn(m, 3, 4, a.as_slice(), b.as_slice(), c.as_mut_slice(), true);
            let expected = DMatrix::from_element(m, 4, 1.0) + &a * &b;
            assert!((&c - expected).amax() < 1e-12);
            gemm_nn_sub(m, 3, 4, a.as_slice(), b.as_slice(), c.as_mut_slice());
            assert!((c - DMatrix::from_element(m, 4, 1.0)).amax() < 1e-12);
        }
        assert!(all_below(&[1.0, -2.0], 3.0));
        assert!(!all_below(&[1.0, f64::NAN], 3.0));
        assert!(!all_below(&[1.0, -1e31], 1e30));
        let mut t = DMatrix::zeros(3, 5);
        transpose(5, 3, a.as_slice(), t.as_mut_slice());
        assert_eq!(t, a.transpose());
        let x = [1.0, -2.0, 0.5];
        let mut y = [0.0; 5];
        gemv_n(5, a.as_slice(), &x, &mut y);
        let e = &a * nalgebra::DVector::from_row_slice(&x);
        assert!(y.iter().zip(e.iter()).all(|(p, q)| (p - q).abs() < 1e-12));
    }
}
