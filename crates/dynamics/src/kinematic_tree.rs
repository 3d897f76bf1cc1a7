//! The kinematic tree of a robot: forward kinematics and geometric Jacobians.
//!
//! A [`KinematicTree`] is built once from a [`UrdfModel`] and is read-only (the *model*); every call writes
//! into a [`KinematicsData`] made once by [`KinematicTree::data`] (the *data*, in Crocoddyl's and
//! Pinocchio's split), so no call allocates.
//!
//! **Links** are numbered in topological order: link `0` is the root, and link `i > 0` is the child of the
//! `i - 1`-th joint of [`UrdfModel::topological_order`], so every link comes after its parent.
//!
//! **The configuration vector** `q` holds one entry per movable joint (revolute, continuous, prismatic) in
//! the order the joints appear in the file, fixed joints skipped: an angle in radians for a revolute or
//! continuous joint, a displacement in metres along the axis for a prismatic joint. [`KinematicTree::joint_names`]
//! lists them in that order and [`KinematicTree::q_index`] finds one.
//!
//! A joint with origin `X` (parent frame to joint frame) and unit axis `a` (joint frame) places its child
//! link at `pose_child = pose_parent * X * M(q)`, with `M(q)` the rotation by `q` about `a` or the
//! translation `q a`.
//!
//! Jacobians are geometric and expressed in world axes: the translational Jacobian `J` of a point fixed on
//! a link gives its world velocity `v = J q_dot`; the link-frame Jacobian stacks that of the link origin
//! over the angular one (`[v; omega] = J q_dot`, linear rows first, as Pinocchio's `LOCAL_WORLD_ALIGNED`).
//! A movable joint `k` with world axis `a_k` through the world point `o_k` contributes the column
//! `a_k x (p - o_k)` (linear) and `a_k` (angular) if revolute or continuous, `a_k` and `0` if prismatic,
//! and a zero column to links that are not its descendants.

use nalgebra::{DMatrix, Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::DynamicsError;
use crate::urdf::{JointType, UrdfModel};

/// How a joint moves its child link.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Motion {
    Fixed,
    Revolute(Unit<Vector3<f64>>),
    Prismatic(Unit<Vector3<f64>>),
}

/// One joint of the tree, in topological order; joint `j` moves link `j + 1`.
#[derive(Debug, Clone, PartialEq)]
struct TreeJoint {
    /// The parent link's index.
    parent: usize,
    /// The joint frame in the parent link's frame.
    origin: Isometry3<f64>,
    motion: Motion,
    /// The joint's entry in `q` (movable joints only).
    q_index: Option<usize>,
}

/// A robot's links and joints, ordered for forward kinematics (the model; see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicTree {
    link_names: Vec<String>,
    joints: Vec<TreeJoint>,
    joint_names: Vec<String>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

/// The buffers of a [`KinematicTree`]'s calls: every link's world pose after the last call.
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicsData {
    poses: Vec<Isometry3<f64>>,
}

impl KinematicsData {
    /// Every link's world pose (link frame to world frame), indexed as [`KinematicTree::link_names`],
    /// as computed by the last [`KinematicTree::forward_kinematics`] or Jacobian call (identity before any).
    pub fn poses(&self) -> &[Isometry3<f64>] {
        &self.poses
    }

    /// The world pose of one link, as [`KinematicsData::poses`].
    pub fn pose(&self, link: usize) -> Option<&Isometry3<f64>> {
        self.poses.get(link)
    }
}

