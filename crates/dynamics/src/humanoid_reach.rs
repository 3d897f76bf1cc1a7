//! A kinematic optimal control problem on the humanoid reaching scene ([`ReachingScene`]): the warm-start
//! benchmark's reach.
//!
//! - **State**: the scene's joint angles `q` (10: torso yaw, pitch, roll and the 7-joint right arm).
//! - **Control**: joint velocities `u`, bounded by the URDF's velocity limits (`<limit velocity>`,
//!   [`velocity_limits`]).
//! - **Dynamics** ([`JointVelocity`]): explicit Euler, `q' = q + dt u`, Jacobians `I` and `dt I`.
//! - **Running cost** ([`ReachRunningCost`]): `dt (w_u |u|^2 + rho phi(q)^2 + w_q lim(q))`.
//! - **Terminal cost** ([`ReachTerminalCost`]): `w_T |hand(q_T) - target|^2 + rho phi(q_T)^2 + w_q lim(q_T)`.
//!
//! `lim(q) = sum max(0, q_j - hi_j)^2 + max(0, lo_j - q_j)^2` keeps the joints within their position
//! limits (the limits moved 0.02 rad inside; the kinematics alone would let the solver leave them: the
//! first reaches tried went up to 0.2 rad past the torso's limits).
//!
//! The collision penalty is the project's (as the maze's): `phi(q) = sum (1 - d / m)^2` over the scene's
//! checked pairs ([`ReachingScene::proximities`]: every body against the bar, the arm's bodies against the
//! torso, pelvis and head) whose signed distance `d` is below the margin `m`. Its gradient is exact:
//! `d phi / d q = sum -2 (1 - d / m) / m  grad d`, with `grad d` from the witness points and normal
//! ([`ReachingScene::distance_gradient`]). The costs `w phi^2` and `w_T |e|^2` take Gauss-Newton Hessians
//! (`2 w grad phi grad phi^T`, `2 w_T J^T J` with `J` the hand point's position Jacobian).
//!
//! **Scratch**: the costs take `&self` but need forward-kinematics buffers; each cost keeps a small pool
//! (a mutex-guarded stack of [`KinematicsData`] and proximity buffers): an evaluation pops one (or makes
//! one when the pool is empty, the first time on each concurrent thread) and pushes it back, so steady
//! state allocates nothing (the distance gradients use [`ReachingScene::distance_gradient_into`] with the
//! scratch's Jacobian).
//!
//! **Choices** ([`ReachTask::default`]): 49 running knots (50 knots) of `dt = 0.04 s` (a 2 s reach: the
//! memory's RRT paths are 1 to 3 rad long in joint space, well within the velocity limits); `w_u = 0.1`
//! (smooth motions, small beside the goal term); `w_T = 1e4` (2 cm of error costs 4, the whole effort of
//! a typical reach about 1); `rho = 100` and a margin of 3 cm (the penalty is then `rho` at contact and
//! rises steeply inside a body, while a pose 3 cm clear pays nothing; a wider margin pushes the hand off a
//! target that lies 3 cm from the bar's axis, 0.5 cm from its surface); `w_q = 1e4`.

use std::sync::{Arc, Mutex};

use nalgebra::{DMatrix, DVector};
use ocp_core::{
    ControlBounds, Cost, CostDerivatives, Dynamics, Problem, RunningModel, TerminalCost,
    TerminalDerivatives,
};

use crate::error::{non_negative, positive};
use crate::{DynamicsError, KinematicsData, Proximity, ReachingScene, UrdfModel};

/// The velocity limits of the model's movable joints, in `q` order (file order; `<limit velocity>`).
///
/// # Errors
/// [`DynamicsError::Urdf`] for a movable joint without a limit or with a non-positive velocity limit.
pub fn velocity_limits(model: &UrdfModel) -> Result<Vec<f64>, DynamicsError> {
    model
        .joints()
        .iter()
        .filter(|j| j.joint_type.is_movable())
        .map(|j| match j.limit {
            Some(l) if l.velocity > 0.0 && l.velocity.is_finite() => Ok(l.velocity),
            _ => Err(DynamicsError::Urdf {
                element: format!("joint \"{}\"", j.name),
                message: "needs a positive, finite <limit velocity> for the reaching problem"
                    .into(),
            }),
        })
        .collect()
}

/// Joint-velocity kinematics: `q' = q + dt u`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointVelocity {
    nq: usize,
    dt: f64,
}

