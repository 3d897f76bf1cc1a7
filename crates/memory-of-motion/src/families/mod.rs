//! The paper's problem families, as [`crate::ProblemFamily`] implementations.
//!
//! - [`CartpoleFamily`] (`paper-cartpole`): the cart-pole swing-up, random or zero starts, clustered in SO(2)
//!   form;
//! - [`QuadrotorMazeFamily`] (`quadrotor-maze`): the quadrotor through the maze, RRT-Connect initial guesses;
//! - [`PaperQuadrotorFamily`] (`paper-quadrotor`): the quadrotor without obstacles;
//! - [`CrocoddylCartpoleFamily`] (`crocoddyl-cartpole`): Crocoddyl's cart-pole example;
//! - [`HumanoidReachFamily`] (`humanoid-reach`): the humanoid's kinematic reach behind the bar, joint
//!   RRT-Connect initial guesses (beyond the paper).

mod crocoddyl_cartpole;
mod humanoid_reach;
mod paper_cartpole;
mod paper_quadrotor;
mod quadrotor_maze;

pub use crocoddyl_cartpole::CrocoddylCartpoleFamily;
pub use humanoid_reach::{HumanoidReachFamily, HumanoidReachSettings};
pub use paper_cartpole::CartpoleFamily;
pub use paper_quadrotor::PaperQuadrotorFamily;
pub use quadrotor_maze::{
    Formulation, QuadrotorMazeFamily, QuadrotorMazeSettings, authors_solver_params,
};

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

/// A family's settings as JSON (what [`crate::ProblemFamily::settings`] records).
pub(crate) fn settings_json<T: serde::Serialize>(
    family: &str,
    settings: &T,
) -> Result<String, MomError> {
    serde_json::to_string(settings).map_err(|e| MomError::BadSettings {
        family: family.to_owned(),
        message: e.to_string(),
    })
}

/// A start uniform in the box `+-half_widths` around 0 (a zero half-width gives 0).
pub(crate) fn sample_box(half_widths: &[f64], rng: &mut rand_chacha::ChaCha8Rng) -> Vec<f64> {
    use rand::RngExt;
    half_widths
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
