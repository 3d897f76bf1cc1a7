//! Preallocated solver data (Crocoddyl's "data" side): everything an iteration touches, sized once per
//! problem shape and reused across solves.

use nalgebra::{DMatrix, DVector};
use ocp_core::{ControlBounds, CostDerivatives, Problem, TerminalDerivatives};

use crate::BoxQp;
use crate::dense::SparseCols;

/// All buffers of one solve. `T` running knots, `nx` states, `nu` controls.
#[derive(Debug, Clone)]
pub(crate) struct Workspace {
    pub horizon: usize,
    pub nx: usize,
    pub nu: usize,
    // Iterate and trial.
    pub xs: Vec<DVector<f64>>,
    pub us: Vec<DVector<f64>>,
    pub xs_try: Vec<DVector<f64>>,
    pub us_try: Vec<DVector<f64>>,
    // Model data: what `calc` writes (next state and cost of every knot) and `calcDiff` derivatives.
    pub xnext: Vec<DVector<f64>>,
    pub costs: Vec<f64>,
    pub terminal_cost: f64,
    pub fx: Vec<DMatrix<f64>>,
    pub fu: Vec<DMatrix<f64>>,
    pub cost_derivs: Vec<CostDerivatives>,
    pub terminal_derivs: TerminalDerivatives,
    // Gaps fs[t] (T + 1).
    pub fs: Vec<DVector<f64>>,
    // Value function.
    pub vx: Vec<DVector<f64>>,
    pub vxx: Vec<DMatrix<f64>>,
    // Q function (Qu kept per knot for the expected improvement).
    pub qx: DVector<f64>,
    pub qu: Vec<DVector<f64>>,
    pub quu: DMatrix<f64>,
    pub fxt: DMatrix<f64>,
    pub fut: DMatrix<f64>,
    pub vxx_fx: DMatrix<f64>,
    pub vxx_fu: DMatrix<f64>,
    /// The nonzeros of `Fx` and `Fu` at the knot being processed.
    pub fx_sparse: SparseCols,
    pub fu_sparse: SparseCols,
    // Gains: u = u_bar - alpha k - K dx.
    pub k: Vec<DVector<f64>>,
    pub gain: Vec<DMatrix<f64>>,
    pub quuk: Vec<DVector<f64>>,
    /// `K^T` of the knot being processed.
    pub gain_t: DMatrix<f64>,
    // Scratch.
    pub llt: Vec<f64>,
    pub du_lb: DVector<f64>,
    pub du_ub: DVector<f64>,
    pub dx: DVector<f64>,
    pub tmp_x: DVector<f64>,
    /// `Qxu^T` (`nu x nx`), the transposed products of the backward pass (`nx x nx` scratch, also
    /// `Qxu_f^T` of the box gains) and the free rows `K_f` of the box gains (`nf x nx`, `nf <= nu`).
    pub qxu_t: Vec<f64>,
    pub q_t: Vec<f64>,
    pub k_free: Vec<f64>,
    /// Whether knot `t` has active control bounds (Crocoddyl's `has_control_limits`), set per solve.
    pub bounded: Vec<bool>,
    /// Adjoint sweep of the stationarity test: `lambda_t`, `lambda_{t+1}`, the control gradient.
    pub lambda: DVector<f64>,
    pub lambda_next: DVector<f64>,
    pub grad_u: DVector<f64>,
    /// Interior feedback: the free controls strictly inside their bounds and their block's inverse.
    pub fb_idx: Vec<usize>,
    pub fb_inv: Vec<f64>,
    pub box_qp: BoxQp,
    /// Second-order dynamics terms: the perturbed point, its Jacobians, `lambda`, the contracted
    /// gradients at `z +- h e_i` and the contracted Hessian (`(nx + nu)^2`, column-major).
    pub so: SecondOrderScratch,
}

/// Scratch of the second-order dynamics terms (see `SolverParams::second_order`).
#[derive(Debug, Clone)]
pub(crate) struct SecondOrderScratch {
    pub x: DVector<f64>,
    pub u: DVector<f64>,
    pub fx: DMatrix<f64>,
    pub fu: DMatrix<f64>,
    pub lambda: Vec<f64>,
    pub g_plus: Vec<f64>,
    pub g_minus: Vec<f64>,
    pub h: Vec<f64>,
    /// Whether the last backward pass added second-order terms at some knot.
    pub used: bool,
}

