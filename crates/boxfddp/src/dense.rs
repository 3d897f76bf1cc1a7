//! Small dense kernels on column-major slices, written so that the compiler vectorises their inner loops
//! (AXPY form: a column of the output is updated by a column of the left factor).
//!
//! The solvers' matrices are a dozen rows at most; a generic BLAS call costs more than the arithmetic.
//! Sums run in a fixed order, so results are deterministic.
//!
//! The products with the dynamics Jacobians skip their zero entries ([`SparseCols`]): the Jacobians of
//! mechanical systems are mostly zeros (`Fx = I + dt A` with a sparse `A`; the paper's quadrotor has 33
//! nonzeros in the 144 entries of `Fx` and 20 in the 48 of `Fu`).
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
    gemm_rows::<true>(m, k, n, a, b, c);
}

/// `c -= a b` with the shapes of [`gemm_nn`].
#[inline(always)]
pub(crate) fn gemm_nn_sub(m: usize, k: usize, n: usize, a: &[f64], b: &[f64], c: &mut [f64]) {
    gemm_rows::<false>(m, k, n, a, b, c);
}

/// Whether every entry is finite.
#[inline(always)]
pub(crate) fn is_finite(v: &[f64]) -> bool {
    all_below(v, f64::INFINITY)
}

/// Row counts with a register-blocked kernel (the paper's systems: 4 and 12 states, 1 and 4 controls);
/// other sizes take the generic loop. Every kernel sums in the same order, so results do not depend on
/// which one runs.
#[inline(always)]
fn gemm_rows<const ADD: bool>(m: usize, k: usize, n: usize, a: &[f64], b: &[f64], c: &mut [f64]) {
    if m == 0 || k == 0 || n == 0 {
        return;
    }
    match m {
        4 => gemm_fixed::<4, ADD>(k, n, a, b, c),
        12 => gemm_fixed::<12, ADD>(k, n, a, b, c),
        _ => gemm_generic::<ADD>(m, k, n, a, b, c),
    }
}

/// `c += a b` (`ADD`) or `c -= a b`.
#[inline(always)]
fn gemm_fixed<const M: usize, const ADD: bool>(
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
            axpy_fixed::<M, ADD>(&mut acc, al, s);
        }
        cj.copy_from_slice(&acc);
    }
}

