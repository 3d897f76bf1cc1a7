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

    fn objective(&mut self, h: &DMatrix<f64>, q: &DVector<f64>, x: &[f64]) -> f64 {
        let n = self.n;
        let hs = h.as_slice();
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
        let n = self.n;
        let hs = h.as_slice();
        for i in 0..n {
            self.x[i] = xinit[i].min(ub[i]).max(lb[i]);
        }
        // The objective at the current x: computed once, then carried over from accepted trials (it is a
        // function of x alone, so this equals recomputing it).
        let x0 = std::mem::take(&mut self.x);
        let mut fold = self.objective(h, q, &x0);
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
                let fnew = self.objective(h, q, &xnew);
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
