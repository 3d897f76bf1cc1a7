//! The warm-start evaluation: solve test problems of a family from each method's guess and compare.
//!
//! [`evaluate`] solves every start from every [`Method`]'s guess with BoxFDDP (a local rayon pool, one
//! solver workspace per worker) and returns an [`Evaluation`]: per-start records, and per method the success
//! rates under the family's two rules ([`ProblemFamily::success`], [`ProblemFamily::accept`]), iteration, time
//! and cost statistics over the successful solves, success within iteration budgets, and how often the
//! method found the best known mode (the lowest final cost any method reached from that start, within a
//! tolerance). Everything but the measured seconds is deterministic.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use boxfddp::{DdpSolver, DdpVariant, SolverParams};
use ocp_core::{InitialGuess, IterationInfo, Observer, Problem, Solution, Solver};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use crate::{Guess, Method, MomError, Predictor, ProblemFamily, Progress, WarmStartModel};

/// Settings of [`evaluate`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvaluationOptions {
    /// The methods compared (default: [`Method::BENCHMARK`]).
    pub methods: Vec<Method>,
    /// Solver iteration limit (default 1000).
    pub max_iter: usize,
    /// Worker threads of the local pool (default 1).
    pub threads: usize,
    /// Iteration budgets of the success-within-budget profile (default 10, 20, 30, 50, 100, 200, 500, 1000).
    pub budgets: Vec<usize>,
    /// A solve finds the best mode when its final cost is at most this factor times the lowest final cost any
    /// method reached from that start (default 1.01).
    pub best_mode_tolerance: f64,
    /// Keep each solve's cost-against-time trace (default true; needed for cost-against-time plots).
    pub record_traces: bool,
    /// Wall-clock budgets (seconds, prediction included) of the success-within-time profile (default 5,
    /// 10, 20 and 50 ms).
    pub time_budgets_s: Vec<f64>,
    /// The BoxFDDP settings every solve uses (default: the project's, `SolverParams::new(DdpSolver)`);
    /// `max_iter` is replaced by [`EvaluationOptions::max_iter`].
    #[serde(serialize_with = "solver_settings")]
    pub solver: SolverParams,
}

/// The solver settings in a report: their debug form.
fn solver_settings<S: serde::Serializer>(p: &SolverParams, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&format!("{p:?}"))
}

impl Default for EvaluationOptions {
    fn default() -> Self {
        Self {
            methods: Method::BENCHMARK.to_vec(),
            max_iter: 1000,
            threads: 1,
            budgets: vec![10, 20, 30, 50, 100, 200, 500, 1000],
            best_mode_tolerance: 1.01,
            record_traces: true,
            time_budgets_s: vec![0.005, 0.01, 0.02, 0.05],
            solver: SolverParams::new(DdpVariant::BoxFddp),
        }
    }
}

impl EvaluationOptions {
    /// Checks the settings into [`ValidEvaluationOptions`] ([`evaluate`] checks its options so).
    ///
    /// # Errors
    /// [`MomError::InvalidParam`] naming the setting.
    pub fn check(&self) -> Result<ValidEvaluationOptions, MomError> {
        let bad = |name: &'static str, reason: &str| {
            Err(MomError::InvalidParam {
                name,
                reason: reason.into(),
            })
        };
        if self.methods.is_empty() {
            return bad("methods", "at least one method is needed");
        }
        if self.max_iter == 0 {
            return bad("max_iter", "must be at least 1");
        }
        if self.threads == 0 {
            return bad("threads", "must be at least 1");
        }
        if !(self.best_mode_tolerance.is_finite() && self.best_mode_tolerance >= 1.0) {
            return bad("best_mode_tolerance", "must be finite and >= 1");
        }
        if self
            .time_budgets_s
            .iter()
            .any(|b| !(b.is_finite() && *b > 0.0))
        {
            return bad("time_budgets_s", "budgets must be positive and finite");
        }
        if !self.solver.variant.is_box() {
            return bad(
                "solver",
                "the evaluation solves with bounds: a box variant is needed",
            );
        }
        let mut sp = self.solver.clone();
        sp.max_iter = self.max_iter;
        if let Err(e) = sp.check() {
            return bad("solver", &e.to_string());
        }
        Ok(ValidEvaluationOptions(self.clone()))
    }
}

/// [`EvaluationOptions`] that passed [`EvaluationOptions::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidEvaluationOptions(EvaluationOptions);

impl std::ops::Deref for ValidEvaluationOptions {
    type Target = EvaluationOptions;
    fn deref(&self) -> &EvaluationOptions {
        &self.0
    }
}

