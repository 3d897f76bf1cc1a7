//! Options for a barcode computation: a builder ([`RipsOptions`]) validated once into a checked form.

use crate::error::RipserError;

/// Largest supported coefficient modulus (the largest prime below 2^16).
pub const MAX_MODULUS: u32 = 65521;

/// Default memory cap: 16 GiB.
pub const DEFAULT_MEMORY_CAP_BYTES: u64 = 16 << 30;

/// How a dense distance matrix is held during the reduction (the barcode is the same either way).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DenseStorage {
    /// Full rows up to 16 384 vertices, the lower triangle above.
    #[default]
    Auto,
    /// The lower triangle only: half the matrix memory, slower cofacet enumeration (each
    /// candidate vertex reads a different row).
    Lower,
    /// Full rows (`n^2` values): every simplex vertex's row is read as one contiguous stream.
    /// On a 4000-point cloud in R^3 it makes the whole computation about 1.8x faster.
    Square,
}

/// Builder for the options of a Vietoris–Rips barcode computation.
///
/// ```
/// let opts = ripser_rs::RipsOptions::new().max_dim(1).threads(2).modulus(3);
/// assert_eq!(opts, ripser_rs::RipsOptions::new().modulus(3).threads(2));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct RipsOptions {
    pub(crate) max_dim: usize,
    pub(crate) threshold: Option<f64>,
    pub(crate) modulus: u32,
    pub(crate) threads: usize,
    pub(crate) collapse: bool,
    pub(crate) parallel_collapse: bool,
    pub(crate) memory_cap_bytes: u64,
    pub(crate) cocycles: bool,
    pub(crate) dense_storage: DenseStorage,
    pub(crate) edge_streams: bool,
}

impl Default for RipsOptions {
    fn default() -> Self {
        Self::new()
    }
}

