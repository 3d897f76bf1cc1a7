//! The humanoid reaching scene: the robot as designed, collision-free home, collisions where there should
//! be, distances against closed forms, gradients against finite differences.

use dynamics::{
    Bar, BarSide, DynamicsError, HUMANOID_UPPER_BODY_URDF, IkSettings, KinematicTree, Obstacle,
    ReachingScene, UrdfModel, position_ik,
};
use ocp_core::nalgebra::{Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn the_urdf_is_as_designed() {
    let model = UrdfModel::parse(HUMANOID_UPPER_BODY_URDF).unwrap();
    // The embedded text is the shipped file.
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../datasets/humanoid/humanoid_upper_body.urdf"
    );
    assert_eq!(UrdfModel::from_file(path).unwrap(), model);
    assert_eq!(model.root_link().name, "pelvis");
    let tree = KinematicTree::from_urdf(&model);
    assert_eq!((tree.nlinks(), tree.nq()), (12, 10));
    let joints = [
        "torsoYaw",
        "torsoPitch",
        "torsoRoll",
        "rightShoulderPitch",
        "rightShoulderRoll",
        "rightShoulderYaw",
        "rightElbowPitch",
        "rightForearmYaw",
        "rightWristRoll",
        "rightWristPitch",
    ];
    assert_eq!(tree.joint_names(), joints);
    for (i, (lo, hi)) in tree
        .lower_limits()
        .iter()
        .zip(tree.upper_limits())
        .enumerate()
    {
        assert!(lo < hi && lo.is_finite() && hi.is_finite(), "joint {i}");
    }
    assert_eq!(tree.lower_limits()[6], -0.12);
    assert_eq!(tree.upper_limits()[6], 2.174);
    let scene = ReachingScene::paper().unwrap();
    let names: Vec<&str> = scene.bodies().iter().map(|b| b.name.as_str()).collect();
    assert_eq!(
        names,
        ["pelvis", "torso", "head", "upper_arm", "forearm", "hand"]
    );
    assert_eq!(scene.arm_bodies(), [3, 4, 5]);
    // The upper arm and the torso share the shoulder: not checked against each other.
    assert!(!scene.self_pairs().contains(&(3, 1)));
    assert_eq!(scene.self_pairs().len(), 8);
    // The shoulder: torsoPitch + torsoRoll + rightShoulderPitch + rightShoulderRoll offsets. Arm lengths:
    // shoulder to elbow 0.33 m, elbow to wrist 0.287 m (the elbow offset cancels).
    let mut data = scene.data();
    tree.forward_kinematics(&[0.0; 10], &mut data).unwrap();
    let at = |name: &str| {
        data.poses()[tree.link_index(name).unwrap()]
            .translation
            .vector
    };
    let shoulder = at("rightShoulderRollLink");
    assert!((shoulder - Vector3::new(0.042 - 0.032, -0.258 - 0.06, 0.020 + 0.289)).norm() < 1e-12);
    assert!((at("rightForearmLink") - shoulder - Vector3::new(0.0, -0.33, 0.0)).norm() < 1e-12);
    assert!(
        (at("rightPalm") - at("rightForearmLink") - Vector3::new(0.0, -0.287, 0.0)).norm() < 1e-12
    );
}

#[test]
fn the_home_pose_is_free_and_in_front_of_the_bar() {
    let scene = ReachingScene::paper().unwrap();
    let mut data = scene.data();
    assert!(scene.within_limits(scene.home()));
    assert!(scene.is_free(scene.home(), 0.0, &mut data).unwrap());
    assert!(scene.min_distance(scene.home(), &mut data).unwrap() > 0.1);
    assert_eq!(scene.bar_side(scene.home(), &mut data).unwrap(), None);
    let hand = scene.hand_position(scene.home(), &mut data).unwrap();
    assert!(hand.x < scene.bar().a.x);
}