/// One solve of one method from one start.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunRecord {
    /// The family's success rule ([`ProblemFamily::success`]).
    pub success: bool,
    /// The family's strict rule ([`ProblemFamily::accept`]).
    pub strict: bool,
    /// The solver's stopping criterion was met.
    pub converged: bool,
    /// Solver iterations.
    pub iterations: usize,
    /// Final cost.
    pub cost: f64,
    /// Wall-clock seconds, the guesses' prediction included (for best-of-k: the sum over the tried
    /// experts, the time one core needs; for cost-ranked: with the ranking).
    pub seconds: f64,
    /// Of which the prediction of the guesses (and the ranking of cost-ranked).
    pub prediction_seconds: f64,
    /// Cost of the guess itself.
    pub initial_cost: f64,
    /// Solves made (more than one for best-of-k, a hesitating gate, a fallback).
    pub solves: usize,
    /// Iterations of all those solves.
    pub total_iterations: usize,
    /// `(seconds since the solve began, cost)` after every iteration (empty unless recorded).
    #[serde(skip)]
    pub trace: Vec<(f64, f64)>,
    /// The (kept) solve stopped at the iteration limit.
    pub at_limit: bool,
    /// Whether a knot of the (kept) solution collides ([`ProblemFamily::in_collision`]; `None` without
    /// obstacles).
    pub in_collision: Option<bool>,
}

/// All methods from one start.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StartRecord {
    /// The start state.
    pub x0: Vec<f64>,
    /// One run per method, in [`Evaluation::methods`] order.
    pub runs: Vec<RunRecord>,
}

/// Success within a wall-clock budget.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeBudgetRate {
    /// The budget (seconds, prediction included).
    pub seconds: f64,
    /// Fraction of the starts solved (success rule) within it.
    pub rate: f64,
}

/// Success within an iteration budget.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BudgetRate {
    /// The budget.
    pub iterations: usize,
    /// Fraction of the starts solved (success rule) within it.
    pub rate: f64,
}

/// One method's statistics (iterations, seconds and final costs over its successful solves).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodSummary {
    /// Fraction of starts meeting the success rule.
    pub success_rate: f64,
    /// Fraction meeting the strict rule.
    pub strict_success_rate: f64,
    /// Fraction of converged solves.
    pub converged_rate: f64,
    /// Mean iterations.
    pub iterations_mean: f64,
    /// Standard deviation of the iterations.
    pub iterations_sd: f64,
    /// Median iterations.
    pub iterations_median: f64,
    /// Mean seconds.
    pub seconds_mean: f64,
    /// Standard deviation of the seconds.
    pub seconds_sd: f64,
    /// Median seconds.
    pub seconds_median: f64,
    /// Mean final cost.
    pub final_cost_mean: f64,
    /// Standard deviation of the final cost.
    pub final_cost_sd: f64,
    /// Median final cost.
    pub final_cost_median: f64,
    /// Median cost of the guesses (all starts).
    pub initial_cost_median: f64,
    /// Mean solves per start (all starts).
    pub solves_mean: f64,
    /// Mean iterations of all solves per start (all starts): the deterministic cost of the method.
    pub total_iterations_mean: f64,
    /// Mean wall-clock seconds per start (all starts, every solve made, prediction included): the measured
    /// cost of the method.
    pub seconds_per_start_mean: f64,
    /// Fraction of starts where the method reached the best known mode.
    pub best_mode_rate: f64,
    /// Success within each budget.
    pub success_within_budget: Vec<BudgetRate>,
    /// Success within each wall-clock budget (prediction included).
    pub success_within_time: Vec<TimeBudgetRate>,
    /// Solves that stopped at the iteration limit.
    pub at_iteration_limit: usize,
    /// Mean seconds of the guesses' prediction (all starts).
    pub prediction_seconds_mean: f64,
}

/// What [`evaluate`] found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// The family.
    pub family: String,
    /// The success rule and the strict rule, in words.
    pub success_rule: String,
    /// The strict rule in words.
    pub strict_rule: String,
    /// The methods, in the order of every record.
    pub methods: Vec<Method>,
    /// The settings.
    pub options: EvaluationOptions,
    /// Every start and its runs.
    pub starts: Vec<StartRecord>,
    /// Per method, in [`Evaluation::methods`] order.
    pub summaries: Vec<MethodSummary>,
    /// The lowest final cost any method reached from each start.
    pub best_known_cost: Vec<f64>,
    /// Indices of the starts no method solved.
    pub unsolved: Vec<usize>,
    /// Wall-clock seconds of the whole evaluation.
    pub seconds: f64,
}

