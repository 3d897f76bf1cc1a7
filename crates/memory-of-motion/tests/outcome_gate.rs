//! The outcome gate and `moe-routed-M` (issue 19): every estimate and every routed solve checked against
//! solves made here one by one, on a small cart-pole model with real failures.

use std::sync::OnceLock;

use boxfddp::{DdpSolver, DdpVariant, SolverParams};
use memory_of_motion::families::CartpoleFamily;
use memory_of_motion::{
    EvaluationOptions, GenerationParams, Method, MomError, NoProgress, OutcomeGate,
    OutcomeGateParams, Predictor, ProblemFamily, WarmStartModel, WarmStartParams, evaluate,
    generate, routed_threshold_sweep, run_method, test_starts,
};
use ocp_core::{InitialGuess, NoObserver, Solver};

fn family() -> CartpoleFamily {
    CartpoleFamily::random_starts()
}

/// A small model (labels alternate: the tests need experts, not a good clustering) and its training set.
fn model() -> &'static WarmStartModel {
    static MODEL: OnceLock<WarmStartModel> = OnceLock::new();
    MODEL.get_or_init(|| {
        let f = family();
        let params = GenerationParams {
            n_starts: 12,
            solutions_per_start: 3,
            seed: 3,
            threads: 2,
            ..f.generation_params()
        };
        let ds = generate(&f, &params, &NoProgress).expect("generation");
        let labels: Vec<usize> = (0..ds.len()).map(|i| i % 2).collect();
        WarmStartModel::train_with_labels(
            &ds,
            &labels,
            f.cold_control().as_slice(),
            &WarmStartParams::default().seeded(1),
            &mut moe::NoTrainObserver,
        )
        .expect("training")
    })
}

fn opts() -> EvaluationOptions {
    EvaluationOptions {
        threads: 2,
        record_traces: false,
        max_iter: 300,
        ..EvaluationOptions::default()
    }
}

fn params(k_max: usize) -> OutcomeGateParams {
    OutcomeGateParams {
        k_max,
        ..OutcomeGateParams::default()
    }
}

/// One solve from one predictor's guess, made directly: (success, iterations).
fn solve_one(model: &WarmStartModel, p: Predictor, x0: &[f64]) -> (bool, usize) {
    let f = family();
    let problem = f.problem(x0).unwrap();
    let (xs, us) = model.predictor_guess(p, x0).unwrap();
    let guess = InitialGuess::from_states_controls(&problem, xs, us, false).unwrap();
    let mut sp = SolverParams::new(DdpVariant::BoxFddp);
    sp.max_iter = 300;
    let mut solver = DdpSolver::new(sp.check().unwrap());
    let s = solver.solve(&problem, &guess, &mut NoObserver).unwrap();
    (f.success(&problem, &s), s.iterations)
}

fn gated_model(starts: &[Vec<f64>], k_max: usize) -> WarmStartModel {
    let gate = OutcomeGate::fit(
        &family(),
        model(),
        starts,
        &opts(),
        &params(k_max),
        &NoProgress,
    )
    .unwrap();
    model().clone().with_outcome_gate(gate).unwrap()
}

#[test]
fn training_outcomes_are_the_solves_made_one_by_one() {
    let starts = test_starts(&family(), 24, 5);
    let m = gated_model(&starts, 1);
    let gate = m.outcome_gate.as_ref().unwrap();
    assert_eq!(
        gate.predictors(),
        &[
            Predictor::Expert(0),
            Predictor::Expert(1),
            Predictor::Mlp,
            Predictor::Knn,
            Predictor::Cold
        ]
    );
    assert_eq!(gate.k(), 1);
    assert_eq!(gate.n_starts(), 24);
    let mut failures = 0;
    for (j, o) in gate.training_outcomes().iter().enumerate() {
        let runs: Vec<(bool, usize)> = starts
            .iter()
            .map(|x0| solve_one(&m, gate.predictors()[j], x0))
            .collect();
        let rate = runs.iter().filter(|r| r.0).count() as f64 / 24.0;
        let its = runs.iter().map(|r| r.1 as f64).sum::<f64>() / 24.0;
        assert!((o.success_rate - rate).abs() < 1e-12, "{o:?} vs {rate}");
        assert!((o.iterations_mean - its).abs() < 1e-9, "{o:?} vs {its}");
        failures += runs.iter().filter(|r| !r.0).count();
    }
    assert!(failures > 0, "the test needs failing solves");
    // With one neighbour, a training start's estimate is its own recorded outcome, in the documented order.
    for x0 in &starts {
        let ranked = gate.rank(x0).unwrap();
        assert_eq!(ranked.len(), 5);
        for r in &ranked {
            let (ok, its) = solve_one(&m, r.predictor, x0);
            assert_eq!(r.success, f64::from(u8::from(ok)), "{r:?}");
            assert_eq!(r.iterations, its as f64, "{r:?}");
        }
        for w in ranked.windows(2) {
            assert!(
                w[0].success > w[1].success
                    || (w[0].success == w[1].success && w[0].iterations <= w[1].iterations),
                "{ranked:?}"
            );
        }
    }
}

