//! Reading URDF and the kinematic tree built from it: parsing, hand-computed poses and Jacobians, the
//! point and frame Jacobians against central finite differences, every bad-file case, and no panic on
//! truncated or damaged files.

use std::f64::consts::FRAC_PI_2;

use dynamics::{DynamicsError, Geometry, JointType, KinematicTree, UrdfModel};
use ocp_core::nalgebra::{DMatrix, Isometry3, Matrix3, Point3, Vector3};
use proptest::prelude::*;

/// A chain base -> shoulder (fixed, yaw 90 deg) -> upper (revolute about y, given unnormalised) -> slider
/// (prismatic along z of a frame rolled 90 deg) -> wrist (continuous, default axis x) -> tool (fixed), and
/// a branch upper -> camera (fixed, pitch 90 deg). Joints and links are listed out of tree order, so the
/// configuration (file order) is `[slide, wrist_roll, shoulder_pitch]`.
const ARM: &str = r#"<?xml version="1.0"?>
<robot name="test_arm">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="tool">
    <visual><geometry><sphere radius="9"/></geometry></visual>
    <collision name="tip"><geometry><sphere radius="0.02"/></geometry></collision>
    <collision><origin xyz="0 0 0.01"/><geometry><mesh filename="package://arm/tool.stl" scale="0.001 0.001 0.001"/></geometry></collision>
  </link>
  <joint name="tool_fixed" type="fixed">
    <parent link="wrist"/>
    <child link="tool"/>
    <origin xyz="0 0.1 0"/>
    <axis xyz="0 0 0"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="upper"/>
    <child link="slider"/>
    <origin xyz="1 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.5" velocity="0.2" effort="100"/>
  </joint>
  <link name="base"/>
  <link name="shoulder">
    <inertial><mass value="1"/></inertial>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="base_fixed" type="fixed">
    <parent link="base"/>
    <child link="shoulder"/>
    <origin xyz="0 0 1" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="upper">
    <collision><origin xyz="0.5 0 0"/><geometry><box size="1 0.1 0.1"/></geometry></collision>
  </link>
  <link name="slider">
    <collision><geometry><capsule radius="0.03" length="0.2"/></geometry></collision>
  </link>
  <joint name="wrist_roll" type="continuous">
    <parent link="slider"/>
    <child link="wrist"/>
    <origin xyz="0 0 0.2"/>
  </joint>
  <link name="wrist"/>
  <link name="camera"/>
  <joint name="camera_mount" type="fixed">
    <parent link="upper"/>
    <child link="camera"/>
    <origin xyz="0 0 0.3" rpy="0 1.5707963267948966 0"/>
  </joint>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="shoulder"/>
    <child link="upper"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="0 2 0"/>
    <limit lower="-2" upper="2" velocity="1.5" effort="30"/>
    <dynamics damping="0.1"/>
  </joint>
</robot>
"#;

const TOL: f64 = 1e-12;

fn arm() -> KinematicTree {
    KinematicTree::from_urdf_str(ARM).unwrap()
}

