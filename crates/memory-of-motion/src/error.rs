//! The error type of this crate.

use std::path::PathBuf;

use crate::Method;

/// Errors of the memory-of-motion pipeline.
///
/// The errors of the crates it wraps keep their type (and so their chain): match on
/// [`MomError::Cluster`], [`MomError::Model`], ... to act on them.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MomError {
    /// A system could not be built.
    #[error(transparent)]
    Dynamics(#[from] dynamics::DynamicsError),
    /// A problem, bound or guess is invalid.
    #[error(transparent)]
    Ocp(#[from] ocp_core::OcpError),
    /// The solver refused its input.
    #[error(transparent)]
    Solver(#[from] boxfddp::BoxFddpError),
    /// The clustering failed (bad options, memory cap, persistent homology).
    #[error(transparent)]
    Cluster(#[from] homology_cluster::HomologyClusterError),
    /// Trajectories could not be read as such (shapes, non-finite values).
    #[error(transparent)]
    Distance(#[from] traj_distance::TrajDistanceError),
    /// Training, prediction or a model file failed.
    #[error(transparent)]
    Model(#[from] moe::MoeError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A file is not what it should be (bad JSON, wrong shape, another format or version).
    #[error("{path}: {message}")]
    BadFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// No family of this name is registered.
    #[error("unknown problem family `{name}` (known: {known})")]
    UnknownFamily {
        /// The name asked for.
        name: String,
        /// The registered names, comma-separated.
        known: String,
    },
    /// A family's settings are invalid or do not decode.
    #[error("invalid settings of the `{family}` family: {message}")]
    BadSettings {
        /// The family.
        family: String,
        /// What is wrong.
        message: String,
    },
    /// Data of one family given where another's is expected.
    #[error("expected `{expected}` data, got `{got}`")]
    FamilyMismatch {
        /// The family expected.
        expected: String,
        /// The family found.
        got: String,
    },
    /// A start state of the wrong dimension.
    #[error("x0 has {got} entries but {family} has {expected} states")]
    StartDimension {
        /// The family.
        family: String,
        /// Its state dimension.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A start position inside an obstacle.
    #[error("the start {position:?} is inside an obstacle")]
    StartInCollision {
        /// The position.
        position: [f64; 3],
    },
    /// The planner found no path.
    #[error("planning from {start:?}: {message}")]
    Planning {
        /// The start position.
        start: [f64; 3],
        /// The planner's message.
        message: String,
    },
    /// The joint-space planner ([`crate::joint_rrt`]) found no path.
    #[error("joint-space planning: {0}")]
    JointPlanning(crate::rrt_connect::PlanFailure),
    /// An array's length does not match the dimensions.
    #[error("{what} has {got} values, expected {expected}")]
    ShapeMismatch {
        /// The array.
        what: &'static str,
        /// The length the dimensions imply.
        expected: usize,
        /// The length found.
        got: usize,
    },
    /// Not one label per solution.
    #[error("{labels} labels for {solutions} solutions")]
    LabelCount {
        /// Labels given.
        labels: usize,
        /// Solutions in the dataset.
        solutions: usize,
    },
    /// Labels that do not number classes `0..k` (a gap, or a label beyond the solutions).
    #[error("bad labels: {message}")]
    BadLabels {
        /// What is wrong.
        message: String,
    },
    /// A dataset without a clustering given where labels are needed.
    #[error(
        "the dataset is not clustered: run `mom cluster` on it (or give labels) before training"
    )]
    NotClustered,
    /// Too few solutions for a step.
    #[error("{what} needs at least {needed} solutions, got {got}")]
    TooFewSolutions {
        /// The step.
        what: &'static str,
        /// The minimum.
        needed: usize,
        /// What there is.
        got: usize,
    },
    /// A parameter out of its range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParam {
        /// The parameter.
        name: &'static str,
        /// Why.
        reason: String,
    },
    /// The local thread pool could not be started.
    #[error("cannot start {threads} threads: {message}")]
    ThreadPool {
        /// Threads asked for.
        threads: usize,
        /// The cause.
        message: String,
    },
    /// An unknown warm-start method name.
    #[error(
        "unknown method `{name}` (known: cold, mlp, knn, moe, moe-cost-ranked, moe-best-of-K with K >= 1, moe-gated-P with 1 <= P <= 100, moe-fallback)"
    )]
    UnknownMethod {
        /// The name given.
        name: String,
    },
    /// A method that needs the problem (cost-ranked, best-of-k) asked for a guess from `x0` alone.
    #[error("method `{method}` needs the problem: use `method_guesses`")]
    NeedsProblem {
        /// The method.
        method: Method,
    },
    /// A method that needs an outcome gate asked of a model without one.
    #[error(
        "method `{method}` needs a model with an outcome gate (fit one with `OutcomeGate::fit` and attach it with `WarmStartModel::with_outcome_gate`)"
    )]
    NoOutcomeGate {
        /// The method.
        method: Method,
    },
    /// A method produced no guess (a mixture without experts).
    #[error("method `{method}` produced no guess")]
    NoGuess {
        /// The method.
        method: Method,
    },
    /// A shard given as `I/N` (or built from numbers) that is not one.
    #[error("shard `{given}`: {reason} (expected I/N with 0 <= I < N, e.g. 2/8)")]
    BadShardSpec {
        /// What was given.
        given: String,
        /// Why it is refused.
        reason: String,
    },
    /// An environment variable (a SLURM job array's) with a value that cannot be used.
    #[error("{variable}={value}: {reason}")]
    BadEnvironment {
        /// The variable.
        variable: &'static str,
        /// Its value.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// A shard that cannot be merged with the others.
    #[error("{path}: cannot merge: {reason}")]
    ShardMerge {
        /// The shard's file (or label).
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// Shards of the run that were not given to the merge.
    #[error("cannot merge: {} of the run's {count} shards missing: {}", missing.len(), list_shards(missing, *count))]
    ShardsMissing {
        /// The run's shard count.
        count: usize,
        /// The indices of the missing shards.
        missing: Vec<usize>,
    },
    /// A checkpoint of another run where this run would resume from (it is left untouched).
    #[error(
        "{path}: a checkpoint of another run, not resumed and not overwritten: {reason}; remove it, or checkpoint elsewhere, to start afresh"
    )]
    CheckpointMismatch {
        /// The checkpoint.
        path: PathBuf,
        /// How it differs.
        reason: String,
    },
    /// A command-line or API input is invalid.
    #[error("{0}")]
    InvalidInput(String),
}

/// `i/count` for the first 20 indices, then how many more.
fn list_shards(indices: &[usize], count: usize) -> String {
    let mut s: Vec<String> = indices
        .iter()
        .take(20)
        .map(|i| format!("{i}/{count}"))
        .collect();
    if indices.len() > 20 {
        s.push(format!("and {} more", indices.len() - 20));
    }
    s.join(", ")
}
