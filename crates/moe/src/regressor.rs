//! The [`Regressor`] trait shared by every start-state -> trajectory predictor, and
//! [`ConcatRegressor`], which joins two predictors (e.g. a state and a control expert).

use serde::{Deserialize, Serialize};

use crate::error::{MoeError, check_finite, check_len};
use crate::matrix::Matrix;

/// A fitted map from an input vector (`n_inputs`) to an output vector (`n_outputs`).
pub trait Regressor {
    /// Input dimension.
    fn n_inputs(&self) -> usize;

    /// Output dimension.
    fn n_outputs(&self) -> usize;

    /// Number of trainable parameters (0 for non-parametric models).
    fn n_params(&self) -> usize;

    /// Predict for one input, writing `n_outputs` values into `out`.
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] for wrong lengths, [`MoeError::NonFinite`] for NaN/inf input.
    fn predict_into(&self, x: &[f64], out: &mut [f64]) -> Result<(), MoeError>;

    /// Predict for one input.
    ///
    /// # Errors
    /// As [`Self::predict_into`].
    fn predict(&self, x: &[f64]) -> Result<Vec<f64>, MoeError> {
        let mut out = vec![0.0; self.n_outputs()];
        self.predict_into(x, &mut out)?;
        Ok(out)
    }

    /// Predict for every row of `x`.
    ///
    /// # Errors
    /// As [`Self::predict_into`].
    fn predict_batch(&self, x: &Matrix) -> Result<Matrix, MoeError> {
        check_len("input columns", self.n_inputs(), x.cols())?;
        let m = self.n_outputs();
        let mut out = vec![0.0; x.rows() * m];
        if m > 0 {
            for (r, o) in x.iter_rows().zip(out.chunks_exact_mut(m)) {
                self.predict_into(r, o)?;
            }
        }
        Ok(Matrix::from_raw(x.rows(), m, out))
    }
}

/// Check a single prediction input: length and finiteness.
pub(crate) fn check_input(x: &[f64], n_inputs: usize) -> Result<(), MoeError> {
    check_len("input length", n_inputs, x.len())?;
    check_finite("input", x, n_inputs)
}

/// Two regressors on the same input whose outputs are concatenated (`first` then `second`),
/// e.g. a state-trajectory expert and a control-trajectory expert of one cluster.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConcatRegressor<A, B> {
    first: A,
    second: B,
}

impl<A: Regressor, B: Regressor> ConcatRegressor<A, B> {
    /// Join two regressors.
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] if their input dimensions differ.
    pub fn new(first: A, second: B) -> Result<Self, MoeError> {
        check_len(
            "second regressor inputs",
            first.n_inputs(),
            second.n_inputs(),
        )?;
        Ok(Self { first, second })
    }

    /// The regressor of the leading outputs.
    pub fn first(&self) -> &A {
        &self.first
    }

    /// The regressor of the trailing outputs.
    pub fn second(&self) -> &B {
        &self.second
    }
}

impl<A: Regressor, B: Regressor> Regressor for ConcatRegressor<A, B> {
    fn n_inputs(&self) -> usize {
        self.first.n_inputs()
    }

    fn n_outputs(&self) -> usize {
        self.first.n_outputs() + self.second.n_outputs()
    }

    fn n_params(&self) -> usize {
        self.first.n_params() + self.second.n_params()
    }

    fn predict_into(&self, x: &[f64], out: &mut [f64]) -> Result<(), MoeError> {
        check_len("output length", self.n_outputs(), out.len())?;
        let (a, b) = out.split_at_mut(self.first.n_outputs());
        self.first.predict_into(x, a)?;
        self.second.predict_into(x, b)
    }

    fn predict_batch(&self, x: &Matrix) -> Result<Matrix, MoeError> {
        let a = self.first.predict_batch(x)?;
        let b = self.second.predict_batch(x)?;
        let m = self.n_outputs();
        let mut out = Vec::with_capacity(x.rows() * m);
        for (ra, rb) in a.iter_rows().zip(b.iter_rows()) {
            out.extend_from_slice(ra);
            out.extend_from_slice(rb);
        }
        Ok(Matrix::from_raw(x.rows(), m, out))
    }
}
