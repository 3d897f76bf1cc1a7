//! The paper's quadrotor (EXOTica's `QuadrotorDynamicsSolver`): 12-D state, four rotor thrusts.
//!
//! State `[x, y, z, phi, theta, psi, xd, yd, zd, w1, w2, w3]`, controls the rotor thrusts `u1..u4` (N).
//! Thrust `F = kf (u1 + u2 + u3 + u4)` along `a = R e3` with `R = Rz(psi) Rx(phi) Ry(theta)`; the Euler
//! angle rates equal the body rates (no kinematic map, as in EXOTica); torques
//! `tau = (L (u1 - u2), L (u1 - u3), km (u1 - u2 + u3 - u4))`; `wdot = I^-1 (tau - w x I w)`.
//! Explicit Euler: `x' = x + dt f(x, u)`.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};
use ocp_core::{ControlBounds, Dynamics, Problem, RunningModel};

use crate::error::{DynamicsError, positive};
use crate::{QuadraticRunningCost, QuadraticTerminalCost};

/// Constants of the quadrotor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadrotorParams {
    /// Mass (kg).
    pub m: f64,
    /// Gravity (m/s^2).
    pub g: f64,
    /// Arm length (m).
    pub l: f64,
    /// Thrust coefficient.
    pub kf: f64,
    /// Yaw moment coefficient.
    pub km: f64,
    /// Moments of inertia (kg m^2) about the body axes.
    pub inertia: [f64; 3],
    /// Time step (s).
    pub dt: f64,
}

impl Default for QuadrotorParams {
    /// The paper's values: `m = 0.5`, `L = 0.175`, `kf = 1`, `km = 0.0245`,
    /// `Ix = Iy = 2 m r^2 / 5 + 2 r^2 m`, `Iz = 2 m r^2 / 5 + 4 r^2 m` with `r = L / 2`, `dt = 0.05`.
    fn default() -> Self {
        let (m, l) = (0.5, 0.175);
        let r: f64 = l / 2.0;
        let ixy = 2.0 * m * r * r / 5.0 + 2.0 * r * r * m;
        let iz = 2.0 * m * r * r / 5.0 + 4.0 * r * r * m;
        Self {
            m,
            g: 9.81,
            l,
            kf: 1.0,
            km: 0.0245,
            inertia: [ixy, ixy, iz],
            dt: 0.05,
        }
    }
}

impl QuadrotorParams {
    /// Per-rotor thrust that balances gravity: `m g / (4 kf)` (1.22625 N for the paper's values).
    pub fn hover_thrust(&self) -> f64 {
        self.m * self.g / (4.0 * self.kf)
    }
}

/// The quadrotor dynamics, explicit Euler.
#[derive(Debug, Clone, PartialEq)]
pub struct Quadrotor {
    p: QuadrotorParams,
    exotica_yaw: bool,
}

impl Quadrotor {
    /// A checked model.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidParameter`] for a non-positive mass, inertia, arm, coefficient or `dt`.
    pub fn new(p: QuadrotorParams) -> Result<Self, DynamicsError> {
        positive("m", p.m)?;
        positive("l", p.l)?;
        positive("kf", p.kf)?;
        positive("km", p.km)?;
        positive("dt", p.dt)?;
        for i in p.inertia {
            positive("inertia", i)?;
        }
        if !p.g.is_finite() {
            return Err(DynamicsError::InvalidParameter {
                name: "g",
                value: p.g,
                why: "must be finite",
            });
        }
        Ok(Self {
            p,
            exotica_yaw: false,
        })
    }

    /// The same dynamics with the control Jacobian EXOTica's `QuadrotorDynamicsSolver::fu` codes, for the
    /// authors' formulation of the maze: the yaw row's entries for rotors 1 and 2 are half the true
    /// `km / Iz` (`km / (2 L^2 m 1.1)` where the model's `Iz` is `1.1 L^2 m`); rotors 3 and 4 and every other
    /// entry are exact. The step itself is unchanged.
    #[must_use]
    pub fn with_exotica_control_jacobian(mut self) -> Self {
        self.exotica_yaw = true;
        self
    }

    /// Whether the control Jacobian has EXOTica's halved yaw entries.
    pub fn has_exotica_control_jacobian(&self) -> bool {
        self.exotica_yaw
    }

