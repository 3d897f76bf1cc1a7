//! The paper's cart-pole (EXOTica's `CartpoleDynamicsSolver`, after Tedrake's *Underactuated Robotics*).
//!
//! State `[x, theta, xdot, thetadot]` (cart position in m, pole angle in rad with `theta = 0` hanging
//! down and upright at `theta = +-pi`, no angle wrapping), control the horizontal force on the cart (N).
//! Explicit Euler: `x' = x + dt * f(x, u)`.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};
use ocp_core::{ControlBounds, Dynamics, Problem, RunningModel, TerminalCost, TerminalDerivatives};

use crate::QuadraticRunningCost;
use crate::error::{DynamicsError, positive};

/// Physical and discretisation constants of the paper's cart-pole.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartpoleParams {
    /// Cart mass (kg).
    pub mc: f64,
    /// Pole mass (kg).
    pub mp: f64,
    /// Pole length (m).
    pub l: f64,
    /// Gravity (m/s^2).
    pub g: f64,
    /// Time step (s).
    pub dt: f64,
}

impl Default for CartpoleParams {
    /// The paper's values: `mc = mp = 1`, `l = 1`, `g = 9.81`, `dt = 0.05`.
    fn default() -> Self {
        Self {
            mc: 1.0,
            mp: 1.0,
            l: 1.0,
            g: 9.81,
            dt: 0.05,
        }
    }
}

/// The cart-pole dynamics, explicit Euler.
#[derive(Debug, Clone, PartialEq)]
pub struct Cartpole {
    p: CartpoleParams,
}

