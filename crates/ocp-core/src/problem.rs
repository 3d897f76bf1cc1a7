//! A shooting problem: start state, running models along the horizon, terminal cost.

use std::sync::Arc;

use nalgebra::DVector;

use crate::{ControlBounds, Cost, Dynamics, OcpError, TerminalCost, check_finite};

/// One running knot: dynamics, running cost and optional control bounds.
///
/// Models are shared (`Arc`) so that a uniform horizon holds one model many times.
#[derive(Clone)]
pub struct RunningModel {
    /// The knot's dynamics.
    pub dynamics: Arc<dyn Dynamics>,
    /// The knot's running cost (already integrated over the step).
    pub cost: Arc<dyn Cost>,
    /// Control bounds of the knot, if any.
    pub bounds: Option<ControlBounds>,
}

impl std::fmt::Debug for RunningModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunningModel")
            .field("nx", &self.dynamics.nx())
            .field("nu", &self.dynamics.nu())
            .field("bounds", &self.bounds)
            .finish()
    }
}

impl RunningModel {
    /// A running model; dimensions are checked when it joins a [`Problem`].
    pub fn new(
        dynamics: Arc<dyn Dynamics>,
        cost: Arc<dyn Cost>,
        bounds: Option<ControlBounds>,
    ) -> Self {
        Self {
            dynamics,
            cost,
            bounds,
        }
    }
}

/// A discrete-time optimal control problem with `T` running knots and a terminal node.
///
/// Every knot has the same state dimension `nx` and control dimension `nu` (vector states; the box-QP of the
/// solvers is sized once, as in Crocoddyl).
#[derive(Clone)]
pub struct Problem {
    x0: DVector<f64>,
    running: Vec<RunningModel>,
    terminal: Arc<dyn TerminalCost>,
    nx: usize,
    nu: usize,
}

impl std::fmt::Debug for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Problem")
            .field("x0", &self.x0.as_slice())
            .field("horizon", &self.running.len())
            .field("nx", &self.nx)
            .field("nu", &self.nu)
            .finish()
    }
}

impl Problem {
    /// A checked problem.
    ///
    /// # Errors
    /// [`OcpError::EmptyHorizon`] without running models; [`OcpError::InconsistentModel`] when a model's
    /// dimensions differ from those of `x0` and of the first model; [`OcpError::NonFinite`] for a NaN or
    /// infinite entry in `x0`.
    pub fn new(
        x0: DVector<f64>,
        running: Vec<RunningModel>,
        terminal: Arc<dyn TerminalCost>,
    ) -> Result<Self, OcpError> {
        let first = running.first().ok_or(OcpError::EmptyHorizon)?;
        let nx = x0.len();
        let nu = first.dynamics.nu();
        for (knot, m) in running.iter().enumerate() {
            let checks = [
                ("dynamics nx", m.dynamics.nx(), nx),
                ("dynamics nu", m.dynamics.nu(), nu),
                ("cost nx", m.cost.nx(), nx),
                ("cost nu", m.cost.nu(), nu),
                (
                    "bounds length",
                    m.bounds.as_ref().map_or(nu, |b| b.len()),
                    nu,
                ),
            ];
            for (what, got, expected) in checks {
                if got != expected {
                    return Err(OcpError::InconsistentModel {
                        knot,
                        what: format!("{what} is {got}, expected {expected}"),
                    });
                }
            }
        }
        if terminal.nx() != nx {
            return Err(OcpError::InconsistentModel {
                knot: running.len(),
                what: format!("terminal cost nx is {}, expected {nx}", terminal.nx()),
            });
        }
        check_finite("x0", x0.as_slice())?;
        Ok(Self {
            x0,
            running,
            terminal,
            nx,
            nu,
        })
    }

    /// A problem whose `horizon` running knots all share one model.
    ///
    /// # Errors
    /// As [`Problem::new`].
    pub fn uniform(
        x0: DVector<f64>,
        horizon: usize,
        model: RunningModel,
        terminal: Arc<dyn TerminalCost>,
    ) -> Result<Self, OcpError> {
        Self::new(x0, vec![model; horizon], terminal)
    }

    /// Start state.
    pub fn x0(&self) -> &DVector<f64> {
        &self.x0
    }

    /// Replaces the start state (same dimension, finite).
    ///
    /// # Errors
    /// [`OcpError::Dimension`] or [`OcpError::NonFinite`].
    pub fn set_x0(&mut self, x0: DVector<f64>) -> Result<(), OcpError> {
        if x0.len() != self.nx {
            return Err(OcpError::Dimension {
                what: "x0".into(),
                expected: self.nx,
                got: x0.len(),
            });
        }
        check_finite("x0", x0.as_slice())?;
        self.x0 = x0;
        Ok(())
    }

    /// Number of running knots `T` (`xs` has `T + 1` entries, `us` has `T`).
    pub fn horizon(&self) -> usize {
        self.running.len()
    }

    /// State dimension.
    pub fn nx(&self) -> usize {
        self.nx
    }

    /// Control dimension.
    pub fn nu(&self) -> usize {
        self.nu
    }

    /// The running models, knot by knot.
    pub fn running(&self) -> &[RunningModel] {
        &self.running
    }

    /// The terminal cost.
    pub fn terminal(&self) -> &Arc<dyn TerminalCost> {
        &self.terminal
    }

    /// States reached from `x0` by applying `us` (length `T + 1`).
    ///
    /// # Errors
    /// [`OcpError::Dimension`] if `us` has the wrong length or a control the wrong dimension,
    /// [`OcpError::NonFinite`] for non-finite controls.
    pub fn rollout(&self, us: &[DVector<f64>]) -> Result<Vec<DVector<f64>>, OcpError> {
        crate::trajectory::check_controls(self, us)?;
        let mut xs = Vec::with_capacity(us.len() + 1);
        xs.push(self.x0.clone());
        for (m, u) in self.running.iter().zip(us) {
            let mut next = DVector::zeros(self.nx);
            if let Some(x) = xs.last() {
                m.dynamics.step(x, u, &mut next);
            }
            xs.push(next);
        }
        Ok(xs)
    }

    /// Total cost of a state and control trajectory: running costs plus the terminal cost.
    ///
    /// # Errors
    /// [`OcpError::Dimension`] if the trajectory does not fit the problem.
    pub fn cost(&self, xs: &[DVector<f64>], us: &[DVector<f64>]) -> Result<f64, OcpError> {
        crate::trajectory::check_states(self, xs)?;
        crate::trajectory::check_controls(self, us)?;
        let running: f64 = self
            .running
            .iter()
            .zip(xs.iter().zip(us))
            .map(|(m, (x, u))| m.cost.value(x, u))
            .sum();
        Ok(running + self.terminal.value(&xs[self.horizon()]))
    }
}
