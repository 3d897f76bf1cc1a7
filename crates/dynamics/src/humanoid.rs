//! The paper's humanoid reaching scene: a humanoid upper body (fixed pelvis, torso yaw-pitch-roll and a
//! 7-joint right arm) reaching for a target behind a horizontal bar, above it or below it.
//!
//! The robot is `datasets/humanoid/humanoid_upper_body.urdf` (embedded, [`HUMANOID_UPPER_BODY_URDF`]; its
//! header says where its figures come from). Its collision bodies are the URDF's capsules, one per
//! `<collision>` element, placed on their links. The scene checks
//!
//! - every body against the **bar** (the torso leans and turns, so it can meet the bar too);
//! - every **arm** body (on the arm's root link or below it: upper arm, forearm, hand) against every other
//!   body of the robot (pelvis, torso, head), except adjacent pairs: a body and the nearest body up the
//!   tree from it (the upper arm and the torso share the shoulder).
//!
//! Distances are signed (negative when the capsules overlap) and come from parry3d: its exact
//! segment-segment closest points less the radii, or its contact query (GJK-EPA) when the axes cross; with
//! the witness points and the normal from the first body to the other
//! one: moving the first body's witness point by `v` changes the distance by `-normal . v` to first order, which
//! [`ReachingScene::distance_gradient`] turns into a gradient in joint space.
//!
//! [`ReachingScene::paper`]: the bar, a capsule of radius 2.5 cm along `y` (2 m long, so the arm cannot go
//! round it), 0.35 m in front of the pelvis and 0.25 m above it (chest height: the shoulders are 0.31 m
//! above the pelvis); the target 0.60 m in front, 0.32 m to the right (in front of the right shoulder) and
//! 0.22 m up: 0.25 m behind the bar and 3 cm below its axis. The hand reaches it over the bar or under it
//! within the joint limits and free of collisions (the tests find both with [`crate::position_ik`]; from
//! uniformly random seeds about a third of the collision-free solutions pass below).

use nalgebra::{DMatrix, Isometry3, Point3, Vector3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query;
use parry3d_f64::shape::Capsule;

use crate::urdf::{Geometry, UrdfModel};
use crate::{DynamicsError, KinematicTree, KinematicsData};

/// The humanoid upper body's URDF (`datasets/humanoid/humanoid_upper_body.urdf`), embedded.
pub const HUMANOID_UPPER_BODY_URDF: &str =
    include_str!("../../../datasets/humanoid/humanoid_upper_body.urdf");

/// The contact query's prediction distance (m): larger than any scene, so every pair is reported.
const PREDICTION: f64 = 1.0e3;

/// A collision capsule fixed on a link: the segment from `a` to `b` (link frame) swept by a ball.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotCapsule {
    /// The URDF `<collision name>`, or the link's name when it has none.
    pub name: String,
    /// The link index (as [`KinematicTree::link_index`]).
    pub link: usize,
    /// One end of the axis, link frame (m).
    pub a: Point3<f64>,
    /// The other end of the axis, link frame (m).
    pub b: Point3<f64>,
    /// The radius (m).
    pub radius: f64,
}

/// The horizontal bar: a capsule fixed in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bar {
    /// One end of its axis (world, m).
    pub a: Point3<f64>,
    /// The other end of its axis (world, m).
    pub b: Point3<f64>,
    /// Its radius (m).
    pub radius: f64,
}

/// What a body is measured against.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Obstacle {
    /// The bar.
    Bar,
    /// Another of the robot's bodies (an index into [`ReachingScene::bodies`]).
    Body(usize),
}

/// The signed distance of one checked pair, with witness points and normal (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proximity {
    /// The robot body (an index into [`ReachingScene::bodies`]; an arm body in a self pair).
    pub body: usize,
    /// What it is measured against.
    pub other: Obstacle,
    /// Signed distance (m): positive apart, negative overlapping (minus the penetration depth).
    pub distance: f64,
    /// The witness point on the body's surface.
    pub point_on_body: Point3<f64>,
    /// The witness point on the other shape's surface.
    pub point_on_other: Point3<f64>,
    /// Unit normal from the body towards the other shape.
    pub normal: Vector3<f64>,
}

/// Which way the arm passes the bar (see [`ReachingScene::bar_side`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BarSide {
    /// The arm crosses the bar's vertical plane above the bar's axis.
    Above,
    /// The arm crosses it below the bar's axis.
    Below,
}

