//! The maze's collision geometry and penalty: known clearances, and gradients against finite differences
//! away from non-smooth points.

use std::sync::Arc;

use dynamics::{Maze, MazeTask, quadrotor_maze_problem};
use ocp_core::finite_diff::check_dynamics;
use ocp_core::nalgebra::DVector;
use ocp_core::{CostDerivatives, TerminalDerivatives};
use proptest::prelude::*;

#[test]
fn known_clearances() {
    let maze = Maze::paper();
    assert!(maze.collides([0.0, 0.0, 0.0], [0.0; 3]));
    assert!(
        maze.collides([3.0, 0.3, 0.0], [0.0; 3]),
        "the body overlaps the x capsule"
    );
    assert!(!maze.collides([1.75, 1.75, 1.75], [0.0; 3]));
    // Body face (z = 0.6 - 0.11) above the x capsule's top (z = 0.4): 0.09 m.
    let c = maze.clearance([1.0, 0.0, 0.6], [0.0; 3], 2.0);
    assert!((c - 0.09).abs() < 1e-6, "{c}");
    // Beside the z capsule, level with nothing else: 1.2 - 0.4 (body) - 0.4 (capsule).
    let c = maze.clearance([1.2, 0.0, 3.0], [0.0; 3], 2.0);
    assert!((c - 0.4).abs() < 1e-6, "{c}");
    // Far away: no obstacle within the margin, no penalty.
    assert_eq!(
        maze.penalty(
            &[3.0, 3.0, 3.0, 0.0, 0.0, 0.0, 0., 0., 0., 0., 0., 0.],
            None
        ),
        0.0
    );
}

fn fd_distance(maze: &Maze, x: &[f64; 6], obstacle: usize, i: usize, h: f64) -> Option<f64> {
    let d = |x: &[f64; 6]| {
        let mut out = Vec::new();
        maze.contacts([x[0], x[1], x[2]], [x[3], x[4], x[5]], 2.0, &mut out);
        out.iter()
            .find(|c| c.obstacle == obstacle)
            .map(|c| c.distance)
    };
    let mut xp = *x;
    xp[i] += h;
    let mut xm = *x;
    xm[i] -= h;
    Some((d(&xp)? - d(&xm)?) / (2.0 * h))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// d distance / d (position, attitude) from the contact normal and witness point equals finite
    /// differences wherever the distance is smooth (finite differences at two step sizes agree).
    #[test]
    fn distance_gradient_matches_finite_differences(
        p in prop::collection::vec(-2.5f64..2.5, 3),
        a in prop::collection::vec(-0.6f64..0.6, 3),
    ) {
        let maze = Maze::paper();
        let x = [p[0], p[1], p[2], a[0], a[1], a[2]];
        let mut contacts = Vec::new();
        maze.contacts([x[0], x[1], x[2]], [x[3], x[4], x[5]], 1.0, &mut contacts);
        for c in contacts.iter().filter(|c| c.distance > 1e-3) {
            for i in 0..6 {
                let (Some(f1), Some(f2)) = (fd_distance(&maze, &x, c.obstacle, i, 1e-5), fd_distance(&maze, &x, c.obstacle, i, 1e-6)) else { continue };
                if (f1 - f2).abs() > 1e-5 {
                    continue; // a non-smooth point (the witness feature changes)
                }
                prop_assert!((c.gradient[i] - f2).abs() < 1e-6, "x = {x:?}, obstacle {}, coordinate {i}: {} vs fd {f2}", c.obstacle, c.gradient[i]);
            }
        }
    }

    /// The penalty's gradient against differences of the exact penalty; the costs' derivatives are
    /// `2 w phi grad(phi)` plus the effort and goal terms, with the Gauss-Newton Hessian; the line-search
    /// value (parry's GJK) agrees with the exact penalty.
    #[test]
    fn maze_cost_gradients(
        p in prop::collection::vec(-2.5f64..2.5, 3),
        a in prop::collection::vec(-0.4f64..0.4, 3),
        v in prop::collection::vec(-1.0f64..1.0, 6),
        u in prop::collection::vec(0.0f64..5.0, 4),
    ) {
        let maze = Arc::new(Maze::paper());
        let mut xv: Vec<f64> = p.clone();
        xv.extend_from_slice(&a);
        xv.extend_from_slice(&v);
        let x = DVector::from_vec(xv);
        let u = DVector::from_vec(u);
        let problem = quadrotor_maze_problem(x.clone(), Arc::clone(&maze), &MazeTask::default()).unwrap();
        prop_assume!(maze.clearance([x[0], x[1], x[2]], [x[3], x[4], x[5]], 2.0) > 1e-3);
        let mut g = [0.0; 6];
        let phi = maze.penalty(x.as_slice(), Some(&mut g));
        prop_assert!((maze.penalty_value(x.as_slice()) - phi).abs() < 1e-6 * (1.0 + phi));
        for i in 0..6 {
            let fd = |h: f64| {
                let mut xp = x.clone();
                xp[i] += h;
                let mut xm = x.clone();
                xm[i] -= h;
                (maze.penalty(xp.as_slice(), None) - maze.penalty(xm.as_slice(), None)) / (2.0 * h)
            };
            let (f1, f2) = (fd(1e-5), fd(1e-6));
            if (f1 - f2).abs() > 1e-5 * (1.0 + f2.abs()) {
                continue; // non-smooth point
            }
            prop_assert!((g[i] - f2).abs() < 1e-5 * (1.0 + f2.abs()), "dphi/dx[{i}] {} vs {f2}", g[i]);
        }
        let running = problem.running()[0].cost.clone();
        let mut d = CostDerivatives::zeros(12, 4);
        running.derivatives(&x, &u, &mut d);
        let mut dt = TerminalDerivatives::zeros(12);
        problem.terminal().derivatives(&x, &mut dt);
        let (w_run, w_term) = (0.05 * 100.0, 100.0);
        for i in 0..12 {
            let gi = if i < 6 { g[i] } else { 0.0 };
            prop_assert!((d.lx[i] - 2.0 * w_run * phi * gi).abs() < 1e-9 * (1.0 + d.lx[i].abs()));
            let goal = [1.75, 1.75, 1.75, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            let expected = 2000.0 * (x[i] - goal[i]) + 2.0 * w_term * phi * gi;
            prop_assert!((dt.lx[i] - expected).abs() < 1e-9 * (1.0 + expected.abs()));
        }
        // Gauss-Newton: the collision part of lxx is 2 w g g^T, symmetric positive semi-definite.
        let hess = dt.lxx.clone() - DVector::from_element(12, 2000.0).map(|v| v).as_slice().iter().enumerate().fold(ocp_core::nalgebra::DMatrix::zeros(12, 12), |mut m, (i, &v)| { m[(i, i)] = v; m });
        prop_assert!((hess.clone() - hess.transpose()).amax() < 1e-9);
        prop_assert!(hess.symmetric_eigenvalues().iter().all(|&e| e > -1e-6));
        // The dynamics are the paper's quadrotor.
        let r = check_dynamics(problem.running()[0].dynamics.as_ref(), &x, &u, 1e-6).unwrap();
        prop_assert!(r.max_error() < 1e-7);
    }
}
