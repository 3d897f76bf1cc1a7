//! Crocoddyl's cart-pole notebook model: `theta = 0` upright, semi-implicit (symplectic) Euler,
//! quadratic state and control costs with Crocoddyl's `1/2` convention, 100 knots.
//!
//! `mu = mc + mp sin^2 th`; `pdd = (f + mp g s c - mp l thd^2 s) / mu`;
//! `thdd = (f c / l + (mc + mp) g s / l - mp thd^2 s c) / mu`; then `v' = v + dt a`,
//! `q' = q + v dt + a dt^2` (Crocoddyl's `IntegratedActionModelEuler`).

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};
use ocp_core::{ControlBounds, Dynamics, Problem, RunningModel};

use crate::error::{DynamicsError, positive};
use crate::{QuadraticRunningCost, QuadraticTerminalCost};

/// Constants of Crocoddyl's cart-pole example.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrocoddylCartpoleParams {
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

impl Default for CrocoddylCartpoleParams {
    fn default() -> Self {
        Self {
            mc: 1.0,
            mp: 0.1,
            l: 0.5,
            g: 9.81,
            dt: 0.05,
        }
    }
}

/// The dynamics, semi-implicit Euler.
#[derive(Debug, Clone, PartialEq)]
pub struct CrocoddylCartpole {
    p: CrocoddylCartpoleParams,
}

impl CrocoddylCartpole {
    /// A checked model.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`].
    pub fn new(p: CrocoddylCartpoleParams) -> Result<Self, DynamicsError> {
        positive("mc", p.mc)?;
        positive("mp", p.mp)?;
        positive("l", p.l)?;
        positive("dt", p.dt)?;
        Ok(Self { p })
    }

    fn accelerations(&self, th: f64, thd: f64, f: f64) -> (f64, f64) {
        let CrocoddylCartpoleParams { mc, mp, l, g, .. } = self.p;
        let (s, c) = th.sin_cos();
        let mu = mc + mp * s * s;
        let pdd = (f + mp * g * s * c - mp * l * thd * thd * s) / mu;
        let thdd = (f * c / l + (mc + mp) * g * s / l - mp * thd * thd * s * c) / mu;
        (pdd, thdd)
    }
}

impl Dynamics for CrocoddylCartpole {
    fn nx(&self) -> usize {
        4
    }

    fn nu(&self) -> usize {
        1
    }

    fn step(&self, x: &DVector<f64>, u: &DVector<f64>, xn: &mut DVector<f64>) {
        let dt = self.p.dt;
        let dt2 = dt * dt;
        let (pdd, thdd) = self.accelerations(x[1], x[3], u[0]);
        xn[0] = x[0] + (x[2] * dt + pdd * dt2);
        xn[1] = x[1] + (x[3] * dt + thdd * dt2);
        xn[2] = x[2] + pdd * dt;
        xn[3] = x[3] + thdd * dt;
    }

    fn jacobians(
        &self,
        x: &DVector<f64>,
        u: &DVector<f64>,
        fx: &mut DMatrix<f64>,
        fu: &mut DMatrix<f64>,
    ) {
        let CrocoddylCartpoleParams { mc, mp, l, g, dt } = self.p;
        let dt2 = dt * dt;
        let (th, thd, f) = (x[1], x[3], u[0]);
        let (s, c) = th.sin_cos();
        let mu = mc + mp * s * s;
        let dmu = 2.0 * mp * s * c;
        let np = f + mp * g * s * c - mp * l * thd * thd * s;
        let dnp = mp * g * (c * c - s * s) - mp * l * thd * thd * c;
        let nt = f * c / l + (mc + mp) * g * s / l - mp * thd * thd * s * c;
        let dnt = -f * s / l + (mc + mp) * g * c / l - mp * thd * thd * (c * c - s * s);
        // Derivatives of (pdd, thdd) with respect to (th, thd, f).
        let a_th = [
            (dnp * mu - np * dmu) / (mu * mu),
            (dnt * mu - nt * dmu) / (mu * mu),
        ];
        let a_thd = [-2.0 * mp * l * thd * s / mu, -2.0 * mp * thd * s * c / mu];
        let a_f = [1.0 / mu, c / (l * mu)];
        fx.fill_with_identity();
        fx[(0, 2)] = dt;
        fx[(1, 3)] = dt;
        for i in 0..2 {
            fx[(i, 1)] += dt2 * a_th[i];
            fx[(i, 3)] += dt2 * a_thd[i];
            fx[(2 + i, 1)] += dt * a_th[i];
            fx[(2 + i, 3)] += dt * a_thd[i];
            fu[(i, 0)] = dt2 * a_f[i];
            fu[(2 + i, 0)] = dt * a_f[i];
        }
    }
}

/// Crocoddyl's cart-pole swing-up from `x0`: running `dt (1/2)(sum Q_i x_i^2 + R f^2)` with
/// `Q = (1, 1, 0.1, 0.1)`, `R = 0.01`; terminal `(1/2) sum QT_i x_i^2` with `QT = (100, 100, 10, 10)`;
/// `|f| <= 10`; `horizon` knots (the notebook: 100).
///
/// # Errors
/// [`DynamicsError`] for a bad `x0`.
pub fn crocoddyl_cartpole_problem(
    x0: DVector<f64>,
    horizon: usize,
) -> Result<Problem, DynamicsError> {
    let p = CrocoddylCartpoleParams::default();
    let dyn_model = Arc::new(CrocoddylCartpole::new(p)?);
    let cost = Arc::new(QuadraticRunningCost::new(
        p.dt,
        DVector::from_row_slice(&[1.0, 1.0, 0.1, 0.1]),
        DVector::zeros(4),
        DVector::from_element(1, 0.01),
        true,
    )?);
    let bounds = ControlBounds::uniform(1, -10.0, 10.0)?;
    let model = RunningModel::new(dyn_model, cost, Some(bounds));
    let terminal = Arc::new(QuadraticTerminalCost::new(
        DVector::from_row_slice(&[100.0, 100.0, 10.0, 10.0]),
        DVector::zeros(4),
        true,
    )?);
    Ok(Problem::uniform(x0, horizon, model, terminal)?)
}
