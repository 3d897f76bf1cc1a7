//! The entry point [`rips`]: validate the input ([`RipsInput`]), pick the threshold, estimate the
//! memory, run the engine in a local thread pool. The older per-shape functions are shorthands for
//! it.
//!
//! Memory: the cap ([`RipsOptions::memory_cap_bytes`]) is enforced twice. Before allocating,
//! what the run surely allocates (input copy, edge lists; for `max_dim >= 2` also the expected
//! number of higher simplices) is estimated (`estimate_memory`), and inputs above the cap are
//! refused with [`RipserError::MemoryCap`]. While the reduction runs, every structure that grows
//! claims its bytes from a [`MemoryMeter`] (see the `cohomology` module).
//!
//! Dense storage: a dense matrix of at most 16 384 points is expanded to full rows (in place,
//! `4 n^2` bytes in `f32`), so that enumerating the cofacets of a simplex streams its vertices'
//! rows; [`DenseStorage::Lower`] keeps the lower triangle instead (half the memory, slower).
//! Thresholded inputs with few edges under the threshold, and every input with the edge
//! collapse, run on a sparse graph of the edges kept.

use crate::barcodes::Barcodes;
use crate::binomial::BinomialTable;
use crate::cohomology::{Params, compute_barcodes};
use crate::complex::{Complex, DenseLower, DenseSquare, SparseGraph};
use crate::edge_collapse::collapse_edges;
use crate::error::RipserError;
use crate::memory_meter::MemoryMeter;
use crate::options::{CheckedOptions, DenseStorage, RipsOptions};
use crate::rips_input::{
    Metric, RipsInput, check_duplicates, clean_edges, full_to_lower, point_cloud_lower,
    validate_lower,
};
use crate::value::Value;

/// Barcodes of the Vietoris–Rips filtration of `input`, in dimensions `0..=max_dim` of
/// `options`, with the intervals of each dimension in Ripser's order. The one entry point of the
/// library: every input shape is validated and dispatched here (NaN, infinite and negative
/// distances and non-finite coordinates are refused with an error naming their index).
///
/// ```
/// use ripser_rs::{RipsInput, RipsOptions, rips};
/// // Four points on a square of side 1 (diagonals sqrt 2): one H1 class [1, sqrt 2).
/// let s = 2f64.sqrt();
/// let lower = [1.0, s, 1.0, 1.0, s, 1.0];
/// let bars = rips(&RipsInput::LowerF64 { n: 4, lower: &lower }, &RipsOptions::new())?;
/// assert_eq!(bars.intervals(1).len(), 1);
/// assert_eq!((bars.intervals(1)[0].birth, bars.intervals(1)[0].death), (1.0, s));
/// # Ok::<(), ripser_rs::RipserError>(())
/// ```
pub fn rips(input: &RipsInput<'_>, options: &RipsOptions) -> Result<Barcodes, RipserError> {
    let opts = options.check()?;
    let all_edges = || opts.threshold.unwrap_or(f64::INFINITY);
    match *input {
        RipsInput::LowerF32 { n, lower } => run_dense(n, validate_lower(n, lower)?, &opts),
        RipsInput::LowerF64 { n, lower } => run_dense(n, validate_lower(n, lower)?, &opts),
        RipsInput::FullF32 { n, full } => run_dense(n, full_to_lower(n, full)?, &opts),
        RipsInput::FullF64 { n, full } => run_dense(n, full_to_lower(n, full)?, &opts),
        RipsInput::PointCloud {
            n_points,
            ambient_dim,
            coords,
            metric,
        } => {
            let lower = point_cloud_lower(n_points, ambient_dim, coords, metric)?;
            run_dense(n_points, lower, &opts)
        }
        RipsInput::SparseF32 { n, edges } => {
            run_sparse(n, clean_edges(n, edges)?, all_edges(), &opts)
        }
        RipsInput::SparseF64 { n, edges } => {
            let mut clean = clean_edges(n, edges)?;
            check_duplicates(&mut clean)?;
            run_sparse(n, clean, all_edges(), &opts)
        }
    }
}

/// Shorthand for [`rips`] on [`RipsInput::LowerF32`]: the barcodes of a distance matrix given as
/// its lower triangle in Ripser's order, computed in `f32` exactly like Ripser.
pub fn rips_lower_f32(
    n: usize,
    lower: &[f32],
    opts: &RipsOptions,
) -> Result<Barcodes, RipserError> {
    rips(&RipsInput::LowerF32 { n, lower }, opts)
}