impl JointVelocity {
    /// Kinematics of `nq` joints with time step `dt`.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for a non-positive `dt`.
    pub fn new(nq: usize, dt: f64) -> Result<Self, DynamicsError> {
        positive("dt", dt)?;
        Ok(Self { nq, dt })
    }
}

impl Dynamics for JointVelocity {
    fn nx(&self) -> usize {
        self.nq
    }

    fn nu(&self) -> usize {
        self.nq
    }

    fn step(&self, x: &DVector<f64>, u: &DVector<f64>, xnext: &mut DVector<f64>) {
        for i in 0..self.nq {
            xnext[i] = x[i] + self.dt * u[i];
        }
    }

    fn jacobians(
        &self,
        _x: &DVector<f64>,
        _u: &DVector<f64>,
        fx: &mut DMatrix<f64>,
        fu: &mut DMatrix<f64>,
    ) {
        fx.fill(0.0);
        fu.fill(0.0);
        for i in 0..self.nq {
            fx[(i, i)] = 1.0;
            fu[(i, i)] = self.dt;
        }
    }
}

/// Settings of [`humanoid_reach_problem`] (see the module documentation for the choices).
#[derive(Debug, Clone, PartialEq)]
pub struct ReachTask {
    /// Running knots (the trajectory has one more knot).
    pub horizon: usize,
    /// Time step (s).
    pub dt: f64,
    /// Effort weight `w_u`.
    pub control_weight: f64,
    /// Weight `w_T` of the hand's squared distance to the target at the last knot (per m^2).
    pub terminal_weight: f64,
    /// Collision weight `rho` (the running one is multiplied by `dt`).
    pub collision_weight: f64,
    /// The penalty's margin `m` (m): pairs farther apart pay nothing.
    pub margin: f64,
    /// Weight `w_q` of the joint-limit penalty (the running one is multiplied by `dt`).
    pub limit_weight: f64,
    /// The joint-limit penalty starts this far inside each limit (rad).
    pub limit_margin: f64,
}

impl Default for ReachTask {
    /// 49 running knots of 0.04 s, `w_u = 0.1`, `w_T = 1e4`, `rho = 100`, margin 3 cm, joint-limit
    /// weight 1e4 from 0.02 rad inside the limits.
    fn default() -> Self {
        Self {
            horizon: 49,
            dt: 0.04,
            control_weight: 0.1,
            terminal_weight: 1.0e4,
            collision_weight: 100.0,
            margin: 0.03,
            limit_weight: 1.0e4,
            limit_margin: 0.02,
        }
    }
}

/// Forward-kinematics buffers of one evaluation.
struct Scratch {
    data: KinematicsData,
    proximities: Vec<Proximity>,
    grad_d: Vec<f64>,
    jac: DMatrix<f64>,
    jac_d: DMatrix<f64>,
}

/// The collision penalty `phi(q)` of a scene with a margin, its gradient, and a scratch pool.
pub struct ReachPenalty {
    scene: Arc<ReachingScene>,
    margin: f64,
    lower: Vec<f64>,
    upper: Vec<f64>,
    pool: Mutex<Vec<Scratch>>,
}

impl std::fmt::Debug for ReachPenalty {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ReachPenalty")
            .field("margin", &self.margin)
            .finish()
    }
}

impl ReachPenalty {
    /// The penalty of `scene` with margin `margin` (m).
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for a non-positive margin.
    pub fn new(scene: Arc<ReachingScene>, margin: f64) -> Result<Self, DynamicsError> {
        Self::with_limit_margin(scene, margin, 0.0)
    }

    /// The penalty with the joint-limit penalty starting `limit_margin` (rad) inside each limit.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for a non-positive margin or a negative limit margin.
    pub fn with_limit_margin(
        scene: Arc<ReachingScene>,
        margin: f64,
        limit_margin: f64,
    ) -> Result<Self, DynamicsError> {
        positive("margin", margin)?;
        non_negative("limit margin", limit_margin)?;
        let tree = scene.tree();
        let lower = tree
            .lower_limits()
            .iter()
            .map(|v| v + limit_margin)
            .collect();
        let upper = tree
            .upper_limits()
            .iter()
            .map(|v| v - limit_margin)
            .collect();
        Ok(Self {
            scene,
            margin,
            lower,
            upper,
            pool: Mutex::new(Vec::new()),
        })
    }

