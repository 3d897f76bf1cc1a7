//! What the project's solver adds to Crocoddyl 3.2.1's: the stationarity test, the projection of the guess,
//! interior feedback and the box QP while infeasible (`SolverParams::new`), against the paper's problems.

use boxfddp::{DdpIteration, DdpSolver, DdpVariant, SolverParams, StationarityTest};
use dynamics::{QuadrotorTask, paper_quadrotor_problem};
use ocp_core::nalgebra::DVector;
use ocp_core::{InitialGuess, Recorder, Solver, StopReason};
use serde_json::Value;

fn quadrotor_cases() -> Vec<(ocp_core::Problem, InitialGuess, f64)> {
    let path = format!(
        "{}/tests/data/paper_quadrotor.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let x0: Vec<f64> = c["x0"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let problem =
                paper_quadrotor_problem(DVector::from_vec(x0), &QuadrotorTask::default()).unwrap();
            let guess = InitialGuess::cold(&problem, &DVector::from_element(4, 1.22625)).unwrap();
            (problem, guess, c["cost"].as_f64().unwrap())
        })
        .collect()
}

#[test]
fn the_default_reaches_crocoddyls_optima_on_the_paper_quadrotor() {
    for (i, (problem, guess, want)) in quadrotor_cases().into_iter().enumerate() {
        let mut solver = DdpSolver::with_defaults(DdpVariant::BoxFddp);
        let s = solver
            .solve(&problem, &guess, &mut ocp_core::NoObserver)
            .unwrap();
        assert!(s.converged, "case {i}: {:?}", s.reason);
        assert!(
            (s.cost - want).abs() < 1e-3 * want,
            "case {i}: cost {} against Crocoddyl's {want}",
            s.cost
        );
        for u in &s.trajectory.us {
            assert!(u.iter().all(|&v| (0.0..=5.0).contains(&v)), "case {i}");
        }
    }
}

#[test]
fn the_stationarity_test_stops_at_a_kkt_point_and_reports_it() {
    let (problem, guess, _) = quadrotor_cases().swap_remove(0);
    // First Crocoddyl's solve, then the stationarity test from its solution: it holds there at once.
    let mut croc = DdpSolver::new(
        SolverParams::crocoddyl(DdpVariant::BoxFddp)
            .check()
            .unwrap(),
    );
    let s = croc
        .solve(&problem, &guess, &mut ocp_core::NoObserver)
        .unwrap();
    let at_solution = InitialGuess::from_states_controls(
        &problem,
        s.trajectory.xs.clone(),
        s.trajectory.us.clone(),
        true,
    )
    .unwrap();
    // The projected gradient at the solution (one iteration with a tolerance no iterate meets)...
    let mut probe = SolverParams {
        stationarity: Some(StationarityTest {
            gradient_tol: f64::MIN_POSITIVE,
            gap_tol: f64::MIN_POSITIVE,
        }),
        ..SolverParams::crocoddyl(DdpVariant::BoxFddp)
    };
    probe.max_iter = 1;
    let mut rec = Recorder::default();
    DdpSolver::new(probe.check().unwrap())
        .solve(&problem, &at_solution, &mut rec)
        .unwrap();
    let at = DdpIteration::of(&rec.history[0]).stationarity;
    assert!(at.is_finite() && at > 0.0);
    // ...is met by a tolerance just above it before any iteration.
    let params = SolverParams {
        stationarity: Some(StationarityTest {
            gradient_tol: 1.000001 * at,
            gap_tol: 1e-9,
        }),
        ..SolverParams::crocoddyl(DdpVariant::BoxFddp)
    };
    let mut solver = DdpSolver::new(params.check().unwrap());
    let again = solver
        .solve(&problem, &at_solution, &mut ocp_core::NoObserver)
        .unwrap();
    assert_eq!((again.iterations, again.reason), (0, StopReason::Converged));
    assert_eq!(again.cost, s.cost);
    // From the cold start it is computed every iteration: finite, and far from zero at the start.
    let mut rec = Recorder::default();
    let tight = SolverParams {
        stationarity: Some(StationarityTest {
            gradient_tol: 1e-12,
            gap_tol: 1e-12,
        }),
        ..SolverParams::crocoddyl(DdpVariant::BoxFddp)
    };
    let s2 = DdpSolver::new(tight.check().unwrap())
        .solve(&problem, &guess, &mut rec)
        .unwrap();
    // A tolerance no iterate meets changes nothing: Crocoddyl's iterations and cost.
    assert_eq!((s2.iterations, s2.cost), (s.iterations, s.cost));
    assert!(
        rec.history
            .iter()
            .all(|i| DdpIteration::of(i).stationarity.is_finite())
    );
    assert!(DdpIteration::of(&rec.history[0]).stationarity > 1.0);
    // Without the test the value is not computed.
    let mut rec = Recorder::default();
    croc.solve(&problem, &guess, &mut rec).unwrap();
    assert!(
        rec.history
            .iter()
            .all(|i| DdpIteration::of(i).stationarity.is_nan())
    );
}

#[test]
fn a_guess_outside_the_bounds_is_projected_first() {
    let (problem, _, _) = quadrotor_cases().swap_remove(1);
    // Rotor forces of -1 N and 7 N: outside [0, 5].
    let us: Vec<DVector<f64>> = (0..problem.horizon())
        .map(|t| DVector::from_element(4, if t % 2 == 0 { -1.0 } else { 7.0 }))
        .collect();
    let guess = InitialGuess::from_controls(&problem, us).unwrap();
    let mut params = SolverParams::new(DdpVariant::BoxFddp);
    params.max_iter = 1;
    let mut rec = Recorder::default();
    let s = DdpSolver::new(params.check().unwrap())
        .solve(&problem, &guess, &mut rec)
        .unwrap();
    // Whatever the first iteration did, the iterate's controls are inside the box (the trial clamps, and
    // the starting point was clamped).
    assert!(
        s.trajectory
            .us
            .iter()
            .all(|u| u.iter().all(|&v| (0.0..=5.0).contains(&v)))
    );
    // Clamping made the guess infeasible: the first linearisation has gaps.
    assert!(DdpIteration::of(&rec.history[0]).ffeas > 0.0);
}

#[test]
fn the_new_parameters_are_checked() {
    for bad in [
        SolverParams {
            interior_feedback: Some(-1.0),
            ..SolverParams::new(DdpVariant::BoxFddp)
        },
        SolverParams {
            interior_feedback: Some(f64::NAN),
            ..SolverParams::new(DdpVariant::BoxFddp)
        },
        SolverParams {
            stationarity: Some(StationarityTest {
                gradient_tol: 0.0,
                gap_tol: 1e-9,
            }),
            ..SolverParams::new(DdpVariant::BoxFddp)
        },
        SolverParams {
            stationarity: Some(StationarityTest {
                gradient_tol: 1e-3,
                gap_tol: f64::INFINITY,
            }),
            ..SolverParams::new(DdpVariant::BoxFddp)
        },
    ] {
        assert!(bad.check().is_err(), "{bad:?}");
    }
    // Without bounds the project's default is Crocoddyl's.
    for v in [DdpVariant::Ddp, DdpVariant::Fddp] {
        assert_eq!(SolverParams::new(v), SolverParams::crocoddyl(v));
    }
}
