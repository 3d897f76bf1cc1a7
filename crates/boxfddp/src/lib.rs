//! # boxfddp: DDP, FDDP, BoxDDP and BoxFDDP with Crocoddyl 3.x semantics
//!
//! Scope: trajectory optimisation of [`ocp_core::Problem`]s by the DDP family ([`DdpSolver`], the member
//! chosen by [`DdpVariant`]), reproducing Crocoddyl 3.2.1's
//! `SolverDDP`, `SolverFDDP`, `SolverBoxDDP` and `SolverBoxFDDP` step for step (iteration counts and costs
//! match Crocoddyl's to ~1e-9 on the project's oracle problems):
//!
//! - gaps `fs` and feasibility (multiple shooting; a full step closes every gap);
//! - regularisation `preg` on `Quu` and `Vxx`, raised on failed backward passes and tiny steps, lowered on
//!   full steps;
//! - the projected-Newton box QP ([`BoxQp`]) for control bounds once the iterate is feasible;
//! - backtracking line search with the expected improvement including the gaps;
//! - the stopping rule `|d1 + d2/2| < th_stop` after a step from a feasible iterate;
//! - warm starts from states and controls, infeasible ones included ([`ocp_core::InitialGuess`]).
//!
//! That is [`SolverParams::crocoddyl`]. The project's default, [`SolverParams::new`] (and
//! [`DdpSolver::with_defaults`]), adds for the box variants what keeps warm-started solves from crawling near
//! active bounds: feedback only for controls away from their bounds, the guess's controls projected into them,
//! the box QP while infeasible, more regularisation after partial steps, and the dynamics' second-order terms
//! where the dynamics provide them ([`SecondOrderTerms`], [`ocp_core::Dynamics::contracted_hessian`]: DDP's
//! full Q function instead of Gauss-Newton's, so that steps near the optimum are full); an optional
//! stationarity (KKT) test ([`StationarityTest`]) stops at first-order optimal iterates. `docs/solver.md` and `docs/warmstart.md` give
//! the semantics and the measurements.
//!
//! Parameters are checked once ([`SolverParams::check`] gives [`ValidParams`]); all buffers live in a
//! workspace allocated at the first solve, so iterations allocate nothing.
//!
//! ```
//! use boxfddp::{DdpSolver, SolverParams, DdpVariant};
//! use dynamics::{CartpoleTask, paper_cartpole_problem};
//! use ocp_core::{InitialGuess, Recorder, Solver, nalgebra::DVector};
//!
//! // The paper's cart-pole from a random start, cold-started as in the paper's benchmark.
//! let x0 = DVector::from_row_slice(&[-0.5453279550656607, -1.1513413075988739, 1.1894618293309365, 0.5537203787921494]);
//! let problem = paper_cartpole_problem(x0, &CartpoleTask::default())?;
//! let guess = InitialGuess::cold(&problem, &DVector::zeros(1))?;
//! // Crocoddyl 3.2.1's BoxFDDP exactly (DdpSolver::with_defaults gives the project's default instead).
//! let mut solver = DdpSolver::new(SolverParams::crocoddyl(DdpVariant::BoxFddp).check()?);
//! let mut history = Recorder::default();
//! let solution = solver.solve(&problem, &guess, &mut history)?;
//! assert!(solution.converged);
//! assert_eq!(solution.iterations, 10); // Crocoddyl 3.2.1: 10 iterations
//! assert!((solution.cost - 279.80838871773614).abs() < 1e-8 * 279.8);
//! assert_eq!(history.history.len(), 10);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod backward_pass;
mod box_qp;
mod cholesky;
mod dense;
mod error;
mod forward_pass;
mod kkt;
mod params;
mod simd;
mod solver;
mod stats;
mod workspace;

pub use box_qp::{BoxQp, BoxQpFailure};
pub use error::BoxFddpError;
pub use params::{
    BoxQpParams, DdpVariant, SecondOrderTerms, SolverParams, StationarityTest, ValidParams,
};
pub use solver::DdpSolver;
pub use stats::{DdpIteration, DdpStall, DdpStats};

/// The solver's former name (it serves DDP, FDDP, BoxDDP and BoxFDDP alike, as [`DdpVariant`] chooses).
#[deprecated(note = "renamed `DdpSolver`")]
pub type BoxFddp = DdpSolver;

/// The variant enum's former name.
#[deprecated(note = "renamed `DdpVariant`")]
pub type Variant = DdpVariant;