impl Cartpole {
    /// A checked model (masses, length and `dt` positive; `g` finite).
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`].
    pub fn new(p: CartpoleParams) -> Result<Self, DynamicsError> {
        positive("mc", p.mc)?;
        positive("mp", p.mp)?;
        positive("l", p.l)?;
        positive("dt", p.dt)?;
        if !p.g.is_finite() {
            return Err(DynamicsError::InvalidParameter {
                name: "g",
                value: p.g,
                why: "must be finite",
            });
        }
        Ok(Self { p })
    }

    /// The parameters.
    pub fn params(&self) -> &CartpoleParams {
        &self.p
    }

    /// Continuous-time accelerations `(xdd, thdd)`.
    pub fn accelerations(&self, th: f64, thd: f64, u: f64) -> (f64, f64) {
        let CartpoleParams { mc, mp, l, g, .. } = self.p;
        let (s, c) = th.sin_cos();
        let xdd = (u + mp * s * (l * thd * thd + g * c)) / (mc + mp * s * s);
        let thdd =
            -(l * mp * c * s * thd * thd + u * c + (mc + mp) * g * s) / (l * mc + l * mp * s * s);
        (xdd, thdd)
    }
}

impl Dynamics for Cartpole {
    fn nx(&self) -> usize {
        4
    }

    fn nu(&self) -> usize {
        1
    }

    fn step(&self, x: &DVector<f64>, u: &DVector<f64>, xn: &mut DVector<f64>) {
        let dt = self.p.dt;
        let (xdd, thdd) = self.accelerations(x[1], x[3], u[0]);
        xn[0] = x[0] + dt * x[2];
        xn[1] = x[1] + dt * x[3];
        xn[2] = x[2] + dt * xdd;
        xn[3] = x[3] + dt * thdd;
    }

    fn jacobians(
        &self,
        x: &DVector<f64>,
        u: &DVector<f64>,
        fx: &mut DMatrix<f64>,
        fu: &mut DMatrix<f64>,
    ) {
        let CartpoleParams { mc, mp, l, g, dt } = self.p;
        let (th, thd, u) = (x[1], x[3], u[0]);
        let (s, c) = th.sin_cos();
        // xdd = n1 / d1
        let d1 = mc + mp * s * s;
        let n1 = u + mp * s * (l * thd * thd + g * c);
        let dn1_dth = mp * (c * l * thd * thd + g * (c * c - s * s));
        let dd1_dth = 2.0 * mp * s * c;
        let dxdd_dth = (dn1_dth * d1 - n1 * dd1_dth) / (d1 * d1);
        let dxdd_dthd = mp * s * 2.0 * l * thd / d1;
        let dxdd_du = 1.0 / d1;
        // thdd = -n2 / d2
        let d2 = l * d1;
        let n2 = l * mp * c * s * thd * thd + u * c + (mc + mp) * g * s;
        let dn2_dth = l * mp * (c * c - s * s) * thd * thd - u * s + (mc + mp) * g * c;
        let dd2_dth = l * dd1_dth;
        let dthdd_dth = -(dn2_dth * d2 - n2 * dd2_dth) / (d2 * d2);
        let dthdd_dthd = -(2.0 * l * mp * c * s * thd) / d2;
        let dthdd_du = -c / d2;

        // The identity by slice (nalgebra's `fill_with_identity` walks every entry through its
        // strided iterator): the same matrix.
        let (n, m) = (fx.nrows(), fx.ncols());
        let fxs = fx.as_mut_slice();
        fxs.fill(0.0);
        for i in 0..n.min(m) {
            fxs[i + i * n] = 1.0;
        }
        fx[(0, 2)] = dt;
        fx[(1, 3)] = dt;
        fx[(2, 1)] = dt * dxdd_dth;
        fx[(2, 3)] = dt * dxdd_dthd;
        fx[(3, 1)] = dt * dthdd_dth;
        fx[(3, 3)] = 1.0 + dt * dthdd_dthd;
        fu[(0, 0)] = 0.0;
        fu[(1, 0)] = 0.0;
        fu[(2, 0)] = dt * dxdd_du;
        fu[(3, 0)] = dt * dthdd_du;
    }
}

/// The paper's terminal cost: `w (x^2 + xd^2 + thd^2) + w ((cos th + 1)^2 + sin^2 th)`, zero at any
/// upright pose (`th` an odd multiple of pi) at rest over the origin, with its exact (indefinite near
/// `th = 0`) Hessian.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartpoleUprightCost {
    /// Weight `w` (the paper: 100).
    pub weight: f64,
}

impl TerminalCost for CartpoleUprightCost {
    fn nx(&self) -> usize {
        4
    }

    fn value(&self, x: &DVector<f64>) -> f64 {
        let w = self.weight;
        let (s, c) = x[1].sin_cos();
        w * (x[0] * x[0] + x[2] * x[2] + x[3] * x[3]) + w * ((c + 1.0) * (c + 1.0) + s * s)
    }

    fn derivatives(&self, x: &DVector<f64>, d: &mut TerminalDerivatives) {
        let w2 = 2.0 * self.weight;
        let (s, c) = x[1].sin_cos();
        d.lx[0] = w2 * x[0];
        d.lx[1] = -w2 * s;
        d.lx[2] = w2 * x[2];
        d.lx[3] = w2 * x[3];
        d.lxx[(0, 0)] = w2;
        d.lxx[(1, 1)] = -w2 * c;
        d.lxx[(2, 2)] = w2;
        d.lxx[(3, 3)] = w2;
    }
}

/// Settings of the paper's cart-pole swing-up problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartpoleTask {
    /// The dynamics' constants.
    pub params: CartpoleParams,
    /// Running knots (the paper: 49, i.e. 50 states).
    pub horizon: usize,
    /// Force limit (N): `|u| <= u_max` (the paper: 10).
    pub u_max: f64,
    /// Control weight `R` in `dt R u^2` (the paper: 0.01).
    pub control_weight: f64,
    /// Terminal weight (the paper: 100).
    pub terminal_weight: f64,
}

impl Default for CartpoleTask {
    fn default() -> Self {
        Self {
            params: CartpoleParams::default(),
            horizon: 49,
            u_max: 10.0,
            control_weight: 0.01,
            terminal_weight: 100.0,
        }
    }
}

/// The paper's cart-pole swing-up from `x0`: running cost `dt R u^2`, upright terminal cost,
/// `|u| <= u_max` on every knot.
///
/// # Errors
/// [`DynamicsError`] for bad settings or a bad `x0`.
pub fn paper_cartpole_problem(
    x0: DVector<f64>,
    task: &CartpoleTask,
) -> Result<Problem, DynamicsError> {
    let dyn_model = Arc::new(Cartpole::new(task.params)?);
    positive("u_max", task.u_max)?;
    let cost = Arc::new(QuadraticRunningCost::effort(
        task.params.dt,
        4,
        1,
        task.control_weight,
        false,
    )?);
    let bounds = ControlBounds::uniform(1, -task.u_max, task.u_max)?;
    let model = RunningModel::new(dyn_model, cost, Some(bounds));
    let terminal = Arc::new(CartpoleUprightCost {
        weight: task.terminal_weight,
    });
    Ok(Problem::uniform(x0, task.horizon, model, terminal)?)
}

/// The state in SO(2) form `[x, cos th, sin th, xd, thd]`, in which every upright pose is one point.
pub fn so2_features(x: &[f64; 4]) -> [f64; 5] {
    let (s, c) = x[1].sin_cos();
    [x[0], c, s, x[2], x[3]]
}