    /// The parameters.
    pub fn params(&self) -> &QuadrotorParams {
        &self.p
    }

    /// Thrust direction `a = R e3` for Euler angles `(phi, theta, psi)`.
    pub fn thrust_direction(phi: f64, theta: f64, psi: f64) -> [f64; 3] {
        let (sphi, cphi) = sin_cos(phi);
        let (sth, cth) = sin_cos(theta);
        let (spsi, cpsi) = sin_cos(psi);
        [
            cpsi * sth + spsi * sphi * cth,
            spsi * sth - cpsi * sphi * cth,
            cphi * cth,
        ]
    }

    fn torques(&self, u: &DVector<f64>) -> [f64; 3] {
        let QuadrotorParams { l, kf, km, .. } = self.p;
        let f = [kf * u[0], kf * u[1], kf * u[2], kf * u[3]];
        [
            l * (f[0] - f[1]),
            l * (f[0] - f[2]),
            km * (u[0] - u[1] + u[2] - u[3]),
        ]
    }
}

/// `d a / d (phi, theta, psi)` of the thrust direction `a` (row `i`: component `i`), from the angles' sines
/// and cosines `[sin phi, cos phi, sin theta, cos theta, sin psi, cos psi]`.
#[inline(always)]
fn thrust_direction_derivatives(sc: [f64; 6]) -> [[f64; 3]; 3] {
    let [sphi, cphi, sth, cth, spsi, cpsi] = sc;
    [
        [
            spsi * cphi * cth,
            cpsi * cth - spsi * sphi * sth,
            -spsi * sth + cpsi * sphi * cth,
        ],
        [
            -cpsi * cphi * cth,
            spsi * cth + cpsi * sphi * sth,
            cpsi * sth + spsi * sphi * cth,
        ],
        [-sphi * cth, -cphi * sth, 0.0],
    ]
}

/// `(sin x, cos x)` by the `libm` crate (a port of musl's, within 1 ulp): glibc's `sincos` saves and restores
/// the floating-point environment on every call, which was 6 % of a quadrotor solve.
#[inline]
fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

impl Dynamics for Quadrotor {
    fn nx(&self) -> usize {
        12
    }

    /// Exact: the thrust's direction is the only nonlinearity in the attitude (and, times the thrust,
    /// the only state-control coupling), the gyroscopic torque the only one in the rates; the rest of the
    /// explicit Euler step is linear. 16 x 16 entries, of which at most 27 are nonzero.
    fn contracted_hessian(
        &self,
        x: &DVector<f64>,
        u: &DVector<f64>,
        lambda: &[f64],
        h: &mut [f64],
    ) -> bool {
        const N: usize = 16;
        if x.len() != 12 || u.len() != 4 || lambda.len() != 12 || h.len() != N * N {
            return false;
        }
        let QuadrotorParams {
            m, kf, dt, inertia, ..
        } = self.p;
        let [ix, iy, iz] = inertia;
        let (sphi, cphi) = sin_cos(x[3]);
        let (sth, cth) = sin_cos(x[4]);
        let (spsi, cpsi) = sin_cos(x[5]);
        let thrust = kf * (u[0] + u[1] + u[2] + u[3]);
        // First derivatives of the thrust direction `a` (row i: component i; columns phi, theta, psi) ...
        let da = thrust_direction_derivatives([sphi, cphi, sth, cth, spsi, cpsi]);
        // ... and second: dda[i] = [pp, pt, ps, tt, ts, ss].
        let dda = [
            [
                -spsi * sphi * cth,
                -spsi * cphi * sth,
                cpsi * cphi * cth,
                -cpsi * sth - spsi * sphi * cth,
                -spsi * cth - cpsi * sphi * sth,
                -cpsi * sth - spsi * sphi * cth,
            ],
            [
                cpsi * sphi * cth,
                cpsi * cphi * sth,
                spsi * cphi * cth,
                -spsi * sth + cpsi * sphi * cth,
                cpsi * cth - spsi * sphi * sth,
                -spsi * sth + cpsi * sphi * cth,
            ],
            [-cphi * cth, sphi * sth, 0.0, -cphi * cth, 0.0, 0.0],
        ];
        let lv = [lambda[6], lambda[7], lambda[8]];
        let contract = |k: usize| (0..3).map(|i| lv[i] * dda[i][k]).sum::<f64>();
        h.fill(0.0);
        let mut set = |r: usize, c: usize, v: f64| {
            h[r + c * N] = v;
            h[c + r * N] = v;
        };
        // Attitude x attitude: dt T / m sum_i lambda_v,i d2 a_i.
        let s = dt * thrust / m;
        let pairs = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
        for (k, &(j, l)) in pairs.iter().enumerate() {
            set(3 + j, 3 + l, s * contract(k));
        }
        // Attitude x control: dt kf / m sum_i lambda_v,i d a_i (the same for every rotor).
        for j in 0..3 {
            let v = dt * kf / m * lv.iter().zip(&da).map(|(l, d)| l * d[j]).sum::<f64>();
            for c in 0..4 {
                set(3 + j, 12 + c, v);
            }
        }
        // Rates x rates: the gyroscopic terms -(iz - iy) w2 w3 / ix etc.
        set(10, 11, -dt * lambda[9] * (iz - iy) / ix);
        set(11, 9, -dt * lambda[10] * (ix - iz) / iy);
        set(9, 10, -dt * lambda[11] * (iy - ix) / iz);
        true
    }

