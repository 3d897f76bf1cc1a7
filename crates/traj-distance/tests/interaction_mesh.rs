//! Interaction-mesh features: hand-computed values, invariances, velocities and errors.

use proptest::prelude::*;
use traj_distance::{InteractionMesh, TrajDistanceError};

fn assert_close(got: &[f64], expected: &[f64], tol: f64) {
    assert_eq!(got.len(), expected.len(), "lengths differ");
    for (k, (g, e)) in got.iter().zip(expected).enumerate() {
        assert!(
            (g - e).abs() <= tol,
            "entry {k}: got {g}, expected {e} (tolerance {tol})\n got {got:?}\n expected {expected:?}"
        );
    }
}

/// The irregular triangle used below: a 3-4-5 right triangle in the z = 0 plane.
const TRIANGLE: [[f64; 3]; 3] = [[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 4.0, 0.0]];

/// Laplace coordinates of [`TRIANGLE`], by hand. Distances: |p0 p1| = 3, |p0 p2| = 4, |p1 p2| = 5.
/// - point 0: inverse distances 1/3, 1/4, sum 7/12, so w01 = 4/7, w02 = 3/7;
///   L0 = (0,0,0) - 4/7 (3,0,0) - 3/7 (0,4,0) = (-12/7, -12/7, 0).
/// - point 1: inverse distances 1/3 (to p0), 1/5 (to p2), sum 8/15, so w10 = 5/8, w12 = 3/8;
///   L1 = (3,0,0) - 5/8 (0,0,0) - 3/8 (0,4,0) = (3, -3/2, 0).
/// - point 2: inverse distances 1/4 (to p0), 1/5 (to p1), sum 9/20, so w20 = 5/9, w21 = 4/9;
///   L2 = (0,4,0) - 5/9 (0,0,0) - 4/9 (3,0,0) = (-4/3, 4, 0).
const TRIANGLE_L: [f64; 9] = [
    -12.0 / 7.0,
    -12.0 / 7.0,
    0.0,
    3.0,
    -1.5,
    0.0,
    -4.0 / 3.0,
    4.0,
    0.0,
];

