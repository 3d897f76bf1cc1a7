//! Per-feature standardisation `z = (x - mean) / std`, with a floor for constant features.

use serde::{Deserialize, Serialize};

use crate::error::{MoeError, check_finite, check_len};
use crate::matrix::Matrix;

/// Standard deviations at or below this are treated as constant features (scale 1).
pub const DEFAULT_STD_FLOOR: f64 = 1e-8;

/// Per-feature mean and (population) standard deviation fitted on a dataset.
///
/// A feature whose standard deviation is at or below the floor is only centred (its scale is set
/// to 1), so constant features map to 0 and back to their constant exactly.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Standardizer {
    mean: Vec<f64>,
    scale: Vec<f64>,
}

impl Standardizer {
    /// Fit on the rows of `data` with [`DEFAULT_STD_FLOOR`].
    ///
    /// # Errors
    /// [`MoeError::EmptyDataset`] if `data` has no rows.
    pub fn fit(data: &Matrix) -> Result<Self, MoeError> {
        Self::fit_with_floor(data, DEFAULT_STD_FLOOR)
    }

    /// Fit with an explicit standard-deviation floor (`>= 0`).
    ///
    /// # Errors
    /// [`MoeError::EmptyDataset`] for no rows, [`MoeError::InvalidParam`] for a negative or
    /// non-finite floor.
    pub fn fit_with_floor(data: &Matrix, std_floor: f64) -> Result<Self, MoeError> {
        if !(std_floor.is_finite() && std_floor >= 0.0) {
            return Err(MoeError::InvalidParam {
                name: "std_floor",
                reason: format!("must be finite and >= 0, got {std_floor}"),
            });
        }
        let n = data.rows();
        if n == 0 {
            return Err(MoeError::EmptyDataset {
                what: "standardizer fit data",
            });
        }
        let d = data.cols();
        let mut mean = vec![0.0; d];
        for r in data.iter_rows() {
            for (m, &v) in mean.iter_mut().zip(r) {
                *m += v;
            }
        }
        let inv_n = 1.0 / n as f64;
        mean.iter_mut().for_each(|m| *m *= inv_n);
        // Two-pass variance for numerical stability.
        let mut var = vec![0.0; d];
        for r in data.iter_rows() {
            for ((s, &v), &m) in var.iter_mut().zip(r).zip(&mean) {
                let c = v - m;
                *s += c * c;
            }
        }
        let scale = var
            .iter()
            .map(|&s| {
                let sd = (s * inv_n).sqrt();
                if sd <= std_floor { 1.0 } else { sd }
            })
            .collect();
        Ok(Self { mean, scale })
    }

    /// Identity transform for `d` features (mean 0, scale 1).
    pub fn identity(d: usize) -> Self {
        Self {
            mean: vec![0.0; d],
            scale: vec![1.0; d],
        }
    }

    /// Number of features.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Fitted means.
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// Fitted scales (standard deviations, or 1 for constant features).
    pub fn scale(&self) -> &[f64] {
        &self.scale
    }

    /// Check a deserialised standardiser: equal lengths, finite means, positive finite scales.
    pub(crate) fn validate(&self) -> Result<(), MoeError> {
        check_len("standardizer scales", self.mean.len(), self.scale.len())?;
        check_finite("standardizer means", &self.mean, 1)?;
        if let Some(i) = self.scale.iter().position(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(MoeError::InvalidParam {
                name: "standardizer scale",
                reason: format!("scale {i} is {}, must be finite and > 0", self.scale[i]),
            });
        }
        Ok(())
    }

    /// Standardise one sample in place.
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] if `x.len() != dim()`.
    pub fn transform_in_place(&self, x: &mut [f64]) -> Result<(), MoeError> {
        check_len("standardizer input", self.dim(), x.len())?;
        for ((v, &m), &s) in x.iter_mut().zip(&self.mean).zip(&self.scale) {
            *v = (*v - m) / s;
        }
        Ok(())
    }

    /// Undo [`Self::transform_in_place`] on one sample.
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] if `z.len() != dim()`.
    pub fn inverse_in_place(&self, z: &mut [f64]) -> Result<(), MoeError> {
        check_len("standardizer output", self.dim(), z.len())?;
        for ((v, &m), &s) in z.iter_mut().zip(&self.mean).zip(&self.scale) {
            *v = *v * s + m;
        }
        Ok(())
    }

    /// Standardise every row of `data`.
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] if `data.cols() != dim()`.
    pub fn transform(&self, data: &Matrix) -> Result<Matrix, MoeError> {
        check_len("standardizer input columns", self.dim(), data.cols())?;
        let mut out = data.clone();
        let d = self.dim();
        if d > 0 {
            for r in out.as_mut_slice().chunks_exact_mut(d) {
                self.transform_in_place(r)?;
            }
        }
        Ok(out)
    }

    /// Undo [`Self::transform`] on every row of `data`.
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] if `data.cols() != dim()`; [`MoeError::NonFinite`] if the
    /// result overflows.
    pub fn inverse(&self, data: &Matrix) -> Result<Matrix, MoeError> {
        check_len("standardizer output columns", self.dim(), data.cols())?;
        let mut out = data.clone();
        let d = self.dim();
        if d > 0 {
            for r in out.as_mut_slice().chunks_exact_mut(d) {
                self.inverse_in_place(r)?;
            }
        }
        check_finite("inverse-standardised output", out.as_slice(), d)?;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standardised_columns_have_zero_mean_unit_std() {
        let m = Matrix::from_rows(&[[1.0, 10.0], [2.0, 30.0], [3.0, 20.0], [6.0, 40.0]]).unwrap();
        let s = Standardizer::fit(&m).unwrap();
        let z = s.transform(&m).unwrap();
        for c in 0..2 {
            let col: Vec<f64> = z.iter_rows().map(|r| r[c]).collect();
            let mean = col.iter().sum::<f64>() / 4.0;
            let var = col.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 4.0;
            assert!(mean.abs() < 1e-14);
            assert!((var - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn round_trip_and_constant_feature() {
        let m = Matrix::from_rows(&[[1.5, 7.0, -3.0], [2.5, 7.0, 4.0], [-0.25, 7.0, 1e3]]).unwrap();
        let s = Standardizer::fit(&m).unwrap();
        assert_eq!(s.scale()[1], 1.0, "constant feature gets scale 1");
        let z = s.transform(&m).unwrap();
        assert!(z.iter_rows().all(|r| r[1] == 0.0));
        let back = s.inverse(&z).unwrap();
        for (a, b) in back.as_slice().iter().zip(m.as_slice()) {
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
        }
    }

    #[test]
    fn dimension_errors() {
        let m = Matrix::from_rows(&[[1.0, 2.0]]).unwrap();
        let s = Standardizer::fit(&m).unwrap();
        assert!(s.transform_in_place(&mut [1.0]).is_err());
        assert!(s.transform(&Matrix::zeros(1, 3)).is_err());
        assert!(Standardizer::fit(&Matrix::zeros(0, 2)).is_err());
        assert!(Standardizer::fit_with_floor(&m, -1.0).is_err());
    }
}
