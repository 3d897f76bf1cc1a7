//! Dataset generation: many solves of one problem family from sampled start states, in parallel,
//! deterministic for a seed.
//!
//! Start states are drawn first, in order, from the seed's main stream; each start then gets its own random
//! stream (ChaCha8 stream `1 + start index`), so the result does not depend on the number of threads or on
//! scheduling. Workers keep one solver each (its workspace is reused).

use std::sync::atomic::{AtomicUsize, Ordering};

use boxfddp::{BoxFddp, SolverParams, Variant};
use ocp_core::{InitialGuess, NoObserver, Problem, Solution, Solver};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::{Dataset, MomError};

/// What a problem family needs to be sampled and solved.
pub trait Scenario: Sync {
    /// Name stored in the dataset (`"paper-cartpole"`, ...).
    fn system(&self) -> String;
    /// A sentence describing the settings.
    fn description(&self) -> String;
    /// Draws a start state.
    fn sample_start(&self, rng: &mut ChaCha8Rng) -> Vec<f64>;
    /// The problem from a start state.
    ///
    /// # Errors
    /// When the start state is unusable.
    fn problem(&self, x0: &[f64]) -> Result<Problem, MomError>;
    /// An initial guess for one attempt; `None` records a rejection (e.g. a planner that found no path).
    ///
    /// # Errors
    /// When the guess cannot be built.
    fn initial_guess(
        &self,
        problem: &Problem,
        rng: &mut ChaCha8Rng,
    ) -> Result<Option<InitialGuess>, MomError>;
    /// Whether a solution is kept.
    fn accept(&self, problem: &Problem, solution: &Solution) -> bool;
}

/// Sizes and limits of a generation run.
#[derive(Debug, Clone, PartialEq)]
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

/// Receives progress: called after each start is finished with `(done, total)`.
pub trait Progress: Sync {
    /// A start is done.
    fn advance(&self, done: usize, total: usize);
}

/// Reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn advance(&self, _done: usize, _total: usize) {}
}

struct StartResult {
    x0: Vec<f64>,
    solutions: Vec<Solution>,
    attempts: usize,
}

fn solve_start(
    scenario: &dyn Scenario,
    params: &GenerationParams,
    index: usize,
    x0: Vec<f64>,
) -> Result<StartResult, MomError> {
    let problem = scenario.problem(&x0)?;
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    rng.set_stream(1 + index as u64);
    let mut sp = SolverParams::new(Variant::BoxFddp);
    sp.max_iter = params.max_iter;
    let mut solver = BoxFddp::new(sp.check()?);
    let mut solutions = Vec::new();
    let mut attempts = 0;
    while solutions.len() < params.solutions_per_start && attempts < params.max_attempts_per_start {
        attempts += 1;
        let Some(guess) = scenario.initial_guess(&problem, &mut rng)? else {
            continue;
        };
        let s = solver.solve(&problem, &guess, &mut NoObserver)?;
        if scenario.accept(&problem, &s) {
            solutions.push(s);
        }
    }
    Ok(StartResult {
        x0,
        solutions,
        attempts,
    })
}

/// Generates a dataset.
///
/// # Errors
/// [`MomError::InvalidInput`] for zero sizes or threads; errors of the scenario or the solver.
pub fn generate(
    scenario: &dyn Scenario,
    params: &GenerationParams,
    progress: &dyn Progress,
) -> Result<Dataset, MomError> {
    if params.n_starts == 0 || params.solutions_per_start == 0 || params.max_attempts_per_start == 0
    {
        return Err(MomError::InvalidInput(
            "starts, solutions per start and attempts must be at least 1".into(),
        ));
    }
    if params.threads == 0 {
        return Err(MomError::InvalidInput("threads must be at least 1".into()));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let starts: Vec<Vec<f64>> = (0..params.n_starts)
        .map(|_| scenario.sample_start(&mut rng))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(params.threads)
        .build()
        .map_err(|e| {
            MomError::InvalidInput(format!("cannot start {} threads: {e}", params.threads))
        })?;
    let done = AtomicUsize::new(0);
    let total = starts.len();
    let results: Vec<Result<StartResult, MomError>> = pool.install(|| {
        starts
            .into_par_iter()
            .enumerate()
            .map(|(i, x0)| {
                let r = solve_start(scenario, params, i, x0);
                progress.advance(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                r
            })
            .collect()
    });
    let probe =
        scenario.problem(&scenario.sample_start(&mut ChaCha8Rng::seed_from_u64(params.seed)))?;
    let (nx, nu, horizon) = (probe.nx(), probe.nu(), probe.horizon());
    let mut ds = Dataset {
        system: scenario.system(),
        description: scenario.description(),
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
