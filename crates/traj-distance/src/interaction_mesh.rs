//! Interaction-mesh features (Ivan, Zarubin, Toussaint, Komura and Vijayakumar 2013, "Topology-based
//! representations for motion planning and generalization in dynamic environments with interactions").
//!
//! Each knot holds `P` points in R^3 (points on a robot and key points of its environment). The interaction mesh is
//! the fully connected graph over them; the Laplace coordinate of point `i` is
//!
//! `L_i = p_i - sum_{j != i} w_ij p_j`,  `w_ij = (1 / |p_i - p_j|) / sum_{k != i} (1 / |p_i - p_k|)`,
//!
//! so the weights of each point sum to 1. `L_i` is invariant to a common translation of all points, the weights
//! are invariant to a common scaling, and `L_i` scales linearly with it.
//!
//! Numerics: the weights are evaluated as `w_ij = r_ij / sum_k r_ik` with `r_ij = d_min / |p_i - p_j|` (`d_min`
//! the smallest distance from `p_i`), which equals the formula above but neither underflows nor overflows for
//! very close or very far points, and each distance is computed with scaling (no underflow of squares). The
//! output is finite for all finite input whose coordinate differences do not overflow `f64`.

use rayon::prelude::*;

use crate::error::TrajDistanceError;
use crate::pool::local_pool;

/// Settings of an interaction-mesh feature map: the number of points per knot `P >= 2`, which points' coordinates
/// go to the output (default: all, in order), whether velocities are appended (and the width of their box
/// filter), and the threads of the local rayon pool.
///
/// Output layout per knot, with `K` kept points `q_1..q_K`: `[L_q1, ..., L_qK]` (3 values each, `D = 3K`), and
/// with velocities `[L_q1, ..., L_qK, V_q1, ..., V_qK]` (`D = 6K`). The Laplace coordinates of kept points are
/// always computed over the mesh of **all** `P` points.
///
/// Velocities (appended as in the authors' notebook; the difference scheme and edge handling below are this
/// crate's own, fixed choice): finite differences of the Laplace coordinates along the knots, in units of one knot
/// (multiply by `1 / dt` for physical units), then smoothed by a centred box filter of odd width `w`:
/// 1. raw differences: `v_k = (L_{k+1} - L_{k-1}) / 2` for interior knots, one-sided `v_0 = L_1 - L_0` and
///    `v_{T-1} = L_{T-1} - L_{T-2}` at the ends (as `numpy.gradient`);
/// 2. box filter: `V_k` is the mean of `v_j` over `j in [k - h, k + h]` intersected with `[0, T - 1]`, `h =
///    (w - 1) / 2`; near the ends the window is truncated and the mean is over the samples inside it (no zero or
///    mirror padding). `w = 1` means no smoothing.
///
/// A Laplace coordinate that is linear in the knot index therefore gets its exact slope at every knot, ends
/// included. Velocities need `T >= 2` knots.
///
/// Settings are validated on construction and again on deserialisation.
///
/// ```
/// use traj_distance::InteractionMesh;
/// let mesh = InteractionMesh::new(3).unwrap().keep_points(vec![2, 0]).unwrap();
/// let mut out = [0.0; 6];
/// mesh.laplace_coordinates(&[[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 4.0, 0.0]], &mut out).unwrap();
/// // L_2 = (-4/3, 4, 0), L_0 = (-12/7, -12/7, 0).
/// let expected = [-4.0 / 3.0, 4.0, 0.0, -12.0 / 7.0, -12.0 / 7.0, 0.0];
/// assert!(out.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-12));
/// ```
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "InteractionMeshSettings")]
pub struct InteractionMesh {
    n_points: usize,
    keep: Option<Vec<usize>>,
    velocity_box_width: Option<usize>,
    n_threads: usize,
}

/// The unvalidated serialised form of [`InteractionMesh`].
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct InteractionMeshSettings {
    n_points: usize,
    keep: Option<Vec<usize>>,
    velocity_box_width: Option<usize>,
    n_threads: usize,
}

impl TryFrom<InteractionMeshSettings> for InteractionMesh {
    type Error = TrajDistanceError;

    fn try_from(s: InteractionMeshSettings) -> Result<Self, Self::Error> {
        let mut m = InteractionMesh::new(s.n_points)?.n_threads(s.n_threads)?;
        if let Some(keep) = s.keep {
            m = m.keep_points(keep)?;
        }
        if let Some(w) = s.velocity_box_width {
            m = m.velocities(w)?;
        }
        Ok(m)
    }
}

