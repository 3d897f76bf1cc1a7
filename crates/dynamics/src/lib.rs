//! # dynamics: the systems of the memory of motion
//!
//! Scope: concrete [`ocp_core::Dynamics`], [`ocp_core::Cost`] and [`ocp_core::TerminalCost`] models with
//! analytic first derivatives (dynamics) and exact Hessians (costs), and the problems built from them:
//!
//! - [`Pendulum`]: a torque-driven damped pendulum.
//! - [`Cartpole`]: the paper's cart-pole (EXOTica, explicit Euler, `theta = 0` hanging down), with
//!   [`paper_cartpole_problem`].
//! - [`Quadrotor`]: the paper's 12-D quadrotor with four rotor thrusts, with [`paper_quadrotor_problem`]
//!   (no obstacles yet).
//! - [`CrocoddylCartpole`]: Crocoddyl's own cart-pole example (symplectic Euler, `theta = 0` upright).
//! - [`Maze`]: the paper's quadrotor maze (three capsules through the origin), its collision penalty with
//!   gradients from parry3d contacts, and [`quadrotor_maze_problem`].
//!
//! Every derivative is checked against finite differences by property tests
//! (`tests/finite_differences.rs`).
//!
//! ```
//! use dynamics::{CartpoleTask, paper_cartpole_problem};
//! use ocp_core::{InitialGuess, nalgebra::DVector};
//!
//! let problem = paper_cartpole_problem(DVector::zeros(4), &CartpoleTask::default())?;
//! assert_eq!((problem.horizon(), problem.nx(), problem.nu()), (49, 4, 1));
//! // Hanging at rest with no force: the pole stays down, the terminal cost is 100 * (1 + 1)^2.
//! let guess = InitialGuess::from_controls(&problem, vec![DVector::zeros(1); 49])?;
//! assert_eq!(problem.cost(&guess.xs, &guess.us)?, 400.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod cartpole;
mod costs;
mod crocoddyl_cartpole;
mod error;
mod maze;
mod pendulum;
mod quadrotor;
mod segment_cylinder;

pub use cartpole::{
    Cartpole, CartpoleParams, CartpoleTask, CartpoleUprightCost, paper_cartpole_problem,
    so2_features,
};
pub use costs::{QuadraticRunningCost, QuadraticTerminalCost};
pub use crocoddyl_cartpole::{
    CrocoddylCartpole, CrocoddylCartpoleParams, crocoddyl_cartpole_problem,
};
pub use error::DynamicsError;
pub use maze::{
    AttitudeConvention, CollisionCost, CollisionJacobian, Maze, MazeRunningCost, MazeTask,
    MazeTerminalCost, ObstacleContact, quadrotor_maze_problem,
};
pub use pendulum::{Pendulum, PendulumParams, pendulum_swingup_problem};
pub use quadrotor::{Quadrotor, QuadrotorParams, QuadrotorTask, paper_quadrotor_problem};