impl Evaluation {
    /// The summary of `method`, if it was evaluated.
    pub fn summary(&self, method: Method) -> Option<&MethodSummary> {
        let j = self.methods.iter().position(|m| *m == method)?;
        self.summaries.get(j)
    }

    /// The runs of method number `j` (in [`Evaluation::methods`] order), one per start.
    pub fn runs_of(&self, j: usize) -> impl Iterator<Item = &RunRecord> {
        self.starts.iter().filter_map(move |s| s.runs.get(j))
    }
}

/// `n` test starts of `family` from `seed` (their own stream of the seed, apart from any generation's).
pub fn test_starts(family: &dyn ProblemFamily, n: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(u64::MAX);
    (0..n).map(|_| family.sample_start(&mut rng)).collect()
}

/// The guesses `method` solves from for `problem` (one, or `K` for best-of-`K`).
///
/// # Errors
/// The model's prediction errors; [`MomError::Ocp`] when a cost cannot be evaluated.
pub fn method_guesses(
    model: &WarmStartModel,
    method: Method,
    problem: &Problem,
    x0: &[f64],
) -> Result<Vec<Guess>, MomError> {
    Ok(match method {
        Method::MoeBestOf(k) => model
            .predict_ranked(x0, k)?
            .into_iter()
            .map(|g| (g.xs, g.us))
            .collect(),
        Method::MoeGated(p) => {
            let ranked = model.predict_ranked(x0, 2)?;
            let hesitant = ranked
                .first()
                .is_some_and(|g| g.probability < f64::from(p) / 100.0);
            ranked
                .into_iter()
                .take(if hesitant { 2 } else { 1 })
                .map(|g| (g.xs, g.us))
                .collect()
        }
        Method::MoeRouted(_) | Method::MoeFallback => sequential_order(model, method, x0)?
            .unwrap_or_default()
            .into_iter()
            .map(|p| model.predictor_guess(p, x0))
            .collect::<Result<_, _>>()?,
        Method::MoeCostRanked => {
            let mut best: Option<(f64, Guess)> = None;
            for g in model.predict_ranked(x0, model.moe.n_clusters())? {
                let c = problem.cost(&g.xs, &g.us)?;
                if best.as_ref().is_none_or(|(bc, _)| c < *bc) {
                    best = Some((c, (g.xs, g.us)));
                }
            }
            best.map(|(_, g)| g).into_iter().collect()
        }
        direct => vec![model.predict(direct, x0)?],
    })
}

/// The predictors a method that solves in turn until a success tries, in order (`None` for the other
/// methods): the fallback's experts by gate probability, the MLP, the KNN; the routed method's
/// ([`Method::MoeRouted`]).
fn sequential_order(
    model: &WarmStartModel,
    method: Method,
    x0: &[f64],
) -> Result<Option<Vec<Predictor>>, MomError> {
    Ok(match method {
        Method::MoeRouted(m) => Some(crate::outcome_gate::routed_predictors(model, m, x0)?),
        Method::MoeFallback => {
            let p = model.moe.gate().predict_proba(x0)?;
            let mut order: Vec<usize> = (0..p.len()).collect();
            // As `MixtureOfExperts::predict_ranked`: ties to the lower class.
            order.sort_by(|&a, &b| p[b].total_cmp(&p[a]).then(a.cmp(&b)));
            Some(
                order
                    .into_iter()
                    .map(Predictor::Expert)
                    .chain([Predictor::Mlp, Predictor::Knn])
                    .collect(),
            )
        }
        _ => None,
    })
}

/// Records the cost after every iteration with its wall-clock time since the solve began.
struct Timed {
    start: Instant,
    record: bool,
    trace: Vec<(f64, f64)>,
}

impl Observer for Timed {
    fn observe(&mut self, info: &IterationInfo) {
        if self.record {
            self.trace
                .push((self.start.elapsed().as_secs_f64(), info.cost));
        }
    }
}

pub(crate) fn solve_from(
    solver: &mut DdpSolver,
    family: &dyn ProblemFamily,
    problem: &Problem,
    (xs, us): Guess,
    record: bool,
) -> Result<(RunRecord, Solution), MomError> {
    let initial_cost = problem.cost(&xs, &us)?;
    let guess = InitialGuess::from_states_controls(problem, xs, us, false)?;
    let mut obs = Timed {
        start: Instant::now(),
        record,
        trace: Vec::new(),
    };
    let s = solver.solve(problem, &guess, &mut obs)?;
    let seconds = obs.start.elapsed().as_secs_f64();
    let record = RunRecord {
        success: family.success(problem, &s),
        strict: family.accept(problem, &s),
        converged: s.converged,
        iterations: s.iterations,
        cost: s.cost,
        seconds,
        initial_cost,
        solves: 1,
        total_iterations: s.iterations,
        trace: obs.trace,
        prediction_seconds: 0.0,
        at_limit: s.reason == ocp_core::StopReason::MaxIterations,
        in_collision: family.in_collision(&s),
    };
    Ok((record, s))
}

