//! [`KnnRegressor`]: k-nearest-neighbour regression on standardised inputs, with `k` chosen on a
//! seeded validation split.

use serde::{Deserialize, Serialize};

use crate::error::{MoeError, check_len};
use crate::matrix::Matrix;
use crate::regressor::{Regressor, check_input};
use crate::standardize::Standardizer;
use crate::train::{split_indices, validation_count};

/// Hyper-parameters of the KNN model selection (unchecked; see [`Self::check`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KnnParams {
    k_max: usize,
    validation_fraction: f64,
    seed: u64,
}

impl Default for KnnParams {
    /// `k` searched in `1..=10` (the paper's range) on a 20% validation split, seed 0.
    fn default() -> Self {
        Self {
            k_max: 10,
            validation_fraction: 0.2,
            seed: 0,
        }
    }
}

impl KnnParams {
    /// The defaults.
    pub fn new() -> Self {
        Self::default()
    }

    /// Largest `k` tried (`k` is searched in `1..=k_max`).
    pub fn k_max(mut self, k: usize) -> Self {
        self.k_max = k;
        self
    }

    /// Fraction of samples held out to choose `k`, in `(0, 1)`.
    pub fn validation_fraction(mut self, f: f64) -> Self {
        self.validation_fraction = f;
        self
    }

    /// Seed of the validation split.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Validate.
    ///
    /// # Errors
    /// [`MoeError::InvalidParam`] for `k_max == 0` or a fraction outside `(0, 1)`.
    pub fn check(&self) -> Result<ValidKnnParams, MoeError> {
        if self.k_max == 0 {
            return Err(MoeError::InvalidParam {
                name: "k_max",
                reason: "must be >= 1".into(),
            });
        }
        if !(self.validation_fraction > 0.0 && self.validation_fraction < 1.0) {
            return Err(MoeError::InvalidParam {
                name: "validation_fraction",
                reason: format!("must be in (0, 1), got {}", self.validation_fraction),
            });
        }
        Ok(ValidKnnParams(self.clone()))
    }
}

/// Checked [`KnnParams`]; fits [`KnnRegressor`]s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValidKnnParams(KnnParams);

impl ValidKnnParams {
    /// Choose `k` in `1..=k_max` by validation MSE (in standardised output units; ties go to
    /// the smaller `k`), then build the regressor on all samples with that `k`.
    ///
    /// # Errors
    /// [`MoeError::EmptyDataset`], [`MoeError::DimensionMismatch`] if the row counts differ,
    /// [`MoeError::TooFewSamples`] if the split leaves no training sample.
    pub fn fit(&self, x: &Matrix, y: &Matrix) -> Result<KnnRegressor, MoeError> {
        check_data(x, y)?;
        let n = x.rows();
        let n_val = validation_count(n, self.0.validation_fraction, "the KNN validation split")?;
        let (train, val) = split_indices(n, n_val, self.0.seed);
        let k_max = self.0.k_max.min(train.len());
        let probe = KnnRegressor::with_k(&x.select_rows(&train)?, &y.select_rows(&train)?, k_max)?;
        let y_scale = Standardizer::fit(&probe.y)?;
        let p = y.cols();
        let mut sq_err = vec![0.0; k_max];
        let mut acc = vec![0.0; p];
        let mut nb = Vec::with_capacity(k_max);
        let mut z = vec![0.0; x.cols()];
        for &v in &val {
            let (xv, yv) = (row(x, v), row(y, v));
            z.copy_from_slice(xv);
            probe.input.transform_in_place(&mut z)?;
            probe.nearest_into(&z, k_max, &mut nb);
            acc.fill(0.0);
            for (ki, &j) in nb.iter().enumerate() {
                let yj = row(&probe.y, j);
                for (a, &t) in acc.iter_mut().zip(yj) {
                    *a += t;
                }
                let inv_k = 1.0 / (ki + 1) as f64;
                let mut e = 0.0;
                for ((a, &t), &s) in acc.iter().zip(yv).zip(y_scale.scale()) {
                    let d = (a * inv_k - t) / s;
                    e += d * d;
                }
                sq_err[ki] += e;
            }
        }
        let denom = (val.len() * p.max(1)) as f64;
        let validation_mse: Vec<f64> = sq_err.iter().map(|s| s / denom).collect();
        let mut best = 0;
        for (i, &m) in validation_mse.iter().enumerate() {
            if m < validation_mse[best] {
                best = i;
            }
        }
        let mut model = KnnRegressor::with_k(x, y, best + 1)?;
        model.validation_mse = validation_mse;
        Ok(model)
    }
}

