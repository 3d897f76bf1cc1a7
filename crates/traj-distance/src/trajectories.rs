//! Input trajectories (a validated N x T x M view) and ragged polylines (what the distances work on).

use crate::error::TrajDistanceError;

/// A validated, borrowed view of `N` trajectories of `T` knots in `M` dimensions, C order (`data[(i * T + k) * M
/// + d]`), all values finite, `N >= 2`, `T >= 2`, `M >= 1`.
///
/// ```
/// use traj_distance::Trajectories;
/// let data = vec![0.0, 0.0, 1.0, 0.0, /* second */ 0.0, 1.0, 1.0, 1.0];
/// let t = Trajectories::new(&data, 2, 2, 2).unwrap();
/// assert_eq!(t.knot(1, 1), &[1.0, 1.0]);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Trajectories<'a> {
    data: &'a [f64],
    n_trajectories: usize,
    n_knots: usize,
    n_dims: usize,
}

impl<'a> Trajectories<'a> {
    /// Validates `data` as `n_trajectories x n_knots x n_dims` (C order).
    ///
    /// Errors: fewer than 2 trajectories or knots, no dimension, wrong length, or a non-finite value (named by
    /// trajectory, knot and dimension).
    pub fn new(
        data: &'a [f64],
        n_trajectories: usize,
        n_knots: usize,
        n_dims: usize,
    ) -> Result<Self, TrajDistanceError> {
        if n_trajectories < 2 {
            return Err(TrajDistanceError::TooFewTrajectories { n_trajectories });
        }
        if n_knots < 2 {
            return Err(TrajDistanceError::TooFewKnots {
                trajectory: 0,
                n_knots,
            });
        }
        if n_dims == 0 {
            return Err(TrajDistanceError::NoDims);
        }
        let expected = n_trajectories
            .checked_mul(n_knots)
            .and_then(|x| x.checked_mul(n_dims));
        if expected != Some(data.len()) {
            return Err(TrajDistanceError::LengthMismatch {
                n_trajectories,
                n_knots,
                n_dims,
                expected: expected.unwrap_or(usize::MAX),
                got: data.len(),
            });
        }
        if let Some(pos) = data.iter().position(|v| !v.is_finite()) {
            return Err(TrajDistanceError::NonFinite {
                trajectory: pos / (n_knots * n_dims),
                knot: (pos / n_dims) % n_knots,
                dim: pos % n_dims,
                value: data[pos],
            });
        }
        Ok(Self {
            data,
            n_trajectories,
            n_knots,
            n_dims,
        })
    }

    /// Number of trajectories `N`.
    pub fn n_trajectories(&self) -> usize {
        self.n_trajectories
    }

    /// Number of knots per trajectory `T`.
    pub fn n_knots(&self) -> usize {
        self.n_knots
    }

    /// Number of dimensions `M`.
    pub fn n_dims(&self) -> usize {
        self.n_dims
    }

    /// The raw data (C order).
    pub fn data(&self) -> &'a [f64] {
        self.data
    }

    /// Knot `k` of trajectory `i` (`M` values). Panics if out of range.
    pub fn knot(&self, i: usize, k: usize) -> &'a [f64] {
        let start = (i * self.n_knots + k) * self.n_dims;
        &self.data[start..start + self.n_dims]
    }

    /// All knots of trajectory `i` (`T * M` values). Panics if out of range.
    pub fn trajectory(&self, i: usize) -> &'a [f64] {
        let len = self.n_knots * self.n_dims;
        &self.data[i * len..(i + 1) * len]
    }
}

/// `N >= 2` polylines in R^M, each with its own number of knots (`>= 2`), all coordinates finite.
///
/// This is what the distance functions work on: the output of [`crate::Preprocess`] (whose simplification gives
/// each trajectory its own number of segments) or [`Polylines::from_trajectories`].
/// Segments are numbered trajectory-major: all segments of polyline 0, then of polyline 1, and so on.
#[derive(Debug, Clone, PartialEq)]
pub struct Polylines {
    coords: Vec<f64>,
    /// Knot offsets: polyline `i` has knots `knot_offsets[i]..knot_offsets[i + 1]`.
    knot_offsets: Vec<usize>,
    n_dims: usize,
}