/// A rotation matrix from its rows, as written by hand.
fn rows(r: [[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::new(
        r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
    )
}

fn assert_pose(
    tree: &KinematicTree,
    poses: &[Isometry3<f64>],
    link: &str,
    xyz: [f64; 3],
    rot: [[f64; 3]; 3],
) {
    let pose = &poses[tree.link_index(link).unwrap()];
    let p = pose.translation.vector;
    assert!(
        (p - Vector3::from(xyz)).norm() < TOL,
        "{link}: position {p:?}, expected {xyz:?}"
    );
    let r = pose.rotation.to_rotation_matrix().into_inner();
    assert!(
        (r - rows(rot)).norm() < TOL,
        "{link}: rotation {r}, expected {rot:?}"
    );
}

const I3: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// Rz(90 deg).
const RZ90: [[f64; 3]; 3] = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
/// Rz(90) Rx(90).
const RZ90_RX90: [[f64; 3]; 3] = [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
/// Rz(90) Ry(90).
const RZ90_RY90: [[f64; 3]; 3] = [[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]];

#[test]
fn parses_links_joints_and_collisions() {
    let model = UrdfModel::parse(ARM).unwrap();
    assert_eq!(model.name(), "test_arm");
    assert_eq!(model.links().len(), 7);
    assert_eq!(model.joints().len(), 6);
    assert_eq!(model.root_link().name, "base");

    let pitch = model.joint("shoulder_pitch").unwrap();
    assert_eq!(pitch.joint_type, JointType::Revolute);
    assert_eq!(
        (pitch.parent.as_str(), pitch.child.as_str()),
        ("shoulder", "upper")
    );
    assert_eq!(pitch.axis.into_inner(), Vector3::new(0.0, 1.0, 0.0));
    let limit = pitch.limit.unwrap();
    assert_eq!(
        (limit.lower, limit.upper, limit.velocity, limit.effort),
        (-2.0, 2.0, 1.5, 30.0)
    );
    assert_eq!(pitch.origin.translation.vector, Vector3::new(0.0, 0.0, 0.5));

    let roll = model.joint("wrist_roll").unwrap();
    assert_eq!(roll.joint_type, JointType::Continuous);
    assert_eq!(roll.axis.into_inner(), Vector3::x());
    assert!(roll.limit.is_none());

    let slide = model.joint("slide").unwrap();
    assert_eq!(slide.joint_type, JointType::Prismatic);
    let r = slide.origin.rotation.to_rotation_matrix().into_inner();
    // Roll 90 deg: Rx(90).
    assert!((r - rows([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])).norm() < TOL);

    let fixed = model.joint("tool_fixed").unwrap();
    assert_eq!(fixed.joint_type, JointType::Fixed);
    assert!(fixed.limit.is_none());

    // Parents before children.
    let order: Vec<&str> = model
        .topological_order()
        .iter()
        .map(|&j| model.joints()[j].name.as_str())
        .collect();
    let at = |n: &str| order.iter().position(|&o| o == n).unwrap();
    assert!(at("base_fixed") < at("shoulder_pitch"));
    assert!(at("shoulder_pitch") < at("slide") && at("shoulder_pitch") < at("camera_mount"));
    assert!(at("slide") < at("wrist_roll") && at("wrist_roll") < at("tool_fixed"));

    let shoulder = model.link("shoulder").unwrap();
    assert_eq!(shoulder.collisions.len(), 1);
    assert_eq!(
        shoulder.collisions[0].geometry,
        Geometry::Cylinder {
            radius: 0.05,
            length: 0.1
        }
    );
    assert_eq!(
        shoulder.collisions[0].origin.translation.vector,
        Vector3::new(0.0, 0.0, 0.05)
    );
    assert_eq!(
        model.link("upper").unwrap().collisions[0].geometry,
        Geometry::Box {
            size: Vector3::new(1.0, 0.1, 0.1)
        }
    );
    assert_eq!(
        model.link("slider").unwrap().collisions[0].geometry,
        Geometry::Capsule {
            radius: 0.03,
            length: 0.2
        }
    );
    let tool = model.link("tool").unwrap();
    assert_eq!(
        tool.collisions.len(),
        2,
        "the visual sphere is not a collision"
    );
    assert_eq!(tool.collisions[0].name.as_deref(), Some("tip"));
    assert_eq!(
        tool.collisions[0].geometry,
        Geometry::Sphere { radius: 0.02 }
    );
    assert_eq!(
        tool.collisions[1].geometry,
        Geometry::Mesh {
            filename: "package://arm/tool.stl".into(),
            scale: Vector3::repeat(0.001)
        }
    );
    assert!(model.link("base").unwrap().collisions.is_empty());
    assert_eq!(ARM.parse::<UrdfModel>().unwrap(), model);
}

#[test]
fn configuration_order_is_file_order_of_movable_joints() {
    let tree = arm();
    assert_eq!(tree.nq(), 3);
    assert_eq!(tree.nlinks(), 7);
    assert_eq!(
        tree.joint_names(),
        ["slide", "wrist_roll", "shoulder_pitch"]
    );
    assert_eq!(tree.q_index("wrist_roll"), Some(1));
    assert_eq!(tree.q_index("tool_fixed"), None);
    assert_eq!(tree.q_index("nope"), None);
    assert_eq!(tree.lower_limits(), [0.0, f64::NEG_INFINITY, -2.0]);
    assert_eq!(tree.upper_limits(), [0.5, f64::INFINITY, 2.0]);
    // Links in tree order: the root first, each after its parent.
    assert_eq!(tree.link_names()[0], "base");
    assert_eq!(tree.parent_link(0), None);
    for l in 1..tree.nlinks() {
        assert!(tree.parent_link(l).unwrap() < l);
    }
    let upper = tree.link_index("upper").unwrap();
    let camera = tree.link_index("camera").unwrap();
    assert_eq!(tree.parent_link(camera), Some(upper));
    assert_eq!(tree.parent_link(99), None);
}

#[test]
fn rpy_is_fixed_axis_rz_ry_rx() {
    let tree = KinematicTree::from_urdf_str(
        r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
        <joint name="ab" type="fixed"><parent link="a"/><child link="b"/>
          <origin xyz="1 2 3" rpy="1.5707963267948966 1.5707963267948966 0"/></joint>
        <joint name="ac" type="fixed"><parent link="a"/><child link="c"/>
          <origin rpy="0 1.5707963267948966 1.5707963267948966"/></joint></robot>"#,
    )
    .unwrap();
    let mut data = tree.data();
    tree.forward_kinematics(&[], &mut data).unwrap();
    // Ry(90) Rx(90) (Rx(90) Ry(90) would be [[0,0,1],[1,0,0],[0,1,0]]).
    assert_pose(
        &tree,
        data.poses(),
        "b",
        [1.0, 2.0, 3.0],
        [[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]],
    );
    assert_pose(&tree, data.poses(), "c", [0.0; 3], RZ90_RY90);
}

#[test]
fn hand_computed_poses() {
    let tree = arm();
    let mut data = tree.data();

    // q = 0.
    tree.forward_kinematics(&[0.0, 0.0, 0.0], &mut data)
        .unwrap();
    let poses = data.poses();
    assert_pose(&tree, poses, "base", [0.0, 0.0, 0.0], I3);
    assert_pose(&tree, poses, "shoulder", [0.0, 0.0, 1.0], RZ90);
    assert_pose(&tree, poses, "upper", [0.0, 0.0, 1.5], RZ90);
    assert_pose(&tree, poses, "slider", [0.0, 1.0, 1.5], RZ90_RX90);
    assert_pose(&tree, poses, "wrist", [0.2, 1.0, 1.5], RZ90_RX90);
    assert_pose(&tree, poses, "tool", [0.2, 1.0, 1.6], RZ90_RX90);
    assert_pose(&tree, poses, "camera", [0.0, 0.0, 1.8], RZ90_RY90);

    // slide = 0.25, shoulder_pitch = 90 deg: the upper link points down.
    tree.forward_kinematics(&[0.25, 0.0, FRAC_PI_2], &mut data)
        .unwrap();
    let poses = data.poses();
    assert_pose(&tree, poses, "shoulder", [0.0, 0.0, 1.0], RZ90);
    assert_pose(&tree, poses, "upper", [0.0, 0.0, 1.5], RZ90_RY90);
    // Rz(90) Ry(90) Rx(90).
    let slider_rot = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]];
    assert_pose(&tree, poses, "slider", [0.25, 0.0, 0.5], slider_rot);
    assert_pose(&tree, poses, "wrist", [0.45, 0.0, 0.5], slider_rot);
    assert_pose(&tree, poses, "tool", [0.45, 0.1, 0.5], slider_rot);
    // Rz(90) Ry(180).
    let camera_rot = [[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]];
    assert_pose(&tree, poses, "camera", [0.0, 0.3, 1.5], camera_rot);

    // wrist_roll = 90 deg: the tool offset (0, 0.1, 0) turns to world +x.
    tree.forward_kinematics(&[0.0, FRAC_PI_2, 0.0], &mut data)
        .unwrap();
    let poses = data.poses();
    assert_pose(
        &tree,
        poses,
        "wrist",
        [0.2, 1.0, 1.5],
        [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
    );
    assert_pose(
        &tree,
        poses,
        "tool",
        [0.3, 1.0, 1.5],
        [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
    );
    assert_pose(&tree, poses, "camera", [0.0, 0.0, 1.8], RZ90_RY90);
}

#[test]
fn hand_computed_jacobians_at_zero() {
    let tree = arm();
    let mut data = tree.data();
    let tool = tree.link_index("tool").unwrap();
    let q = [0.0; 3];
    let mut jac = DMatrix::from_element(3, 3, f64::NAN);
    tree.point_jacobian(&q, tool, &Point3::origin(), &mut data, &mut jac)
        .unwrap();
    // Columns: slide along world x; wrist roll about world y through (0.2, 1, 1.5) with the tool 0.1
    // above; shoulder pitch about world -x through (0, 0, 1.5), lever (0.2, 1, 0.1).
    let expected = DMatrix::from_row_slice(3, 3, &[1.0, 0.1, 0.0, 0.0, 0.0, 0.1, 0.0, 0.0, -1.0]);
    assert!((&jac - &expected).norm() < TOL, "{jac}");

    let mut frame = DMatrix::from_element(6, 3, f64::NAN);
    tree.frame_jacobian(&q, tool, &mut data, &mut frame)
        .unwrap();
    let expected = DMatrix::from_row_slice(
        6,
        3,
        &[
            1.0, 0.1, 0.0, //
            0.0, 0.0, 0.1, //
            0.0, 0.0, -1.0, //
            0.0, 0.0, -1.0, //
            0.0, 1.0, 0.0, //
            0.0, 0.0, 0.0,
        ],
    );
    assert!((&frame - &expected).norm() < TOL, "{frame}");

    // The camera hangs off the upper link: only the shoulder moves it.
    let camera = tree.link_index("camera").unwrap();
    tree.point_jacobian(&q, camera, &Point3::new(0.0, 0.0, 0.0), &mut data, &mut jac)
        .unwrap();
    // About -x through (0, 0, 1.5), lever (0, 0, 0.3): (-1,0,0) x (0,0,0.3) = (0, 0.3, 0).
    let expected = DMatrix::from_row_slice(3, 3, &[0.0, 0.0, 0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0]);
    assert!((&jac - &expected).norm() < TOL, "{jac}");
}

#[test]
fn wrong_sizes_are_errors() {
    let tree = arm();
    let mut data = tree.data();
    let mut jac = DMatrix::zeros(3, 3);
    let dim = |r: Result<(), DynamicsError>| {
        assert!(matches!(r, Err(DynamicsError::Dimension { .. })), "{r:?}");
    };
    dim(tree.forward_kinematics(&[0.0; 2], &mut data));
    dim(tree.forward_kinematics(&[0.0; 4], &mut data));
    dim(tree.point_jacobian(&[0.0; 2], 1, &Point3::origin(), &mut data, &mut jac));
    dim(tree.point_jacobian(&[0.0; 3], 7, &Point3::origin(), &mut data, &mut jac));
    dim(tree.point_jacobian(
        &[0.0; 3],
        1,
        &Point3::origin(),
        &mut data,
        &mut DMatrix::zeros(3, 2),
    ));
    dim(tree.point_jacobian(
        &[0.0; 3],
        1,
        &Point3::origin(),
        &mut data,
        &mut DMatrix::zeros(6, 3),
    ));
    dim(tree.frame_jacobian(&[0.0; 3], 1, &mut data, &mut jac));
    let other =
        KinematicTree::from_urdf_str(r#"<robot name="r"><link name="a"/></robot>"#).unwrap();
    let mut other_data = other.data();
    dim(tree.forward_kinematics(&[0.0; 3], &mut other_data));
    // A single link: nq = 0, the root stays at the origin.
    other.forward_kinematics(&[], &mut other_data).unwrap();
    assert_eq!(other_data.poses(), [Isometry3::identity()]);
}

#[test]
fn from_file_reads_and_names_a_missing_file() {
    let path = std::env::temp_dir().join(format!("urdf_kinematics_{}.urdf", std::process::id()));
    std::fs::write(&path, ARM).unwrap();
    let model = UrdfModel::from_file(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(model, UrdfModel::parse(ARM).unwrap());
    match UrdfModel::from_file(&path) {
        Err(DynamicsError::Urdf { element, .. }) => assert!(element.contains("urdf_kinematics_")),
        other => panic!("{other:?}"),
    }
}

/// Wraps links and joints in a robot.
fn robot(body: &str) -> String {
    format!(r#"<robot name="r">{body}</robot>"#)
}

const AB: &str = r#"<link name="a"/><link name="b"/>"#;

fn joint(kind: &str, inner: &str) -> String {
    format!(
        r#"{AB}<joint name="j" type="{kind}"><parent link="a"/><child link="b"/>{inner}</joint>"#
    )
}

const LIMIT: &str = r#"<limit lower="-1" upper="1" velocity="1" effort="1"/>"#;

/// Parses and expects an error whose element is exactly `element` and whose message contains `words`.
#[track_caller]
fn expect_error(xml: &str, element: &str, words: &str) {
    match UrdfModel::parse(xml) {
        Err(DynamicsError::Urdf {
            element: e,
            message,
        }) => {
            assert_eq!(e, element, "message: {message}");
            assert!(
                message.contains(words),
                "{element}: {message:?} lacks {words:?}"
            );
            // The Display names the element too.
            let shown = DynamicsError::Urdf {
                element: e,
                message,
            }
            .to_string();
            assert!(shown.contains(element), "{shown}");
        }
        other => panic!("expected an error on {element}, got {other:?}"),
    }
}

#[test]
fn bad_files_give_errors_naming_the_element() {
    // Unsupported joint types.
    expect_error(&robot(&joint("planar", "")), r#"joint "j""#, r#""planar""#);
    expect_error(
        &robot(&joint("floating", "")),
        r#"joint "j""#,
        r#""floating""#,
    );
    expect_error(
        &robot(&joint("hinge", LIMIT)),
        r#"joint "j""#,
        "unsupported joint type",
    );
    // A joint naming a missing link.
    expect_error(
        &robot(
            r#"<link name="a"/><joint name="j" type="fixed"><parent link="ghost"/><child link="a"/></joint>"#,
        ),
        r#"joint "j" <parent>"#,
        r#""ghost""#,
    );
    expect_error(
        &robot(
            r#"<link name="a"/><joint name="j" type="fixed"><parent link="a"/><child link="ghost"/></joint>"#,
        ),
        r#"joint "j" <child>"#,
        r#""ghost""#,
    );
    // Cycles: beside a root, with no root at all, and a joint that is its own parent.
    expect_error(
        &robot(
            r#"<link name="r"/><link name="b"/><link name="c"/>
            <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint>
            <joint name="cb" type="fixed"><parent link="c"/><child link="b"/></joint>"#,
        ),
        r#"joint "cb""#,
        "cycle",
    );
    expect_error(
        &robot(
            r#"<link name="a"/><link name="b"/>
            <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
            <joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint>"#,
        ),
        r#"joint "ba""#,
        r#""ab" -> "ba""#,
    );
    expect_error(
        &robot(
            r#"<link name="r"/><link name="a"/>
            <joint name="aa" type="fixed"><parent link="a"/><child link="a"/></joint>"#,
        ),
        r#"joint "aa""#,
        "cycle",
    );
    // Two roots.
    expect_error(&robot(AB), r#"link "b""#, "second root");
    // A link that is the child of two joints.
    expect_error(
        &robot(
            r#"<link name="a"/><link name="b"/><link name="c"/>
            <joint name="ac" type="fixed"><parent link="a"/><child link="c"/></joint>
            <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint>"#,
        ),
        r#"link "c""#,
        r#""ac" and "bc""#,
    );
    // NaN, infinite and non-numeric attributes.
    expect_error(
        &robot(&joint("fixed", r#"<origin xyz="0 NaN 0"/>"#)),
        r#"joint "j" <origin>"#,
        "`xyz`",
    );
    expect_error(
        &robot(&joint("fixed", r#"<origin rpy="0 0 inf"/>"#)),
        r#"joint "j" <origin>"#,
        "`rpy`",
    );
    expect_error(
        &robot(&joint(
            "revolute",
            r#"<limit lower="-1" upper="abc" velocity="1" effort="1"/>"#,
        )),
        r#"joint "j" <limit>"#,
        "`upper`",
    );
    expect_error(
        &robot(&joint("revolute", &format!(r#"<axis xyz="0 0"/>{LIMIT}"#))),
        r#"joint "j" <axis>"#,
        "three numbers",
    );
    expect_error(
        &robot(&joint(
            "revolute",
            &format!(r#"<axis xyz="0 0 1 0"/>{LIMIT}"#),
        )),
        r#"joint "j" <axis>"#,
        "three numbers",
    );
    expect_error(
        &robot(
            r#"<link name="a"><collision><geometry><sphere radius="NaN"/></geometry></collision></link>"#,
        ),
        r#"link "a" <collision #1> <geometry> <sphere>"#,
        "`radius`",
    );
    expect_error(
        &robot(
            r#"<link name="a"><collision><geometry><box size="1 -1 1"/></geometry></collision></link>"#,
        ),
        r#"link "a" <collision #1> <geometry> <box>"#,
        "negative",
    );
    // Missing required attributes and elements.
    expect_error(
        &robot(&joint(
            "revolute",
            r#"<limit lower="-1" upper="1" velocity="1"/>"#,
        )),
        r#"joint "j" <limit>"#,
        "`effort`",
    );
    expect_error(
        &robot(&joint(
            "prismatic",
            r#"<limit lower="-1" upper="1" effort="1"/>"#,
        )),
        r#"joint "j" <limit>"#,
        "`velocity`",
    );
    expect_error(&robot(&joint("revolute", "")), r#"joint "j""#, "<limit>");
    expect_error(&robot(&joint("prismatic", "")), r#"joint "j""#, "<limit>");
    expect_error(
        &robot(
            r#"<link name="a"/><link name="b"/><joint name="j"><parent link="a"/><child link="b"/></joint>"#,
        ),
        r#"joint "j""#,
        "`type`",
    );
    expect_error(
        &robot(
            r#"<link name="a"/><joint type="fixed"><parent link="a"/><child link="a"/></joint>"#,
        ),
        "joint #1",
        "`name`",
    );
    expect_error(&robot(r#"<link name="a"/><link/>"#), "link #2", "`name`");
    expect_error(
        &robot(
            r#"<link name="a"/><link name="b"/><joint name="j" type="fixed"><parent link="a"/></joint>"#,
        ),
        r#"joint "j""#,
        "<child>",
    );
    expect_error(
        &robot(
            r#"<link name="a"/><link name="b"/><joint name="j" type="fixed"><parent/><child link="b"/></joint>"#,
        ),
        r#"joint "j" <parent>"#,
        "`link`",
    );
    expect_error(
        &robot(&joint("revolute", &format!(r#"<axis/>{LIMIT}"#))),
        r#"joint "j" <axis>"#,
        "`xyz`",
    );
    expect_error(
        &robot(
            r#"<link name="a"><collision><geometry><cylinder radius="1"/></geometry></collision></link>"#,
        ),
        r#"link "a" <collision #1> <geometry> <cylinder>"#,
        "`length`",
    );
    expect_error(
        &robot(r#"<link name="a"><collision><origin/></collision></link>"#),
        r#"link "a" <collision #1>"#,
        "<geometry>",
    );
    expect_error(
        &robot(r#"<link name="a"><collision><geometry/></collision></link>"#),
        r#"link "a" <collision #1> <geometry>"#,
        "exactly one",
    );
    expect_error(
        &robot(
            r#"<link name="a"><collision><geometry><cone radius="1"/></geometry></collision></link>"#,
        ),
        r#"link "a" <collision #1> <geometry>"#,
        "<cone>",
    );
    expect_error(r#"<robot><link name="a"/></robot>"#, "<robot>", "`name`");
    // Other bad structure and values.
    expect_error(
        &robot(&joint(
            "revolute",
            &format!(r#"<axis xyz="0 0 0"/>{LIMIT}"#),
        )),
        r#"joint "j" <axis>"#,
        "zero",
    );
    expect_error(
        &robot(&joint(
            "revolute",
            r#"<limit lower="1" upper="-1" velocity="1" effort="1"/>"#,
        )),
        r#"joint "j" <limit>"#,
        "above",
    );
    expect_error(
        &robot(&joint("fixed", r#"<origin/><origin/>"#)),
        r#"joint "j""#,
        "more than one <origin>",
    );
    expect_error(
        &robot(r#"<link name="a"/><link name="a"/>"#),
        r#"link "a""#,
        "twice",
    );
    expect_error(
        &robot(
            r#"<link name="a"/><link name="b"/><link name="c"/>
            <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
            <joint name="j" type="fixed"><parent link="a"/><child link="c"/></joint>"#,
        ),
        r#"joint "j""#,
        "twice",
    );
    expect_error(&robot(""), r#"robot "r""#, "no links");
    expect_error(
        r#"<model name="r"><link name="a"/></model>"#,
        "<model>",
        "<robot>",
    );
    // Malformed XML.
    expect_error(
        r#"<robot name="r"><link name="a"></robot>"#,
        "document",
        "malformed XML",
    );
    expect_error("", "document", "malformed XML");
    expect_error("not xml at all", "document", "malformed XML");
}

#[test]
fn continuous_and_fixed_joints_need_no_limit_and_fixed_axes_are_unread() {
    // A fixed joint's zero axis (common in exported files) is not read; a continuous joint's limit is
    // optional and its bounds are infinite.
    let model = UrdfModel::parse(&robot(&joint("fixed", r#"<axis xyz="0 0 0"/>"#))).unwrap();
    assert_eq!(model.joints()[0].joint_type, JointType::Fixed);
    let model = UrdfModel::parse(&robot(&joint(
        "continuous",
        r#"<limit velocity="2" effort="3"/>"#,
    )))
    .unwrap();
    let limit = model.joints()[0].limit.unwrap();
    assert_eq!(
        (limit.lower, limit.upper, limit.velocity, limit.effort),
        (f64::NEG_INFINITY, f64::INFINITY, 2.0, 3.0)
    );
    // Revolute limits' bounds default to zero.
    let model = UrdfModel::parse(&robot(&joint(
        "revolute",
        r#"<limit velocity="2" effort="3"/>"#,
    )))
    .unwrap();
    let limit = model.joints()[0].limit.unwrap();
    assert_eq!((limit.lower, limit.upper), (0.0, 0.0));
}

/// Regression: every truncation of a valid file parses or fails cleanly, never panics.
#[test]
fn truncated_files_never_panic() {
    let mut ok = 0;
    for end in (0..=ARM.len()).filter(|&i| ARM.is_char_boundary(i)) {
        if let Ok(model) = UrdfModel::parse(&ARM[..end]) {
            let tree = KinematicTree::from_urdf(&model);
            let mut data = tree.data();
            tree.forward_kinematics(&vec![0.1; tree.nq()], &mut data)
                .unwrap();
            ok += 1;
        }
    }
    // Only the whole file (and the whole file less trailing whitespace) is a complete document.
    assert!((1..=2).contains(&ok), "{ok} truncations parsed");
}

fn point_position(tree: &KinematicTree, q: &[f64], link: usize, p: &Point3<f64>) -> Vector3<f64> {
    let mut data = tree.data();
    tree.forward_kinematics(q, &mut data).unwrap();
    (data.poses()[link] * p).coords
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The point Jacobian against central differences of forward kinematics.
    #[test]
    fn point_jacobian_matches_finite_differences(
        q in prop::collection::vec(-3.0..3.0f64, 3),
        link in 0usize..7,
        point in prop::array::uniform3(-1.0..1.0f64),
    ) {
        let tree = arm();
        let point = Point3::from(point);
        let mut data = tree.data();
        let mut jac = DMatrix::zeros(3, tree.nq());
        tree.point_jacobian(&q, link, &point, &mut data, &mut jac).unwrap();
        let h = 1e-6;
        for k in 0..tree.nq() {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[k] += h;
            qm[k] -= h;
            let fd = (point_position(&tree, &qp, link, &point) - point_position(&tree, &qm, link, &point))
                / (2.0 * h);
            let err = (fd - jac.column(k)).norm();
            prop_assert!(err < 1e-6, "link {link}, column {k}: error {err}\n{jac}");
        }
    }

    /// The frame Jacobian's linear rows against the link origin's differences, its angular rows against
    /// the rotation's: omega ~ log(R(q + h e_k) R(q - h e_k)^T) / 2h.
    #[test]
    fn frame_jacobian_matches_finite_differences(
        q in prop::collection::vec(-3.0..3.0f64, 3),
        link in 0usize..7,
    ) {
        let tree = arm();
        let mut data = tree.data();
        let mut jac = DMatrix::zeros(6, tree.nq());
        tree.frame_jacobian(&q, link, &mut data, &mut jac).unwrap();
        let h = 1e-6;
        for k in 0..tree.nq() {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[k] += h;
            qm[k] -= h;
            tree.forward_kinematics(&qp, &mut data).unwrap();
            let plus = data.poses()[link];
            tree.forward_kinematics(&qm, &mut data).unwrap();
            let minus = data.poses()[link];
            let v = (plus.translation.vector - minus.translation.vector) / (2.0 * h);
            let w = (plus.rotation * minus.rotation.inverse()).scaled_axis() / (2.0 * h);
            let lin = (v - jac.fixed_view::<3, 1>(0, k)).norm();
            let ang = (w - jac.fixed_view::<3, 1>(3, k)).norm();
            prop_assert!(lin < 1e-6 && ang < 1e-6, "link {link}, column {k}: {lin}, {ang}\n{jac}");
        }
    }

    /// The point Jacobian against central differences on random trees: each joint hangs off a random
    /// earlier link, with a random type, origin (xyz and rpy) and unnormalised axis.
    #[test]
    fn point_jacobian_matches_finite_differences_on_random_trees(
        joints in prop::collection::vec(
            (0usize..1000, 0usize..4, prop::array::uniform3(-1.0..1.0f64),
             prop::array::uniform3(-3.2..3.2f64), prop::array::uniform3(0.1..1.0f64)),
            1..7,
        ),
        q in prop::collection::vec(-3.0..3.0f64, 7),
        link in 0usize..1000,
        point in prop::array::uniform3(-1.0..1.0f64),
    ) {
        let mut xml = String::from(r#"<robot name="random"><link name="l0"/>"#);
        for (i, (parent, kind, xyz, rpy, axis)) in joints.iter().enumerate() {
            let kind = ["revolute", "continuous", "prismatic", "fixed"][*kind];
            xml += &format!(
                r#"<link name="l{c}"/><joint name="j{c}" type="{kind}"><parent link="l{p}"/><child link="l{c}"/>
                <origin xyz="{} {} {}" rpy="{} {} {}"/><axis xyz="{} {} {}"/>
                <limit lower="-3" upper="3" velocity="1" effort="1"/></joint>"#,
                xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2], axis[0], axis[1], axis[2],
                c = i + 1,
                p = parent % (i + 1),
            );
        }
        xml += "</robot>";
        let tree = KinematicTree::from_urdf_str(&xml).unwrap();
        let q = &q[..tree.nq()];
        let link = link % tree.nlinks();
        let point = Point3::from(point);
        let mut data = tree.data();
        let mut jac = DMatrix::zeros(3, tree.nq());
        tree.point_jacobian(q, link, &point, &mut data, &mut jac).unwrap();
        let h = 1e-6;
        for k in 0..tree.nq() {
            let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
            qp[k] += h;
            qm[k] -= h;
            let fd = (point_position(&tree, &qp, link, &point) - point_position(&tree, &qm, link, &point))
                / (2.0 * h);
            let err = (fd - jac.column(k)).norm();
            prop_assert!(err < 1e-6, "link {link}, column {k}: error {err}\n{jac}\n{xml}");
        }
    }

    /// Cutting any span out of a valid file, or putting a byte in, never panics.
    #[test]
    fn damaged_files_never_panic(start in 0usize..2000, len in 0usize..64, byte in 0u8..128) {
        let bytes = ARM.as_bytes();
        let start = start.min(bytes.len());
        let end = (start + len).min(bytes.len());
        let mut cut = bytes[..start].to_vec();
        cut.extend_from_slice(&bytes[end..]);
        let mut inserted = bytes[..start].to_vec();
        inserted.push(byte);
        inserted.extend_from_slice(&bytes[start..]);
        for text in [cut, inserted] {
            if let Ok(text) = String::from_utf8(text)
                && let Ok(model) = UrdfModel::parse(&text)
            {
                let tree = KinematicTree::from_urdf(&model);
                let mut data = tree.data();
                prop_assert!(tree.forward_kinematics(&vec![0.3; tree.nq()], &mut data).is_ok());
            }
        }
    }
}