/// One method from one start: the best (lowest final cost) of its guesses' solves, seconds summed, and that
/// solution.
///
/// # Errors
/// Prediction, cost or solver errors; [`MomError::NoGuess`] when the method has no guess.
pub fn run_method(
    solver: &mut DdpSolver,
    family: &dyn ProblemFamily,
    model: &WarmStartModel,
    method: Method,
    problem: &Problem,
    x0: &[f64],
    record_trace: bool,
) -> Result<(RunRecord, Solution), MomError> {
    let t = Instant::now();
    // The methods that solve in turn predict each guess only when it is needed.
    let mut pending: Box<dyn Iterator<Item = Result<Guess, MomError>>> =
        match sequential_order(model, method, x0)? {
            Some(order) => Box::new(order.into_iter().map(move |p| model.predictor_guess(p, x0))),
            None => Box::new(
                method_guesses(model, method, problem, x0)?
                    .into_iter()
                    .map(Ok),
            ),
        };
    let sequential = matches!(method, Method::MoeFallback | Method::MoeRouted(_));
    let mut prediction = t.elapsed().as_secs_f64();
    let mut best: Option<(RunRecord, Solution)> = None;
    let mut total = 0.0;
    let (mut solves, mut iterations) = (0, 0);
    loop {
        let tp = Instant::now();
        let Some(g) = pending.next().transpose()? else {
            break;
        };
        prediction += tp.elapsed().as_secs_f64();
        let (r, s) = solve_from(solver, family, problem, g, record_trace)?;
        total += r.seconds;
        solves += 1;
        iterations += r.iterations;
        let done = sequential && r.success;
        // Fallback and routed keep the first success; the others the lowest cost.
        if done || best.as_ref().is_none_or(|(b, _)| r.cost < b.cost) {
            best = Some((r, s));
        }
        if done {
            break;
        }
    }
    total += prediction;
    let (mut best, solution) = best.ok_or(MomError::NoGuess { method })?;
    best.seconds = total;
    best.prediction_seconds = prediction;
    best.solves = solves;
    best.total_iterations = iterations;
    Ok((best, solution))
}

/// The local pool and the BoxFDDP parameters of an evaluation.
pub(crate) fn pool_and_solver(
    opts: &ValidEvaluationOptions,
) -> Result<(rayon::ThreadPool, boxfddp::ValidParams), MomError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()
        .map_err(|e| MomError::ThreadPool {
            threads: opts.threads,
            message: e.to_string(),
        })?;
    let mut sp = opts.solver.clone();
    sp.max_iter = opts.max_iter;
    Ok((pool, sp.check()?))
}

/// How one gate threshold does on validation starts ([`gate_threshold_sweep`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThresholdScore {
    /// The threshold `P` of [`Method::MoeGated`] (percent).
    pub threshold: u32,
    /// Fraction of validation starts solved (the family's success rule).
    pub success_rate: f64,
    /// Fraction where the gate hesitated (two experts tried).
    pub hesitation_rate: f64,
    /// Mean solver iterations per start (both solves summed when hesitating): the deterministic cost measure
    /// the choice uses.
    pub iterations_mean: f64,
    /// Mean seconds per start (both solves summed when hesitating; measured, so not reproducible exactly).
    pub seconds_mean: f64,
}