fn check_data(x: &Matrix, y: &Matrix) -> Result<(), MoeError> {
    if x.rows() == 0 || x.cols() == 0 {
        return Err(MoeError::EmptyDataset { what: "KNN inputs" });
    }
    check_len("target rows (must equal input rows)", x.rows(), y.rows())
}

fn row(m: &Matrix, i: usize) -> &[f64] {
    &m.as_slice()[i * m.cols()..(i + 1) * m.cols()]
}

/// A KNN regressor: the prediction is the plain average of the outputs of the `k` training
/// samples nearest (Euclidean, on standardised inputs) to the query; equal distances are
/// broken by the lower sample index.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KnnRegressor {
    input: Standardizer,
    x: Matrix,
    y: Matrix,
    k: usize,
    validation_mse: Vec<f64>,
}

impl KnnRegressor {
    /// A regressor over all of `x`, `y` with a fixed `k`.
    ///
    /// # Errors
    /// [`MoeError::EmptyDataset`], [`MoeError::DimensionMismatch`],
    /// [`MoeError::InvalidParam`] if `k` is 0 or exceeds the number of samples.
    pub fn with_k(x: &Matrix, y: &Matrix, k: usize) -> Result<Self, MoeError> {
        check_data(x, y)?;
        if k == 0 || k > x.rows() {
            return Err(MoeError::InvalidParam {
                name: "k",
                reason: format!("must be in 1..={}, got {k}", x.rows()),
            });
        }
        let input = Standardizer::fit(x)?;
        Ok(Self {
            x: input.transform(x)?,
            input,
            y: y.clone(),
            k,
            validation_mse: Vec::new(),
        })
    }

    /// The number of neighbours averaged.
    pub fn k(&self) -> usize {
        self.k
    }

    /// Validation MSE for `k = 1, 2, ..` (empty when built by [`Self::with_k`]).
    pub fn validation_mse(&self) -> &[f64] {
        &self.validation_mse
    }

    /// The range `(min, max)` of every input dimension over the stored samples, in the inputs' units.
    pub fn input_range(&self) -> Vec<(f64, f64)> {
        let d = self.x.cols();
        let mut range = vec![(f64::INFINITY, f64::NEG_INFINITY); d];
        for r in self.x.iter_rows() {
            for ((lo, hi), &v) in range.iter_mut().zip(r) {
                *lo = lo.min(v);
                *hi = hi.max(v);
            }
        }
        range
            .into_iter()
            .zip(self.input.mean().iter().zip(self.input.scale()))
            .map(|((lo, hi), (&m, &s))| (lo * s + m, hi * s + m))
            .collect()
    }

    /// Number of stored samples.
    pub fn n_samples(&self) -> usize {
        self.x.rows()
    }

    /// Indices of the `k` nearest stored samples to `x`, nearest first.
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] / [`MoeError::NonFinite`] for a bad input.
    pub fn neighbors(&self, x: &[f64]) -> Result<Vec<usize>, MoeError> {
        check_input(x, self.n_inputs())?;
        let mut z = x.to_vec();
        self.input.transform_in_place(&mut z)?;
        let mut nb = Vec::with_capacity(self.k);
        self.nearest_into(&z, self.k, &mut nb);
        Ok(nb)
    }

    /// The `k` nearest stored samples to the standardised query `z`, by (distance, index).
    fn nearest_into(&self, z: &[f64], k: usize, out: &mut Vec<usize>) {
        // Sorted list of (squared distance, index). Samples are visited in index order, so a
        // candidate tying with a kept one has the larger index and goes after it.
        let mut best: Vec<(f64, usize)> = Vec::with_capacity(k + 1);
        for (i, r) in self.x.iter_rows().enumerate() {
            let d: f64 = r.iter().zip(z).map(|(a, b)| (a - b) * (a - b)).sum();
            if best.len() == k && best.last().is_some_and(|w| d >= w.0) {
                continue;
            }
            let pos = best.partition_point(|e| e.0 <= d);
            best.insert(pos, (d, i));
            best.truncate(k);
        }
        out.clear();
        out.extend(best.iter().map(|e| e.1));
    }

    /// Check that a deserialised model is self-consistent.
    pub(crate) fn validate(&self) -> Result<(), MoeError> {
        self.input.validate()?;
        check_len("stored KNN targets", self.x.rows(), self.y.rows())?;
        check_len("stored KNN standardiser", self.x.cols(), self.input.dim())?;
        if self.k == 0 || self.k > self.x.rows() {
            return Err(MoeError::InvalidParam {
                name: "k",
                reason: format!("stored k = {} with {} samples", self.k, self.x.rows()),
            });
        }
        Ok(())
    }
}

