//! Small dense kernels on column-major slices, written so that the compiler vectorises their inner loops
//! (AXPY form: a column of the output is updated by a column of the left factor).
//!
//! The solvers' matrices are a dozen rows at most; a generic BLAS call costs more than the arithmetic.
//! Sums run in a fixed order, so results are deterministic.
//!
//! The matrix products skip the zero entries of their right factor: the dynamics Jacobians of mechanical
//! systems are mostly zeros (`Fx = I + dt A` with a sparse `A`; the paper's quadrotor has 33 nonzeros in its
//! 144 entries of `Fx` and 20 in the 48 of `Fu`), and the feedback gain of a clamped control is a zero row.
//! Skipping `c += a * 0` changes nothing when `a` is finite; when the left factor holds an infinity or a
//! NaN the products run dense, so that `inf * 0` gives NaN as in a dense product (Eigen's, Crocoddyl's)
//! and a diverging solve fails where Crocoddyl's fails.
//!
//! The kernels are `#[inline(always)]`: the backward and forward passes that call them are compiled twice,
//! once for AVX2 and once portably, and choose at run time (see [`crate::simd`]).

/// `c = a b` (`beta_one == false`) or `c += a b` (`beta_one == true`); `a` is `m x k`, `b` is `k x n`,
/// `c` is `m x n`, all column-major.
#[inline(always)]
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
    gemm_rows(m, k, n, a, b, c, true);
}

/// `c -= a b` with the shapes of [`gemm_nn`].
#[inline(always)]
pub(crate) fn gemm_nn_sub(m: usize, k: usize, n: usize, a: &[f64], b: &[f64], c: &mut [f64]) {
    gemm_rows(m, k, n, a, b, c, false);
}

/// Row counts with a register-blocked kernel (the paper's systems: 4 and 12 states, 1 and 4 controls);
/// other sizes take the generic loop. Every kernel sums in the same order, so results do not depend on
/// which one runs.
#[inline(always)]
fn gemm_rows(m: usize, k: usize, n: usize, a: &[f64], b: &[f64], c: &mut [f64], add: bool) {
    if m == 0 || k == 0 || n == 0 {
        return;
    }
    let skip = all_below(&a[..m * k], f64::INFINITY);
    match (m, add, skip) {
        (4, true, true) => gemm_fixed::<4, true, true>(k, n, a, b, c),
        (4, false, true) => gemm_fixed::<4, false, true>(k, n, a, b, c),
        (12, true, true) => gemm_fixed::<12, true, true>(k, n, a, b, c),
        (12, false, true) => gemm_fixed::<12, false, true>(k, n, a, b, c),
        (4, true, false) => gemm_fixed::<4, true, false>(k, n, a, b, c),
        (4, false, false) => gemm_fixed::<4, false, false>(k, n, a, b, c),
        (12, true, false) => gemm_fixed::<12, true, false>(k, n, a, b, c),
        (12, false, false) => gemm_fixed::<12, false, false>(k, n, a, b, c),
        (_, true, _) => gemm_generic::<true>(m, k, n, a, b, c, skip),
        (_, false, _) => gemm_generic::<false>(m, k, n, a, b, c, skip),
    }
}

/// `c += a b` (`ADD`) or `c -= a b`, skipping zero entries of `b` when `SKIP`.
#[inline(always)]
fn gemm_fixed<const M: usize, const ADD: bool, const SKIP: bool>(
    k: usize,
    n: usize,
    a: &[f64],
    b: &[f64],
    c: &mut [f64],
) {
    for (cj, bj) in c.chunks_exact_mut(M).take(n).zip(b.chunks_exact(k)) {
        let mut acc = [0.0; M];
        acc.copy_from_slice(cj);
        for (al, &s) in a.chunks_exact(M).zip(bj) {
            if SKIP && s == 0.0 {
                continue;
            }
            for i in 0..M {
                if ADD {
                    acc[i] += al[i] * s;
                } else {
                    acc[i] -= al[i] * s;
                }
            }
        }
        cj.copy_from_slice(&acc);
    }
}

#[inline(always)]
fn gemm_generic<const ADD: bool>(
    m: usize,
    k: usize,
    n: usize,
    a: &[f64],
    b: &[f64],
    c: &mut [f64],
    skip: bool,
) {
    for (cj, bj) in c.chunks_exact_mut(m).take(n).zip(b.chunks_exact(k)) {
        for (al, &s) in a.chunks_exact(m).zip(bj) {
            if skip && s == 0.0 {
                continue;
            }
            for (ci, &ai) in cj.iter_mut().zip(al) {
                if ADD {
                    *ci += ai * s;
                } else {
                    *ci -= ai * s;
                }
            }
        }
    }
}