    /// The joint-limit penalty `sum max(0, q - hi)^2 + max(0, lo - q)^2` (limits moved inside by the
    /// limit margin); adds `w` times its gradient and (exact, piecewise constant) Hessian into `lx`, `lxx`
    /// when given; returns the unweighted value.
    pub fn limit_value(
        &self,
        q: &[f64],
        w: f64,
        mut out: Option<(&mut DVector<f64>, &mut DMatrix<f64>)>,
    ) -> f64 {
        let mut v = 0.0;
        for (j, &qj) in q.iter().enumerate() {
            let (lo, hi) = (self.lower[j], self.upper[j]);
            let e = if qj > hi {
                qj - hi
            } else if qj < lo {
                qj - lo
            } else {
                continue;
            };
            v += e * e;
            if let Some((lx, lxx)) = out.as_mut() {
                lx[j] += 2.0 * w * e;
                lxx[(j, j)] += 2.0 * w;
            }
        }
        v
    }

    /// The scene.
    pub fn scene(&self) -> &ReachingScene {
        &self.scene
    }

    /// The margin (m).
    pub fn margin(&self) -> f64 {
        self.margin
    }

    fn with_scratch<R>(&self, f: impl FnOnce(&mut Scratch) -> R) -> R {
        let popped = self.pool.lock().ok().and_then(|mut p| p.pop());
        let mut s = popped.unwrap_or_else(|| Scratch {
            data: self.scene.data(),
            proximities: Vec::new(),
            grad_d: vec![0.0; self.scene.tree().nq()],
            jac: DMatrix::zeros(3, self.scene.tree().nq()),
            jac_d: DMatrix::zeros(3, self.scene.tree().nq()),
        });
        let r = f(&mut s);
        if let Ok(mut p) = self.pool.lock() {
            p.push(s);
        }
        r
    }

    /// `phi(q)`, and its gradient into `grad` when given (nq entries). A `q` of the wrong length gives
    /// NaN (the solver then rejects the step).
    pub fn value(&self, q: &[f64], grad: Option<&mut [f64]>) -> f64 {
        self.with_scratch(|s| self.value_with(q, grad, s))
            .unwrap_or(f64::NAN)
    }

    fn value_with(
        &self,
        q: &[f64],
        mut grad: Option<&mut [f64]>,
        s: &mut Scratch,
    ) -> Result<f64, DynamicsError> {
        let m = self.margin;
        self.scene.proximities(q, &mut s.data, &mut s.proximities)?;
        if let Some(g) = grad.as_deref_mut() {
            g.fill(0.0);
        }
        let mut phi = 0.0;
        for p in &s.proximities {
            if p.distance >= m {
                continue;
            }
            let e = 1.0 - p.distance / m;
            phi += e * e;
            if let Some(g) = grad.as_deref_mut() {
                self.scene.distance_gradient_into(
                    q,
                    p,
                    &mut s.data,
                    &mut s.jac_d,
                    &mut s.grad_d,
                )?;
                let dphi_dd = -2.0 * e / m;
                for (gi, &di) in g.iter_mut().zip(&s.grad_d) {
                    *gi += dphi_dd * di;
                }
            }
        }
        Ok(phi)
    }

    /// The hand point's error `hand(q) - target` and its `3 x nq` Jacobian.
    fn hand_error(&self, q: &[f64], jac: Option<&mut DMatrix<f64>>) -> Option<[f64; 3]> {
        self.with_scratch(|s| {
            let p = self.scene.hand_position(q, &mut s.data).ok()?;
            if let Some(j) = jac {
                self.scene
                    .tree()
                    .point_jacobian(
                        q,
                        self.scene.hand_link(),
                        self.scene.hand_point(),
                        &mut s.data,
                        &mut s.jac,
                    )
                    .ok()?;
                j.copy_from(&s.jac);
            }
            let t = self.scene.target();
            Some([p.x - t.x, p.y - t.y, p.z - t.z])
        })
    }

    /// Adds `w phi^2`'s gradient and Gauss-Newton Hessian into `lx`, `lxx`; returns the value.
    fn add(&self, w: f64, q: &DVector<f64>, lx: &mut DVector<f64>, lxx: &mut DMatrix<f64>) -> f64 {
        let n = q.len();
        // The gradient on the stack for robots of up to 32 joints (no allocation per evaluation).
        let mut stack = [0.0f64; 32];
        let mut heap = Vec::new();
        let g: &mut [f64] = if n <= stack.len() {
            &mut stack[..n]
        } else {
            heap.resize(n, 0.0);
            &mut heap
        };
        let phi = self.value(q.as_slice(), Some(&mut *g));
        for i in 0..n {
            lx[i] += 2.0 * w * phi * g[i];
            for j in 0..n {
                lxx[(i, j)] += 2.0 * w * g[i] * g[j];
            }
        }
        w * phi * phi
    }
}