#[test]
fn routed_solves_follow_the_gate_until_a_success() {
    let starts = test_starts(&family(), 30, 7);
    let m = gated_model(&starts, 5);
    let gate = m.outcome_gate.as_ref().unwrap();
    let tests = test_starts(&family(), 12, 8);
    let methods = vec![Method::MoeRouted(0), Method::MoeRouted(100)];
    let eval = evaluate(
        &family(),
        &m,
        &tests,
        &EvaluationOptions {
            methods: methods.clone(),
            ..opts()
        },
        &NoProgress,
    )
    .unwrap();
    let mut solves_seen = std::collections::BTreeSet::new();
    for (x0, rec) in tests.iter().zip(&eval.starts) {
        let ranked = gate.rank(x0).unwrap();
        let outcomes: Vec<(bool, usize)> = ranked
            .iter()
            .map(|r| solve_one(&m, r.predictor, x0))
            .collect();
        for (method, run) in methods.iter().zip(&rec.runs) {
            let Method::MoeRouted(margin) = *method else {
                unreachable!()
            };
            // The predictors within the margin of the first, tried in order until one succeeds.
            let allowed = (1 + ranked[1..]
                .iter()
                .take_while(|r| ranked[0].success - r.success <= f64::from(margin) / 100.0 + 1e-9)
                .count())
            .min(memory_of_motion::ROUTED_MAX_TRIES);
            let tried = outcomes[..allowed]
                .iter()
                .position(|o| o.0)
                .map_or(allowed, |i| i + 1);
            assert_eq!(run.solves, tried, "{method} at {x0:?}");
            solves_seen.insert(tried);
            assert_eq!(
                run.total_iterations,
                outcomes[..tried].iter().map(|o| o.1).sum::<usize>()
            );
            assert_eq!(run.success, outcomes[..allowed].iter().any(|o| o.0));
            if margin == 100 {
                assert_eq!(allowed, 3);
            }
        }
    }
    // Both paths ran: a first success, and further tries after a failure.
    assert!(
        solves_seen.contains(&1) && solves_seen.iter().any(|&s| s > 1),
        "{solves_seen:?}"
    );
    // The validation sweep scores each margin as the method does it.
    let (chosen, scores, moe_iterations) =
        routed_threshold_sweep(&family(), &m, &tests, &[0, 100], 1.3, &opts()).unwrap();
    assert!([0, 100].contains(&chosen));
    for (s, j) in scores.iter().zip([0, 1]) {
        let runs: Vec<_> = eval.runs_of(j).collect();
        let rate = runs.iter().filter(|r| r.success).count() as f64 / runs.len() as f64;
        let its = runs.iter().map(|r| r.total_iterations as f64).sum::<f64>() / runs.len() as f64;
        assert!((s.success_rate - rate).abs() < 1e-12, "{s:?}");
        assert!((s.iterations_mean - its).abs() < 1e-9, "{s:?}");
    }
    let moe_runs: f64 = tests
        .iter()
        .map(|x0| {
            let mut solver = DdpSolver::new({
                let mut sp = SolverParams::new(DdpVariant::BoxFddp);
                sp.max_iter = 300;
                sp.check().unwrap()
            });
            let problem = family().problem(x0).unwrap();
            run_method(&mut solver, &family(), &m, Method::Moe, &problem, x0, false)
                .unwrap()
                .0
                .iterations as f64
        })
        .sum();
    assert!((moe_iterations - moe_runs / tests.len() as f64).abs() < 1e-9);
}

