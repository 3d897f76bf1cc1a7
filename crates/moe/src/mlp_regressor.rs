//! [`MlpRegressor`]: an MLP between input and output standardisers, trained with MSE.

use serde::{Deserialize, Serialize};

use crate::error::{MoeError, check_len};
use crate::matrix::Matrix;
use crate::mlp::{Mlp, MlpWorkspace};
use crate::regressor::{Regressor, check_input};
use crate::standardize::Standardizer;
use crate::train::{
    NoTrainObserver, Targets, TrainObserver, TrainReport, ValidMlpParams, train_network,
};

/// Rows per forward pass in batched prediction.
const PREDICT_CHUNK: usize = 256;

/// A fitted MLP regressor: `x -> standardise -> MLP -> un-standardise -> y`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MlpRegressor {
    input: Standardizer,
    output: Standardizer,
    mlp: Mlp,
    report: TrainReport,
}

impl ValidMlpParams {
    /// Fit an [`MlpRegressor`] on inputs `x` (`n x d`) and targets `y` (`n x p`).
    ///
    /// # Errors
    /// [`MoeError::EmptyDataset`], [`MoeError::DimensionMismatch`] if the row counts differ,
    /// [`MoeError::TooFewSamples`] if the validation split leaves no training data,
    /// [`MoeError::Diverged`] if the loss becomes non-finite.
    pub fn fit(&self, x: &Matrix, y: &Matrix) -> Result<MlpRegressor, MoeError> {
        self.fit_observed(x, y, "mlp", &mut NoTrainObserver)
    }

    /// As [`Self::fit`], reporting progress under the name `model` to `observer`.
    ///
    /// # Errors
    /// As [`Self::fit`].
    pub fn fit_observed(
        &self,
        x: &Matrix,
        y: &Matrix,
        model: &str,
        observer: &mut dyn TrainObserver,
    ) -> Result<MlpRegressor, MoeError> {
        if x.rows() == 0 {
            return Err(MoeError::EmptyDataset {
                what: "training inputs",
            });
        }
        check_len("target rows (must equal input rows)", x.rows(), y.rows())?;
        let input = Standardizer::fit(x)?;
        let output = Standardizer::fit(y)?;
        let xs = input.transform(x)?;
        let ys = output.transform(y)?;
        let (mlp, report) = train_network(self, &xs, Targets::Values(&ys), model, observer)?;
        Ok(MlpRegressor {
            input,
            output,
            mlp,
            report,
        })
    }
}

impl MlpRegressor {
    /// The underlying network (acting on standardised data).
    pub fn mlp(&self) -> &Mlp {
        &self.mlp
    }

    /// The input standardiser.
    pub fn input_standardizer(&self) -> &Standardizer {
        &self.input
    }

    /// The output standardiser.
    pub fn output_standardizer(&self) -> &Standardizer {
        &self.output
    }

    /// Summary of the training run.
    pub fn report(&self) -> &TrainReport {
        &self.report
    }

    /// Check that a deserialised model is self-consistent.
    pub(crate) fn validate(&self) -> Result<(), MoeError> {
        self.mlp.validate()?;
        self.input.validate()?;
        self.output.validate()?;
        check_len(
            "stored input standardiser",
            self.mlp.n_inputs(),
            self.input.dim(),
        )?;
        check_len(
            "stored output standardiser",
            self.mlp.n_outputs(),
            self.output.dim(),
        )
    }
}

impl Regressor for MlpRegressor {
    fn n_inputs(&self) -> usize {
        self.mlp.n_inputs()
    }

    fn n_outputs(&self) -> usize {
        self.mlp.n_outputs()
    }

    fn n_params(&self) -> usize {
        self.mlp.n_params()
    }

    fn predict_into(&self, x: &[f64], out: &mut [f64]) -> Result<(), MoeError> {
        check_input(x, self.n_inputs())?;
        check_len("output length", self.n_outputs(), out.len())?;
        let mut z = x.to_vec();
        self.input.transform_in_place(&mut z)?;
        let mut ws = MlpWorkspace::new(&self.mlp, 1);
        out.copy_from_slice(self.mlp.forward(&z, 1, &mut ws)?);
        self.output.inverse_in_place(out)
    }

    fn predict_batch(&self, x: &Matrix) -> Result<Matrix, MoeError> {
        check_len("input columns", self.n_inputs(), x.cols())?;
        let xs = self.input.transform(x)?;
        let (d, m) = (self.n_inputs(), self.n_outputs());
        let mut ws = MlpWorkspace::new(&self.mlp, PREDICT_CHUNK.min(x.rows().max(1)));
        let mut out = Vec::with_capacity(x.rows() * m);
        for chunk in xs.as_slice().chunks(PREDICT_CHUNK * d) {
            let nb = chunk.len() / d;
            out.extend_from_slice(self.mlp.forward(chunk, nb, &mut ws)?);
        }
        for r in out.chunks_exact_mut(m) {
            self.output.inverse_in_place(r)?;
        }
        Ok(Matrix::from_raw(x.rows(), m, out))
    }
}
