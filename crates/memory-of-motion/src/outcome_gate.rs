//! The outcome gate: a second gate over every predictor of a [`WarmStartModel`], trained on which
//! predictor's guess the solver turns into a success.
//!
//! The mixture's gate learns the class labels of the memory's solutions. On the cart-pole those labels say
//! which swing the *generating* solve happened to find, not which expert's guess converges to a swing-up
//! from a new start (`docs/warmstart.md`), so the gate is confident where its expert fails. The outcome gate
//! learns the outcome itself: [`OutcomeGate::fit`] solves a set of starts of its own from every predictor's
//! guess (each class expert, the MLP, the KNN, the cold start), records whether the family's success rule
//! held and the iterations it took, and keeps a KNN estimate of both (`k` chosen on a validation split by
//! the squared error of the success estimate, a Brier score). [`OutcomeGate::rank`] orders the predictors
//! by estimated success, fewer estimated iterations among equals; [`crate::Method::MoeRouted`] solves from
//! the first and, when others are estimated within a margin of it (the gate hesitates), from those in
//! turn while the solves fail the success rule.
//!
//! On the cart-pole's zero-start family (labels by hand here; `cluster` finds the same two swings):
//!
//! ```
//! use memory_of_motion::{
//!     evaluate, families::CartpoleFamily, generate, test_starts, EvaluationOptions, GenerationParams,
//!     Method, NoProgress, OutcomeGate, OutcomeGateParams, ProblemFamily, WarmStartModel, WarmStartParams,
//! };
//! let family = CartpoleFamily::zero_start();
//! let params = GenerationParams { n_starts: 12, seed: 0, ..GenerationParams::default() };
//! let ds = generate(&family, &params, &NoProgress)?;
//! let labels: Vec<usize> = (0..ds.len()).map(|i| i % 2).collect();
//! let cold = family.cold_control();
//! let model = WarmStartModel::train_with_labels(
//!     &ds, &labels, cold.as_slice(), &WarmStartParams::default(), &mut moe::NoTrainObserver,
//! )?;
//! // Every predictor solved from 8 starts of the gate's own seed, then attached to the model.
//! let opts = EvaluationOptions::default();
//! let gate = OutcomeGate::fit(
//!     &family, &model, &test_starts(&family, 8, 2), &opts, &OutcomeGateParams::default(), &NoProgress,
//! )?;
//! assert_eq!(gate.predictors().len(), 2 + 3); // two experts, the MLP, the KNN, the cold start
//! let model = model.with_outcome_gate(gate)?;
//! let first = &model.outcome_gate.as_ref().unwrap().rank(&[0.0; 4])?[0];
//! assert!((0.0..=1.0).contains(&first.success));
//! let opts = EvaluationOptions { methods: vec![Method::Moe, Method::MoeRouted(20)], ..opts };
//! let report = evaluate(&family, &model, &test_starts(&family, 4, 1), &opts, &NoProgress)?;
//! assert!(report.summary(Method::MoeRouted(20)).is_some());
//! # Ok::<(), memory_of_motion::MomError>(())
//! ```

use moe::{KnnParams, KnnRegressor, Matrix, Regressor};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::evaluate::{pool_and_solver, solve_from};
use crate::{EvaluationOptions, Method, MomError, ProblemFamily, Progress, WarmStartModel};

/// One predictor of a [`WarmStartModel`] the outcome gate chooses among.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Predictor {
    /// The expert of a class.
    Expert(usize),
    /// The single-MLP baseline.
    Mlp,
    /// The KNN baseline.
    Knn,
    /// The cold start.
    Cold,
}

impl std::fmt::Display for Predictor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Expert(c) => write!(f, "expert {c}"),
            Self::Mlp => f.write_str("mlp"),
            Self::Knn => f.write_str("knn"),
            Self::Cold => f.write_str("cold"),
        }
    }
}