impl KinematicTree {
    /// The tree of a parsed robot (already checked to be one tree).
    pub fn from_urdf(model: &UrdfModel) -> Self {
        let order = model.topological_order();
        // File index of each link -> tree index.
        let mut tree_index = vec![0usize; model.links().len()];
        let mut link_names = Vec::with_capacity(model.links().len());
        link_names.push(model.root_link().name.clone());
        tree_index[model.root_index()] = 0;
        for (t, &j) in order.iter().enumerate() {
            let (_, child) = model.joint_links(j);
            tree_index[child] = t + 1;
            link_names.push(model.links()[child].name.clone());
        }
        // q index of each movable joint, in file order.
        let mut q_of_joint = vec![None; model.joints().len()];
        let mut joint_names = Vec::new();
        let mut lower = Vec::new();
        let mut upper = Vec::new();
        for (j, joint) in model.joints().iter().enumerate() {
            if joint.joint_type.is_movable() {
                q_of_joint[j] = Some(joint_names.len());
                joint_names.push(joint.name.clone());
                let (lo, hi) = joint
                    .limit
                    .filter(|_| joint.joint_type != JointType::Continuous)
                    .map_or((f64::NEG_INFINITY, f64::INFINITY), |l| (l.lower, l.upper));
                lower.push(lo);
                upper.push(hi);
            }
        }
        let joints = order
            .iter()
            .map(|&j| {
                let joint = &model.joints()[j];
                let (parent, _) = model.joint_links(j);
                TreeJoint {
                    parent: tree_index[parent],
                    origin: joint.origin,
                    motion: match joint.joint_type {
                        JointType::Fixed => Motion::Fixed,
                        JointType::Revolute | JointType::Continuous => Motion::Revolute(joint.axis),
                        JointType::Prismatic => Motion::Prismatic(joint.axis),
                    },
                    q_index: q_of_joint[j],
                }
            })
            .collect();
        Self {
            link_names,
            joints,
            joint_names,
            lower,
            upper,
        }
    }

    /// Reads URDF text and builds its tree.
    ///
    /// # Errors
    /// As [`UrdfModel::parse`].
    pub fn from_urdf_str(xml: &str) -> Result<Self, DynamicsError> {
        Ok(Self::from_urdf(&UrdfModel::parse(xml)?))
    }

    /// The number of configuration entries (movable joints).
    pub fn nq(&self) -> usize {
        self.joint_names.len()
    }

    /// The number of links.
    pub fn nlinks(&self) -> usize {
        self.link_names.len()
    }

    /// The links' names, by link index (topological: the root first, each link after its parent).
    pub fn link_names(&self) -> &[String] {
        &self.link_names
    }

