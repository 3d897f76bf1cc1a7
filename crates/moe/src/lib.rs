//! Learned warm-start predictors: regressors mapping a start state `x0 ∈ R^d` to a flattened
//! trajectory `∈ R^p`, to initialise an optimal-control solver.
//!
//! Scope: the four initialisers of the paper's quadrotor evaluation, minus the cold start
//! (which needs no learning):
//!
//! * [`MlpRegressor`] — a dense ReLU MLP with linear output ([`mlp`]), trained with MSE
//!   ([`loss`]) and Adam ([`adam`]) on standardised inputs and outputs ([`standardize`]), with
//!   mini-batches, a seeded validation split and early stopping ([`train`]). The paper's single
//!   MLP baseline is two hidden layers of 200 ([`MlpParams::baseline`]); [`param_budget`] sizes
//!   a baseline to the capacity of a mixture.
//! * [`KnnRegressor`] — average of the `k` nearest outputs, `k ∈ 1..=10` chosen on a validation
//!   split.
//! * [`MixtureOfExperts`] — one expert per cluster (default one hidden layer of 50,
//!   [`MlpParams::expert`]) trained on that cluster's samples, and a softmax
//!   [`GatingNetwork`] (default one hidden layer of 100) choosing the expert. Experts are any
//!   [`Regressor`]; [`ConcatRegressor`] joins a state and a control expert.
//!
//! Models are saved and loaded with [`write_model`] / [`read_model`] ([`model_file`]): a
//! versioned header naming the format, kind and system, then a JSON or bincode payload.
//!
//! Everything random takes a seed (ChaCha8); training the same data with the same parameters
//! gives bit-identical weights. Progress is reported through [`TrainObserver`]; the library
//! never prints.
//!
//! # Why faer for the matrix products
//!
//! Each layer needs three products per mini-batch (`X·W`, `Xᵀ·Δ`, `Δ·Wᵀ`) with batch 64-256,
//! widths 6-800. Measured single-threaded on this project's build machine (Xeon with AVX-512,
//! default `target-cpu`), cache-friendly scalar loops reach 5-11 GFLOP/s (the compiler may only
//! use SSE2 without `target-cpu=native` and may not reassociate sums), while faer 0.24, which
//! selects AVX2/AVX-512 FMA kernels at run time, reaches 37-70 GFLOP/s on the same shapes:
//! 5-9x faster, for about 1.5 minutes of extra build time. faer is used sequentially
//! (`Par::Seq`), so results are deterministic for a given machine; on a CPU with other SIMD
//! support the last bits of trained weights may differ.
//!
//! # Example
//!
//! ```
//! use moe::{Matrix, MixtureOfExperts, MlpParams, Regressor};
//!
//! // y = +x for x < 0 (cluster 0) and y = 5 - x for x >= 0 (cluster 1): discontinuous at 0.
//! let xs: Vec<[f64; 1]> = (0..200).map(|i| [i as f64 / 100.0 - 1.0]).collect();
//! let ys: Vec<[f64; 1]> = xs.iter().map(|x| [if x[0] < 0.0 { x[0] } else { 5.0 - x[0] }]).collect();
//! let labels: Vec<usize> = xs.iter().map(|x| usize::from(x[0] >= 0.0)).collect();
//! let (x, y) = (Matrix::from_rows(&xs)?, Matrix::from_rows(&ys)?);
//!
//! let expert = MlpParams::expert().max_epochs(100).learning_rate(1e-2).check()?;
//! let gate = MlpParams::gating().max_epochs(100).learning_rate(1e-2).check()?;
//! let model = MixtureOfExperts::fit(&x, &y, &labels, &expert, &gate, &mut moe::NoTrainObserver)?;
//!
//! let y_hat = model.predict(&[0.5])?;
//! assert!((y_hat[0] - 4.5).abs() < 0.2, "{y_hat:?}");
//! let ranked = model.predict_ranked(&[0.5], 2)?;
//! assert_eq!(ranked[0].cluster, 1);
//! # Ok::<(), moe::MoeError>(())
//! ```

pub mod adam;
mod error;
mod exp_log;
pub mod gating;
pub mod knn;
pub mod loss;
mod matmul;
pub mod matrix;
pub mod mixture;
pub mod mlp;
pub mod mlp_regressor;
pub mod model_file;
pub mod param_budget;
pub mod regressor;
pub mod standardize;
pub mod train;

pub use adam::{Adam, AdamParams};
pub use error::MoeError;
pub use gating::GatingNetwork;
pub use knn::{KnnParams, KnnRegressor, ValidKnnParams};
pub use matrix::Matrix;
pub use mixture::{MixtureOfExperts, RankedPrediction};
pub use mlp::{Mlp, MlpWorkspace};
pub use mlp_regressor::MlpRegressor;
pub use model_file::{
    Encoding, ModelHeader, StoredModel, decode_model, read_header, read_model, write_model,
};
pub use param_budget::{hidden_width_for_budget, mixture_param_count, mlp_param_count};
pub use regressor::{ConcatRegressor, Regressor};
pub use standardize::Standardizer;
pub use train::{
    EpochInfo, MlpParams, NoTrainObserver, TrainObserver, TrainReport, TrainStart, ValidMlpParams,
};
