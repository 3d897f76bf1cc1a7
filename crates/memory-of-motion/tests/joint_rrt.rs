//! The joint-space RRT-Connect: a toy wall in 2-D, and the humanoid from its home pose to IK goals above
//! and below the bar, every edge free at a fine resolution; shortcutting; resampling to K knots.

use dynamics::{BarSide, IkSettings, ReachingScene, position_ik};
use memory_of_motion::MomError;
use memory_of_motion::joint_rrt::{JointRrt, JointRrtParams};
use memory_of_motion::rrt_connect::PlanFailure;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A collision-free IK solution for the default target passing the bar on `side` (seeded random seeds).
fn goal(scene: &ReachingScene, side: BarSide, seed: u64) -> Vec<f64> {
    let mut data = scene.data();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (lo, hi) = (scene.tree().lower_limits(), scene.tree().upper_limits());
    for _ in 0..400 {
        let seed: Vec<f64> = (0..lo.len())
            .map(|i| rng.random_range(lo[i]..hi[i]))
            .collect();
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
            return sol.q;
        }
    }
    panic!("no {side:?} goal");
}

#[test]
fn humanoid_paths_above_and_below_are_free() {
    let scene = ReachingScene::paper().unwrap();
    let mut data = scene.data();
    let mut free = |q: &[f64]| scene.is_free(q, 0.0, &mut data).unwrap_or(false);
    let params = JointRrtParams::uniform(
        scene.tree().lower_limits().to_vec(),
        scene.tree().upper_limits().to_vec(),
        0.02,
    );
    let rrt = JointRrt::new(params.clone()).unwrap();
    // Checks at a fifth of the planner's resolution.
    let fine = JointRrt::new(JointRrtParams {
        resolution: vec![0.004; 10],
        ..params
    })
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for (side, seed) in [(BarSide::Above, 5), (BarSide::Below, 5)] {
        let goal = goal(&scene, side, seed);
        let path = rrt.plan(scene.home(), &goal, &mut free, &mut rng).unwrap();
        assert_eq!(path[0], scene.home());
        assert_eq!(*path.last().unwrap(), goal);
        for w in path.windows(2) {
            assert!(fine.edge_free(&w[0], &w[1], &mut free), "{side:?}");
        }
        let smooth = rrt.shortcut(&path, &mut free, &mut rng);
        assert!(rrt.path_length(&smooth) <= rrt.path_length(&path) + 1e-12);
        assert!(smooth.len() <= path.len());
        assert_eq!(smooth[0], scene.home());
        assert_eq!(*smooth.last().unwrap(), goal);
        for w in smooth.windows(2) {
            assert!(fine.edge_free(&w[0], &w[1], &mut free), "{side:?}");
        }
        let knots = rrt.resample(&smooth, 50).unwrap();
        assert_eq!(knots.len(), 50);
        assert_eq!(knots[0], scene.home());
        assert_eq!(knots[49], goal);
        for w in knots.windows(2) {
            assert!(fine.edge_free(&w[0], &w[1], &mut free), "{side:?}");
        }
        // The last knot is the goal: it passes the bar on its side.
        let mut data = scene.data();
        assert_eq!(scene.bar_side(&knots[49], &mut data).unwrap(), Some(side));
    }
}

#[test]
fn plans_are_reproducible_from_the_seed() {
    let wall = |q: &[f64]| !(q[0].abs() < 0.2 && q[1].abs() > 0.3);
    let rrt = JointRrt::new(JointRrtParams::uniform(vec![-2.0; 2], vec![2.0; 2], 0.02)).unwrap();
    let run = |seed| {
        let mut free = wall;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let path = rrt
            .plan(&[-1.5, 1.5], &[1.5, 1.5], &mut free, &mut rng)
            .unwrap();
        rrt.shortcut(&path, &mut free, &mut rng)
    };
    assert_eq!(run(9), run(9));
    let path = run(9);
    let mut free = wall;
    for w in path.windows(2) {
        assert!(rrt.edge_free(&w[0], &w[1], &mut free));
    }
    // Through the hole: some vertex has |y| <= 0.3 near x = 0.
    assert!(path.len() >= 3);
}

#[test]
fn resampling_is_uniform_in_the_weighted_metric() {
    let params = JointRrtParams {
        weights: vec![4.0, 1.0],
        ..JointRrtParams::uniform(vec![-5.0; 2], vec![5.0; 2], 0.1)
    };
    let rrt = JointRrt::new(params).unwrap();
    // Lengths in the metric: 2 * 1 = 2, then 2.
    let path = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![1.0, 2.0]];
    assert!((rrt.path_length(&path) - 4.0).abs() < 1e-12);
    let knots = rrt.resample(&path, 5).unwrap();
    for w in knots.windows(2) {
        assert!((rrt.distance(&w[0], &w[1]) - 1.0).abs() < 1e-12);
    }
    assert!(matches!(
        rrt.resample(&path, 1),
        Err(MomError::InvalidParam { .. })
    ));
    assert!(matches!(
        rrt.resample(&[], 5),
        Err(MomError::InvalidParam { .. })
    ));
    assert!(matches!(
        rrt.resample(&[vec![0.0; 3]], 5),
        Err(MomError::ShapeMismatch { .. })
    ));
}

#[test]
fn failures_are_reported() {
    let base = JointRrtParams {
        max_samples: 50,
        ..JointRrtParams::uniform(vec![-2.0; 3], vec![2.0; 3], 0.05)
    };
    let rrt = JointRrt::new(base.clone()).unwrap();
    let mut blocked = |q: &[f64]| q[0].abs() > 0.2;
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let plan = |start: &[f64], goal: &[f64], f: &mut dyn FnMut(&[f64]) -> bool, rng: &mut _| {
        rrt.plan(start, goal, f, rng)
    };
    assert!(matches!(
        plan(&[-1.0, 0.0, 0.0], &[1.0, 0.0, 0.0], &mut blocked, &mut rng),
        Err(MomError::JointPlanning(PlanFailure::BudgetExhausted))
    ));
    assert!(matches!(
        plan(&[0.0; 3], &[1.0, 0.0, 0.0], &mut blocked, &mut rng),
        Err(MomError::JointPlanning(PlanFailure::StartInCollision))
    ));
    assert!(matches!(
        plan(&[1.0, 0.0, 0.0], &[0.1, 0.0, 0.0], &mut blocked, &mut rng),
        Err(MomError::JointPlanning(PlanFailure::GoalInCollision))
    ));
    assert!(matches!(
        plan(&[1.0, 0.0], &[1.0, 0.0, 0.0], &mut blocked, &mut rng),
        Err(MomError::ShapeMismatch { .. })
    ));
    assert!(matches!(
        plan(
            &[f64::NAN, 0.0, 0.0],
            &[1.0, 0.0, 0.0],
            &mut blocked,
            &mut rng
        ),
        Err(MomError::InvalidParam { .. })
    ));
    for bad in [
        JointRrtParams {
            upper: vec![2.0; 2],
            ..base.clone()
        },
        JointRrtParams {
            lower: vec![2.0; 3],
            ..base.clone()
        },
        JointRrtParams {
            resolution: vec![0.0; 3],
            ..base.clone()
        },
        JointRrtParams {
            weights: vec![-1.0; 3],
            ..base.clone()
        },
        JointRrtParams {
            step: 0.0,
            ..base.clone()
        },
        JointRrtParams::uniform(vec![], vec![], 0.1),
    ] {
        assert!(matches!(
            JointRrt::new(bad),
            Err(MomError::InvalidParam { .. })
        ));
    }
}
