//! Quadratic costs shared by the systems: control effort and weighted distance to a goal state.

use nalgebra::DVector;
use ocp_core::{Cost, CostDerivatives, TerminalCost, TerminalDerivatives};

use crate::error::{DynamicsError, non_negative, positive};

/// Running cost `dt * sum_i r_i u_i^2 (+ dt * sum_i q_i (x_i - x*_i)^2)`, with optional factor `1/2`.
///
/// `half = false` is EXOTica's convention (`dt * R * u^2`, the paper's models); `half = true` is
/// Crocoddyl's residual convention (`dt * (1/2) r u^2`).
#[derive(Debug, Clone, PartialEq)]
pub struct QuadraticRunningCost {
    dt: f64,
    state_weights: DVector<f64>,
    state_goal: DVector<f64>,
    control_weights: DVector<f64>,
    half: bool,
    /// Some state weight is nonzero (else the state terms, all `0 * e^2`, are skipped).
    has_state_term: bool,
}

impl QuadraticRunningCost {
    /// A checked cost (weights non-negative, `dt` positive, goal of the state's dimension).
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`].
    pub fn new(
        dt: f64,
        state_weights: DVector<f64>,
        state_goal: DVector<f64>,
        control_weights: DVector<f64>,
        half: bool,
    ) -> Result<Self, DynamicsError> {
        positive("dt", dt)?;
        for &w in state_weights.iter().chain(control_weights.iter()) {
            non_negative("weight", w)?;
        }
        if state_goal.len() != state_weights.len() {
            return Err(DynamicsError::InvalidParameter {
                name: "state_goal length",
                value: state_goal.len() as f64,
                why: "must equal the number of state weights",
            });
        }
        let has_state_term = state_weights.iter().any(|&w| w != 0.0);
        Ok(Self {
            dt,
            state_weights,
            state_goal,
            control_weights,
            half,
            has_state_term,
        })
    }

    /// Control effort only: `dt * r * |u|^2` on `nu` controls, no state term.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`].
    pub fn effort(
        dt: f64,
        nx: usize,
        nu: usize,
        r: f64,
        half: bool,
    ) -> Result<Self, DynamicsError> {
        Self::new(
            dt,
            DVector::zeros(nx),
            DVector::zeros(nx),
            DVector::from_element(nu, r),
            half,
        )
    }

    fn factor(&self) -> f64 {
        if self.half { 0.5 } else { 1.0 }
    }
}

impl Cost for QuadraticRunningCost {
    fn nx(&self) -> usize {
        self.state_weights.len()
    }

    fn nu(&self) -> usize {
        self.control_weights.len()
    }

    fn value(&self, x: &DVector<f64>, u: &DVector<f64>) -> f64 {
        let mut sum = 0.0;
        if self.has_state_term {
            // Slices, not nalgebra's strided iterators: the same sum, fewer instructions.
            for ((&xi, &g), &w) in x
                .as_slice()
                .iter()
                .zip(self.state_goal.as_slice())
                .zip(self.state_weights.as_slice())
            {
                let e = xi - g;
                sum += w * e * e;
            }
        }
        for (&ui, &w) in u.as_slice().iter().zip(self.control_weights.as_slice()) {
            sum += w * ui * ui;
        }
        self.dt * (self.factor() * sum)
    }

    fn derivatives(&self, x: &DVector<f64>, u: &DVector<f64>, d: &mut CostDerivatives) {
        let g = 2.0 * self.factor() * self.dt;
        if self.has_state_term {
            let nx = x.len();
            let lxx = d.lxx.as_mut_slice();
            for (i, lx) in d.lx.iter_mut().enumerate().take(nx) {
                *lx = g * self.state_weights[i] * (x[i] - self.state_goal[i]);
                lxx[i + i * nx] = g * self.state_weights[i];
            }
        }
        let nu = u.len();
        let luu = d.luu.as_mut_slice();
        for (i, lu) in d.lu.iter_mut().enumerate().take(nu) {
            *lu = g * self.control_weights[i] * u[i];
            luu[i + i * nu] = g * self.control_weights[i];
        }
    }
}

/// Terminal cost `sum_i q_i (x_i - x*_i)^2` (times `1/2` when `half`), not scaled by a time step.
#[derive(Debug, Clone, PartialEq)]
pub struct QuadraticTerminalCost {
    weights: DVector<f64>,
    goal: DVector<f64>,
    half: bool,
}

impl QuadraticTerminalCost {
    /// A checked cost.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for negative weights or mismatched lengths.
    pub fn new(
        weights: DVector<f64>,
        goal: DVector<f64>,
        half: bool,
    ) -> Result<Self, DynamicsError> {
        for &w in weights.iter() {
            non_negative("weight", w)?;
        }
        if goal.len() != weights.len() {
            return Err(DynamicsError::InvalidParameter {
                name: "goal length",
                value: goal.len() as f64,
                why: "must equal the number of weights",
            });
        }
        Ok(Self {
            weights,
            goal,
            half,
        })
    }

    /// The goal state.
    pub fn goal(&self) -> &DVector<f64> {
        &self.goal
    }
}

impl TerminalCost for QuadraticTerminalCost {
    fn nx(&self) -> usize {
        self.weights.len()
    }

    fn value(&self, x: &DVector<f64>) -> f64 {
        let mut sum = 0.0;
        for i in 0..x.len() {
            let e = x[i] - self.goal[i];
            sum += self.weights[i] * e * e;
        }
        if self.half { 0.5 * sum } else { sum }
    }

    fn derivatives(&self, x: &DVector<f64>, d: &mut TerminalDerivatives) {
        let g = if self.half { 1.0 } else { 2.0 };
        for i in 0..x.len() {
            d.lx[i] = g * self.weights[i] * (x[i] - self.goal[i]);
            d.lxx[(i, i)] = g * self.weights[i];
        }
    }
}
