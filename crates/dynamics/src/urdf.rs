//! Reading a robot from a URDF file: its links, joints and collision geometry.
//!
//! [`UrdfModel::parse`] reads the subset of the URDF format that kinematics and collision checking need:
//!
//! - `<link name>` with its `<collision>` elements: an optional `<origin>` and a `<geometry>` holding one
//!   of `<box size>`, `<cylinder radius length>`, `<sphere radius>`, `<capsule radius length>` or
//!   `<mesh filename [scale]>` (mesh files are named, not loaded). `<visual>` and `<inertial>` are ignored.
//! - `<joint name type>` of type `revolute`, `continuous`, `prismatic` or `fixed` (`floating`, `planar`
//!   and anything else are an error naming the joint and its type), with `<parent link>`, `<child link>`,
//!   `<origin xyz rpy>` (both default to zero), `<axis xyz>` (default `1 0 0`, normalised; a zero axis is
//!   an error; the axis of a fixed joint is not read, as the spec says it is unused), and `<limit lower
//!   upper velocity effort>`, required for revolute and prismatic joints as the spec says (`velocity` and
//!   `effort` are required in it, `lower` and `upper` default to zero and must satisfy
//!   `lower <= upper`). A continuous joint's limit is optional and its bounds are infinite. `<dynamics>`,
//!   `<mimic>`, `<calibration>` and `<safety_controller>` are ignored, as are other top-level elements
//!   (`<material>`, `<transmission>`, `<gazebo>`).
//!
//! `rpy` is the URDF's fixed-axis roll-pitch-yaw: `R = Rz(yaw) Ry(pitch) Rx(roll)`. An origin maps the
//! child frame into the parent's: `p_parent = R p_child + xyz`.
//!
//! The links and joints must form one tree: every joint names defined links, no link is the child of two
//! joints, there is exactly one root (a link that is no joint's child), and there is no cycle. Every number
//! must be finite. A file that breaks any of this gives [`DynamicsError::Urdf`] naming the element at fault;
//! parsing never panics and never prints.
//!
//! The XML is read by [`roxmltree`]: a small, widely used, read-only DOM parser with no unsafe code, no
//! dependencies beyond `memchr`, errors that carry the line and column, and DTDs off by default (no entity
//! expansion attacks). A read-only tree is all a URDF needs; a streaming parser (`quick-xml`) or a
//! serde mapping would cost more code for the same result.

use std::collections::HashMap;
use std::path::Path;
use std::str::FromStr;

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use roxmltree::Node;

use crate::DynamicsError;

/// The type of a URDF joint (the supported ones).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointType {
    /// A hinge with position limits; one configuration entry (an angle, rad).
    Revolute,
    /// A hinge without position limits; one configuration entry (an angle, rad).
    Continuous,
    /// A slider along the axis, with position limits; one configuration entry (a length, m).
    Prismatic,
    /// No motion; no configuration entry.
    Fixed,
}

impl JointType {
    /// Whether the joint moves (has an entry in the configuration vector).
    pub fn is_movable(self) -> bool {
        !matches!(self, JointType::Fixed)
    }

    /// The type's name as the URDF writes it.
    pub fn as_str(self) -> &'static str {
        match self {
            JointType::Revolute => "revolute",
            JointType::Continuous => "continuous",
            JointType::Prismatic => "prismatic",
            JointType::Fixed => "fixed",
        }
    }
}

/// A joint's `<limit>`: position bounds, velocity and effort limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimit {
    /// Lower position bound (rad or m; `-inf` for a continuous joint).
    pub lower: f64,
    /// Upper position bound (rad or m; `+inf` for a continuous joint).
    pub upper: f64,
    /// Maximum speed (rad/s or m/s).
    pub velocity: f64,
    /// Maximum effort (N m or N).
    pub effort: f64,
}

/// A joint as read from the file.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfJoint {
    /// Its name.
    pub name: String,
    /// Its type.
    pub joint_type: JointType,
    /// The parent link's name.
    pub parent: String,
    /// The child link's name.
    pub child: String,
    /// The joint frame in the parent link's frame (at zero configuration the child frame is this frame).
    pub origin: Isometry3<f64>,
    /// The unit axis of motion in the joint frame (`x` for a fixed joint, where it is unused).
    pub axis: Unit<Vector3<f64>>,
    /// Its limits: `Some` for revolute and prismatic joints, and for a continuous joint whose file gives
    /// one; `None` for fixed joints.
    pub limit: Option<JointLimit>,
}