/// Whether every entry's magnitude is below `limit` (false for NaN); branch-free so it vectorises.
#[inline(always)]
pub(crate) fn all_below(v: &[f64], limit: f64) -> bool {
    v.iter().fold(true, |ok, x| ok & (x.abs() < limit))
}

/// `y += a x`; `a` is `m x n` column-major.
#[inline(always)]
pub(crate) fn gemv_n(m: usize, a: &[f64], x: &[f64], y: &mut [f64]) {
    if m == 0 {
        return;
    }
    let y = &mut y[..m];
    for (al, &s) in a.chunks_exact(m).zip(x) {
        for (yi, &ai) in y.iter_mut().zip(al) {
            *yi += ai * s;
        }
    }
}

/// `y -= a x`; `a` is `m x n` column-major.
#[inline(always)]
pub(crate) fn gemv_n_sub(m: usize, a: &[f64], x: &[f64], y: &mut [f64]) {
    if m == 0 {
        return;
    }
    let y = &mut y[..m];
    for (al, &s) in a.chunks_exact(m).zip(x) {
        for (yi, &ai) in y.iter_mut().zip(al) {
            *yi -= ai * s;
        }
    }
}

/// `y += a^T x`; `a` is `m x n` column-major (`y` has `n` entries, `x` has `m`). Each entry accumulates
/// in index order, as [`gemv_n`] on the transposed matrix does.
#[inline(always)]
pub(crate) fn gemv_t(m: usize, a: &[f64], x: &[f64], y: &mut [f64]) {
    if m == 0 {
        return;
    }
    let x = &x[..m];
    for (yi, al) in y.iter_mut().zip(a.chunks_exact(m)) {
        let mut s = *yi;
        for (&ai, &xi) in al.iter().zip(x) {
            s += ai * xi;
        }
        *yi = s;
    }
}

/// `out = a^T`; `a` is `m x n` column-major, `out` is `n x m`.
#[inline(always)]
pub(crate) fn transpose(m: usize, n: usize, a: &[f64], out: &mut [f64]) {
    if m == 0 || n == 0 {
        return;
    }
    // Column i of `out` is row i of `a`.
    for (i, out_col) in out.chunks_exact_mut(n).take(m).enumerate() {
        for (o, a_col) in out_col.iter_mut().zip(a.chunks_exact(m)) {
            *o = a_col[i];
        }
    }
}

/// Dot product in index order.
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn kernels_match_nalgebra() {
        let b = DMatrix::from_fn(3, 4, |i, j| (i * j) as f64 - 0.5);
        let mut sparse_b = b.clone();
        sparse_b[(1, 2)] = 0.0;
        sparse_b[(0, 0)] = 0.0;
        for m in [4, 5, 12] {
            let a = DMatrix::from_fn(m, 3, |i, j| (i as f64 + 1.0) * 0.3 - j as f64);
            for b in [&b, &sparse_b] {
                let mut c = DMatrix::from_element(m, 4, 1.0);
                gemm_nn(m, 3, 4, a.as_slice(), b.as_slice(), c.as_mut_slice(), true);
                let expected = DMatrix::from_element(m, 4, 1.0) + &a * b;
                assert!((&c - expected).amax() < 1e-12);
                gemm_nn_sub(m, 3, 4, a.as_slice(), b.as_slice(), c.as_mut_slice());
                assert!((c - DMatrix::from_element(m, 4, 1.0)).amax() < 1e-12);
            }
            let mut t = DMatrix::zeros(3, m);
            transpose(m, 3, a.as_slice(), t.as_mut_slice());
            assert_eq!(t, a.transpose());
            let x = [1.0, -2.0, 0.5];
            let mut y = vec![0.0; m];
            gemv_n(m, a.as_slice(), &x, &mut y);
            let e = &a * nalgebra::DVector::from_row_slice(&x);
            assert!(y.iter().zip(e.iter()).all(|(p, q)| (p - q).abs() < 1e-12));
            let z: Vec<f64> = (0..m).map(|i| i as f64 - 1.5).collect();
            let mut yt = [0.25; 3];
            gemv_t(m, a.as_slice(), &z, &mut yt);
            let et = a.transpose() * nalgebra::DVector::from_row_slice(&z);
            assert!(
                yt.iter()
                    .zip(et.iter())
                    .all(|(p, q)| (p - 0.25 - q).abs() < 1e-12)
            );
        }
        assert!(all_below(&[1.0, -2.0], 3.0));
        assert!(!all_below(&[1.0, f64::NAN], 3.0));
        assert!(!all_below(&[1.0, -1e31], 1e30));
    }
}