impl InteractionMesh {
    /// A mesh over `n_points >= 2` points per knot, keeping all of them, without velocities, on 1 thread.
    pub fn new(n_points: usize) -> Result<Self, TrajDistanceError> {
        if n_points < 2 {
            return Err(TrajDistanceError::InvalidOption {
                name: "n_points",
                reason: format!("{n_points} points; an interaction mesh needs at least 2"),
            });
        }
        Ok(Self {
            n_points,
            keep: None,
            velocity_box_width: None,
            n_threads: 1,
        })
    }

    /// Outputs only these points' coordinates, in this order (non-empty, in range, no repeats).
    pub fn keep_points(mut self, keep: Vec<usize>) -> Result<Self, TrajDistanceError> {
        if keep.is_empty() {
            return Err(TrajDistanceError::InvalidOption {
                name: "keep_points",
                reason: "no point kept; keep at least one".into(),
            });
        }
        if let Some(&bad) = keep.iter().find(|&&p| p >= self.n_points) {
            return Err(TrajDistanceError::InvalidOption {
                name: "keep_points",
                reason: format!("point {bad} out of range for {} points", self.n_points),
            });
        }
        if let Some((i, &p)) = keep
            .iter()
            .enumerate()
            .find(|&(i, p)| keep[..i].contains(p))
        {
            return Err(TrajDistanceError::InvalidOption {
                name: "keep_points",
                reason: format!("point {p} is given twice (entry {i}); each may be kept once"),
            });
        }
        self.keep = Some(keep);
        Ok(self)
    }

    /// Appends velocities smoothed by a centred box filter of odd width `box_width >= 1` (see the type docs).
    pub fn velocities(mut self, box_width: usize) -> Result<Self, TrajDistanceError> {
        if box_width.is_multiple_of(2) {
            return Err(TrajDistanceError::InvalidOption {
                name: "velocities",
                reason: format!("box width {box_width}; must be odd (a centred window) and >= 1"),
            });
        }
        self.velocity_box_width = Some(box_width);
        Ok(self)
    }

    /// Threads of the local rayon pool for [`InteractionMesh::features`] (`>= 1`; results do not depend on it).
    pub fn n_threads(mut self, n_threads: usize) -> Result<Self, TrajDistanceError> {
        if n_threads == 0 {
            return Err(TrajDistanceError::InvalidOption {
                name: "n_threads",
                reason: "must be >= 1".into(),
            });
        }
        self.n_threads = n_threads;
        Ok(self)
    }

    /// Number of points per knot `P`.
    pub fn n_points(&self) -> usize {
        self.n_points
    }

    /// The kept points (`None`: all, in order).
    pub fn kept_points(&self) -> Option<&[usize]> {
        self.keep.as_deref()
    }

    /// Number of kept points `K`.
    pub fn n_kept(&self) -> usize {
        self.keep.as_ref().map_or(self.n_points, Vec::len)
    }

    /// The velocity box-filter width, if velocities are appended.
    pub fn velocity_box_width(&self) -> Option<usize> {
        self.velocity_box_width
    }

    /// The number of threads.
    pub fn threads(&self) -> usize {
        self.n_threads
    }

    /// Features per knot `D`: `3K`, or `6K` with velocities.
    pub fn feature_dim(&self) -> usize {
        let d = 3 * self.n_kept();
        if self.velocity_box_width.is_some() {
            2 * d
        } else {
            d
        }
    }

    /// The `i`-th kept point.
    fn kept(&self, i: usize) -> usize {
        self.keep.as_ref().map_or(i, |k| k[i])
    }

    /// Checks one knot's points (`P` of them, finite, pairwise distinct).
    fn check_knot(&self, points: &[[f64; 3]]) -> Result<(), TrajDistanceError> {
        if points.len() != self.n_points {
            return Err(TrajDistanceError::BufferLength {
                what: "points",
                expected: self.n_points,
                got: points.len(),
            });
        }
        let flat = points.as_flattened();
        if let Some(pos) = flat.iter().position(|v| !v.is_finite()) {
            return Err(TrajDistanceError::NonFinite {
                trajectory: 0,
                knot: 0,
                dim: pos,
                value: flat[pos],
            });
        }
        if let Some((i, j)) = first_coincident(flat) {
            return Err(TrajDistanceError::CoincidentPoints {
                trajectory: 0,
                knot: 0,
                i,
                j,
            });
        }
        Ok(())
    }

