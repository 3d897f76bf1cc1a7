//! Linearisation (`calc` / `calcDiff`), the Riccati backward pass with regularisation, and the gains
//! (unconstrained Cholesky, or the box QP for the box variants once the iterate is feasible).

use ocp_core::Problem;

use crate::cholesky;
use crate::workspace::{Workspace, inf_norm, is_bad};

/// The backward pass failed: `Quu` (or the free block) not positive definite, or non-finite values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct BackwardFailure;

/// Evaluates every knot at the current iterate: next states and costs (Crocoddyl's `problem.calc`).
pub(crate) fn calc(problem: &Problem, ws: &mut Workspace) {
    for (t, m) in problem.running().iter().enumerate() {
        m.dynamics.step(&ws.xs[t], &ws.us[t], &mut ws.xnext[t]);
        ws.costs[t] = m.cost.value(&ws.xs[t], &ws.us[t]);
    }
    ws.terminal_cost = problem.terminal().value(&ws.xs[ws.horizon]);
}

/// Derivatives at the current iterate, gaps `fs` and their largest entry; returns the total cost as the
/// sum of the stored knot costs (Crocoddyl's `calcDiff`).
pub(crate) fn calc_diff(problem: &Problem, ws: &mut Workspace) -> (f64, f64) {
    let mut cost = 0.0;
    for (t, m) in problem.running().iter().enumerate() {
        m.dynamics
            .jacobians(&ws.xs[t], &ws.us[t], &mut ws.fx[t], &mut ws.fu[t]);
        let d = &mut ws.cost_derivs[t];
        d.fill_zero();
        m.cost.derivatives(&ws.xs[t], &ws.us[t], d);
        cost += ws.costs[t];
    }
    ws.terminal_derivs.fill_zero();
    problem
        .terminal()
        .derivatives(&ws.xs[ws.horizon], &mut ws.terminal_derivs);
    cost += ws.terminal_cost;
    // Gaps: fs[0] = x0 - xs[0]; fs[t+1] = f(xs[t], us[t]) - xs[t+1].
    let mut ffeas = 0.0f64;
    for i in 0..ws.nx {
        ws.fs[0][i] = problem.x0()[i] - ws.xs[0][i];
    }
    ffeas = ffeas.max(inf_norm(ws.fs[0].as_slice()));
    for t in 0..ws.horizon {
        for i in 0..ws.nx {
            ws.fs[t + 1][i] = ws.xnext[t][i] - ws.xs[t + 1][i];
        }
        ffeas = ffeas.max(inf_norm(ws.fs[t + 1].as_slice()));
    }
    (cost, ffeas)
}

/// The Riccati recursion from the terminal node back to knot 0.
pub(crate) fn backward_pass(
    problem: &Problem,
    ws: &mut Workspace,
    preg: f64,
    is_feasible: bool,
    use_box: bool,
) -> Result<(), BackwardFailure> {
    let (nx, horizon) = (ws.nx, ws.horizon);
    // Terminal node.
    ws.vxx[horizon].copy_from(&ws.terminal_derivs.lxx);
    for i in 0..nx {
        ws.vxx[horizon][(i, i)] += preg;
    }
    ws.vx[horizon].copy_from(&ws.terminal_derivs.lx);
    if !is_feasible {
        let (vx, vxx, fs) = (&mut ws.vx[horizon], &ws.vxx[horizon], &ws.fs[horizon]);
        vx.gemv(1.0, vxx, fs, 1.0);
    }
    for t in (0..horizon).rev() {
        let (vx_next, vxx_next) = (&ws.vx[t + 1], &ws.vxx[t + 1]);
        let (fx, fu, d) = (&ws.fx[t], &ws.fu[t], &ws.cost_derivs[t]);
        ws.fxt_vxx.gemm_tr(1.0, fx, vxx_next, 0.0);
        ws.fut_vxx.gemm_tr(1.0, fu, vxx_next, 0.0);
        ws.qx.copy_from(&d.lx);
        ws.qx.gemv_tr(1.0, fx, vx_next, 1.0);
        ws.qu[t].copy_from(&d.lu);
        ws.qu[t].gemv_tr(1.0, fu, vx_next, 1.0);
        ws.qxx.copy_from(&d.lxx);
        ws.qxx.gemm(1.0, &ws.fxt_vxx, fx, 1.0);
        ws.qxu.copy_from(&d.lxu);
        ws.qxu.gemm(1.0, &ws.fxt_vxx, fu, 1.0);
        ws.quu.copy_from(&d.luu);
        ws.quu.gemm(1.0, &ws.fut_vxx, fu, 1.0);
        for i in 0..ws.nu {
            ws.quu[(i, i)] += preg;
        }

        let bounds = problem.running()[t].bounds.as_ref();
        match bounds {
            Some(b) if use_box && is_feasible && b.is_active() => box_gains(ws, t, b)?,
            _ => unconstrained_gains(ws, t)?,
        }

        let vx = &mut ws.vx[t];
        let vxx = &mut ws.vxx[t];
        vx.copy_from(&ws.qx);
        vxx.copy_from(&ws.qxx);
        if ws.nu > 0 {
            ws.quuk[t].gemv(1.0, &ws.quu, &ws.k[t], 0.0);
            vx.gemv_tr(-1.0, &ws.gain[t], &ws.qu[t], 1.0);
            vxx.gemm(-1.0, &ws.qxu, &ws.gain[t], 1.0);
        }
        for j in 0..nx {
            for i in (j + 1)..nx {
                let s = 0.5 * (vxx[(i, j)] + vxx[(j, i)]);
                vxx[(i, j)] = s;
                vxx[(j, i)] = s;
            }
            vxx[(j, j)] += preg;
        }
        if !is_feasible {
            vx.gemv(1.0, vxx, &ws.fs[t], 1.0);
        }
        if is_bad(inf_norm(vx.as_slice())) || is_bad(inf_norm(vxx.as_slice())) {
            return Err(BackwardFailure);
        }
    }
    Ok(())
}