#[test]
fn the_forearm_through_the_bar_collides() {
    let scene = ReachingScene::paper().unwrap();
    let tree = scene.tree();
    let forearm = tree.link_index("rightForearmLink").unwrap();
    let mut data = scene.data();
    // Put the forearm capsule's centre on the bar's axis.
    let on_bar = Point3::new(0.35, -0.32, 0.25);
    let sol = position_ik(
        tree,
        forearm,
        &Point3::new(0.0, -0.15, 0.0),
        &on_bar,
        scene.home(),
        &IkSettings::default(),
        &mut data,
    )
    .unwrap();
    assert!(!scene.is_free(&sol.q, 0.0, &mut data).unwrap());
    let mut out = Vec::new();
    scene.proximities(&sol.q, &mut data, &mut out).unwrap();
    let forearm_bar = out
        .iter()
        .find(|p| p.body == 4 && p.other == Obstacle::Bar)
        .unwrap();
    // Axis on axis: at least the smaller radius deep.
    assert!(forearm_bar.distance < -0.025, "{forearm_bar:?}");
    // A joint out of its range is not free either, and a wrong length is an error.
    let mut q = scene.home().to_vec();
    q[6] = 3.0;
    assert!(!scene.is_free(&q, 0.0, &mut data).unwrap());
    assert!(matches!(
        scene.is_free(&q[..9], 0.0, &mut data),
        Err(DynamicsError::Dimension { .. })
    ));
}

/// A one-joint robot: a fixed base capsule along z; a link on a prismatic joint along x carrying a small
/// capsule far above (so that the arm's link is not adjacent to the base), and the arm link fixed to it,
/// whose capsule lies along y; the bar along z at x = 2.
fn two_capsules() -> ReachingScene {
    let urdf = r#"
<robot name="two">
  <link name="base"><collision><geometry><capsule radius="0.1" length="1.0"/></geometry></collision></link>
  <link name="mid">
    <collision><origin xyz="0 0 5"/><geometry><capsule radius="0.1" length="0.1"/></geometry></collision>
  </link>
  <link name="arm">
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><capsule radius="0.2" length="0.4"/></geometry></collision>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="base"/> <child link="mid"/> <axis xyz="1 0 0"/>
    <limit lower="-5" upper="5" velocity="1" effort="1"/>
  </joint>
  <joint name="arm_mount" type="fixed"><parent link="mid"/> <child link="arm"/></joint>
</robot>"#;
    let model = UrdfModel::parse(urdf).unwrap();
    let bar = Bar {
        a: Point3::new(2.0, 0.0, -1.0),
        b: Point3::new(2.0, 0.0, 1.0),
        radius: 0.05,
    };
    ReachingScene::new(
        &model,
        "arm",
        "arm",
        Point3::origin(),
        bar,
        Point3::new(1.0, 0.0, 0.0),
        vec![1.0],
    )
    .unwrap()
}

#[test]
fn distances_match_closed_forms() {
    let scene = two_capsules();
    let mut data = scene.data();
    assert_eq!(scene.arm_bodies(), [2]);
    // The arm against the base; not against `mid`, the nearest body up the tree.
    assert_eq!(scene.self_pairs(), [(2, 0)]);
    let mut out = Vec::new();
    // x = 0 and x = 2: crossing axes (the contact query's EPA); the others: closest points of the axes.
    for x in [1.0, 0.5, 0.25, 0.1, 0.0, -0.7, 1.9, 2.0, 2.1] {
        scene.proximities(&[x], &mut data, &mut out).unwrap();
        // Body 2 (axis along y through (x, 0, 0)) against the bar (axis along z through (2, 0, 0)) and
        // against the base (axis along z through the origin): crossing axes, |dx| apart.
        let bar = out
            .iter()
            .find(|p| p.body == 2 && p.other == Obstacle::Bar)
            .unwrap();
        let base = out
            .iter()
            .find(|p| p.body == 2 && p.other == Obstacle::Body(0))
            .unwrap();
        let expect_bar = (2.0 - x).abs() - 0.25;
        let expect_base = x.abs() - 0.3;
        assert!((bar.distance - expect_bar).abs() < 1e-6, "{x}: {bar:?}");
        assert!((base.distance - expect_base).abs() < 1e-6, "{x}: {base:?}");
        for p in [bar, base] {
            // The witness points are the distance apart along the normal.
            let gap = p.point_on_other - p.point_on_body;
            assert!((gap.dot(&p.normal) - p.distance).abs() < 1e-6, "{x}: {p:?}");
            assert!((p.normal.norm() - 1.0).abs() < 1e-9);
        }
        // The normal points from the body towards the other shape, along x.
        if x == 2.0 {
            assert!((bar.normal.x.abs() - 1.0).abs() < 1e-6, "{bar:?}");
        } else {
            assert!((bar.normal.x - (2.0 - x).signum()).abs() < 1e-6, "{bar:?}");
        }
    }
    // The base (fixed, at the origin) also sees the bar: 2 - 0.15.
    scene.proximities(&[1.0], &mut data, &mut out).unwrap();
    let base_bar = out
        .iter()
        .find(|p| p.body == 0 && p.other == Obstacle::Bar)
        .unwrap();
    assert!((base_bar.distance - 1.85).abs() < 1e-6);
}

