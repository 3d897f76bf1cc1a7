//! The persistent cohomology engine (Ripser's algorithm, Bauer 2021), in the files of Ripser's
//! own seams:
//!
//! | file | Ripser | what it does |
//! |---|---|---|
//! | [`driver`] | `compute_barcodes` | dimension 0, then per dimension: reduce, record, assemble the next |
//! | [`dimension0`] | `compute_dim_0_pairs` | union–find over the edges; the apparent-edge filter |
//! | [`assembly`] | `assemble_columns_to_reduce` | the next dimension's columns, with clearing |
//! | [`coboundary`] | `initialize_coboundary_and_pivot`, `add_simplex_coboundary` | a column's coboundary and its pivot |
//! | [`apparent`] | `get_zero_apparent_facet`, `get_zero_apparent_cofacet` | zero-apparent pairs |
//! | [`reduction`] | `compute_pairs` | the sequential (and, with cocycles, blocked parallel) reduction |
//! | [`concurrent`] | – | the concurrent reduction (threads > 1, no cocycles) |
//! | [`edge_streams`] | – | an edge's coboundary as a lazy stream in pop order (dense, dimension 1) |
//! | [`workspace`] | – | per-thread working heaps and buffers |
//! | [`heaps`] | – | memory-capped growth and compaction of the working heaps |
//! | [`intervals`] | – | a dimension's intervals and cocycles from its pairs |
//!
//! Dimension 0 is computed by union–find, higher dimensions by column reduction of the
//! coboundary matrix in reverse filtration order with clearing, implicit coboundaries and the
//! emergent-pair shortcut. Zero-apparent pairs are kept out of the pivot map: a pivot that misses
//! the map is tested for a zero-apparent facet, whose coboundary is then added (as in Ripser
//! 1.2).
//!
//! Beyond Ripser: in dimension 1 of dense inputs an added edge's coboundary is not pushed onto
//! the working heap triangle by triangle but merged in as a lazy stream, in pop order, from its
//! two ends' neighbour rows sorted by length ([`edge_streams`]; `RipsOptions::edge_streams`). The
//! columns, pivots and barcode are Ripser's; the work is only what the pivot search reads.
//!
//! Filtration order (Ripser's): simplices by diameter, ties by *decreasing* combinatorial index.
//! Columns are processed in the reverse order (diameter descending, index ascending); the pivot of
//! a coboundary column is its entry that comes first in the filtration.
//!
//! # Zero-apparent pairs left out
//!
//! Edges that form a zero-apparent pair with a triangle (almost all of them in a point cloud) are
//! recognised during the dimension-0 pass with a bit-matrix AND and never become columns; the
//! same holds for the columns of higher dimensions, left out while they are assembled.
//!
//! # Memory
//!
//! Every structure that grows (columns to reduce, pivot maps, stored reduction columns, working
//! heaps of every thread, cocycles) claims its bytes from the run's
//! [`MemoryMeter`](crate::memory_meter::MemoryMeter) before allocating. Near the cap a working
//! heap that would grow is compacted first (its cancelling entries dropped, at the price of a
//! sort: slower, same result) and then grows only by what the cap still allows (see [`heaps`]);
//! the computation stops with [`RipserError::ReductionMemoryCap`] (naming the dimension, the
//! bytes in use and the cap) when input plus claims would still exceed the cap. A cap is thus
//! also a way to trade time for memory: two threads use about twice the working heaps of one,
//! and a cap brings them back. The counts are container capacities (the heap memory held), so
//! the resident size can exceed them by the allocator's overhead and by the caller's own copy of
//! the input. Whether a tight cap is reached may depend on the thread count (each thread has its
//! own working heaps); a computation that succeeds gives the same barcode for every thread count
//! and every cap.
//!
//! # Parallelism
//!
//! The caller runs the engine inside a local rayon pool of [`RipsOptions::threads`] threads.
//! Without cocycles the columns are reduced concurrently ([`concurrent`]): each worker reduces
//! the next column against the pivots claimed so far and claims its pivot in a sharded table,
//! taking it over from a later column if needed (that column is resumed from its reduction
//! column). The pivots of the final table are those of a reduced matrix, which are unique, so the
//! barcode and the order of its intervals are the same for every thread count. With cocycles
//! (whose representatives depend on the reduction columns) columns are reduced in parallel blocks
//! against the pivots known at the start of the block and committed in order, and a column whose
//! pivot an earlier column of the block has taken is redone, so the cocycles are identical for
//! every thread count too ([`reduction`]). The apparent-edge tests of dimension 0 and the
//! assembly of the next dimension's columns also run in parallel.
//!
//! [`RipsOptions::threads`]: crate::RipsOptions::threads
//! [`RipserError::ReductionMemoryCap`]: crate::RipserError::ReductionMemoryCap

use rayon::prelude::*;

mod apparent;
mod assembly;
mod coboundary;
mod concurrent;
mod dimension0;
mod driver;
mod edge_streams;
mod heaps;
mod intervals;
mod reduction;
mod workspace;

use crate::barcodes::{Cocycle, Interval};
use coboundary::Reducer;
use reduction::{ColumnStore, Pairs};
use workspace::Workspace;

pub(crate) use driver::compute_barcodes;
#[cfg(test)]
pub(crate) use heaps::COMPACTIONS;

/// Parameters of one reduction run (already validated).
#[derive(Debug, Clone)]
pub(crate) struct Params<V> {
    pub max_dim: usize,
    pub threshold: V,
    pub modulus: u32,
    pub cocycles: bool,
    pub threads: usize,
    /// Lazy edge coboundaries in dimension 1 of dense inputs ([`edge_streams`]).
    pub edge_streams: bool,
    /// Number of edges of length `<= threshold` (capacity of the edge list).
    pub n_edges: usize,
}

/// Output of the engine, in Ripser's reporting order.
#[derive(Debug, Clone, Default)]
pub(crate) struct RawBarcodes {
    pub dims: Vec<Vec<Interval>>,
    pub cocycles: Option<Vec<Vec<Cocycle>>>,
}

/// A stored simplex of a reduction-matrix column.
#[derive(Clone, Copy, Debug)]
struct VEntry {
    key: u64,
    idx: u64,
    coef: u32,
}

/// How a column ended.
#[derive(Clone, Copy, Debug)]
enum Outcome<E> {
    /// Paired with the given pivot.
    Pivot(E),
    /// A zero-apparent pair with the given pivot: neither stored in the pivot map nor recorded
    /// (it has zero persistence); later reductions find it through
    /// [`Reducer::zero_apparent_facet`].
    Apparent(E),
    /// Reduced to zero: an essential class.
    Essential,
}

/// `verts` (strictly decreasing) with `j` (not among them) inserted in its place, into `out`.
#[inline]
fn with_vertex(verts: &[usize], j: usize, out: &mut Vec<usize>) {
    out.clear();
    let at = verts.partition_point(|&v| v > j);
    out.extend_from_slice(&verts[..at]);
    out.push(j);
    out.extend_from_slice(&verts[at..]);
}

/// Sorts columns in Ripser's processing order: diameter descending, index ascending.
fn sort_columns(cols: &mut [(u64, u64)], threads: usize) {
    let cmp = |a: &(u64, u64), b: &(u64, u64)| b.0.cmp(&a.0).then(a.1.cmp(&b.1));
    if threads > 1 {
        cols.par_sort_unstable_by(cmp);
    } else {
        cols.sort_unstable_by(cmp);
    }
}
