//! The input shapes of [`rips`](crate::rips) ([`RipsInput`], [`Metric`]) and their validation:
//! shapes checked, NaN, infinite and negative distances and non-finite coordinates refused with
//! an error naming their index, `-0.0` made `0.0`.

use crate::error::RipserError;
use crate::value::Value;

/// The input of a barcode computation: a finite metric space (or any symmetric non-negative
/// dissimilarity) in one of the shapes [`rips`] reads. Dense matrices and sparse edge lists come
/// in `f32` (computed in `f32`, exactly like Ripser) or `f64` (computed in `f64`); point clouds
/// are in `f64`, their distances computed and the filtration evaluated in `f64`.
///
/// ```
/// use ripser_rs::{Metric, RipsInput};
/// let lower = [1.0f32, 2.0, 1.5];
/// let a = RipsInput::LowerF32 { n: 3, lower: &lower };
/// let coords = [0.0, 0.0, 3.0, 4.0];
/// let b = RipsInput::PointCloud { n_points: 2, ambient_dim: 2, coords: &coords, metric: Metric::Euclidean };
/// assert_eq!(a.n_points(), 3);
/// assert_eq!(b.n_points(), 2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum RipsInput<'a> {
    /// A distance matrix as its lower triangle in Ripser's order (`d(i, j)` for `i > j` at
    /// `i (i - 1) / 2 + j`), computed in `f32` exactly like Ripser.
    LowerF32 {
        /// Number of points.
        n: usize,
        /// The `n (n - 1) / 2` distances.
        lower: &'a [f32],
    },
    /// As [`RipsInput::LowerF32`] with `f64` distances, computed in `f64`.
    LowerF64 {
        /// Number of points.
        n: usize,
        /// The `n (n - 1) / 2` distances.
        lower: &'a [f64],
    },
    /// A full symmetric `n x n` distance matrix (row-major), computed in `f32`. The diagonal is
    /// ignored; the matrix must be exactly symmetric.
    FullF32 {
        /// Number of points.
        n: usize,
        /// The `n * n` entries.
        full: &'a [f32],
    },
    /// As [`RipsInput::FullF32`] with `f64` distances, computed in `f64`.
    FullF64 {
        /// Number of points.
        n: usize,
        /// The `n * n` entries.
        full: &'a [f64],
    },
    /// `n_points` points in `R^ambient_dim`, `coords` row-major, with the distances of
    /// `metric` (computed, and the filtration evaluated, in `f64`).
    PointCloud {
        /// Number of points.
        n_points: usize,
        /// Coordinates per point.
        ambient_dim: usize,
        /// The `n_points * ambient_dim` coordinates (finite).
        coords: &'a [f64],
        /// The distance between two points.
        metric: Metric,
    },
    /// A sparse distance graph on `n` vertices, edges `(i, j, d)` with `f32` lengths, computed in
    /// `f32` like Ripser's sparse mode. Self-loops are ignored; missing edges are absent from the
    /// filtration; without a threshold all edges are used.
    SparseF32 {
        /// Number of vertices.
        n: usize,
        /// The edges.
        edges: &'a [(usize, usize, f32)],
    },
    /// As [`RipsInput::SparseF32`] with `f64` lengths, computed in `f64`; duplicate edges must
    /// agree.
    SparseF64 {
        /// Number of vertices.
        n: usize,
        /// The edges.
        edges: &'a [(usize, usize, f64)],
    },
}

impl RipsInput<'_> {
    /// The number of points (vertices) of the input.
    pub fn n_points(&self) -> usize {
        match *self {
            Self::LowerF32 { n, .. }
            | Self::LowerF64 { n, .. }
            | Self::FullF32 { n, .. }
            | Self::FullF64 { n, .. }
            | Self::SparseF32 { n, .. }
            | Self::SparseF64 { n, .. } => n,
            Self::PointCloud { n_points, .. } => n_points,
        }
    }
}

