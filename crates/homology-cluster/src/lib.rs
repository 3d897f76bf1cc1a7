//! Clustering trajectories by persistent homology, as in "Memory Clustering using Persistent Homology".
//!
//! Scope:
//! - [`half_life`]: the number of clusters from the H1 bars by the paper's Algorithm 1 (cutoff ratio 0.8,
//!   minimum lifetime 0.1), with a separating distance;
//! - [`single_linkage`]: single-linkage agglomerative clustering on a precomputed distance matrix (Prim's MST on
//!   the dense matrix, cut into `k` clusters, labels by first appearance);
//! - [`filtration_subset`]: every `s`-th trajectory and `k`-th knot for the persistent homology;
//! - [`cluster_trajectories`]: the pipeline (trajectories + [`ClusterOptions`] → serialisable [`ClusterReport`]);
//! - plots ([`plot_persistence_diagram`], [`plot_barcode`], [`plot_trajectories`]) as SVG or PNG, with the
//!   `plots` feature (on by default; `default-features = false` leaves plotters out).
//!
//! Distances come from `traj-distance`, persistence from `ripser-rs` (through its documented API only).
//!
//! ```
//! use homology_cluster::{half_life, single_linkage, HalfLifeOptions};
//! use traj_distance::CondensedMatrix;
//! // One persistent H1 bar and noise: two clusters.
//! let k = half_life(&[(0.0, 0.8), (0.1, 0.12)], &HalfLifeOptions::default()).num_clusters;
//! assert_eq!(k, 2);
//! let d = CondensedMatrix::from_vec(3, vec![0.1, 3.0, 2.9]).unwrap();
//! assert_eq!(single_linkage(&d, k).unwrap().labels, vec![0, 0, 1]);
//! ```

mod error;
mod filtration;
mod half_life;
mod pipeline;
#[cfg(feature = "plots")]
mod plots;
mod single_linkage;

pub use error::HomologyClusterError;
pub use filtration::filtration_subset;
pub use half_life::{HalfLifeOptions, HalfLifeResult, half_life};
pub use pipeline::{
    ClusterObserver, ClusterOptions, ClusterReport, MemoryEstimate, NoClusterObserver, Step,
    Timings, ValidClusterOptions, cluster_trajectories, cluster_trajectories_observed,
    memory_estimate,
};
#[cfg(feature = "plots")]
pub use plots::{plot_barcode, plot_persistence_diagram, plot_trajectories, register_plot_font};
pub use single_linkage::{MstEdge, SingleLinkage, single_linkage};
