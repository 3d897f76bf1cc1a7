//! State and control trajectories, and initial guesses for solvers.

use crate::{OcpError, Problem, check_finite};
use nalgebra::DVector;

/// A state trajectory `xs` (T + 1 states) and a control trajectory `us` (T controls).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// States at knots `0..=T`.
    pub xs: Vec<DVector<f64>>,
    /// Controls at knots `0..T`.
    pub us: Vec<DVector<f64>>,
}

impl Trajectory {
    /// The states as plain rows (for JSON and `.npy` output).
    pub fn xs_rows(&self) -> Vec<Vec<f64>> {
        self.xs.iter().map(|x| x.as_slice().to_vec()).collect()
    }

    /// The controls as plain rows.
    pub fn us_rows(&self) -> Vec<Vec<f64>> {
        self.us.iter().map(|u| u.as_slice().to_vec()).collect()
    }
}

/// What a solver starts from.
///
/// `xs` may be inconsistent with `us` (a multiple-shooting guess, with gaps); `is_feasible` says whether the
/// solver may treat the guess as gap-free (Crocoddyl's `is_feasible` flag).
#[derive(Debug, Clone, PartialEq)]
pub struct InitialGuess {
    /// State guess (T + 1 states).
    pub xs: Vec<DVector<f64>>,
    /// Control guess (T controls).
    pub us: Vec<DVector<f64>>,
    /// Whether `xs` is the rollout of `us` from `x0`.
    pub is_feasible: bool,
}

impl InitialGuess {
    /// The cold start: `x0` at every knot, the same control `u` at every knot, not feasible.
    ///
    /// # Errors
    /// [`OcpError::Dimension`] or [`OcpError::NonFinite`] for a bad `u`.
    pub fn cold(problem: &Problem, u: &DVector<f64>) -> Result<Self, OcpError> {
        let us = vec![u.clone(); problem.horizon()];
        check_controls(problem, &us)?;
        Ok(Self {
            xs: vec![problem.x0().clone(); problem.horizon() + 1],
            us,
            is_feasible: false,
        })
    }

    /// A control guess; the states are its rollout from `x0`, so the guess is feasible.
    ///
    /// # Errors
    /// As [`Problem::rollout`].
    pub fn from_controls(problem: &Problem, us: Vec<DVector<f64>>) -> Result<Self, OcpError> {
        let xs = problem.rollout(&us)?;
        if let Some((t, x)) = xs
            .iter()
            .enumerate()
            .find(|(_, x)| x.iter().any(|v| !v.is_finite()))
        {
            check_finite(&format!("rollout xs[{t}]"), x.as_slice())?;
        }
        Ok(Self {
            xs,
            us,
            is_feasible: true,
        })
    }

    /// A state and control guess, checked against the problem; `is_feasible` as given.
    ///
    /// # Errors
    /// [`OcpError::Dimension`] or [`OcpError::NonFinite`], naming the knot and entry.
    pub fn from_states_controls(
        problem: &Problem,
        xs: Vec<DVector<f64>>,
        us: Vec<DVector<f64>>,
        is_feasible: bool,
    ) -> Result<Self, OcpError> {
        let guess = Self {
            xs,
            us,
            is_feasible,
        };
        guess.check(problem)?;
        Ok(guess)
    }

    /// Checks lengths, dimensions and finiteness against a problem.
    ///
    /// # Errors
    /// [`OcpError::Dimension`] or [`OcpError::NonFinite`].
    pub fn check(&self, problem: &Problem) -> Result<(), OcpError> {
        check_states(problem, &self.xs)?;
        check_controls(problem, &self.us)
    }
}

fn check_len(what: &str, expected: usize, got: usize) -> Result<(), OcpError> {
    if expected == got {
        Ok(())
    } else {
        Err(OcpError::Dimension {
            what: what.into(),
            expected,
            got,
        })
    }
}

pub(crate) fn check_states(problem: &Problem, xs: &[DVector<f64>]) -> Result<(), OcpError> {
    check_len("number of states", problem.horizon() + 1, xs.len())?;
    for (t, x) in xs.iter().enumerate() {
        let what = format!("xs[{t}]");
        check_len(&what, problem.nx(), x.len())?;
        check_finite(&what, x.as_slice())?;
    }
    Ok(())
}

pub(crate) fn check_controls(problem: &Problem, us: &[DVector<f64>]) -> Result<(), OcpError> {
    check_len("number of controls", problem.horizon(), us.len())?;
    for (t, u) in us.iter().enumerate() {
        let what = format!("us[{t}]");
        check_len(&what, problem.nu(), u.len())?;
        check_finite(&what, u.as_slice())?;
    }
    Ok(())
}