/// The gate's top-two experts solved once per validation start, and every threshold in `thresholds` scored
/// from those solves (exactly what [`Method::MoeGated`] would do with it). The chosen threshold is the one of
/// highest success rate among those whose mean iterations (a deterministic stand-in for time: both solves
/// counted when hesitating) are at most `time_factor` times the top expert's alone (the lowest threshold among
/// equals: fewest extra solves); the lowest threshold when none fits.
///
/// # Errors
/// As [`evaluate`].
pub fn gate_threshold_sweep(
    family: &dyn ProblemFamily,
    model: &WarmStartModel,
    starts: &[Vec<f64>],
    thresholds: &[u32],
    time_factor: f64,
    opts: &EvaluationOptions,
) -> Result<(u32, Vec<ThresholdScore>), MomError> {
    let valid = opts.check()?;
    check_time_factor(time_factor)?;
    if thresholds.is_empty() || thresholds.iter().any(|t| !(1..=100).contains(t)) {
        return Err(MomError::InvalidParam {
            name: "thresholds",
            reason: "at least one, each in 1..=100".into(),
        });
    }
    let (pool, sp) = pool_and_solver(&valid)?;
    // Per start: the top expert's probability and run, and the second expert's run (if any).
    type Pair = (f64, RunRecord, Option<RunRecord>);
    let pairs: Vec<Result<Pair, MomError>> = pool.install(|| {
        starts
            .par_iter()
            .map_init(
                || DdpSolver::new(sp.clone()),
                |solver, x0| {
                    let problem = family.problem(x0)?;
                    let mut ranked = model.predict_ranked(x0, 2)?.into_iter();
                    let first = ranked.next().ok_or(MomError::NoGuess {
                        method: Method::MoeGated(100),
                    })?;
                    let p1 = first.probability;
                    let (r1, _) =
                        solve_from(solver, family, &problem, (first.xs, first.us), false)?;
                    let r2 = ranked
                        .next()
                        .map(|g| solve_from(solver, family, &problem, (g.xs, g.us), false))
                        .transpose()?
                        .map(|(r, _)| r);
                    Ok((p1, r1, r2))
                },
            )
            .collect()
    });
    let pairs: Vec<Pair> = pairs.into_iter().collect::<Result<_, _>>()?;
    let n = pairs.len().max(1) as f64;
    let scores: Vec<ThresholdScore> = thresholds
        .iter()
        .map(|&t| {
            let (mut ok, mut hes, mut secs, mut its) = (0usize, 0usize, 0.0, 0usize);
            for (p1, r1, r2) in &pairs {
                match r2 {
                    Some(r2) if *p1 < f64::from(t) / 100.0 => {
                        hes += 1;
                        let best = if r2.cost < r1.cost { r2 } else { r1 };
                        ok += usize::from(best.success);
                        secs += r1.seconds + r2.seconds;
                        its += r1.iterations + r2.iterations;
                    }
                    _ => {
                        ok += usize::from(r1.success);
                        secs += r1.seconds;
                        its += r1.iterations;
                    }
                }
            }
            ThresholdScore {
                threshold: t,
                success_rate: ok as f64 / n,
                hesitation_rate: hes as f64 / n,
                iterations_mean: its as f64 / n,
                seconds_mean: secs / n,
            }
        })
        .collect();
    let top_only = pairs.iter().map(|(_, r1, _)| r1.iterations).sum::<usize>() as f64 / n;
    let best = choose(
        scores
            .iter()
            .map(|s| (s.threshold, s.success_rate, s.iterations_mean)),
        time_factor * top_only,
    )
    .unwrap_or_else(|| thresholds.iter().copied().min().unwrap_or(1));
    Ok((best, scores))
}

/// How one margin of [`Method::MoeRouted`] does on validation starts ([`routed_threshold_sweep`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MarginScore {
    /// The margin `M` (percentage points of estimated success).
    pub margin: u32,
    /// Fraction of validation starts solved (the family's success rule).
    pub success_rate: f64,
    /// Fraction where the outcome gate hesitated (another predictor within the margin of the first).
    pub hesitation_rate: f64,
    /// Mean solves per start.
    pub solves_mean: f64,
    /// Mean solver iterations per start (every solve made counted): the deterministic cost measure the
    /// choice uses.
    pub iterations_mean: f64,
    /// Mean seconds per start (every solve made counted; measured, so not reproducible exactly).
    pub seconds_mean: f64,
}

