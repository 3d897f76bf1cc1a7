//! The authors' formulation of the maze (`MazeTask::authors`, `Maze::authors`): EXOTica's coded collision Jacobian,
//! its control Jacobian and the floating base's attitude convention, each against what EXOTica's sources
//! compute, written out independently here from the exact distances and finite differences.

#![allow(clippy::needless_range_loop)] // index loops mirror the formulas they check
use std::sync::Arc;

use dynamics::{
    AttitudeConvention, CollisionJacobian, Maze, MazeTask, Quadrotor, QuadrotorParams,
    quadrotor_maze_problem,
};
use ocp_core::Dynamics;
use ocp_core::finite_diff::check_dynamics;
use ocp_core::nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

fn state(p: &[f64], a: &[f64]) -> Vec<f64> {
    let mut x = vec![0.0; 12];
    x[..3].copy_from_slice(p);
    x[3..6].copy_from_slice(a);
    x
}

/// The coded Jacobian from the contacts, written out: `sum over d < m of s (2 / m^2) (-grad d)` with
/// `s = +1` outside the obstacle and `-1` inside it.
fn coded_jacobian(maze: &Maze, x: &[f64]) -> [f64; 6] {
    let m = maze.margin();
    let mut contacts = Vec::new();
    maze.contacts([x[0], x[1], x[2]], [x[3], x[4], x[5]], m, &mut contacts);
    let mut j = [0.0; 6];
    for c in contacts.iter().filter(|c| c.distance < m) {
        let s = if c.distance > 0.0 { 1.0 } else { -1.0 };
        for i in 0..6 {
            j[i] += s * 2.0 / (m * m) * -c.gradient[i];
        }
    }
    j
}

#[test]
fn the_coded_jacobian_outside_an_obstacle_is_the_true_one_steeper_by_m_over_m_minus_d() {
    // Beside the z capsule only (1.2 m from its axis, 3 m up): d = 0.4.
    let maze = Maze::authors();
    let x = state(&[1.2, 0.0, 3.0], &[0.0; 3]);
    let mut exact = [0.0; 6];
    let mut coded = [0.0; 6];
    let phi = maze.penalty_with(&x, CollisionJacobian::Exact, Some(&mut exact));
    let phi_coded = maze.penalty_with(&x, CollisionJacobian::Exotica, Some(&mut coded));
    assert_eq!(phi, phi_coded, "the value is the same");
    assert!((phi - 0.36).abs() < 1e-9, "(1 - 0.4)^2, {phi}");
    let ratio = 1.0 / (1.0 - 0.4);
    for i in 0..6 {
        assert!(
            (coded[i] - ratio * exact[i]).abs() < 1e-9,
            "{i}: {coded:?} vs {exact:?}"
        );
    }
    // Moving away from the capsule (+x) lowers the penalty under both.
    assert!(exact[0] < 0.0 && coded[0] < 0.0);
}

