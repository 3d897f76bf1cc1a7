//! The paper's quadrotor maze family: starts in the negative octant, RRT-Connect initial guesses.

use std::sync::Arc;

use boxfddp::{DdpVariant, SolverParams};
use dynamics::{Maze, MazeTask, quadrotor_maze_problem};
use homology_cluster::ClusterOptions;
use ocp_core::nalgebra::DVector;
use ocp_core::{InitialGuess, Problem, Solution};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};
use traj_distance::Preprocess;

use crate::rrt_connect::{RrtParams, resample, rrt_connect, shortcut};
use crate::{MomError, ProblemFamily};

/// The authors' success rule for the warm-start benchmark: a final cost below this.
pub const MAZE_SUCCESS_COST: f64 = 100.0;
/// Trajectories kept for the persistent homology by default (every s-th so that about this many remain).
const FILTRATION_TRAJECTORIES: usize = 100;

/// Which formulation of the maze a family solves (recorded in datasets as `"formulation"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Formulation {
    /// The project's: exact derivatives, the project's solver settings (the default).
    #[default]
    Exact,
    /// The authors' EXOTica problem, a fidelity mode for testing the paper's numbers, never the default:
    /// the collision task's coded Jacobian, EXOTica's control Jacobian (halved yaw entries), the body
    /// posed by the floating base's RPY joints ([`MazeTask::authors`], [`Maze::authors`]), and EXOTica's BoxFDDP settings of the paper's `quadrotor_maze.xml`
    /// ([`authors_solver_params`]).
    Authors,
}

impl Formulation {
    fn is_exact(&self) -> bool {
        *self == Self::Exact
    }
}

/// EXOTica's BoxFDDP as the paper's `quadrotor_maze.xml` configured it: regularisation from 0.1
/// (`RegularizationRate`), line-search steps `10^linspace(0, -3, 11)`, stopping when the squared norm of the
/// free control gradients falls below 1e-5 (`GradientToleranceConvergenceThreshold`) or the expected
/// improvement below 1e-5 (`GradientTolerance`), at most 1000 iterations; the regularisation schedule
/// (x10 / ÷10 after steps <= 0.01 / > 0.5) and step acceptance (0.1 descent, 2 ascent) are EXOTica's
/// defaults, which are Crocoddyl's. Not reproduced: EXOTica also adds the regularisation inside its box QP.
pub fn authors_solver_params() -> SolverParams {
    let mut p = SolverParams::crocoddyl(DdpVariant::BoxFddp);
    p.init_reg = Some(0.1);
    p.alphas = (0..11).map(|i| 10f64.powf(-0.3 * f64::from(i))).collect();
    p.th_stop = 1e-5;
    p.th_grad = 1e-5;
    p.max_iter = 1000;
    p
}

/// The settings of [`QuadrotorMazeFamily`] that datasets record (the maze and the OCP are the paper's).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct QuadrotorMazeSettings {
    /// Lower corner of the start box.
    pub start_lower: [f64; 3],
    /// Upper corner of the start box.
    pub start_upper: [f64; 3],
    /// Planner: sampling box lower corner.
    pub rrt_lower: [f64; 3],
    /// Planner: sampling box upper corner.
    pub rrt_upper: [f64; 3],
    /// Planner: longest edge (m).
    pub rrt_step: f64,
    /// Planner: collision-check spacing (m).
    pub rrt_edge_resolution: f64,
    /// Planner: samples before giving up.
    pub rrt_max_samples: usize,
    /// Planner: shortcut attempts.
    pub rrt_shortcut_attempts: usize,
    /// Noise on the hover thrusts of the initial guess (N).
    pub control_noise_std: f64,
    /// Largest thrust of a kept solution (N).
    pub max_thrust: f64,
    /// Goal tolerance of a kept solution (m).
    pub goal_tolerance: f64,
    /// The formulation (default: the project's exact one; recorded only when not).
    #[serde(skip_serializing_if = "Formulation::is_exact")]
    pub formulation: Formulation,
}

impl Default for QuadrotorMazeSettings {
    fn default() -> Self {
        QuadrotorMazeFamily::default().settings_struct()
    }
}