/// The humanoid reaching scene: the robot, its collision capsules, the bar and the target.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachingScene {
    tree: KinematicTree,
    bodies: Vec<RobotCapsule>,
    arm_bodies: Vec<usize>,
    self_pairs: Vec<(usize, usize)>,
    bar: Bar,
    target: Point3<f64>,
    hand_link: usize,
    hand_point: Point3<f64>,
    arm_chain: Vec<(usize, Point3<f64>)>,
    home: Vec<f64>,
}

impl ReachingScene {
    /// The paper's scene (see the module documentation): the embedded robot, the bar, the target, and the
    /// home pose [`ReachingScene::home`] (torso upright, the right arm down by the side with the elbow a
    /// little bent).
    ///
    /// # Errors
    /// None in practice: the embedded URDF and figures are checked by the tests; the `Result` carries
    /// [`ReachingScene::new`]'s.
    pub fn paper() -> Result<Self, DynamicsError> {
        let model = UrdfModel::parse(HUMANOID_UPPER_BODY_URDF)?;
        let bar = Bar {
            a: Point3::new(0.35, -1.0, 0.25),
            b: Point3::new(0.35, 1.0, 0.25),
            radius: 0.025,
        };
        let target = Point3::new(0.60, -0.32, 0.22);
        // torsoYaw, torsoPitch, torsoRoll, shoulder pitch, roll, yaw, elbow, forearm yaw, wrist roll, pitch.
        let home = vec![0.0, 0.0, 0.0, 0.0, 1.2, 0.0, 0.3, 0.0, 0.0, 0.0];
        Self::new(
            &model,
            "rightShoulderPitchLink",
            "rightPalm",
            Point3::new(0.0, -0.08, 0.0),
            bar,
            target,
            home,
        )
    }

    /// A scene from a robot whose collision elements are all capsules (URDF `<capsule>`), the root link of
    /// its arm (its bodies are those on this link and below it), the hand link and the point on it that
    /// reaches (link frame), the bar, the target (world) and a home configuration.
    ///
    /// # Errors
    /// - [`DynamicsError::Urdf`] for a collision element that is not a capsule, or an unknown link name.
    /// - [`DynamicsError::Dimension`] if `home` does not hold one entry per movable joint.
    /// - [`DynamicsError::InvalidParameter`] for a non-positive bar radius or non-finite points.
    pub fn new(
        model: &UrdfModel,
        arm_root: &str,
        hand_link: &str,
        hand_point: Point3<f64>,
        bar: Bar,
        target: Point3<f64>,
        home: Vec<f64>,
    ) -> Result<Self, DynamicsError> {
        crate::error::positive("bar radius", bar.radius)?;
        let points = [bar.a, bar.b, target, hand_point];
        if let Some(&value) = points
            .iter()
            .flat_map(|p| p.iter())
            .find(|v| !v.is_finite())
        {
            return Err(DynamicsError::InvalidParameter {
                name: "scene point",
                value,
                why: "must be finite",
            });
        }
        let tree = KinematicTree::from_urdf(model);
        if home.len() != tree.nq() {
            return Err(DynamicsError::Dimension {
                what: "home configuration length",
                expected: tree.nq(),
                found: home.len(),
            });
        }
        let find = |name: &str| {
            tree.link_index(name).ok_or_else(|| DynamicsError::Urdf {
                element: format!("link \"{name}\""),
                message: "is not a link of the robot".into(),
            })
        };
        let arm_root = find(arm_root)?;
        let hand = find(hand_link)?;
        let mut bodies = Vec::new();
        for (l, name) in tree.link_names().iter().enumerate() {
            let Some(link) = model.link(name) else {
                continue;
            };
            for c in &link.collisions {
                let Geometry::Capsule { radius, length } = c.geometry else {
                    return Err(DynamicsError::Urdf {
                        element: format!("link \"{name}\" <collision>"),
                        message: "the reaching scene supports capsule collisions only".into(),
                    });
                };
                let half = Vector3::new(0.0, 0.0, 0.5 * length);
                bodies.push(RobotCapsule {
                    name: c.name.clone().unwrap_or_else(|| name.clone()),
                    link: l,
                    a: c.origin * Point3::from(-half),
                    b: c.origin * Point3::from(half),
                    radius,
                });
            }
        }
        let below_arm_root = |mut l: usize| loop {
            if l == arm_root {
                return true;
            }
            match tree.parent_link(l) {
                Some(p) => l = p,
                None => return false,
            }
        };
        // The nearest link up the tree from `l` (excluded) that carries a body.
        let body_parent_link = |l: usize| {
            let mut l = tree.parent_link(l)?;
            loop {
                if bodies.iter().any(|b| b.link == l) {
                    return Some(l);
                }
                l = tree.parent_link(l)?;
            }
        };
        let arm_bodies: Vec<usize> = (0..bodies.len())
            .filter(|&k| below_arm_root(bodies[k].link))
            .collect();
        let mut self_pairs = Vec::new();
        for &k in &arm_bodies {
            for (m, other) in bodies.iter().enumerate() {
                if arm_bodies.contains(&m) {
                    continue;
                }
                let adjacent = body_parent_link(bodies[k].link) == Some(other.link)
                    || body_parent_link(other.link) == Some(bodies[k].link);
                if !adjacent {
                    self_pairs.push((k, m));
                }
            }
        }
        if !below_arm_root(hand) {
            return Err(DynamicsError::Urdf {
                element: format!("link \"{hand_link}\""),
                message: "is not below the arm's root link".into(),
            });
        }
        // The robot's polyline for `bar_side`: the origins of the links from the root to the hand, then
        // the hand point.
        let mut arm_chain = vec![(hand, hand_point)];
        let mut l = Some(hand);
        while let Some(link) = l {
            arm_chain.push((link, Point3::origin()));
            l = tree.parent_link(link);
        }
        arm_chain.reverse();
        Ok(Self {
            tree,
            bodies,
            arm_bodies,
            self_pairs,
            bar,
            target,
            hand_link: hand,
            hand_point,
            arm_chain,
            home,
        })
    }

