//! Stationarity of the box-constrained multiple-shooting problem (the first-order optimality, KKT,
//! conditions), the stopping test that goes beyond Crocoddyl's.
//!
//! The Lagrangian of `min sum_t l_t(x_t, u_t) + l_T(x_T)` subject to `x_0 = x0`, `x_{t+1} = f(x_t, u_t)` and
//! `lb <= u_t <= ub` is `L = sum_t l_t + l_T + lambda_0^T (x0 - x_0) + sum_t lambda_{t+1}^T (f(x_t, u_t) -
//! x_{t+1})` plus the bound terms. Its state gradients vanish for exactly one choice of multipliers, the
//! adjoint sweep `lambda_T = l_T,x`, `lambda_t = l_x + F_x^T lambda_{t+1}`; with these, the iterate is a KKT
//! point when the gaps vanish and every control gradient `g_t = l_u + F_u^T lambda_{t+1}` lies in the normal
//! cone of the box, i.e. when the projected-gradient residual `u - clamp(u - g, lb, ub)` vanishes (it equals
//! `g` for a free control, `min(g, u - lb)` near a lower bound, `max(g, u - ub)` near an upper one).

use ocp_core::Problem;

use crate::dense;
use crate::workspace::Workspace;

/// The largest entry of the projected control gradient of the Lagrangian over the horizon (NaN when a
/// derivative is NaN), at the iterate whose derivatives `calc_diff` left in `ws`. `use_box`: project on the
/// control bounds (box variants); otherwise the plain gradient.
pub(crate) fn projected_gradient(problem: &Problem, ws: &mut Workspace, use_box: bool) -> f64 {
    let (nx, nu, horizon) = (ws.nx, ws.nu, ws.horizon);
    let (lambda, next) = (ws.lambda.as_mut_slice(), ws.lambda_next.as_mut_slice());
    next.copy_from_slice(ws.terminal_derivs.lx.as_slice());
    let mut worst = 0.0f64;
    for t in (0..horizon).rev() {
        let d = &ws.cost_derivs[t];
        let g = ws.grad_u.as_mut_slice();
        g.copy_from_slice(d.lu.as_slice());
        dense::gemv_t(nx, ws.fu[t].as_slice(), next, g);
        let u = ws.us[t].as_slice();
        match problem.running()[t].bounds.as_ref() {
            Some(b) if use_box && ws.bounded[t] => {
                let (lb, ub) = (b.lower().as_slice(), b.upper().as_slice());
                for i in 0..nu {
                    let r = u[i] - (u[i] - g[i]).max(lb[i]).min(ub[i]);
                    worst = nan_max(worst, r.abs());
                }
            }
            _ => {
                for &gi in g.iter() {
                    worst = nan_max(worst, gi.abs());
                }
            }
        }
        lambda.copy_from_slice(d.lx.as_slice());
        dense::gemv_t(nx, ws.fx[t].as_slice(), next, lambda);
        next.copy_from_slice(lambda);
    }
    worst
}

/// `max` that propagates NaN.
fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}
