//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong in this crate.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum HomologyClusterError {
    /// From the distance computations (shapes, non-finite input, memory cap, joins, ...).
    #[error(transparent)]
    Distance(#[from] traj_distance::TrajDistanceError),
    /// From the persistent homology computation (ripser-rs).
    #[error(transparent)]
    Persistence(#[from] ripser_rs::RipserError),
    /// An option has an invalid value.
    #[error("invalid option `{name}`: {reason}")]
    InvalidOption {
        /// The option's name.
        name: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// A distance in a precomputed matrix is NaN (index in condensed storage).
    #[error("distance at condensed index {index} (between items {i} and {j}) is NaN")]
    NanDistance {
        /// Index in condensed storage.
        index: usize,
        /// Row.
        i: usize,
        /// Column.
        j: usize,
    },
    /// A birth or death value is NaN.
    #[error("interval {index} has a NaN birth or death")]
    NanInterval {
        /// Index of the interval.
        index: usize,
    },
    /// Drawing or writing a plot failed.
    #[error("plot `{path}`: {reason}")]
    Plot {
        /// Output path.
        path: String,
        /// What failed.
        reason: String,
    },
}