impl Regressor for KnnRegressor {
    fn n_inputs(&self) -> usize {
        self.x.cols()
    }

    fn n_outputs(&self) -> usize {
        self.y.cols()
    }

    fn n_params(&self) -> usize {
        0
    }

    fn predict_into(&self, x: &[f64], out: &mut [f64]) -> Result<(), MoeError> {
        check_len("output length", self.n_outputs(), out.len())?;
        check_len("stored KNN targets", self.x.rows(), self.y.rows())?;
        let nb = self.neighbors(x)?;
        out.fill(0.0);
        for &j in &nb {
            for (o, &t) in out.iter_mut().zip(row(&self.y, j)) {
                *o += t;
            }
        }
        let inv = 1.0 / nb.len() as f64;
        out.iter_mut().for_each(|o| *o *= inv);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chosen_k_minimises_validation_error() {
        let n = 300;
        let xs: Vec<[f64; 1]> = (0..n).map(|i| [i as f64 / n as f64]).collect();
        let x = Matrix::from_rows(&xs).unwrap();
        // Noise-free and oscillating fast relative to the sample spacing: few neighbours are best.
        let sharp: Vec<[f64; 1]> = xs.iter().map(|r| [(150.0 * r[0]).sin()]).collect();
        let y = Matrix::from_rows(&sharp).unwrap();
        let sharp_model = KnnParams::new().check().unwrap().fit(&x, &y).unwrap();
        // Smooth plus deterministic pseudo-noise of amplitude 1: averaging many neighbours helps.
        let noisy: Vec<[f64; 1]> = xs
            .iter()
            .enumerate()
            .map(|(i, r)| [(3.0 * r[0]).sin() + ((i * 7919 % 101) as f64 / 50.0 - 1.0)])
            .collect();
        let y = Matrix::from_rows(&noisy).unwrap();
        let noisy_model = KnnParams::new().check().unwrap().fit(&x, &y).unwrap();
        for m in [&sharp_model, &noisy_model] {
            let v = m.validation_mse();
            assert_eq!(v.len(), 10);
            assert!(
                v.iter().all(|&e| e >= v[m.k() - 1]),
                "k = {} not the argmin of {v:?}",
                m.k()
            );
            assert_eq!(m.n_samples(), n, "final model uses all samples");
        }
        assert!(sharp_model.k() <= 3, "k = {}", sharp_model.k());
        assert!(noisy_model.k() >= 6, "k = {}", noisy_model.k());
    }

    #[test]
    fn ties_go_to_lower_index() {
        let x = Matrix::from_rows(&[[1.0], [-1.0], [1.0], [3.0]]).unwrap();
        let y = Matrix::from_rows(&[[10.0], [20.0], [30.0], [40.0]]).unwrap();
        let m = KnnRegressor::with_k(&x, &y, 2).unwrap();
        // Query at the raw value 0: samples 0, 1 and 2 are all at distance 1 (raw units).
        assert_eq!(m.neighbors(&[0.0]).unwrap(), vec![0, 1]);
        assert_eq!(m.predict(&[0.0]).unwrap(), vec![15.0]);
    }

    #[test]
    fn bad_inputs() {
        let x = Matrix::from_rows(&[[1.0], [2.0]]).unwrap();
        let y = Matrix::from_rows(&[[1.0], [2.0]]).unwrap();
        assert!(KnnRegressor::with_k(&x, &y, 3).is_err());
        assert!(KnnRegressor::with_k(&x, &y, 0).is_err());
        let m = KnnRegressor::with_k(&x, &y, 1).unwrap();
        assert!(m.predict(&[1.0, 2.0]).is_err());
        assert!(matches!(
            m.predict(&[f64::INFINITY]),
            Err(MoeError::NonFinite { .. })
        ));
        let one = Matrix::from_rows(&[[1.0]]).unwrap();
        assert!(matches!(
            KnnParams::new().check().unwrap().fit(&one, &one),
            Err(MoeError::TooFewSamples { .. })
        ));
        assert!(KnnParams::new().k_max(0).check().is_err());
        assert!(KnnParams::new().validation_fraction(0.0).check().is_err());
    }
}