impl Polylines {
    /// Copies a validated trajectory view.
    pub fn from_trajectories(t: &Trajectories<'_>) -> Self {
        let knot_offsets = (0..=t.n_trajectories()).map(|i| i * t.n_knots()).collect();
        Self {
            coords: t.data().to_vec(),
            knot_offsets,
            n_dims: t.n_dims(),
        }
    }

    /// Builds polylines from flat coordinates (`sum(knot_counts) * n_dims` values, polyline after polyline) and
    /// the number of knots of each polyline. Validates like [`Trajectories::new`].
    pub fn new(
        coords: Vec<f64>,
        knot_counts: &[usize],
        n_dims: usize,
    ) -> Result<Self, TrajDistanceError> {
        if knot_counts.len() < 2 {
            return Err(TrajDistanceError::TooFewTrajectories {
                n_trajectories: knot_counts.len(),
            });
        }
        if n_dims == 0 {
            return Err(TrajDistanceError::NoDims);
        }
        let mut knot_offsets = Vec::with_capacity(knot_counts.len() + 1);
        let mut total = 0usize;
        knot_offsets.push(0);
        for (i, &c) in knot_counts.iter().enumerate() {
            if c < 2 {
                return Err(TrajDistanceError::TooFewKnots {
                    trajectory: i,
                    n_knots: c,
                });
            }
            total = total.saturating_add(c);
            knot_offsets.push(total);
        }
        let expected = total.checked_mul(n_dims);
        if expected != Some(coords.len()) {
            return Err(TrajDistanceError::LengthMismatch {
                n_trajectories: knot_counts.len(),
                n_knots: total,
                n_dims,
                expected: expected.unwrap_or(usize::MAX),
                got: coords.len(),
            });
        }
        if let Some(pos) = coords.iter().position(|v| !v.is_finite()) {
            let knot_global = pos / n_dims;
            let trajectory = knot_offsets.partition_point(|&o| o <= knot_global) - 1;
            return Err(TrajDistanceError::NonFinite {
                trajectory,
                knot: knot_global - knot_offsets[trajectory],
                dim: pos % n_dims,
                value: coords[pos],
            });
        }
        Ok(Self {
            coords,
            knot_offsets,
            n_dims,
        })
    }

    /// Number of polylines `N`.
    pub fn n_polylines(&self) -> usize {
        self.knot_offsets.len() - 1
    }

    /// Number of dimensions `M`.
    pub fn n_dims(&self) -> usize {
        self.n_dims
    }

    /// Number of knots of polyline `i`. Panics if out of range.
    pub fn n_knots(&self, i: usize) -> usize {
        self.knot_offsets[i + 1] - self.knot_offsets[i]
    }

    /// Number of segments of polyline `i` (`n_knots(i) - 1`). Panics if out of range.
    pub fn n_segments(&self, i: usize) -> usize {
        self.n_knots(i) - 1
    }

    /// Total number of segments over all polylines.
    pub fn total_segments(&self) -> usize {
        self.knot_offsets[self.n_polylines()] - self.n_polylines()
    }

    /// Segment offsets: polyline `i` owns global segments `offsets[i]..offsets[i + 1]` (length `N + 1`).
    pub fn segment_offsets(&self) -> Vec<usize> {
        (0..=self.n_polylines())
            .map(|i| self.knot_offsets[i] - i)
            .collect()
    }

    /// Knots of polyline `i`, flat (`n_knots(i) * M` values). Panics if out of range.
    pub fn knots(&self, i: usize) -> &[f64] {
        &self.coords[self.knot_offsets[i] * self.n_dims..self.knot_offsets[i + 1] * self.n_dims]
    }

    /// Knot `k` of polyline `i`. Panics if out of range.
    pub fn knot(&self, i: usize, k: usize) -> &[f64] {
        let start = (self.knot_offsets[i] + k) * self.n_dims;
        assert!(k < self.n_knots(i), "knot index out of range");
        &self.coords[start..start + self.n_dims]
    }

