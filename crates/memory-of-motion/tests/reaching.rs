//! The humanoid reaching memory: a small run is reproducible from its seed (whatever the threads), holds
//! trajectories above and below the bar from the home pose to the target, and its interaction-mesh
//! features have the expected shape.

use dynamics::ReachingScene;
use memory_of_motion::MomError;
use memory_of_motion::reaching::{
    MeshPoints, ReachingParams, adjusted_rand_index, generate_reaching_memory,
};
use traj_distance::InteractionMesh;

fn small(threads: usize) -> ReachingParams {
    ReachingParams {
        n_trajectories: 12,
        knots: 20,
        seed: 3,
        threads,
        ..ReachingParams::default()
    }
}

#[test]
fn a_small_memory_is_reproducible_and_has_both_sides() {
    let scene = ReachingScene::paper().unwrap();
    let a = generate_reaching_memory(&scene, &small(1)).unwrap();
    let b = generate_reaching_memory(&scene, &small(2)).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.len(), 12);
    assert_eq!(a.q.len(), 12 * 20 * scene.tree().nq());
    let (above, below) = a.side_counts();
    assert!(above > 0 && below > 0, "{above} above, {below} below");
    let mut data = scene.data();
    for i in 0..a.len() {
        let t = a.trajectory(i);
        let nq = a.nq;
        assert_eq!(&t[..nq], scene.home());
        let last = &t[(a.knots - 1) * nq..];
        let hand = scene.hand_position(last, &mut data).unwrap();
        assert!((hand - scene.target()).norm() < 1e-3);
        assert_eq!(scene.bar_side(last, &mut data).unwrap(), Some(a.sides[i]));
        for k in t.chunks_exact(nq) {
            assert!(scene.is_free(k, 0.0, &mut data).unwrap());
        }
    }
    // The truth against itself, and another seed gives another memory.
    let truth = a.side_labels();
    assert_eq!(adjusted_rand_index(&truth, &truth).unwrap(), 1.0);
    let c = generate_reaching_memory(
        &scene,
        &ReachingParams {
            seed: 4,
            ..small(2)
        },
    )
    .unwrap();
    assert_ne!(a.q, c.q);
}

#[test]
fn interaction_mesh_features_have_the_expected_shape() {
    let scene = ReachingScene::paper().unwrap();
    let params = ReachingParams {
        n_trajectories: 3,
        knots: 7,
        ..small(1)
    };
    let memory = generate_reaching_memory(&scene, &params).unwrap();
    let mesh_points = MeshPoints::paper(&scene).unwrap();
    let p = mesh_points.len();
    assert_eq!(p, 12);
    let points = mesh_points.of_memory(&scene, &memory).unwrap();
    assert_eq!(points.len(), 3 * 7 * p * 3);
    let mesh = InteractionMesh::new(p).unwrap();
    let x = mesh.features(&points, 3, 7).unwrap();
    assert_eq!(x.len(), 3 * 7 * 3 * p);
    let with_velocities = InteractionMesh::new(p).unwrap().velocities(5).unwrap();
    let xdx = with_velocities.features(&points, 3, 7).unwrap();
    assert_eq!(xdx.len(), 3 * 7 * 6 * p);
    // The positions come first in each knot.
    assert_eq!(&xdx[..3 * p], &x[..3 * p]);
    assert!(x.iter().all(|v| v.is_finite()));
}

#[test]
fn bad_settings_are_errors() {
    let scene = ReachingScene::paper().unwrap();
    for params in [
        ReachingParams {
            n_trajectories: 0,
            ..small(1)
        },
        ReachingParams {
            knots: 1,
            ..small(1)
        },
        ReachingParams {
            threads: 0,
            ..small(1)
        },
        ReachingParams {
            resolution: -1.0,
            ..small(1)
        },
        ReachingParams {
            goal_margin: f64::NAN,
            ..small(1)
        },
    ] {
        assert!(matches!(
            generate_reaching_memory(&scene, &params),
            Err(MomError::InvalidParam { .. })
        ));
    }
    assert!(matches!(
        adjusted_rand_index(&[0, 1], &[0]),
        Err(MomError::LabelCount { .. })
    ));
}
