//! Crocoddyl's cart-pole example as a family.

use dynamics::crocoddyl_cartpole_problem;
use ocp_core::nalgebra::DVector;
use ocp_core::{Problem, Solution};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{MomError, ProblemFamily};

/// Crocoddyl's cart-pole example (`crocoddyl-cartpole`): upright at `theta = 0`, 100 knots. Starts are uniform
/// in a box around rest; the generation guess is the cold start (zero force); a solution is kept when it
/// converged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CrocoddylCartpoleFamily {
    /// Half-widths of the start box around 0 in `(x, theta, xdot, thetadot)`.
    pub start_box: [f64; 4],
    /// Running knots.
    pub horizon: usize,
}

impl Default for CrocoddylCartpoleFamily {
    fn default() -> Self {
        Self {
            start_box: [0.5, std::f64::consts::PI, 0.5, 0.5],
            horizon: 100,
        }
    }
}

impl ProblemFamily for CrocoddylCartpoleFamily {
    fn name(&self) -> &str {
        "crocoddyl-cartpole"
    }

    fn description(&self) -> String {
        format!(
            "Crocoddyl's cart-pole, {} knots; starts uniform in +-{:?}; cold guess (zero force); kept when converged",
            self.horizon, self.start_box
        )
    }

    fn settings(&self) -> Result<String, MomError> {
        super::settings_json(self.name(), self)
    }

    fn nx(&self) -> usize {
        4
    }

    fn nu(&self) -> usize {
        1
    }

    fn problem(&self, x0: &[f64]) -> Result<Problem, MomError> {
        super::check_start(self.name(), 4, x0)?;
        Ok(crocoddyl_cartpole_problem(
            DVector::from_row_slice(x0),
            self.horizon,
        )?)
    }

    fn cold_control(&self) -> DVector<f64> {
        DVector::zeros(1)
    }

    fn sample_start(&self, rng: &mut ChaCha8Rng) -> Vec<f64> {
        super::sample_box(&self.start_box, rng)
    }

    fn accept(&self, _problem: &Problem, solution: &Solution) -> bool {
        solution.converged
    }
}