impl SecondOrderScratch {
    fn new(nx: usize, nu: usize) -> Self {
        let n = nx + nu;
        Self {
            x: DVector::zeros(nx),
            u: DVector::zeros(nu),
            fx: DMatrix::zeros(nx, nx),
            fu: DMatrix::zeros(nx, nu),
            lambda: vec![0.0; nx],
            g_plus: vec![0.0; n],
            g_minus: vec![0.0; n],
            h: vec![0.0; n * n],
            used: false,
        }
    }
}

impl Workspace {
    pub fn new(horizon: usize, nx: usize, nu: usize, box_qp: BoxQp) -> Self {
        let vx = |n: usize, len: usize| vec![DVector::zeros(len); n];
        let mx = |n: usize, r: usize, c: usize| vec![DMatrix::zeros(r, c); n];
        Self {
            horizon,
            nx,
            nu,
            xs: vx(horizon + 1, nx),
            us: vx(horizon, nu),
            xs_try: vx(horizon + 1, nx),
            us_try: vx(horizon, nu),
            xnext: vx(horizon, nx),
            costs: vec![0.0; horizon],
            terminal_cost: 0.0,
            fx: mx(horizon, nx, nx),
            fu: mx(horizon, nx, nu),
            cost_derivs: vec![CostDerivatives::zeros(nx, nu); horizon],
            terminal_derivs: TerminalDerivatives::zeros(nx),
            fs: vx(horizon + 1, nx),
            vx: vx(horizon + 1, nx),
            vxx: mx(horizon + 1, nx, nx),
            qx: DVector::zeros(nx),
            qu: vx(horizon, nu),
            quu: DMatrix::zeros(nu, nu),
            fxt: DMatrix::zeros(nx, nx),
            fut: DMatrix::zeros(nu, nx),
            vxx_fx: DMatrix::zeros(nx, nx),
            vxx_fu: DMatrix::zeros(nx, nu),
            fx_sparse: SparseCols::new(nx, nx),
            fu_sparse: SparseCols::new(nx, nu),
            k: vx(horizon, nu),
            gain: mx(horizon, nu, nx),
            quuk: vx(horizon, nu),
            gain_t: DMatrix::zeros(nx, nu),
            llt: vec![0.0; nu * nu],
            du_lb: DVector::zeros(nu),
            du_ub: DVector::zeros(nu),
            dx: DVector::zeros(nx),
            tmp_x: DVector::zeros(nx),
            qxu_t: vec![0.0; nu * nx],
            q_t: vec![0.0; nx.max(nu) * nx.max(nu)],
            k_free: vec![0.0; nu * nx],
            bounded: vec![false; horizon],
            lambda: DVector::zeros(nx),
            lambda_next: DVector::zeros(nx),
            grad_u: DVector::zeros(nu),
            so: SecondOrderScratch::new(nx, nu),
            fb_idx: Vec::with_capacity(nu),
            fb_inv: vec![0.0; nu * nu],
            box_qp,
        }
    }

    pub fn fits(&self, horizon: usize, nx: usize, nu: usize) -> bool {
        self.horizon == horizon && self.nx == nx && self.nu == nu
    }

    /// Records which knots have active control bounds.
    pub fn set_bounds(&mut self, problem: &Problem) {
        for (b, m) in self.bounded.iter_mut().zip(problem.running()) {
            *b = m.bounds.as_ref().is_some_and(ControlBounds::is_active);
        }
    }
}

/// Crocoddyl's `raiseIfNaN`: NaN, infinite, or at least 1e30.
pub(crate) fn is_bad(v: f64) -> bool {
    v.is_nan() || v.is_infinite() || v >= 1e30
}

/// Infinity norm that propagates NaN (a NaN entry makes the norm NaN).
pub(crate) fn inf_norm(v: &[f64]) -> f64 {
    let mut m = 0.0f64;
    for &x in v {
        if x.is_nan() {
            return f64::NAN;
        }
        m = m.max(x.abs());
    }
    m
}