    /// The robot's kinematic tree.
    pub fn tree(&self) -> &KinematicTree {
        &self.tree
    }

    /// Buffers for the kinematics calls (one per thread).
    pub fn data(&self) -> KinematicsData {
        self.tree.data()
    }

    /// Every collision capsule of the robot, in link order then file order.
    pub fn bodies(&self) -> &[RobotCapsule] {
        &self.bodies
    }

    /// The arm's bodies (indices into [`ReachingScene::bodies`]), each checked against the robot's other
    /// bodies (but adjacent ones).
    pub fn arm_bodies(&self) -> &[usize] {
        &self.arm_bodies
    }

    /// The checked self-collision pairs `(arm body, other body)`, indices into [`ReachingScene::bodies`].
    pub fn self_pairs(&self) -> &[(usize, usize)] {
        &self.self_pairs
    }

    /// The bar.
    pub fn bar(&self) -> &Bar {
        &self.bar
    }

    /// The target of the hand point (world, m).
    pub fn target(&self) -> &Point3<f64> {
        &self.target
    }

    /// The hand link's index.
    pub fn hand_link(&self) -> usize {
        self.hand_link
    }

    /// The point of the hand link that reaches for the target (link frame, m).
    pub fn hand_point(&self) -> &Point3<f64> {
        &self.hand_point
    }

    /// The home configuration (collision-free, within the limits).
    pub fn home(&self) -> &[f64] {
        &self.home
    }

    /// The world position of the hand point at `q`.
    ///
    /// # Errors
    /// [`DynamicsError::Dimension`] for a `q` of the wrong length or another tree's `data`.
    pub fn hand_position(
        &self,
        q: &[f64],
        data: &mut KinematicsData,
    ) -> Result<Point3<f64>, DynamicsError> {
        self.tree.forward_kinematics(q, data)?;
        Ok(data.poses()[self.hand_link] * self.hand_point)
    }

