//! A damped pendulum driven by a torque: state `[theta, thetadot]` (`theta = 0` hanging down), explicit
//! Euler. The smallest system with a swing-up; handy for tests and examples.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};
use ocp_core::{ControlBounds, Dynamics, Problem, RunningModel};

use crate::error::{DynamicsError, non_negative, positive};
use crate::{QuadraticRunningCost, QuadraticTerminalCost};

/// Constants of the pendulum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PendulumParams {
    /// Bob mass (kg).
    pub m: f64,
    /// Length (m).
    pub l: f64,
    /// Gravity (m/s^2).
    pub g: f64,
    /// Viscous damping (1/s).
    pub damping: f64,
    /// Time step (s).
    pub dt: f64,
}

impl Default for PendulumParams {
    fn default() -> Self {
        Self {
            m: 1.0,
            l: 1.0,
            g: 9.81,
            damping: 0.1,
            dt: 0.05,
        }
    }
}

/// `thdd = -(g / l) sin th - b thd + u / (m l^2)`, explicit Euler.
#[derive(Debug, Clone, PartialEq)]
pub struct Pendulum {
    p: PendulumParams,
}

impl Pendulum {
    /// A checked model.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`].
    pub fn new(p: PendulumParams) -> Result<Self, DynamicsError> {
        positive("m", p.m)?;
        positive("l", p.l)?;
        positive("dt", p.dt)?;
        non_negative("damping", p.damping)?;
        Ok(Self { p })
    }
}

impl Dynamics for Pendulum {
    fn nx(&self) -> usize {
        2
    }

    fn nu(&self) -> usize {
        1
    }

    fn step(&self, x: &DVector<f64>, u: &DVector<f64>, xn: &mut DVector<f64>) {
        let PendulumParams {
            m,
            l,
            g,
            damping,
            dt,
        } = self.p;
        let thdd = -(g / l) * x[0].sin() - damping * x[1] + u[0] / (m * l * l);
        xn[0] = x[0] + dt * x[1];
        xn[1] = x[1] + dt * thdd;
    }

    fn jacobians(
        &self,
        x: &DVector<f64>,
        _u: &DVector<f64>,
        fx: &mut DMatrix<f64>,
        fu: &mut DMatrix<f64>,
    ) {
        let PendulumParams {
            m,
            l,
            g,
            damping,
            dt,
        } = self.p;
        fx[(0, 0)] = 1.0;
        fx[(0, 1)] = dt;
        fx[(1, 0)] = -dt * (g / l) * x[0].cos();
        fx[(1, 1)] = 1.0 - dt * damping;
        fu[(0, 0)] = 0.0;
        fu[(1, 0)] = dt / (m * l * l);
    }
}

/// Swing the pendulum up to `theta = pi` at rest: running `dt 0.01 u^2`, terminal
/// `100 ((th - pi)^2 + thd^2)`, `|u| <= u_max`.
///
/// # Errors
/// [`DynamicsError`] for bad settings or a bad `x0`.
pub fn pendulum_swingup_problem(
    x0: DVector<f64>,
    horizon: usize,
    u_max: f64,
) -> Result<Problem, DynamicsError> {
    let p = PendulumParams::default();
    positive("u_max", u_max)?;
    let model = RunningModel::new(
        Arc::new(Pendulum::new(p)?),
        Arc::new(QuadraticRunningCost::effort(p.dt, 2, 1, 0.01, false)?),
        Some(ControlBounds::uniform(1, -u_max, u_max)?),
    );
    let terminal = Arc::new(QuadraticTerminalCost::new(
        DVector::from_element(2, 100.0),
        DVector::from_row_slice(&[std::f64::consts::PI, 0.0]),
        false,
    )?);
    Ok(Problem::uniform(x0, horizon, model, terminal)?)
}
