//! Every analytic derivative of every system agrees with central finite differences, on random states and
//! controls.

use dynamics::*;
use ocp_core::finite_diff::{check_contracted_hessian, check_cost, check_dynamics, check_terminal};
use ocp_core::nalgebra::DVector;
use proptest::prelude::*;

const H: f64 = 1e-6;
const TOL: f64 = 1e-7;

fn vec_in(n: usize, lo: f64, hi: f64) -> impl Strategy<Value = DVector<f64>> {
    prop::collection::vec(lo..hi, n).prop_map(DVector::from_vec)
}

/// Dynamics, running cost and (optionally) terminal cost of the problem's first knot against central
/// differences at `(x, u)`.
fn check_problem(
    p: &ocp_core::Problem,
    x: &DVector<f64>,
    u: &DVector<f64>,
    terminal: bool,
) -> Result<(), TestCaseError> {
    let m = &p.running()[0];
    let r = check_dynamics(m.dynamics.as_ref(), x, u, H).unwrap();
    prop_assert!(r.max_error() < TOL, "{:?}", r);
    let r = check_cost(m.cost.as_ref(), x, u, H).unwrap();
    prop_assert!(r.max_error() < TOL, "{:?}", r);
    if terminal {
        let r = check_terminal(p.terminal().as_ref(), x, H).unwrap();
        prop_assert!(r.max_error() < TOL, "{:?}", r);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn paper_cartpole(x in vec_in(4, -4.0, 4.0), u in vec_in(1, -10.0, 10.0)) {
        check_problem(&paper_cartpole_problem(x.clone(), &CartpoleTask::default()).unwrap(), &x, &u, true)?;
    }

    #[test]
    fn paper_quadrotor(x in vec_in(12, -2.0, 2.0), u in vec_in(4, 0.0, 5.0)) {
        check_problem(&paper_quadrotor_problem(x.clone(), &QuadrotorTask::default()).unwrap(), &x, &u, true)?;
    }

    /// The quadrotor's exact second-order term (what the solver's default adds) against differences of its
    /// Jacobians, with costates as large as the maze's terminal cost makes them.
    #[test]
    fn quadrotor_contracted_hessian(
        x in vec_in(12, -2.0, 2.0),
        u in vec_in(4, 0.0, 5.0),
        lambda in vec_in(12, -50.0, 50.0),
    ) {
        let p = paper_quadrotor_problem(x.clone(), &QuadrotorTask::default()).unwrap();
        let d = p.running()[0].dynamics.as_ref();
        let r = check_contracted_hessian(d, &x, &u, &lambda, H).unwrap().expect("provided");
        prop_assert!(r.max_error() < TOL, "{:?}", r);
        let exotica = Quadrotor::new(QuadrotorParams::default()).unwrap().with_exotica_control_jacobian();
        let r = check_contracted_hessian(&exotica, &x, &u, &lambda, H).unwrap().expect("provided");
        prop_assert!(r.max_error() < TOL, "{:?}", r);
    }

    #[test]
    fn crocoddyl_cartpole(x in vec_in(4, -4.0, 4.0), u in vec_in(1, -10.0, 10.0)) {
        check_problem(&crocoddyl_cartpole_problem(x.clone(), 10).unwrap(), &x, &u, true)?;
    }

    #[test]
    fn pendulum(x in vec_in(2, -4.0, 4.0), u in vec_in(1, -5.0, 5.0)) {
        check_problem(&pendulum_swingup_problem(x.clone(), 10, 5.0).unwrap(), &x, &u, true)?;
    }
}

#[test]
fn quadrotor_hover_is_an_equilibrium() {
    let q = Quadrotor::new(QuadrotorParams::default()).unwrap();
    let hover = q.params().hover_thrust();
    assert!((hover - 1.22625).abs() < 1e-12);
    let x = DVector::from_row_slice(&[0.3, -0.2, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let mut xn = DVector::zeros(12);
    ocp_core::Dynamics::step(&q, &x, &DVector::from_element(4, hover), &mut xn);
    assert!((&xn - &x).amax() < 1e-15);
}

#[test]
fn quadrotor_inertia_matches_the_paper() {
    let p = QuadrotorParams::default();
    assert!((p.inertia[0] - 0.0091875).abs() < 1e-15);
    assert!((p.inertia[2] - 0.016843749999999998).abs() < 1e-15);
    // The yaw row of Fu has magnitude km / Iz for all four rotors.
    assert!((p.km / p.inertia[2] - 1.4545).abs() < 1e-4);
}

#[test]
fn bad_parameters_are_refused() {
    let bad = CartpoleParams {
        mc: -1.0,
        ..CartpoleParams::default()
    };
    assert!(matches!(
        Cartpole::new(bad),
        Err(DynamicsError::InvalidParameter { name: "mc", .. })
    ));
    let bad = QuadrotorParams {
        dt: f64::NAN,
        ..QuadrotorParams::default()
    };
    assert!(Quadrotor::new(bad).is_err());
    assert!(paper_cartpole_problem(DVector::zeros(3), &CartpoleTask::default()).is_err());
    let nan = DVector::from_row_slice(&[0.0, f64::NAN, 0.0, 0.0]);
    assert!(matches!(
        paper_cartpole_problem(nan, &CartpoleTask::default()),
        Err(DynamicsError::Problem(ocp_core::OcpError::NonFinite {
            index: 1,
            ..
        }))
    ));
}

#[test]
fn so2_features_identify_upright_poses() {
    let a = so2_features(&[0.0, std::f64::consts::PI, 0.0, 0.0]);
    let b = so2_features(&[0.0, -std::f64::consts::PI, 0.0, 0.0]);
    for (x, y) in a.iter().zip(b.iter()) {
        assert!((x - y).abs() < 1e-15);
    }
}
