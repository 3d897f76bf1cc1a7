//! The two capabilities an optimal control problem is made of: dynamics and costs.
//!
//! Both follow Crocoddyl's split between a *model* (immutable, shared across knots, `Send + Sync`) and the
//! *data* it writes into (buffers preallocated by the solver and handed in by `&mut`), so that nothing is
//! allocated inside a solver iteration.

use nalgebra::{DMatrix, DVector};

/// Discrete-time dynamics `x' = f(x, u)` with first derivatives.
///
/// Implementations write every entry of the output buffers they are given.
pub trait Dynamics: Send + Sync {
    /// State dimension.
    fn nx(&self) -> usize;
    /// Control dimension.
    fn nu(&self) -> usize;
    /// Next state `xnext = f(x, u)`.
    fn step(&self, x: &DVector<f64>, u: &DVector<f64>, xnext: &mut DVector<f64>);
    /// Jacobians `fx = df/dx` (nx x nx) and `fu = df/du` (nx x nu) at `(x, u)`.
    fn jacobians(
        &self,
        x: &DVector<f64>,
        u: &DVector<f64>,
        fx: &mut DMatrix<f64>,
        fu: &mut DMatrix<f64>,
    );

    /// The dynamics' second-order term contracted with a costate: writes into `h` (`(nx + nu)^2`,
    /// column-major over `z = (x, u)`, symmetric) the Hessian of `lambda . f(x, u)` with respect to `z`,
    /// and returns `true`. The default returns `false` without writing: the dynamics do not provide it,
    /// and a solver that needs it (DDP with second-order terms) differentiates [`Dynamics::jacobians`]
    /// numerically instead.
    fn contracted_hessian(
        &self,
        x: &DVector<f64>,
        u: &DVector<f64>,
        lambda: &[f64],
        h: &mut [f64],
    ) -> bool {
        let _ = (x, u, lambda, h);
        false
    }
}

/// First and second derivatives of a running cost, preallocated once per knot.
#[derive(Debug, Clone, PartialEq)]
pub struct CostDerivatives {
    /// Gradient with respect to the state.
    pub lx: DVector<f64>,
    /// Gradient with respect to the control.
    pub lu: DVector<f64>,
    /// Hessian with respect to the state.
    pub lxx: DMatrix<f64>,
    /// Mixed Hessian `d2l / dx du` (nx x nu).
    pub lxu: DMatrix<f64>,
    /// Hessian with respect to the control.
    pub luu: DMatrix<f64>,
}

impl CostDerivatives {
    /// Zero-filled buffers for a cost on `nx` states and `nu` controls.
    pub fn zeros(nx: usize, nu: usize) -> Self {
        Self {
            lx: DVector::zeros(nx),
            lu: DVector::zeros(nu),
            lxx: DMatrix::zeros(nx, nx),
            lxu: DMatrix::zeros(nx, nu),
            luu: DMatrix::zeros(nu, nu),
        }
    }

    /// Sets every entry to zero.
    pub fn fill_zero(&mut self) {
        self.lx.as_mut_slice().fill(0.0);
        self.lu.as_mut_slice().fill(0.0);
        self.lxx.as_mut_slice().fill(0.0);
        self.lxu.as_mut_slice().fill(0.0);
        self.luu.as_mut_slice().fill(0.0);
    }
}

/// A running cost `l(x, u)` of one knot, with its gradient and Hessian.
///
/// The value is the knot's whole contribution to the objective: a cost integrated over a time step includes
/// the step length (Crocoddyl's `IntegratedActionModelEuler` convention).
pub trait Cost: Send + Sync {
    /// State dimension.
    fn nx(&self) -> usize;
    /// Control dimension.
    fn nu(&self) -> usize;
    /// Cost value.
    fn value(&self, x: &DVector<f64>, u: &DVector<f64>) -> f64;
    /// Gradient and Hessian at `(x, u)`; the buffers arrive zero-filled.
    fn derivatives(&self, x: &DVector<f64>, u: &DVector<f64>, d: &mut CostDerivatives);
}

/// Derivatives of a terminal cost, preallocated once.
#[derive(Debug, Clone, PartialEq)]
pub struct TerminalDerivatives {
    /// Gradient.
    pub lx: DVector<f64>,
    /// Hessian.
    pub lxx: DMatrix<f64>,
}

impl TerminalDerivatives {
    /// Zero-filled buffers for a terminal cost on `nx` states.
    pub fn zeros(nx: usize) -> Self {
        Self {
            lx: DVector::zeros(nx),
            lxx: DMatrix::zeros(nx, nx),
        }
    }

    /// Sets every entry to zero.
    pub fn fill_zero(&mut self) {
        self.lx.as_mut_slice().fill(0.0);
        self.lxx.as_mut_slice().fill(0.0);
    }
}

/// A terminal cost `l_T(x)` (not scaled by any time step).
pub trait TerminalCost: Send + Sync {
    /// State dimension.
    fn nx(&self) -> usize;
    /// Cost value.
    fn value(&self, x: &DVector<f64>) -> f64;
    /// Gradient and Hessian at `x`; the buffers arrive zero-filled.
    fn derivatives(&self, x: &DVector<f64>, d: &mut TerminalDerivatives);
}
