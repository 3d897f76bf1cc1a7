//! Projected-Newton box QP: `min 1/2 x^T H x + q^T x` subject to `lb <= x <= ub` (Tassa et al. 2014, with
//! Crocoddyl 3.x's exact iteration).
//!
//! Each iteration splits the variables into *clamped* (at a bound with the gradient pushing outwards) and
//! *free*, takes a Newton step on the free ones and projects back into the box with a backtracking search.
//! Crocoddyl's quirks are kept for parity: the line-search test compares the decrease with
//! `th_acceptstep * g^T (x - x_new)` where the free part of `g` is the *negated* free gradient, and the
//! convergence test (free gradient below `th_grad`) runs after that iteration's step, so the returned `x`
//! includes one more step.

use nalgebra::{DMatrix, DVector};

use crate::BoxQpParams;
use crate::cholesky;

/// The free Hessian could not be factored (not positive definite on the free set).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoxQpFailure;

/// A box-QP solver with preallocated workspace for problems of dimension `n`.
#[derive(Debug, Clone)]
pub struct BoxQp {
    params: BoxQpParams,
    n: usize,
    /// Solution.
    x: Vec<f64>,
    g: Vec<f64>,
    dx: Vec<f64>,
    xnew: Vec<f64>,
    hx: Vec<f64>,
    qf: Vec<f64>,
    /// Free indices at the last iteration, in index order.
    free: Vec<usize>,
    /// Clamped indices at the last iteration, in index order.
    clamped: Vec<usize>,
    /// Cholesky factor of the free Hessian (nf x nf, column-major).
    llt: Vec<f64>,
    /// Inverse of the free Hessian (nf x nf, column-major).
    hff_inv: Vec<f64>,
    col: Vec<f64>,
}

impl BoxQp {
    /// A solver for `n` variables. `params` are assumed checked (see [`crate::SolverParams::check`]).
    pub fn new(n: usize, params: BoxQpParams) -> Self {
        Self {
            params,
            n,
            x: vec![0.0; n],
            g: vec![0.0; n],
            dx: vec![0.0; n],
            xnew: vec![0.0; n],
            hx: vec![0.0; n],
            qf: vec![0.0; n],
            free: Vec::with_capacity(n),
            clamped: Vec::with_capacity(n),
            llt: vec![0.0; n * n],
            hff_inv: vec![0.0; n * n],
            col: vec![0.0; n],
        }
    }

    /// Number of variables.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The solution of the last successful [`BoxQp::solve`].
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// Free indices at the last iteration.
    pub fn free(&self) -> &[usize] {
        &self.free
    }

    /// Clamped indices at the last iteration.
    pub fn clamped(&self) -> &[usize] {
        &self.clamped
    }

    /// Inverse of the free block of `H` at the last iteration, `nf x nf` column-major with
    /// `nf = free().len()`.
    pub fn hff_inv(&self) -> &[f64] {
        &self.hff_inv[..self.free.len() * self.free.len()]
    }

    fn objective(&mut self, hs: &[f64], q: &[f64], x: &[f64]) -> f64 {
        let n = self.n;
        for i in 0..n {
            self.hx[i] = 0.0;
        }
        for j in 0..n {
            let xj = x[j];
            for i in 0..n {
                self.hx[i] += hs[i + j * n] * xj;
            }
        }
        let mut xhx = 0.0;
        let mut qx = 0.0;
        for i in 0..n {
            xhx += x[i] * self.hx[i];
            qx += q[i] * x[i];
        }
        0.5 * xhx + qx
    }

    /// Solves the QP from `xinit` (clamped into the box first).
    ///
    /// Dimensions must equal [`BoxQp::dim`]; `lb <= ub` element-wise.
    ///
    /// # Errors
    /// [`BoxQpFailure`] when the free Hessian is not positive definite.
    pub fn solve(
        &mut self,
        h: &DMatrix<f64>,
        q: &DVector<f64>,
        lb: &DVector<f64>,
        ub: &DVector<f64>,
        xinit: &DVector<f64>,
    ) -> Result<(), BoxQpFailure> {
        self.solve_slices(
            h.as_slice(),
            q.as_slice(),
            lb.as_slice(),
            ub.as_slice(),
            xinit.as_slice(),
        )
    }