    /// Whether `q` is within the joint limits (bounds included).
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.len() == self.tree.nq()
            && q.iter()
                .zip(
                    self.tree
                        .lower_limits()
                        .iter()
                        .zip(self.tree.upper_limits()),
                )
                .all(|(v, (lo, hi))| lo <= v && v <= hi)
    }

    /// The world axis end points and radius of body `k` at the poses in `data` (after a forward
    /// kinematics call).
    fn world_capsule(&self, k: usize, data: &KinematicsData) -> Capsule {
        let body = &self.bodies[k];
        let pose: &Isometry3<f64> = &data.poses()[body.link];
        Capsule::new(
            to_parry(&(pose * body.a)),
            to_parry(&(pose * body.b)),
            body.radius,
        )
    }

    /// The signed distances of every checked pair at `q` (every body against the bar, in body order, then
    /// the self pairs), written into `out` (cleared first).
    ///
    /// # Errors
    /// [`DynamicsError::Dimension`] for a `q` of the wrong length or another tree's `data`.
    pub fn proximities(
        &self,
        q: &[f64],
        data: &mut KinematicsData,
        out: &mut Vec<Proximity>,
    ) -> Result<(), DynamicsError> {
        out.clear();
        self.tree.forward_kinematics(q, data)?;
        let bar = Capsule::new(
            to_parry(&self.bar.a),
            to_parry(&self.bar.b),
            self.bar.radius,
        );
        for k in 0..self.bodies.len() {
            out.push(proximity(
                k,
                &self.world_capsule(k, data),
                Obstacle::Bar,
                &bar,
            ));
        }
        for &(k, m) in &self.self_pairs {
            out.push(proximity(
                k,
                &self.world_capsule(k, data),
                Obstacle::Body(m),
                &self.world_capsule(m, data),
            ));
        }
        Ok(())
    }

    /// The smallest signed distance over the checked pairs at `q`.
    ///
    /// # Errors
    /// As [`ReachingScene::proximities`].
    pub fn min_distance(&self, q: &[f64], data: &mut KinematicsData) -> Result<f64, DynamicsError> {
        let mut out = Vec::with_capacity(self.arm_bodies.len() + self.self_pairs.len());
        self.proximities(q, data, &mut out)?;
        Ok(out.iter().map(|p| p.distance).fold(f64::INFINITY, f64::min))
    }

    /// Whether `q` is within the joint limits and every checked pair is at least `margin` apart
    /// (`margin = 0`: not touching).
    ///
    /// # Errors
    /// As [`ReachingScene::proximities`].
    pub fn is_free(
        &self,
        q: &[f64],
        margin: f64,
        data: &mut KinematicsData,
    ) -> Result<bool, DynamicsError> {
        if !self.within_limits(q) {
            // A wrong length is the caller's error, not a collision.
            if q.len() != self.tree.nq() {
                return Err(DynamicsError::Dimension {
                    what: "configuration length",
                    expected: self.tree.nq(),
                    found: q.len(),
                });
            }
            return Ok(false);
        }
        Ok(self.min_distance(q, data)? > margin)
    }

    /// The gradient of a pair's signed distance with respect to `q` (written into `grad`, nq entries), to
    /// first order from its witness points and normal: `-n . (J_body(p_body) - J_other(p_other))`, the
    /// other Jacobian zero for the bar. `proximity` must come from [`ReachingScene::proximities`] at the
    /// same `q`.
    ///
    /// # Errors
    /// [`DynamicsError::Dimension`] for a `q` or `grad` of the wrong length, another tree's `data`, or a
    /// body index out of range.
    pub fn distance_gradient(
        &self,
        q: &[f64],
        proximity: &Proximity,
        data: &mut KinematicsData,
        grad: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let mut jac = DMatrix::zeros(3, self.tree.nq());
        self.distance_gradient_into(q, proximity, data, &mut jac, grad)
    }

    /// [`ReachingScene::distance_gradient`] with a caller's `3 x nq` Jacobian buffer: no allocation (what a
    /// cost evaluated inside a solver's iterations uses).
    ///
    /// # Errors
    /// As [`ReachingScene::distance_gradient`]; [`DynamicsError::Dimension`] for a `jac` of another shape.
    pub fn distance_gradient_into(
        &self,
        q: &[f64],
        proximity: &Proximity,
        data: &mut KinematicsData,
        jac: &mut DMatrix<f64>,
        grad: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let n = self.tree.nq();
        if grad.len() != n {
            return Err(DynamicsError::Dimension {
                what: "distance gradient length",
                expected: n,
                found: grad.len(),
            });
        }
        let body = self.body(proximity.body)?;
        self.tree.forward_kinematics(q, data)?;
        let local = data.poses()[body.link].inverse() * proximity.point_on_body;
        self.tree.point_jacobian(q, body.link, &local, data, jac)?;
        let nrm = proximity.normal;
        // d distance = -n . (J_body - J_other) dq.
        for (j, g) in grad.iter_mut().enumerate() {
            *g = -(nrm.x * jac[(0, j)] + nrm.y * jac[(1, j)] + nrm.z * jac[(2, j)]);
        }
        if let Obstacle::Body(m) = proximity.other {
            let other = self.body(m)?;
            let local = data.poses()[other.link].inverse() * proximity.point_on_other;
            self.tree.point_jacobian(q, other.link, &local, data, jac)?;
            for (j, g) in grad.iter_mut().enumerate() {
                *g += nrm.x * jac[(0, j)] + nrm.y * jac[(1, j)] + nrm.z * jac[(2, j)];
            }
        }
        Ok(())
    }

    fn body(&self, k: usize) -> Result<&RobotCapsule, DynamicsError> {
        self.bodies.get(k).ok_or(DynamicsError::Dimension {
            what: "body index (must be below the number of bodies)",
            expected: self.bodies.len(),
            found: k,
        })
    }

    /// Which way the arm passes the bar at `q`: follow the robot's polyline (the link origins from the root
    /// to the hand, then the hand point) to where it first crosses the vertical plane through the bar's
    /// axis, and compare the height there with the bar's. `None` when the arm does not cross the plane (the
    /// hand stays in front of the bar).
    ///
    /// # Errors
    /// As [`ReachingScene::hand_position`].
    pub fn bar_side(
        &self,
        q: &[f64],
        data: &mut KinematicsData,
    ) -> Result<Option<BarSide>, DynamicsError> {
        self.tree.forward_kinematics(q, data)?;
        // Signed distance to the plane through the bar's axis and the vertical, on the robot's side
        // negative; the bar's height at a point is interpolated along its axis.
        let axis = self.bar.b - self.bar.a;
        let normal = axis.cross(&Vector3::z());
        let Some(normal) = normal.try_normalize(1e-12) else {
            return Ok(None);
        };
        let side = |p: &Point3<f64>| (p - self.bar.a).dot(&normal);
        let origin = data.poses()[self.arm_chain[0].0] * self.arm_chain[0].1;
        let sign = side(&origin).signum();
        let mut prev = origin;
        for &(link, point) in &self.arm_chain[1..] {
            let p = data.poses()[link] * point;
            if side(&p).signum() != sign && sign != 0.0 {
                let (s0, s1) = (side(&prev), side(&p));
                let t = s0 / (s0 - s1);
                let x = prev + (p - prev) * t;
                let along = (x - self.bar.a).dot(&axis) / axis.norm_squared();
                let bar_z = self.bar.a.z + along * axis.z;
                return Ok(Some(if x.z >= bar_z {
                    BarSide::Above
                } else {
                    BarSide::Below
                }));
            }
            prev = p;
        }
        Ok(None)
    }
}

