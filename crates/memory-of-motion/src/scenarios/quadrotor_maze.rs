//! The paper's quadrotor maze family: starts in the negative octant, RRT-Connect initial guesses.

use std::sync::Arc;

use dynamics::{Maze, MazeTask, quadrotor_maze_problem};
use ocp_core::nalgebra::DVector;
use ocp_core::{InitialGuess, Problem, Solution};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::rrt_connect::{RrtParams, resample, rrt_connect, shortcut};
use crate::{MomError, Scenario};

/// The quadrotor maze family.
#[derive(Debug, Clone)]
pub struct QuadrotorMazeScenario {
    /// The obstacles and the body.
    pub maze: Arc<Maze>,
    /// The optimal control problem's settings.
    pub task: MazeTask,
    /// Start positions are uniform in this box (the paper: [-3.25, -0.25]^3), resampled while colliding.
    pub start_lower: [f64; 3],
    /// Upper corner of the start box.
    pub start_upper: [f64; 3],
    /// Planner settings.
    pub rrt: RrtParams,
    /// Standard deviation of the noise added to the hover thrusts of the initial guess (N).
    pub control_noise_std: f64,
    /// A solution is kept when no thrust exceeds this (N)...
    pub max_thrust: f64,
    /// ... the final position is within this distance of the goal (m) ...
    pub goal_tolerance: f64,
    // ... and no knot collides.
}

impl Default for QuadrotorMazeScenario {
    fn default() -> Self {
        Self {
            maze: Arc::new(Maze::paper()),
            task: MazeTask::default(),
            start_lower: [-3.25; 3],
            start_upper: [-0.25; 3],
            rrt: RrtParams::default(),
            control_noise_std: 0.01,
            max_thrust: 5.1,
            goal_tolerance: 0.02,
        }
    }
}

impl QuadrotorMazeScenario {
    fn goal_position(&self) -> [f64; 3] {
        let g = &self.task.quadrotor.goal;
        [g[0], g[1], g[2]]
    }

    /// Whether a position (at zero attitude) is free of obstacles.
    pub fn position_free(&self, q: &[f64; 3]) -> bool {
        !self.maze.collides(*q, [0.0; 3])
    }

    /// Whether any knot of a state trajectory collides.
    pub fn trajectory_collides(&self, xs: &[DVector<f64>]) -> bool {
        xs.iter()
            .any(|x| self.maze.collides([x[0], x[1], x[2]], [x[3], x[4], x[5]]))
    }

    /// The RRT-Connect initial guess from `x0`: the smoothed path resampled to the horizon's knots, zero
    /// attitude and velocities, hover thrusts plus Gaussian noise.
    ///
    /// # Errors
    /// [`MomError::InvalidInput`] naming the planner's failure (start in collision, no path in budget).
    pub fn plan_guess(
        &self,
        problem: &Problem,
        rng: &mut ChaCha8Rng,
    ) -> Result<InitialGuess, MomError> {
        let x0 = problem.x0();
        let start = [x0[0], x0[1], x0[2]];
        let free = |q: &[f64; 3]| self.position_free(q);
        let path = rrt_connect(start, self.goal_position(), &free, &self.rrt, rng)
            .map_err(|e| MomError::InvalidInput(format!("planning from {start:?}: {e}")))?;
        let path = shortcut(&path, &free, &self.rrt, rng);
        let knots = resample(&path, problem.horizon() + 1);
        let xs = knots
            .iter()
            .map(|p| {
                let mut x = DVector::zeros(12);
                x[0] = p[0];
                x[1] = p[1];
                x[2] = p[2];
                x
            })
            .collect();
        let hover = self.task.quadrotor.params.hover_thrust();
        let noise = Normal::new(0.0, self.control_noise_std)
            .map_err(|e| MomError::InvalidInput(format!("control noise: {e}")))?;
        let us = (0..problem.horizon())
            .map(|_| DVector::from_fn(4, |_, _| hover + noise.sample(rng)))
            .collect();
        Ok(InitialGuess::from_states_controls(problem, xs, us, false)?)
    }
}

impl Scenario for QuadrotorMazeScenario {
    fn system(&self) -> String {
        "quadrotor-maze".into()
    }

    fn description(&self) -> String {
        format!(
            "paper quadrotor maze; starts uniform in {:?}..{:?} (resampled while colliding); RRT-Connect guess with hover thrust + N(0, {}^2); kept when max thrust <= {}, final position within {} m of the goal and no knot collides",
            self.start_lower,
            self.start_upper,
            self.control_noise_std,
            self.max_thrust,
            self.goal_tolerance
        )
    }

    fn sample_start(&self, rng: &mut ChaCha8Rng) -> Vec<f64> {
        let mut p = [0.0; 3];
        for _ in 0..10_000 {
            p = std::array::from_fn(|i| rng.random_range(self.start_lower[i]..self.start_upper[i]));
            if self.position_free(&p) {
                break;
            }
        }
        let mut x = vec![0.0; 12];
        x[..3].copy_from_slice(&p);
        x
    }

    fn problem(&self, x0: &[f64]) -> Result<Problem, MomError> {
        if x0.len() != 12 {
            return Err(MomError::InvalidInput(format!(
                "x0 has {} entries, the quadrotor has 12 states",
                x0.len()
            )));
        }
        if self
            .maze
            .collides([x0[0], x0[1], x0[2]], [x0[3], x0[4], x0[5]])
        {
            return Err(MomError::InvalidInput(format!(
                "the start {:?} is inside an obstacle",
                &x0[..3]
            )));
        }
        Ok(quadrotor_maze_problem(
            DVector::from_row_slice(x0),
            Arc::clone(&self.maze),
            &self.task,
        )?)
    }

    fn initial_guess(
        &self,
        problem: &Problem,
        rng: &mut ChaCha8Rng,
    ) -> Result<Option<InitialGuess>, MomError> {
        // A planner failure is a recorded rejection, not an error.
        Ok(self.plan_guess(problem, rng).ok())
    }

    fn accept(&self, _problem: &Problem, solution: &Solution) -> bool {
        let xs = &solution.trajectory.xs;
        let g = self.goal_position();
        let reached = xs.last().is_some_and(|x| {
            ((x[0] - g[0]).powi(2) + (x[1] - g[1]).powi(2) + (x[2] - g[2]).powi(2)).sqrt()
                <= self.goal_tolerance
        });
        let thrust_ok = solution
            .trajectory
            .us
            .iter()
            .all(|u| u.iter().all(|&v| v <= self.max_thrust));
        reached && thrust_ok && !self.trajectory_collides(xs)
    }
}