/// Shorthand for [`rips`] on [`RipsInput::LowerF64`] (kept for a release; prefer [`rips`]).
pub fn rips_lower_f64(
    n: usize,
    lower: &[f64],
    opts: &RipsOptions,
) -> Result<Barcodes, RipserError> {
    rips(&RipsInput::LowerF64 { n, lower }, opts)
}

/// Shorthand for [`rips`] on [`RipsInput::FullF64`] (kept for a release; prefer [`rips`]).
pub fn rips_full(n: usize, full: &[f64], opts: &RipsOptions) -> Result<Barcodes, RipserError> {
    rips(&RipsInput::FullF64 { n, full }, opts)
}

/// Shorthand for [`rips`] on a Euclidean [`RipsInput::PointCloud`] (kept for a release; prefer
/// [`rips`]).
pub fn rips_point_cloud(
    n_points: usize,
    ambient_dim: usize,
    coords: &[f64],
    opts: &RipsOptions,
) -> Result<Barcodes, RipserError> {
    let input = RipsInput::PointCloud {
        n_points,
        ambient_dim,
        coords,
        metric: Metric::Euclidean,
    };
    rips(&input, opts)
}

/// Shorthand for [`rips`] on [`RipsInput::SparseF64`] (kept for a release; prefer [`rips`]).
pub fn rips_sparse(
    n: usize,
    edges: &[(usize, usize, f64)],
    opts: &RipsOptions,
) -> Result<Barcodes, RipserError> {
    rips(&RipsInput::SparseF64 { n, edges }, opts)
}

/// Shorthand for [`rips`] on [`RipsInput::SparseF32`] (kept for a release; prefer [`rips`]).
pub fn rips_sparse_f32(
    n: usize,
    edges: &[(usize, usize, f32)],
    opts: &RipsOptions,
) -> Result<Barcodes, RipserError> {
    rips(&RipsInput::SparseF32 { n, edges }, opts)
}

/// Ripser's enclosing radius `min_i max_j d(i, j)` of a lower-triangular matrix (0 for one point).
pub fn enclosing_radius<T: Copy + PartialOrd + Into<f64>>(n: usize, lower: &[T]) -> f64 {
    let mut row_max = vec![0.0f64; n];
    let mut k = 0;
    for i in 1..n {
        for j in 0..i {
            let Some(&d) = lower.get(k) else { break };
            let d: f64 = d.into();
            k += 1;
            if d > row_max[i] {
                row_max[i] = d;
            }
            if d > row_max[j] {
                row_max[j] = d;
            }
        }
    }
    row_max.into_iter().fold(f64::INFINITY, f64::min)
}

fn run_dense<V: Value>(
    n: usize,
    lower: Vec<V>,
    opts: &CheckedOptions,
) -> Result<Barcodes, RipserError> {
    let thr = match opts.threshold {
        Some(t) => t,
        None => enclosing_radius_v(n, &lower),
    };
    let thr_v = V::floor_from_f64(thr);
    let m = lower.iter().filter(|&&d| d <= thr_v).count();
    let total = lower.len();
    let dense_bytes = (total * std::mem::size_of::<V>()) as u64;
    if opts.collapse || (opts.threshold.is_some() && (m as f64) < 0.3 * total as f64) {
        // Sparse representation of the thresholded graph (edge-collapsed if requested).
        check_memory(
            n,
            m,
            opts,
            dense_bytes + (m * (8 + std::mem::size_of::<V>())) as u64,
        )?;
        let mut edges: Vec<(u32, u32, V)> = Vec::with_capacity(m);
        let mut k = 0;
        for i in 1..n {
            for j in 0..i {
                if lower[k] <= thr_v {
                    edges.push((i as u32, j as u32, lower[k]));
                }
                k += 1;
            }
        }
        drop(lower);
        let edges = if opts.collapse {
            collapse_edges(n, edges, opts.collapse_threads)?
        } else {
            edges
        };
        let graph = SparseGraph::from_edges(
            n,
            edges.iter().map(|&(i, j, d)| (i as usize, j as usize, d)),
        );
        drop(edges);
        let no_collapse = CheckedOptions {
            collapse: false,
            ..opts.clone()
        };
        run_complex(graph, thr, &no_collapse, 0)
    } else if opts.dense_storage == DenseStorage::Square
        || (opts.dense_storage == DenseStorage::Auto && n <= MAX_SQUARE_VERTICES)
    {
        // Refused inputs are refused before the matrix grows: an index overflow first (as on
        // the other paths), then the memory estimate.
        BinomialTable::new(n, opts.max_dim + 2, opts.max_dim)?;
        check_memory(n, m, opts, DenseSquare::<V>::bytes_for(n))?;
        run_complex(
            DenseSquare::from_lower(n, lower),
            thr,
            opts,
            DenseSquare::<V>::bytes_for(n),
        )
    } else {
        run_complex(DenseLower::new(n, lower), thr, opts, dense_bytes)
    }
}