/// The quadrotor maze family (`quadrotor-maze`).
///
/// Clustering (the paper's "Quadrotor"): positions only (3-D), the persistent homology on every s-th
/// trajectory (about 100 remain) and every 2nd knot. Success in the warm-start benchmark is the authors'
/// final cost below 100; the strict rule is the dataset's acceptance rule.
#[derive(Debug, Clone)]
pub struct QuadrotorMazeFamily {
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
    /// The formulation (the maze and the task must match it: [`QuadrotorMazeFamily::authors`] builds the
    /// authors').
    pub formulation: Formulation,
}

impl Default for QuadrotorMazeFamily {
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
            formulation: Formulation::Exact,
        }
    }
}

impl QuadrotorMazeFamily {
    /// The maze as the authors solved it ([`Formulation::Authors`]), a fidelity mode: the same starts,
    /// planner, acceptance and success rules as [`QuadrotorMazeFamily::default`].
    pub fn authors() -> Self {
        Self::default().with_formulation(Formulation::Authors)
    }

    /// The same family under another formulation (its maze and task switched with it).
    #[must_use]
    pub fn with_formulation(mut self, formulation: Formulation) -> Self {
        self.formulation = formulation;
        let (maze, task) = match formulation {
            Formulation::Exact => (Maze::paper(), MazeTask::default()),
            Formulation::Authors => (Maze::authors(), MazeTask::authors()),
        };
        self.maze = Arc::new(maze);
        self.task = MazeTask {
            quadrotor: self.task.quadrotor.clone(),
            collision_weight: self.task.collision_weight,
            ..task
        };
        self
    }

    /// The paper's maze and OCP with recorded settings.
    ///
    /// # Errors
    /// [`MomError::BadSettings`] for an empty start box or non-positive planner settings.
    pub fn from_settings(s: QuadrotorMazeSettings) -> Result<Self, MomError> {
        let bad = |message: String| MomError::BadSettings {
            family: "quadrotor-maze".into(),
            message,
        };
        if (0..3)
            .any(|i| !(s.start_lower[i] < s.start_upper[i]) || !(s.rrt_lower[i] < s.rrt_upper[i]))
        {
            return Err(bad("a start or planner box is empty or not finite".into()));
        }
        let positive = s.rrt_step > 0.0 && s.rrt_edge_resolution > 0.0 && s.max_thrust > 0.0;
        let non_negative = s.control_noise_std >= 0.0 && s.goal_tolerance >= 0.0;
        let finite = s.control_noise_std.is_finite() && s.goal_tolerance.is_finite();
        if !(positive && non_negative && finite) {
            return Err(bad(format!("invalid values in {s:?}")));
        }
        Ok(Self {
            start_lower: s.start_lower,
            start_upper: s.start_upper,
            rrt: RrtParams {
                lower: s.rrt_lower,
                upper: s.rrt_upper,
                step: s.rrt_step,
                edge_resolution: s.rrt_edge_resolution,
                max_samples: s.rrt_max_samples,
                shortcut_attempts: s.rrt_shortcut_attempts,
            },
            control_noise_std: s.control_noise_std,
            max_thrust: s.max_thrust,
            goal_tolerance: s.goal_tolerance,
            ..Self::default().with_formulation(s.formulation)
        })
    }

    /// The recorded settings.
    pub fn settings_struct(&self) -> QuadrotorMazeSettings {
        QuadrotorMazeSettings {
            start_lower: self.start_lower,
            start_upper: self.start_upper,
            rrt_lower: self.rrt.lower,
            rrt_upper: self.rrt.upper,
            rrt_step: self.rrt.step,
            rrt_edge_resolution: self.rrt.edge_resolution,
            rrt_max_samples: self.rrt.max_samples,
            rrt_shortcut_attempts: self.rrt.shortcut_attempts,
            control_noise_std: self.control_noise_std,
            max_thrust: self.max_thrust,
            goal_tolerance: self.goal_tolerance,
            formulation: self.formulation,
        }
    }