    /// The Laplace coordinates of one knot's `P` points: writes `L_q` of each kept point `q`, in order (`3K` values)
    /// to `out`. Allocates nothing.
    ///
    /// Errors: `points.len() != P` or `out.len() != 3K` ([`TrajDistanceError::BufferLength`]), a non-finite
    /// coordinate ([`TrajDistanceError::NonFinite`], `dim = 3 * point + axis`), two coincident points
    /// ([`TrajDistanceError::CoincidentPoints`]); trajectory and knot are reported as 0.
    pub fn laplace_coordinates(
        &self,
        points: &[[f64; 3]],
        out: &mut [f64],
    ) -> Result<(), TrajDistanceError> {
        let k = self.n_kept();
        if out.len() != 3 * k {
            return Err(TrajDistanceError::BufferLength {
                what: "out",
                expected: 3 * k,
                got: out.len(),
            });
        }
        self.check_knot(points)?;
        self.laplace_knot(points.as_flattened(), out);
        Ok(())
    }

    /// The mesh weights `w_ij` of point `i` to every point `j` of one knot (`P` values, `w_ii = 0`, summing to 1).
    /// Allocates nothing.
    ///
    /// Errors as [`InteractionMesh::laplace_coordinates`] (`out.len()` must be `P`), and
    /// [`TrajDistanceError::InvalidOption`] for `i >= P`.
    pub fn weights(
        &self,
        points: &[[f64; 3]],
        i: usize,
        out: &mut [f64],
    ) -> Result<(), TrajDistanceError> {
        if i >= self.n_points {
            return Err(TrajDistanceError::InvalidOption {
                name: "i",
                reason: format!("point {i} out of range for {} points", self.n_points),
            });
        }
        if out.len() != self.n_points {
            return Err(TrajDistanceError::BufferLength {
                what: "out",
                expected: self.n_points,
                got: out.len(),
            });
        }
        self.check_knot(points)?;
        let flat = points.as_flattened();
        let (d_min, s) = ratio_sum(flat, i);
        let pi = point(flat, i);
        for (j, w) in out.iter_mut().enumerate() {
            *w = if j == i {
                0.0
            } else {
                d_min / distance(pi, point(flat, j)) / s
            };
        }
        Ok(())
    }

    /// Features of a trajectory set given as `n_trajectories x n_knots x P x 3` (C order), returned as
    /// `n_trajectories x n_knots x D` (C order, [`InteractionMesh::feature_dim`]), ready for
    /// [`crate::Trajectories::new`]. Parallel over trajectories on a local pool of [`InteractionMesh::threads`];
    /// bitwise independent of the thread count.
    ///
    /// Errors: wrong length ([`TrajDistanceError::LengthMismatch`], with `n_dims = 3P`), fewer than 2 knots with
    /// velocities ([`TrajDistanceError::TooFewKnots`]), a non-finite coordinate ([`TrajDistanceError::NonFinite`],
    /// `dim = 3 * point + axis`, the first in memory order), two coincident points in a knot
    /// ([`TrajDistanceError::CoincidentPoints`], the first trajectory, then knot, then pair). Zero trajectories or
    /// (without velocities) zero knots give an empty output.
    pub fn features(
        &self,
        data: &[f64],
        n_trajectories: usize,
        n_knots: usize,
    ) -> Result<Vec<f64>, TrajDistanceError> {
        let knot_in = 3 * self.n_points;
        let expected = n_trajectories
            .checked_mul(n_knots)
            .and_then(|x| x.checked_mul(knot_in));
        if expected != Some(data.len()) {
            return Err(TrajDistanceError::LengthMismatch {
                n_trajectories,
                n_knots,
                n_dims: knot_in,
                expected: expected.unwrap_or(usize::MAX),
                got: data.len(),
            });
        }
        if self.velocity_box_width.is_some() && n_knots < 2 {
            return Err(TrajDistanceError::TooFewKnots {
                trajectory: 0,
                n_knots,
            });
        }
        if let Some(pos) = data.iter().position(|v| !v.is_finite()) {
            return Err(TrajDistanceError::NonFinite {
                trajectory: pos / (n_knots * knot_in),
                knot: (pos / knot_in) % n_knots,
                dim: pos % knot_in,
                value: data[pos],
            });
        }
        let d = self.feature_dim();
        // No overflow: `d <= 2 * knot_in` and `data.len()` (a slice of f64) is below `usize::MAX / 8`.
        let mut out = vec![0.0; n_trajectories * n_knots * d];
        if out.is_empty() {
            return Ok(out);
        }
        let pool = local_pool(self.n_threads)?;
        let scratch_len = if self.velocity_box_width.is_some() {
            n_knots * 3 * self.n_kept()
        } else {
            0
        };
        let results: Vec<Result<(), (usize, usize, usize)>> = pool.install(|| {
            out.par_chunks_mut(n_knots * d)
                .zip(data.par_chunks(n_knots * knot_in))
                .map_init(
                    || vec![0.0; scratch_len],
                    |scratch, (o, x)| self.trajectory_features(x, n_knots, o, scratch),
                )
                .collect()
        });
        if let Some((trajectory, Err((knot, i, j)))) =
            results.into_iter().enumerate().find(|(_, r)| r.is_err())
        {
            return Err(TrajDistanceError::CoincidentPoints {
                trajectory,
                knot,
                i,
                j,
            });
        }
        Ok(out)
    }

