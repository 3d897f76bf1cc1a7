//! The paper's cart-pole swing-up family: random or zero start states, random initial controls.

use std::f64::consts::PI;

use dynamics::CartpoleTask;
use ocp_core::nalgebra::DVector;
use ocp_core::{InitialGuess, Problem, Solution};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use crate::{MomError, ProblemKind, Scenario};

/// The cart-pole swing-up family.
#[derive(Debug, Clone, PartialEq)]
pub struct CartpoleScenario {
    /// Half-widths of the start box around 0 in `(x, theta, xdot, thetadot)`; all zero for the zero start.
    pub start_box: [f64; 4],
    /// Initial controls are uniform in `[-r, r]` (N), rolled out from the start.
    pub init_control_range: f64,
    /// A solution is kept when its terminal cost is below this.
    pub terminal_cost_max: f64,
}

impl CartpoleScenario {
    /// The paper's random starts: uniform in +-(1 m, pi rad, 1 m/s, pi/2 rad/s), initial controls in
    /// +-0.5 N, kept when the terminal cost is below 0.1.
    pub fn random_starts() -> Self {
        Self {
            start_box: [1.0, PI, 1.0, PI / 2.0],
            init_control_range: 0.5,
            terminal_cost_max: 0.1,
        }
    }

    /// The zero-start set: `x0 = 0`, initial controls in +-5 N, kept when the terminal cost is below 1.
    pub fn zero_start() -> Self {
        Self {
            start_box: [0.0; 4],
            init_control_range: 5.0,
            terminal_cost_max: 1.0,
        }
    }

    /// Checks the settings.
    ///
    /// # Errors
    /// [`MomError::InvalidInput`] for negative or non-finite values.
    pub fn check(&self) -> Result<(), MomError> {
        let ok = |v: f64| v >= 0.0 && v.is_finite();
        if !self.start_box.iter().all(|&v| ok(v))
            || !ok(self.init_control_range)
            || !ok(self.terminal_cost_max)
        {
            return Err(MomError::InvalidInput(format!(
                "invalid cart-pole scenario settings: {self:?}"
            )));
        }
        Ok(())
    }
}

impl Scenario for CartpoleScenario {
    fn system(&self) -> String {
        ProblemKind::PaperCartpole.name().into()
    }

    fn description(&self) -> String {
        format!(
            "paper cart-pole; starts uniform in +-{:?}; initial controls uniform in +-{} N (rolled out); kept when converged, terminal cost < {} and |u| <= {}",
            self.start_box,
            self.init_control_range,
            self.terminal_cost_max,
            CartpoleTask::default().u_max
        )
    }

    fn sample_start(&self, rng: &mut ChaCha8Rng) -> Vec<f64> {
        self.start_box
            .iter()
            .map(|&h| {
                if h > 0.0 {
                    rng.random_range(-h..h)
                } else {
                    0.0
                }
            })
            .collect()
    }

    fn problem(&self, x0: &[f64]) -> Result<Problem, MomError> {
        ProblemKind::PaperCartpole.build(x0)
    }

    fn initial_guess(
        &self,
        problem: &Problem,
        rng: &mut ChaCha8Rng,
    ) -> Result<Option<InitialGuess>, MomError> {
        let r = self.init_control_range;
        let us = (0..problem.horizon())
            .map(|_| {
                DVector::from_element(
                    1,
                    if r > 0.0 {
                        rng.random_range(-r..r)
                    } else {
                        0.0
                    },
                )
            })
            .collect();
        Ok(Some(InitialGuess::from_controls(problem, us)?))
    }

    fn accept(&self, problem: &Problem, solution: &Solution) -> bool {
        let u_max = CartpoleTask::default().u_max;
        let xs = &solution.trajectory.xs;
        solution.converged
            && xs
                .last()
                .is_some_and(|x| problem.terminal().value(x) < self.terminal_cost_max)
            && solution
                .trajectory
                .us
                .iter()
                .all(|u| u.iter().all(|v| v.abs() <= u_max))
    }
}
