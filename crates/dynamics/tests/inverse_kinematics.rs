//! Damped-least-squares IK: convergence from random seeds, joint limits, the two ways past the bar.

use dynamics::{BarSide, DynamicsError, IkSettings, ReachingScene, position_ik};
use ocp_core::nalgebra::Point3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_q(scene: &ReachingScene, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let (lo, hi) = (scene.tree().lower_limits(), scene.tree().upper_limits());
    (0..lo.len())
        .map(|i| rng.random_range(lo[i]..hi[i]))
        .collect()
}

#[test]
fn converges_from_random_seeds_on_reachable_targets() {
    let scene = ReachingScene::paper().unwrap();
    let mut data = scene.data();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let settings = IkSettings::default();
    let (mut converged, trials) = (0, 100);
    for _ in 0..trials {
        // A reachable target: the hand point of a random configuration within the limits.
        let truth = random_q(&scene, &mut rng);
        let target = scene.hand_position(&truth, &mut data).unwrap();
        let seed = random_q(&scene, &mut rng);
        match position_ik(
            scene.tree(),
            scene.hand_link(),
            scene.hand_point(),
            &target,
            &seed,
            &settings,
            &mut data,
        ) {
            Ok(sol) => {
                converged += 1;
                assert!(scene.within_limits(&sol.q));
                let reached = scene.hand_position(&sol.q, &mut data).unwrap();
                assert!((reached - target).norm() < 1e-3);
                assert!(sol.residual <= settings.tolerance);
                assert!((sol.residual - (reached - target).norm()).abs() < 1e-12);
            }
            Err(DynamicsError::IkNotConverged { residual, .. }) => assert!(residual > 0.0),
            Err(e) => panic!("{e}"),
        }
    }
    // Uniform seeds anywhere in the joint box: a few stop at a joint limit's local minimum.
    assert!(converged >= 90, "{converged} of {trials}");
}

#[test]
fn from_the_home_pose_it_reaches_the_target() {
    let scene = ReachingScene::paper().unwrap();
    let mut data = scene.data();
    let sol = position_ik(
        scene.tree(),
        scene.hand_link(),
        scene.hand_point(),
        scene.target(),
        scene.home(),
        &IkSettings::default(),
        &mut data,
    )
    .unwrap();
    let reached = scene.hand_position(&sol.q, &mut data).unwrap();
    assert!((reached - scene.target()).norm() < 1e-3);
}

/// Collision-free IK solutions for the default target that pass the bar on `side`, from seeded random
/// seeds.
pub fn goals(scene: &ReachingScene, side: BarSide, seed: u64, count: usize) -> Vec<Vec<f64>> {
    let mut data = scene.data();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut found = Vec::new();
    for _ in 0..400 {
        let seed = random_q(scene, &mut rng);
        let Ok(sol) = position_ik(
            scene.tree(),
            scene.hand_link(),
            scene.hand_point(),
            scene.target(),
            &seed,
            &IkSettings::default(),
            &mut data,
        ) else {
            continue;
        };
        if scene.bar_side(&sol.q, &mut data).unwrap() == Some(side)
            && scene.is_free(&sol.q, 0.01, &mut data).unwrap()
        {
            found.push(sol.q);
            if found.len() == count {
                break;
            }
        }
    }
    found
}

#[test]
fn the_default_target_is_reached_above_and_below_the_bar() {
    let scene = ReachingScene::paper().unwrap();
    let mut data = scene.data();
    for side in [BarSide::Above, BarSide::Below] {
        let found = goals(&scene, side, 5, 5);
        assert_eq!(found.len(), 5, "{side:?}");
        for q in &found {
            let hand = scene.hand_position(q, &mut data).unwrap();
            assert!((hand - scene.target()).norm() < 1e-3);
            assert!(scene.min_distance(q, &mut data).unwrap() > 0.01);
        }
    }
}

#[test]
fn failures_are_reported() {
    let scene = ReachingScene::paper().unwrap();
    let mut data = scene.data();
    let ik = |target: Point3<f64>, seed: &[f64], settings: IkSettings, data: &mut _| {
        position_ik(
            scene.tree(),
            scene.hand_link(),
            scene.hand_point(),
            &target,
            seed,
            &settings,
            data,
        )
    };
    let far = Point3::new(3.0, 0.0, 0.0);
    match ik(far, scene.home(), IkSettings::default(), &mut data) {
        Err(DynamicsError::IkNotConverged { residual, .. }) => assert!(residual > 1.0),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        ik(
            *scene.target(),
            &scene.home()[..3],
            IkSettings::default(),
            &mut data
        ),
        Err(DynamicsError::Dimension { .. })
    ));
    assert!(matches!(
        ik(
            Point3::new(f64::NAN, 0.0, 0.0),
            scene.home(),
            IkSettings::default(),
            &mut data
        ),
        Err(DynamicsError::InvalidParameter { .. })
    ));
    let bad = IkSettings {
        damping: 0.0,
        ..IkSettings::default()
    };
    assert!(matches!(
        ik(*scene.target(), scene.home(), bad, &mut data),
        Err(DynamicsError::InvalidParameter { .. })
    ));
    // A seed outside the limits is clamped first: the answer is within them.
    let mut seed = scene.home().to_vec();
    seed[8] = 5.0;
    let sol = ik(*scene.target(), &seed, IkSettings::default(), &mut data).unwrap();
    assert!(scene.within_limits(&sol.q));
}
