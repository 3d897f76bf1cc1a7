//! The paper's quadrotor maze: three capsules through the origin along x, y and z, a collision penalty with
//! exact gradients from parry3d's contact queries, and the maze problem.
//!
//! The authors' scene used capsules of radius 0.4 m, 10 m tip to tip; the quadrotor's collision body is a
//! cylinder of radius 0.4 m and height 0.22 m (a stand-in for the convex hull of the hector quadrotor mesh,
//! 0.79 m across and 0.22 m tall) whose axis is the body z axis, posed by the state's position and Euler
//! angles (`R = Rz(psi) Rx(phi) Ry(theta)`, as the dynamics).
//!
//! Penalty: `phi = sum over obstacles with signed distance d < margin of (1 - d / margin)^2` (margin 1 m).
//! The distance of a capsule is that of its axis segment to the solid cylinder minus its radius, computed
//! exactly in the body frame (`segment_cylinder`: a convex one-dimensional minimisation solved by a few
//! safeguarded Newton steps); values and gradients come from the same computation, so a line search sees
//! the function whose derivatives built its model. The gradient comes from the normal and witness point:
//! moving the body changes `d` by `-n . v` where `n` is the contact normal (from the body to the obstacle)
//! and `v` the witness point's velocity. Costs `w phi^2` use the Gauss-Newton Hessian
//! `2 w grad(phi) grad(phi)^T`.

use std::sync::Arc;

use nalgebra::DVector;
use ocp_core::{
    ControlBounds, Cost, CostDerivatives, Problem, RunningModel, TerminalCost, TerminalDerivatives,
};
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::query;
use parry3d_f64::shape::{Capsule, Cylinder};

use crate::error::{DynamicsError, positive};
use crate::segment_cylinder;
use crate::{QuadraticRunningCost, QuadraticTerminalCost, Quadrotor, QuadrotorTask};

/// How the state's Euler angles `(phi, theta, psi)` pose the collision body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AttitudeConvention {
    /// `R = Rz(psi) Rx(phi) Ry(theta)`: the dynamics' rotation (the project's maze).
    #[default]
    Zxy,
    /// `R = Rz(psi) Ry(theta) Rx(phi)`: EXOTica's floating base of RPY joints, which posed the authors'
    /// collision body (not quite the dynamics' attitude; the difference is second order in the angles).
    Zyx,
}

/// The collision task's Jacobian the solver sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CollisionJacobian {
    /// The penalty's true gradient (the project's maze).
    #[default]
    Exact,
    /// As EXOTica's `SmoothCollisionDistance` codes it (the authors' formulation): per obstacle within the
    /// margin `m`, `(2 / m^2) n1 . J_a`, with `n1` the proxy's normal and `J_a` the Jacobian of the body's
    /// witness point. Outside the obstacle `n1` points from the body to the obstacle: the true gradient's
    /// direction with the factor `2 / m^2` in place of `2 (1 - d / m) / m` (too steep by `m / (m - d)`, and
    /// a jump from 0 to `2 / m^2` at the margin). Inside it (FCL's contact normal, negated) `n1` points from
    /// the obstacle into the body: the coded gradient of a penetrating body points deeper into the obstacle.
    Exotica,
    /// EXOTica's factor `2 / m^2` with the true direction inside obstacles too: [`CollisionJacobian::Exotica`]
    /// without its penetration normal (an ablation, to tell the two parts apart).
    ExoticaScale,
}

/// Static obstacles and the quadrotor's collision body.
#[derive(Clone)]
pub struct Maze {
    obstacles: Vec<Capsule>,
    body: Cylinder,
    margin: f64,
    attitude: AttitudeConvention,
}

impl std::fmt::Debug for Maze {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Maze")
            .field("obstacles", &self.obstacles.len())
            .field("body_radius", &self.body.radius)
            .field("body_half_height", &self.body.half_height)
            .field("margin", &self.margin)
            .field("attitude", &self.attitude)
            .finish()
    }
}

/// One obstacle's contact with the body: signed distance and its gradient with respect to
/// `(x, y, z, phi, theta, psi)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleContact {
    /// Which obstacle.
    pub obstacle: usize,
    /// Signed distance (negative when penetrating).
    pub distance: f64,
    /// `d distance / d (x, y, z, phi, theta, psi)`.
    pub gradient: [f64; 6],
}