/// A predictor with the outcome gate's estimates at one start ([`OutcomeGate::rank`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RankedPredictor {
    /// The predictor.
    pub predictor: Predictor,
    /// Estimated probability that a solve from its guess meets the family's success rule.
    pub success: f64,
    /// Estimated solver iterations of that solve.
    pub iterations: f64,
}

/// What the outcome gate's training solves found, per predictor ([`OutcomeGate::fit`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PredictorOutcome {
    /// The predictor.
    pub predictor: Predictor,
    /// Fraction of the training starts where its solve met the success rule.
    pub success_rate: f64,
    /// Mean iterations of its solves.
    pub iterations_mean: f64,
}

/// Settings of [`OutcomeGate::fit`] beyond the solver's (those come from [`EvaluationOptions`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutcomeGateParams {
    /// Largest number of neighbours tried (`k` is chosen in `1..=k_max` on a validation split; default 20).
    pub k_max: usize,
    /// Fraction of the training starts held out to choose `k` (default 0.2).
    pub validation_fraction: f64,
    /// Seed of that split (default 0).
    pub seed: u64,
}

impl Default for OutcomeGateParams {
    fn default() -> Self {
        Self {
            k_max: 20,
            validation_fraction: 0.2,
            seed: 0,
        }
    }
}

/// A KNN estimate, per predictor, of the success and the iterations of a solve from its guess.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutcomeGate {
    /// The predictors, in the order of the outcome columns.
    predictors: Vec<Predictor>,
    /// Starts -> success indicators (one column per predictor); its neighbour search ranks.
    knn: KnnRegressor,
    /// Success (0 or 1) of every training solve, row-major (start, predictor), rows in the KNN's order.
    success: Vec<f64>,
    /// Iterations of every training solve, laid out as `success`.
    iterations: Vec<f64>,
    /// The training solves' success rates and mean iterations.
    outcomes: Vec<(f64, f64)>,
}

impl OutcomeGate {
    /// Solves every start of `starts` from every predictor's guess of `model` (a local pool of
    /// `opts.threads` workers, `opts.solver` with `opts.max_iter`), and fits the estimate. Deterministic
    /// for the same inputs (the solves are; `k` is chosen on a seeded split).
    ///
    /// # Errors
    /// [`MomError::TooFewSolutions`] for fewer than 2 starts; [`MomError::FamilyMismatch`] for a model of
    /// another family; the options' refusals ([`EvaluationOptions::check`]), an invalid `params`
    /// ([`MomError::Model`]); problem, prediction and solver errors.
    pub fn fit(
        family: &dyn ProblemFamily,
        model: &WarmStartModel,
        starts: &[Vec<f64>],
        opts: &EvaluationOptions,
        params: &OutcomeGateParams,
        progress: &dyn Progress,
    ) -> Result<Self, MomError> {
        if model.family != family.name() {
            return Err(MomError::FamilyMismatch {
                expected: family.name().to_owned(),
                got: model.family.clone(),
            });
        }
        if starts.len() < 2 {
            return Err(MomError::TooFewSolutions {
                what: "the outcome gate",
                needed: 2,
                got: starts.len(),
            });
        }
        let knn_params = KnnParams::new()
            .k_max(params.k_max)
            .validation_fraction(params.validation_fraction)
            .seed(params.seed)
            .check()?;
        let valid = opts.check()?;
        let (pool, sp) = pool_and_solver(&valid)?;
        let predictors = all_predictors(model);
        let m = predictors.len();
        let done = std::sync::atomic::AtomicUsize::new(0);
        progress.observe_init(starts.len());
        let rows: Vec<Result<Vec<(bool, usize)>, MomError>> = pool.install(|| {
            starts
                .par_iter()
                .map_init(
                    || boxfddp::DdpSolver::new(sp.clone()),
                    |solver, x0| {
                        let problem = family.problem(x0)?;
                        let row = predictors
                            .iter()
                            .map(|&p| {
                                let guess = model.predictor_guess(p, x0)?;
                                let (r, _) = solve_from(solver, family, &problem, guess, false)?;
                                Ok((r.success, r.iterations))
                            })
                            .collect::<Result<Vec<_>, MomError>>();
                        let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                        progress.observe(k, starts.len());
                        row
                    },
                )
                .collect()
        });
        progress.observe_final(starts.len());
        let rows: Vec<Vec<(bool, usize)>> = rows.into_iter().collect::<Result<_, _>>()?;
        let n = rows.len();
        let x = Matrix::from_rows(starts)?;
        let mut success = Vec::with_capacity(n * m);
        let mut iterations = Vec::with_capacity(n * m);
        let mut outcomes = vec![(0.0, 0.0); m];
        for row in &rows {
            for ((s, it), o) in row.iter().zip(&mut outcomes) {
                success.push(f64::from(u8::from(*s)));
                iterations.push(*it as f64);
                o.0 += f64::from(u8::from(*s)) / n as f64;
                o.1 += *it as f64 / n as f64;
            }
        }
        let knn = knn_params.fit(&x, &Matrix::new(n, m, success.clone())?)?;
        Ok(Self {
            predictors,
            knn,
            success,
            iterations,
            outcomes,
        })
    }