fn to_parry(p: &Point3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

fn from_parry(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// The signed distance of two world-placed capsules: apart (axes more than 1e-9 m apart), from parry3d's
/// exact segment-segment closest points (Ericson's method) less the radii; with crossing axes, from its
/// contact query (GJK-EPA on the capsules).
fn proximity(body: usize, a: &Capsule, other: Obstacle, b: &Capsule) -> Proximity {
    let (la, lb) = query::details::closest_points_segment_segment_with_locations(
        &Pose::IDENTITY,
        &a.segment,
        &b.segment,
    );
    let (pa, pb) = (a.segment.point_at(&la), b.segment.point_at(&lb));
    let axis_distance = (pb - pa).length();
    if axis_distance > 1e-9 {
        let n = (pb - pa) / axis_distance;
        return Proximity {
            body,
            other,
            distance: axis_distance - a.radius - b.radius,
            point_on_body: Point3::from(from_parry(pa + n * a.radius)),
            point_on_other: Point3::from(from_parry(pb - n * b.radius)),
            normal: from_parry(n),
        };
    }
    match query::contact(&Pose::IDENTITY, a, &Pose::IDENTITY, b, PREDICTION) {
        Ok(Some(c)) => Proximity {
            body,
            other,
            distance: c.dist,
            point_on_body: Point3::from(from_parry(c.point1)),
            point_on_other: Point3::from(from_parry(c.point2)),
            normal: from_parry(c.normal1),
        },
        // Unreachable for capsules (support maps, overlapping here); a deepest-possible stand-in.
        _ => Proximity {
            body,
            other,
            distance: -(a.radius + b.radius),
            point_on_body: Point3::from(from_parry(pa)),
            point_on_other: Point3::from(from_parry(pb)),
            normal: Vector3::zeros(),
        },
    }
}
