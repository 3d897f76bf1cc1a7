//! Preprocessing: dimension selection, per-dimension scaling, time resampling, knot striding and
//! piecewise-linear simplification, producing [`Polylines`].

use crate::error::TrajDistanceError;
use crate::resample::resample_natural_cubic;
use crate::simplify::douglas_peucker;
use crate::trajectories::{Polylines, Trajectories};

/// Preprocessing options, applied in this fixed order:
///
/// 1. **dims**: keep only these dimensions, in this order (default: all);
/// 2. **weights**: multiply each kept dimension by its weight (one per kept dimension; default: 1). This is the
///    paper's "relative scaling" of dimensions with different units;
/// 3. **resample**: resample every trajectory in time to `T'` knots with a natural cubic spline (knots taken as
///    equally spaced in time; first and last knots kept exactly);
/// 4. **knot stride** `k`: keep knots `0, k, 2k, ...` and always the last knot;
/// 5. **simplify** with tolerance `tol`: Douglas–Peucker on each trajectory (in the weighted space): runs of knots
///    within `tol` of one segment are replaced by it. Trajectories then have different numbers of segments.
///
/// ```
/// use traj_distance::{Preprocess, Trajectories};
/// // Two straight 2-D trajectories of 5 knots.
/// let data: Vec<f64> = (0..2).flat_map(|i| (0..5).flat_map(move |k| [k as f64, i as f64])).collect();
/// let t = Trajectories::new(&data, 2, 5, 2).unwrap();
/// let p = Preprocess::new().dims(vec![0]).weights(vec![2.0]).simplify(1e-9).apply(&t).unwrap();
/// assert_eq!(p.n_dims(), 1);
/// assert_eq!(p.n_knots(0), 2); // a straight line is one segment
/// assert_eq!(p.end(1), &[8.0]);
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Preprocess {
    dims: Option<Vec<usize>>,
    weights: Option<Vec<f64>>,
    resample_knots: Option<usize>,
    knot_stride: usize,
    simplify_tolerance: Option<f64>,
}

impl Default for Preprocess {
    fn default() -> Self {
        Self::new()
    }
}

impl Preprocess {
    /// No preprocessing (all dims, unit weights, no resampling, stride 1, no simplification).
    pub fn new() -> Self {
        Self {
            dims: None,
            weights: None,
            resample_knots: None,
            knot_stride: 1,
            simplify_tolerance: None,
        }
    }

    /// Keeps only these dimensions, in this order.
    pub fn dims(mut self, dims: Vec<usize>) -> Self {
        self.dims = Some(dims);
        self
    }

    /// One weight per kept dimension (finite, `>= 0`).
    pub fn weights(mut self, weights: Vec<f64>) -> Self {
        self.weights = Some(weights);
        self
    }

    /// Resamples each trajectory to `n_knots >= 2` knots (natural cubic spline).
    pub fn resample(mut self, n_knots: usize) -> Self {
        self.resample_knots = Some(n_knots);
        self
    }

    /// Keeps every `stride`-th knot (`>= 1`) and always the last.
    pub fn knot_stride(mut self, stride: usize) -> Self {
        self.knot_stride = stride;
        self
    }

    /// Douglas–Peucker simplification with this tolerance (finite, `>= 0`).
    pub fn simplify(mut self, tolerance: f64) -> Self {
        self.simplify_tolerance = Some(tolerance);
        self
    }

    /// The kept dimensions (`None`: all).
    pub fn selected_dims(&self) -> Option<&[usize]> {
        self.dims.as_deref()
    }

    /// The weights of the kept dimensions (`None`: all 1).
    pub fn dim_weights(&self) -> Option<&[f64]> {
        self.weights.as_deref()
    }

    /// The resampling target in knots, if any.
    pub fn resample_knots(&self) -> Option<usize> {
        self.resample_knots
    }

    /// The knot stride.
    pub fn stride(&self) -> usize {
        self.knot_stride
    }

    /// The simplification tolerance, if any.
    pub fn simplify_tolerance(&self) -> Option<f64> {
        self.simplify_tolerance
    }

