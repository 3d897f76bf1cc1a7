//! DDP on a linear-quadratic problem equals the closed-form Riccati solution (one Newton step).

use std::sync::Arc;

use boxfddp::{DdpSolver, DdpVariant, SolverParams};
use ocp_core::nalgebra::{DMatrix, DVector};
use ocp_core::*;
use proptest::prelude::*;

struct Linear {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
}

impl Dynamics for Linear {
    fn nx(&self) -> usize {
        self.a.nrows()
    }
    fn nu(&self) -> usize {
        self.b.ncols()
    }
    fn step(&self, x: &DVector<f64>, u: &DVector<f64>, xn: &mut DVector<f64>) {
        xn.copy_from(&(&self.a * x + &self.b * u));
    }
    fn jacobians(
        &self,
        _: &DVector<f64>,
        _: &DVector<f64>,
        fx: &mut DMatrix<f64>,
        fu: &mut DMatrix<f64>,
    ) {
        fx.copy_from(&self.a);
        fu.copy_from(&self.b);
    }
}

struct Quadratic {
    q: DMatrix<f64>,
    r: DMatrix<f64>,
}

impl Cost for Quadratic {
    fn nx(&self) -> usize {
        self.q.nrows()
    }
    fn nu(&self) -> usize {
        self.r.nrows()
    }
    fn value(&self, x: &DVector<f64>, u: &DVector<f64>) -> f64 {
        0.5 * x.dot(&(&self.q * x)) + 0.5 * u.dot(&(&self.r * u))
    }
    fn derivatives(&self, x: &DVector<f64>, u: &DVector<f64>, d: &mut CostDerivatives) {
        d.lx.copy_from(&(&self.q * x));
        d.lu.copy_from(&(&self.r * u));
        d.lxx.copy_from(&self.q);
        d.luu.copy_from(&self.r);
    }
}

struct TerminalQuadratic(DMatrix<f64>);

impl TerminalCost for TerminalQuadratic {
    fn nx(&self) -> usize {
        self.0.nrows()
    }
    fn value(&self, x: &DVector<f64>) -> f64 {
        0.5 * x.dot(&(&self.0 * x))
    }
    fn derivatives(&self, x: &DVector<f64>, d: &mut TerminalDerivatives) {
        d.lx.copy_from(&(&self.0 * x));
        d.lxx.copy_from(&self.0);
    }
}

fn spd(n: usize, seed: &[f64]) -> DMatrix<f64> {
    let m = DMatrix::from_fn(n, n, |i, j| seed[(i * n + j) % seed.len()]);
    &m * m.transpose() + DMatrix::identity(n, n)
}

/// Closed-form finite-horizon LQR: u_t = -K_t x_t.
fn riccati(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    qf: &DMatrix<f64>,
    x0: &DVector<f64>,
    horizon: usize,
) -> Vec<DVector<f64>> {
    let mut p = qf.clone();
    let mut gains = vec![DMatrix::zeros(b.ncols(), a.nrows()); horizon];
    for t in (0..horizon).rev() {
        let s = r + b.transpose() * &p * b;
        let k = s
            .clone()
            .cholesky()
            .unwrap()
            .solve(&(b.transpose() * &p * a));
        p = q + a.transpose() * &p * (a - b * &k);
        p = 0.5 * (&p + p.transpose());
        gains[t] = k;
    }
    let mut x = x0.clone();
    let mut us = Vec::new();
    for k in &gains {
        let u = -(k * &x);
        x = a * &x + b * &u;
        us.push(u);
    }
    us
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn ddp_solves_lqr_in_closed_form(
        nx in 2usize..5, nu in 1usize..3, horizon in 3usize..25,
        seed in prop::collection::vec(-1.0f64..1.0, 16),
        x0 in prop::collection::vec(-2.0f64..2.0, 4),
    ) {
        let a = DMatrix::from_fn(nx, nx, |i, j| if i == j { 1.0 } else { 0.1 * seed[(i + 3 * j) % 16] });
        let b = DMatrix::from_fn(nx, nu, |i, j| 0.1 + 0.2 * seed[(5 + i + 2 * j) % 16]);
        let q = spd(nx, &seed) * 0.1;
        let r = spd(nu, &seed[4..]) * 0.01;
        let qf = spd(nx, &seed[8..]) * 10.0;
        let x0 = DVector::from_fn(nx, |i, _| x0[i]);
        let model = RunningModel::new(
            Arc::new(Linear { a: a.clone(), b: b.clone() }),
            Arc::new(Quadratic { q: q.clone(), r: r.clone() }),
            None,
        );
        let problem = Problem::uniform(x0.clone(), horizon, model, Arc::new(TerminalQuadratic(qf.clone()))).unwrap();
        let guess = InitialGuess::from_controls(&problem, vec![DVector::zeros(nu); horizon]).unwrap();
        let expected = riccati(&a, &b, &q, &r, &qf, &x0, horizon);
        for variant in [DdpVariant::Ddp, DdpVariant::Fddp] {
            let mut solver = DdpSolver::new(SolverParams::new(variant).check().unwrap());
            let s = solver.solve(&problem, &guess, &mut NoObserver).unwrap();
            prop_assert!(s.converged, "{variant:?}: {:?}", s.reason);
            // One Newton step solves an LQ problem; the second iteration only confirms it.
            prop_assert!(s.iterations <= 2, "{variant:?}: {} iterations", s.iterations);
            for (u, e) in s.trajectory.us.iter().zip(&expected) {
                prop_assert!((u - e).amax() < 1e-8 * (1.0 + e.amax()), "{variant:?}: {u} vs {e}");
            }
        }
    }
}
