//! Solves that cannot succeed end with `converged: false` and a reason; bad input is an error, not a panic.

use std::sync::Arc;

use boxfddp::{BoxFddpError, DdpSolver, DdpVariant, SolverParams};
use dynamics::{CartpoleTask, paper_cartpole_problem};
use ocp_core::nalgebra::{DMatrix, DVector};
use ocp_core::*;

/// Dynamics that blow up to NaN away from the origin.
struct Exploding;

impl Dynamics for Exploding {
    fn nx(&self) -> usize {
        1
    }
    fn nu(&self) -> usize {
        1
    }
    fn step(&self, x: &DVector<f64>, u: &DVector<f64>, xn: &mut DVector<f64>) {
        xn[0] = if u[0].abs() > 0.5 {
            f64::NAN
        } else {
            x[0] + u[0]
        };
    }
    fn jacobians(
        &self,
        _: &DVector<f64>,
        _: &DVector<f64>,
        fx: &mut DMatrix<f64>,
        fu: &mut DMatrix<f64>,
    ) {
        fx[(0, 0)] = 1.0;
        fu[(0, 0)] = 1.0;
    }
}

struct Effort;

impl Cost for Effort {
    fn nx(&self) -> usize {
        1
    }
    fn nu(&self) -> usize {
        1
    }
    fn value(&self, _: &DVector<f64>, u: &DVector<f64>) -> f64 {
        1e-6 * u[0] * u[0]
    }
    fn derivatives(&self, _: &DVector<f64>, u: &DVector<f64>, d: &mut CostDerivatives) {
        d.lu[0] = 2e-6 * u[0];
        d.luu[(0, 0)] = 2e-6;
    }
}

struct FarGoal;

impl TerminalCost for FarGoal {
    fn nx(&self) -> usize {
        1
    }
    fn value(&self, x: &DVector<f64>) -> f64 {
        (x[0] - 100.0).powi(2)
    }
    fn derivatives(&self, x: &DVector<f64>, d: &mut TerminalDerivatives) {
        d.lx[0] = 2.0 * (x[0] - 100.0);
        d.lxx[(0, 0)] = 2.0;
    }
}

#[test]
fn nan_rollouts_end_with_a_reason_not_a_panic() {
    let model = RunningModel::new(Arc::new(Exploding), Arc::new(Effort), None);
    let problem = Problem::uniform(DVector::zeros(1), 3, model, Arc::new(FarGoal)).unwrap();
    let guess = InitialGuess::from_controls(&problem, vec![DVector::zeros(1); 3]).unwrap();
    for variant in [
        DdpVariant::Ddp,
        DdpVariant::Fddp,
        DdpVariant::BoxDdp,
        DdpVariant::BoxFddp,
    ] {
        let mut solver = DdpSolver::with_defaults(variant);
        let s = solver.solve(&problem, &guess, &mut NoObserver).unwrap();
        assert!(!s.converged, "{variant:?}");
        assert_eq!(s.reason, StopReason::Stalled, "{variant:?}");
        assert_eq!(
            boxfddp::DdpStats::of(&s).stall,
            Some(boxfddp::DdpStall::LineSearch),
            "{variant:?}"
        );
        assert!(s.cost.is_finite());
        assert!(s.trajectory.xs.iter().all(|x| x[0].is_finite()));
    }
}

#[test]
fn iteration_limit_is_reported() {
    let x0 = DVector::from_row_slice(&[0.3, -2.5, 0.2, 1.2]);
    let problem = paper_cartpole_problem(x0, &CartpoleTask::default()).unwrap();
    let guess = InitialGuess::cold(&problem, &DVector::zeros(1)).unwrap();
    let mut params = SolverParams::new(DdpVariant::BoxFddp);
    params.max_iter = 3;
    let mut solver = DdpSolver::new(params.check().unwrap());
    let mut rec = Recorder::default();
    let s = solver.solve(&problem, &guess, &mut rec).unwrap();
    assert!(!s.converged);
    assert_eq!(s.reason, StopReason::MaxIterations);
    assert_eq!(s.iterations, 3);
    assert_eq!(rec.history.len(), 3);
}