#[test]
fn regular_tetrahedron_by_hand() {
    // Vertices of a regular tetrahedron (all edges 2 sqrt 2), centred at the origin: every weight is 1/3, so
    // L_i = p_i - centroid of the other three = p_i - (0 - p_i) / 3 = 4/3 p_i.
    let p = [
        [1.0, 1.0, 1.0],
        [1.0, -1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
    ];
    // L0 = (1,1,1) - ((1,-1,-1) + (-1,1,-1) + (-1,-1,1)) / 3 = (1,1,1) - (-1/3,-1/3,-1/3) = (4/3, 4/3, 4/3), etc.
    let t = 4.0 / 3.0;
    let expected = [t, t, t, t, -t, -t, -t, t, -t, -t, -t, t];
    let mesh = InteractionMesh::new(4).unwrap();
    let mut out = [0.0; 12];
    mesh.laplace_coordinates(&p, &mut out).unwrap();
    assert_close(&out, &expected, 1e-14);
    let mut w = [0.0; 4];
    for i in 0..4 {
        mesh.weights(&p, i, &mut w).unwrap();
        let mut e = [1.0 / 3.0; 4];
        e[i] = 0.0;
        assert_close(&w, &e, 1e-15);
    }
    // Shifted off the origin: L is unchanged.
    let q = p.map(|v| [v[0] + 5.0, v[1] - 2.0, v[2] + 0.5]);
    mesh.laplace_coordinates(&q, &mut out).unwrap();
    assert_close(&out, &expected, 1e-13);
}

#[test]
fn irregular_triangle_by_hand() {
    let mesh = InteractionMesh::new(3).unwrap();
    let mut out = [0.0; 9];
    mesh.laplace_coordinates(&TRIANGLE, &mut out).unwrap();
    assert_close(&out, &TRIANGLE_L, 1e-14);
    let mut w = [0.0; 3];
    mesh.weights(&TRIANGLE, 0, &mut w).unwrap();
    assert_close(&w, &[0.0, 4.0 / 7.0, 3.0 / 7.0], 1e-15);
    mesh.weights(&TRIANGLE, 1, &mut w).unwrap();
    assert_close(&w, &[5.0 / 8.0, 0.0, 3.0 / 8.0], 1e-15);
    mesh.weights(&TRIANGLE, 2, &mut w).unwrap();
    assert_close(&w, &[5.0 / 9.0, 4.0 / 9.0, 0.0], 1e-15);
    // Two points: w = 1, L0 = p0 - p1 = -L1.
    let two = InteractionMesh::new(2).unwrap();
    let mut o2 = [0.0; 6];
    two.laplace_coordinates(&[[1.0, 2.0, 3.0], [0.5, -1.0, 4.0]], &mut o2)
        .unwrap();
    assert_close(&o2, &[0.5, 3.0, -1.0, -0.5, -3.0, 1.0], 0.0);
}

#[test]
fn kept_points_are_selected_in_order_over_the_full_mesh() {
    let mesh = InteractionMesh::new(3)
        .unwrap()
        .keep_points(vec![2, 0])
        .unwrap();
    assert_eq!(mesh.n_kept(), 2);
    assert_eq!(mesh.feature_dim(), 6);
    assert_eq!(mesh.kept_points(), Some(&[2, 0][..]));
    let mut out = [0.0; 6];
    mesh.laplace_coordinates(&TRIANGLE, &mut out).unwrap();
    assert_close(
        &out,
        &[TRIANGLE_L[6..9].to_vec(), TRIANGLE_L[..3].to_vec()].concat(),
        1e-14,
    );
}

/// `P` points in [-10, 10]^3, pairwise at least 0.5 apart (so the comparison below is well conditioned).
fn separated_points() -> impl Strategy<Value = Vec<[f64; 3]>> {
    (2usize..8)
        .prop_flat_map(|p| prop::collection::vec(prop::array::uniform3(-10.0..10.0f64), p))
        .prop_filter("points at least 0.5 apart", |pts| {
            pts.iter().enumerate().all(|(i, a)| {
                pts[..i].iter().all(|b| {
                    let d2: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
                    d2 >= 0.25
                })
            })
        })
}

proptest! {
    #[test]
    fn invariant_to_a_common_translation(
        pts in separated_points(),
        shift in prop::array::uniform3(-100.0..100.0f64),
    ) {
        let mesh = InteractionMesh::new(pts.len()).unwrap();
        let mut a = vec![0.0; 3 * pts.len()];
        let mut b = a.clone();
        mesh.laplace_coordinates(&pts, &mut a).unwrap();
        let moved: Vec<[f64; 3]> =
            pts.iter().map(|p| [p[0] + shift[0], p[1] + shift[1], p[2] + shift[2]]).collect();
        mesh.laplace_coordinates(&moved, &mut b).unwrap();
        for (x, y) in a.iter().zip(&b) {
            prop_assert!((x - y).abs() <= 1e-9, "{x} vs {y}");
        }
    }

    #[test]
    fn weights_invariant_and_coordinates_linear_under_common_scaling(
        pts in separated_points(),
        log_s in -3.0..3.0f64,
    ) {
        let s = 10f64.powf(log_s);
        let n = pts.len();
        let mesh = InteractionMesh::new(n).unwrap();
        let scaled: Vec<[f64; 3]> = pts.iter().map(|p| p.map(|v| v * s)).collect();
        let mut w = vec![0.0; n];
        let mut ws = w.clone();
        for i in 0..n {
            mesh.weights(&pts, i, &mut w).unwrap();
            mesh.weights(&scaled, i, &mut ws).unwrap();
            prop_assert!((w.iter().sum::<f64>() - 1.0).abs() <= 1e-12);
            for (x, y) in w.iter().zip(&ws) {
                prop_assert!((x - y).abs() <= 1e-12, "weight {x} vs {y}");
            }
        }
        let mut a = vec![0.0; 3 * n];
        let mut b = a.clone();
        mesh.laplace_coordinates(&pts, &mut a).unwrap();
        mesh.laplace_coordinates(&scaled, &mut b).unwrap();
        for (x, y) in a.iter().zip(&b) {
            prop_assert!((s * x - y).abs() <= 1e-11 * s, "{} vs {y}", s * x);
        }
    }
}

#[test]
fn features_match_single_knot_and_thread_count() {
    // 3 trajectories x 5 knots x 4 points, a smooth deterministic motion.
    let (n, t, p) = (3, 5, 4);
    let mut data = Vec::new();
    for i in 0..n {
        for k in 0..t {
            for j in 0..p {
                let u = (i * 31 + k * 7 + j * 3) as f64;
                data.extend([u.sin() + j as f64, u.cos(), (0.3 * u).sin() - j as f64]);
            }
        }
    }
    let mesh = InteractionMesh::new(p)
        .unwrap()
        .keep_points(vec![3, 1])
        .unwrap();
    let f = mesh.features(&data, n, t).unwrap();
    assert_eq!(f.len(), n * t * 6);
    let mut one = [0.0; 6];
    for i in 0..n {
        for k in 0..t {
            let start = (i * t + k) * p * 3;
            let pts: Vec<[f64; 3]> = data[start..start + 3 * p]
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect();
            mesh.laplace_coordinates(&pts, &mut one).unwrap();
            assert_eq!(&f[(i * t + k) * 6..(i * t + k + 1) * 6], &one);
        }
    }
    let vel = mesh.clone().velocities(3).unwrap();
    let a = vel.features(&data, n, t).unwrap();
    let b = vel.n_threads(2).unwrap().features(&data, n, t).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.len(), n * t * 12);
    // The position part is the same with and without velocities.
    for r in 0..n * t {
        assert_eq!(&a[r * 12..r * 12 + 6], &f[r * 6..r * 6 + 6]);
    }
    // No trajectories: empty output.
    assert!(mesh.features(&[], 0, t).unwrap().is_empty());
}