/// A collision shape, in the frame of its [`Collision`] element.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// A box centred on the origin.
    Box {
        /// Its side lengths along `x`, `y`, `z` (m).
        size: Vector3<f64>,
    },
    /// A cylinder centred on the origin, its axis along `z`.
    Cylinder {
        /// Its radius (m).
        radius: f64,
        /// Its length along `z` (m).
        length: f64,
    },
    /// A sphere centred on the origin.
    Sphere {
        /// Its radius (m).
        radius: f64,
    },
    /// A capsule centred on the origin, its axis along `z` (not in the URDF spec, written by some tools).
    Capsule {
        /// Its radius (m).
        radius: f64,
        /// The length of its cylindrical part along `z` (m).
        length: f64,
    },
    /// A mesh file, named but not loaded.
    Mesh {
        /// The file name as written (often a `package://` URI).
        filename: String,
        /// Its scale along `x`, `y`, `z` (default `1 1 1`).
        scale: Vector3<f64>,
    },
}

/// One `<collision>` element of a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Collision {
    /// Its `name` attribute, if any.
    pub name: Option<String>,
    /// The geometry's frame in the link frame.
    pub origin: Isometry3<f64>,
    /// The shape.
    pub geometry: Geometry,
}

/// A link as read from the file.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfLink {
    /// Its name.
    pub name: String,
    /// Its collision elements, in file order.
    pub collisions: Vec<Collision>,
}

/// A robot read from a URDF file, checked to be one tree of links.
///
/// Links and joints are kept in file order; [`UrdfModel::topological_order`] gives the joints parents
/// before children.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfModel {
    name: String,
    links: Vec<UrdfLink>,
    joints: Vec<UrdfJoint>,
    root: usize,
    topological: Vec<usize>,
    joint_parent: Vec<usize>,
    joint_child: Vec<usize>,
}

impl UrdfModel {
    /// Reads a robot from URDF text.
    ///
    /// # Errors
    /// [`DynamicsError::Urdf`] naming the element at fault: malformed XML, a root element other than
    /// `<robot>`, a missing required element or attribute, a non-numeric or non-finite number, an
    /// unsupported joint or geometry type, a zero axis, or links and joints that are not one tree (see the
    /// module documentation).
    pub fn parse(xml: &str) -> Result<Self, DynamicsError> {
        let doc = roxmltree::Document::parse(xml)
            .map_err(|e| urdf_err("document", format!("malformed XML: {e}")))?;
        let robot = doc.root_element();
        if robot.tag_name().name() != "robot" {
            return Err(urdf_err(
                format!("<{}>", robot.tag_name().name()),
                "the root element must be <robot>",
            ));
        }
        let name = required(robot, "name", "<robot>")?.to_owned();
        let mut links = Vec::new();
        let mut joints = Vec::new();
        for node in robot.children().filter(Node::is_element) {
            match node.tag_name().name() {
                "link" => links.push(parse_link(node, links.len() + 1)?),
                "joint" => joints.push(parse_joint(node, joints.len() + 1)?),
                _ => {}
            }
        }
        Self::assemble(name, links, joints)
    }

    /// Reads a robot from a URDF file.
    ///
    /// # Errors
    /// [`DynamicsError::Urdf`] if the file cannot be read (the element is the file's path) or does not
    /// parse (see [`UrdfModel::parse`]).
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, DynamicsError> {
        let path = path.as_ref();
        let xml = std::fs::read_to_string(path)
            .map_err(|e| urdf_err(format!("file {}", path.display()), e.to_string()))?;
        Self::parse(&xml)
    }

    /// The robot's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The links, in file order.
    pub fn links(&self) -> &[UrdfLink] {
        &self.links
    }

    /// The joints, in file order.
    pub fn joints(&self) -> &[UrdfJoint] {
        &self.joints
    }

    /// The root link (the one link that is no joint's child).
    pub fn root_link(&self) -> &UrdfLink {
        &self.links[self.root]
    }

    /// The link of that name.
    pub fn link(&self, name: &str) -> Option<&UrdfLink> {
        self.links.iter().find(|l| l.name == name)
    }

    /// The joint of that name.
    pub fn joint(&self, name: &str) -> Option<&UrdfJoint> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// Indices into [`UrdfModel::joints`] with every joint after the joint that moves its parent link:
    /// a depth-first walk from the root, each link's child joints in file order.
    pub fn topological_order(&self) -> &[usize] {
        &self.topological
    }

    /// The index in [`UrdfModel::links`] of the root link.
    pub(crate) fn root_index(&self) -> usize {
        self.root
    }

