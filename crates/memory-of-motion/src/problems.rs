//! The named problems of the paper, as the command line knows them.

use std::sync::Arc;

use dynamics::{
    CartpoleTask, QuadrotorTask, crocoddyl_cartpole_problem, paper_cartpole_problem,
    paper_quadrotor_problem,
};
use ocp_core::nalgebra::DVector;
use ocp_core::{ControlBounds, Problem, RunningModel};

use crate::MomError;

/// A problem family with a start-state parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ProblemKind {
    /// The paper's cart-pole swing-up (4 states, 1 control, 49 knots, |u| <= 10).
    PaperCartpole,
    /// The paper's quadrotor without obstacles (12 states, 4 thrusts in [0, 5], 49 knots).
    PaperQuadrotor,
    /// Crocoddyl's cart-pole example (theta = 0 upright, 100 knots).
    CrocoddylCartpole,
}

impl ProblemKind {
    /// Every kind, in the order the command line lists them.
    pub const ALL: [ProblemKind; 3] = [
        Self::PaperCartpole,
        Self::PaperQuadrotor,
        Self::CrocoddylCartpole,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::PaperCartpole => "paper-cartpole",
            Self::PaperQuadrotor => "paper-quadrotor",
            Self::CrocoddylCartpole => "crocoddyl-cartpole",
        }
    }

    /// Parses a command-line name.
    ///
    /// # Errors
    /// [`MomError::InvalidInput`] listing the known names.
    pub fn from_name(name: &str) -> Result<Self, MomError> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| {
                let known: Vec<_> = Self::ALL.iter().map(|k| k.name()).collect();
                MomError::InvalidInput(format!(
                    "unknown problem `{name}` (known: {})",
                    known.join(", ")
                ))
            })
    }

    /// State dimension.
    pub fn nx(self) -> usize {
        match self {
            Self::PaperCartpole | Self::CrocoddylCartpole => 4,
            Self::PaperQuadrotor => 12,
        }
    }

    /// Control dimension.
    pub fn nu(self) -> usize {
        match self {
            Self::PaperCartpole | Self::CrocoddylCartpole => 1,
            Self::PaperQuadrotor => 4,
        }
    }

    /// The control of the cold start: zero force for the cart-poles, hover thrust (1.22625 N) for the
    /// quadrotor.
    pub fn cold_control(self) -> DVector<f64> {
        match self {
            Self::PaperCartpole | Self::CrocoddylCartpole => DVector::zeros(1),
            Self::PaperQuadrotor => {
                DVector::from_element(4, QuadrotorTask::default().params.hover_thrust())
            }
        }
    }

    /// The problem from start state `x0`.
    ///
    /// # Errors
    /// [`MomError::Ocp`] for an `x0` of the wrong dimension or with non-finite entries.
    pub fn build(self, x0: &[f64]) -> Result<Problem, MomError> {
        if x0.len() != self.nx() {
            return Err(MomError::InvalidInput(format!(
                "x0 has {} entries but {} has {} states",
                x0.len(),
                self.name(),
                self.nx()
            )));
        }
        let x0 = DVector::from_row_slice(x0);
        Ok(match self {
            Self::PaperCartpole => paper_cartpole_problem(x0, &CartpoleTask::default())?,
            Self::PaperQuadrotor => paper_quadrotor_problem(x0, &QuadrotorTask::default())?,
            Self::CrocoddylCartpole => crocoddyl_cartpole_problem(x0, 100)?,
        })
    }
}

/// The same problem with other control bounds on every knot.
///
/// # Errors
/// [`MomError::Ocp`] when the bounds do not fit the problem.
pub fn with_bounds(problem: &Problem, bounds: ControlBounds) -> Result<Problem, MomError> {
    let running = problem
        .running()
        .iter()
        .map(|m| {
            RunningModel::new(
                Arc::clone(&m.dynamics),
                Arc::clone(&m.cost),
                Some(bounds.clone()),
            )
        })
        .collect();
    Ok(Problem::new(
        problem.x0().clone(),
        running,
        Arc::clone(problem.terminal()),
    )?)
}
