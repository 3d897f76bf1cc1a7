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

/// The golden-section search the exact method replaced (the code of `Maze::visit_contacts` before):
/// `(obstacle, distance, gradient)` of every capsule whose axis stays outside the body.
fn golden_section_contacts(
    position: [f64; 3],
    angles: [f64; 3],
    prediction: f64,
) -> Vec<(usize, f64, [f64; 6])> {
    use parry3d_f64::math::{Pose, Rotation, Vector};
    use parry3d_f64::query::PointQuery;
    use parry3d_f64::shape::Cylinder;
    let body = Cylinder::new(0.11, 0.4);
    let [phi, theta, psi] = angles;
    let rotation = Rotation::from_rotation_z(psi)
        * Rotation::from_rotation_x(phi)
        * Rotation::from_rotation_y(theta)
        * Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2);
    let pose = Pose::from_parts(Vector::from_array(position), rotation);
    // R = Rz Rx Ry and its derivatives, row-major.
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    let mul = |a: [[f64; 3]; 3], b: [[f64; 3]; 3]| {
        let mut c = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
            }
        }
        c
    };
    let rz = [[cp, -sp, 0.0], [sp, cp, 0.0], [0.0, 0.0, 1.0]];
    let rx = [[1.0, 0.0, 0.0], [0.0, cf, -sf], [0.0, sf, cf]];
    let ry = [[ct, 0.0, st], [0.0, 1.0, 0.0], [-st, 0.0, ct]];
    let drz = [[-sp, -cp, 0.0], [cp, -sp, 0.0], [0.0, 0.0, 0.0]];
    let drx = [[0.0, 0.0, 0.0], [0.0, -sf, -cf], [0.0, cf, -sf]];
    let dry = [[-st, 0.0, ct], [0.0, 0.0, 0.0], [-ct, 0.0, -st]];
    let r_mat = mul(mul(rz, rx), ry);
    let dr = [
        mul(mul(rz, drx), ry),
        mul(mul(rz, rx), dry),
        mul(mul(drz, rx), ry),
    ];
    let center = Vector::from_array(position);
    let mut out = Vec::new();
    for (k, (a, b, r)) in Maze::paper().capsules().into_iter().enumerate() {
        let (a, b) = (Vector::from_array(a), Vector::from_array(b));
        let ab = b - a;
        let dist_at = |t: f64| {
            let s = a + ab * t;
            let proj = body.project_point(&pose, s, true);
            (
                s,
                proj.point,
                if proj.is_inside {
                    0.0
                } else {
                    (s - proj.point).length()
                },
            )
        };
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        let golden = 0.5 * (5f64.sqrt() - 1.0);
        let mut x1 = hi - golden * (hi - lo);
        let mut x2 = lo + golden * (hi - lo);
        let (mut f1, mut f2) = (dist_at(x1).2, dist_at(x2).2);
        for _ in 0..80 {
            if f1 <= f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - golden * (hi - lo);
                f1 = dist_at(x1).2;
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + golden * (hi - lo);
                f2 = dist_at(x2).2;
            }
        }
        let (s, p1, axis_dist) = [dist_at(0.0), dist_at(1.0), dist_at(0.5 * (lo + hi))]
            .into_iter()
            .min_by(|u, v| u.2.total_cmp(&v.2))
            .unwrap();
        if axis_dist <= 1e-9 || axis_dist - r >= prediction {
            continue;
        }
        let n = ((s - p1) / axis_dist).to_array();
        let w = (p1 - center).to_array();
        let q: [f64; 3] = std::array::from_fn(|j| (0..3).map(|i| r_mat[i][j] * w[i]).sum());
        let mut gradient = [0.0; 6];
        for i in 0..3 {
            gradient[i] = -n[i];
        }
        for (ax, dra) in dr.iter().enumerate() {
            let v: [f64; 3] = std::array::from_fn(|i| (0..3).map(|j| dra[i][j] * q[j]).sum());
            gradient[3 + ax] = -(n[0] * v[0] + n[1] * v[1] + n[2] * v[2]);
        }
        out.push((k, axis_dist - r, gradient));
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// The exact segment-to-cylinder method gives the golden-section search's distances and gradients on
    /// random poses (where the capsule's axis stays outside the body, the golden-section's domain). The
    /// search locates the minimiser only to about the square root of the machine precision (values are
    /// flat to rounding there), which leaves its witness point, hence its rotation gradients, off by up to
    /// ~2e-7; the exact method agrees with finite differences to ~1e-8 (the test above), so gradients are
    /// compared at 1e-6 and distances (stationary in the minimiser) at 1e-9.
    #[test]
    fn exact_distances_equal_the_golden_section_search(
        p in prop::collection::vec(-2.5f64..2.5, 3),
        a in prop::collection::vec(-0.8f64..0.8, 3),
    ) {
        // Away from the level attitudes where a capsule is exactly parallel or perpendicular to the body
        // axis: there the minimiser is a whole interval and the two methods pick different points of it.
        prop_assume!(a.iter().all(|v| v.abs() > 1e-3));
        let maze = Maze::paper();
        let (position, angles) = ([p[0], p[1], p[2]], [a[0], a[1], a[2]]);
        let mut exact = Vec::new();
        maze.contacts(position, angles, 2.0, &mut exact);
        for (k, d, g) in golden_section_contacts(position, angles, 1.9) {
            let c = exact.iter().find(|c| c.obstacle == k);
            prop_assert!(c.is_some(), "obstacle {k} at distance {d} missing");
            let c = c.unwrap();
            prop_assert!((c.distance - d).abs() < 1e-9, "obstacle {k}: {} vs {d}", c.distance);
            for (i, (a, b)) in c.gradient.iter().zip(&g).enumerate() {
                prop_assert!((a - b).abs() < 1e-6, "obstacle {k} coordinate {i}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn the_penalty_value_is_the_penalty_without_its_gradient() {
    let maze = Maze::paper();
    for (i, x) in [
        [1.0, 0.0, 0.6, 0.0, 0.0, 0.0],
        [1.2, 0.3, 3.0, 0.1, -0.2, 0.3],
        [0.5, 0.7, 0.2, 0.4, 0.1, -0.5],
        [0.2, 0.1, 0.0, 0.0, 0.0, 0.0],
    ]
    .iter()
    .enumerate()
    {
        let mut s = x.to_vec();
        s.extend_from_slice(&[0.0; 6]);
        let mut g = [0.0; 6];
        assert_eq!(
            maze.penalty_value(&s),
            maze.penalty(&s, Some(&mut g)),
            "pose {i}"
        );
    }
}
