//! The crate's error type.

use thiserror::Error;

/// Everything that can go wrong when computing or reading a Vietoris–Rips barcode.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RipserError {
    /// An option value is out of range (dimension, thread count, modulus, ...).
    #[error("invalid option: {0}")]
    InvalidOption(String),
    /// The coefficient modulus is not a prime in the supported range.
    #[error("modulus {0} is not a prime in 2..=65521")]
    InvalidModulus(u64),
    /// The input has no points.
    #[error("empty input: at least one point is required")]
    EmptyInput,
    /// A buffer has the wrong length for the declared shape.
    #[error("shape mismatch: {0}")]
    Shape(String),
    /// A distance or coordinate is NaN, infinite or negative.
    #[error("invalid value {value} at {location}: {reason}")]
    InvalidValue {
        /// Where the value is (e.g. `lower[17]`, `points[3][1]`, `edge 4`).
        location: String,
        /// The offending value, as text.
        value: String,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// Simplex indices of the requested dimension would overflow the 64-bit index type.
    #[error(
        "simplex index overflow: {n} points with max_dim {max_dim} needs C({n}, {k}) simplex indices, \
         which does not fit in 64 bits; lower the dimension or the number of points"
    )]
    IndexOverflow {
        /// Number of points.
        n: usize,
        /// Requested maximal homology dimension.
        max_dim: usize,
        /// Number of vertices of the largest simplex enumerated (`max_dim + 2`).
        k: usize,
    },
    /// The up-front estimate of the peak memory (input copy, edges, columns to reduce; see
    /// [`crate::RipsOptions::memory_cap_bytes`]) exceeds the configured cap. Nothing was computed.
    #[error("estimated memory {estimated_bytes} bytes exceeds the cap of {cap_bytes} bytes")]
    MemoryCap {
        /// Estimated peak memory.
        estimated_bytes: u64,
        /// Configured cap ([`crate::RipsOptions::memory_cap_bytes`]).
        cap_bytes: u64,
    },
    /// The reduction outgrew the configured cap while running: the bytes held by its growing
    /// structures (columns to reduce, pivot maps, stored reduction columns, working heaps) plus the
    /// input would exceed [`crate::RipsOptions::memory_cap_bytes`]. The computation stopped before
    /// the refused allocation.
    #[error(
        "memory cap of {cap_bytes} bytes reached in dimension {dim}: {used_bytes} bytes in use, \
         {requested_bytes} more needed; raise the cap, lower the threshold or use edge collapse"
    )]
    ReductionMemoryCap {
        /// Homology dimension being computed (0: the edges and dimension 0).
        dim: usize,
        /// Bytes in use (input, tables and the reduction's structures) when growth was refused.
        used_bytes: u64,
        /// Size of the refused growth.
        requested_bytes: u64,
        /// Configured cap ([`crate::RipsOptions::memory_cap_bytes`]).
        cap_bytes: u64,
    },
    /// A text or binary input could not be parsed.
    #[error("line {line}: {message}")]
    Parse {
        /// 1-based line number (for binary formats: 1-based byte offset).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The rayon thread pool could not be built.
    #[error("thread pool: {0}")]
    ThreadPool(String),
    /// The system refused memory the input needs before any work: a sparse input's vertex count is its
    /// largest vertex index + 1, so a few bytes can name 2^32 vertices, each of which costs memory (a
    /// neighbour list, a row of the binomial table, a union-find entry, a dimension-0 bar). Raised instead
    /// of aborting when [`crate::RipsOptions::memory_cap_bytes`] lets such an input through.
    #[error(
        "the system refused {bytes} bytes for {what}; a sparse input's vertex count is its largest \
         vertex index + 1: renumber the vertices from 0"
    )]
    Allocation {
        /// The refused size.
        bytes: u64,
        /// What they were for (e.g. `4294967296 vertices`).
        what: String,
    },
}
