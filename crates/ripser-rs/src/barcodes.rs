//! Result types: persistence intervals per dimension, optionally with representative cocycles.

/// A persistence interval `[birth, death)`; `death` is `f64::INFINITY` for essential classes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Filtration value at which the class is born.
    pub birth: f64,
    /// Filtration value at which it dies (`f64::INFINITY` if it never does).
    pub death: f64,
}

impl Interval {
    /// Whether the class never dies (within the threshold).
    pub fn is_essential(&self) -> bool {
        self.death == f64::INFINITY
    }
}

/// One simplex of a representative cocycle with its coefficient in Z/p.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CocycleEntry {
    /// Vertices of the simplex, increasing.
    pub vertices: Vec<usize>,
    /// Coefficient in `1..p`.
    pub coefficient: u32,
}

/// A representative cocycle: the column of the reduction matrix of the interval's birth simplex.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Cocycle {
    /// The simplices with nonzero coefficient (the birth simplex first).
    pub entries: Vec<CocycleEntry>,
}

/// Persistence barcodes of dimensions `0..=max_dim`.
///
/// Intervals of each dimension are listed in the order Ripser reports them: in dimension 0 the
/// finite intervals by increasing death followed by the essential ones; in higher dimensions by
/// decreasing birth (ties by Ripser's index order). Zero-length intervals are omitted.
#[derive(Debug, Clone, PartialEq)]
pub struct Barcodes {
    pub(crate) dims: Vec<Vec<Interval>>,
    pub(crate) cocycles: Option<Vec<Vec<Cocycle>>>,
    pub(crate) threshold: f64,
    pub(crate) n_points: usize,
}

impl Barcodes {
    /// The intervals of dimension `dim` (empty if `dim > max_dim`).
    pub fn intervals(&self, dim: usize) -> &[Interval] {
        self.dims.get(dim).map_or(&[], Vec::as_slice)
    }
    /// Highest dimension computed.
    pub fn max_dim(&self) -> usize {
        self.dims.len().saturating_sub(1)
    }
    /// The threshold used (the enclosing radius unless one was given; infinity for sparse input
    /// without a threshold).
    pub fn threshold(&self) -> f64 {
        self.threshold
    }
    /// Number of input points.
    pub fn n_points(&self) -> usize {
        self.n_points
    }
    /// Representative cocycles of the intervals of dimension `dim >= 1`, parallel to
    /// [`Barcodes::intervals`]; `None` unless requested with [`crate::RipsOptions::cocycles`]
    /// (dimension 0 has none: its list is empty).
    pub fn cocycles(&self, dim: usize) -> Option<&[Cocycle]> {
        self.cocycles
            .as_ref()
            .map(|c| c.get(dim).map_or(&[][..], Vec::as_slice))
    }
}