/// The distance between the points of a [`RipsInput::PointCloud`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Metric {
    /// The Euclidean distance (squares summed in coordinate order, then the square root).
    #[default]
    Euclidean,
    /// The sum of the coordinates' absolute differences (L1).
    Manhattan,
    /// The largest of the coordinates' absolute differences (L-infinity).
    Chebyshev,
}

/// The lower triangle of a full matrix, checked for symmetry and validated.
pub(crate) fn full_to_lower<V: Value>(n: usize, full: &[V]) -> Result<Vec<V>, RipserError> {
    if n == 0 {
        return Err(RipserError::EmptyInput);
    }
    if full.len()
        != n.checked_mul(n)
            .ok_or(RipserError::Shape("n * n overflows".into()))?
    {
        return Err(RipserError::Shape(format!(
            "full matrix has {} entries, expected {n} x {n}",
            full.len()
        )));
    }
    let mut lower = Vec::with_capacity(n * (n - 1) / 2);
    for i in 0..n {
        for j in 0..i {
            let (a, b) = (full[i * n + j], full[j * n + i]);
            if a != b && !(a.to_f64().is_nan() && b.to_f64().is_nan()) {
                return Err(RipserError::InvalidValue {
                    location: format!("full[{i}][{j}]"),
                    value: format!("{}", a.to_f64()),
                    reason: "matrix is not symmetric",
                });
            }
            lower.push(a);
        }
    }
    validate_lower(n, &lower)
}

/// The validated lower triangle of the distances of a point cloud.
pub(crate) fn point_cloud_lower(
    n_points: usize,
    ambient_dim: usize,
    coords: &[f64],
    metric: Metric,
) -> Result<Vec<f64>, RipserError> {
    check_point_cloud(n_points, ambient_dim, coords)?;
    // The raw distances are dropped once validated (one copy of the matrix in memory).
    validate_lower(
        n_points,
        &metric_lower(n_points, ambient_dim, coords, metric),
    )
}

/// A point cloud's shape and coordinates checked: at least one point, `n_points * ambient_dim`
/// finite coordinates.
pub(crate) fn check_point_cloud(
    n_points: usize,
    ambient_dim: usize,
    coords: &[f64],
) -> Result<(), RipserError> {
    if n_points == 0 {
        return Err(RipserError::EmptyInput);
    }
    if coords.len() != n_points.saturating_mul(ambient_dim) {
        return Err(RipserError::Shape(format!(
            "{} coordinates for {n_points} points in dimension {ambient_dim}",
            coords.len()
        )));
    }
    for (k, &c) in coords.iter().enumerate() {
        if !c.is_finite() {
            return Err(RipserError::InvalidValue {
                location: format!(
                    "points[{}][{}]",
                    k / ambient_dim.max(1),
                    k % ambient_dim.max(1)
                ),
                value: format!("{c}"),
                reason: "coordinates must be finite",
            });
        }
    }
    Ok(())
}

/// The edges with their vertices and lengths checked, self-loops dropped and `-0.0` made `0.0`.
pub(crate) fn clean_edges<V: Value + std::ops::Add<Output = V>>(
    n: usize,
    edges: &[(usize, usize, V)],
) -> Result<Vec<(usize, usize, V)>, RipserError> {
    if n == 0 {
        return Err(RipserError::EmptyInput);
    }
    let mut clean = Vec::with_capacity(edges.len());
    for (k, &(i, j, d)) in edges.iter().enumerate() {
        if i >= n || j >= n {
            return Err(RipserError::Shape(format!(
                "edge {k} ({i}, {j}) has a vertex >= n = {n}"
            )));
        }
        check_distance(d.to_f64(), || format!("edge {k} ({i}, {j})"))?;
        if i != j {
            clean.push((i, j, d + V::ZERO));
        }
    }
    Ok(clean)
}