/// The margin of [`Method::MoeRouted`] chosen on validation starts: per start the outcome gate's predictors
/// are solved from in its order until one meets the success rule (at most as far as the widest margin of
/// `margins` reaches), and every margin is scored from those solves (exactly what the method would do with
/// it). The chosen margin is the one of highest success rate among those whose mean iterations per start are
/// at most `time_factor` times those of [`Method::Moe`] (the gate's top expert, also solved once per start),
/// the narrowest among equals (fewest solves); the narrowest when none fits. Returns it, every margin's
/// score, and the mean iterations of [`Method::Moe`] on these starts.
///
/// # Errors
/// [`MomError::NoOutcomeGate`] for a model without one; [`MomError::InvalidParam`] for margins outside
/// `0..=100` or none, a `time_factor` below 1; as [`evaluate`].
pub fn routed_threshold_sweep(
    family: &dyn ProblemFamily,
    model: &WarmStartModel,
    starts: &[Vec<f64>],
    margins: &[u32],
    time_factor: f64,
    opts: &EvaluationOptions,
) -> Result<(u32, Vec<MarginScore>, f64), MomError> {
    let valid = opts.check()?;
    let gate = model.outcome_gate.as_ref().ok_or(MomError::NoOutcomeGate {
        method: Method::MoeRouted(0),
    })?;
    check_time_factor(time_factor)?;
    let Some(&widest) = margins.iter().max() else {
        return Err(MomError::InvalidParam {
            name: "margins",
            reason: "at least one is needed".into(),
        });
    };
    if widest > 100 {
        return Err(MomError::InvalidParam {
            name: "margins",
            reason: "each must be in 0..=100".into(),
        });
    }
    let (pool, sp) = pool_and_solver(&valid)?;
    // Per start: the estimated success of each predictor in the gate's order, the runs made in that order
    // (until a success, within the widest margin), and the top expert's iterations.
    type Trial = (Vec<f64>, Vec<RunRecord>, usize);
    let trials: Vec<Result<Trial, MomError>> = pool.install(|| {
        starts
            .par_iter()
            .map_init(
                || DdpSolver::new(sp.clone()),
                |solver, x0| {
                    let problem = family.problem(x0)?;
                    let ranked = gate.rank(x0)?;
                    let estimates: Vec<f64> = ranked.iter().map(|r| r.success).collect();
                    let mut runs = Vec::new();
                    for r in &ranked[..crate::outcome_gate::within_margin(&estimates, widest)] {
                        let guess = model.predictor_guess(r.predictor, x0)?;
                        let (run, _) = solve_from(solver, family, &problem, guess, false)?;
                        let ok = run.success;
                        runs.push(run);
                        if ok {
                            break;
                        }
                    }
                    let moe = model.predict(Method::Moe, x0)?;
                    let reference = solve_from(solver, family, &problem, moe, false)?.0;
                    Ok((estimates, runs, reference.iterations))
                },
            )
            .collect()
    });
    let trials: Vec<Trial> = trials.into_iter().collect::<Result<_, _>>()?;
    let n = trials.len().max(1) as f64;
    let scores: Vec<MarginScore> = margins
        .iter()
        .map(|&m| {
            let (mut ok, mut hes, mut solves, mut its, mut secs) =
                (0usize, 0usize, 0usize, 0usize, 0.0);
            for (estimates, runs, _) in &trials {
                let allowed = crate::outcome_gate::within_margin(estimates, m);
                hes += usize::from(allowed > 1);
                for r in runs.iter().take(allowed) {
                    solves += 1;
                    its += r.iterations;
                    secs += r.seconds;
                    if r.success {
                        ok += 1;
                        break;
                    }
                }
            }
            MarginScore {
                margin: m,
                success_rate: ok as f64 / n,
                hesitation_rate: hes as f64 / n,
                solves_mean: solves as f64 / n,
                iterations_mean: its as f64 / n,
                seconds_mean: secs / n,
            }
        })
        .collect();
    let reference = trials.iter().map(|t| t.2).sum::<usize>() as f64 / n;
    let chosen = choose(
        scores
            .iter()
            .map(|s| (s.margin, s.success_rate, s.iterations_mean)),
        time_factor * reference,
    )
    .unwrap_or_else(|| margins.iter().copied().min().unwrap_or(0));
    Ok((chosen, scores, reference))
}

/// The sweeps' cost limit relative to the reference: finite and at least 1.
fn check_time_factor(time_factor: f64) -> Result<(), MomError> {
    if time_factor.is_finite() && time_factor >= 1.0 {
        Ok(())
    } else {
        Err(MomError::InvalidParam {
            name: "time_factor",
            reason: "must be finite and >= 1".into(),
        })
    }
}

/// The sweeps' choice among `(setting, success rate, mean iterations)`: the highest success among those whose
/// mean iterations are at most `limit`, the smallest setting among equals (fewest extra solves); `None` when
/// none fits.
fn choose(scores: impl Iterator<Item = (u32, f64, f64)>, limit: f64) -> Option<u32> {
    scores
        .filter(|&(_, _, iterations)| iterations <= limit)
        .fold(
            None::<(u32, f64)>,
            |best, (setting, success, _)| match best {
                Some((b, bs)) if bs > success || (bs == success && b <= setting) => Some((b, bs)),
                _ => Some((setting, success)),
            },
        )
        .map(|(setting, _)| setting)
}

/// Mean and (population) standard deviation; NaN for no values.
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64;
    (m, var.sqrt())
}

/// The upper median (the element at `len / 2` once sorted); NaN for no values.
pub fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s.get(s.len() / 2).copied().unwrap_or(f64::NAN)
}