#[test]
fn bad_guesses_are_errors() {
    let problem = paper_cartpole_problem(DVector::zeros(4), &CartpoleTask::default()).unwrap();
    let mut solver = DdpSolver::with_defaults(DdpVariant::BoxFddp);
    let mut guess = InitialGuess::cold(&problem, &DVector::zeros(1)).unwrap();
    guess.us[7][0] = f64::NAN;
    let err = solver.solve(&problem, &guess, &mut NoObserver).unwrap_err();
    assert!(
        matches!(&err, BoxFddpError::Guess(OcpError::NonFinite { what, index: 0, .. }) if what == "us[7]"),
        "{err}"
    );
    let mut guess = InitialGuess::cold(&problem, &DVector::zeros(1)).unwrap();
    guess.xs.pop();
    assert!(matches!(
        solver.solve(&problem, &guess, &mut NoObserver),
        Err(BoxFddpError::Guess(OcpError::Dimension { .. }))
    ));
}

#[test]
fn bad_parameters_are_refused() {
    let mut p = SolverParams::new(DdpVariant::Fddp);
    p.reg_min = 10.0;
    p.reg_max = 1.0;
    assert!(matches!(
        p.check(),
        Err(BoxFddpError::InvalidParameter {
            name: "reg_min",
            ..
        })
    ));
    let mut p = SolverParams::new(DdpVariant::Fddp);
    p.alphas = vec![1.0, 2.0];
    assert!(p.check().is_err());
    let mut p = SolverParams::new(DdpVariant::Fddp);
    p.th_stop = f64::NAN;
    assert!(p.check().is_err());
}

#[test]
fn box_variants_respect_the_bounds() {
    let x0 = DVector::from_row_slice(&[0.0, 0.0, 0.0, 0.0]);
    let problem = paper_cartpole_problem(x0, &CartpoleTask::default()).unwrap();
    let guess =
        InitialGuess::from_controls(&problem, vec![DVector::from_element(1, 3.0); 49]).unwrap();
    for variant in [DdpVariant::BoxDdp, DdpVariant::BoxFddp] {
        let s = DdpSolver::with_defaults(variant)
            .solve(&problem, &guess, &mut NoObserver)
            .unwrap();
        assert!(
            s.trajectory.us.iter().all(|u| u[0].abs() <= 10.0),
            "{variant:?}"
        );
    }
}

/// Counts the hooks of the observer protocol.
#[derive(Default)]
struct Hooks {
    init: usize,
    iterations: usize,
    finals: Vec<(usize, f64)>,
}

impl Observer for Hooks {
    fn observe_init(&mut self, problem: &Problem) {
        assert_eq!(self.iterations, 0, "init comes first");
        assert_eq!(problem.horizon(), 49);
        self.init += 1;
    }
    fn observe(&mut self, _info: &IterationInfo) {
        assert_eq!(self.init, 1);
        self.iterations += 1;
    }
    fn observe_final(&mut self, solution: &Solution) {
        self.finals.push((solution.iterations, solution.cost));
    }
}

#[test]
fn observers_hear_the_start_every_iteration_and_the_end_once() {
    let x0 = DVector::from_row_slice(&[0.3, -2.5, 0.2, 1.2]);
    let problem = paper_cartpole_problem(x0, &CartpoleTask::default()).unwrap();
    let guess = InitialGuess::cold(&problem, &DVector::zeros(1)).unwrap();
    let mut solver = DdpSolver::with_defaults(DdpVariant::BoxFddp);
    let mut hooks = Hooks::default();
    let s = solver.solve(&problem, &guess, &mut hooks).unwrap();
    assert_eq!(hooks.init, 1);
    assert_eq!(hooks.iterations, s.iterations);
    assert_eq!(hooks.finals, vec![(s.iterations, s.cost)]);
}
