//! # dynamics: the systems of the memory of motion
//!
//! Scope: concrete [`ocp_core::Dynamics`], [`ocp_core::Cost`] and [`ocp_core::TerminalCost`] models with
//! analytic first derivatives (dynamics) and exact Hessians (costs), and the problems built from them:
//!
//! - [`Pendulum`]: a torque-driven damped pendulum.
//! - [`Cartpole`]: the paper's cart-pole (EXOTica, explicit Euler, `theta = 0` hanging down), with
//!   [`paper_cartpole_problem`].
//! - [`Quadrotor`]: the paper's 12-D quadrotor with four rotor thrusts, with [`paper_quadrotor_problem`]
//!   (no obstacles yet), and its exact second-order term ([`ocp_core::Dynamics::contracted_hessian`]). Its
//!   sines and cosines come from the `libm` crate (rust-lang's port of musl's, within 1 ulp): glibc's
//!   `sincos` saves and restores the floating-point environment on every call, 6 % of a quadrotor solve.
//! - [`CrocoddylCartpole`]: Crocoddyl's own cart-pole example (symplectic Euler, `theta = 0` upright).
//! - [`Maze`]: the paper's quadrotor maze (three capsules through the origin), its collision penalty with
//!   gradients from parry3d contacts, and [`quadrotor_maze_problem`].
//!
//! Every derivative is checked against finite differences by property tests
//! (`tests/finite_differences.rs`).
//!
//! ## Robots from URDF
//!
//! - [`UrdfModel`]: a robot read from a URDF file ([`UrdfModel::parse`], [`UrdfModel::from_file`]): its
//!   links with their collision shapes ([`Geometry`]), and its revolute, continuous, prismatic and fixed
//!   joints ([`UrdfJoint`]), checked to form one tree. A bad file is a [`DynamicsError::Urdf`] naming the
//!   element at fault.
//! - [`KinematicTree`]: its forward kinematics (every link's world pose) and geometric Jacobians (of a
//!   point on a link, [`KinematicTree::point_jacobian`], and of a link frame,
//!   [`KinematicTree::frame_jacobian`]), writing into a [`KinematicsData`] made once, so no call
//!   allocates. `q` holds one entry per movable joint, in file order ([`KinematicTree::joint_names`]).
//! - [`position_ik`]: damped-least-squares inverse kinematics of a point on a link, within the joint
//!   limits ([`IkSettings`], [`IkSolution`]).
//! - [`ReachingScene`]: the paper's humanoid experiment, a humanoid upper body (fixed pelvis, torso
//!   yaw-pitch-roll, a 7-joint right arm; [`HUMANOID_UPPER_BODY_URDF`]) reaching for a target behind a
//!   horizontal [`Bar`], over it or under it ([`BarSide`]), with signed distances of its capsules against
//!   the bar and its own torso and head from parry3d ([`Proximity`]); [`humanoid_reach_problem`], its
//!   kinematic reaching OCP (joint velocities within the URDF's limits, a smooth collision penalty).
//!
//! ```
//! use dynamics::KinematicTree;
//! use ocp_core::nalgebra::{DMatrix, Point3};
//!
//! let urdf = r#"
//! <robot name="arm">
//!   <link name="base"/> <link name="upper"/> <link name="tip"/>
//!   <joint name="shoulder" type="revolute">
//!     <parent link="base"/> <child link="upper"/>
//!     <origin xyz="0 0 1"/> <axis xyz="0 0 1"/>
//!     <limit lower="-3" upper="3" velocity="1" effort="10"/>
//!   </joint>
//!   <joint name="tip_mount" type="fixed">
//!     <parent link="upper"/> <child link="tip"/> <origin xyz="0.5 0 0"/>
//!   </joint>
//! </robot>"#;
//! let tree = KinematicTree::from_urdf_str(urdf)?;
//! assert_eq!((tree.nq(), tree.nlinks()), (1, 3));
//! let tip = tree.link_index("tip").unwrap();
//! let mut data = tree.data();
//! // A quarter turn about z carries the tip from (0.5, 0, 1) to (0, 0.5, 1).
//! let q = [std::f64::consts::FRAC_PI_2];
//! tree.forward_kinematics(&q, &mut data)?;
//! let p = data.poses()[tip].translation.vector;
//! assert!((p - ocp_core::nalgebra::Vector3::new(0.0, 0.5, 1.0)).norm() < 1e-12);
//! // Its velocity per unit shoulder speed is (-0.5, 0, 0).
//! let mut jac = DMatrix::zeros(3, tree.nq());
//! tree.point_jacobian(&q, tip, &Point3::origin(), &mut data, &mut jac)?;
//! assert!((jac[(0, 0)] + 0.5).abs() < 1e-12 && jac[(1, 0)].abs() < 1e-12);
//! // A joint of an unsupported type is an error naming it.
//! let bad = urdf.replace(r#"type="fixed""#, r#"type="floating""#);
//! let err = KinematicTree::from_urdf_str(&bad).unwrap_err();
//! assert!(err.to_string().contains(r#"joint "tip_mount""#));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ```
//! use dynamics::{CartpoleTask, paper_cartpole_problem};
//! use ocp_core::{InitialGuess, nalgebra::DVector};
//!
//! let problem = paper_cartpole_problem(DVector::zeros(4), &CartpoleTask::default())?;
//! assert_eq!((problem.horizon(), problem.nx(), problem.nu()), (49, 4, 1));
//! // Hanging at rest with no force: the pole stays down, the terminal cost is 100 * (1 + 1)^2.
//! let guess = InitialGuess::from_controls(&problem, vec![DVector::zeros(1); 49])?;
//! assert_eq!(problem.cost(&guess.xs, &guess.us)?, 400.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod cartpole;
mod costs;
mod crocoddyl_cartpole;
mod error;
mod humanoid;
mod humanoid_reach;
mod inverse_kinematics;
mod kinematic_tree;
mod maze;
mod pendulum;
mod quadrotor;
mod segment_cylinder;
mod urdf;

pub use cartpole::{
    Cartpole, CartpoleParams, CartpoleTask, CartpoleUprightCost, paper_cartpole_problem,
    so2_features,
};
pub use costs::{QuadraticRunningCost, QuadraticTerminalCost};
pub use crocoddyl_cartpole::{
    CrocoddylCartpole, CrocoddylCartpoleParams, crocoddyl_cartpole_problem,
};
pub use error::DynamicsError;
pub use humanoid::{
    Bar, BarSide, HUMANOID_UPPER_BODY_URDF, Obstacle, Proximity, ReachingScene, RobotCapsule,
};
pub use humanoid_reach::{
    JointVelocity, ReachPenalty, ReachRunningCost, ReachTask, ReachTerminalCost,
    humanoid_reach_problem, velocity_limits,
};
pub use inverse_kinematics::{IkSettings, IkSolution, position_ik};
pub use kinematic_tree::{KinematicTree, KinematicsData};
pub use maze::{
    AttitudeConvention, CollisionCost, CollisionJacobian, Maze, MazeRunningCost, MazeTask,
    MazeTerminalCost, ObstacleContact, quadrotor_maze_problem,
};
pub use pendulum::{Pendulum, PendulumParams, pendulum_swingup_problem};
pub use quadrotor::{Quadrotor, QuadrotorParams, QuadrotorTask, paper_quadrotor_problem};
pub use urdf::{Collision, Geometry, JointLimit, JointType, UrdfJoint, UrdfLink, UrdfModel};