#[test]
fn the_coded_jacobian_inside_an_obstacle_points_deeper_in() {
    // The body overlaps the x capsule (axis 0.3 m below the body's centre; body radius 0.4, capsule 0.4).
    let maze = Maze::authors();
    let x = state(&[3.0, 0.3, 0.0], &[0.0; 3]);
    let mut exact = [0.0; 6];
    let mut coded = [0.0; 6];
    maze.penalty_with(&x, CollisionJacobian::Exact, Some(&mut exact));
    maze.penalty_with(&x, CollisionJacobian::Exotica, Some(&mut coded));
    // The exact gradient pushes out (+y lowers the penalty): dphi/dy < 0; the coded one has the other sign.
    assert!(exact[1] < 0.0, "{exact:?}");
    assert!(coded[1] > 0.0, "{coded:?}");
    assert_eq!(coded, coded_jacobian(&maze, &x));
    // Without the penetration normal (the ablation) it points out again.
    let mut scaled = [0.0; 6];
    maze.penalty_with(&x, CollisionJacobian::ExoticaScale, Some(&mut scaled));
    for i in 0..6 {
        assert!(
            (scaled[i] + coded[i]).abs() < 1e-12,
            "{scaled:?} vs {coded:?}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// The costs of the authors' problem have the true values and the coded Jacobian's derivatives:
    /// `2 w phi J` and the Gauss-Newton `2 w J J^T`, `J` written out from the contacts here.
    #[test]
    fn the_authors_costs_use_the_coded_jacobian(
        p in prop::collection::vec(-2.5f64..2.5, 3),
        a in prop::collection::vec(-0.4f64..0.4, 3),
        u in prop::collection::vec(0.0f64..5.0, 4),
    ) {
        let maze = Arc::new(Maze::authors());
        let x = DVector::from_vec(state(&p, &a));
        let u = DVector::from_vec(u);
        let task = MazeTask::authors();
        let exact_task = MazeTask::default();
        let problem = quadrotor_maze_problem(x.clone(), Arc::clone(&maze), &task).unwrap();
        let exact_problem = quadrotor_maze_problem(x.clone(), Arc::clone(&maze), &exact_task).unwrap();
        let phi = maze.penalty_value(x.as_slice());
        let j = coded_jacobian(&maze, x.as_slice());
        let mut d = ocp_core::CostDerivatives::zeros(12, 4);
        problem.running()[0].cost.derivatives(&x, &u, &mut d);
        let w = 0.05 * 100.0;
        for r in 0..12 {
            let jr = if r < 6 { j[r] } else { 0.0 };
            prop_assert!((d.lx[r] - 2.0 * w * phi * jr).abs() < 1e-9 * (1.0 + d.lx[r].abs()));
            for c in 0..12 {
                let jc = if c < 6 { j[c] } else { 0.0 };
                prop_assert!((d.lxx[(r, c)] - 2.0 * w * jr * jc).abs() < 1e-9 * (1.0 + d.lxx[(r, c)].abs()));
            }
        }
        // The values are the exact problem's.
        let v = problem.running()[0].cost.value(&x, &u);
        let ve = exact_problem.running()[0].cost.value(&x, &u);
        prop_assert_eq!(v, ve);
        prop_assert_eq!(problem.terminal().value(&x), exact_problem.terminal().value(&x));
    }

    /// Under the floating base's convention the exact distance gradient still matches finite differences
    /// (the attitude derivatives are those of `Rz Ry Rx`).
    #[test]
    fn zyx_distance_gradient_matches_finite_differences(
        p in prop::collection::vec(-2.5f64..2.5, 3),
        a in prop::collection::vec(-0.6f64..0.6, 3),
    ) {
        let maze = Maze::authors();
        prop_assert_eq!(maze.attitude(), AttitudeConvention::Zyx);
        let x = state(&p, &a);
        let mut g = [0.0; 6];
        let phi = maze.penalty(&x, Some(&mut g));
        prop_assume!(maze.clearance([x[0], x[1], x[2]], [x[3], x[4], x[5]], 2.0) > 1e-3 && phi > 0.0);
        for i in 0..6 {
            let fd = |h: f64| {
                let mut xp = x.clone();
                xp[i] += h;
                let mut xm = x.clone();
                xm[i] -= h;
                (maze.penalty(&xp, None) - maze.penalty(&xm, None)) / (2.0 * h)
            };
            let (f1, f2) = (fd(1e-5), fd(1e-6));
            if (f1 - f2).abs() > 1e-5 * (1.0 + f2.abs()) {
                continue; // a non-smooth point
            }
            prop_assert!((g[i] - f2).abs() < 1e-5 * (1.0 + f2.abs()), "dphi/dx[{i}] {} vs {f2}", g[i]);
        }
    }
}

#[test]
fn the_two_conventions_differ_only_with_two_angles() {
    // One angle at a time: Rz Rx Ry and Rz Ry Rx coincide; with roll and pitch together they do not.
    let (zxy, zyx) = (Maze::paper(), Maze::authors());
    for a in [[0.3, 0.0, 0.2], [0.0, 0.3, 0.2]] {
        let (c1, c2) = (
            zxy.clearance([1.0, 0.0, 0.7], a, 2.0),
            zyx.clearance([1.0, 0.0, 0.7], a, 2.0),
        );
        assert!((c1 - c2).abs() < 1e-12, "{a:?}: {c1} vs {c2}");
    }
    let a = [0.5, 0.5, 0.0];
    let (c1, c2) = (
        zxy.clearance([1.0, 0.0, 0.7], a, 2.0),
        zyx.clearance([1.0, 0.0, 0.7], a, 2.0),
    );
    assert!((c1 - c2).abs() > 1e-4, "{c1} vs {c2}");
}

#[test]
fn exoticas_control_jacobian_halves_the_yaw_entries_of_rotors_1_and_2() {
    let exact = Quadrotor::new(QuadrotorParams::default()).unwrap();
    let authors = exact.clone().with_exotica_control_jacobian();
    assert!(authors.has_exotica_control_jacobian() && !exact.has_exotica_control_jacobian());
    let x = DVector::from_vec(vec![
        0.1, -0.2, 0.3, 0.2, -0.1, 0.4, 0.5, -0.3, 0.2, 0.7, -0.4, 0.3,
    ]);
    let u = DVector::from_vec(vec![1.0, 2.0, 1.5, 0.5]);
    // The exact model's Jacobians are exact.
    assert!(check_dynamics(&exact, &x, &u, 1e-6).unwrap().max_error() < 1e-7);
    let (mut fx, mut fu) = (DMatrix::zeros(12, 12), DMatrix::zeros(12, 4));
    let (mut fx_a, mut fu_a) = (DMatrix::zeros(12, 12), DMatrix::zeros(12, 4));
    exact.jacobians(&x, &u, &mut fx, &mut fu);
    authors.jacobians(&x, &u, &mut fx_a, &mut fu_a);
    assert_eq!(fx, fx_a, "the state Jacobian is exact in both");
    let p = QuadrotorParams::default();
    // EXOTica's coded yaw row: 0.909090909090909 km / (L^2 2 m) for rotors 1, 2 and twice that for 3, 4.
    let coded = 0.909_090_909_090_909 * p.km / (p.l * p.l * p.m);
    let expected_yaw = [coded / 2.0, -coded / 2.0, coded, -coded];
    for r in 0..12 {
        for c in 0..4 {
            if r == 11 {
                assert!(
                    (fu_a[(r, c)] - p.dt * expected_yaw[c]).abs() < 1e-12,
                    "yaw row, rotor {}: {} vs {}",
                    c + 1,
                    fu_a[(r, c)],
                    p.dt * expected_yaw[c]
                );
            } else {
                assert_eq!(fu_a[(r, c)], fu[(r, c)], "({r}, {c})");
            }
        }
    }
    // The step is the same.
    let (mut a, mut b) = (DVector::zeros(12), DVector::zeros(12));
    exact.step(&x, &u, &mut a);
    authors.step(&x, &u, &mut b);
    assert_eq!(a, b);
}

#[test]
fn the_authors_problem_has_the_halved_yaw_entries() {
    let maze = Arc::new(Maze::authors());
    let task = MazeTask::authors();
    let x0 = DVector::from_vec(state(&[-1.75, -1.75, -1.75], &[0.0; 3]));
    let problem = quadrotor_maze_problem(x0.clone(), maze, &task).unwrap();
    let u = DVector::from_element(4, 1.22625);
    let (mut fx, mut fu) = (DMatrix::zeros(12, 12), DMatrix::zeros(12, 4));
    problem.running()[0]
        .dynamics
        .jacobians(&x0, &u, &mut fx, &mut fu);
    assert!((fu[(11, 0)] - fu[(11, 2)] / 2.0).abs() < 1e-15);
    assert!((fu[(11, 1)] - fu[(11, 3)] / 2.0).abs() < 1e-15);
}
