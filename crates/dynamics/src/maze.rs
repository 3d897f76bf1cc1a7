//! The paper's quadrotor maze: three capsules through the origin along x, y and z, a collision penalty with
//! exact gradients from parry3d's contact queries, and the maze problem.
//!
//! The authors' scene used capsules of radius 0.4 m, 10 m tip to tip; the quadrotor's collision body is a
//! cylinder of radius 0.4 m and height 0.22 m (a stand-in for the convex hull of the hector quadrotor mesh,
//! 0.79 m across and 0.22 m tall) whose axis is the body z axis, posed by the state's position and Euler
//! angles (`R = Rz(psi) Rx(phi) Ry(theta)`, as the dynamics).
//!
//! Penalty: `phi = sum over obstacles with signed distance d < margin of (1 - d / margin)^2` (margin 1 m).
//! Its gradient comes from the contact's normal and witness point: moving the body changes `d` by
//! `-n . v` where `n` is the contact normal (from the body to the obstacle) and `v` the witness point's
//! velocity. Costs `w phi^2` use the Gauss-Newton Hessian `2 w grad(phi) grad(phi)^T`.

use std::sync::Arc;

use nalgebra::DVector;
use ocp_core::{
    ControlBounds, Cost, CostDerivatives, Problem, RunningModel, TerminalCost, TerminalDerivatives,
};
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::query::{self, PointQuery};
use parry3d_f64::shape::{Capsule, Cylinder};

use crate::error::{DynamicsError, positive};
use crate::{QuadraticRunningCost, QuadraticTerminalCost, Quadrotor, QuadrotorTask};

/// Static obstacles and the quadrotor's collision body.
#[derive(Clone)]
pub struct Maze {
    obstacles: Vec<Capsule>,
    body: Cylinder,
    margin: f64,
}

impl std::fmt::Debug for Maze {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Maze")
            .field("obstacles", &self.obstacles.len())
            .field("body_radius", &self.body.radius)
            .field("body_half_height", &self.body.half_height)
            .field("margin", &self.margin)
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

/// Euler-angle rotation `Rz(psi) Rx(phi) Ry(theta)` and its three partial derivatives, row-major.
fn rotation_and_derivatives(phi: f64, theta: f64, psi: f64) -> ([[f64; 3]; 3], [[[f64; 3]; 3]; 3]) {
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
    let r = mul(&mul(&rz, &rx), &ry);
    let d_phi = mul(&mul(&rz, &drx), &ry);
    let d_theta = mul(&mul(&rz, &rx), &dry);
    let d_psi = mul(&mul(&drz, &rx), &ry);
    (r, [d_phi, d_theta, d_psi])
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
        }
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