    /// One trajectory (`n_knots x 3P` finite values in `x`) to `n_knots x D` values in `o`; `scratch` holds
    /// `n_knots x 3K` values with velocities. Err: `(knot, i, j)` of the first coincident pair.
    fn trajectory_features(
        &self,
        x: &[f64],
        n_knots: usize,
        o: &mut [f64],
        scratch: &mut [f64],
    ) -> Result<(), (usize, usize, usize)> {
        let knot_in = 3 * self.n_points;
        let d = self.feature_dim();
        let lk = 3 * self.n_kept();
        for k in 0..n_knots {
            let pts = &x[k * knot_in..(k + 1) * knot_in];
            if let Some((i, j)) = first_coincident(pts) {
                return Err((k, i, j));
            }
            self.laplace_knot(pts, &mut o[k * d..k * d + lk]);
        }
        let Some(width) = self.velocity_box_width else {
            return Ok(());
        };
        // 1. Raw differences (central inside, one-sided at the ends) into `scratch`.
        let last = n_knots - 1;
        for k in 0..n_knots {
            let (a, b, div) = match k {
                0 => (0, 1, 1.0),
                _ if k == last => (last - 1, last, 1.0),
                _ => (k - 1, k + 1, 2.0),
            };
            for c in 0..lk {
                scratch[k * lk + c] = (o[b * d + c] - o[a * d + c]) / div;
            }
        }
        // 2. Centred box filter, truncated at the ends, into the velocity slots.
        let h = (width - 1) / 2;
        for k in 0..n_knots {
            let lo = k.saturating_sub(h);
            let hi = (k + h).min(last);
            let count = (hi - lo + 1) as f64;
            for c in 0..lk {
                let sum: f64 = (lo..=hi).map(|j| scratch[j * lk + c]).sum();
                o[k * d + lk + c] = sum / count;
            }
        }
        Ok(())
    }

    /// Laplace coordinates of the kept points of one knot (`3P` finite, pairwise distinct values) into `out`
    /// (`3K` values).
    fn laplace_knot(&self, pts: &[f64], out: &mut [f64]) {
        for (slot, o) in out.chunks_exact_mut(3).enumerate() {
            let i = self.kept(slot);
            let pi = point(pts, i);
            let (d_min, s) = ratio_sum(pts, i);
            let mut acc = [0.0; 3];
            for j in (0..self.n_points).filter(|&j| j != i) {
                let pj = point(pts, j);
                let r = d_min / distance(pi, pj);
                for (a, &v) in acc.iter_mut().zip(pj) {
                    *a += r * v;
                }
            }
            for ((o, &p), a) in o.iter_mut().zip(pi).zip(acc) {
                *o = p - a / s;
            }
        }
    }
}

/// Point `i` of a flat `3P` slice.
fn point(pts: &[f64], i: usize) -> &[f64] {
    &pts[3 * i..3 * i + 3]
}

/// Euclidean distance in R^3, scaled so that squares of tiny differences do not underflow; 0 only for equal
/// points.
fn distance(a: &[f64], b: &[f64]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let scale = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if scale == 0.0 {
        return 0.0;
    }
    let s2: f64 = d.iter().map(|v| (v / scale) * (v / scale)).sum();
    scale * s2.sqrt()
}

/// For point `i`: `d_min` (its smallest distance to another point) and `sum_{j != i} d_min / d_ij` (in `[1, P - 1]`).
fn ratio_sum(pts: &[f64], i: usize) -> (f64, f64) {
    let n = pts.len() / 3;
    let pi = point(pts, i);
    let d_min = (0..n)
        .filter(|&j| j != i)
        .map(|j| distance(pi, point(pts, j)))
        .fold(f64::INFINITY, f64::min);
    let s = (0..n)
        .filter(|&j| j != i)
        .map(|j| d_min / distance(pi, point(pts, j)))
        .sum();
    (d_min, s)
}

/// The first pair `i < j` (lexicographic) of equal points in a flat `3P` slice.
fn first_coincident(pts: &[f64]) -> Option<(usize, usize)> {
    let n = pts.len() / 3;
    (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .find(|&(i, j)| point(pts, i) == point(pts, j))
}