#[test]
fn routed_needs_an_outcome_gate_and_sane_settings() {
    let f = family();
    let x0 = test_starts(&f, 1, 2).remove(0);
    let problem = f.problem(&x0).unwrap();
    let mut solver = DdpSolver::new(SolverParams::new(DdpVariant::BoxFddp).check().unwrap());
    let err = run_method(
        &mut solver,
        &f,
        model(),
        Method::MoeRouted(20),
        &problem,
        &x0,
        false,
    )
    .unwrap_err();
    assert!(matches!(err, MomError::NoOutcomeGate { .. }), "{err}");
    assert!(err.to_string().contains("with_outcome_gate"));
    let err = routed_threshold_sweep(&f, model(), std::slice::from_ref(&x0), &[10], 1.3, &opts())
        .unwrap_err();
    assert!(matches!(err, MomError::NoOutcomeGate { .. }));

    let starts = test_starts(&f, 6, 9);
    let m = gated_model(&starts, 3);
    for (margins, factor) in [(&[][..], 1.3), (&[101][..], 1.3), (&[10][..], 0.5)] {
        let err = routed_threshold_sweep(&f, &m, &starts, margins, factor, &opts()).unwrap_err();
        assert!(matches!(err, MomError::InvalidParam { .. }), "{err}");
    }
    // Too few starts, a model of another family.
    let err =
        OutcomeGate::fit(&f, model(), &starts[..1], &opts(), &params(3), &NoProgress).unwrap_err();
    assert!(matches!(err, MomError::TooFewSolutions { .. }), "{err}");
    let maze = memory_of_motion::families::QuadrotorMazeFamily::default();
    let err =
        OutcomeGate::fit(&maze, model(), &starts, &opts(), &params(3), &NoProgress).unwrap_err();
    assert!(matches!(err, MomError::FamilyMismatch { .. }), "{err}");
    // A gate of a model with other experts is refused.
    let gate = m.outcome_gate.clone().unwrap();
    let ds_labels_one = {
        let fam = family();
        let params = GenerationParams {
            n_starts: 4,
            solutions_per_start: 2,
            seed: 4,
            ..fam.generation_params()
        };
        let ds = generate(&fam, &params, &NoProgress).unwrap();
        let labels = vec![0; ds.len()];
        WarmStartModel::train_with_labels(
            &ds,
            &labels,
            fam.cold_control().as_slice(),
            &WarmStartParams::default(),
            &mut moe::NoTrainObserver,
        )
        .unwrap()
    };
    let err = ds_labels_one.with_outcome_gate(gate).unwrap_err();
    assert!(matches!(err, MomError::Model(_)), "{err}");
}

/// The model's layout before the outcome gate, as files of that time hold it.
#[derive(serde::Serialize, serde::Deserialize)]
struct LayoutBeforeTheGate {
    family: String,
    nx: usize,
    nu: usize,
    horizon: usize,
    cold_control: Vec<f64>,
    moe: moe::MixtureOfExperts<memory_of_motion::TrajectoryRegressor>,
    mlp: memory_of_motion::TrajectoryRegressor,
    knn: moe::KnnRegressor,
}

impl moe::StoredModel for LayoutBeforeTheGate {
    fn kind() -> String {
        "warm-start-model".into()
    }
    fn validate(&self) -> Result<(), moe::MoeError> {
        Ok(())
    }
}

#[test]
fn the_gate_is_saved_with_the_model_and_older_files_still_load() {
    let dir = std::env::temp_dir().join(format!("mom-outcome-gate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let starts = test_starts(&family(), 8, 10);
    let m = gated_model(&starts, 3);
    let path = dir.join("gated.mom");
    m.save(&path).unwrap();
    let back = WarmStartModel::load(&path, Some(family().name())).unwrap();
    assert_eq!(back.outcome_gate, m.outcome_gate);
    let x0 = &starts[0];
    assert_eq!(
        back.outcome_gate.as_ref().unwrap().rank(x0).unwrap(),
        m.outcome_gate.as_ref().unwrap().rank(x0).unwrap()
    );

    let old = model();
    let v1 = LayoutBeforeTheGate {
        family: old.family.clone(),
        nx: old.nx,
        nu: old.nu,
        horizon: old.horizon,
        cold_control: old.cold_control.clone(),
        moe: old.moe.clone(),
        mlp: old.mlp.clone(),
        knn: old.knn.clone(),
    };
    let old_path = dir.join("before_the_gate.mom");
    moe::write_model(&old_path, &v1, &old.family, moe::Encoding::Bincode).unwrap();
    let loaded = WarmStartModel::load(&old_path, None).unwrap();
    assert!(loaded.outcome_gate.is_none());
    assert_eq!(
        loaded.predict(Method::Moe, x0).unwrap(),
        old.predict(Method::Moe, x0).unwrap()
    );
    // A corrupt file is still refused (neither layout decodes it).
    let mut bytes = std::fs::read(&path).unwrap();
    let n = bytes.len();
    bytes.truncate(n - 7);
    let err = WarmStartModel::decode(&path, &bytes, None).unwrap_err();
    assert!(matches!(err, MomError::Model(_)), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