    /// [`BoxQp::solve`] on column-major slices. Up to 8 variables run a fixed-size copy of the same
    /// iteration (same operations in the same order, hence the same result; a unit test checks it on
    /// random problems); larger problems run the general loop.
    #[inline(always)]
    pub(crate) fn solve_slices(
        &mut self,
        h: &[f64],
        q: &[f64],
        lb: &[f64],
        ub: &[f64],
        xinit: &[f64],
    ) -> Result<(), BoxQpFailure> {
        match self.n {
            1 => self.solve_fixed::<1>(h, q, lb, ub, xinit),
            2 => self.solve_fixed::<2>(h, q, lb, ub, xinit),
            3 => self.solve_fixed::<3>(h, q, lb, ub, xinit),
            4 => self.solve_fixed::<4>(h, q, lb, ub, xinit),
            5 => self.solve_fixed::<5>(h, q, lb, ub, xinit),
            6 => self.solve_fixed::<6>(h, q, lb, ub, xinit),
            7 => self.solve_fixed::<7>(h, q, lb, ub, xinit),
            8 => self.solve_fixed::<8>(h, q, lb, ub, xinit),
            _ => self.solve_generic(h, q, lb, ub, xinit),
        }
    }

    /// The iteration on stack arrays of `N = n` entries (no allocation, no bounds checks in the loops).
    #[inline(always)]
    fn solve_fixed<const N: usize>(
        &mut self,
        h: &[f64],
        q: &[f64],
        lb: &[f64],
        ub: &[f64],
        xinit: &[f64],
    ) -> Result<(), BoxQpFailure> {
        let h = &h[..N * N];
        // hm[j][i] = H[i, j] (columns).
        let hm: [[f64; N]; N] = std::array::from_fn(|j| std::array::from_fn(|i| h[i + j * N]));
        let q: [f64; N] = std::array::from_fn(|i| q[i]);
        let lb: [f64; N] = std::array::from_fn(|i| lb[i]);
        let ub: [f64; N] = std::array::from_fn(|i| ub[i]);
        let mut x: [f64; N] = std::array::from_fn(|i| xinit[i].min(ub[i]).max(lb[i]));
        let mut fold = objective_fixed(&hm, &q, &x);
        let (mut free, mut clamped) = ([0usize; N], [0usize; N]);
        let (mut nf, mut nc) = (0, 0);
        // l[b][a]: row a, column b of the free Hessian's factor.
        let mut l = [[0.0f64; N]; N];
        let (mut g, mut qf) = ([0.0f64; N], [0.0f64; N]);
        let (mut factored, mut nf_factored, mut free_factored) = (false, 0, [0usize; N]);
        let (reg, th_accept, th_grad) = (
            self.params.reg,
            self.params.th_acceptstep,
            self.params.th_grad,
        );
        for _ in 0..self.params.max_iter {
            for (i, gi) in g.iter_mut().enumerate() {
                let mut s = q[i];
                for j in 0..N {
                    s += hm[j][i] * x[j];
                }
                *gi = s;
            }
            nf = 0;
            nc = 0;
            for j in 0..N {
                let at_lb = x[j] == lb[j] && g[j] > 0.0;
                let at_ub = x[j] == ub[j] && g[j] < 0.0;
                if at_lb || at_ub {
                    clamped[nc] = j;
                    nc += 1;
                } else {
                    free[nf] = j;
                    nf += 1;
                }
            }
            let (fr, cl) = (&free[..nf], &clamped[..nc]);
            // The factor of the free Hessian depends on the free set alone: refactor only when it changed
            // (the same entries give the same factor).
            if !(factored && nf == nf_factored && fr == &free_factored[..nf]) {
                for (b, &fj) in fr.iter().enumerate() {
                    for (a, &fi) in fr.iter().enumerate() {
                        l[b][a] = hm[fj][fi];
                    }
                    l[b][b] += reg;
                }
                if !factor_fixed(&mut l, nf) {
                    return Err(BoxQpFailure);
                }
                factored = true;
                nf_factored = nf;
                free_factored = free;
            }
            for (a, &fi) in fr.iter().enumerate() {
                let mut s = q[fi];
                for &fj in fr {
                    s += hm[fj][fi] * x[fj];
                }
                for &cj in cl {
                    s += hm[cj][fi] * x[cj];
                }
                qf[a] = s;
            }
            let mut col = qf;
            solve_fixed(&l, nf, &mut col);
            let mut dx = [0.0f64; N];
            for (a, &fi) in fr.iter().enumerate() {
                dx[fi] = -col[a];
                g[fi] = -qf[a];
            }
            for &alpha in &self.params.alphas {
                let xnew: [f64; N] =
                    std::array::from_fn(|i| (x[i] + alpha * dx[i]).min(ub[i]).max(lb[i]));
                let fnew = objective_fixed(&hm, &q, &xnew);
                let mut gdx = 0.0;
                for i in 0..N {
                    gdx += g[i] * (x[i] - xnew[i]);
                }
                if fold - fnew > th_accept * gdx {
                    x = xnew;
                    fold = fnew;
                    break;
                }
            }
            let qf_inf = qf[..nf].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if qf_inf <= th_grad {
                break;
            }
        }
        self.x[..N].copy_from_slice(&x);
        self.free.clear();
        self.free.extend_from_slice(&free[..nf]);
        self.clamped.clear();
        self.clamped.extend_from_slice(&clamped[..nc]);
        // H_ff^-1: the nf solves with the unit vectors, interleaved (independent division chains overlap).
        let mut cols = [[0.0f64; N]; N];
        for (b, col) in cols.iter_mut().enumerate().take(nf) {
            col[b] = 1.0;
        }
        solve_many_fixed(&l, nf, &mut cols, nf);
        for (b, col) in cols.iter().enumerate().take(nf) {
            self.hff_inv[b * nf..(b + 1) * nf].copy_from_slice(&col[..nf]);
        }
        Ok(())
    }

