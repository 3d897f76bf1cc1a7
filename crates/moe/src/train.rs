//! Mini-batch training with Adam, a seeded validation split and early stopping.
//!
//! Hyper-parameters are collected in [`MlpParams`] and validated once by [`MlpParams::check`]
//! into a [`ValidMlpParams`], which then fits models. Progress is reported through a
//! [`TrainObserver`]; the library itself never prints.

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::adam::{Adam, AdamParams};
use crate::error::MoeError;
use crate::loss::{mean_squared_error, softmax_cross_entropy};
use crate::matrix::Matrix;
use crate::mlp::{Mlp, MlpWorkspace};

/// Stream of the seed's ChaCha generator used for the validation split.
const SPLIT_STREAM: u64 = 1;
/// Stream of the seed's ChaCha generator used for the per-epoch shuffles.
const SHUFFLE_STREAM: u64 = 2;

/// Information at the start of one model's training.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct TrainStart<'a> {
    /// Name of the model being trained (e.g. `"gate"`, `"expert 3"`).
    pub model: &'a str,
    /// Number of training samples.
    pub n_train: usize,
    /// Number of validation samples (0 when early stopping watches the training loss).
    pub n_val: usize,
    /// Epoch limit.
    pub max_epochs: usize,
    /// Number of trainable parameters.
    pub n_params: usize,
}

/// Per-epoch progress.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct EpochInfo<'a> {
    /// Name of the model being trained.
    pub model: &'a str,
    /// Epoch index, from 0.
    pub epoch: usize,
    /// Epoch limit.
    pub max_epochs: usize,
    /// Mean training loss over this epoch's mini-batches.
    pub train_loss: f64,
    /// Validation loss after this epoch (`None` without a validation split).
    pub val_loss: Option<f64>,
    /// Best monitored loss so far (validation loss, or training loss without a split).
    pub best_loss: f64,
    /// Epoch of `best_loss`.
    pub best_epoch: usize,
    /// Whether this epoch improved on the previous best.
    pub improved: bool,
}

/// Receives training progress (e.g. to drive a progress bar). All methods but
/// [`Self::observe`] have empty defaults; closures `FnMut(&EpochInfo)` are observers too.
pub trait TrainObserver {
    /// Called once before the first epoch of each model.
    fn observe_init(&mut self, _info: &TrainStart<'_>) {}
    /// Called after every epoch.
    fn observe(&mut self, info: &EpochInfo<'_>);
    /// Called once when a model's training ends.
    fn observe_final(&mut self, _model: &str, _report: &TrainReport) {}
}

/// An observer that ignores everything.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoTrainObserver;

impl TrainObserver for NoTrainObserver {
    fn observe(&mut self, _info: &EpochInfo<'_>) {}
}

impl<F: FnMut(&EpochInfo<'_>)> TrainObserver for F {
    fn observe(&mut self, info: &EpochInfo<'_>) {
        self(info)
    }
}

/// Summary of a finished training run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainReport {
    /// Number of epochs run.
    pub epochs_run: usize,
    /// Epoch whose weights were kept.
    pub best_epoch: usize,
    /// Monitored loss of the kept weights (validation loss, or training loss without a split);
    /// in standardised output units for regressors.
    pub best_loss: f64,
    /// Training loss of the last epoch.
    pub last_train_loss: f64,
    /// Whether training stopped before `max_epochs` for lack of improvement.
    pub stopped_early: bool,
    /// Number of training samples.
    pub n_train: usize,
    /// Number of validation samples.
    pub n_val: usize,
}

/// Architecture and training hyper-parameters of an MLP (unchecked; see [`Self::check`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MlpParams {
    hidden: Vec<usize>,
    adam: AdamParams,
    batch_size: usize,
    max_epochs: usize,
    patience: usize,
    min_improvement: f64,
    validation_fraction: f64,
    seed: u64,
}

impl Default for MlpParams {
    /// One hidden layer of 100, Adam(1e-3), batches of 64, at most 200 epochs, patience 10,
    /// 10% validation split, seed 0.
    fn default() -> Self {
        Self {
            hidden: vec![100],
            adam: AdamParams::default(),
            batch_size: 64,
            max_epochs: 200,
            patience: 10,
            min_improvement: 0.0,
            validation_fraction: 0.1,
            seed: 0,
        }
    }
}

impl MlpParams {
    /// The defaults (see [`Default`]).
    pub fn new() -> Self {
        Self::default()
    }

    /// The paper's expert size: one hidden layer of 50.
    pub fn expert() -> Self {
        Self::default().hidden_layers(vec![50])
    }