/// The running cost `dt (w_u |u|^2 + rho phi(q)^2)`.
#[derive(Debug)]
pub struct ReachRunningCost {
    penalty: Arc<ReachPenalty>,
    dt: f64,
    control_weight: f64,
    collision_weight: f64,
    limit_weight: f64,
}

impl ReachRunningCost {
    /// The running cost with time step `dt`, effort weight `w_u` and collision weight `rho`.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for a non-positive `dt` or negative weights.
    pub fn new(
        penalty: Arc<ReachPenalty>,
        dt: f64,
        control_weight: f64,
        collision_weight: f64,
    ) -> Result<Self, DynamicsError> {
        positive("dt", dt)?;
        non_negative("control weight", control_weight)?;
        non_negative("collision weight", collision_weight)?;
        Ok(Self {
            penalty,
            dt,
            control_weight,
            collision_weight,
            limit_weight: 0.0,
        })
    }

    /// The same cost with the joint-limit penalty of weight `w_q` (times `dt`).
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for a negative weight.
    pub fn with_limit_weight(mut self, limit_weight: f64) -> Result<Self, DynamicsError> {
        non_negative("limit weight", limit_weight)?;
        self.limit_weight = limit_weight;
        Ok(self)
    }
}

impl Cost for ReachRunningCost {
    fn nx(&self) -> usize {
        self.penalty.scene.tree().nq()
    }

    fn nu(&self) -> usize {
        self.nx()
    }

    fn value(&self, x: &DVector<f64>, u: &DVector<f64>) -> f64 {
        let phi = self.penalty.value(x.as_slice(), None);
        let lim = self.penalty.limit_value(x.as_slice(), 0.0, None);
        self.dt
            * (self.control_weight * u.norm_squared()
                + self.collision_weight * phi * phi
                + self.limit_weight * lim)
    }

    fn derivatives(&self, x: &DVector<f64>, u: &DVector<f64>, d: &mut CostDerivatives) {
        d.fill_zero();
        let g = 2.0 * self.dt * self.control_weight;
        for i in 0..u.len() {
            d.lu[i] = g * u[i];
            d.luu[(i, i)] = g;
        }
        self.penalty
            .add(self.dt * self.collision_weight, x, &mut d.lx, &mut d.lxx);
        self.penalty.limit_value(
            x.as_slice(),
            self.dt * self.limit_weight,
            Some((&mut d.lx, &mut d.lxx)),
        );
    }
}

/// The terminal cost `w_T |hand(q) - target|^2 + rho phi(q)^2`.
#[derive(Debug)]
pub struct ReachTerminalCost {
    penalty: Arc<ReachPenalty>,
    terminal_weight: f64,
    collision_weight: f64,
    limit_weight: f64,
}

impl ReachTerminalCost {
    /// The terminal cost with goal weight `w_T` and collision weight `rho`.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for negative weights.
    pub fn new(
        penalty: Arc<ReachPenalty>,
        terminal_weight: f64,
        collision_weight: f64,
    ) -> Result<Self, DynamicsError> {
        non_negative("terminal weight", terminal_weight)?;
        non_negative("collision weight", collision_weight)?;
        Ok(Self {
            penalty,
            terminal_weight,
            collision_weight,
            limit_weight: 0.0,
        })
    }

    /// The same cost with the joint-limit penalty of weight `w_q`.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for a negative weight.
    pub fn with_limit_weight(mut self, limit_weight: f64) -> Result<Self, DynamicsError> {
        non_negative("limit weight", limit_weight)?;
        self.limit_weight = limit_weight;
        Ok(self)
    }
}

impl TerminalCost for ReachTerminalCost {
    fn nx(&self) -> usize {
        self.penalty.scene.tree().nq()
    }

    fn value(&self, x: &DVector<f64>) -> f64 {
        let Some(e) = self.penalty.hand_error(x.as_slice(), None) else {
            return f64::NAN;
        };
        let phi = self.penalty.value(x.as_slice(), None);
        self.terminal_weight * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
            + self.collision_weight * phi * phi
            + self.limit_weight * self.penalty.limit_value(x.as_slice(), 0.0, None)
    }

