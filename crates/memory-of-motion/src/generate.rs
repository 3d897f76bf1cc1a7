//! Dataset generation: many solves of one problem family from sampled start states, in parallel,
//! deterministic for a seed.
//!
//! Start states are drawn first, in order, from the seed's main stream; each start then gets its own random
//! stream (ChaCha8 stream `1 + start index`), so the result does not depend on the number of threads or on
//! scheduling. Workers keep one solver each (its workspace is reused).

use std::sync::atomic::{AtomicUsize, Ordering};

use boxfddp::{BoxFddp, SolverParams, Variant};
use ocp_core::{NoObserver, Solution, Solver};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::{Dataset, MomError, ProblemFamily};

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
    /// [`MomError::InvalidParam`] for zero starts, solutions per start, attempts, iterations or threads.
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

struct StartResult {
    x0: Vec<f64>,
    solutions: Vec<Solution>,
    attempts: usize,
}

fn solve_start(
    family: &dyn ProblemFamily,
    params: &GenerationParams,
    index: usize,
    x0: Vec<f64>,
) -> Result<StartResult, MomError> {
    let problem = family.problem(&x0)?;
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    rng.set_stream(1 + index as u64);
    let mut sp = SolverParams::new(Variant::BoxFddp);
    sp.max_iter = params.max_iter;
    let mut solver = BoxFddp::new(sp.check()?);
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

/// Generates a dataset.
///
/// # Errors
/// [`MomError::InvalidParam`] for zero sizes, iterations or threads, or more than [`MAX_THREADS`] threads;
/// errors of the family or the solver.
pub fn generate(
    family: &dyn ProblemFamily,
    params: &GenerationParams,
    progress: &dyn Progress,
) -> Result<Dataset, MomError> {
    let valid = params.check()?;
    let params: &GenerationParams = &valid;
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let starts: Vec<Vec<f64>> = (0..params.n_starts)
        .map(|_| family.sample_start(&mut rng))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(params.threads)
        .build()
        .map_err(|e| MomError::ThreadPool {
            threads: params.threads,
            message: e.to_string(),
        })?;
    let done = AtomicUsize::new(0);
    let total = starts.len();
    progress.observe_init(total);
    let results: Vec<Result<StartResult, MomError>> = pool.install(|| {
        starts
            .into_par_iter()
            .enumerate()
            .map(|(i, x0)| {
                let r = solve_start(family, params, i, x0);
                progress.observe(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                r
            })
            .collect()
    });
    progress.observe_final(total);
    let probe =
        family.problem(&family.sample_start(&mut ChaCha8Rng::seed_from_u64(params.seed)))?;
    let (nx, nu, horizon) = (probe.nx(), probe.nu(), probe.horizon());
    let mut ds = Dataset {
        family: family.name().to_owned(),
        family_settings: family.settings()?,
        description: family.description(),
        seed: params.seed,
        nx,
        nu,
        horizon,
        x0s: Vec::new(),
        states: Vec::new(),
        controls: Vec::new(),
        costs: Vec::new(),
        iterations: Vec::new(),
        start_index: Vec::new(),
        n_starts: params.n_starts,
        n_attempts: 0,
        clustering: None,
    };
    for (i, r) in results.into_iter().enumerate() {
        let r = r?;
        ds.n_attempts += r.attempts;
        for s in r.solutions {
            ds.x0s.extend_from_slice(&r.x0);
            for x in &s.trajectory.xs {
                ds.states.extend_from_slice(x.as_slice());
            }
            for u in &s.trajectory.us {
                ds.controls.extend_from_slice(u.as_slice());
            }
            ds.costs.push(s.cost);
            ds.iterations.push(s.iterations as u32);
            ds.start_index.push(i as u32);
        }
    }
    ds.check()?;
    Ok(ds)
}