    /// The paper's gating-network size: one hidden layer of 100.
    pub fn gating() -> Self {
        Self::default().hidden_layers(vec![100])
    }

    /// The paper's single-MLP baseline size: two hidden layers of 200.
    pub fn baseline() -> Self {
        Self::default().hidden_layers(vec![200, 200])
    }

    /// Hidden layer widths (may be empty: a linear model).
    pub fn hidden_layers(mut self, hidden: Vec<usize>) -> Self {
        self.hidden = hidden;
        self
    }

    /// All Adam hyper-parameters.
    pub fn adam(mut self, adam: AdamParams) -> Self {
        self.adam = adam;
        self
    }

    /// Adam step size.
    pub fn learning_rate(mut self, lr: f64) -> Self {
        self.adam.learning_rate = lr;
        self
    }

    /// L2 weight decay added to the gradient.
    pub fn weight_decay(mut self, wd: f64) -> Self {
        self.adam.weight_decay = wd;
        self
    }

    /// Mini-batch size (the last batch of an epoch may be smaller).
    pub fn batch_size(mut self, n: usize) -> Self {
        self.batch_size = n;
        self
    }

    /// Epoch limit.
    pub fn max_epochs(mut self, n: usize) -> Self {
        self.max_epochs = n;
        self
    }

    /// Stop after this many epochs without improvement of the monitored loss.
    pub fn patience(mut self, n: usize) -> Self {
        self.patience = n;
        self
    }

    /// An epoch improves only if it lowers the best loss by more than this (default 0).
    pub fn min_improvement(mut self, d: f64) -> Self {
        self.min_improvement = d;
        self
    }

    /// Fraction of samples held out for early stopping, in `[0, 1)`; with 0 the training loss
    /// is monitored instead.
    pub fn validation_fraction(mut self, f: f64) -> Self {
        self.validation_fraction = f;
        self
    }

    /// Seed of the initialisation, split and shuffles.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Validate every field once.
    ///
    /// # Errors
    /// [`MoeError::InvalidParam`] naming the first bad field.
    pub fn check(&self) -> Result<ValidMlpParams, MoeError> {
        self.adam.check()?;
        if self.hidden.contains(&0) {
            return Err(MoeError::InvalidParam {
                name: "hidden_layers",
                reason: format!(
                    "every hidden layer needs at least one unit, got {:?}",
                    self.hidden
                ),
            });
        }
        let positive = |name: &'static str, v: usize| {
            if v == 0 {
                Err(MoeError::InvalidParam {
                    name,
                    reason: "must be >= 1".into(),
                })
            } else {
                Ok(())
            }
        };
        positive("batch_size", self.batch_size)?;
        positive("max_epochs", self.max_epochs)?;
        positive("patience", self.patience)?;
        if !(self.min_improvement.is_finite() && self.min_improvement >= 0.0) {
            return Err(MoeError::InvalidParam {
                name: "min_improvement",
                reason: format!("must be finite and >= 0, got {}", self.min_improvement),
            });
        }
        if !(0.0..1.0).contains(&self.validation_fraction) {
            return Err(MoeError::InvalidParam {
                name: "validation_fraction",
                reason: format!("must be in [0, 1), got {}", self.validation_fraction),
            });
        }
        Ok(ValidMlpParams(self.clone()))
    }
}

/// Checked [`MlpParams`]; fits models.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValidMlpParams(MlpParams);

impl ValidMlpParams {
    /// Hidden layer widths.
    pub fn hidden_layers(&self) -> &[usize] {
        &self.0.hidden
    }

    /// Adam hyper-parameters.
    pub fn adam(&self) -> AdamParams {
        self.0.adam
    }

    /// Mini-batch size.
    pub fn batch_size(&self) -> usize {
        self.0.batch_size
    }

    /// Epoch limit.
    pub fn max_epochs(&self) -> usize {
        self.0.max_epochs
    }

    /// Early-stopping patience in epochs.
    pub fn patience(&self) -> usize {
        self.0.patience
    }

    /// Validation fraction.
    pub fn validation_fraction(&self) -> f64 {
        self.0.validation_fraction
    }

    /// Seed.
    pub fn seed(&self) -> u64 {
        self.0.seed
    }

    /// The same parameters with another seed (e.g. one per expert).
    pub fn with_seed(&self, seed: u64) -> Self {
        let mut p = self.clone();
        p.0.seed = seed;
        p
    }