/// Euler-angle rotation of `order`, row-major (the products of [`rotation_and_derivatives`] written
/// out).
fn rotation(order: AttitudeConvention, phi: f64, theta: f64, psi: f64) -> [[f64; 3]; 3] {
    rotation_and_derivatives(order, phi, theta, psi).0
}

/// Euler-angle rotation of `order` (`Rz(psi) Rx(phi) Ry(theta)` or `Rz(psi) Ry(theta) Rx(phi)`) and its
/// partial derivatives with respect to `phi`, `theta` and `psi`, row-major.
fn rotation_and_derivatives(
    order: AttitudeConvention,
    phi: f64,
    theta: f64,
    psi: f64,
) -> ([[f64; 3]; 3], [[[f64; 3]; 3]; 3]) {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    let rz = [[cp, -sp, 0.0], [sp, cp, 0.0], [0.0, 0.0, 1.0]];
    let rx = [[1.0, 0.0, 0.0], [0.0, cf, -sf], [0.0, sf, cf]];
    let ry = [[ct, 0.0, st], [0.0, 1.0, 0.0], [-st, 0.0, ct]];
    let drz = [[-sp, -cp, 0.0], [cp, -sp, 0.0], [0.0, 0.0, 0.0]];
    let drx = [[0.0, 0.0, 0.0], [0.0, -sf, -cf], [0.0, cf, -sf]];
    let dry = [[-st, 0.0, ct], [0.0, 0.0, 0.0], [-ct, 0.0, -st]];
    let mul = |a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]| {
        let mut c = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
            }
        }
        c
    };
    match order {
        AttitudeConvention::Zxy => {
            let r = mul(&mul(&rz, &rx), &ry);
            let d_phi = mul(&mul(&rz, &drx), &ry);
            let d_theta = mul(&mul(&rz, &rx), &dry);
            let d_psi = mul(&mul(&drz, &rx), &ry);
            (r, [d_phi, d_theta, d_psi])
        }
        AttitudeConvention::Zyx => {
            let r = mul(&mul(&rz, &ry), &rx);
            let d_phi = mul(&mul(&rz, &ry), &drx);
            let d_theta = mul(&mul(&rz, &dry), &rx);
            let d_psi = mul(&mul(&drz, &ry), &rx);
            (r, [d_phi, d_theta, d_psi])
        }
    }
}

impl Maze {
    /// The paper's maze: capsules of radius 0.4 m, 10 m tip to tip, along x, y and z through the origin;
    /// the body a cylinder of radius 0.4 m and height 0.22 m; margin 1 m.
    pub fn paper() -> Self {
        let half = 5.0 - 0.4;
        let axes = [Vector::X, Vector::Y, Vector::Z];
        Self {
            obstacles: axes
                .iter()
                .map(|&a| Capsule::new(-a * half, a * half, 0.4))
                .collect(),
            body: Cylinder::new(0.11, 0.4),
            margin: 1.0,
            attitude: AttitudeConvention::Zxy,
        }
    }

    /// The paper's maze as the authors' EXOTica scene posed it: [`Maze::paper`] with the floating base's
    /// attitude convention ([`AttitudeConvention::Zyx`]).
    pub fn authors() -> Self {
        Self::paper().with_attitude(AttitudeConvention::Zyx)
    }

    /// The same maze with the body posed by another Euler-angle convention.
    #[must_use]
    pub fn with_attitude(mut self, attitude: AttitudeConvention) -> Self {
        self.attitude = attitude;
        self
    }

    /// How the state's Euler angles pose the body.
    pub fn attitude(&self) -> AttitudeConvention {
        self.attitude
    }