#[inline(always)]
fn axpy_fixed<const M: usize, const ADD: bool>(acc: &mut [f64; M], a: &[f64], s: f64) {
    let a = &a[..M];
    for i in 0..M {
        if ADD {
            acc[i] += a[i] * s;
        } else {
            acc[i] -= a[i] * s;
        }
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
) {
    for (cj, bj) in c.chunks_exact_mut(m).take(n).zip(b.chunks_exact(k)) {
        for (al, &s) in a.chunks_exact(m).zip(bj) {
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

/// The nonzero entries of a `k x n` column-major matrix, column by column in row order (compressed
/// sparse columns), rebuilt in place without allocation once sized.
#[derive(Debug, Clone)]
pub(crate) struct SparseCols {
    k: usize,
    n: usize,
    /// Column `j`'s entries are `ptr[j]..ptr[j + 1]`.
    ptr: Vec<usize>,
    idx: Vec<usize>,
    val: Vec<f64>,
}

impl SparseCols {
    /// Room for `k x n` matrices.
    pub(crate) fn new(k: usize, n: usize) -> Self {
        Self {
            k,
            n,
            ptr: vec![0; n + 1],
            idx: vec![0; k * n],
            val: vec![0.0; k * n],
        }
    }

    /// Records the nonzeros of `b` (`k x n`, the size given to [`SparseCols::new`]).
    #[inline(always)]
    pub(crate) fn build(&mut self, b: &[f64]) {
        match self.k {
            4 => self.build_fixed::<4>(b),
            12 => self.build_fixed::<12>(b),
            _ => self.build_generic(b),
        }
    }

    /// Column by column: a bit mask of the nonzero rows (compares that vectorise), then its set bits.
    #[inline(always)]
    fn build_fixed<const K: usize>(&mut self, b: &[f64]) {
        let n = self.n;
        let mut nz = 0;
        for (j, col) in b.chunks_exact(K).take(n).enumerate() {
            self.ptr[j] = nz;
            let col: &[f64; K] = col.try_into().unwrap_or(&[0.0; K]);
            let mut mask = 0u64;
            for (l, &v) in col.iter().enumerate() {
                mask |= u64::from(v != 0.0) << l;
            }
            while mask != 0 {
                let l = mask.trailing_zeros() as usize;
                self.idx[nz] = l;
                self.val[nz] = col[l % K];
                nz += 1;
                mask &= mask - 1;
            }
        }
        self.ptr[n] = nz;
    }

    /// Any size, branch-free: every entry is written at the next free slot and kept when nonzero.
    fn build_generic(&mut self, b: &[f64]) {
        let (k, n) = (self.k, self.n);
        let b = &b[..k * n];
        let (idx, val) = (&mut self.idx[..k * n], &mut self.val[..k * n]);
        let mut nz = 0;
        for j in 0..n {
            self.ptr[j] = nz;
            for l in 0..k {
                let v = b[l + j * k];
                // nz <= l + j k: in bounds.
                idx[nz] = l;
                val[nz] = v;
                nz += usize::from(v != 0.0);
            }
        }
        self.ptr[n] = nz;
    }

    /// `c += a b` (`ADD`) or `c -= a b` with `b` the matrix last given to [`SparseCols::build`] and `a`
    /// `m x k` (`a_finite`: every
    /// entry of `a` is finite). Skipping `a * 0` changes nothing for a finite `a`; for a non-finite one the
    /// product runs dense, so that `inf * 0` gives NaN as in a dense product (Eigen's, Crocoddyl's) and a
    /// diverging solve fails where Crocoddyl's fails. Each entry sums in row order either way, as
    /// [`gemm_nn`] does.
    /// `c = a b` with the shapes of [`gemm`](Self::gemm): the same sums as zeroing `c` and adding, without
    /// the separate pass over `c`.
    #[inline(always)]
    pub(crate) fn gemm_into(&self, m: usize, a: &[f64], b: &[f64], c: &mut [f64], a_finite: bool) {
        let (k, n) = (self.k, self.n);
        if m == 0 || k == 0 || n == 0 || !a_finite {
            c[..m * n].fill(0.0);
            self.gemm::<true>(m, a, b, c, a_finite);
            return;
        }
        match m {
            4 => self.gemm_fixed_from::<4, true, false>(a, c),
            12 => self.gemm_fixed_from::<12, true, false>(a, c),
            _ => {
                c[..m * n].fill(0.0);
                self.gemm::<true>(m, a, b, c, a_finite);
            }
        }
    }

    #[inline(always)]
    pub(crate) fn gemm<const ADD: bool>(
        &self,
        m: usize,
        a: &[f64],
        b: &[f64],
        c: &mut [f64],
        a_finite: bool,
    ) {
        let (k, n) = (self.k, self.n);
        if m == 0 || k == 0 || n == 0 {
            return;
        }
        if !a_finite {
            gemm_rows::<ADD>(m, k, n, a, b, c);
            return;
        }
        match m {
            4 => self.gemm_fixed::<4, ADD>(a, c),
            12 => self.gemm_fixed::<12, ADD>(a, c),
            _ => {
                for (j, cj) in c.chunks_exact_mut(m).take(n).enumerate() {
                    for p in self.ptr[j]..self.ptr[j + 1] {
                        let (al, s) = (&a[self.idx[p] * m..][..m], self.val[p]);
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
        }
    }

    #[inline(always)]
    fn gemm_fixed<const M: usize, const ADD: bool>(&self, a: &[f64], c: &mut [f64]) {
        self.gemm_fixed_from::<M, ADD, true>(a, c);
    }

    /// The fixed-size product, accumulating into `c` (`LOAD`) or into zeros (`c` overwritten).
    #[inline(always)]
    fn gemm_fixed_from<const M: usize, const ADD: bool, const LOAD: bool>(
        &self,
        a: &[f64],
        c: &mut [f64],
    ) {
        for (j, cj) in c.chunks_exact_mut(M).take(self.n).enumerate() {
            let mut acc = [0.0; M];
            if LOAD {
                acc.copy_from_slice(cj);
            }
            let (lo, hi) = (self.ptr[j], self.ptr[j + 1]);
            for (&l, &s) in self.idx[lo..hi].iter().zip(&self.val[lo..hi]) {
                axpy_fixed::<M, ADD>(&mut acc, &a[l * M..], s);
            }
            cj.copy_from_slice(&acc);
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
    gemv_rows::<true>(m, a, x, y);
}

/// `y -= a x`; `a` is `m x n` column-major.
#[inline(always)]
pub(crate) fn gemv_n_sub(m: usize, a: &[f64], x: &[f64], y: &mut [f64]) {
    gemv_rows::<false>(m, a, x, y);
}

/// Row counts with the accumulator in registers (a loop over columns that loads and stores `y` each time
/// waits on store-to-load forwarding); the same operations in the same order as the generic loop.
#[inline(always)]
fn gemv_rows<const ADD: bool>(m: usize, a: &[f64], x: &[f64], y: &mut [f64]) {
    match m {
        0 => {}
        1 => gemv_fixed::<1, ADD>(a, x, y),
        4 => gemv_fixed::<4, ADD>(a, x, y),
        12 => gemv_fixed::<12, ADD>(a, x, y),
        _ => {
            let y = &mut y[..m];
            for (al, &s) in a.chunks_exact(m).zip(x) {
                for (yi, &ai) in y.iter_mut().zip(al) {
                    if ADD {
                        *yi += ai * s;
                    } else {
                        *yi -= ai * s;
                    }
                }
            }
        }
    }
}

#[inline(always)]
fn gemv_fixed<const M: usize, const ADD: bool>(a: &[f64], x: &[f64], y: &mut [f64]) {
    let y = &mut y[..M];
    let mut acc = [0.0; M];
    acc.copy_from_slice(y);
    for (al, &s) in a.chunks_exact(M).zip(x) {
        axpy_fixed::<M, ADD>(&mut acc, al, s);
    }
    y.copy_from_slice(&acc);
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
    match (m, n) {
        (4, 4) => transpose_fixed::<4, 4>(a, out),
        (4, 12) => transpose_fixed::<4, 12>(a, out),
        (12, 4) => transpose_fixed::<12, 4>(a, out),
        (12, 12) => transpose_fixed::<12, 12>(a, out),
        (1, 4) => transpose_fixed::<1, 4>(a, out),
        (4, 1) => transpose_fixed::<4, 1>(a, out),
        (1, 12) => transpose_fixed::<1, 12>(a, out),
        (12, 1) => transpose_fixed::<12, 1>(a, out),
        _ => transpose_generic(m, n, a, out),
    }
}

#[inline(always)]
fn transpose_fixed<const M: usize, const N: usize>(a: &[f64], out: &mut [f64]) {
    let (a, out) = (&a[..M * N], &mut out[..M * N]);
    for j in 0..N {
        for i in 0..M {
            out[j + i * N] = a[i + j * M];
        }
    }
}

#[inline(always)]
fn transpose_generic(m: usize, n: usize, a: &[f64], out: &mut [f64]) {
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
                let dense = c.clone();
                gemm_nn_sub(m, 3, 4, a.as_slice(), b.as_slice(), c.as_mut_slice());
                assert!((&c - DMatrix::from_element(m, 4, 1.0)).amax() < 1e-12);
                // The sparse product equals the dense one bit for bit, finite or not.
                let mut sp = SparseCols::new(3, 4);
                sp.build(b.as_slice());
                let mut c2 = DMatrix::from_element(m, 4, 1.0);
                sp.gemm::<true>(m, a.as_slice(), b.as_slice(), c2.as_mut_slice(), true);
                assert_eq!(c2, dense);
                let mut bad = a.clone();
                bad[(0, 1)] = f64::INFINITY;
                let (mut c3, mut c4) = (DMatrix::zeros(m, 4), DMatrix::zeros(m, 4));
                sp.gemm::<false>(m, bad.as_slice(), b.as_slice(), c3.as_mut_slice(), false);
                gemm_nn_sub(m, 3, 4, bad.as_slice(), b.as_slice(), c4.as_mut_slice());
                assert_eq!(format!("{c3:?}"), format!("{c4:?}"));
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
