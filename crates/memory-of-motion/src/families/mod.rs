//! The paper's problem families, as [`crate::ProblemFamily`] implementations.
//!
//! - [`CartpoleFamily`] (`paper-cartpole`): the cart-pole swing-up, random or zero starts, clustered in SO(2)
//!   form;
//! - [`QuadrotorMazeFamily`] (`quadrotor-maze`): the quadrotor through the maze, RRT-Connect initial guesses;
//! - [`PaperQuadrotorFamily`] (`paper-quadrotor`): the quadrotor without obstacles;
//! - [`CrocoddylCartpoleFamily`] (`crocoddyl-cartpole`): Crocoddyl's cart-pole example.

mod crocoddyl_cartpole;
mod paper_cartpole;
mod paper_quadrotor;
mod quadrotor_maze;

pub use crocoddyl_cartpole::CrocoddylCartpoleFamily;
pub use paper_cartpole::CartpoleFamily;
pub use paper_quadrotor::PaperQuadrotorFamily;
pub use quadrotor_maze::{QuadrotorMazeFamily, QuadrotorMazeSettings};

use crate::MomError;

/// Refuses an `x0` of the wrong length or with non-finite entries.
pub(crate) fn check_start(family: &str, nx: usize, x0: &[f64]) -> Result<(), MomError> {
    if x0.len() != nx {
        return Err(MomError::StartDimension {
            family: family.to_owned(),
            expected: nx,
            got: x0.len(),
        });
    }
    ocp_core::check_finite("x0", x0)?;
    Ok(())
}