    /// The indices in [`UrdfModel::links`] of joint `j`'s parent and child links.
    pub(crate) fn joint_links(&self, j: usize) -> (usize, usize) {
        (self.joint_parent[j], self.joint_child[j])
    }

    /// Checks that the links and joints form one tree, and orders the joints.
    fn assemble(
        name: String,
        links: Vec<UrdfLink>,
        joints: Vec<UrdfJoint>,
    ) -> Result<Self, DynamicsError> {
        if links.is_empty() {
            return Err(urdf_err(format!("robot \"{name}\""), "has no links"));
        }
        let mut link_index: HashMap<&str, usize> = HashMap::with_capacity(links.len());
        for (i, link) in links.iter().enumerate() {
            if link_index.insert(link.name.as_str(), i).is_some() {
                return Err(urdf_err(link_element(&link.name), "is defined twice"));
            }
        }
        let mut joint_names: HashMap<&str, usize> = HashMap::with_capacity(joints.len());
        for joint in &joints {
            if joint_names.insert(joint.name.as_str(), 0).is_some() {
                return Err(urdf_err(joint_element(&joint.name), "is defined twice"));
            }
        }
        let lookup = |joint: &UrdfJoint, which: &str, link: &str| {
            link_index.get(link).copied().ok_or_else(|| {
                urdf_err(
                    format!("{} <{which}>", joint_element(&joint.name)),
                    format!("names link \"{link}\", which is not defined"),
                )
            })
        };
        let mut joint_parent = Vec::with_capacity(joints.len());
        let mut joint_child = Vec::with_capacity(joints.len());
        let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
        let mut child_joints: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
        for (j, joint) in joints.iter().enumerate() {
            let p = lookup(joint, "parent", &joint.parent)?;
            let c = lookup(joint, "child", &joint.child)?;
            if let Some(other) = parent_joint[c] {
                return Err(urdf_err(
                    link_element(&joint.child),
                    format!(
                        "is the child of two joints, \"{}\" and \"{}\"",
                        joints[other].name, joint.name
                    ),
                ));
            }
            parent_joint[c] = Some(j);
            child_joints[p].push(j);
            joint_parent.push(p);
            joint_child.push(c);
        }
        let roots: Vec<usize> = (0..links.len())
            .filter(|&l| parent_joint[l].is_none())
            .collect();
        let cycle_error = |start: usize| {
            // Every link met here has a parent joint, so walking up from `start` must come back to a link
            // already seen: that part of the walk is the cycle.
            let mut seen = vec![false; links.len()];
            let mut link = start;
            while !seen[link] {
                seen[link] = true;
                match parent_joint[link] {
                    Some(j) => link = joint_parent[j],
                    None => break,
                }
            }
            let first = link;
            let mut names = Vec::new();
            while let Some(j) = parent_joint[link] {
                names.push(format!("\"{}\"", joints[j].name));
                link = joint_parent[j];
                if link == first || names.len() > joints.len() {
                    break;
                }
            }
            names.reverse();
            let element = match parent_joint[first] {
                Some(j) => joint_element(&joints[j].name),
                None => link_element(&links[first].name),
            };
            urdf_err(
                element,
                format!("is in a cycle of joints: {}", names.join(" -> ")),
            )
        };
        let root = match roots.as_slice() {
            [] => return Err(cycle_error(0)),
            [root] => *root,
            [first, second, ..] => {
                return Err(urdf_err(
                    link_element(&links[*second].name),
                    format!(
                        "is a second root (no joint's child), beside link \"{}\": a URDF robot is one tree",
                        links[*first].name
                    ),
                ));
            }
        };
        // Depth-first from the root, each link's child joints in file order (pushed in reverse).
        let mut topological = Vec::with_capacity(joints.len());
        let mut reached = vec![false; links.len()];
        reached[root] = true;
        let mut stack: Vec<usize> = child_joints[root].iter().rev().copied().collect();
        while let Some(j) = stack.pop() {
            topological.push(j);
            let c = joint_child[j];
            reached[c] = true;
            stack.extend(child_joints[c].iter().rev().copied());
        }
        if let Some(unreached) = reached.iter().position(|r| !r) {
            return Err(cycle_error(unreached));
        }
        Ok(Self {
            name,
            links,
            joints,
            root,
            topological,
            joint_parent,
            joint_child,
        })
    }
}

impl FromStr for UrdfModel {
    type Err = DynamicsError;

    /// Same as [`UrdfModel::parse`].
    fn from_str(xml: &str) -> Result<Self, Self::Err> {
        Self::parse(xml)
    }
}

