//! Distances between trajectories in R^M, for persistent-homology clustering of time series.
//!
//! Scope: this crate knows nothing about robots. It takes `N` trajectories of `T` knots in `M` dimensions and
//! provides
//! - [`segment_distance`]: the closest distance between two line segments in R^M (closed form after Lumelsky
//!   1985; robust to zero-length and parallel segments; never NaN for finite input);
//! - [`Trajectories`] (a validated `N x T x M` view) and [`Preprocess`] (dimension selection, per-dimension
//!   weights, natural-cubic-spline resampling in time, knot striding, Douglas–Peucker simplification) producing
//!   ragged [`Polylines`];
//! - [`segment_distance_matrix`]: the distance matrix of all segments of all trajectories in condensed
//!   lower-triangular storage (Ripser's lower-distance order), `f32` or `f64`, post-processed for time series
//!   (consecutive segments at 0; shared starts and ends joined, see [`JoinMode`]), with a memory cap;
//! - [`pairwise_trajectory_distances`]: the `N x N` symmetric Hausdorff distance between trajectories' segment
//!   sets under the same post-processing, computed per pair with exact pruning.
//!
//! - [`InteractionMesh`]: interaction-mesh features (Ivan et al. 2013): per knot, the Laplace coordinates of `P`
//!   points (robot and environment key points) over their fully connected mesh with normalised inverse-distance
//!   weights, optionally with smoothed velocities, producing `N x T x D` data for [`Trajectories`].
//!
//! All parallel work runs on a local rayon pool of `n_threads` and is bitwise independent of the thread count.
//!
//! ```
//! use traj_distance::{
//!     pairwise_trajectory_distances, segment_distance_matrix, DistanceOptions, Preprocess, Trajectories,
//! };
//! // Four 2-D trajectories of 5 knots from (-1, 0) to (1, 0): two pass above the origin, two below.
//! let mut data = Vec::new();
//! for h in [1.0, 1.1, -1.0, -1.1] {
//!     for k in 0..5 {
//!         let x = -1.0 + 0.5 * k as f64;
//!         data.extend([x, h * (1.0 - x * x)]);
//!     }
//! }
//! let t = Trajectories::new(&data, 4, 5, 2).unwrap();
//! let p = Preprocess::new().apply(&t).unwrap();
//! let opts = DistanceOptions { n_threads: 2, ..DistanceOptions::default() };
//! let seg = segment_distance_matrix::<f32>(&p, &opts).unwrap();
//! assert_eq!(seg.n(), 16);
//! let d = pairwise_trajectory_distances(&p, &opts).unwrap();
//! assert!(d.get(0, 1) < 0.2 && d.get(2, 3) < 0.2);
//! assert!(d.get(0, 2) > 0.5);
//! ```
//!
//! # Interaction-mesh features
//!
//! To cluster motions by their spatial relation to the environment rather than by raw positions, map each knot's
//! `P` points (e.g. torso, shoulder, elbow, wrist, hand and a target) to Laplace coordinates
//! `L_i = p_i - sum_{j != i} w_ij p_j`, `w_ij ∝ 1 / |p_i - p_j|` (summing to 1 over `j != i`), keep the robot's
//! points, append velocities if wanted, and feed the result to the distances as any other trajectory set:
//!
//! ```
//! use traj_distance::{pairwise_trajectory_distances, DistanceOptions, InteractionMesh, Preprocess, Trajectories};
//! // Three trajectories of 4 knots, each knot: a hand (moving) and two fixed bar ends, `3 x 4 x 3 x 3` values.
//! let mut data = Vec::new();
//! for h in [1.0, 1.05, -1.0] {
//!     for k in 0..4 {
//!         let x = k as f64;
//!         data.extend([x, h, 0.0, /* bar ends */ 0.0, 0.0, 0.0, 3.0, 0.0, 0.0]);
//!     }
//! }
//! let mesh = InteractionMesh::new(3).unwrap().keep_points(vec![0]).unwrap().velocities(3).unwrap();
//! assert_eq!(mesh.feature_dim(), 6); // L_hand and its velocity
//! let f = mesh.features(&data, 3, 4).unwrap();
//! assert_eq!(f.len(), 3 * 4 * 6);
//! let t = Trajectories::new(&f, 3, 4, mesh.feature_dim()).unwrap();
//! let d = pairwise_trajectory_distances(&Preprocess::new().apply(&t).unwrap(), &DistanceOptions::default())
//!     .unwrap();
//! assert!(d.get(0, 1) < d.get(0, 2)); // above the bar vs below it
//! ```

mod condensed;
mod distance_options;
mod error;
mod interaction_mesh;
mod join;
mod pairwise;
mod pool;
mod preprocess;
mod resample;
mod segment_distance;
mod segment_matrix;
mod segment_set;
mod simplify;
mod trajectories;

pub use condensed::{CondensedMatrix, Element, condensed_index, condensed_len};
pub use distance_options::{DEFAULT_JOIN_REL_TOLERANCE, DEFAULT_MAX_BYTES, DistanceOptions};
pub use error::{End, TrajDistanceError};
pub use interaction_mesh::InteractionMesh;
pub use join::{JoinCounts, JoinMode, count_joined_pairs};
pub use pairwise::pairwise_trajectory_distances;
pub use preprocess::Preprocess;
pub use segment_distance::{segment_distance, segment_distance_squared};
pub use segment_matrix::{matrix_bytes, segment_distance_matrix};
pub use trajectories::{Polylines, Trajectories};
