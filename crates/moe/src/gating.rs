//! [`GatingNetwork`]: a softmax classifier MLP that picks the cluster (expert) for a start state.

use serde::{Deserialize, Serialize};

use crate::error::{MoeError, check_len};
use crate::loss::softmax_in_place;
use crate::matrix::Matrix;
use crate::mlp::{Mlp, MlpWorkspace};
use crate::regressor::check_input;
use crate::standardize::Standardizer;
use crate::train::{Targets, TrainObserver, TrainReport, ValidMlpParams, train_network};

/// A fitted classifier `x -> softmax(MLP(standardise(x)))` over `n_classes` clusters,
/// trained with softmax cross-entropy (the paper's default: one hidden layer of 100, see
/// [`crate::MlpParams::gating`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GatingNetwork {
    input: Standardizer,
    mlp: Mlp,
    report: TrainReport,
}

impl GatingNetwork {
    /// Train on inputs `x` and class `labels` in `0..n_classes`.
    ///
    /// # Errors
    /// [`MoeError::EmptyDataset`], [`MoeError::DimensionMismatch`] if `labels.len() != x.rows()`,
    /// [`MoeError::InvalidLabel`] for a label `>= n_classes`, [`MoeError::InvalidParam`] for
    /// `n_classes == 0`, and the training errors of [`ValidMlpParams::fit`].
    pub fn fit(
        params: &ValidMlpParams,
        x: &Matrix,
        labels: &[usize],
        n_classes: usize,
        observer: &mut dyn TrainObserver,
    ) -> Result<Self, MoeError> {
        if n_classes == 0 {
            return Err(MoeError::InvalidParam {
                name: "n_classes",
                reason: "must be >= 1".into(),
            });
        }
        if x.rows() == 0 {
            return Err(MoeError::EmptyDataset {
                what: "gating inputs",
            });
        }
        check_len(
            "label count (must equal input rows)",
            x.rows(),
            labels.len(),
        )?;
        let input = Standardizer::fit(x)?;
        let xs = input.transform(x)?;
        let targets = Targets::Classes { labels, n_classes };
        let (mlp, report) = train_network(params, &xs, targets, "gate", observer)?;
        Ok(Self { input, mlp, report })
    }

    /// Input dimension.
    pub fn n_inputs(&self) -> usize {
        self.mlp.n_inputs()
    }

    /// Number of classes.
    pub fn n_classes(&self) -> usize {
        self.mlp.n_outputs()
    }

    /// Number of trainable parameters.
    pub fn n_params(&self) -> usize {
        self.mlp.n_params()
    }

    /// Summary of the training run.
    pub fn report(&self) -> &TrainReport {
        &self.report
    }

    /// Class probabilities for one input.
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] / [`MoeError::NonFinite`] for a bad input.
    pub fn predict_proba(&self, x: &[f64]) -> Result<Vec<f64>, MoeError> {
        check_input(x, self.n_inputs())?;
        let mut z = x.to_vec();
        self.input.transform_in_place(&mut z)?;
        let mut ws = MlpWorkspace::new(&self.mlp, 1);
        let mut p = self.mlp.forward(&z, 1, &mut ws)?.to_vec();
        softmax_in_place(&mut p);
        Ok(p)
    }

    /// Class probabilities for every row of `x` (`rows x n_classes`).
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] if `x.cols() != n_inputs()`.
    pub fn predict_proba_batch(&self, x: &Matrix) -> Result<Matrix, MoeError> {
        check_len("input columns", self.n_inputs(), x.cols())?;
        let xs = self.input.transform(x)?;
        let (d, k) = (self.n_inputs(), self.n_classes());
        let chunk = 256;
        let mut ws = MlpWorkspace::new(&self.mlp, chunk.min(x.rows().max(1)));
        let mut out = Vec::with_capacity(x.rows() * k);
        for c in xs.as_slice().chunks(chunk * d) {
            out.extend_from_slice(self.mlp.forward(c, c.len() / d, &mut ws)?);
        }
        for r in out.chunks_exact_mut(k) {
            softmax_in_place(r);
        }
        Ok(Matrix::from_raw(x.rows(), k, out))
    }

    /// Most probable class for one input (ties go to the lower index).
    ///
    /// # Errors
    /// As [`Self::predict_proba`].
    pub fn predict(&self, x: &[f64]) -> Result<usize, MoeError> {
        Ok(argmax(&self.predict_proba(x)?))
    }

    /// Check that a deserialised model is self-consistent.
    pub(crate) fn validate(&self) -> Result<(), MoeError> {
        self.mlp.validate()?;
        self.input.validate()?;
        check_len(
            "stored gate standardiser",
            self.mlp.n_inputs(),
            self.input.dim(),
        )
    }
}

/// Index of the largest value; the first one on ties.
pub(crate) fn argmax(v: &[f64]) -> usize {
    let mut best = 0;
    for (i, &x) in v.iter().enumerate() {
        if x > v[best] {
            best = i;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::{MlpParams, NoTrainObserver};

    #[test]
    fn learns_a_linear_boundary() {
        let n = 400;
        let rows: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let a = (i as f64 * 0.6180339887).fract() * 2.0 - 1.0;
                let b = (i as f64 * 0.7548776662).fract() * 2.0 - 1.0;
                [a, b]
            })
            .collect();
        let labels: Vec<usize> = rows
            .iter()
            .map(|r| usize::from(r[0] + 0.5 * r[1] > 0.1))
            .collect();
        let x = Matrix::from_rows(&rows).unwrap();
        let p = MlpParams::gating()
            .hidden_layers(vec![16])
            .learning_rate(1e-2)
            .max_epochs(100);
        let gate =
            GatingNetwork::fit(&p.check().unwrap(), &x, &labels, 2, &mut NoTrainObserver).unwrap();
        let correct = rows
            .iter()
            .zip(&labels)
            .filter(|(r, l)| gate.predict(&r[..]).unwrap() == **l)
            .count();
        assert!(correct as f64 / n as f64 > 0.97, "accuracy {correct}/{n}");
        let probs = gate.predict_proba_batch(&x).unwrap();
        for (r, pr) in rows.iter().zip(probs.iter_rows()) {
            assert!((pr.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            let single = gate.predict_proba(&r[..]).unwrap();
            for (a, b) in single.iter().zip(pr) {
                assert!((a - b).abs() < 1e-12);
            }
        }
        assert!(gate.predict(&[0.0]).is_err());
        assert!(gate.predict(&[0.0, f64::NAN]).is_err());
    }

    #[test]
    fn argmax_takes_first_on_ties() {
        assert_eq!(argmax(&[0.2, 0.4, 0.4]), 1);
        assert_eq!(argmax(&[1.0]), 0);
    }
}
