//! The solver capability and what a solve returns.

use serde::{Deserialize, Serialize};

use crate::{InitialGuess, Observer, Problem, Trajectory};

/// Why a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The stopping criterion fell below its threshold after a step from a feasible iterate.
    Converged,
    /// The iteration limit was reached.
    MaxIterations,
    /// The backward pass kept failing (Cholesky failure or non-finite values) until the regularisation hit
    /// its maximum.
    BackwardPassFailed,
    /// Line searches kept failing (tiny or rejected steps, or non-finite rollouts) until the regularisation
    /// hit its maximum.
    RegularisationLimit,
}

impl StopReason {
    /// A sentence for people.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Converged => "converged: expected improvement below the stopping threshold",
            Self::MaxIterations => "iteration limit reached",
            Self::BackwardPassFailed => {
                "backward pass failed (non-positive-definite Quu or non-finite values) with the regularisation at its maximum"
            }
            Self::RegularisationLimit => {
                "line search failed repeatedly (tiny steps or non-finite rollouts) with the regularisation at its maximum"
            }
        }
    }
}

/// The result of a solve. A solve that fails to converge still returns its last iterate.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Last accepted iterate.
    pub trajectory: Trajectory,
    /// Total cost of `trajectory` (as the solver accounts it, gaps aside).
    pub cost: f64,
    /// Completed iterations (the number of observer calls).
    pub iterations: usize,
    /// Whether the stopping criterion was met.
    pub converged: bool,
    /// Last value of the stopping criterion.
    pub stop: f64,
    /// Why the solve ended.
    pub reason: StopReason,
    /// Regularisation at the end.
    pub preg: f64,
    /// Largest gap (infinity norm) at the last linearisation point.
    pub ffeas: f64,
}

/// A trajectory optimiser.
pub trait Solver {
    /// The solver's error type (invalid input; a non-converged solve is not an error).
    type Error: std::error::Error;

    /// Solves `problem` from `guess`, reporting each completed iteration to `observer`.
    ///
    /// # Errors
    /// When the guess does not fit the problem.
    fn solve(
        &mut self,
        problem: &Problem,
        guess: &InitialGuess,
        observer: &mut dyn Observer,
    ) -> Result<Solution, Self::Error>;
}
