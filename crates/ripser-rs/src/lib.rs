//! Vietoris–Rips persistent cohomology in pure Rust: the barcodes of the Vietoris–Rips
//! filtration of a finite metric space (or any symmetric non-negative dissimilarity) in
//! dimensions `0..=max_dim`, with coefficients in Z/p, as Ripser computes them (same intervals,
//! in the same order), with a Ripser-compatible command-line tool `ripser-rs` (feature `cli`).
//!
//! One function, [`rips`], takes every input shape ([`RipsInput`]: dense lower-triangular or
//! full matrices in `f32` or `f64`, point clouds with a [`Metric`], sparse edge lists) and the
//! [`RipsOptions`], and returns the [`Barcodes`] or a [`RipserError`]:
//!
//! ```
//! use ripser_rs::{Interval, RipsInput, RipsOptions, rips};
//! // Four points on a square of side 1 (diagonals sqrt 2): one H1 class [1, sqrt 2).
//! let s = 2f32.sqrt();
//! let lower = [1.0, s, 1.0, 1.0, s, 1.0]; // d(1,0), d(2,0), d(2,1), d(3,0), d(3,1), d(3,2)
//! let opts = RipsOptions::new().max_dim(1).threads(2);
//! let bars = rips(&RipsInput::LowerF32 { n: 4, lower: &lower }, &opts)?;
//! assert_eq!(bars.intervals(0).len(), 4); // three [0, 1) and one [0, inf)
//! let h1: &[Interval] = bars.intervals(1);
//! assert_eq!(h1.len(), 1);
//! assert_eq!((h1[0].birth, h1[0].death), (1.0, f64::from(s)));
//!
//! // The same square as a point cloud.
//! let coords = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
//! let cloud = RipsInput::PointCloud {
//!     n_points: 4,
//!     ambient_dim: 2,
//!     coords: &coords,
//!     metric: ripser_rs::Metric::Euclidean,
//! };
//! assert_eq!(rips(&cloud, &opts)?.intervals(1).len(), 1);
//! # Ok::<(), ripser_rs::RipserError>(())
//! ```
//!
//! The older per-shape functions ([`rips_lower_f32`], [`rips_lower_f64`], [`rips_full`],
//! [`rips_point_cloud`], [`rips_sparse`], [`rips_sparse_f32`]) are shorthands for [`rips`].
//!
//! The engine follows Bauer's Ripser (2021): persistent *cohomology* with clearing, coboundaries
//! enumerated on the fly from the combinatorial number system (64-bit simplex indices; inputs
//! whose indices would overflow are refused), the emergent-pair shortcut, dimension 0 by
//! union–find. The filtration order is Ripser's (diameter, then decreasing simplex index), so the
//! intervals, and their order, are Ripser's. Without a threshold, dense inputs use Ripser's
//! enclosing radius `min_i max_j d(i, j)` (which leaves the barcode unchanged); sparse inputs use
//! every edge.
//!
//! Precision: the `f32` inputs compute in `f32` exactly like Ripser (which reads and computes in
//! `f32`); the `f64` inputs and point clouds compute in `f64`.
//!
//! Options worth knowing (see [`RipsOptions`]):
//! - [`RipsOptions::collapse`] runs the Boissonnat–Pritam edge collapse before the reduction:
//!   the same barcode (the order of equal-birth intervals may differ from Ripser's), one to two
//!   orders of magnitude faster on low-dimensional data and on trajectory segment matrices with
//!   zero-distance cliques, slower on high-dimensional random clouds. Off by default and in the
//!   CLI (whose output must be Ripser's, byte for byte); `ripser-rs --collapse` turns it on.
//! - [`RipsOptions::memory_cap_bytes`] (16 GiB by default): inputs whose up-front estimate
//!   exceeds it are refused ([`RipserError::MemoryCap`]); near it the reduction trades time for
//!   memory, and it stops with [`RipserError::ReductionMemoryCap`] if it would still exceed it.
//! - [`RipsOptions::threads`]: a local rayon pool; the barcode, the order of its intervals and
//!   the cocycles are the same for every thread count.
//! - [`RipsOptions::dense_storage`]: full rows (the default up to 16 384 points, faster) or the
//!   lower triangle (half the memory).
//! - [`RipsOptions::edge_streams`] (on): dimension 1 of dense inputs merges each added edge's
//!   coboundary lazily, in pop order, from length-sorted neighbour rows (`n^2` (value, vertex)
//!   pairs, granted by the memory cap or not used), where Ripser pushes all its triangles: the
//!   same barcode and cocycles, several times faster on hard inputs such as trajectory-segment
//!   matrices, with far smaller working heaps.
//!
//! How the engine does it (the memory cap, the parallel schemes, the zero-apparent pairs left
//! out, the edge streams) is told in its modules' docs: `cohomology` (and its files along
//! Ripser's seams, and `edge_streams`), `rips`
//! (the up-front estimate, dense storage), `edge_collapse`, `memory_meter`.

mod adjacency_bits;
mod barcodes;
mod binomial;
mod cohomology;
mod complex;
mod edge_collapse;
mod error;
mod greedy_permutation;
mod heap_entry;
#[cfg(feature = "cli")]
pub mod input;
mod memory_meter;
mod options;
mod pivot_map;
mod quaternary_heap;
#[cfg(feature = "cli")]
pub mod report;
mod rips;
mod rips_input;
#[cfg(feature = "cli")]
pub mod ripser_printf;
mod union_find;
mod value;

pub use barcodes::{Barcodes, Cocycle, CocycleEntry, Interval};
pub use error::RipserError;
pub use greedy_permutation::{
    GreedyPermutation, PermutationSource, greedy_permutation, point_cloud_distances,
};
pub use options::{DEFAULT_MEMORY_CAP_BYTES, DenseStorage, MAX_MODULUS, RipsOptions};
pub use rips::{
    enclosing_radius, rips, rips_full, rips_lower_f32, rips_lower_f64, rips_point_cloud,
    rips_sparse, rips_sparse_f32,
};
pub use rips_input::{Metric, RipsInput};
