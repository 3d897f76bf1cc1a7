//! Furthest-point sampling (the greedy permutation) of a point cloud or a distance matrix, and the
//! distances of a point cloud: what ripser.py's `n_perm` subsampling and its `dperm2all` output are
//! made of.
//!
//! The permutation starts at point 0; each next point is the one furthest from those already
//! chosen (the first such point on ties). Its covering radius is the largest distance from any
//! point to the chosen set: every point lies within `radius` of a chosen one, so the barcode of the
//! subsample is within `2 * radius` of the barcode of the whole cloud in bottleneck distance.

use crate::error::RipserError;
use crate::rips_input::{Metric, check_point_cloud, metric_distance};

/// Where a greedy permutation reads its distances from.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum PermutationSource<'a> {
    /// `n_points` points in `R^ambient_dim` (row-major, finite), with the distances of `metric`
    /// (computed in `f64`, one row per chosen point: memory `n_perm x n_points`).
    PointCloud {
        /// Number of points.
        n_points: usize,
        /// Coordinates per point.
        ambient_dim: usize,
        /// The `n_points * ambient_dim` coordinates.
        coords: &'a [f64],
        /// The distance between two points.
        metric: Metric,
    },
    /// A full `n x n` distance matrix (row-major; finite, non-negative; the rows of the chosen
    /// points are read as they are).
    Full {
        /// Number of points.
        n: usize,
        /// The `n * n` entries.
        full: &'a [f64],
    },
}

/// A greedy permutation of `n_perm` points ([`greedy_permutation`]).
#[derive(Debug, Clone, PartialEq)]
pub struct GreedyPermutation {
    /// The chosen points, in the order chosen (the first is point 0).
    pub indices: Vec<usize>,
    /// `radii[k]`: the covering radius of the first `k + 1` chosen points (the largest distance
    /// from any point to them); the last is the covering radius of the subsample.
    pub radii: Vec<f64>,
    /// Distances from every chosen point to every point, `n_perm x n_points` row-major (the
    /// distance of a chosen point to itself is 0).
    pub distances: Vec<f64>,
    /// Number of points of the input.
    pub n_points: usize,
}

impl GreedyPermutation {
    /// The `n_perm x n_perm` distance matrix of the chosen points (row-major), in their order.
    pub fn subsample_matrix(&self) -> Vec<f64> {
        let m = self.indices.len();
        let mut out = Vec::with_capacity(m * m);
        for row in self.distances.chunks(self.n_points) {
            out.extend(self.indices.iter().map(|&j| row[j]));
        }
        out
    }
}

/// The greedy (furthest-point) permutation of the first `n_perm` points of `source`.
///
/// ```
/// use ripser_rs::{Metric, PermutationSource, greedy_permutation};
/// // Four points on a line at 0, 1, 3 and 10.
/// let coords = [0.0, 1.0, 3.0, 10.0];
/// let src = PermutationSource::PointCloud { n_points: 4, ambient_dim: 1, coords: &coords, metric: Metric::Euclidean };
/// let p = greedy_permutation(&src, 3)?;
/// assert_eq!(p.indices, vec![0, 3, 2]);
/// assert_eq!(p.radii, vec![10.0, 3.0, 1.0]);
/// assert_eq!(&p.distances[4..8], &[10.0, 9.0, 7.0, 0.0]);
/// # Ok::<(), ripser_rs::RipserError>(())
/// ```
///
/// # Errors
/// [`RipserError::EmptyInput`] without points; [`RipserError::InvalidOption`] for `n_perm` of 0
/// or more than the number of points; [`RipserError::Shape`] for buffers of the wrong length;
/// [`RipserError::InvalidValue`] for non-finite coordinates, or distances that are NaN, infinite
/// or negative.
pub fn greedy_permutation(
    source: &PermutationSource<'_>,
    n_perm: usize,
) -> Result<GreedyPermutation, RipserError> {
    let n = match *source {
        PermutationSource::PointCloud {
            n_points,
            ambient_dim,
            coords,
            ..
        } => {
            check_point_cloud(n_points, ambient_dim, coords)?;
            n_points
        }
        PermutationSource::Full { n, full } => {
            if n == 0 {
                return Err(RipserError::EmptyInput);
            }
            if Some(full.len()) != n.checked_mul(n) {
                return Err(RipserError::Shape(format!(
                    "{} entries for a {n} x {n} matrix",
                    full.len()
                )));
            }
            n
        }
    };
    if n_perm == 0 || n_perm > n {
        return Err(RipserError::InvalidOption(format!(
            "n_perm {n_perm} must be in 1..={n} (the number of points)"
        )));
    }
    let row = |i: usize, out: &mut Vec<f64>| -> Result<(), RipserError> {
        let start = out.len();
        match *source {
            PermutationSource::PointCloud {
                ambient_dim,
                coords,
                metric,
                ..
            } => {
                let a = &coords[i * ambient_dim..(i + 1) * ambient_dim];
                out.extend((0..n).map(|j| {
                    metric_distance(a, &coords[j * ambient_dim..(j + 1) * ambient_dim], metric)
                }));
            }
            PermutationSource::Full { full, .. } => {
                out.extend_from_slice(&full[i * n..(i + 1) * n]);
            }
        }
        out[start + i] = 0.0;
        for (j, &d) in out[start..].iter().enumerate() {
            if !(d.is_finite() && d >= 0.0) {
                return Err(RipserError::InvalidValue {
                    location: format!("distance[{i}][{j}]"),
                    value: format!("{d}"),
                    reason: "distances must be finite and non-negative",
                });
            }
        }
        Ok(())
    };
    let mut indices = Vec::with_capacity(n_perm);
    let mut radii = Vec::with_capacity(n_perm);
    let mut distances = Vec::with_capacity(n_perm * n);
    row(0, &mut distances)?;
    indices.push(0);
    let mut nearest = distances.clone();
    for _ in 1..n_perm {
        let (next, far) = furthest(&nearest);
        radii.push(far);
        let start = distances.len();
        row(next, &mut distances)?;
        indices.push(next);
        for (m, &d) in nearest.iter_mut().zip(&distances[start..]) {
            *m = m.min(d);
        }
    }
    radii.push(furthest(&nearest).1);
    Ok(GreedyPermutation {
        indices,
        radii,
        distances,
        n_points: n,
    })
}