fn urdf_err(element: impl Into<String>, message: impl Into<String>) -> DynamicsError {
    DynamicsError::Urdf {
        element: element.into(),
        message: message.into(),
    }
}

fn link_element(name: &str) -> String {
    format!("link \"{name}\"")
}

fn joint_element(name: &str) -> String {
    format!("joint \"{name}\"")
}

fn required<'a>(node: Node<'a, '_>, attr: &str, element: &str) -> Result<&'a str, DynamicsError> {
    node.attribute(attr)
        .ok_or_else(|| urdf_err(element, format!("missing required attribute `{attr}`")))
}

/// The one child element of that tag, if any; two are an error.
fn unique_child<'a, 'i>(
    node: Node<'a, 'i>,
    tag: &str,
    element: &str,
) -> Result<Option<Node<'a, 'i>>, DynamicsError> {
    let mut found = node
        .children()
        .filter(|c| c.is_element() && c.tag_name().name() == tag);
    let first = found.next();
    if found.next().is_some() {
        return Err(urdf_err(element, format!("has more than one <{tag}>")));
    }
    Ok(first)
}

fn parse_f64(text: &str, attr: &str, element: &str) -> Result<f64, DynamicsError> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(urdf_err(
            element,
            format!("attribute `{attr}` = \"{text}\" is not a finite number"),
        )),
    }
}

fn parse_vec3(text: &str, attr: &str, element: &str) -> Result<Vector3<f64>, DynamicsError> {
    let mut v = [0.0; 3];
    let mut n = 0;
    for word in text.split_whitespace() {
        if n == 3 {
            n += 1;
            break;
        }
        v[n] = parse_f64(word, attr, element)?;
        n += 1;
    }
    if n != 3 {
        return Err(urdf_err(
            element,
            format!("attribute `{attr}` = \"{text}\" must hold three numbers"),
        ));
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

fn optional_f64(node: Node, attr: &str, default: f64, element: &str) -> Result<f64, DynamicsError> {
    node.attribute(attr)
        .map_or(Ok(default), |t| parse_f64(t, attr, element))
}

fn required_f64(node: Node, attr: &str, element: &str) -> Result<f64, DynamicsError> {
    parse_f64(required(node, attr, element)?, attr, element)
}

fn non_negative_f64(node: Node, attr: &str, element: &str) -> Result<f64, DynamicsError> {
    let v = required_f64(node, attr, element)?;
    if v < 0.0 {
        return Err(urdf_err(
            element,
            format!("attribute `{attr}` = {v} must not be negative"),
        ));
    }
    Ok(v)
}

/// The rotation of URDF's fixed-axis roll-pitch-yaw: `Rz(yaw) Ry(pitch) Rx(roll)`.
fn rpy_rotation(rpy: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), rpy.z)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), rpy.y)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), rpy.x)
}

/// The pose of an optional `<origin xyz rpy>` child (identity when absent).
fn parse_origin(parent: Node, element: &str) -> Result<Isometry3<f64>, DynamicsError> {
    let Some(origin) = unique_child(parent, "origin", element)? else {
        return Ok(Isometry3::identity());
    };
    let element = format!("{element} <origin>");
    let xyz = origin
        .attribute("xyz")
        .map_or(Ok(Vector3::zeros()), |t| parse_vec3(t, "xyz", &element))?;
    let rpy = origin
        .attribute("rpy")
        .map_or(Ok(Vector3::zeros()), |t| parse_vec3(t, "rpy", &element))?;
    Ok(Isometry3::from_parts(
        Translation3::from(xyz),
        rpy_rotation(&rpy),
    ))
}