/// Sorts the edges by their vertex pairs and refuses duplicates of different lengths.
pub(crate) fn check_duplicates(clean: &mut [(usize, usize, f64)]) -> Result<(), RipserError> {
    clean.sort_by_key(|a| (a.0.min(a.1), a.0.max(a.1)));
    for w in clean.windows(2) {
        let ka = (w[0].0.min(w[0].1), w[0].0.max(w[0].1));
        let kb = (w[1].0.min(w[1].1), w[1].0.max(w[1].1));
        if ka == kb && w[0].2 != w[1].2 {
            return Err(RipserError::InvalidValue {
                location: format!("edge ({}, {})", ka.0, ka.1),
                value: format!("{} and {}", w[0].2, w[1].2),
                reason: "duplicate edge with different lengths",
            });
        }
    }
    Ok(())
}

fn check_distance<F: Fn() -> String>(d: f64, loc: F) -> Result<(), RipserError> {
    if d.is_nan() {
        return Err(RipserError::InvalidValue {
            location: loc(),
            value: "NaN".into(),
            reason: "distances must not be NaN",
        });
    }
    if d.is_infinite() {
        return Err(RipserError::InvalidValue {
            location: loc(),
            value: format!("{d}"),
            reason: "distances must be finite",
        });
    }
    if d < 0.0 {
        return Err(RipserError::InvalidValue {
            location: loc(),
            value: format!("{d}"),
            reason: "distances must be non-negative",
        });
    }
    Ok(())
}

/// Checks the length and values of a lower triangle; normalises `-0.0` to `0.0`.
pub(crate) fn validate_lower<V: Value>(n: usize, lower: &[V]) -> Result<Vec<V>, RipserError> {
    if n == 0 {
        return Err(RipserError::EmptyInput);
    }
    let expected = (n as u128) * (n as u128 - 1) / 2;
    if lower.len() as u128 != expected {
        return Err(RipserError::Shape(format!(
            "lower triangle of {n} points needs {expected} entries, got {}",
            lower.len()
        )));
    }
    let mut out = Vec::with_capacity(lower.len());
    for (k, &d) in lower.iter().enumerate() {
        check_distance(d.to_f64(), || {
            let i = row_of(k);
            format!("lower[{k}] (row {i}, column {})", k - i * (i - 1) / 2)
        })?;
        out.push(if d == V::ZERO { V::ZERO } else { d });
    }
    Ok(out)
}

/// Row `i` of lower-triangle position `k` (`i (i - 1) / 2 <= k < i (i + 1) / 2`).
pub(crate) fn row_of(k: usize) -> usize {
    let mut i = ((((8 * k + 1) as f64).sqrt() + 1.0) / 2.0) as usize;
    while i * (i - 1) / 2 > k {
        i -= 1;
    }
    while (i + 1) * i / 2 <= k {
        i += 1;
    }
    i
}

fn metric_lower(n: usize, dim: usize, coords: &[f64], metric: Metric) -> Vec<f64> {
    let mut lower = Vec::with_capacity(n * (n - 1) / 2);
    for i in 0..n {
        let a = &coords[i * dim..(i + 1) * dim];
        for j in 0..i {
            lower.push(metric_distance(a, &coords[j * dim..(j + 1) * dim], metric));
        }
    }
    lower
}

/// The distance of `metric` between two points (Euclidean: squares summed in coordinate order,
/// then the square root).
pub(crate) fn metric_distance(a: &[f64], b: &[f64], metric: Metric) -> f64 {
    let pairs = a.iter().zip(b);
    match metric {
        Metric::Euclidean => {
            let s: f64 = pairs.map(|(x, y)| (x - y) * (x - y)).sum();
            s.sqrt()
        }
        Metric::Manhattan => pairs.map(|(x, y)| (x - y).abs()).sum(),
        Metric::Chebyshev => pairs.map(|(x, y)| (x - y).abs()).fold(0.0, f64::max),
    }
}
