//! Vietoris–Rips persistent cohomology in pure Rust (Ripser-class engine) with a
//! Ripser-compatible command-line tool `ripser-rs`.
//!
//! Scope: barcodes of the Vietoris–Rips filtration of a finite metric space (or any symmetric
//! non-negative dissimilarity) given as a lower-triangular or full distance matrix, a Euclidean
//! point cloud or a sparse edge list, in dimensions `0..=max_dim`, with coefficients in Z/p.
//!
//! The engine follows Bauer's Ripser (2021): persistent *cohomology* with clearing, coboundaries
//! enumerated on the fly from the combinatorial number system (64-bit simplex indices; inputs
//! whose indices would overflow are refused), the emergent-pair shortcut, dimension 0 by
//! union–find. The filtration order is Ripser's (diameter, then decreasing simplex index), so the
//! intervals, and their order, are Ripser's. Without a threshold, dense inputs use Ripser's
//! enclosing radius `min_i max_j d(i, j)` (which leaves the barcode unchanged); sparse inputs use
//! every edge.
//!
//! Precision: [`rips_lower_f32`] computes in `f32` exactly like Ripser (which reads and computes
//! in `f32`); the `f64` entry points ([`rips_lower_f64`], [`rips_full`], [`rips_point_cloud`],
//! [`rips_sparse`]) compute in `f64`.
//!
//! Edge collapse: [`RipsOptions::collapse`] runs the Boissonnat–Pritam edge collapse (in
//! Glisse–Pritam's backward "shift" form) before the reduction. The barcode is unchanged (the
//! order of equal-birth intervals may differ from Ripser's); on low-dimensional data and on
//! trajectory segment matrices with zero-distance cliques it removes most edges and is one to
//! two orders of magnitude faster; on high-dimensional random clouds few edges are dominated and
//! it is slower. It is off by default and in the CLI (whose output must be Ripser's, byte for
//! byte); `ripser-rs --collapse` turns it on.
//!
//! Memory: [`RipsOptions::memory_cap_bytes`] (16 GiB by default) is enforced twice. Before
//! allocating, what the run surely allocates (input copy, edge lists; for `max_dim >= 2` also the
//! expected number of higher simplices) is estimated, and inputs above the cap are refused with
//! [`RipserError::MemoryCap`]. While the reduction runs, every structure that grows (columns to
//! reduce, pivot maps, stored reduction columns, working heaps of every thread, cocycles) claims
//! its bytes before allocating. Near the cap a working heap that would grow is compacted first
//! (its cancelling entries dropped, at the price of a sort: slower, same result) and then grows
//! only by what the cap still allows; the computation stops with
//! [`RipserError::ReductionMemoryCap`] (naming the dimension, the bytes in use and the cap) when
//! input plus claims would still exceed the cap. A cap is thus also a way to trade time for
//! memory: two threads use about twice the working heaps of one, and a cap brings them back. The counts are container capacities (the heap
//! memory held), so the resident size can exceed them by the allocator's overhead and by the
//! caller's own copy of the input. Whether a tight cap is reached may depend on the thread count
//! (each thread has its own working heaps); a computation that succeeds gives the same barcode
//! for every thread count and every cap.
//!
//! Dense storage: a dense matrix of at most 16 384 points is expanded to full rows (in place,
//! `4 n^2` bytes in `f32`), so that enumerating the cofacets of a simplex streams its vertices'
//! rows; [`RipsOptions::dense_storage`] keeps the lower triangle instead (half the memory, slower).
//! Edges that form a zero-apparent pair with a triangle (almost all of them in a point cloud) are
//! recognised during the dimension-0 pass with a bit-matrix AND and never become columns; the
//! same holds for the columns of higher dimensions, left out while they are assembled.
//!
//! Parallelism: [`RipsOptions::threads`] builds a local rayon pool. Without cocycles the columns
//! are reduced concurrently: each worker reduces the next column against the pivots claimed so
//! far and claims its pivot in a sharded table, taking it over from a later column if needed
//! (that column is resumed from its reduction column). The pivots of the final table are those
//! of a reduced matrix, which are unique, so the barcode and the order of its intervals are the
//! same for every thread count. With cocycles (whose representatives depend on the reduction
//! columns) columns are reduced in parallel blocks against the pivots known at the start of the
//! block and committed in order, and a column whose pivot an earlier column of the block has
//! taken is redone, so the cocycles are identical for every thread count too. The apparent-edge
//! tests of dimension 0 and the assembly of the next dimension's columns also run in parallel.
//! The edge collapse runs its domination tests in parallel batches against the graph at the
//! start of the batch only with [`RipsOptions::parallel_collapse`] (threads that stay alive for
//! the whole collapse and meet at a spinning barrier), refusing any test that would read what an
//! earlier edge of the batch changes; results are committed in order and refused tests redone,
//! so the collapsed graph is also independent of the thread count.
//!
//! ```
//! // Four points on a square of side 1 (diagonals sqrt 2): one H1 class [1, sqrt 2).
//! let s = 2f32.sqrt();
//! let lower = [1.0, s, 1.0, 1.0, s, 1.0]; // d(1,0), d(2,0), d(2,1), d(3,0), d(3,1), d(3,2)
//! let opts = ripser_rs::RipsOptions::new().max_dim(1).threads(2);
//! let bars = ripser_rs::rips_lower_f32(4, &lower, &opts)?;
//! assert_eq!(bars.intervals(0).len(), 4); // three [0, 1) and one [0, inf)
//! let h1: &[ripser_rs::Interval] = bars.intervals(1);
//! assert_eq!(h1.len(), 1);
//! assert_eq!((h1[0].birth, h1[0].death), (1.0, f64::from(s)));
//! # Ok::<(), ripser_rs::RipserError>(())
//! ```

mod adjacency_bits;
mod barcodes;
mod binomial;
mod cohomology;
mod complex;
pub mod cpp_float;
mod edge_collapse;
mod error;
mod heap_entry;
pub mod input;
mod memory_meter;
mod options;
mod pivot_map;
mod quaternary_heap;
pub mod report;
mod rips;
mod union_find;
mod value;

pub use barcodes::{Barcodes, Cocycle, CocycleEntry, Interval};
pub use error::RipserError;
pub use options::{DEFAULT_MEMORY_CAP_BYTES, DenseStorage, MAX_MODULUS, RipsOptions};
pub use rips::{
    enclosing_radius, rips_full, rips_lower_f32, rips_lower_f64, rips_point_cloud, rips_sparse,
    rips_sparse_f32,
};