    /// Layer widths of the network these parameters build for `n_in -> n_out`.
    pub fn layer_sizes(&self, n_in: usize, n_out: usize) -> Vec<usize> {
        let mut s = Vec::with_capacity(self.0.hidden.len() + 2);
        s.push(n_in);
        s.extend_from_slice(&self.0.hidden);
        s.push(n_out);
        s
    }
}

/// What a network is trained to output.
pub(crate) enum Targets<'a> {
    /// Regression targets (already standardised), one row per sample.
    Values(&'a Matrix),
    /// Class labels in `0..n_classes`.
    Classes {
        labels: &'a [usize],
        n_classes: usize,
    },
}

/// Number of validation samples for `n` samples, or an error if the split leaves no training data.
pub(crate) fn validation_count(
    n: usize,
    fraction: f64,
    what: &'static str,
) -> Result<usize, MoeError> {
    let n_val = if fraction > 0.0 {
        ((fraction * n as f64).round() as usize).max(1)
    } else {
        0
    };
    if n_val >= n {
        return Err(MoeError::TooFewSamples {
            what,
            needed: n_val + 1,
            got: n,
        });
    }
    Ok(n_val)
}

/// Seeded permutation of `0..n` split into `(train, validation)` index lists.
pub(crate) fn split_indices(n: usize, n_val: usize, seed: u64) -> (Vec<usize>, Vec<usize>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(SPLIT_STREAM);
    let mut perm: Vec<usize> = (0..n).collect();
    perm.shuffle(&mut rng);
    let train = perm.split_off(n_val);
    (train, perm)
}

/// Copy the rows `idx` of row-major `src` (`width` columns) into the front of `dst`.
fn gather(src: &[f64], width: usize, idx: &[usize], dst: &mut [f64]) {
    for (d, &i) in dst.chunks_exact_mut(width).zip(idx) {
        d.copy_from_slice(&src[i * width..(i + 1) * width]);
    }
}

/// Loss (and optionally its gradient) of the network outputs `out` for the samples `idx`.
fn batch_loss(
    targets: &Targets<'_>,
    idx: &[usize],
    out: &[f64],
    target_buf: &mut [f64],
    label_buf: &mut [usize],
    grad: Option<&mut [f64]>,
) -> Result<f64, MoeError> {
    let nb = idx.len();
    match targets {
        Targets::Values(y) => {
            let w = y.cols();
            gather(y.as_slice(), w, idx, target_buf);
            mean_squared_error(out, &target_buf[..nb * w], grad)
        }
        Targets::Classes { labels, n_classes } => {
            for (l, &i) in label_buf.iter_mut().zip(idx) {
                *l = labels[i];
            }
            softmax_cross_entropy(out, *n_classes, &label_buf[..nb], grad)
        }
    }
}

