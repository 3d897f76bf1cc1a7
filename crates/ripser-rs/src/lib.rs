//! **STAND-IN** for the real `ripser-rs` crate, written only so that `homology-cluster` can be built and tested
//! on branch `tda` before the real crate lands. The lead replaces this folder by the real crate on merge; nothing
//! here beyond the agreed API contract may be relied upon.
//!
//! Scope: Vietoris–Rips persistent homology over Z/2 in dimensions 0 and 1 of a distance matrix given as its
//! lower triangle in Ripser's order (`d(i, j)`, `i > j`, at `i (i - 1) / 2 + j`), by the standard boundary-matrix
//! reduction (union-find for dimension 0, column reduction of the triangle boundaries for dimension 1). Simplices
//! enter in Ripser's filtration order: by diameter, ties by simplex index. Without a threshold the enclosing
//! radius `min_i max_j d(i, j)` is used, as Ripser does. Values are computed in `f32` and reported as `f64`.
//! Zero-length intervals are omitted; essential classes have `death = f64::INFINITY`.
//! It is correct but slow (all triangles are enumerated): meant for a few hundred points.
//!
//! ```
//! // Four points on a square of side 1 (diagonals sqrt 2): one H1 class born at 1, killed at sqrt 2.
//! let s = 2f32.sqrt();
//! let lower = [1.0, s, 1.0, 1.0, s, 1.0];
//! let opts = ripser_rs::RipsOptions::new().max_dim(1).threads(2).threshold(2.0);
//! let bars = ripser_rs::rips_lower_f32(4, &lower, &opts).unwrap();
//! let h1 = bars.intervals(1);
//! assert_eq!(h1.len(), 1);
//! assert_eq!((h1[0].birth, h1[0].death), (1.0, f64::from(s)));
//! assert_eq!(bars.intervals(0).len(), 4); // three finite bars [0, 1) and [0, inf)
//! ```

use thiserror::Error;

/// Errors of the stand-in.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RipserError {
    /// `lower.len() != n (n - 1) / 2`.
    #[error("lower triangle has {got} entries; {expected} expected for {n} points")]
    LengthMismatch {
        /// Number of points.
        n: usize,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// A distance is NaN.
    #[error("distance at lower-triangle index {index} is NaN")]
    NotANumber {
        /// Index in `lower`.
        index: usize,
    },
    /// An option this stand-in does not support.
    #[error("the ripser-rs stand-in does not support {0}")]
    Unsupported(String),
}

/// Options (builder).
#[derive(Debug, Clone, PartialEq)]
pub struct RipsOptions {
    max_dim: usize,
    threshold: Option<f64>,
    modulus: u32,
    threads: usize,
    collapse: bool,
}

impl Default for RipsOptions {
    fn default() -> Self {
        Self::new()
    }
}

impl RipsOptions {
    /// `max_dim` 1, enclosing-radius threshold, Z/2, 1 thread, no collapse.
    pub fn new() -> Self {
        Self {
            max_dim: 1,
            threshold: None,
            modulus: 2,
            threads: 1,
            collapse: false,
        }
    }

    /// Highest homology dimension (the stand-in supports 0 and 1).
    pub fn max_dim(mut self, d: usize) -> Self {
        self.max_dim = d;
        self
    }

    /// Only simplices of diameter `<= t` enter.
    pub fn threshold(mut self, t: f64) -> Self {
        self.threshold = Some(t);
        self
    }

    /// Coefficient field Z/p (the stand-in supports only p = 2).
    pub fn modulus(mut self, p: u32) -> Self {
        self.modulus = p;
        self
    }

    /// Threads (ignored by the stand-in, which is sequential).
    pub fn threads(mut self, n: usize) -> Self {
        self.threads = n;
        self
    }

    /// Edge collapse (ignored by the stand-in; it does not change the barcode).
    pub fn collapse(mut self, on: bool) -> Self {
        self.collapse = on;
        self
    }
}

/// A persistence interval `[birth, death)`; `death` is `f64::INFINITY` for essential classes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Birth.
    pub birth: f64,
    /// Death (`f64::INFINITY` if essential).
    pub death: f64,
}

/// Persistence barcodes of dimensions `0..=max_dim`.
#[derive(Debug, Clone, PartialEq)]
pub struct Barcodes {
    dims: Vec<Vec<Interval>>,
}

impl Barcodes {
    /// Intervals of dimension `dim` (empty above `max_dim`).
    pub fn intervals(&self, dim: usize) -> &[Interval] {
        self.dims.get(dim).map_or(&[], Vec::as_slice)
    }
}

/// Upper bound on the number of triangles the stand-in enumerates.
const MAX_TRIANGLES: usize = 60_000_000;

struct UnionFind {
    parent: Vec<usize>,
}

impl UnionFind {
    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }
}