#[test]
fn constant_velocity_points_give_constant_laplace_velocity() {
    // p_i(k) = (1 + c k) q_i: every point moves at the constant velocity c q_i, and L_i(k) = (1 + c k) L_i(q) is
    // linear in k, so its velocity is c L_i(q) per knot, exactly at every knot (central differences of a linear
    // function are exact, the box filter of a constant is that constant); at the ends the one-sided differences
    // and truncated windows keep it exact too.
    let c = 0.1;
    let (t, p) = (9, 3);
    let mut data = Vec::new();
    for k in 0..t {
        for q in TRIANGLE {
            data.extend(q.map(|v| v * (1.0 + c * k as f64)));
        }
    }
    for width in [1, 3, 5] {
        let mesh = InteractionMesh::new(p).unwrap().velocities(width).unwrap();
        assert_eq!(mesh.feature_dim(), 18);
        let f = mesh.features(&data, 1, t).unwrap();
        let v: Vec<f64> = TRIANGLE_L.iter().map(|l| c * l).collect();
        for k in 0..t {
            let row = &f[k * 18..(k + 1) * 18];
            let pos: Vec<f64> = TRIANGLE_L
                .iter()
                .map(|l| l * (1.0 + c * k as f64))
                .collect();
            assert_close(&row[..9], &pos, 1e-12);
            assert_close(&row[9..], &v, 1e-12);
        }
    }
}

#[test]
fn velocity_edge_convention_by_hand() {
    // Two points: L0 = p0 - p1 = (k^2, -1, 0) over knots k = 0..4, i.e. x = 0, 1, 4, 9, 16, and L1 = -L0.
    // Raw differences: v0 = 1 - 0 = 1 (one-sided), v1 = (4 - 0)/2 = 2, v2 = (9 - 1)/2 = 4, v3 = (16 - 4)/2 = 6,
    // v4 = 16 - 9 = 7 (one-sided).
    // Box of width 3, truncated at the ends: V0 = (1 + 2)/2 = 1.5, V1 = (1 + 2 + 4)/3 = 7/3, V2 = (2 + 4 + 6)/3 = 4,
    // V3 = (4 + 6 + 7)/3 = 17/3, V4 = (6 + 7)/2 = 6.5.
    let mut data = Vec::new();
    for k in 0..5 {
        let x = (k * k) as f64;
        data.extend([x, 0.0, 0.0, 0.0, 1.0, 0.0]);
    }
    let expected_raw = [1.0, 2.0, 4.0, 6.0, 7.0];
    let expected_w3 = [1.5, 7.0 / 3.0, 4.0, 17.0 / 3.0, 6.5];
    // Width 7 covers everything: at k the window is [k - 3, k + 3] within [0, 4].
    // V0 = (1+2+4+6)/4 = 13/4, V1 = 20/5 = 4, V2 = 20/5 = 4, V3 = 20/5 = 4, V4 = (2+4+6+7)/4 = 19/4.
    let expected_w7 = [3.25, 4.0, 4.0, 4.0, 4.75];
    for (width, expected) in [(1, expected_raw), (3, expected_w3), (7, expected_w7)] {
        let mesh = InteractionMesh::new(2).unwrap().velocities(width).unwrap();
        let f = mesh.features(&data, 1, 5).unwrap();
        for k in 0..5 {
            let row = &f[k * 12..(k + 1) * 12];
            let x = (k * k) as f64;
            assert_close(&row[..6], &[x, -1.0, 0.0, -x, 1.0, 0.0], 0.0);
            let e = expected[k];
            assert_close(&row[6..], &[e, 0.0, 0.0, -e, 0.0, 0.0], 1e-14);
        }
    }
}