impl RipsOptions {
    /// Defaults: `max_dim` 1, no threshold (enclosing radius for dense inputs, none for sparse ones),
    /// Z/2 coefficients, 1 thread, no edge collapse, 16 GiB memory cap, no cocycles.
    pub fn new() -> Self {
        Self {
            max_dim: 1,
            threshold: None,
            modulus: 2,
            threads: 1,
            collapse: false,
            parallel_collapse: false,
            memory_cap_bytes: DEFAULT_MEMORY_CAP_BYTES,
            cocycles: false,
            dense_storage: DenseStorage::Auto,
            edge_streams: true,
        }
    }
    /// Highest homology dimension computed.
    pub fn max_dim(mut self, d: usize) -> Self {
        self.max_dim = d;
        self
    }
    /// Only simplices of diameter `<= t` enter the filtration.
    pub fn threshold(mut self, t: f64) -> Self {
        self.threshold = Some(t);
        self
    }
    /// Coefficient field Z/p (p prime, `2..=65521`).
    pub fn modulus(mut self, p: u32) -> Self {
        self.modulus = p;
        self
    }
    /// Number of worker threads (a local rayon pool; results do not depend on it).
    pub fn threads(mut self, n: usize) -> Self {
        self.threads = n;
        self
    }
    /// Run the Boissonnat–Pritam edge collapse before the reduction (same barcode, fewer edges).
    pub fn collapse(mut self, on: bool) -> Self {
        self.collapse = on;
        self
    }
    /// Run the collapse's domination tests on `threads` threads too (batches tested in parallel
    /// against the graph at the start of the batch, committed in order: the same kept edges for
    /// any thread count). Off by default: on the 2-vCPU machine it was measured on it is hardly
    /// faster than the sequential collapse and uses twice the CPU (a 5000-segment trajectory
    /// matrix: 8.46-8.97 s wall against 8.60-9.46 s; the refused tests, 14 % of the edges, are
    /// redone in order; `BENCHMARKS.md`). It may pay with more cores.
    pub fn parallel_collapse(mut self, on: bool) -> Self {
        self.parallel_collapse = on;
        self
    }
    /// Memory cap in bytes: inputs whose up-front estimate exceeds it are refused
    /// ([`RipserError::MemoryCap`]); near it the reduction compacts its working heaps instead of
    /// growing them (slower, same result), and it stops with [`RipserError::ReductionMemoryCap`]
    /// when the input plus the bytes held by its growing structures would still exceed it.
    pub fn memory_cap_bytes(mut self, bytes: u64) -> Self {
        self.memory_cap_bytes = bytes;
        self
    }
    /// Also return representative cocycles for the intervals of dimension >= 1.
    pub fn cocycles(mut self, on: bool) -> Self {
        self.cocycles = on;
        self
    }
    /// How a dense matrix is held during the reduction ([`DenseStorage::Auto`] by default).
    pub fn dense_storage(mut self, storage: DenseStorage) -> Self {
        self.dense_storage = storage;
        self
    }
    /// Enumerate the coboundaries of edges lazily, in the order the reduction pops them
    /// (dimension 1 of dense inputs; on by default). It needs every vertex's neighbours sorted by
    /// length: `n^2` (value, vertex) pairs, 8 bytes each for `f32` input, 16 for `f64`, built
    /// only if the memory cap grants them. On hard inputs (trajectory-segment matrices,
    /// high-dimensional clouds) the reduction is several times faster and its working heaps a
    /// fraction of the eager ones (`BENCHMARKS.md`); off saves the rows' memory. The barcode,
    /// its order and the cocycles are the same either way.
    pub fn edge_streams(mut self, on: bool) -> Self {
        self.edge_streams = on;
        self
    }
    /// Validates the options.
    pub(crate) fn check(&self) -> Result<CheckedOptions, RipserError> {
        if self.threads == 0 {
            return Err(RipserError::InvalidOption("threads must be >= 1".into()));
        }
        if self.max_dim > 64 {
            return Err(RipserError::InvalidOption(format!(
                "max_dim {} is too large (at most 64)",
                self.max_dim
            )));
        }
        if let Some(t) = self.threshold
            && (t.is_nan() || t < 0.0)
        {
            return Err(RipserError::InvalidOption(format!(
                "threshold must be a non-negative number, got {t}"
            )));
        }
        if !is_prime(u64::from(self.modulus)) || self.modulus > MAX_MODULUS {
            return Err(RipserError::InvalidModulus(u64::from(self.modulus)));
        }
        Ok(CheckedOptions {
            max_dim: self.max_dim,
            threshold: self.threshold,
            modulus: self.modulus,
            threads: self.threads,
            collapse: self.collapse,
            collapse_threads: if self.parallel_collapse {
                self.threads
            } else {
                1
            },
            memory_cap_bytes: self.memory_cap_bytes,
            cocycles: self.cocycles,
            dense_storage: self.dense_storage,
            edge_streams: self.edge_streams,
        })
    }
}

/// Options after validation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CheckedOptions {
    pub max_dim: usize,
    pub threshold: Option<f64>,
    pub modulus: u32,
    pub threads: usize,
    pub collapse: bool,
    /// Threads of the collapse's domination tests (1 unless [`RipsOptions::parallel_collapse`]).
    pub collapse_threads: usize,
    pub memory_cap_bytes: u64,
    pub cocycles: bool,
    pub dense_storage: DenseStorage,
    pub edge_streams: bool,
}

/// Trial-division primality test.
pub(crate) fn is_prime(p: u64) -> bool {
    if p < 2 {
        return false;
    }
    let mut d = 2u64;
    while d * d <= p {
        if p.is_multiple_of(d) {
            return false;
        }
        d += 1;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation() {
        assert!(RipsOptions::new().check().is_ok());
        assert!(RipsOptions::new().threads(0).check().is_err());
        assert!(RipsOptions::new().modulus(4).check().is_err());
        assert!(RipsOptions::new().modulus(1).check().is_err());
        assert!(RipsOptions::new().modulus(65537).check().is_err());
        assert!(RipsOptions::new().modulus(65521).check().is_ok());
        assert!(RipsOptions::new().threshold(f64::NAN).check().is_err());
        assert!(RipsOptions::new().threshold(-1.0).check().is_err());
        assert!(RipsOptions::new().threshold(f64::INFINITY).check().is_ok());
    }

    #[test]
    fn primes() {
        let small: Vec<u64> = (0..30).filter(|&p| is_prime(p)).collect();
        assert_eq!(small, vec![2, 3, 5, 7, 11, 13, 17, 19, 23, 29]);
    }
}