    fn nu(&self) -> usize {
        4
    }

    fn step(&self, x: &DVector<f64>, u: &DVector<f64>, xn: &mut DVector<f64>) {
        let QuadrotorParams {
            m,
            g,
            kf,
            dt,
            inertia,
            ..
        } = self.p;
        let [ix, iy, iz] = inertia;
        let a = Self::thrust_direction(x[3], x[4], x[5]);
        let thrust = kf * (u[0] + u[1] + u[2] + u[3]);
        let acc = [thrust * a[0] / m, thrust * a[1] / m, thrust * a[2] / m - g];
        let (w1, w2, w3) = (x[9], x[10], x[11]);
        let tau = self.torques(u);
        let wdot = [
            (tau[0] - (iz - iy) * w2 * w3) / ix,
            (tau[1] - (ix - iz) * w3 * w1) / iy,
            (tau[2] - (iy - ix) * w1 * w2) / iz,
        ];
        for i in 0..3 {
            xn[i] = x[i] + dt * x[6 + i];
            xn[3 + i] = x[3 + i] + dt * x[9 + i];
            xn[6 + i] = x[6 + i] + dt * acc[i];
            xn[9 + i] = x[9 + i] + dt * wdot[i];
        }
    }

    fn jacobians(
        &self,
        x: &DVector<f64>,
        u: &DVector<f64>,
        fx: &mut DMatrix<f64>,
        fu: &mut DMatrix<f64>,
    ) {
        let QuadrotorParams {
            m,
            l,
            kf,
            km,
            dt,
            inertia,
            ..
        } = self.p;
        let [ix, iy, iz] = inertia;
        let (sphi, cphi) = sin_cos(x[3]);
        let (sth, cth) = sin_cos(x[4]);
        let (spsi, cpsi) = sin_cos(x[5]);
        // Self::thrust_direction from the sines and cosines above (the same expressions).
        let a = [
            cpsi * sth + spsi * sphi * cth,
            spsi * sth - cpsi * sphi * cth,
            cphi * cth,
        ];
        let thrust = kf * (u[0] + u[1] + u[2] + u[3]);
        // d a / d (phi, theta, psi), row i = component i.
        let da = thrust_direction_derivatives([sphi, cphi, sth, cth, spsi, cpsi]);
        let (w1, w2, w3) = (x[9], x[10], x[11]);
        // d wdot / d w, row i = component i.
        let dw = [
            [0.0, -(iz - iy) * w3 / ix, -(iz - iy) * w2 / ix],
            [-(ix - iz) * w3 / iy, 0.0, -(ix - iz) * w1 / iy],
            [-(iy - ix) * w2 / iz, -(iy - ix) * w1 / iz, 0.0],
        ];
        // Column-major writes: entry (r, c) of fx is fxs[r + 12 c].
        let fxs = fx.as_mut_slice();
        fxs.fill(0.0);
        for i in 0..12 {
            fxs[i + 12 * i] = 1.0;
        }
        let fus = fu.as_mut_slice();
        fus.fill(0.0);
        for i in 0..3 {
            fxs[i + 12 * (6 + i)] = dt;
            fxs[(3 + i) + 12 * (9 + i)] = dt;
            for j in 0..3 {
                fxs[(6 + i) + 12 * (3 + j)] = dt * thrust * da[i][j] / m;
                fxs[(9 + i) + 12 * (9 + j)] += dt * dw[i][j];
            }
            for r in 0..4 {
                fus[(6 + i) + 12 * r] = dt * kf * a[i] / m;
            }
        }
        // EXOTica's fu halves the yaw entries of rotors 1 and 2 (the authors' formulation).
        let yaw12 = if self.exotica_yaw { 0.5 } else { 1.0 };
        let torque_rows = [
            [l * kf / ix, -l * kf / ix, 0.0, 0.0],
            [l * kf / iy, 0.0, -l * kf / iy, 0.0],
            [yaw12 * km / iz, -yaw12 * km / iz, km / iz, -km / iz],
        ];
        for (i, row) in torque_rows.iter().enumerate() {
            for (r, &v) in row.iter().enumerate() {
                fus[(9 + i) + 12 * r] = dt * v;
            }
        }
    }
}