/// Barcodes of the Vietoris–Rips filtration of the lower-triangular distance matrix `lower` of `n` points.
pub fn rips_lower_f32(
    n: usize,
    lower: &[f32],
    opts: &RipsOptions,
) -> Result<Barcodes, RipserError> {
    let expected = n * n.saturating_sub(1) / 2;
    if lower.len() != expected {
        return Err(RipserError::LengthMismatch {
            n,
            expected,
            got: lower.len(),
        });
    }
    if let Some(index) = lower.iter().position(|v| v.is_nan()) {
        return Err(RipserError::NotANumber { index });
    }
    if opts.max_dim > 1 {
        return Err(RipserError::Unsupported(format!(
            "max_dim {}",
            opts.max_dim
        )));
    }
    if opts.modulus != 2 {
        return Err(RipserError::Unsupported(format!(
            "modulus {}",
            opts.modulus
        )));
    }
    let d = |i: usize, j: usize| -> f32 {
        match i.cmp(&j) {
            std::cmp::Ordering::Greater => lower[i * (i - 1) / 2 + j],
            std::cmp::Ordering::Less => lower[j * (j - 1) / 2 + i],
            std::cmp::Ordering::Equal => 0.0,
        }
    };
    let threshold: f32 = match opts.threshold {
        Some(t) => t as f32,
        None => (0..n)
            .map(|i| (0..n).map(|j| d(i, j)).fold(f32::NEG_INFINITY, f32::max))
            .fold(f32::INFINITY, f32::min),
    };

    // Edges within the threshold in filtration order (diameter, then index i (i - 1) / 2 + j).
    let mut edges: Vec<(f32, usize, usize, usize)> = Vec::new();
    for i in 1..n {
        for j in 0..i {
            let v = d(i, j);
            if v <= threshold {
                edges.push((v, i * (i - 1) / 2 + j, i, j));
            }
        }
    }
    edges.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut rank = vec![u32::MAX; expected];
    for (r, e) in edges.iter().enumerate() {
        rank[e.1] = r as u32;
    }

    // Dimension 0: union-find; edges that merge nothing are positive (create 1-cycles).
    let mut uf = UnionFind {
        parent: (0..n).collect(),
    };
    let mut h0 = Vec::new();
    let mut positive = vec![false; edges.len()];
    for (r, &(v, _, i, j)) in edges.iter().enumerate() {
        let (a, b) = (uf.find(i), uf.find(j));
        if a == b {
            positive[r] = true;
        } else {
            // Keep the smaller root (the elder rule is irrelevant: all vertices are born at 0).
            let (lo, hi) = if a < b { (a, b) } else { (b, a) };
            uf.parent[hi] = lo;
            if v > 0.0 {
                h0.push(Interval {
                    birth: 0.0,
                    death: f64::from(v),
                });
            }
        }
    }
    let components = (0..n).filter(|&x| uf.find(x) == x).count();
    h0.extend((0..components).map(|_| Interval {
        birth: 0.0,
        death: f64::INFINITY,
    }));
    let mut dims = vec![h0];
    if opts.max_dim == 0 {
        return Ok(Barcodes { dims });
    }

    // Dimension 1: reduce the triangle boundary columns (as sorted edge ranks; pivot = largest rank).
    let n_positive = positive.iter().filter(|&&p| p).count();
    let mut triangles: Vec<(f32, u64, [u32; 3])> = Vec::new();
    if n_positive > 0 {
        for i in 2..n {
            for j in 1..i {
                let rij = rank[i * (i - 1) / 2 + j];
                if rij == u32::MAX {
                    continue;
                }
                for k in 0..j {
                    let rik = rank[i * (i - 1) / 2 + k];
                    let rjk = rank[j * (j - 1) / 2 + k];
                    if rik == u32::MAX || rjk == u32::MAX {
                        continue;
                    }
                    if triangles.len() >= MAX_TRIANGLES {
                        return Err(RipserError::Unsupported(format!(
                            "more than {MAX_TRIANGLES} triangles ({n} points)"
                        )));
                    }
                    let diam = d(i, j).max(d(i, k)).max(d(j, k));
                    let (i6, j6, k6) = (i as u64, j as u64, k as u64);
                    let index = i6 * (i6 - 1) * (i6 - 2) / 6 + j6 * (j6 - 1) / 2 + k6;
                    let mut col = [rij, rik, rjk];
                    col.sort_unstable();
                    triangles.push((diam, index, col));
                }
            }
        }
    }
    triangles.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut pivot_col: Vec<Option<Vec<u32>>> = vec![None; edges.len()];
    let mut paired = 0usize;
    let mut h1 = Vec::new();
    let mut work: Vec<u32> = Vec::new();
    let mut merged: Vec<u32> = Vec::new();
    for &(diam, _, col) in &triangles {
        if paired == n_positive {
            break;
        }
        work.clear();
        work.extend_from_slice(&col);
        while let Some(&low) = work.last() {
            match &pivot_col[low as usize] {
                Some(other) => {
                    // work = work XOR other (both sorted).
                    merged.clear();
                    let (mut a, mut b) = (0, 0);
                    while a < work.len() && b < other.len() {
                        match work[a].cmp(&other[b]) {
                            std::cmp::Ordering::Less => {
                                merged.push(work[a]);
                                a += 1;
                            }
                            std::cmp::Ordering::Greater => {
                                merged.push(other[b]);
                                b += 1;
                            }
                            std::cmp::Ordering::Equal => {
                                a += 1;
                                b += 1;
                            }
                        }
                    }
                    merged.extend_from_slice(&work[a..]);
                    merged.extend_from_slice(&other[b..]);
                    std::mem::swap(&mut work, &mut merged);
                }
                None => {
                    paired += 1;
                    let birth = edges[low as usize].0;
                    if diam > birth {
                        h1.push(Interval {
                            birth: f64::from(birth),
                            death: f64::from(diam),
                        });
                    }
                    pivot_col[low as usize] = Some(work.clone());
                    break;
                }
            }
        }
    }
    for (r, &p) in positive.iter().enumerate() {
        if p && pivot_col[r].is_none() {
            h1.push(Interval {
                birth: f64::from(edges[r].0),
                death: f64::INFINITY,
            });
        }
    }
    dims.push(h1);
    Ok(Barcodes { dims })
}