    /// A maze from capsules `(a, b, radius)`, a cylindrical body `(radius, height)` and a margin.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for non-positive sizes or non-finite points.
    pub fn new(
        capsules: &[([f64; 3], [f64; 3], f64)],
        body_radius: f64,
        body_height: f64,
        margin: f64,
    ) -> Result<Self, DynamicsError> {
        positive("body_radius", body_radius)?;
        positive("body_height", body_height)?;
        positive("margin", margin)?;
        let mut obstacles = Vec::new();
        for &(a, b, r) in capsules {
            positive("capsule radius", r)?;
            if a.iter().chain(b.iter()).any(|v| !v.is_finite()) {
                return Err(DynamicsError::InvalidParameter {
                    name: "capsule end point",
                    value: f64::NAN,
                    why: "must be finite",
                });
            }
            obstacles.push(Capsule::new(
                Vector::from_array(a),
                Vector::from_array(b),
                r,
            ));
        }
        Ok(Self {
            obstacles,
            body: Cylinder::new(body_height / 2.0, body_radius),
            margin,
            attitude: AttitudeConvention::Zxy,
        })
    }

    /// The penalty margin (m).
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// Number of obstacles.
    pub fn n_obstacles(&self) -> usize {
        self.obstacles.len()
    }

    /// The obstacles as `(a, b, radius)` capsules (for plots).
    pub fn capsules(&self) -> Vec<([f64; 3], [f64; 3], f64)> {
        self.obstacles
            .iter()
            .map(|c| (c.segment.a.to_array(), c.segment.b.to_array(), c.radius))
            .collect()
    }