    /// The index of the link of that name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.link_names.iter().position(|n| n == name)
    }

    /// The index of a link's parent link (`None` for the root or an index past the end).
    pub fn parent_link(&self, link: usize) -> Option<usize> {
        link.checked_sub(1)
            .and_then(|j| self.joints.get(j))
            .map(|j| j.parent)
    }

    /// The movable joints' names, by configuration index (file order).
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// The configuration index of the movable joint of that name (`None` for a fixed or unknown joint).
    pub fn q_index(&self, joint: &str) -> Option<usize> {
        self.joint_names.iter().position(|n| n == joint)
    }

    /// Lower position bounds, by configuration index (`-inf` for continuous joints).
    pub fn lower_limits(&self) -> &[f64] {
        &self.lower
    }

    /// Upper position bounds, by configuration index (`+inf` for continuous joints).
    pub fn upper_limits(&self) -> &[f64] {
        &self.upper
    }

    /// Buffers for this tree's calls, allocated once.
    pub fn data(&self) -> KinematicsData {
        KinematicsData {
            poses: vec![Isometry3::identity(); self.nlinks()],
        }
    }

    /// Writes every link's world pose at configuration `q` into `data` (read them with
    /// [`KinematicsData::poses`]). Does not allocate.
    ///
    /// # Errors
    /// [`DynamicsError::Dimension`] if `q` does not hold [`KinematicTree::nq`] entries or `data` was made by
    /// a tree with another number of links.
    pub fn forward_kinematics(
        &self,
        q: &[f64],
        data: &mut KinematicsData,
    ) -> Result<(), DynamicsError> {
        check("configuration length", self.nq(), q.len())?;
        check("kinematics data links", self.nlinks(), data.poses.len())?;
        data.poses[0] = Isometry3::identity();
        for (j, joint) in self.joints.iter().enumerate() {
            let frame = data.poses[joint.parent] * joint.origin;
            data.poses[j + 1] = match (joint.motion, joint.q_index) {
                (Motion::Revolute(axis), Some(k)) => {
                    frame * UnitQuaternion::from_axis_angle(&axis, q[k])
                }
                (Motion::Prismatic(axis), Some(k)) => {
                    frame * Translation3::from(axis.into_inner() * q[k])
                }
                _ => frame,
            };
        }
        Ok(())
    }

    /// The 3 x nq translational Jacobian, in world axes, of the point `point_in_link` (link frame) fixed on
    /// link `link`: its world velocity is `jac * q_dot`. Runs [`KinematicTree::forward_kinematics`] into
    /// `data` first. Does not allocate.
    ///
    /// # Errors
    /// [`DynamicsError::Dimension`] if `q`'s length is not [`KinematicTree::nq`], `link` is not below
    /// [`KinematicTree::nlinks`], `jac` is not 3 x nq, or `data` is another tree's.
    pub fn point_jacobian(
        &self,
        q: &[f64],
        link: usize,
        point_in_link: &Point3<f64>,
        data: &mut KinematicsData,
        jac: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        check("point Jacobian rows", 3, jac.nrows())?;
        self.jacobian(q, link, point_in_link, data, jac, false)
    }

    /// The 6 x nq Jacobian of link `link`'s frame, in world axes: rows 0-2 the linear velocity of the link
    /// origin, rows 3-5 the angular velocity (`[v; omega] = jac * q_dot`). Runs
    /// [`KinematicTree::forward_kinematics`] into `data` first. Does not allocate.
    ///
    /// # Errors
    /// [`DynamicsError::Dimension`] if `q`'s length is not [`KinematicTree::nq`], `link` is not below
    /// [`KinematicTree::nlinks`], `jac` is not 6 x nq, or `data` is another tree's.
    pub fn frame_jacobian(
        &self,
        q: &[f64],
        link: usize,
        data: &mut KinematicsData,
        jac: &mut DMatrix<f64>,
    ) -> Result<(), DynamicsError> {
        check("frame Jacobian rows", 6, jac.nrows())?;
        self.jacobian(q, link, &Point3::origin(), data, jac, true)
    }

    fn jacobian(
        &self,
        q: &[f64],
        link: usize,
        point_in_link: &Point3<f64>,
        data: &mut KinematicsData,
        jac: &mut DMatrix<f64>,
        angular: bool,
    ) -> Result<(), DynamicsError> {
        if link >= self.nlinks() {
            return Err(DynamicsError::Dimension {
                what: "link index (must be below the number of links)",
                expected: self.nlinks(),
                found: link,
            });
        }
        check("Jacobian columns", self.nq(), jac.ncols())?;
        self.forward_kinematics(q, data)?;
        jac.fill(0.0);
        let p = data.poses[link] * point_in_link;
        let mut l = link;
        while l > 0 {
            let joint = &self.joints[l - 1];
            if let Some(k) = joint.q_index {
                // The child pose's rotation maps the joint axis to world axes (a rotation about the axis
                // leaves it fixed) and its origin lies on a revolute joint's axis.
                let child = &data.poses[l];
                match joint.motion {
                    Motion::Revolute(axis) => {
                        let a = child.rotation * axis.into_inner();
                        let o = Point3::from(child.translation.vector);
                        let v = a.cross(&(p - o));
                        jac.fixed_view_mut::<3, 1>(0, k).copy_from(&v);
                        if angular {
                            jac.fixed_view_mut::<3, 1>(3, k).copy_from(&a);
                        }
                    }
                    Motion::Prismatic(axis) => {
                        let a = child.rotation * axis.into_inner();
                        jac.fixed_view_mut::<3, 1>(0, k).copy_from(&a);
                    }
                    Motion::Fixed => {}
                }
            }
            l = joint.parent;
        }
        Ok(())
    }
}

fn check(what: &'static str, expected: usize, found: usize) -> Result<(), DynamicsError> {
    if expected == found {
        Ok(())
    } else {
        Err(DynamicsError::Dimension {
            what,
            expected,
            found,
        })
    }
}