    /// The predictors by decreasing estimated success at `x0`, fewer estimated iterations among equals,
    /// then in the order experts (by class), MLP, KNN, cold.
    ///
    /// # Errors
    /// [`MomError::Model`] for an `x0` of the wrong dimension or with non-finite entries.
    pub fn rank(&self, x0: &[f64]) -> Result<Vec<RankedPredictor>, MomError> {
        let m = self.predictors.len();
        let neighbours = self.knn.neighbors(x0)?;
        let k = neighbours.len().max(1) as f64;
        let mean =
            |table: &[f64], j: usize| neighbours.iter().map(|&i| table[i * m + j]).sum::<f64>() / k;
        let mut ranked: Vec<RankedPredictor> = self
            .predictors
            .iter()
            .enumerate()
            .map(|(j, &predictor)| RankedPredictor {
                predictor,
                success: mean(&self.success, j),
                iterations: mean(&self.iterations, j),
            })
            .collect();
        // Stable: equal estimates keep the predictors' order.
        ranked.sort_by(|a, b| {
            b.success
                .total_cmp(&a.success)
                .then(a.iterations.total_cmp(&b.iterations))
        });
        Ok(ranked)
    }

    /// The predictors, in the order of [`OutcomeGate::training_outcomes`].
    pub fn predictors(&self) -> &[Predictor] {
        &self.predictors
    }

    /// The number of neighbours averaged (chosen on the validation split).
    pub fn k(&self) -> usize {
        self.knn.k()
    }

    /// The number of training starts.
    pub fn n_starts(&self) -> usize {
        self.knn.n_samples()
    }

    /// Each predictor's success rate and mean iterations over the training starts.
    pub fn training_outcomes(&self) -> Vec<PredictorOutcome> {
        self.predictors
            .iter()
            .zip(&self.outcomes)
            .map(
                |(&predictor, &(success_rate, iterations_mean))| PredictorOutcome {
                    predictor,
                    success_rate,
                    iterations_mean,
                },
            )
            .collect()
    }

    /// Checks the gate against the model it belongs to (a decoded file's consistency).
    pub(crate) fn validate(&self, nx: usize, n_clusters: usize) -> Result<(), moe::MoeError> {
        let bad = |reason: String| moe::MoeError::InvalidParam {
            name: "outcome gate",
            reason,
        };
        let m = self.predictors.len();
        if m == 0 || self.predictors != predictors_for(n_clusters) {
            return Err(bad(format!(
                "its {m} predictors are not the model's {n_clusters} experts, MLP, KNN and cold start"
            )));
        }
        <KnnRegressor as moe::StoredModel>::validate(&self.knn)?;
        if self.knn.n_inputs() != nx || self.knn.n_outputs() != m {
            return Err(bad(format!(
                "its estimate maps {} inputs to {} outputs, expected {nx} to {m}",
                self.knn.n_inputs(),
                self.knn.n_outputs()
            )));
        }
        let n = self.knn.n_samples();
        if Some(self.iterations.len()) != n.checked_mul(m)
            || self.success.len() != self.iterations.len()
            || self.outcomes.len() != m
        {
            return Err(bad(format!(
                "{} success and {} iteration entries, {} outcomes for {n} starts and {m} predictors",
                self.success.len(),
                self.iterations.len(),
                self.outcomes.len()
            )));
        }
        if self
            .iterations
            .iter()
            .any(|v| !(v.is_finite() && *v >= 0.0))
        {
            return Err(bad("an iteration count is negative or not finite".into()));
        }
        if self.success.iter().any(|&v| v != 0.0 && v != 1.0) {
            return Err(bad("a success entry is neither 0 nor 1".into()));
        }
        Ok(())
    }
}

