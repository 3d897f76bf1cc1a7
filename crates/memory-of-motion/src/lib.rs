//! # memory-of-motion: the pipeline of a memory of motion, as a library
//!
//! Scope: the paper's whole pipeline for any problem family — generate a dataset of optimal solutions
//! ([`generate`]), cluster it by persistent homology ([`cluster`], [`cluster_family`]; the dataset then
//! carries its classes), train the warm-start predictors ([`WarmStartModel::train`]: a Mixture-of-Experts
//! over the classes and the baselines), and evaluate warm starts ([`evaluate`]). A problem family is one
//! implementation of [`ProblemFamily`]; the paper's are in [`families`] and looked up by name in the
//! [`Registry`]. Single solves from command-line inputs are [`solve`]. The `mom` command line (feature `cli`,
//! on by default) is a thin layer over this library: `default-features = false` leaves out clap, anyhow,
//! indicatif and plotters.
//!
//! The whole pipeline on the cart-pole's zero-start family (two swing directions):
//!
//! ```
//! use memory_of_motion::{
//!     cluster, evaluate, families::CartpoleFamily, generate, test_starts, EvaluationOptions,
//!     GenerationParams, Method, NoProgress, ProblemFamily, WarmStartModel, WarmStartParams,
//! };
//! let family = CartpoleFamily::zero_start();
//! let params = GenerationParams { n_starts: 16, seed: 0, ..GenerationParams::default() };
//! let ds = generate(&family, &params, &NoProgress)?;
//! let clustering = cluster(&ds, &family.cluster_options(ds.len()))?;
//! assert_eq!(clustering.num_clusters, 2); // swinging left or right
//! let ds = ds.with_clustering(clustering)?;
//! let model = WarmStartModel::train(&ds, &family, &WarmStartParams::default(), &mut moe::NoTrainObserver)?;
//! let opts = EvaluationOptions { methods: vec![Method::Cold, Method::Moe], ..EvaluationOptions::default() };
//! let report = evaluate(&family, &model, &test_starts(&family, 4, 1), &opts, &NoProgress)?;
//! let moe = report.summary(Method::Moe).expect("evaluated");
//! assert!(moe.success_rate >= 0.75, "{moe:?}");
//! # Ok::<(), memory_of_motion::MomError>(())
//! ```
//!
//! One solve:
//!
//! ```
//! use memory_of_motion::{SolveRequest, solve};
//! use boxfddp::DdpVariant;
//!
//! let req = SolveRequest {
//!     problem: "paper-cartpole".parse()?,
//!     x0: vec![-0.5453279550656607, -1.1513413075988739, 1.1894618293309365, 0.5537203787921494],
//!     init: None,
//!     variant: DdpVariant::BoxFddp,
//!     max_iter: 1000,
//!     bounds: None,
//!     crocoddyl: true, // Crocoddyl 3.2.1's parameters: its 10 iterations
//! };
//! let report = solve(&req, &mut ocp_core::NoObserver)?;
//! assert!(report.converged);
//! assert_eq!(report.iterations, 10);
//! assert_eq!((report.xs.len(), report.us.len()), (50, 49));
//! # Ok::<(), memory_of_motion::MomError>(())
//! ```

mod cluster;
pub mod cluster_input;
mod dataset;
pub mod dataset_file;
mod error;
mod evaluate;
pub mod families;
mod family;
mod generate;
pub mod joint_rrt;
mod outcome_gate;
pub mod reaching;
mod registry;
pub mod rrt_connect;
pub mod shard;
mod solve;
mod warmstart;

pub use cluster::{
    Clustering, FeatureSpace, check_labels, cluster, cluster_family, cluster_features, features_of,
    read_labels,
};
pub use dataset::{Dataset, npy_bytes};
pub use error::MomError;
pub use evaluate::{
    BudgetRate, Evaluation, EvaluationOptions, MarginScore, MethodSummary, RunRecord, StartRecord,
    ThresholdScore, TimeBudgetRate, ValidEvaluationOptions, evaluate, gate_threshold_sweep,
    mean_sd, median, method_guesses, routed_threshold_sweep, run_method, summarise,
    summarise_records, test_starts,
};
pub use family::{Family, Features, ProblemFamily};
pub use generate::{
    GenerationParams, MAX_THREADS, NoProgress, Progress, ValidGenerationParams, generate,
};
pub use outcome_gate::{
    OutcomeGate, OutcomeGateParams, Predictor, PredictorOutcome, ROUTED_MAX_TRIES, RankedPredictor,
};
pub use registry::{FamilyBuilder, FamilyEntry, Registry};
pub use shard::{
    CheckpointOptions, RunParams, Shard, ShardHeader, ShardSpec, generate_shard,
    generate_shard_resumable, merge, merge_files,
};
pub use solve::{GuessFile, SolveReport, SolveRequest, prepare, solve, with_bounds};
pub use warmstart::{
    Guess, MIN_EXPERT_VALIDATION_SAMPLES, Method, OutOfRange, RankedGuess, TrajectoryRegressor,
    WarmStartModel, WarmStartParams, small_classes,
};

/// Fraction of items whose label agrees with `truth` (0/1) under the best label permutation (for two labels);
/// for other label counts, the purity (each cluster counted as its majority class).
///
/// ```
/// use memory_of_motion::label_agreement;
/// assert_eq!(label_agreement(&[0, 0, 1, 1], &[1, 1, 0, 0]), 1.0);
/// assert_eq!(label_agreement(&[0, 1, 2, 2], &[0, 0, 1, 0]), 0.75);
/// ```
pub fn label_agreement(labels: &[usize], truth: &[usize]) -> f64 {
    let n = labels.len().max(1) as f64;
    let k = labels.iter().copied().max().map_or(0, |m| m + 1);
    if k == 2 {
        let same = labels.iter().zip(truth).filter(|(a, b)| a == b).count() as f64;
        return (same / n).max(1.0 - same / n);
    }
    let mut correct = 0;
    for c in 0..k {
        let ones = labels
            .iter()
            .zip(truth)
            .filter(|(l, t)| **l == c && **t == 1)
            .count();
        let all = labels.iter().filter(|l| **l == c).count();
        correct += ones.max(all - ones);
    }
    correct as f64 / n
}
