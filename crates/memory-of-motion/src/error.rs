//! The error type of this crate.

use std::path::PathBuf;

/// Errors of the memory-of-motion pipeline.
#[derive(Debug, thiserror::Error)]
pub enum MomError {
    /// A system could not be built.
    #[error(transparent)]
    Dynamics(#[from] dynamics::DynamicsError),
    /// A problem, bound or guess is invalid.
    #[error(transparent)]
    Ocp(#[from] ocp_core::OcpError),
    /// The solver refused its input.
    #[error(transparent)]
    Solver(#[from] boxfddp::BoxFddpError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A file is not what it should be (bad JSON, wrong shape, another format or version).
    #[error("{path}: {message}")]
    BadFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A command-line or API input is invalid.
    #[error("{0}")]
    InvalidInput(String),
}
