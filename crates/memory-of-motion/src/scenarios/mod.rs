//! The problem families of the paper's experiments, as [`crate::Scenario`]s.

mod cartpole;
mod quadrotor_maze;

pub use cartpole::CartpoleScenario;
pub use quadrotor_maze::QuadrotorMazeScenario;