/// Train a fresh network on standardised inputs `x`; returns the network with the weights of
/// the best monitored epoch.
pub(crate) fn train_network(
    params: &ValidMlpParams,
    x: &Matrix,
    targets: Targets<'_>,
    name: &str,
    observer: &mut dyn TrainObserver,
) -> Result<(Mlp, TrainReport), MoeError> {
    let p = &params.0;
    let n = x.rows();
    if n == 0 || x.cols() == 0 {
        return Err(MoeError::EmptyDataset {
            what: "training inputs",
        });
    }
    let n_out = match &targets {
        Targets::Values(y) => {
            crate::error::check_len("target rows", n, y.rows())?;
            if y.cols() == 0 {
                return Err(MoeError::EmptyDataset {
                    what: "training targets have no columns",
                });
            }
            y.cols()
        }
        Targets::Classes { labels, n_classes } => {
            crate::error::check_len("label count", n, labels.len())?;
            if let Some((i, &l)) = labels.iter().enumerate().find(|(_, l)| **l >= *n_classes) {
                return Err(MoeError::InvalidLabel {
                    index: i,
                    label: l,
                    n_classes: *n_classes,
                });
            }
            *n_classes
        }
    };
    let n_in = x.cols();
    let mut mlp = Mlp::new(&params.layer_sizes(n_in, n_out), p.seed)?;
    let n_val = validation_count(n, p.validation_fraction, "a validation split")?;
    let (mut train_idx, val_idx) = split_indices(n, n_val, p.seed);
    let n_train = train_idx.len();

    let cap = p.batch_size.min(n);
    let mut ws = MlpWorkspace::new(&mlp, cap);
    let mut xb = vec![0.0; cap * n_in];
    let mut target_buf = vec![0.0; cap * n_out];
    let mut label_buf = vec![0usize; cap];
    let mut grad_out = vec![0.0; cap * n_out];
    let mut grad = vec![0.0; mlp.n_params()];
    let mut best_params = mlp.params().to_vec();
    let mut adam = Adam::new(p.adam, mlp.n_params())?;
    let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
    rng.set_stream(SHUFFLE_STREAM);

    observer.observe_init(&TrainStart {
        model: name,
        n_train,
        n_val,
        max_epochs: p.max_epochs,
        n_params: mlp.n_params(),
    });

    let mut best_loss = f64::INFINITY;
    let mut best_epoch = 0;
    let mut since_best = 0;
    let mut last_train_loss = f64::NAN;
    let mut epochs_run = 0;
    let mut stopped_early = false;
    for epoch in 0..p.max_epochs {
        epochs_run = epoch + 1;
        train_idx.shuffle(&mut rng);
        let mut train_sum = 0.0;
        for idx in train_idx.chunks(cap) {
            let nb = idx.len();
            gather(x.as_slice(), n_in, idx, &mut xb);
            let xs = &xb[..nb * n_in];
            let out = mlp.forward(xs, nb, &mut ws)?;
            let g = &mut grad_out[..nb * n_out];
            let l = batch_loss(&targets, idx, out, &mut target_buf, &mut label_buf, Some(g))?;
            train_sum += l * nb as f64;
            mlp.backward(xs, nb, &mut ws, g, &mut grad)?;
            adam.step(mlp.params_mut(), &grad)?;
        }
        let train_loss = train_sum / n_train as f64;
        if !train_loss.is_finite() {
            return Err(MoeError::Diverged {
                model: name.to_string(),
                epoch,
            });
        }
        last_train_loss = train_loss;
        let val_loss = if n_val > 0 {
            let mut sum = 0.0;
            for idx in val_idx.chunks(cap) {
                let nb = idx.len();
                gather(x.as_slice(), n_in, idx, &mut xb);
                let out = mlp.forward(&xb[..nb * n_in], nb, &mut ws)?;
                sum += batch_loss(&targets, idx, out, &mut target_buf, &mut label_buf, None)?
                    * nb as f64;
            }
            Some(sum / n_val as f64)
        } else {
            None
        };
        let monitored = val_loss.unwrap_or(train_loss);
        if !monitored.is_finite() {
            return Err(MoeError::Diverged {
                model: name.to_string(),
                epoch,
            });
        }
        let improved = monitored < best_loss - p.min_improvement;
        if improved {
            best_loss = monitored;
            best_epoch = epoch;
            since_best = 0;
            best_params.copy_from_slice(mlp.params());
        } else {
            since_best += 1;
        }
        observer.observe(&EpochInfo {
            model: name,
            epoch,
            max_epochs: p.max_epochs,
            train_loss,
            val_loss,
            best_loss,
            best_epoch,
            improved,
        });
        if since_best >= p.patience {
            stopped_early = epoch + 1 < p.max_epochs;
            break;
        }
    }
    mlp.params_mut().copy_from_slice(&best_params);
    let report = TrainReport {
        epochs_run,
        best_epoch,
        best_loss,
        last_train_loss,
        stopped_early,
        n_train,
        n_val,
    };
    observer.observe_final(name, &report);
    Ok((mlp, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_rejects_bad_fields() {
        assert!(MlpParams::new().check().is_ok());
        for p in [
            MlpParams::new().hidden_layers(vec![10, 0]),
            MlpParams::new().batch_size(0),
            MlpParams::new().max_epochs(0),
            MlpParams::new().patience(0),
            MlpParams::new().validation_fraction(1.0),
            MlpParams::new().validation_fraction(-0.1),
            MlpParams::new().learning_rate(-1.0),
            MlpParams::new().min_improvement(f64::NAN),
        ] {
            assert!(
                matches!(p.check(), Err(MoeError::InvalidParam { .. })),
                "{p:?}"
            );
        }
    }

    #[test]
    fn split_is_a_seeded_partition() {
        let (t, v) = split_indices(20, 5, 7);
        assert_eq!(v.len(), 5);
        let mut all: Vec<usize> = t.iter().chain(&v).copied().collect();
        all.sort_unstable();
        assert_eq!(all, (0..20).collect::<Vec<_>>());
        assert_eq!(split_indices(20, 5, 7), (t, v.clone()));
        assert_ne!(split_indices(20, 5, 8).1, v);
        assert!(validation_count(1, 0.1, "x").is_err());
        assert_eq!(validation_count(10, 0.0, "x").unwrap(), 0);
        assert_eq!(validation_count(10, 0.01, "x").unwrap(), 1);
    }
}
