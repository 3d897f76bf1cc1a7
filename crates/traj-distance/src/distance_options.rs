//! Options shared by the segment distance matrix and the pairwise trajectory distance.

use crate::join::JoinMode;

/// Default memory cap for one matrix: 4 GiB.
pub const DEFAULT_MAX_BYTES: u64 = 4 << 30;

/// Default join tolerance, relative to the data's scale ([`crate::Polylines::scale`], the bounding-box diagonal).
pub const DEFAULT_JOIN_REL_TOLERANCE: f64 = 1e-9;

/// Options for [`crate::segment_distance_matrix`] and [`crate::pairwise_trajectory_distances`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DistanceOptions {
    /// Join (distance 0) the first segments of trajectories that share their start point. Default `Auto`.
    pub join_starts: JoinMode,
    /// Join (distance 0) the last segments of trajectories that share their end point. Default `Auto`.
    pub join_ends: JoinMode,
    /// Two end points are "shared" when their Euclidean distance is `<= join_rel_tolerance * scale`, where `scale`
    /// is the diagonal of the bounding box of all knots (after preprocessing). Default `1e-9`.
    pub join_rel_tolerance: f64,
    /// Threads of the local rayon pool (`>= 1`). Results do not depend on it. Default 1.
    pub n_threads: usize,
    /// Refuse ([`crate::TrajDistanceError::MatrixTooLarge`]) to allocate a matrix above this many bytes.
    /// Default [`DEFAULT_MAX_BYTES`].
    pub max_bytes: u64,
}

impl Default for DistanceOptions {
    fn default() -> Self {
        Self {
            join_starts: JoinMode::Auto,
            join_ends: JoinMode::Auto,
            join_rel_tolerance: DEFAULT_JOIN_REL_TOLERANCE,
            n_threads: 1,
            max_bytes: DEFAULT_MAX_BYTES,
        }
    }
}