    fn body_pose(&self, position: [f64; 3], angles: [f64; 3]) -> Pose {
        let [phi, theta, psi] = angles;
        let attitude = match self.attitude {
            AttitudeConvention::Zxy => {
                Rotation::from_rotation_z(psi)
                    * Rotation::from_rotation_x(phi)
                    * Rotation::from_rotation_y(theta)
            }
            AttitudeConvention::Zyx => {
                Rotation::from_rotation_z(psi)
                    * Rotation::from_rotation_y(theta)
                    * Rotation::from_rotation_x(phi)
            }
        };
        // The cylinder's axis is its local y; the body's axis is z: a fixed quarter turn about x.
        let rotation = attitude * Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2);
        Pose::from_parts(Vector::from_array(position), rotation)
    }

    /// Contacts of the body posed at `position` with attitude `angles = (phi, theta, psi)` with every
    /// obstacle closer than `prediction`, with distance gradients.
    pub fn contacts(
        &self,
        position: [f64; 3],
        angles: [f64; 3],
        prediction: f64,
        out: &mut Vec<ObstacleContact>,
    ) {
        out.clear();
        self.visit_contacts(position, angles, prediction, |c| out.push(c));
    }

    /// Calls `visit` with every contact closer than `prediction` (no allocation; what [`Maze::contacts`]
    /// collects).
    pub fn visit_contacts(
        &self,
        position: [f64; 3],
        angles: [f64; 3],
        prediction: f64,
        visit: impl FnMut(ObstacleContact),
    ) {
        self.visit::<true>(position, angles, prediction, visit);
    }

    /// The contacts, with distance gradients when `GRADIENT` (else they are zero).
    ///
    /// Each distance is the distance from the capsule's axis segment to the solid cylinder, computed in the
    /// body frame by [`segment_cylinder::closest`] (exact: end points and the root of the convex distance
    /// function's derivative, a few Newton steps), minus the capsule's radius; the witness point on the
    /// cylinder and the unit normal to the axis point give the gradient. Only when the capsule's axis enters
    /// the body (a penetration deeper than the capsule's radius) does parry's EPA give depth and normal.
    fn visit<const GRADIENT: bool>(
        &self,
        position: [f64; 3],
        angles: [f64; 3],
        prediction: f64,
        mut visit: impl FnMut(ObstacleContact),
    ) {
        let r_mat = rotation(self.attitude, angles[0], angles[1], angles[2]);
        let center = Vector::from_array(position);
        let (radius, half_height) = (self.body.radius, self.body.half_height);
        // Radius of a ball around the body's centre that contains the body.
        let body_bound = (radius * radius + half_height * half_height).sqrt();
        // Body frame coordinates of a world vector: R^T w.
        let to_body = |w: [f64; 3]| -> [f64; 3] {
            std::array::from_fn(|j| r_mat[0][j] * w[0] + r_mat[1][j] * w[1] + r_mat[2][j] * w[2])
        };
        for (k, obstacle) in self.obstacles.iter().enumerate() {
            let (a, b, r) = (obstacle.segment.a, obstacle.segment.b, obstacle.radius);
            let ab = b - a;
            let t_center = if ab.length_squared() > 0.0 {
                ((center - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            if (a + ab * t_center - center).length() - body_bound - r > prediction {
                continue;
            }
            let (p0, d) = (to_body((a - center).to_array()), to_body(ab.to_array()));
            if !GRADIENT {
                let axis_dist = segment_cylinder::distance(p0, d, radius, half_height);
                if axis_dist > 1e-9 {
                    if axis_dist - r < prediction {
                        visit(ObstacleContact {
                            obstacle: k,
                            distance: axis_dist - r,
                            gradient: [0.0; 6],
                        });
                    }
                    continue;
                }
            }
            let c = segment_cylinder::closest(p0, d, radius, half_height);
            // Normal (from the body to the obstacle) and witness point on the body, in the body frame.
            let (distance, n_body, q) = if c.distance > 1e-9 {
                let d = c.distance - r;
                if d >= prediction {
                    continue;
                }
                let inv = 1.0 / c.distance;
                let n: [f64; 3] =
                    std::array::from_fn(|i| (c.on_segment[i] - c.on_cylinder[i]) * inv);
                (d, n, c.on_cylinder)
            } else {
                // The capsule's axis enters the body: deep penetration; EPA gives depth and normal.
                let pose = self.body_pose(position, angles);
                let Ok(Some(contact)) =
                    query::contact(&pose, &self.body, &Pose::IDENTITY, obstacle, prediction)
                else {
                    continue;
                };
                let w = (contact.point1 - center).to_array();
                (
                    contact.dist,
                    to_body(contact.normal1.to_array()),
                    to_body(w),
                )
            };
            let mut gradient = [0.0; 6];
            if GRADIENT {
                let (_, dr) =
                    rotation_and_derivatives(self.attitude, angles[0], angles[1], angles[2]);
                // World normal n = R n_body; moving the body by a translation changes d by -n; turning it
                // moves the witness point by (dR/d angle) q.
                let n: [f64; 3] =
                    std::array::from_fn(|i| (0..3).map(|j| r_mat[i][j] * n_body[j]).sum());
                for i in 0..3 {
                    gradient[i] = -n[i];
                }
                for (ax, dra) in dr.iter().enumerate() {
                    let v: [f64; 3] =
                        std::array::from_fn(|i| (0..3).map(|j| dra[i][j] * q[j]).sum());
                    gradient[3 + ax] = -(n[0] * v[0] + n[1] * v[1] + n[2] * v[2]);
                }
            }
            visit(ObstacleContact {
                obstacle: k,
                distance,
                gradient,
            });
        }
    }

    /// Smallest signed distance between the body and any obstacle (`f64::INFINITY` without obstacles
    /// within `horizon` metres).
    pub fn clearance(&self, position: [f64; 3], angles: [f64; 3], horizon: f64) -> f64 {
        let mut nearest = f64::INFINITY;
        self.visit_contacts(position, angles, horizon, |c| {
            nearest = nearest.min(c.distance)
        });
        nearest
    }

    /// Whether the body at this pose touches or penetrates an obstacle.
    pub fn collides(&self, position: [f64; 3], angles: [f64; 3]) -> bool {
        self.clearance(position, angles, 0.0) <= 0.0
    }

    /// The penalty `phi` alone: the same exact distances as [`Maze::penalty`], without the gradients (used
    /// where no gradient is needed: line searches).
    pub fn penalty_value(&self, x: &[f64]) -> f64 {
        let m = self.margin;
        let mut phi = 0.0;
        self.visit::<false>([x[0], x[1], x[2]], [x[3], x[4], x[5]], m, |c| {
            if c.distance < m {
                let e = 1.0 - c.distance / m;
                phi += e * e;
            }
        });
        phi
    }

    /// The penalty `phi` and its gradient with respect to `(x, y, z, phi, theta, psi)` of a 12-D state.
    pub fn penalty(&self, x: &[f64], gradient: Option<&mut [f64; 6]>) -> f64 {
        self.penalty_with(x, CollisionJacobian::Exact, gradient)
    }

    /// The penalty `phi` and the Jacobian `jacobian` says the solver sees: the true gradient
    /// ([`CollisionJacobian::Exact`], as [`Maze::penalty`]) or EXOTica's coded one
    /// ([`CollisionJacobian::Exotica`]: `sum over obstacles within the margin of s (2 / m^2) (-grad d)`,
    /// `s = 1` outside the obstacle and `-1` touching or inside it).
    pub fn penalty_with(
        &self,
        x: &[f64],
        jacobian: CollisionJacobian,
        gradient: Option<&mut [f64; 6]>,
    ) -> f64 {
        let m = self.margin;
        let mut phi = 0.0;
        let mut grad = [0.0; 6];
        self.visit_contacts([x[0], x[1], x[2]], [x[3], x[4], x[5]], m, |c| {
            if c.distance < m {
                let e = 1.0 - c.distance / m;
                phi += e * e;
                let dphi_dd = match jacobian {
                    CollisionJacobian::Exact => -2.0 * e / m,
                    CollisionJacobian::Exotica if c.distance <= 0.0 => 2.0 / (m * m),
                    CollisionJacobian::Exotica | CollisionJacobian::ExoticaScale => -2.0 / (m * m),
                };
                for (g, &dd) in grad.iter_mut().zip(&c.gradient) {
                    *g += dphi_dd * dd;
                }
            }
        });
        if let Some(out) = gradient {
            *out = grad;
        }
        phi
    }
}

/// `weight * phi(x)^2` with its exact gradient and Gauss-Newton Hessian; running or terminal.
#[derive(Debug, Clone)]
pub struct CollisionCost {
    maze: Arc<Maze>,
    weight: f64,
    jacobian: CollisionJacobian,
}

impl CollisionCost {
    /// A collision cost of the given weight (for a running cost, include the time step).
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for a negative or non-finite weight.
    pub fn new(maze: Arc<Maze>, weight: f64) -> Result<Self, DynamicsError> {
        crate::error::non_negative("collision weight", weight)?;
        Ok(Self {
            maze,
            weight,
            jacobian: CollisionJacobian::Exact,
        })
    }

    /// The same cost with the solver seeing `jacobian` (its value is unchanged).
    #[must_use]
    pub fn with_jacobian(mut self, jacobian: CollisionJacobian) -> Self {
        self.jacobian = jacobian;
        self
    }

    /// Value, and gradient + Gauss-Newton Hessian added into `lx` / `lxx` (12-D state).
    fn add(
        &self,
        x: &DVector<f64>,
        lx: &mut DVector<f64>,
        lxx: &mut nalgebra::DMatrix<f64>,
    ) -> f64 {
        let mut g = [0.0; 6];
        let phi = self
            .maze
            .penalty_with(x.as_slice(), self.jacobian, Some(&mut g));
        let w = self.weight;
        for i in 0..6 {
            lx[i] += 2.0 * w * phi * g[i];
            for j in 0..6 {
                lxx[(i, j)] += 2.0 * w * g[i] * g[j];
            }
        }
        w * phi * phi
    }

    fn value(&self, x: &DVector<f64>) -> f64 {
        let phi = self.maze.penalty_value(x.as_slice());
        self.weight * phi * phi
    }
}

/// The maze's running cost: `dt (w_u |u|^2 + rho phi^2)`.
#[derive(Debug, Clone)]
pub struct MazeRunningCost {
    effort: QuadraticRunningCost,
    collision: CollisionCost,
}

impl Cost for MazeRunningCost {
    fn nx(&self) -> usize {
        12
    }

    fn nu(&self) -> usize {
        4
    }

    fn value(&self, x: &DVector<f64>, u: &DVector<f64>) -> f64 {
        self.effort.value(x, u) + self.collision.value(x)
    }

    fn derivatives(&self, x: &DVector<f64>, u: &DVector<f64>, d: &mut CostDerivatives) {
        self.effort.derivatives(x, u, d);
        self.collision.add(x, &mut d.lx, &mut d.lxx);
    }
}

/// The maze's terminal cost: `w_T |x - x*|^2 + rho phi^2`.
#[derive(Debug, Clone)]
pub struct MazeTerminalCost {
    goal: QuadraticTerminalCost,
    collision: CollisionCost,
}

impl TerminalCost for MazeTerminalCost {
    fn nx(&self) -> usize {
        12
    }

    fn value(&self, x: &DVector<f64>) -> f64 {
        self.goal.value(x) + self.collision.value(x)
    }

    fn derivatives(&self, x: &DVector<f64>, d: &mut TerminalDerivatives) {
        self.goal.derivatives(x, d);
        self.collision.add(x, &mut d.lx, &mut d.lxx);
    }
}

/// Settings of the maze problem: the quadrotor task, the collision weight, and which derivatives the
/// solver sees.
///
/// [`MazeTask::default`] is the project's maze (exact derivatives); [`MazeTask::authors`] the authors'
/// EXOTica problem, a fidelity mode for testing the paper's numbers (pair it with [`Maze::authors`]). The
/// two derivative fields can be set apart to tell which part of the authors' formulation matters; values,
/// rollouts, bounds and weights never change.
#[derive(Debug, Clone)]
pub struct MazeTask {
    /// Dynamics, horizon, bounds, effort and goal weights (the paper's, as in the obstacle-free problem).
    pub quadrotor: QuadrotorTask,
    /// Collision weight `rho` (the paper: 100), on every knot; the running one is multiplied by `dt`.
    pub collision_weight: f64,
    /// The collision task's Jacobian (default exact).
    pub collision_jacobian: CollisionJacobian,
    /// The quadrotor's control Jacobian with EXOTica's halved yaw entries
    /// ([`Quadrotor::with_exotica_control_jacobian`]; default false).
    pub exotica_control_jacobian: bool,
}

impl Default for MazeTask {
    fn default() -> Self {
        Self {
            quadrotor: QuadrotorTask::default(),
            collision_weight: 100.0,
            collision_jacobian: CollisionJacobian::Exact,
            exotica_control_jacobian: false,
        }
    }
}

impl MazeTask {
    /// The authors' problem: EXOTica's coded collision Jacobian ([`CollisionJacobian::Exotica`]) and its
    /// control Jacobian (halved yaw entries), otherwise [`MazeTask::default`].
    pub fn authors() -> Self {
        Self {
            collision_jacobian: CollisionJacobian::Exotica,
            exotica_control_jacobian: true,
            ..Self::default()
        }
    }
}

/// The maze problem from `x0`: running `dt (|u|^2 + 100 phi^2)`, terminal `1000 |x_T - x*|^2 + 100 phi_T^2`,
/// thrusts in `[0, 5]`, 49 knots, `dt = 0.05`; with the derivatives `task` asks for.
///
/// # Errors
/// [`DynamicsError`] for bad settings or a bad `x0`.
pub fn quadrotor_maze_problem(
    x0: DVector<f64>,
    maze: Arc<Maze>,
    task: &MazeTask,
) -> Result<Problem, DynamicsError> {
    let q = &task.quadrotor;
    let dt = q.params.dt;
    let jacobian = task.collision_jacobian;
    let mut quadrotor = Quadrotor::new(q.params)?;
    if task.exotica_control_jacobian {
        quadrotor = quadrotor.with_exotica_control_jacobian();
    }
    let running = MazeRunningCost {
        effort: QuadraticRunningCost::effort(dt, 12, 4, q.control_weight, false)?,
        collision: CollisionCost::new(Arc::clone(&maze), dt * task.collision_weight)?
            .with_jacobian(jacobian),
    };
    let terminal = MazeTerminalCost {
        goal: QuadraticTerminalCost::new(
            DVector::from_element(12, q.terminal_weight),
            DVector::from_row_slice(&q.goal),
            false,
        )?,
        collision: CollisionCost::new(maze, task.collision_weight)?.with_jacobian(jacobian),
    };
    let model = RunningModel::new(
        Arc::new(quadrotor),
        Arc::new(running),
        Some(ControlBounds::uniform(4, q.u_min, q.u_max)?),
    );
    Ok(Problem::uniform(x0, q.horizon, model, Arc::new(terminal))?)
}