/// Largest `n` for which a dense matrix is expanded to full rows ([`DenseSquare`]: `4 n^2` bytes
/// in `f32`, 1 GiB at this bound); above it the lower triangle is kept.
const MAX_SQUARE_VERTICES: usize = 16_384;

fn enclosing_radius_v<V: Value>(n: usize, lower: &[V]) -> f64 {
    let mut row_max = vec![V::ZERO; n];
    let mut k = 0;
    for i in 1..n {
        for j in 0..i {
            let d = lower[k];
            k += 1;
            row_max[i] = row_max[i].vmax(d);
            row_max[j] = row_max[j].vmax(d);
        }
    }
    row_max
        .into_iter()
        .map(Value::to_f64)
        .fold(f64::INFINITY, f64::min)
}

/// Up-front estimate (bytes) of the memory that can be predicted before the reduction runs, for
/// `n` vertices and `m` edges under the threshold: `base` (the copy of the input and, on the
/// sparse and collapse paths, the edge lists and bit matrix), 64 bytes per vertex, 16 bytes per
/// edge for the sorted edge list of dimension 0, 8 more per edge when `max_dim >= 1` (every edge
/// that closes a cycle is then listed as a column or as an apparent pair, 8 bytes at least) and,
/// for `max_dim >= 2`, 72 bytes per expected simplex of dimension `2..=max_dim` (columns to reduce,
/// pivot map), the simplex counts taken from an Erdos-Renyi graph of the same edge density.
///
/// Up to dimension 1 it counts only what the computation surely allocates, so a cap is refused up
/// front only if no run could fit it. It does not, and cannot, bound the columns to reduce (only
/// edges that are not zero-apparent become columns), the stored reduction columns and the working
/// heaps: their size depends on the order of the simplices and on ties (trajectory matrices with
/// many zero distances make them grow far beyond the edges). Those are counted while the
/// reduction runs (see [`crate::memory_meter`]) against the same cap.
fn estimate_memory(n: usize, m: usize, max_dim: usize, base: u64) -> u64 {
    let pairs = (n as f64) * (n as f64 - 1.0) / 2.0;
    let density = if pairs > 0.0 { m as f64 / pairs } else { 0.0 };
    // Edges: the sorted list; with dimension 1, the column or apparent-pair list.
    let per_edge = if max_dim >= 1 { 24.0 } else { 16.0 };
    let mut bytes = base as f64 + (n as f64) * 64.0 + m as f64 * per_edge;
    let mut binom = n as f64; // C(n, k + 1), running
    for d in 1..=max_dim {
        binom = binom * (n as f64 - d as f64) / (d as f64 + 1.0);
        if d >= 2 {
            let faces = ((d + 1) * d / 2) as i32;
            let count = binom * density.powi(faces);
            bytes += count * 72.0;
        }
    }
    if bytes > u64::MAX as f64 {
        u64::MAX
    } else {
        bytes as u64
    }
}

fn run_complex<V: Value, C: Complex<V> + CollapseInput<V>>(
    cx: C,
    thr: f64,
    opts: &CheckedOptions,
    base_bytes: u64,
) -> Result<Barcodes, RipserError> {
    let n = cx.n();
    let binom = BinomialTable::new(n, opts.max_dim + 2, opts.max_dim)?;
    let thr_v = if thr.is_infinite() {
        V::INFINITY
    } else {
        V::floor_from_f64(thr)
    };
    let m = cx.count_edges(thr_v);
    check_memory(n, m, opts, base_bytes)?;
    let params = Params {
        max_dim: opts.max_dim,
        threshold: thr_v,
        modulus: opts.modulus,
        cocycles: opts.cocycles,
        threads: opts.threads,
        edge_streams: opts.edge_streams,
        n_edges: m,
    };
    // Runtime guard: the input and the tables are in use from the start; the reduction's
    // structures claim their bytes as they grow.
    let meter = MemoryMeter::new(
        opts.memory_cap_bytes,
        cx.heap_bytes().saturating_add(binom.heap_bytes()),
    );
    let work = || compute_barcodes(&cx, &binom, &params, &meter);
    let raw = if opts.threads > 1 {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(opts.threads)
            .build()
            .map_err(|e| RipserError::ThreadPool(e.to_string()))?;
        pool.install(work)
    } else {
        work()
    }?;
    #[cfg(test)]
    LAST_PEAK.with(|c| c.set(meter.peak()));
    Ok(Barcodes {
        dims: raw.dims,
        cocycles: raw.cocycles,
        threshold: thr_v.to_f64(),
        n_points: n,
    })
}

