//! The dynamics' second-order terms (`SolverParams::second_order`, the default's `WhereProvided`): the
//! numerical terms agree with the provided ones, an indefinite term falls back to Gauss-Newton exactly, and
//! dynamics without the terms solve exactly as before.

use std::sync::Arc;

use boxfddp::{DdpSolver, DdpVariant, SecondOrderTerms, SolverParams};
use dynamics::{CartpoleTask, QuadrotorTask, paper_cartpole_problem, paper_quadrotor_problem};
use ocp_core::nalgebra::{DMatrix, DVector};
use ocp_core::{Dynamics, InitialGuess, NoObserver, Problem, RunningModel, Solution, Solver};

/// The quadrotor's dynamics with its contracted Hessian hidden (`None`) or replaced by `scale * I`.
struct Wrapped {
    inner: Arc<dyn Dynamics>,
    replace: Option<f64>,
}

impl Dynamics for Wrapped {
    fn nx(&self) -> usize {
        self.inner.nx()
    }
    fn nu(&self) -> usize {
        self.inner.nu()
    }
    fn step(&self, x: &DVector<f64>, u: &DVector<f64>, xn: &mut DVector<f64>) {
        self.inner.step(x, u, xn);
    }
    fn jacobians(
        &self,
        x: &DVector<f64>,
        u: &DVector<f64>,
        fx: &mut DMatrix<f64>,
        fu: &mut DMatrix<f64>,
    ) {
        self.inner.jacobians(x, u, fx, fu);
    }
    fn contracted_hessian(
        &self,
        _x: &DVector<f64>,
        _u: &DVector<f64>,
        _lambda: &[f64],
        h: &mut [f64],
    ) -> bool {
        let Some(scale) = self.replace else {
            return false;
        };
        let n = self.nx() + self.nu();
        h.fill(0.0);
        for i in 0..n {
            h[i + i * n] = scale;
        }
        true
    }
}

fn with_dynamics(p: &Problem, replace: Option<f64>) -> Problem {
    let m = &p.running()[0];
    let model = RunningModel::new(
        Arc::new(Wrapped {
            inner: m.dynamics.clone(),
            replace,
        }),
        m.cost.clone(),
        m.bounds.clone(),
    );
    Problem::uniform(p.x0().clone(), p.horizon(), model, p.terminal().clone()).unwrap()
}

fn quadrotor() -> Problem {
    let x0 = DVector::from_vec(vec![
        -1.2, 0.8, 0.4, 0.1, -0.2, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ]);
    paper_quadrotor_problem(x0, &QuadrotorTask::default()).unwrap()
}

fn solve(p: &Problem, which: SecondOrderTerms, guess: &InitialGuess) -> Solution {
    let params = SolverParams {
        second_order: which,
        ..SolverParams::new(DdpVariant::BoxFddp)
    };
    DdpSolver::new(params.check().unwrap())
        .solve(p, guess, &mut NoObserver)
        .unwrap()
}

fn hover(p: &Problem) -> InitialGuess {
    InitialGuess::cold(p, &DVector::from_element(4, 1.22625)).unwrap()
}

#[test]
fn numerical_second_order_terms_agree_with_the_provided_ones() {
    let p = quadrotor();
    let provided = solve(&p, SecondOrderTerms::WhereProvided, &hover(&p));
    let hidden = with_dynamics(&p, None);
    let numerical = solve(&hidden, SecondOrderTerms::Everywhere, &hover(&hidden));
    assert!(provided.converged && numerical.converged);
    assert_eq!(provided.iterations, numerical.iterations);
    assert!(
        (provided.cost - numerical.cost).abs() <= 1e-7 * provided.cost,
        "{} vs {}",
        provided.cost,
        numerical.cost
    );
    // Hidden and not asked for numerically: Gauss-Newton, exactly.
    let gauss_newton = solve(&p, SecondOrderTerms::Off, &hover(&p));
    let hidden_where_provided = solve(&hidden, SecondOrderTerms::WhereProvided, &hover(&hidden));
    assert_eq!(
        gauss_newton.cost.to_bits(),
        hidden_where_provided.cost.to_bits()
    );
    assert_eq!(gauss_newton.iterations, hidden_where_provided.iterations);
    assert_eq!(
        gauss_newton.trajectory.us,
        hidden_where_provided.trajectory.us
    );
    // The same optimum as Gauss-Newton's, by another path.
    assert_ne!(provided.iterations, gauss_newton.iterations);
    assert!(gauss_newton.converged);
    assert!((provided.cost - gauss_newton.cost).abs() <= 1e-4 * gauss_newton.cost);
}

#[test]
fn indefinite_second_order_terms_fall_back_to_gauss_newton_bit_for_bit() {
    let p = quadrotor();
    // A term that makes every Quu indefinite: each backward pass is redone without it at the same
    // regularisation, so the solve is Gauss-Newton's step for step.
    let indefinite = with_dynamics(&p, Some(-1e12));
    let fallen_back = solve(
        &indefinite,
        SecondOrderTerms::WhereProvided,
        &hover(&indefinite),
    );
    let gauss_newton = solve(&p, SecondOrderTerms::Off, &hover(&p));
    assert_eq!(fallen_back.iterations, gauss_newton.iterations);
    assert_eq!(fallen_back.cost.to_bits(), gauss_newton.cost.to_bits());
    assert_eq!(fallen_back.trajectory.xs, gauss_newton.trajectory.xs);
    assert_eq!(fallen_back.trajectory.us, gauss_newton.trajectory.us);
    assert_eq!(fallen_back.reason, gauss_newton.reason);
}

#[test]
fn dynamics_without_the_terms_solve_as_before() {
    // The cart-pole provides no contracted Hessian: the default's `WhereProvided` is Gauss-Newton there.
    let x0 = DVector::from_vec(vec![0.3, -0.4, 0.2, 0.1]);
    let p = paper_cartpole_problem(x0, &CartpoleTask::default()).unwrap();
    let guess = InitialGuess::cold(&p, &DVector::zeros(1)).unwrap();
    let a = solve(&p, SecondOrderTerms::WhereProvided, &guess);
    let b = solve(&p, SecondOrderTerms::Off, &guess);
    assert_eq!(a.iterations, b.iterations);
    assert_eq!(a.cost.to_bits(), b.cost.to_bits());
    assert_eq!(a.trajectory.us, b.trajectory.us);
    // Numerical terms there reach the same optimum.
    let c = solve(&p, SecondOrderTerms::Everywhere, &guess);
    assert!(c.converged && b.converged);
    assert!(
        (c.cost - b.cost).abs() <= 1e-4 * b.cost,
        "{} vs {}",
        c.cost,
        b.cost
    );
}