/// `k = Quu^-1 Qu`, `K = Quu^-1 Qxu^T` by Cholesky (DDP and FDDP, and the box variants without bounds or
/// while infeasible).
fn unconstrained_gains(ws: &mut Workspace, t: usize) -> Result<(), BackwardFailure> {
    let (nx, nu) = (ws.nx, ws.nu);
    if nu == 0 {
        return Ok(());
    }
    ws.llt.copy_from_slice(ws.quu.as_slice());
    if !cholesky::factor(&mut ws.llt, nu) {
        return Err(BackwardFailure);
    }
    ws.k[t].copy_from(&ws.qu[t]);
    cholesky::solve_in_place(&ws.llt, nu, ws.k[t].as_mut_slice());
    // Column j of K is Quu^-1 times row j of Qxu.
    for j in 0..nx {
        let mut col = ws.gain[t].column_mut(j);
        for i in 0..nu {
            col[i] = ws.qxu[(j, i)];
        }
        cholesky::solve_in_place(&ws.llt, nu, col.as_mut_slice());
    }
    Ok(())
}

/// Gains from the projected-Newton box QP on `du` in `[u_lb - u, u_ub - u]`, warm-started at the previous
/// `k` (Crocoddyl's sign-flipped warm start); clamped rows of `K` and entries of `Qu` are zeroed.
fn box_gains(
    ws: &mut Workspace,
    t: usize,
    bounds: &ocp_core::ControlBounds,
) -> Result<(), BackwardFailure> {
    let (nx, nu) = (ws.nx, ws.nu);
    for i in 0..nu {
        ws.du_lb[i] = bounds.lower()[i] - ws.us[t][i];
        ws.du_ub[i] = bounds.upper()[i] - ws.us[t][i];
    }
    ws.box_qp
        .solve(&ws.quu, &ws.qu[t], &ws.du_lb, &ws.du_ub, &ws.k[t])
        .map_err(|_| BackwardFailure)?;
    let free = ws.box_qp.free();
    let nf = free.len();
    let hinv = ws.box_qp.hff_inv();
    ws.gain[t].fill(0.0);
    for (a, &fa) in free.iter().enumerate() {
        for j in 0..nx {
            let mut s = 0.0;
            for (b, &fb) in free.iter().enumerate() {
                s += hinv[a + b * nf] * ws.qxu[(j, fb)];
            }
            ws.gain[t][(fa, j)] = s;
        }
    }
    for i in 0..nu {
        ws.k[t][i] = -ws.box_qp.x()[i];
    }
    for &c in ws.box_qp.clamped() {
        ws.qu[t][c] = 0.0;
    }
    Ok(())
}