    fn body_pose(position: [f64; 3], angles: [f64; 3]) -> Pose {
        let [phi, theta, psi] = angles;
        // The cylinder's axis is its local y; the body's axis is z: a fixed quarter turn about x.
        let rotation = Rotation::from_rotation_z(psi)
            * Rotation::from_rotation_x(phi)
            * Rotation::from_rotation_y(theta)
            * Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2);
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
        mut visit: impl FnMut(ObstacleContact),
    ) {
        let pose = Self::body_pose(position, angles);
        let identity = Pose::IDENTITY;
        let (r_mat, dr) = rotation_and_derivatives(angles[0], angles[1], angles[2]);
        let center = Vector::from_array(position);
        // Radius of a ball around the body's centre that contains the body.
        let body_bound = (self.body.radius * self.body.radius
            + self.body.half_height * self.body.half_height)
            .sqrt();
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
            // Distance from the body to the capsule's axis point s(t) is convex in t: minimise it by golden
            // section with parry's exact point projection onto the cylinder. This gives witness points and
            // normal to machine precision (GJK stops at a relative distance gap of sqrt(10 eps), which leaves
            // the normal, hence the gradient, wrong by ~1e-4).
            let dist_at = |t: f64| {
                let s = a + ab * t;
                let proj = self.body.project_point(&pose, s, true);
                (
                    s,
                    proj.point,
                    if proj.is_inside {
                        0.0
                    } else {
                        (s - proj.point).length()
                    },
                )
            };
            // The minimiser lies within the body's bounding radius of the axis point nearest the centre:
            // L^2 (t - t_c)^2 <= (D + bound)^2 - D^2 with D that point's distance to the centre.
            let d_center = (a + ab * t_center - center).length();
            let half_width = if ab.length_squared() > 0.0 {
                (((d_center + body_bound).powi(2) - d_center * d_center).max(0.0)).sqrt()
                    / ab.length()
            } else {
                0.0
            };
            let (mut lo, mut hi) = (
                (t_center - half_width).max(0.0),
                (t_center + half_width).min(1.0),
            );
            let golden = 0.5 * (5f64.sqrt() - 1.0);
            let mut x1 = hi - golden * (hi - lo);
            let mut x2 = lo + golden * (hi - lo);
            let (mut f1, mut f2) = (dist_at(x1).2, dist_at(x2).2);
            // 60 golden steps shrink the bracket by 1e-12.5.
            for _ in 0..60 {
                if f1 <= f2 {
                    hi = x2;
                    x2 = x1;
                    f2 = f1;
                    x1 = hi - golden * (hi - lo);
                    f1 = dist_at(x1).2;
                } else {
                    lo = x1;
                    x1 = x2;
                    f1 = f2;
                    x2 = lo + golden * (hi - lo);
                    f2 = dist_at(x2).2;
                }
            }
            let candidates = [dist_at(0.0), dist_at(1.0), dist_at(0.5 * (lo + hi))];
            let (s, p1, axis_dist) = candidates
                .into_iter()
                .min_by(|u, v| u.2.total_cmp(&v.2))
                .unwrap_or((a, a, f64::INFINITY));
            let (distance, n, point1) = if axis_dist > 1e-9 {
                let d = axis_dist - r;
                if d >= prediction {
                    continue;
                }
                ((d), ((s - p1) / axis_dist).to_array(), p1)
            } else {
                // The capsule's axis enters the body: deep penetration; EPA gives depth and normal.
                let Ok(Some(c)) =
                    query::contact(&pose, &self.body, &identity, obstacle, prediction)
                else {
                    continue;
                };
                (c.dist, c.normal1.to_array(), c.point1)
            };
            let w = (point1 - center).to_array();
            // Witness point in the body frame: q = R^T w.
            let q: [f64; 3] = std::array::from_fn(|j| (0..3).map(|i| r_mat[i][j] * w[i]).sum());
            let mut gradient = [0.0; 6];
            for i in 0..3 {
                gradient[i] = -n[i];
            }
            for (ax, dra) in dr.iter().enumerate() {
                let v: [f64; 3] = std::array::from_fn(|i| (0..3).map(|j| dra[i][j] * q[j]).sum());
                gradient[3 + ax] = -(n[0] * v[0] + n[1] * v[1] + n[2] * v[2]);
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

    /// A lower bound of the body's distance to a capsule: centre-to-axis distance minus both radii.
    fn lower_bound_distance(&self, center: Vector, obstacle: &Capsule) -> f64 {
        let body_bound = (self.body.radius * self.body.radius
            + self.body.half_height * self.body.half_height)
            .sqrt();
        let (a, b) = (obstacle.segment.a, obstacle.segment.b);
        let ab = b - a;
        let t = if ab.length_squared() > 0.0 {
            ((center - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (a + ab * t - center).length() - body_bound - obstacle.radius
    }

    /// The penalty `phi` alone, from parry's contact queries (GJK/EPA; its distances are accurate to about
    /// 5e-8 relative, far below what the costs resolve). Used where no gradient is needed (line searches).
    pub fn penalty_value(&self, x: &[f64]) -> f64 {
        let pose = Self::body_pose([x[0], x[1], x[2]], [x[3], x[4], x[5]]);
        let m = self.margin;
        let mut phi = 0.0;
        let center = Vector::from_array([x[0], x[1], x[2]]);
        for obstacle in &self.obstacles {
            if self.lower_bound_distance(center, obstacle) > m {
                continue;
            }
            if let Ok(Some(c)) = query::contact(&pose, &self.body, &Pose::IDENTITY, obstacle, m)
                && c.dist < m
            {
                let e = 1.0 - c.dist / m;
                phi += e * e;
            }
        }
        phi
    }

    /// The penalty `phi` and its gradient with respect to `(x, y, z, phi, theta, psi)` of a 12-D state.
    pub fn penalty(&self, x: &[f64], gradient: Option<&mut [f64; 6]>) -> f64 {
        let m = self.margin;
        let mut phi = 0.0;
        let mut grad = [0.0; 6];
        self.visit_contacts([x[0], x[1], x[2]], [x[3], x[4], x[5]], m, |c| {
            if c.distance < m {
                let e = 1.0 - c.distance / m;
                phi += e * e;
                let dphi_dd = -2.0 * e / m;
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
}

impl CollisionCost {
    /// A collision cost of the given weight (for a running cost, include the time step).
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for a negative or non-finite weight.
    pub fn new(maze: Arc<Maze>, weight: f64) -> Result<Self, DynamicsError> {
        crate::error::non_negative("collision weight", weight)?;
        Ok(Self { maze, weight })
    }

    /// Value, and gradient + Gauss-Newton Hessian added into `lx` / `lxx` (12-D state).
    fn add(
        &self,
        x: &DVector<f64>,
        lx: &mut DVector<f64>,
        lxx: &mut nalgebra::DMatrix<f64>,
    ) -> f64 {
        let mut g = [0.0; 6];
        let phi = self.maze.penalty(x.as_slice(), Some(&mut g));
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

/// Settings of the maze problem: the quadrotor task plus the collision weight.
#[derive(Debug, Clone)]
pub struct MazeTask {
    /// Dynamics, horizon, bounds, effort and goal weights (the paper's, as in the obstacle-free problem).
    pub quadrotor: QuadrotorTask,
    /// Collision weight `rho` (the paper: 100), on every knot; the running one is multiplied by `dt`.
    pub collision_weight: f64,
}

impl Default for MazeTask {
    fn default() -> Self {
        Self {
            quadrotor: QuadrotorTask::default(),
            collision_weight: 100.0,
        }
    }
}

/// The maze problem from `x0`: running `dt (|u|^2 + 100 phi^2)`, terminal `1000 |x_T - x*|^2 + 100 phi_T^2`,
/// thrusts in `[0, 5]`, 49 knots, `dt = 0.05`.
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
    let running = MazeRunningCost {
        effort: QuadraticRunningCost::effort(dt, 12, 4, q.control_weight, false)?,
        collision: CollisionCost::new(Arc::clone(&maze), dt * task.collision_weight)?,
    };
    let terminal = MazeTerminalCost {
        goal: QuadraticTerminalCost::new(
            DVector::from_element(12, q.terminal_weight),
            DVector::from_row_slice(&q.goal),
            false,
        )?,
        collision: CollisionCost::new(maze, task.collision_weight)?,
    };
    let model = RunningModel::new(
        Arc::new(Quadrotor::new(q.params)?),
        Arc::new(running),
        Some(ControlBounds::uniform(4, q.u_min, q.u_max)?),
    );
    Ok(Problem::uniform(x0, q.horizon, model, Arc::new(terminal))?)
}