#[test]
fn distance_gradients_match_finite_differences() {
    let scene = ReachingScene::paper().unwrap();
    let (lo, hi) = (scene.tree().lower_limits(), scene.tree().upper_limits());
    let mut data = scene.data();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut out = Vec::new();
    let mut shifted = Vec::new();
    let mut grad = vec![0.0; 10];
    // Central differences with a step well above GJK's termination tolerance.
    let h = 1e-4;
    let mut checked = 0;
    while checked < 20 {
        let q: Vec<f64> = (0..10).map(|i| rng.random_range(lo[i]..hi[i])).collect();
        scene.proximities(&q, &mut data, &mut out).unwrap();
        for (k, p) in out.iter().enumerate() {
            // Skip the pelvis (fixed) against the bar: its gradient is zero.
            if p.body == 0 {
                continue;
            }
            scene
                .distance_gradient(&q, p, &mut data, &mut grad)
                .unwrap();
            for j in 0..10 {
                let mut qp = q.clone();
                qp[j] += h;
                scene.proximities(&qp, &mut data, &mut shifted).unwrap();
                let mut qm = q.clone();
                qm[j] -= h;
                let plus = shifted[k].distance;
                scene.proximities(&qm, &mut data, &mut shifted).unwrap();
                let fd = (plus - shifted[k].distance) / (2.0 * h);
                assert!(
                    (fd - grad[j]).abs() < 1e-4 * (1.0 + fd.abs()),
                    "pair {k} joint {j}: {fd} vs {}",
                    grad[j]
                );
            }
            checked += 1;
        }
    }
}

#[test]
fn the_bar_side_is_read_from_the_crossing() {
    let scene = ReachingScene::paper().unwrap();
    let mut data = scene.data();
    // The arm lowered from the T-pose by the roll (1.266) and swung forward by the pitch (-1.6): straight
    // ahead, slightly rising, it crosses the bar's plane above it (the hand at z = 0.33 m).
    let mut q = vec![0.0; 10];
    q[4] = 1.266;
    q[3] = -1.6;
    let hand = scene.hand_position(&q, &mut data).unwrap();
    assert!(hand.x > 0.35 && hand.z > 0.25, "{hand:?}");
    assert_eq!(scene.bar_side(&q, &mut data).unwrap(), Some(BarSide::Above));
    // Pitched less (-0.9), it points down and forward and crosses below (the hand at z = -0.10 m).
    q[3] = -0.9;
    let hand = scene.hand_position(&q, &mut data).unwrap();
    assert!(hand.x > 0.35 && hand.z < 0.25, "{hand:?}");
    assert_eq!(scene.bar_side(&q, &mut data).unwrap(), Some(BarSide::Below));
}

#[test]
fn bad_scenes_are_errors() {
    let model = UrdfModel::parse(HUMANOID_UPPER_BODY_URDF).unwrap();
    let scene = ReachingScene::paper().unwrap();
    let bar = *scene.bar();
    let build = |model: &UrdfModel, arm: &str, hand: &str, home: Vec<f64>| {
        ReachingScene::new(
            model,
            arm,
            hand,
            Point3::origin(),
            bar,
            *scene.target(),
            home,
        )
    };
    assert!(matches!(
        build(&model, "nowhere", "rightPalm", vec![0.0; 10]),
        Err(DynamicsError::Urdf { .. })
    ));
    assert!(matches!(
        build(&model, "rightShoulderPitchLink", "head", vec![0.0; 10]),
        Err(DynamicsError::Urdf { .. })
    ));
    assert!(matches!(
        build(&model, "rightShoulderPitchLink", "rightPalm", vec![0.0; 9]),
        Err(DynamicsError::Dimension { .. })
    ));
    let boxed = HUMANOID_UPPER_BODY_URDF.replace(
        r#"<capsule radius="0.17" length="0.2"/>"#,
        r#"<box size="0.3 0.3 0.5"/>"#,
    );
    let boxed = UrdfModel::parse(&boxed).unwrap();
    let err = build(&boxed, "rightShoulderPitchLink", "rightPalm", vec![0.0; 10]).unwrap_err();
    assert!(err.to_string().contains("capsule"), "{err}");
}