fn parse_link(node: Node, position: usize) -> Result<UrdfLink, DynamicsError> {
    let name = required(node, "name", &format!("link #{position}"))?.to_owned();
    let element = link_element(&name);
    let mut collisions = Vec::new();
    for (k, c) in node
        .children()
        .filter(|c| c.is_element() && c.tag_name().name() == "collision")
        .enumerate()
    {
        let element = format!("{element} <collision #{}>", k + 1);
        let origin = parse_origin(c, &element)?;
        let geometry_element = format!("{element} <geometry>");
        let geometry = unique_child(c, "geometry", &element)?
            .ok_or_else(|| urdf_err(&element, "missing required element <geometry>"))?;
        let mut shapes = geometry.children().filter(Node::is_element);
        let (Some(shape), None) = (shapes.next(), shapes.next()) else {
            return Err(urdf_err(
                geometry_element,
                "must hold exactly one shape element",
            ));
        };
        let tag = shape.tag_name().name();
        let shape_element = format!("{geometry_element} <{tag}>");
        let geometry = match tag {
            "box" => {
                let size = parse_vec3(
                    required(shape, "size", &shape_element)?,
                    "size",
                    &shape_element,
                )?;
                if size.iter().any(|&s| s < 0.0) {
                    return Err(urdf_err(
                        shape_element,
                        "attribute `size` must not be negative",
                    ));
                }
                Geometry::Box { size }
            }
            "cylinder" => Geometry::Cylinder {
                radius: non_negative_f64(shape, "radius", &shape_element)?,
                length: non_negative_f64(shape, "length", &shape_element)?,
            },
            "sphere" => Geometry::Sphere {
                radius: non_negative_f64(shape, "radius", &shape_element)?,
            },
            "capsule" => Geometry::Capsule {
                radius: non_negative_f64(shape, "radius", &shape_element)?,
                length: non_negative_f64(shape, "length", &shape_element)?,
            },
            "mesh" => Geometry::Mesh {
                filename: required(shape, "filename", &shape_element)?.to_owned(),
                scale: shape
                    .attribute("scale")
                    .map_or(Ok(Vector3::repeat(1.0)), |t| {
                        parse_vec3(t, "scale", &shape_element)
                    })?,
            },
            other => {
                return Err(urdf_err(
                    geometry_element,
                    format!(
                        "unsupported shape <{other}> (supported: box, cylinder, sphere, capsule, mesh)"
                    ),
                ));
            }
        };
        collisions.push(Collision {
            name: c.attribute("name").map(str::to_owned),
            origin,
            geometry,
        });
    }
    Ok(UrdfLink { name, collisions })
}

fn parse_joint(node: Node, position: usize) -> Result<UrdfJoint, DynamicsError> {
    let name = required(node, "name", &format!("joint #{position}"))?.to_owned();
    let element = joint_element(&name);
    let joint_type = match required(node, "type", &element)? {
        "revolute" => JointType::Revolute,
        "continuous" => JointType::Continuous,
        "prismatic" => JointType::Prismatic,
        "fixed" => JointType::Fixed,
        other => {
            return Err(urdf_err(
                element,
                format!(
                    "unsupported joint type \"{other}\" (supported: revolute, continuous, prismatic, fixed)"
                ),
            ));
        }
    };
    let link_of = |tag: &str| -> Result<String, DynamicsError> {
        let child = unique_child(node, tag, &element)?
            .ok_or_else(|| urdf_err(&element, format!("missing required element <{tag}>")))?;
        Ok(required(child, "link", &format!("{element} <{tag}>"))?.to_owned())
    };
    let parent = link_of("parent")?;
    let child = link_of("child")?;
    let origin = parse_origin(node, &element)?;
    let axis = if joint_type.is_movable() {
        let axis_element = format!("{element} <axis>");
        let xyz = match unique_child(node, "axis", &element)? {
            Some(axis) => parse_vec3(required(axis, "xyz", &axis_element)?, "xyz", &axis_element)?,
            None => Vector3::x(),
        };
        Unit::try_new(xyz, 1e-12)
            .ok_or_else(|| urdf_err(axis_element, "the axis must not be zero"))?
    } else {
        Vector3::x_axis()
    };
    let limit_element = format!("{element} <limit>");
    let limit_node = unique_child(node, "limit", &element)?;
    let limit = match (joint_type, limit_node) {
        (JointType::Fixed, _) | (JointType::Continuous, None) => None,
        (JointType::Revolute | JointType::Prismatic, None) => {
            return Err(urdf_err(
                element,
                format!("a {} joint requires a <limit> element", joint_type.as_str()),
            ));
        }
        (_, Some(l)) => {
            let velocity = required_f64(l, "velocity", &limit_element)?;
            let effort = required_f64(l, "effort", &limit_element)?;
            let (lower, upper) = if joint_type == JointType::Continuous {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                let lower = optional_f64(l, "lower", 0.0, &limit_element)?;
                let upper = optional_f64(l, "upper", 0.0, &limit_element)?;
                if !(lower <= upper) {
                    return Err(urdf_err(
                        limit_element,
                        format!("lower = {lower} is above upper = {upper}"),
                    ));
                }
                (lower, upper)
            };
            Some(JointLimit {
                lower,
                upper,
                velocity,
                effort,
            })
        }
    };
    Ok(UrdfJoint {
        name,
        joint_type,
        parent,
        child,
        origin,
        axis,
        limit,
    })
}