/// Every predictor of `model`: its experts by class, the MLP, the KNN, the cold start.
pub(crate) fn all_predictors(model: &WarmStartModel) -> Vec<Predictor> {
    predictors_for(model.moe.n_clusters())
}

fn predictors_for(n_clusters: usize) -> Vec<Predictor> {
    (0..n_clusters)
        .map(Predictor::Expert)
        .chain([Predictor::Mlp, Predictor::Knn, Predictor::Cold])
        .collect()
}

/// The most predictors [`Method::MoeRouted`] tries from one start when its gate hesitates.
pub const ROUTED_MAX_TRIES: usize = 3;

/// How many of the ranked predictors (by decreasing estimated success `estimates`) [`Method::MoeRouted`]
/// may try: those within `margin` percentage points of the first, at most [`ROUTED_MAX_TRIES`]; 1 when the
/// first is clearly ahead.
pub(crate) fn within_margin(estimates: &[f64], margin: u32) -> usize {
    let Some(&top) = estimates.first() else {
        return 0;
    };
    // A hair of slack: the estimates are means of 0/1 outcomes, whose differences round.
    let m = f64::from(margin) / 100.0 + 1e-9;
    (1 + estimates[1..].iter().take_while(|&&s| top - s <= m).count()).min(ROUTED_MAX_TRIES)
}

/// The predictors [`Method::MoeRouted`] with margin `margin` (percentage points) tries from `x0`: the
/// outcome gate's predictors whose estimated success is within the margin of the first's, in its order, at
/// most [`ROUTED_MAX_TRIES`] (only the first when it is clearly ahead). The method solves from them in turn until one meets the
/// success rule.
pub(crate) fn routed_predictors(
    model: &WarmStartModel,
    margin: u32,
    x0: &[f64],
) -> Result<Vec<Predictor>, MomError> {
    let gate = model.outcome_gate.as_ref().ok_or(MomError::NoOutcomeGate {
        method: Method::MoeRouted(margin),
    })?;
    let ranked = gate.rank(x0)?;
    let estimates: Vec<f64> = ranked.iter().map(|r| r.success).collect();
    Ok(ranked[..within_margin(&estimates, margin)]
        .iter()
        .map(|r| r.predictor)
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_margin_takes_close_contenders_up_to_the_cap() {
        // Means of nine 0/1 outcomes: 1 - 7/9 rounds above 2/9.
        let e = [1.0, 7.0 / 9.0, 7.0 / 9.0, 0.5, 0.0];
        assert_eq!(within_margin(&e, 0), 1);
        assert_eq!(within_margin(&e, 22), 1);
        assert_eq!(within_margin(&[1.0, 1.0 - 2.0 / 9.0], 23), 2);
        assert_eq!(
            within_margin(&[0.9, 0.7], 20),
            2,
            "0.9 - 0.7 rounds above 0.2"
        );
        assert_eq!(within_margin(&e, 25), 3);
        assert_eq!(within_margin(&e, 100), ROUTED_MAX_TRIES);
        // Exact ties hesitate at margin 0.
        assert_eq!(within_margin(&[1.0, 1.0, 0.2], 0), 2);
        assert_eq!(within_margin(&[0.4], 100), 1);
        assert_eq!(within_margin(&[], 100), 0);
    }
}
