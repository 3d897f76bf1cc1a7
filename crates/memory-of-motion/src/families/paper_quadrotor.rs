//! The paper's quadrotor without obstacles: starts in a box, cold guesses.

use dynamics::{QuadrotorTask, paper_quadrotor_problem};
use ocp_core::nalgebra::DVector;
use ocp_core::{Problem, Solution};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::{MomError, ProblemFamily};

/// The quadrotor of the paper without obstacles (`paper-quadrotor`): 12 states, 4 rotor forces in `[0, 5]`,
/// 49 knots, to hover at the goal. Starts are uniform in a box of positions at rest; the generation guess is
/// the cold start (hover thrust); a solution is kept when it converged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PaperQuadrotorFamily {
    /// Lower corner of the start positions.
    pub start_lower: [f64; 3],
    /// Upper corner of the start positions.
    pub start_upper: [f64; 3],
}

impl Default for PaperQuadrotorFamily {
    fn default() -> Self {
        Self {
            start_lower: [-3.25; 3],
            start_upper: [-0.25; 3],
        }
    }
}

impl ProblemFamily for PaperQuadrotorFamily {
    fn name(&self) -> &str {
        "paper-quadrotor"
    }

    fn description(&self) -> String {
        format!(
            "paper quadrotor without obstacles; starts at rest uniform in {:?}..{:?}; cold guess (hover thrust); kept when converged",
            self.start_lower, self.start_upper
        )
    }

    fn settings(&self) -> Result<String, MomError> {
        super::settings_json(self.name(), self)
    }

    fn nx(&self) -> usize {
        12
    }

    fn nu(&self) -> usize {
        4
    }

    fn problem(&self, x0: &[f64]) -> Result<Problem, MomError> {
        super::check_start(self.name(), 12, x0)?;
        Ok(paper_quadrotor_problem(
            DVector::from_row_slice(x0),
            &QuadrotorTask::default(),
        )?)
    }

    fn cold_control(&self) -> DVector<f64> {
        DVector::from_element(4, QuadrotorTask::default().params.hover_thrust())
    }

    fn sample_start(&self, rng: &mut ChaCha8Rng) -> Vec<f64> {
        let mut x = vec![0.0; 12];
        let bounds = self.start_lower.iter().zip(&self.start_upper);
        for (xi, (&lo, &hi)) in x.iter_mut().zip(bounds) {
            *xi = if lo < hi {
                rng.random_range(lo..hi)
            } else {
                lo
            };
        }
        x
    }

    fn accept(&self, _problem: &Problem, solution: &Solution) -> bool {
        solution.converged
    }
}
