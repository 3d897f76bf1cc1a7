//! # ocp-core: the vocabulary of discrete-time optimal control
//!
//! Scope: the types and traits that optimal control solvers and the systems they solve agree on, and nothing
//! else. A problem has `T` running knots and a terminal node; a trajectory has `T + 1` states `xs` and `T`
//! controls `us`.
//!
//! - [`Dynamics`]: `x' = f(x, u)` with Jacobians `fx`, `fu`.
//! - [`Cost`] (running, value + gradient + Hessian) and [`TerminalCost`].
//! - [`ControlBounds`]: box bounds on controls, checked once.
//! - [`Problem`]: `x0`, the running models ([`RunningModel`]) and the terminal cost, checked once.
//! - [`Trajectory`], [`InitialGuess`] (cold, rollout of controls, or states + controls with gaps).
//! - [`Solver`] and [`Solution`]; [`Observer`]s see every iteration ([`IterationInfo`]; [`Recorder`],
//!   [`VerbosePrinter`]). Both hold what every solver has (cost, iterations, convergence, a [`StopReason`]
//!   from a small generic set) and the solver's own numbers by name in [`Metrics`] (argmin's key-value
//!   metrics; boxfddp documents its names and gives typed views), so another solver family (an SQP, an
//!   augmented-Lagrangian iLQR) reports through the same types.
//! - [`finite_diff`]: checks any model's analytic derivatives against central differences.
//!
//! Models are shared and immutable; every buffer they write into is preallocated by the caller (Crocoddyl's
//! model/data split), so a solver allocates nothing per iteration.
//!
//! ```
//! use std::sync::Arc;
//! use nalgebra::{DMatrix, DVector};
//! use ocp_core::*;
//!
//! /// A double integrator, explicit Euler, dt = 0.1.
//! struct DoubleIntegrator;
//! impl Dynamics for DoubleIntegrator {
//!     fn nx(&self) -> usize { 2 }
//!     fn nu(&self) -> usize { 1 }
//!     fn step(&self, x: &DVector<f64>, u: &DVector<f64>, xn: &mut DVector<f64>) {
//!         xn[0] = x[0] + 0.1 * x[1];
//!         xn[1] = x[1] + 0.1 * u[0];
//!     }
//!     fn jacobians(&self, _x: &DVector<f64>, _u: &DVector<f64>, fx: &mut DMatrix<f64>, fu: &mut DMatrix<f64>) {
//!         fx.copy_from(&DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.0, 1.0]));
//!         fu.copy_from(&DMatrix::from_row_slice(2, 1, &[0.0, 0.1]));
//!     }
//! }
//! /// Control effort.
//! struct Effort;
//! impl Cost for Effort {
//!     fn nx(&self) -> usize { 2 }
//!     fn nu(&self) -> usize { 1 }
//!     fn value(&self, _x: &DVector<f64>, u: &DVector<f64>) -> f64 { 0.5 * u[0] * u[0] }
//!     fn derivatives(&self, _x: &DVector<f64>, u: &DVector<f64>, d: &mut CostDerivatives) {
//!         d.lu[0] = u[0];
//!         d.luu[(0, 0)] = 1.0;
//!     }
//! }
//! /// Reach the origin.
//! struct Goal;
//! impl TerminalCost for Goal {
//!     fn nx(&self) -> usize { 2 }
//!     fn value(&self, x: &DVector<f64>) -> f64 { 50.0 * x.norm_squared() }
//!     fn derivatives(&self, x: &DVector<f64>, d: &mut TerminalDerivatives) {
//!         d.lx.copy_from(&(x * 100.0));
//!         d.lxx.fill_with_identity();
//!         d.lxx *= 100.0;
//!     }
//! }
//!
//! let model = RunningModel::new(Arc::new(DoubleIntegrator), Arc::new(Effort), None);
//! let problem = Problem::uniform(DVector::from_vec(vec![1.0, 0.0]), 20, model, Arc::new(Goal))?;
//! let guess = InitialGuess::from_controls(&problem, vec![DVector::zeros(1); 20])?;
//! assert_eq!(guess.xs.len(), 21);
//! assert_eq!(problem.cost(&guess.xs, &guess.us)?, 50.0);
//!
//! // Every analytic derivative agrees with central differences.
//! let x = DVector::from_vec(vec![0.3, -0.2]);
//! let u = DVector::from_vec(vec![0.7]);
//! assert!(finite_diff::check_dynamics(&DoubleIntegrator, &x, &u, 1e-6)?.max_error() < 1e-8);
//! assert!(finite_diff::check_cost(&Effort, &x, &u, 1e-6)?.max_error() < 1e-8);
//! assert!(finite_diff::check_terminal(&Goal, &x, 1e-6)?.max_error() < 1e-6);
//! # Ok::<(), ocp_core::OcpError>(())
//! ```

mod bounds;
mod error;
pub mod finite_diff;
mod metrics;
mod model;
mod observer;
mod problem;
mod solver;
mod trajectory;

pub use bounds::ControlBounds;
pub use error::OcpError;
pub use metrics::{MAX_METRICS, Metrics};
pub use model::{Cost, CostDerivatives, Dynamics, TerminalCost, TerminalDerivatives};
pub use nalgebra;
pub use observer::{IterationInfo, NoObserver, Observer, ObserverMode, Recorder, VerbosePrinter};
pub use problem::{Problem, RunningModel};
pub use solver::{Solution, Solver, StopReason};
pub use trajectory::{InitialGuess, Trajectory};

/// Rejects NaN and infinite entries, naming the first offending index.
///
/// # Errors
/// [`OcpError::NonFinite`].
pub fn check_finite(what: &str, values: &[f64]) -> Result<(), OcpError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(OcpError::NonFinite {
            what: what.into(),
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}
