//! The crate's error type.

use thiserror::Error;

/// Which end of the trajectories a join refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// The first knot (and first segment).
    Start,
    /// The last knot (and last segment).
    End,
}

impl std::fmt::Display for End {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            End::Start => write!(f, "start"),
            End::End => write!(f, "end"),
        }
    }
}

/// Everything that can go wrong in this crate.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum TrajDistanceError {
    /// Fewer than two trajectories.
    #[error("need at least 2 trajectories, got {n_trajectories}")]
    TooFewTrajectories {
        /// Number of trajectories given.
        n_trajectories: usize,
    },
    /// A trajectory (or polyline) has fewer than two knots.
    #[error("trajectory {trajectory} has {n_knots} knots; at least 2 are needed")]
    TooFewKnots {
        /// Index of the offending trajectory.
        trajectory: usize,
        /// Its number of knots.
        n_knots: usize,
    },
    /// Zero dimensions.
    #[error("trajectories need at least 1 dimension")]
    NoDims,
    /// The data length does not match N x T x M.
    #[error(
        "data has {got} values but {n_trajectories} x {n_knots} x {n_dims} = {expected} were expected"
    )]
    LengthMismatch {
        /// Number of trajectories.
        n_trajectories: usize,
        /// Number of knots per trajectory.
        n_knots: usize,
        /// Number of dimensions.
        n_dims: usize,
        /// Expected number of values.
        expected: usize,
        /// Number of values given.
        got: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("non-finite value {value} at trajectory {trajectory}, knot {knot}, dim {dim}")]
    NonFinite {
        /// Trajectory index.
        trajectory: usize,
        /// Knot index.
        knot: usize,
        /// Dimension index.
        dim: usize,
        /// The offending value.
        value: f64,
    },
    /// An option has an invalid value.
    #[error("invalid option `{name}`: {reason}")]
    InvalidOption {
        /// The option's name.
        name: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// The matrix would need more memory than the configured cap.
    #[error(
        "distance matrix of {n_items} items needs {bytes} bytes ({:.2} GiB), above the cap of {max_bytes} bytes ({:.2} GiB)",
        *bytes as f64 / 1073741824.0,
        *max_bytes as f64 / 1073741824.0
    )]
    MatrixTooLarge {
        /// Number of rows (segments or trajectories).
        n_items: usize,
        /// Bytes the condensed matrix would need.
        bytes: u128,
        /// The configured cap in bytes.
        max_bytes: u64,
    },
    /// `JoinMode::Yes` was asked but two trajectories do not share that end.
    #[error(
        "trajectories {i} and {j} do not share their {end} point: distance {distance:e} > tolerance {tolerance:e}"
    )]
    EndsNotShared {
        /// Which end.
        end: End,
        /// First trajectory.
        i: usize,
        /// Second trajectory.
        j: usize,
        /// Euclidean distance between their end points.
        distance: f64,
        /// The absolute tolerance used.
        tolerance: f64,
    },
    /// Two points of one knot of an interaction mesh coincide (zero distance), so the inverse-distance weight
    /// between them is undefined. `i < j` is the first such pair in lexicographic order of the first such knot.
    /// For the single-knot methods of [`crate::InteractionMesh`], `trajectory` and `knot` are 0.
    #[error(
        "points {i} and {j} coincide at trajectory {trajectory}, knot {knot}: the interaction-mesh weight is undefined"
    )]
    CoincidentPoints {
        /// Trajectory index.
        trajectory: usize,
        /// Knot index.
        knot: usize,
        /// First point (the smaller index).
        i: usize,
        /// Second point.
        j: usize,
    },
    /// A caller-provided slice has the wrong length.
    #[error("`{what}` has length {got}, expected {expected}")]
    BufferLength {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// The local thread pool could not be built.
    #[error("could not build a thread pool: {0}")]
    ThreadPool(String),
}