/// The first index of the largest value, and the value.
fn furthest(d: &[f64]) -> (usize, f64) {
    let mut best = (0, d[0]);
    for (j, &v) in d.iter().enumerate().skip(1) {
        if v > best.1 {
            best = (j, v);
        }
    }
    best
}

/// The distances between the points of a cloud, as the lower triangle in Ripser's order
/// (`d(i, j)` for `i > j` at `i (i - 1) / 2 + j`), computed in `f64` as [`crate::rips`] computes
/// them for [`crate::RipsInput::PointCloud`].
///
/// ```
/// use ripser_rs::{Metric, point_cloud_distances};
/// let coords = [0.0, 0.0, 3.0, 4.0, 0.0, 1.0];
/// let d = point_cloud_distances(3, 2, &coords, Metric::Euclidean)?;
/// assert_eq!(d, vec![5.0, 1.0, 3.0f64.hypot(3.0)]);
/// # Ok::<(), ripser_rs::RipserError>(())
/// ```
///
/// # Errors
/// [`RipserError::EmptyInput`], [`RipserError::Shape`], or [`RipserError::InvalidValue`] for a
/// non-finite coordinate (or a distance that overflows to infinity).
pub fn point_cloud_distances(
    n_points: usize,
    ambient_dim: usize,
    coords: &[f64],
    metric: Metric,
) -> Result<Vec<f64>, RipserError> {
    crate::rips_input::point_cloud_lower(n_points, ambient_dim, coords, metric)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The brute-force definition: each next point maximises the distance to the chosen set.
    fn brute(full: &[f64], n: usize, m: usize) -> (Vec<usize>, Vec<f64>) {
        let mut chosen = vec![0];
        let mut radii = Vec::new();
        let cover = |chosen: &[usize], j: usize| {
            chosen
                .iter()
                .map(|&c| full[c * n + j])
                .fold(f64::INFINITY, f64::min)
        };
        for k in 1..=m {
            let (mut best, mut far) = (0, -1.0);
            for j in 0..n {
                let d = if chosen.contains(&j) {
                    0.0
                } else {
                    cover(&chosen, j)
                };
                if d > far {
                    (best, far) = (j, d);
                }
            }
            radii.push(far);
            if k < m {
                chosen.push(best);
            }
        }
        (chosen, radii)
    }

    #[test]
    fn matches_brute_force_on_random_clouds() {
        let mut state = 12345u64;
        let mut rand = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in [1usize, 2, 5, 17, 40] {
            let coords: Vec<f64> = (0..n * 3).map(|_| rand()).collect();
            let lower = point_cloud_distances(n, 3, &coords, Metric::Euclidean).unwrap();
            let mut full = vec![0.0; n * n];
            for i in 1..n {
                for j in 0..i {
                    let d = lower[i * (i - 1) / 2 + j];
                    full[i * n + j] = d;
                    full[j * n + i] = d;
                }
            }
            for m in 1..=n {
                let (idx, radii) = brute(&full, n, m);
                for src in [
                    PermutationSource::PointCloud {
                        n_points: n,
                        ambient_dim: 3,
                        coords: &coords,
                        metric: Metric::Euclidean,
                    },
                    PermutationSource::Full { n, full: &full },
                ] {
                    let p = greedy_permutation(&src, m).unwrap();
                    assert_eq!(p.indices, idx, "n {n} m {m}");
                    assert_eq!(p.radii, radii, "n {n} m {m}");
                    for (k, &c) in p.indices.iter().enumerate() {
                        assert_eq!(&p.distances[k * n..(k + 1) * n], &full[c * n..(c + 1) * n]);
                    }
                    let sub = p.subsample_matrix();
                    assert_eq!(sub.len(), m * m);
                }
            }
        }
    }

    #[test]
    fn bad_inputs_are_refused() {
        let full = [0.0, 1.0, 1.0, 0.0];
        let src = PermutationSource::Full { n: 2, full: &full };
        assert!(matches!(
            greedy_permutation(&src, 0),
            Err(RipserError::InvalidOption(_))
        ));
        assert!(matches!(
            greedy_permutation(&src, 3),
            Err(RipserError::InvalidOption(_))
        ));
        let bad = [0.0, f64::NAN, 1.0, 0.0];
        let src = PermutationSource::Full { n: 2, full: &bad };
        assert!(matches!(
            greedy_permutation(&src, 2),
            Err(RipserError::InvalidValue { .. })
        ));
        let src = PermutationSource::Full { n: 3, full: &full };
        assert!(matches!(
            greedy_permutation(&src, 1),
            Err(RipserError::Shape(_))
        ));
        let coords = [0.0, f64::INFINITY];
        let src = PermutationSource::PointCloud {
            n_points: 2,
            ambient_dim: 1,
            coords: &coords,
            metric: Metric::Euclidean,
        };
        assert!(matches!(
            greedy_permutation(&src, 2),
            Err(RipserError::InvalidValue { .. })
        ));
    }
}
