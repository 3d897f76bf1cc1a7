//! The error type of this crate.

/// Errors of the solvers: invalid parameters or an initial guess that does not fit the problem.
///
/// A solve that does not converge is *not* an error: it returns a [`ocp_core::Solution`] with
/// `converged == false` and the [`ocp_core::StopReason`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BoxFddpError {
    /// A solver parameter is out of range.
    #[error("invalid solver parameter {name} = {value}: {why}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is required.
        why: &'static str,
    },
    /// The initial guess does not fit the problem.
    #[error("invalid initial guess: {0}")]
    Guess(#[from] ocp_core::OcpError),
}