    /// First knot of polyline `i`.
    pub fn start(&self, i: usize) -> &[f64] {
        self.knot(i, 0)
    }

    /// Last knot of polyline `i`.
    pub fn end(&self, i: usize) -> &[f64] {
        self.knot(i, self.n_knots(i) - 1)
    }

    /// The data's scale: the diagonal of the axis-aligned bounding box of all knots (Euclidean length of
    /// `max - min` over each dimension). Join tolerances are relative to it.
    pub fn scale(&self) -> f64 {
        let m = self.n_dims;
        let mut lo = vec![f64::INFINITY; m];
        let mut hi = vec![f64::NEG_INFINITY; m];
        for knot in self.coords.chunks_exact(m) {
            for d in 0..m {
                lo[d] = lo[d].min(knot[d]);
                hi[d] = hi[d].max(knot[d]);
            }
        }
        lo.iter()
            .zip(&hi)
            .map(|(l, h)| (h - l) * (h - l))
            .sum::<f64>()
            .sqrt()
    }

    /// The polylines with the given indices (in that order; repeats allowed). Errors if fewer than two indices
    /// or an index is out of range.
    pub fn select(&self, indices: &[usize]) -> Result<Self, TrajDistanceError> {
        let n = self.n_polylines();
        if let Some(&bad) = indices.iter().find(|&&i| i >= n) {
            return Err(TrajDistanceError::InvalidOption {
                name: "indices",
                reason: format!("index {bad} out of range for {n} polylines"),
            });
        }
        let mut coords = Vec::new();
        let mut counts = Vec::with_capacity(indices.len());
        for &i in indices {
            coords.extend_from_slice(self.knots(i));
            counts.push(self.n_knots(i));
        }
        Self::new(coords, &counts, self.n_dims)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_is_named() {
        let mut data = vec![0.0; 2 * 3 * 2];
        data[(3 + 2) * 2 + 1] = f64::NAN;
        let err = Trajectories::new(&data, 2, 3, 2).unwrap_err();
        assert!(matches!(
            err,
            TrajDistanceError::NonFinite {
                trajectory: 1,
                knot: 2,
                dim: 1,
                ..
            }
        ));
    }

    #[test]
    fn shape_errors() {
        let data = vec![0.0; 12];
        assert!(matches!(
            Trajectories::new(&data, 1, 6, 2),
            Err(TrajDistanceError::TooFewTrajectories { .. })
        ));
        assert!(matches!(
            Trajectories::new(&data, 6, 1, 2),
            Err(TrajDistanceError::TooFewKnots { .. })
        ));
        assert!(matches!(
            Trajectories::new(&data, 2, 3, 0),
            Err(TrajDistanceError::NoDims)
        ));
        assert!(matches!(
            Trajectories::new(&data, 2, 3, 3),
            Err(TrajDistanceError::LengthMismatch { .. })
        ));
    }

    #[test]
    fn ragged_polylines() {
        let coords = vec![0.0, 0.0, 1.0, 0.0, 2.0, 0.0, 5.0, 5.0, f64::INFINITY, 6.0];
        let err = Polylines::new(coords.clone(), &[3, 2], 2).unwrap_err();
        assert!(matches!(
            err,
            TrajDistanceError::NonFinite {
                trajectory: 1,
                knot: 1,
                dim: 0,
                ..
            }
        ));
        let mut ok = coords;
        ok[8] = 6.0;
        let p = Polylines::new(ok, &[3, 2], 2).unwrap();
        assert_eq!(p.total_segments(), 3);
        assert_eq!(p.segment_offsets(), vec![0, 2, 3]);
        assert_eq!(p.end(1), &[6.0, 6.0]);
        assert_eq!(p.scale(), (36.0f64 + 36.0).sqrt());
        let s = p.select(&[1, 0, 1]).unwrap();
        assert_eq!(s.n_polylines(), 3);
        assert_eq!(s.knots(2), p.knots(1));
    }
}