#[cfg(test)]
thread_local! {
    /// Peak bytes counted by the memory meter in this thread's last successful run (tests).
    static LAST_PEAK: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// Edge counting for the memory estimate.
pub(crate) trait CollapseInput<V: Value> {
    /// Number of edges of length `<= thr`.
    fn count_edges(&self, thr: V) -> usize;
}

impl<V: Value> CollapseInput<V> for DenseLower<V> {
    fn count_edges(&self, thr: V) -> usize {
        self.values().iter().filter(|&&d| d <= thr).count()
    }
}

impl<V: Value> CollapseInput<V> for DenseSquare<V> {
    fn count_edges(&self, thr: V) -> usize {
        self.count_edges_below(thr)
    }
}

impl<V: Value> CollapseInput<V> for SparseGraph<V> {
    fn count_edges(&self, thr: V) -> usize {
        self.count_edges_below(thr)
    }
}

fn run_sparse<V: Value>(
    n: usize,
    edges: Vec<(usize, usize, V)>,
    thr: f64,
    opts: &CheckedOptions,
) -> Result<Barcodes, RipserError> {
    let thr_v = if thr.is_infinite() {
        V::INFINITY
    } else {
        V::floor_from_f64(thr)
    };
    if opts.collapse {
        if n > u32::MAX as usize {
            return Err(RipserError::Shape(
                "edge collapse supports fewer than 2^32 vertices".into(),
            ));
        }
        let kept: Vec<(u32, u32, V)> = edges
            .iter()
            .filter(|e| e.2 <= thr_v && e.0 != e.1)
            .map(|&(i, j, d)| (i as u32, j as u32, d))
            .collect();
        let bits = (n as u128 * n.div_ceil(64) as u128 * 8).min(u64::MAX as u128) as u64;
        check_memory(
            n,
            kept.len(),
            opts,
            (kept.len() as u64 * 16 + n as u64 * 80).saturating_add(bits),
        )?;
        drop(edges);
        reserve_per_vertex(n, opts.max_dim)?;
        let kept = collapse_edges(n, kept, opts.collapse_threads)?;
        let graph =
            SparseGraph::from_edges(n, kept.iter().map(|&(i, j, d)| (i as usize, j as usize, d)));
        let no_collapse = CheckedOptions {
            collapse: false,
            ..opts.clone()
        };
        run_complex(graph, thr, &no_collapse, 0)
    } else {
        check_memory(
            n,
            edges.len(),
            opts,
            edges.len() as u64 * 32 + n as u64 * 80,
        )?;
        reserve_per_vertex(n, opts.max_dim)?;
        let graph = SparseGraph::from_edges(n, edges);
        run_complex(graph, thr, opts, 0)
    }
}

/// Asks the system for the memory every vertex of a sparse input costs (its neighbour list, its row of the
/// binomial table up to `max_dim + 2` vertices, its union-find entry and its dimension-0 bar) in one
/// reservation, released at once: a sparse input names its vertex count apart from its size, and a count the
/// system cannot hold is then an error rather than an abort at the first allocation. (The memory cap is the
/// first line; this one catches a cap raised beyond what the system gives.)
fn reserve_per_vertex(n: usize, max_dim: usize) -> Result<(), RipserError> {
    let per_vertex = std::mem::size_of::<Vec<(usize, f64)>>() + 8 * (max_dim + 3) + 16 + 16;
    let refused = |bytes: u64| RipserError::Allocation {
        bytes,
        what: format!("{n} vertices"),
    };
    let bytes = n.checked_mul(per_vertex).ok_or_else(|| refused(u64::MAX))?;
    let mut probe: Vec<u8> = Vec::new();
    probe
        .try_reserve_exact(bytes)
        .map_err(|_| refused(bytes as u64))
}

fn check_memory(n: usize, m: usize, opts: &CheckedOptions, base: u64) -> Result<(), RipserError> {
    let est = estimate_memory(n, m, opts.max_dim, base);
    if est > opts.memory_cap_bytes {
        return Err(RipserError::MemoryCap {
            estimated_bytes: est,
            cap_bytes: opts.memory_cap_bytes,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rips_input::row_of;

    #[test]
    fn row_of_matches() {
        let mut k = 0;
        for i in 1..50 {
            for _ in 0..i {
                assert_eq!(row_of(k), i);
                k += 1;
            }
        }
    }

    #[test]
    fn memory_cap_refuses() {
        let n = 300;
        let lower = vec![1.0f64; n * (n - 1) / 2];
        let opts = RipsOptions::new().max_dim(2).memory_cap_bytes(1 << 20);
        assert!(matches!(
            rips_lower_f64(n, &lower, &opts),
            Err(RipserError::MemoryCap { .. })
        ));
        let opts = RipsOptions::new()
            .max_dim(2)
            .collapse(true)
            .memory_cap_bytes(1 << 20);
        assert!(matches!(
            rips_lower_f64(n, &lower, &opts),
            Err(RipserError::MemoryCap { .. })
        ));
    }

    #[test]
    fn bad_values_are_named() {
        let err = rips_lower_f64(3, &[1.0, f64::NAN, 2.0], &RipsOptions::new()).unwrap_err();
        assert!(err.to_string().contains("lower[1]"), "{err}");
        let err = rips_lower_f32(3, &[1.0, 2.0, -1.0], &RipsOptions::new()).unwrap_err();
        assert!(err.to_string().contains("lower[2]"), "{err}");
        assert!(rips_lower_f32(3, &[1.0, 2.0], &RipsOptions::new()).is_err());
        assert!(rips_lower_f32(0, &[], &RipsOptions::new()).is_err());
        let err = rips_point_cloud(2, 2, &[0.0, 1.0, f64::INFINITY, 0.0], &RipsOptions::new())
            .unwrap_err();
        assert!(err.to_string().contains("points[1][0]"), "{err}");
        assert!(rips_full(2, &[0.0, 1.0, 2.0, 0.0], &RipsOptions::new()).is_err());
        assert!(rips_sparse(2, &[(0, 5, 1.0)], &RipsOptions::new()).is_err());
    }

    #[test]
    fn entry_points_agree() {
        // Square with diagonals: one H1 bar [1, sqrt 2).
        let s = 2f64.sqrt();
        let lower = [1.0, s, 1.0, 1.0, s, 1.0];
        let o = RipsOptions::new().max_dim(1);
        let a = rips_lower_f64(4, &lower, &o).unwrap();
        let pts = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
        let b = rips_point_cloud(4, 2, &pts, &o).unwrap();
        let mut full = vec![0.0; 16];
        let mut k = 0;
        for i in 0..4 {
            for j in 0..i {
                full[i * 4 + j] = lower[k];
                full[j * 4 + i] = lower[k];
                k += 1;
            }
        }
        let c = rips_full(4, &full, &o).unwrap();
        let edges: Vec<(usize, usize, f64)> = (0..4)
            .flat_map(|i| (0..i).map(move |j| (i, j)))
            .zip(lower)
            .map(|((i, j), d)| (i, j, d))
            .collect();
        let d = rips_sparse(4, &edges, &o).unwrap();
        for x in [&b, &c, &d] {
            assert_eq!(x.intervals(0).len(), a.intervals(0).len());
            assert_eq!(x.intervals(1).len(), 1);
            assert!((x.intervals(1)[0].death - s).abs() < 1e-12);
        }
        assert_eq!(
            a.intervals(1),
            &[crate::Interval {
                birth: 1.0,
                death: s
            }]
        );
    }

    /// Every [`RipsInput`] variant through [`rips`]: the square with diagonals in each shape,
    /// and the shorthands give what `rips` gives.
    #[test]
    fn rips_dispatches_every_input() {
        let s = 2f64.sqrt();
        let lower = [1.0, s, 1.0, 1.0, s, 1.0];
        let lower32 = lower.map(|d| d as f32);
        let mut full = vec![0.0; 16];
        let mut k = 0;
        for i in 0..4 {
            for j in 0..i {
                full[i * 4 + j] = lower[k];
                full[j * 4 + i] = lower[k];
                k += 1;
            }
        }
        let full32: Vec<f32> = full.iter().map(|&d| d as f32).collect();
        let pts = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
        let edges: Vec<(usize, usize, f64)> = (0..4)
            .flat_map(|i| (0..i).map(move |j| (i, j)))
            .zip(lower)
            .map(|((i, j), d)| (i, j, d))
            .collect();
        let edges32: Vec<(usize, usize, f32)> =
            edges.iter().map(|&(i, j, d)| (i, j, d as f32)).collect();
        let o = RipsOptions::new();
        let cloud = |metric| RipsInput::PointCloud {
            n_points: 4,
            ambient_dim: 2,
            coords: &pts,
            metric,
        };
        let f32_bar = (1.0, f64::from(s as f32));
        for (input, bar) in [
            (
                RipsInput::LowerF32 {
                    n: 4,
                    lower: &lower32,
                },
                f32_bar,
            ),
            (
                RipsInput::LowerF64 {
                    n: 4,
                    lower: &lower,
                },
                (1.0, s),
            ),
            (
                RipsInput::FullF32 {
                    n: 4,
                    full: &full32,
                },
                f32_bar,
            ),
            (RipsInput::FullF64 { n: 4, full: &full }, (1.0, s)),
            (cloud(Metric::Euclidean), (1.0, s)),
            // On the unit square: diagonals 2 (L1) and 1 (L-infinity, no cycle).
            (cloud(Metric::Manhattan), (1.0, 2.0)),
            (
                RipsInput::SparseF32 {
                    n: 4,
                    edges: &edges32,
                },
                f32_bar,
            ),
            (
                RipsInput::SparseF64 {
                    n: 4,
                    edges: &edges,
                },
                (1.0, s),
            ),
        ] {
            assert_eq!(input.n_points(), 4);
            let bars = rips(&input, &o).unwrap();
            assert_eq!(bars.intervals(0).len(), 4, "{input:?}");
            let h1: Vec<(f64, f64)> = bars
                .intervals(1)
                .iter()
                .map(|i| (i.birth, i.death))
                .collect();
            assert_eq!(h1, vec![bar], "{input:?}");
        }
        assert!(
            rips(&cloud(Metric::Chebyshev), &o)
                .unwrap()
                .intervals(1)
                .is_empty()
        );
        assert_eq!(
            rips_lower_f32(4, &lower32, &o).unwrap(),
            rips(
                &RipsInput::LowerF32 {
                    n: 4,
                    lower: &lower32
                },
                &o
            )
            .unwrap()
        );
        let bad = [0.0f32, 1.0, 2.0, 0.0];
        let err = rips(&RipsInput::FullF32 { n: 2, full: &bad }, &o).unwrap_err();
        assert!(err.to_string().contains("full[1][0]"), "{err}");
    }

    #[test]
    fn enclosing_radius_simple() {
        // Points 0, 1, 3 on a line: rows max 3, 2, 3 -> 2.
        let lower = [1.0f64, 3.0, 2.0];
        assert_eq!(enclosing_radius(3, &lower), 2.0);
        assert_eq!(enclosing_radius::<f64>(1, &[]), 0.0);
    }

    /// Integer distances in `0..levels` (many ties) on `n` points.
    fn tied_lower(n: usize, levels: u32, seed: u64) -> Vec<f64> {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n * (n - 1) / 2)
            .map(|_| f64::from(rng.random_range(0..levels)))
            .collect()
    }

    /// Regression: a 4900-segment trajectory matrix reached 18 GB under a 16 GiB cap (the
    /// up-front estimate fitted the cap; the reduction's working columns and stored reduction
    /// columns outgrew it). Fixed in 0f25052 (the runtime memory guard, `ReductionMemoryCap`):
    /// the guard must stop with an error, for every thread count.
    #[test]
    fn memory_cap_counts_reduction_columns() {
        let n = 160;
        let lower = tied_lower(n, 20, 7);
        let thr = enclosing_radius(n, &lower);
        let m = lower.iter().filter(|&&d| d <= thr).count();
        let est = estimate_memory(n, m, 1, (lower.len() * 8) as u64);
        let free = rips_lower_f64(n, &lower, &RipsOptions::new().max_dim(1)).unwrap();
        let peak = LAST_PEAK.with(|c| c.get());
        assert!(
            peak > 4 * est,
            "input too easy: peak {peak}, estimate {est}"
        );
        let cap = 2 * est;
        for threads in [1, 2] {
            let opts = RipsOptions::new()
                .max_dim(1)
                .threads(threads)
                .memory_cap_bytes(cap);
            match rips_lower_f64(n, &lower, &opts) {
                Err(RipserError::ReductionMemoryCap {
                    dim,
                    used_bytes,
                    requested_bytes,
                    cap_bytes,
                }) => {
                    assert_eq!(dim, 1);
                    assert_eq!(cap_bytes, cap);
                    assert!(used_bytes <= cap && used_bytes + requested_bytes > cap);
                }
                other => panic!("threads {threads}: expected ReductionMemoryCap, got {other:?}"),
            }
        }
        // The message names the cap, the bytes in use and the dimension.
        let err = rips_lower_f64(n, &lower, &RipsOptions::new().memory_cap_bytes(cap)).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains(&cap.to_string()) && msg.contains("dimension 1"),
            "{msg}"
        );
        // A cap just above the peak lets it through unchanged.
        let opts = RipsOptions::new().max_dim(1).memory_cap_bytes(peak);
        assert_eq!(rips_lower_f64(n, &lower, &opts).unwrap(), free);
    }

    /// Up to dimension 1 the up-front estimate counts only what the run surely allocates: it is
    /// never above the metered peak (so a cap is refused up front only if no run could fit),
    /// with ties and without, in dimensions 0 and 1.
    #[test]
    fn estimate_is_below_the_metered_peak() {
        use rand::{RngExt, SeedableRng};
        for (n, levels, dim) in [
            (30usize, 0u32, 1usize),
            (80, 0, 1),
            (150, 0, 1),
            (150, 5, 1),
            (80, 3, 0),
            (200, 0, 0),
        ] {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
            let lower: Vec<f64> = (0..n * (n - 1) / 2)
                .map(|_| {
                    if levels == 0 {
                        rng.random_range(0.0..1.0)
                    } else {
                        f64::from(rng.random_range(0..levels))
                    }
                })
                .collect();
            rips_lower_f64(n, &lower, &RipsOptions::new().max_dim(dim)).unwrap();
            let peak = LAST_PEAK.with(|c| c.get());
            let thr = enclosing_radius(n, &lower);
            let m = lower.iter().filter(|&&d| d <= thr).count();
            let est = estimate_memory(n, m, dim, DenseSquare::<f64>::bytes_for(n));
            assert!(
                est <= peak,
                "n {n} levels {levels} dim {dim}: estimate {est}, peak {peak}"
            );
        }
    }

    /// Under a cap well below the uncapped peak the working heaps are compacted (their cancelling
    /// entries dropped) instead of the reduction stopping; the barcode, in the same order, is the
    /// uncapped one, and the metered peak stays under the cap, at 1 and 2 threads. The heaps that
    /// grow are the eager ones (dimension 1 with edge streams keeps them small: its peak is far
    /// lower, and a cap at that peak is enough).
    #[test]
    fn capped_reduction_compacts_heaps() {
        let n = 160;
        let lower = tied_lower(n, 20, 7);
        let streams = RipsOptions::new().max_dim(1);
        let free = rips_lower_f64(n, &lower, &streams).unwrap();
        let streams_peak = LAST_PEAK.with(|c| c.get());
        let opts = streams.clone().edge_streams(false);
        assert_eq!(rips_lower_f64(n, &lower, &opts).unwrap(), free);
        let peak = LAST_PEAK.with(|c| c.get());
        assert!(streams_peak < peak, "streams {streams_peak}, eager {peak}");
        let at_peak = streams.memory_cap_bytes(streams_peak);
        assert_eq!(rips_lower_f64(n, &lower, &at_peak).unwrap(), free);
        for (threads, cap) in [(1, peak * 3 / 10), (2, peak / 2)] {
            let capped = opts.clone().threads(threads).memory_cap_bytes(cap);
            assert_eq!(
                rips_lower_f64(n, &lower, &capped).unwrap(),
                free,
                "threads {threads}"
            );
        }
        // At one thread the reduction runs on this thread: the cap made it compact its heaps.
        let before = crate::cohomology::COMPACTIONS.with(|c| c.get());
        let capped = opts.clone().memory_cap_bytes(peak * 3 / 10);
        rips_lower_f64(n, &lower, &capped).unwrap();
        assert!(crate::cohomology::COMPACTIONS.with(|c| c.get()) > before);
    }

    #[test]
    fn generous_cap_gives_same_barcode() {
        for (n, levels, dim) in [(60usize, 4u32, 2usize), (90, 20, 1)] {
            let lower = tied_lower(n, levels, 11);
            let none = RipsOptions::new().max_dim(dim).memory_cap_bytes(u64::MAX);
            let reference = rips_lower_f64(n, &lower, &none).unwrap();
            for threads in [1, 2, 3] {
                for collapse in [false, true] {
                    let opts = RipsOptions::new()
                        .max_dim(dim)
                        .threads(threads)
                        .collapse(collapse)
                        .cocycles(!collapse)
                        .memory_cap_bytes(1 << 30);
                    let bars = rips_lower_f64(n, &lower, &opts).unwrap();
                    for d in 0..=dim {
                        let mut a = bars.intervals(d).to_vec();
                        let mut b = reference.intervals(d).to_vec();
                        let key = |x: &crate::Interval| (x.birth.to_bits(), x.death.to_bits());
                        a.sort_by_key(key);
                        b.sort_by_key(key);
                        assert_eq!(a, b, "n {n} dim {d} threads {threads} collapse {collapse}");
                        if !collapse {
                            assert_eq!(bars.intervals(d), reference.intervals(d));
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn reduction_cap_in_higher_dimension_and_sparse() {
        // Dimension 2 columns (triangles) and the sparse path are metered too. A tied input whose
        // dimension-2 reduction needs more than the up-front estimate: refused while it runs under
        // a cap at the estimate; under a tenth more (far below its uncapped peak) the near-cap
        // growth and compaction let it through with the uncapped barcode.
        let (n2, lower2) = (70, tied_lower(70, 10, 3));
        let opts = RipsOptions::new().max_dim(2);
        let free = rips_lower_f64(n2, &lower2, &opts).unwrap();
        let peak = LAST_PEAK.with(|c| c.get());
        let est = estimate_memory(n2, lower2.len(), 2, DenseSquare::<f64>::bytes_for(n2));
        assert!(est * 11 / 10 < peak, "estimate {est}, peak {peak}");
        match rips_lower_f64(n2, &lower2, &opts.clone().memory_cap_bytes(est)) {
            Err(RipserError::ReductionMemoryCap { dim, .. }) => assert_eq!(dim, 2),
            other => panic!("expected a refusal in dimension 2, got {other:?}"),
        }
        let capped = opts.clone().memory_cap_bytes(est * 11 / 10);
        assert_eq!(rips_lower_f64(n2, &lower2, &capped).unwrap(), free);
        let n = 50;
        let lower = tied_lower(n, 6, 3);
        let edges: Vec<(usize, usize, f64)> = (1..n)
            .flat_map(|i| (0..i).map(move |j| (i, j)))
            .zip(&lower)
            .map(|((i, j), &d)| (i, j, d))
            .collect();
        let sparse = rips_sparse(n, &edges, &opts).unwrap();
        let peak = LAST_PEAK.with(|c| c.get());
        assert_eq!(sparse.intervals(2).len(), {
            let t = rips_lower_f64(n, &lower, &opts.clone().threshold(f64::INFINITY)).unwrap();
            t.intervals(2).len()
        });
        let small = RipsOptions::new().max_dim(2).memory_cap_bytes(peak / 2);
        assert!(matches!(
            rips_sparse(n, &edges, &small),
            Err(RipserError::ReductionMemoryCap { .. }) | Err(RipserError::MemoryCap { .. })
        ));
    }

    /// Tied inputs make columns of one parallel block end on the same pivot; the conflicting
    /// columns are redone (aa47e53, after 3882296 had them continue from their first-pass state).
    /// Barcodes and cocycles must equal the sequential ones for every thread count.
    #[test]
    fn threads_give_identical_cocycles_on_ties() {
        for (n, levels, dim) in [(120usize, 20u32, 1usize), (40, 5, 2)] {
            let lower = tied_lower(n, levels, 5);
            let o = RipsOptions::new().max_dim(dim).cocycles(true).modulus(3);
            let seq = rips_lower_f64(n, &lower, &o).unwrap();
            for threads in [2, 3] {
                let par = rips_lower_f64(n, &lower, &o.clone().threads(threads)).unwrap();
                assert_eq!(par, seq, "n {n} threads {threads}");
            }
        }
    }
}