    fn derivatives(&self, x: &DVector<f64>, d: &mut TerminalDerivatives) {
        d.fill_zero();
        let n = x.len();
        let mut jac = DMatrix::zeros(3, n);
        let Some(e) = self.penalty.hand_error(x.as_slice(), Some(&mut jac)) else {
            d.lx.fill(f64::NAN);
            return;
        };
        let w = 2.0 * self.terminal_weight;
        let e = nalgebra::Vector3::new(e[0], e[1], e[2]);
        d.lx += w * jac.transpose() * e;
        d.lxx += w * jac.transpose() * &jac;
        self.penalty
            .add(self.collision_weight, x, &mut d.lx, &mut d.lxx);
        self.penalty.limit_value(
            x.as_slice(),
            self.limit_weight,
            Some((&mut d.lx, &mut d.lxx)),
        );
    }
}

/// The reaching problem from `q0` in `scene`: [`JointVelocity`] kinematics, [`ReachRunningCost`],
/// [`ReachTerminalCost`], controls within `+- velocity_limits`, `task`'s horizon and weights.
///
/// # Errors
/// [`DynamicsError::Dimension`] for a `q0` or `velocity_limits` of the wrong length;
/// [`DynamicsError::InvalidParameter`] for bad settings; [`DynamicsError::Problem`] for a non-finite
/// `q0` or a zero horizon.
pub fn humanoid_reach_problem(
    q0: DVector<f64>,
    scene: Arc<ReachingScene>,
    velocity_limits: &[f64],
    task: &ReachTask,
) -> Result<Problem, DynamicsError> {
    let nq = scene.tree().nq();
    for (what, found) in [
        ("start configuration length", q0.len()),
        ("velocity limits length", velocity_limits.len()),
    ] {
        if found != nq {
            return Err(DynamicsError::Dimension {
                what,
                expected: nq,
                found,
            });
        }
    }
    for &v in velocity_limits {
        positive("velocity limit", v)?;
    }
    let penalty = Arc::new(ReachPenalty::with_limit_margin(
        scene,
        task.margin,
        task.limit_margin,
    )?);
    let running = ReachRunningCost::new(
        Arc::clone(&penalty),
        task.dt,
        task.control_weight,
        task.collision_weight,
    )?
    .with_limit_weight(task.limit_weight)?;
    let terminal = ReachTerminalCost::new(penalty, task.terminal_weight, task.collision_weight)?
        .with_limit_weight(task.limit_weight)?;
    let upper = DVector::from_row_slice(velocity_limits);
    let bounds = ControlBounds::new(-&upper, upper)?;
    let model = RunningModel::new(
        Arc::new(JointVelocity::new(nq, task.dt)?),
        Arc::new(running),
        Some(bounds),
    );
    Ok(Problem::uniform(
        q0,
        task.horizon,
        model,
        Arc::new(terminal),
    )?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::HUMANOID_UPPER_BODY_URDF;
    use ocp_core::finite_diff::{check_cost, check_dynamics, check_terminal};

    fn scene() -> Arc<ReachingScene> {
        Arc::new(ReachingScene::paper().unwrap())
    }

    fn limits() -> Vec<f64> {
        velocity_limits(&UrdfModel::parse(HUMANOID_UPPER_BODY_URDF).unwrap()).unwrap()
    }

    /// A pose whose forearm comes within the margin of the bar (reaching forward at bar height).
    fn near_bar(scene: &ReachingScene) -> Vec<f64> {
        // Shoulder pitch forward until some pair is within 3 cm (but not in contact).
        let mut data = scene.data();
        let mut q = scene.home().to_vec();
        for k in 0..400 {
            q[3] = -0.005 * f64::from(k);
            let d = scene.min_distance(&q, &mut data).unwrap();
            if d < 0.02 && d > 0.002 {
                return q;
            }
        }
        panic!("no pose near the bar found");
    }

    #[test]
    fn velocity_limits_follow_the_urdf() {
        let v = limits();
        assert_eq!(v.len(), 10);
        assert_eq!(v[0], 5.89);
        assert_eq!(v[9], 1.0);
    }

    #[test]
    fn dynamics_jacobians_match_finite_differences() {
        let d = JointVelocity::new(10, 0.04).unwrap();
        let x = DVector::from_fn(10, |i, _| 0.1 * i as f64);
        let u = DVector::from_fn(10, |i, _| 0.3 - 0.05 * i as f64);
        let r = check_dynamics(&d, &x, &u, 1e-6).unwrap();
        assert!(r.max_error() < 1e-8, "{r:?}");
        let mut next = DVector::zeros(10);
        d.step(&x, &u, &mut next);
        assert!((next[1] - (0.1 + 0.04 * 0.25)).abs() < 1e-15);
    }

    #[test]
    fn home_pose_values() {
        let scene = scene();
        let task = ReachTask::default();
        let p = humanoid_reach_problem(
            DVector::from_row_slice(scene.home()),
            Arc::clone(&scene),
            &limits(),
            &task,
        )
        .unwrap();
        assert_eq!((p.horizon(), p.nx(), p.nu()), (49, 10, 10));
        let home = DVector::from_row_slice(scene.home());
        // Home is more than 3 cm clear of everything: no penalty; the running cost is the effort.
        let pen = ReachPenalty::new(Arc::clone(&scene), task.margin).unwrap();
        assert_eq!(pen.value(home.as_slice(), None), 0.0);
        let u = DVector::from_element(10, 0.5);
        let rc = &p.running()[0].cost;
        assert!((rc.value(&home, &u) - 0.04 * 0.1 * 10.0 * 0.25).abs() < 1e-12);
        // The terminal cost is w_T |hand - target|^2.
        let mut data = scene.data();
        let hand = scene.hand_position(scene.home(), &mut data).unwrap();
        let e2 = (hand - scene.target()).norm_squared();
        assert!((p.terminal().value(&home) - 1e4 * e2).abs() < 1e-9);
        let b = p.running()[0].bounds.as_ref().unwrap();
        assert_eq!(b.upper()[9], 1.0);
        assert_eq!(b.lower()[0], -5.89);
    }

    #[test]
    fn penalty_grows_into_the_margin() {
        let scene = scene();
        let q = near_bar(&scene);
        let pen = ReachPenalty::new(Arc::clone(&scene), 0.03).unwrap();
        let mut data = scene.data();
        let mut prox = Vec::new();
        scene.proximities(&q, &mut data, &mut prox).unwrap();
        let expected: f64 = prox
            .iter()
            .filter(|p| p.distance < 0.03)
            .map(|p| (1.0 - p.distance / 0.03).powi(2))
            .sum();
        assert!(expected > 0.0);
        assert!((pen.value(&q, None) - expected).abs() < 1e-12);
    }

    #[test]
    fn cost_gradients_match_finite_differences() {
        let scene = scene();
        let q = near_bar(&scene);
        let p = humanoid_reach_problem(
            DVector::from_row_slice(&q),
            Arc::clone(&scene),
            &limits(),
            &ReachTask::default(),
        )
        .unwrap();
        let x = DVector::from_row_slice(&q);
        let u = DVector::from_fn(10, |i, _| 0.2 - 0.03 * i as f64);
        let r = check_cost(&*p.running()[0].cost, &x, &u, 1e-7).unwrap();
        for b in &r.blocks {
            // lxx is Gauss-Newton: not the exact Hessian.
            if b.name != "lxx" {
                assert!(b.error < 1e-4, "{} {}", b.name, b.error);
            }
        }
        let r = check_terminal(&**p.terminal(), &x, 1e-7).unwrap();
        assert!(r.blocks[0].error < 1e-4, "{:?}", r.blocks[0]);
        // Away from obstacles (home) the terminal Hessian is 2 w_T J^T J, the Gauss-Newton part.
        let home = DVector::from_row_slice(scene.home());
        let r = check_terminal(&**p.terminal(), &home, 1e-7).unwrap();
        assert!(r.blocks[0].error < 1e-5, "{:?}", r.blocks[0]);
    }

    #[test]
    fn joint_limit_penalty_values_and_gradients() {
        let scene = scene();
        let p = humanoid_reach_problem(
            DVector::from_row_slice(scene.home()),
            Arc::clone(&scene),
            &limits(),
            &ReachTask::default(),
        )
        .unwrap();
        let mut x = DVector::from_row_slice(scene.home());
        // Torso roll 0.05 rad past its upper limit (0.255): 0.07 past the moved limit, clear of the bar.
        x[2] = 0.305;
        let u = DVector::zeros(10);
        let v = p.running()[0].cost.value(&x, &u);
        assert!((v - 0.04 * 1e4 * 0.07f64.powi(2)).abs() < 1e-9, "{v}");
        let r = check_cost(&*p.running()[0].cost, &x, &u, 1e-7).unwrap();
        assert!(r.max_error() < 1e-4, "{r:?}");
        let r = check_terminal(&**p.terminal(), &x, 1e-7).unwrap();
        assert!(r.blocks[0].error < 1e-4, "{:?}", r.blocks[0]);
    }
}