#[test]
fn invalid_settings_are_rejected() {
    for p in [0, 1] {
        assert!(matches!(
            InteractionMesh::new(p),
            Err(TrajDistanceError::InvalidOption {
                name: "n_points",
                ..
            })
        ));
    }
    let m = InteractionMesh::new(3).unwrap();
    for keep in [vec![], vec![3], vec![0, 0]] {
        assert!(matches!(
            m.clone().keep_points(keep),
            Err(TrajDistanceError::InvalidOption {
                name: "keep_points",
                ..
            })
        ));
    }
    for w in [0, 2, 4] {
        assert!(m.clone().velocities(w).is_err());
    }
    assert!(m.clone().n_threads(0).is_err());
}

#[test]
fn wrong_lengths_are_rejected() {
    let m = InteractionMesh::new(3).unwrap();
    let mut out = [0.0; 9];
    assert_eq!(
        m.laplace_coordinates(&TRIANGLE[..2], &mut out),
        Err(TrajDistanceError::BufferLength {
            what: "points",
            expected: 3,
            got: 2
        })
    );
    assert_eq!(
        m.laplace_coordinates(&TRIANGLE, &mut out[..8]),
        Err(TrajDistanceError::BufferLength {
            what: "out",
            expected: 9,
            got: 8
        })
    );
    let mut w = [0.0; 2];
    assert!(matches!(
        m.weights(&TRIANGLE, 0, &mut w),
        Err(TrajDistanceError::BufferLength { what: "out", .. })
    ));
    let mut w = [0.0; 3];
    assert!(matches!(
        m.weights(&TRIANGLE, 3, &mut w),
        Err(TrajDistanceError::InvalidOption { name: "i", .. })
    ));
    let data = vec![0.5; 2 * 4 * 9 - 1];
    assert_eq!(
        m.features(&data, 2, 4),
        Err(TrajDistanceError::LengthMismatch {
            n_trajectories: 2,
            n_knots: 4,
            n_dims: 9,
            expected: 72,
            got: 71,
        })
    );
    assert!(matches!(
        m.features(&data, usize::MAX, 4),
        Err(TrajDistanceError::LengthMismatch { .. })
    ));
    // Velocities need two knots.
    let one_knot: Vec<f64> = TRIANGLE.as_flattened().to_vec();
    assert!(m.features(&one_knot, 1, 1).is_ok());
    assert_eq!(
        m.clone().velocities(1).unwrap().features(&one_knot, 1, 1),
        Err(TrajDistanceError::TooFewKnots {
            trajectory: 0,
            n_knots: 1
        })
    );
}

/// Two trajectories of three knots of the triangle, translated per knot.
fn triangle_set() -> Vec<f64> {
    let mut data = Vec::new();
    for i in 0..2 {
        for k in 0..3 {
            for q in TRIANGLE {
                data.extend([q[0] + k as f64, q[1] + i as f64, q[2]]);
            }
        }
    }
    data
}