    /// The general iteration (any `n`), on the workspace's vectors.
    fn solve_generic(
        &mut self,
        hs: &[f64],
        q: &[f64],
        lb: &[f64],
        ub: &[f64],
        xinit: &[f64],
    ) -> Result<(), BoxQpFailure> {
        let n = self.n;
        for i in 0..n {
            self.x[i] = xinit[i].min(ub[i]).max(lb[i]);
        }
        // The objective at the current x: computed once, then carried over from accepted trials (it is a
        // function of x alone, so this equals recomputing it).
        let x0 = std::mem::take(&mut self.x);
        let mut fold = self.objective(hs, q, &x0);
        self.x = x0;
        for _ in 0..self.params.max_iter {
            // Gradient and active set.
            for i in 0..n {
                let mut gi = q[i];
                for j in 0..n {
                    gi += hs[i + j * n] * self.x[j];
                }
                self.g[i] = gi;
            }
            self.free.clear();
            self.clamped.clear();
            for j in 0..n {
                let at_lb = self.x[j] == lb[j] && self.g[j] > 0.0;
                let at_ub = self.x[j] == ub[j] && self.g[j] < 0.0;
                if at_lb || at_ub {
                    self.clamped.push(j);
                } else {
                    self.free.push(j);
                }
            }
            let nf = self.free.len();
            // Free Hessian, its factor and inverse.
            for (b, &fj) in self.free.iter().enumerate() {
                for (a, &fi) in self.free.iter().enumerate() {
                    self.llt[a + b * nf] = hs[fi + fj * n];
                }
                self.llt[b + b * nf] += self.params.reg;
            }
            if !cholesky::factor(&mut self.llt[..nf * nf], nf) {
                return Err(BoxQpFailure);
            }
            // Free-space gradient qf = q_f + H_ff x_f + H_fc x_c.
            for (a, &fi) in self.free.iter().enumerate() {
                let mut s = q[fi];
                for &fj in &self.free {
                    s += hs[fi + fj * n] * self.x[fj];
                }
                for &cj in &self.clamped {
                    s += hs[fi + cj * n] * self.x[cj];
                }
                self.qf[a] = s;
            }
            // Newton direction on the free set: dx_f = -H_ff^-1 qf.
            self.col[..nf].copy_from_slice(&self.qf[..nf]);
            cholesky::solve_in_place(&self.llt[..nf * nf], nf, &mut self.col[..nf]);
            self.dx.iter_mut().for_each(|v| *v = 0.0);
            for (a, &fi) in self.free.iter().enumerate() {
                self.dx[fi] = -self.col[a];
                self.g[fi] = -self.qf[a];
            }
            // Projected backtracking line search.
            let mut x = std::mem::take(&mut self.x);
            let alphas = std::mem::take(&mut self.params.alphas);
            for &alpha in &alphas {
                for i in 0..n {
                    self.xnew[i] = (x[i] + alpha * self.dx[i]).min(ub[i]).max(lb[i]);
                }
                let xnew = std::mem::take(&mut self.xnew);
                let fnew = self.objective(hs, q, &xnew);
                let mut gdx = 0.0;
                for i in 0..n {
                    gdx += self.g[i] * (x[i] - xnew[i]);
                }
                let accept = fold - fnew > self.params.th_acceptstep * gdx;
                self.xnew = xnew;
                if accept {
                    x.copy_from_slice(&self.xnew);
                    fold = fnew;
                    break;
                }
            }
            self.params.alphas = alphas;
            self.x = x;
            let qf_inf = self.qf[..nf].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if qf_inf <= self.params.th_grad {
                break;
            }
        }
        self.invert_free_hessian();
        Ok(())
    }

