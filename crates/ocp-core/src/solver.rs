//! The solver capability and what a solve returns.

use serde::{Deserialize, Serialize};

use crate::{InitialGuess, Metrics, Observer, Problem, Trajectory};

/// Why a solve ended: the reasons every solver has. A solver's own account of a stall (which part failed)
/// is in its [`Solution::metrics`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The solver's convergence test was met.
    Converged,
    /// The iteration limit was reached.
    MaxIterations,
    /// The solver could make no further progress (e.g. DDP with its regularisation at the maximum).
    Stalled,
}

impl StopReason {
    /// A sentence for people.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Converged => "converged: the convergence test was met",
            Self::MaxIterations => "iteration limit reached",
            Self::Stalled => "stalled: no further progress possible",
        }
    }
}

/// The result of a solve: what every solver has, and the solver's own numbers in [`Solution::metrics`]. A
/// solve that fails to converge still returns its last iterate.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Last accepted iterate.
    pub trajectory: Trajectory,
    /// Total cost of `trajectory` (as the solver accounts it).
    pub cost: f64,
    /// Completed iterations (the number of observer calls).
    pub iterations: usize,
    /// Whether the convergence test was met.
    pub converged: bool,
    /// Why the solve ended.
    pub reason: StopReason,
    /// The solver's own statistics at the end, by name (documented by the solver).
    pub metrics: Metrics,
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
