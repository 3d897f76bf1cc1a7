//! Dataset generation: many solves of one problem family from sampled start states, in parallel,
//! deterministic for a seed.
//!
//! Start states are drawn first, in order, from the seed's main stream; each start then gets its own random
//! stream (ChaCha8 stream `1 + start index`), so the result does not depend on the number of threads or on
//! scheduling, or on the sharding of the run ([`crate::shard`]).

use boxfddp::{DdpSolver, DdpVariant, SolverParams};
use ocp_core::{NoObserver, Solution, Solver};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::{Dataset, MomError, ProblemFamily, ShardSpec};

/// Sizes and limits of a generation run.
///
/// Default: 100 starts, 1 solution per start within 100 attempts, 1000 iterations, seed 0, 1 thread.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GenerationParams {
    /// Start states to sample.
    pub n_starts: usize,
    /// Accepted solutions wanted per start.
    pub solutions_per_start: usize,
    /// Attempts per start before giving up on it.
    pub max_attempts_per_start: usize,
    /// Solver iteration limit.
    pub max_iter: usize,
    /// The seed.
    pub seed: u64,
    /// Worker threads (a local pool).
    pub threads: usize,
}

impl Default for GenerationParams {
    fn default() -> Self {
        Self {
            n_starts: 100,
            solutions_per_start: 1,
            max_attempts_per_start: 100,
            max_iter: 1000,
            seed: 0,
            threads: 1,
        }
    }
}

impl GenerationParams {
    /// Checks the sizes into [`ValidGenerationParams`] ([`generate`] checks its parameters so).
    ///
    /// # Errors
    /// [`MomError::InvalidParam`] for zero starts, solutions per start, attempts, iterations or threads,
    /// more than `u32::MAX` starts or more than [`MAX_THREADS`] threads.
    pub fn check(&self) -> Result<ValidGenerationParams, MomError> {
        for (name, v) in [
            ("n_starts", self.n_starts),
            ("solutions_per_start", self.solutions_per_start),
            ("max_attempts_per_start", self.max_attempts_per_start),
            ("max_iter", self.max_iter),
            ("threads", self.threads),
        ] {
            if v == 0 {
                return Err(MomError::InvalidParam {
                    name,
                    reason: "must be at least 1".into(),
                });
            }
        }
        if self.n_starts > u32::MAX as usize {
            return Err(MomError::InvalidParam {
                name: "n_starts",
                reason: format!(
                    "{} is more than the {} starts a dataset's start indices (u32) can number",
                    self.n_starts,
                    u32::MAX
                ),
            });
        }
        if self.threads > MAX_THREADS {
            return Err(MomError::InvalidParam {
                name: "threads",
                reason: format!("{} is more than the maximum of {MAX_THREADS}", self.threads),
            });
        }
        Ok(ValidGenerationParams(self.clone()))
    }
}

/// [`GenerationParams`] that passed [`GenerationParams::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidGenerationParams(GenerationParams);

impl std::ops::Deref for ValidGenerationParams {
    type Target = GenerationParams;
    fn deref(&self) -> &GenerationParams {
        &self.0
    }
}

/// Receives the progress of a long computation over items (dataset generation over starts, the evaluation
/// over test starts), from its worker threads: the same shape as the solver's [`ocp_core::Observer`]
/// (`observe_init`, `observe`, `observe_final`), by shared reference because workers call it concurrently.
pub trait Progress: Sync {
    /// Called once before the work, with the number of items.
    fn observe_init(&self, total: usize) {
        let _ = total;
    }
    /// Called after each item is finished, with how many are done.
    fn observe(&self, done: usize, total: usize);
    /// Called once when every item is done.
    fn observe_final(&self, total: usize) {
        let _ = total;
    }
}

/// Reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn observe(&self, _done: usize, _total: usize) {}
}

pub(crate) struct StartResult {
    pub(crate) x0: Vec<f64>,
    pub(crate) solutions: Vec<Solution>,
    pub(crate) attempts: usize,
}

/// Solves one start with its own random stream (ChaCha8 stream `1 + index` of the seed).
pub(crate) fn solve_start(
    family: &dyn ProblemFamily,
    params: &GenerationParams,
    index: usize,
    x0: Vec<f64>,
) -> Result<StartResult, MomError> {
    let problem = family.problem(&x0)?;
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    rng.set_stream(1 + index as u64);
    // Datasets are generated with Crocoddyl 3.2.1's solver, as the paper's were and as every dataset
    // of this project has been (a generation reproduces earlier files bit for bit); the project's
    // default parameters serve warm-started solves (evaluation, `mom solve`). A family whose
    // formulation prescribes its solver (the authors' maze: EXOTica's settings) gets those.
    let mut sp = family
        .solver_params()
        .unwrap_or_else(|| SolverParams::crocoddyl(DdpVariant::BoxFddp));
    sp.max_iter = params.max_iter;
    let mut solver = DdpSolver::new(sp.check()?);
    let mut solutions = Vec::new();
    let mut attempts = 0;
    while solutions.len() < params.solutions_per_start && attempts < params.max_attempts_per_start {
        attempts += 1;
        let Some(guess) = family.initial_guess(&problem, &mut rng)? else {
            continue;
        };
        let s = solver.solve(&problem, &guess, &mut NoObserver)?;
        if family.accept(&problem, &s) {
            solutions.push(s);
        }
    }
    Ok(StartResult {
        x0,
        solutions,
        attempts,
    })
}

/// The most worker threads [`generate`] starts.
pub const MAX_THREADS: usize = 256;

/// Generates a dataset: the whole run as one shard ([`crate::generate_shard`] of [`ShardSpec::whole`]),
/// merged ([`crate::merge`]), so that the merge of any sharding of the run is this dataset, byte for byte.
///
/// # Errors
/// [`MomError::InvalidParam`] for zero sizes, iterations or threads, or more than [`MAX_THREADS`] threads;
/// errors of the family or the solver.
pub fn generate(
    family: &dyn ProblemFamily,
    params: &GenerationParams,
    progress: &dyn Progress,
) -> Result<Dataset, MomError> {
    let shard = crate::shard::generate_shard(family, params, ShardSpec::whole(), progress)?;
    crate::shard::merge(vec![("<generate>".into(), shard)])
}