    /// `H_ff^-1` from the factor of the last iteration (only the returned free set needs it).
    fn invert_free_hessian(&mut self) {
        let nf = self.free.len();
        for b in 0..nf {
            for a in 0..nf {
                self.col[a] = if a == b { 1.0 } else { 0.0 };
            }
            cholesky::solve_in_place(&self.llt[..nf * nf], nf, &mut self.col[..nf]);
            self.hff_inv[b * nf..(b + 1) * nf].copy_from_slice(&self.col[..nf]);
        }
    }
}

/// `1/2 x^T H x + q^T x` with the sums in the order of [`BoxQp::objective`].
#[inline(always)]
fn objective_fixed<const N: usize>(hm: &[[f64; N]; N], q: &[f64; N], x: &[f64; N]) -> f64 {
    let mut hx = [0.0f64; N];
    for j in 0..N {
        for i in 0..N {
            hx[i] += hm[j][i] * x[j];
        }
    }
    let mut xhx = 0.0;
    let mut qx = 0.0;
    for i in 0..N {
        xhx += x[i] * hx[i];
        qx += q[i] * x[i];
    }
    0.5 * xhx + qx
}

/// [`cholesky::factor`] of the leading `n x n` block of `l` (`l[col][row]`), same operations.
#[inline(always)]
fn factor_fixed<const N: usize>(l: &mut [[f64; N]; N], n: usize) -> bool {
    for j in 0..n {
        let mut d = l[j][j];
        for lk in l.iter().take(j) {
            d -= lk[j] * lk[j];
        }
        if !(d > 0.0) || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        l[j][j] = d;
        for i in (j + 1)..n {
            let mut s = l[j][i];
            for lk in l.iter().take(j) {
                s -= lk[i] * lk[j];
            }
            l[j][i] = s / d;
        }
    }
    true
}

/// [`cholesky::solve_in_place`] with the factor of [`factor_fixed`], same operations.
#[inline(always)]
fn solve_fixed<const N: usize>(l: &[[f64; N]; N], n: usize, b: &mut [f64; N]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[k][i] * b[k];
        }
        b[i] = s / l[i][i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= l[i][k] * b[k];
        }
        b[i] = s / l[i][i];
    }
}