/// The statistics of one method's runs (`best_known[i]` is start `i`'s lowest final cost of any method).
pub fn summarise(
    runs: &[&RunRecord],
    best_known: &[f64],
    opts: &EvaluationOptions,
) -> MethodSummary {
    let n = runs.len().max(1) as f64;
    let ok: Vec<&RunRecord> = runs.iter().copied().filter(|r| r.success).collect();
    let it: Vec<f64> = ok.iter().map(|r| r.iterations as f64).collect();
    let secs: Vec<f64> = ok.iter().map(|r| r.seconds).collect();
    let cost: Vec<f64> = ok.iter().map(|r| r.cost).collect();
    let init: Vec<f64> = runs.iter().map(|r| r.initial_cost).collect();
    let ((im, isd), (sm, ssd), (cm, csd)) = (mean_sd(&it), mean_sd(&secs), mean_sd(&cost));
    MethodSummary {
        success_rate: ok.len() as f64 / n,
        strict_success_rate: runs.iter().filter(|r| r.strict).count() as f64 / n,
        converged_rate: runs.iter().filter(|r| r.converged).count() as f64 / n,
        iterations_mean: im,
        iterations_sd: isd,
        iterations_median: median(&it),
        seconds_mean: sm,
        seconds_sd: ssd,
        seconds_median: median(&secs),
        final_cost_mean: cm,
        final_cost_sd: csd,
        final_cost_median: median(&cost),
        initial_cost_median: median(&init),
        solves_mean: runs.iter().map(|r| r.solves as f64).sum::<f64>() / n,
        total_iterations_mean: runs.iter().map(|r| r.total_iterations as f64).sum::<f64>() / n,
        seconds_per_start_mean: runs.iter().map(|r| r.seconds).sum::<f64>() / n,
        best_mode_rate: runs
            .iter()
            .zip(best_known)
            .filter(|(r, b)| r.cost <= opts.best_mode_tolerance * **b)
            .count() as f64
            / n,
        success_within_budget: opts
            .budgets
            .iter()
            .map(|&k| BudgetRate {
                iterations: k,
                rate: runs
                    .iter()
                    .filter(|r| r.success && r.iterations <= k)
                    .count() as f64
                    / n,
            })
            .collect(),
        success_within_time: opts
            .time_budgets_s
            .iter()
            .map(|&b| TimeBudgetRate {
                seconds: b,
                rate: runs.iter().filter(|r| r.success && r.seconds <= b).count() as f64 / n,
            })
            .collect(),
        at_iteration_limit: runs.iter().filter(|r| r.at_limit).count(),
        prediction_seconds_mean: runs.iter().map(|r| r.prediction_seconds).sum::<f64>() / n,
    }
}