    /// Applies the options to `t`.
    pub fn apply(&self, t: &Trajectories<'_>) -> Result<Polylines, TrajDistanceError> {
        let m_in = t.n_dims();
        let dims: Vec<usize> = match &self.dims {
            Some(d) => d.clone(),
            None => (0..m_in).collect(),
        };
        if dims.is_empty() {
            return Err(TrajDistanceError::NoDims);
        }
        if let Some(&bad) = dims.iter().find(|&&d| d >= m_in) {
            return Err(TrajDistanceError::InvalidOption {
                name: "dims",
                reason: format!("dimension {bad} out of range for {m_in} dimensions"),
            });
        }
        if let Some((i, &d)) = dims
            .iter()
            .enumerate()
            .find(|&(i, d)| dims[..i].contains(d))
        {
            return Err(TrajDistanceError::InvalidOption {
                name: "dims",
                reason: format!("dimension {d} is given twice (entry {i}); each may be kept once"),
            });
        }
        let m = dims.len();
        let weights: Vec<f64> = match &self.weights {
            Some(w) => w.clone(),
            None => vec![1.0; m],
        };
        if weights.len() != m {
            return Err(TrajDistanceError::InvalidOption {
                name: "weights",
                reason: format!("{} weights for {m} kept dimensions", weights.len()),
            });
        }
        if let Some((d, w)) = weights
            .iter()
            .enumerate()
            .find(|(_, w)| !(w.is_finite() && **w >= 0.0))
        {
            return Err(TrajDistanceError::InvalidOption {
                name: "weights",
                reason: format!("weight {d} is {w}; weights must be finite and >= 0"),
            });
        }
        if self.knot_stride == 0 {
            return Err(TrajDistanceError::InvalidOption {
                name: "knot_stride",
                reason: "must be >= 1".into(),
            });
        }
        if let Some(r) = self.resample_knots
            && r < 2
        {
            return Err(TrajDistanceError::InvalidOption {
                name: "resample",
                reason: format!("{r} knots; at least 2 are needed"),
            });
        }
        if let Some(tol) = self.simplify_tolerance
            && !(tol.is_finite() && tol >= 0.0)
        {
            return Err(TrajDistanceError::InvalidOption {
                name: "simplify",
                reason: format!("tolerance {tol}; must be finite and >= 0"),
            });
        }

        let n = t.n_trajectories();
        let t_in = t.n_knots();
        let mut coords = Vec::new();
        let mut counts = Vec::with_capacity(n);
        let mut buf = vec![0.0; t_in * m];
        for i in 0..n {
            // 1-2: select and weight.
            let src = t.trajectory(i);
            for k in 0..t_in {
                for (j, (&d, &w)) in dims.iter().zip(&weights).enumerate() {
                    buf[k * m + j] = src[k * m_in + d] * w;
                }
            }
            // 3: resample.
            let (knots, t_cur) = match self.resample_knots {
                Some(r) => (resample_natural_cubic(&buf, t_in, m, r), r),
                None => (buf.clone(), t_in),
            };
            // 4: stride (indices into `knots`).
            let mut idx: Vec<usize> = (0..t_cur).step_by(self.knot_stride).collect();
            if idx.last() != Some(&(t_cur - 1)) {
                idx.push(t_cur - 1);
            }
            // 5: simplify.
            let idx = match self.simplify_tolerance {
                Some(tol) => {
                    let mut strided = Vec::with_capacity(idx.len() * m);
                    for &k in &idx {
                        strided.extend_from_slice(&knots[k * m..(k + 1) * m]);
                    }
                    douglas_peucker(&strided, idx.len(), m, tol)
                        .into_iter()
                        .map(|j| idx[j])
                        .collect()
                }
                None => idx,
            };
            for &k in &idx {
                coords.extend_from_slice(&knots[k * m..(k + 1) * m]);
            }
            counts.push(idx.len());
        }
        Polylines::new(coords, &counts, m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine_data(n: usize, t: usize) -> Vec<f64> {
        (0..n)
            .flat_map(|i| {
                (0..t).flat_map(move |k| {
                    let u = k as f64 / (t - 1) as f64;
                    [u, (6.0 * u + i as f64).sin(), 3.0]
                })
            })
            .collect()
    }

    #[test]
    fn stride_keeps_last_knot() {
        let data = sine_data(2, 10);
        let t = Trajectories::new(&data, 2, 10, 3).unwrap();
        let p = Preprocess::new().knot_stride(4).apply(&t).unwrap();
        // Knots 0, 4, 8 and 9.
        assert_eq!(p.n_knots(0), 4);
        assert_eq!(p.knot(1, 2), t.knot(1, 8));
        assert_eq!(p.end(1), t.knot(1, 9));
        let p = Preprocess::new().knot_stride(3).apply(&t).unwrap();
        // Knots 0, 3, 6, 9.
        assert_eq!(p.n_knots(0), 4);
        assert_eq!(p.end(0), t.knot(0, 9));
    }

    #[test]
    fn dims_and_weights() {
        let data = sine_data(2, 5);
        let t = Trajectories::new(&data, 2, 5, 3).unwrap();
        let p = Preprocess::new()
            .dims(vec![2, 0])
            .weights(vec![0.5, 10.0])
            .apply(&t)
            .unwrap();
        assert_eq!(p.n_dims(), 2);
        for k in 0..5 {
            assert_eq!(p.knot(1, k), &[1.5, 10.0 * t.knot(1, k)[0]]);
        }
    }

    #[test]
    fn resample_keeps_ends_and_simplify_is_ragged() {
        let data = sine_data(3, 9);
        let t = Trajectories::new(&data, 3, 9, 3).unwrap();
        let p = Preprocess::new().resample(33).apply(&t).unwrap();
        assert_eq!(p.n_knots(2), 33);
        assert_eq!(p.start(1), t.knot(1, 0));
        assert_eq!(p.end(1), t.knot(1, 8));
        let s = Preprocess::new()
            .resample(33)
            .simplify(0.05)
            .apply(&t)
            .unwrap();
        assert!(s.n_knots(0) < 33);
        assert!(s.n_knots(0) >= 2);
        assert_eq!(s.end(2), t.knot(2, 8));
    }

    #[test]
    fn invalid_options_are_rejected() {
        let data = sine_data(2, 5);
        let t = Trajectories::new(&data, 2, 5, 3).unwrap();
        assert!(Preprocess::new().dims(vec![3]).apply(&t).is_err());
        assert!(Preprocess::new().dims(vec![]).apply(&t).is_err());
        assert!(Preprocess::new().weights(vec![1.0]).apply(&t).is_err());
        assert!(
            Preprocess::new()
                .weights(vec![1.0, f64::NAN, 1.0])
                .apply(&t)
                .is_err()
        );
        assert!(Preprocess::new().knot_stride(0).apply(&t).is_err());
        assert!(Preprocess::new().resample(1).apply(&t).is_err());
        assert!(Preprocess::new().simplify(-1.0).apply(&t).is_err());
    }
}