    /// The clustering options on the positions with about `filtration_trajectories` trajectories in the
    /// persistent homology (every 2nd knot).
    pub fn cluster_options_with(
        &self,
        n_trajectories: usize,
        filtration_trajectories: usize,
    ) -> ClusterOptions {
        ClusterOptions {
            preprocess: Preprocess::new().dims(vec![0, 1, 2]),
            filtration_trajectory_stride: (n_trajectories / filtration_trajectories.max(1)).max(1),
            filtration_knot_stride: 2,
            ..ClusterOptions::default()
        }
    }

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
    /// [`MomError::Planning`] naming the planner's failure (start in collision, no path in budget).
    pub fn plan_guess(
        &self,
        problem: &Problem,
        rng: &mut ChaCha8Rng,
    ) -> Result<InitialGuess, MomError> {
        let x0 = problem.x0();
        let start = [x0[0], x0[1], x0[2]];
        let free = |q: &[f64; 3]| self.position_free(q);
        let path =
            rrt_connect(start, self.goal_position(), &free, &self.rrt, rng).map_err(|e| {
                MomError::Planning {
                    start,
                    message: e.to_string(),
                }
            })?;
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
        let noise =
            Normal::new(0.0, self.control_noise_std).map_err(|e| MomError::BadSettings {
                family: "quadrotor-maze".into(),
                message: format!("control noise: {e}"),
            })?;
        let us = (0..problem.horizon())
            .map(|_| DVector::from_fn(4, |_, _| hover + noise.sample(rng)))
            .collect();
        Ok(InitialGuess::from_states_controls(problem, xs, us, false)?)
    }
}

impl ProblemFamily for QuadrotorMazeFamily {
    fn name(&self) -> &str {
        "quadrotor-maze"
    }

    fn settings(&self) -> Result<String, MomError> {
        super::settings_json(self.name(), &self.settings_struct())
    }

    fn nx(&self) -> usize {
        12
    }

    fn nu(&self) -> usize {
        4
    }

    fn cold_control(&self) -> DVector<f64> {
        DVector::from_element(4, self.task.quadrotor.params.hover_thrust())
    }

    fn description(&self) -> String {
        format!(
            "paper quadrotor maze{}; starts uniform in {:?}..{:?} (resampled while colliding); RRT-Connect guess with hover thrust + N(0, {}^2); kept when max thrust <= {}, final position within {} m of the goal and no knot collides",
            match self.formulation {
                Formulation::Exact => "",
                Formulation::Authors =>
                    " in the authors' formulation (EXOTica's collision and control Jacobians and solver settings)",
            },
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
        super::check_start(self.name(), 12, x0)?;
        if self
            .maze
            .collides([x0[0], x0[1], x0[2]], [x0[3], x0[4], x0[5]])
        {
            return Err(MomError::StartInCollision {
                position: [x0[0], x0[1], x0[2]],
            });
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

    fn solver_params(&self) -> Option<SolverParams> {
        match self.formulation {
            Formulation::Exact => None,
            Formulation::Authors => Some(authors_solver_params()),
        }
    }

    fn in_collision(&self, solution: &Solution) -> Option<bool> {
        Some(self.trajectory_collides(&solution.trajectory.xs))
    }

    /// One attempt per start (one planned guess), as the authors.
    fn generation_params(&self) -> crate::GenerationParams {
        crate::GenerationParams {
            solutions_per_start: 1,
            max_attempts_per_start: 1,
            ..crate::GenerationParams::default()
        }
    }

    fn success(&self, _problem: &Problem, solution: &Solution) -> bool {
        solution.cost < MAZE_SUCCESS_COST
    }

    fn success_rules(&self) -> (String, String) {
        (
            format!("final cost < {MAZE_SUCCESS_COST}"),
            format!(
                "reaches the goal within {} m, no knot collides, thrust <= {} N",
                self.goal_tolerance, self.max_thrust
            ),
        )
    }

    fn cluster_options(&self, n_trajectories: usize) -> ClusterOptions {
        self.cluster_options_with(n_trajectories, FILTRATION_TRAJECTORIES)
    }
}