/// Solves every start of `starts` from every method's guess and compares the methods.
///
/// `progress` is told after each start (`done`, `total`).
///
/// # Errors
/// [`MomError::InvalidParam`] for bad options; a start the family refuses; prediction or solver errors.
pub fn evaluate(
    family: &dyn ProblemFamily,
    model: &WarmStartModel,
    starts: &[Vec<f64>],
    opts: &EvaluationOptions,
    progress: &dyn Progress,
) -> Result<Evaluation, MomError> {
    let valid = opts.check()?;
    let opts: &EvaluationOptions = &valid;
    if model.family != family.name() {
        return Err(MomError::FamilyMismatch {
            expected: family.name().to_owned(),
            got: model.family.clone(),
        });
    }
    let (pool, sp) = pool_and_solver(&valid)?;
    let t = Instant::now();
    let done = AtomicUsize::new(0);
    let total = starts.len();
    progress.observe_init(total);
    let results: Vec<Result<StartRecord, MomError>> = pool.install(|| {
        starts
            .par_iter()
            .map_init(
                || DdpSolver::new(sp.clone()),
                |solver, x0| {
                    let problem = family.problem(x0)?;
                    let runs = opts
                        .methods
                        .iter()
                        .map(|&m| {
                            run_method(solver, family, model, m, &problem, x0, opts.record_traces)
                                .map(|(r, _)| r)
                        })
                        .collect::<Result<Vec<_>, _>>()?;
                    progress.observe(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                    Ok(StartRecord {
                        x0: x0.clone(),
                        runs,
                    })
                },
            )
            .collect()
    });
    progress.observe_final(total);
    let records: Vec<StartRecord> = results.into_iter().collect::<Result<_, _>>()?;
    let seconds = t.elapsed().as_secs_f64();
    Ok(summarise_records(family, records, opts, seconds))
}

/// Builds an [`Evaluation`] from per-start records (as [`evaluate`] does).
pub fn summarise_records(
    family: &dyn ProblemFamily,
    records: Vec<StartRecord>,
    opts: &EvaluationOptions,
    seconds: f64,
) -> Evaluation {
    let best_known: Vec<f64> = records
        .iter()
        .map(|r| r.runs.iter().map(|m| m.cost).fold(f64::INFINITY, f64::min))
        .collect();
    let summaries = (0..opts.methods.len())
        .map(|j| {
            let runs: Vec<&RunRecord> = records.iter().filter_map(|r| r.runs.get(j)).collect();
            summarise(&runs, &best_known, opts)
        })
        .collect();
    let unsolved = (0..records.len())
        .filter(|&i| records[i].runs.iter().all(|r| !r.success))
        .collect();
    let (success_rule, strict_rule) = family.success_rules();
    Evaluation {
        family: family.name().to_owned(),
        success_rule,
        strict_rule,
        methods: opts.methods.clone(),
        options: opts.clone(),
        starts: records,
        summaries,
        best_known_cost: best_known,
        unsolved,
        seconds,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(success: bool, iterations: usize, cost: f64) -> RunRecord {
        RunRecord {
            success,
            strict: success && cost < 10.0,
            converged: success,
            iterations,
            cost,
            seconds: iterations as f64 * 1e-3,
            initial_cost: 2.0 * cost,
            solves: 1,
            total_iterations: iterations,
            trace: Vec::new(),
            prediction_seconds: 0.0,
            at_limit: iterations >= 1000,
            in_collision: None,
        }
    }

    #[test]
    fn statistics_are_over_successful_solves() {
        let opts = EvaluationOptions {
            budgets: vec![10, 30],
            ..EvaluationOptions::default()
        };
        let runs = [
            run(true, 10, 5.0),
            run(true, 30, 20.0),
            run(false, 1000, 500.0),
        ];
        let refs: Vec<&RunRecord> = runs.iter().collect();
        let s = summarise(&refs, &[5.0, 19.9, 100.0], &opts);
        assert!((s.success_rate - 2.0 / 3.0).abs() < 1e-12);
        assert!((s.strict_success_rate - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!((s.iterations_mean, s.iterations_sd), (20.0, 10.0));
        assert_eq!(s.iterations_median, 30.0); // upper median of [10, 30]
        assert_eq!(s.final_cost_median, 20.0);
        assert_eq!(s.initial_cost_median, 40.0);
        // 5 <= 1.01 * 5 and 20 <= 1.01 * 19.9, 500 > 1.01 * 100.
        assert!((s.best_mode_rate - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(
            s.success_within_budget
                .iter()
                .map(|b| b.rate)
                .collect::<Vec<_>>(),
            vec![1.0 / 3.0, 2.0 / 3.0]
        );
    }

    #[test]
    fn empty_statistics_are_nan_not_a_panic() {
        let s = summarise(&[], &[], &EvaluationOptions::default());
        assert!(s.iterations_mean.is_nan() && s.iterations_median.is_nan());
        assert_eq!(s.success_rate, 0.0);
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(mean_sd(&[1.0, 3.0]), (2.0, 1.0));
    }

    #[test]
    fn options_are_checked() {
        let ok = EvaluationOptions::default();
        assert!(ok.check().is_ok());
        for bad in [
            EvaluationOptions {
                methods: vec![],
                ..ok.clone()
            },
            EvaluationOptions {
                max_iter: 0,
                ..ok.clone()
            },
            EvaluationOptions {
                threads: 0,
                ..ok.clone()
            },
            EvaluationOptions {
                best_mode_tolerance: 0.5,
                ..ok.clone()
            },
        ] {
            assert!(matches!(bad.check(), Err(MomError::InvalidParam { .. })));
        }
    }

    #[test]
    fn the_family_rules_decide_success() {
        use crate::families::QuadrotorMazeFamily;
        let f = QuadrotorMazeFamily::default();
        let records = vec![StartRecord {
            x0: vec![0.0; 12],
            runs: vec![run(true, 5, 3.0), run(false, 9, 1.0)],
        }];
        let opts = EvaluationOptions {
            methods: vec![Method::Cold, Method::Moe],
            ..EvaluationOptions::default()
        };
        let e = summarise_records(&f, records, &opts, 0.0);
        assert_eq!(e.best_known_cost, vec![1.0]);
        assert!(e.unsolved.is_empty());
        assert!(e.success_rule.contains("100"));
        assert_eq!(e.summary(Method::Moe).map(|s| s.best_mode_rate), Some(1.0));
        assert_eq!(e.summary(Method::Knn), None);
    }
}