#[test]
fn non_finite_coordinates_are_rejected() {
    let m = InteractionMesh::new(3).unwrap();
    let mut out = [0.0; 9];
    let mut p = TRIANGLE;
    p[2][1] = f64::NAN;
    assert!(matches!(
        m.laplace_coordinates(&p, &mut out),
        Err(TrajDistanceError::NonFinite {
            trajectory: 0,
            knot: 0,
            dim: 7,
            ..
        })
    ));
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut data = triangle_set();
        // Trajectory 1, knot 2, point 1, axis 2.
        data[(3 + 2) * 9 + 3 + 2] = bad;
        match m.features(&data, 2, 3) {
            Err(TrajDistanceError::NonFinite {
                trajectory: 1,
                knot: 2,
                dim: 5,
                value,
            }) => {
                assert!(value.is_nan() == bad.is_nan());
            }
            other => panic!("unexpected {other:?}"),
        }
    }
}

#[test]
fn coincident_points_are_an_error_naming_them() {
    let m = InteractionMesh::new(3).unwrap();
    let mut out = [0.0; 9];
    let p = [[1.0, 2.0, 3.0], [0.0, 0.0, 0.0], [1.0, 2.0, 3.0]];
    assert_eq!(
        m.laplace_coordinates(&p, &mut out),
        Err(TrajDistanceError::CoincidentPoints {
            trajectory: 0,
            knot: 0,
            i: 0,
            j: 2
        })
    );
    // Kept or not, any coincident pair is refused (the mesh is over all points).
    let keep0 = m.clone().keep_points(vec![1]).unwrap();
    let mut o3 = [0.0; 3];
    assert!(keep0.laplace_coordinates(&p, &mut o3).is_err());
    let mut w = [0.0; 3];
    assert!(m.weights(&p, 1, &mut w).is_err());
    // In a set: trajectory 1, knot 1, points 1 and 2 (-0.0 equals 0.0); a later one in trajectory 1, knot 2 is
    // not the one reported.
    let mut data = triangle_set();
    let base = (3 + 1) * 9;
    let p1: Vec<f64> = data[base + 3..base + 6].to_vec();
    data[base + 6..base + 9].copy_from_slice(&p1);
    data[base + 8] = -0.0;
    let base2 = (3 + 2) * 9;
    let p0: Vec<f64> = data[base2..base2 + 3].to_vec();
    data[base2 + 3..base2 + 6].copy_from_slice(&p0);
    for threads in [1, 2] {
        let mt = m.clone().n_threads(threads).unwrap();
        let e = mt.features(&data, 2, 3).unwrap_err();
        assert_eq!(
            e,
            TrajDistanceError::CoincidentPoints {
                trajectory: 1,
                knot: 1,
                i: 1,
                j: 2
            }
        );
        assert!(
            e.to_string()
                .contains("points 1 and 2 coincide at trajectory 1, knot 1")
        );
    }
}

#[test]
fn nearly_coincident_and_far_points_stay_finite() {
    let m = InteractionMesh::new(3).unwrap();
    let mut out = [0.0; 9];
    let p = [[0.0, 0.0, 0.0], [1e-300, 0.0, 0.0], [1.0, 0.0, 0.0]];
    m.laplace_coordinates(&p, &mut out).unwrap();
    assert!(out.iter().all(|v| v.is_finite()));
    let p = [[0.0, 0.0, 0.0], [1e300, 0.0, 0.0], [0.0, 1e300, 0.0]];
    m.laplace_coordinates(&p, &mut out).unwrap();
    assert!(out.iter().all(|v| v.is_finite()));
}

#[test]
fn settings_round_trip_through_serde_and_are_revalidated() {
    let m = InteractionMesh::new(4)
        .unwrap()
        .keep_points(vec![3, 0])
        .unwrap()
        .velocities(5)
        .unwrap()
        .n_threads(2)
        .unwrap();
    let json = serde_json::to_string(&m).unwrap();
    let back: InteractionMesh = serde_json::from_str(&json).unwrap();
    assert_eq!(back, m);
    let bad = r#"{"n_points":1,"keep":null,"velocity_box_width":null,"n_threads":1}"#;
    assert!(serde_json::from_str::<InteractionMesh>(bad).is_err());
    let bad = r#"{"n_points":3,"keep":[5],"velocity_box_width":null,"n_threads":1}"#;
    assert!(serde_json::from_str::<InteractionMesh>(bad).is_err());
    let bad = r#"{"n_points":3,"keep":null,"velocity_box_width":2,"n_threads":1}"#;
    assert!(serde_json::from_str::<InteractionMesh>(bad).is_err());
}