/// [`solve_fixed`] for the first `m` columns of `cols`, row by row across the columns: every entry gets
/// the same operations in the same order as a solve of its column alone.
#[inline(always)]
fn solve_many_fixed<const N: usize>(
    l: &[[f64; N]; N],
    n: usize,
    cols: &mut [[f64; N]; N],
    m: usize,
) {
    for i in 0..n {
        for b in cols.iter_mut().take(m) {
            let mut s = b[i];
            for k in 0..i {
                s -= l[k][i] * b[k];
            }
            b[i] = s / l[i][i];
        }
    }
    for i in (0..n).rev() {
        for b in cols.iter_mut().take(m) {
            let mut s = b[i];
            for k in (i + 1)..n {
                s -= l[i][k] * b[k];
            }
            b[i] = s / l[i][i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn qp(n: usize) -> BoxQp {
        BoxQp::new(
            n,
            BoxQpParams {
                th_grad: 1e-9,
                ..BoxQpParams::default()
            },
        )
    }

    #[test]
    fn unconstrained_minimum_inside_the_box() {
        let h = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 4.0]);
        let q = DVector::from_row_slice(&[-2.0, -4.0]);
        let (lb, ub) = (
            DVector::from_element(2, -10.0),
            DVector::from_element(2, 10.0),
        );
        let mut s = qp(2);
        s.solve(&h, &q, &lb, &ub, &DVector::zeros(2)).unwrap();
        assert!((s.x()[0] - 1.0).abs() < 1e-12 && (s.x()[1] - 1.0).abs() < 1e-12);
        assert_eq!(s.free(), &[0, 1]);
    }

    #[test]
    fn active_bound_is_clamped() {
        let h = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 2.0]);
        let q = DVector::from_row_slice(&[-10.0, 1.0]);
        let (lb, ub) = (
            DVector::from_element(2, -1.0),
            DVector::from_element(2, 1.0),
        );
        let mut s = qp(2);
        s.solve(&h, &q, &lb, &ub, &DVector::zeros(2)).unwrap();
        assert_eq!(s.x()[0], 1.0);
        assert!((s.x()[1] + 0.5).abs() < 1e-12);
        assert_eq!(s.clamped(), &[0]);
        assert_eq!(s.free(), &[1]);
        assert!((s.hff_inv()[0] - 0.5).abs() < 1e-15);
    }

    #[test]
    fn indefinite_free_hessian_fails() {
        let h = DMatrix::from_row_slice(1, 1, &[-1.0]);
        let q = DVector::from_row_slice(&[0.5]);
        let mut s = qp(1);
        let r = s.solve(
            &h,
            &q,
            &DVector::from_element(1, -1.0),
            &DVector::from_element(1, 1.0),
            &DVector::zeros(1),
        );
        assert_eq!(r, Err(BoxQpFailure));
    }
}

#[cfg(test)]
mod fixed_size_tests {
    use super::*;
    use proptest::prelude::*;

    /// `(H, q, lb, ub, x0)`.
    type Qp = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

    /// A random QP of size `n`: `H = A A^T + 0.1 I` (sometimes indefinite: `- 2 I`), box `[-w, w]`
    /// around random centres, a random warm start.
    fn problem(n: usize) -> impl Strategy<Value = Qp> {
        (
            prop::collection::vec(-2.0..2.0f64, n * n),
            prop::collection::vec(-5.0..5.0f64, n),
            prop::collection::vec(-1.0..1.0f64, n),
            prop::collection::vec(0.0..2.0f64, n),
            prop::collection::vec(-3.0..3.0f64, n),
            any::<bool>(),
        )
            .prop_map(move |(a, q, c, w, x0, indefinite)| {
                let mut h = vec![0.0; n * n];
                for i in 0..n {
                    for j in 0..n {
                        h[i + j * n] = (0..n).map(|k| a[i + k * n] * a[j + k * n]).sum();
                    }
                    h[i + i * n] += if indefinite { -2.0 } else { 0.1 };
                }
                let lb = c.iter().zip(&w).map(|(c, w)| c - w).collect();
                let ub = c.iter().zip(&w).map(|(c, w)| c + w).collect();
                (h, q, lb, ub, x0)
            })
    }

    proptest! {
        /// The fixed-size iteration gives bit for bit what the general one gives.
        #[test]
        fn fixed_size_path_equals_the_general_one(
            (n, (h, q, lb, ub, x0)) in (1usize..=8).prop_flat_map(|n| (Just(n), problem(n)))
        ) {
            let params = BoxQpParams::default();
            let (mut fast, mut general) = (BoxQp::new(n, params.clone()), BoxQp::new(n, params));
            let a = fast.solve_slices(&h, &q, &lb, &ub, &x0);
            let b = general.solve_generic(&h, &q, &lb, &ub, &x0);
            prop_assert_eq!(a, b);
            if a.is_ok() {
                prop_assert_eq!(fast.x(), general.x());
                prop_assert_eq!(fast.free(), general.free());
                prop_assert_eq!(fast.clamped(), general.clamped());
                prop_assert_eq!(fast.hff_inv(), general.hff_inv());
            }
        }
    }
}