/// Settings of the paper's quadrotor reaching problem (without obstacles).
#[derive(Debug, Clone, PartialEq)]
pub struct QuadrotorTask {
    /// The dynamics' constants.
    pub params: QuadrotorParams,
    /// Running knots (the paper: 49).
    pub horizon: usize,
    /// Thrust bounds per rotor (N): the paper's `[0, 5]`.
    pub u_min: f64,
    /// Upper thrust bound per rotor (N).
    pub u_max: f64,
    /// Control weight in `dt w |u|^2` (the paper: 1).
    pub control_weight: f64,
    /// Terminal weight in `w |x_T - x*|^2` (the paper: 1000).
    pub terminal_weight: f64,
    /// Goal state `x*` (the paper: position (1.75, 1.75, 1.75), all else 0).
    pub goal: [f64; 12],
}

impl Default for QuadrotorTask {
    fn default() -> Self {
        let mut goal = [0.0; 12];
        goal[..3].copy_from_slice(&[1.75, 1.75, 1.75]);
        Self {
            params: QuadrotorParams::default(),
            horizon: 49,
            u_min: 0.0,
            u_max: 5.0,
            control_weight: 1.0,
            terminal_weight: 1000.0,
            goal,
        }
    }
}

/// The paper's quadrotor problem from `x0`: running cost `dt |u|^2`, terminal `1000 |x_T - x*|^2`,
/// thrusts in `[0, 5]`.
///
/// # Errors
/// [`DynamicsError`] for bad settings or a bad `x0`.
pub fn paper_quadrotor_problem(
    x0: DVector<f64>,
    task: &QuadrotorTask,
) -> Result<Problem, DynamicsError> {
    let dyn_model = Arc::new(Quadrotor::new(task.params)?);
    let cost = Arc::new(QuadraticRunningCost::effort(
        task.params.dt,
        12,
        4,
        task.control_weight,
        false,
    )?);
    let bounds = ControlBounds::uniform(4, task.u_min, task.u_max)?;
    let model = RunningModel::new(dyn_model, cost, Some(bounds));
    let terminal = Arc::new(QuadraticTerminalCost::new(
        DVector::from_element(12, task.terminal_weight),
        DVector::from_row_slice(&task.goal),
        false,
    )?);
    Ok(Problem::uniform(x0, task.horizon, model, terminal)?)
}

#[cfg(test)]
mod sin_cos_tests {
    /// `libm`'s sine and cosine are the standard library's to within one unit in the last place.
    #[test]
    fn within_one_ulp_of_the_standard_library() {
        let ulps = |a: f64, b: f64| (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs();
        let mut worst = 0;
        for i in -20_000..=20_000 {
            let x = f64::from(i) * 1e-3 + 1e-7 * f64::from(i % 7);
            let (s, c) = super::sin_cos(x);
            let (s0, c0) = x.sin_cos();
            if s0.abs() > 1e-300 && c0.abs() > 1e-300 {
                worst = worst.max(ulps(s, s0)).max(ulps(c, c0));
            }
        }
        assert!(worst <= 1, "{worst} ulps");
    }
}
