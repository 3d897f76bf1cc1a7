//! The problem families of the paper's experiments, as [`crate::Scenario`]s.

mod cartpole;

pub use cartpole::CartpoleScenario;
