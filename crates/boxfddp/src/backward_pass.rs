//! Linearisation (`calc` / `calcDiff`), the Riccati backward pass with regularisation, and the gains
//! (unconstrained Cholesky, or the box QP for the box variants once the iterate is feasible).

use ocp_core::Problem;

use crate::workspace::{Workspace, inf_norm};
use crate::{cholesky, dense};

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
        dense::gemv_n(
            nx,
            ws.vxx[horizon].as_slice(),
            ws.fs[horizon].as_slice(),
            ws.vx[horizon].as_mut_slice(),
        );
    }
    let nu = ws.nu;
    for t in (0..horizon).rev() {
        {
            let (vx_next, vxx_next) = (ws.vx[t + 1].as_slice(), ws.vxx[t + 1].as_slice());
            let (fx, fu, d) = (ws.fx[t].as_slice(), ws.fu[t].as_slice(), &ws.cost_derivs[t]);
            let (fxt, fut) = (ws.fxt.as_mut_slice(), ws.fut.as_mut_slice());
            dense::transpose(nx, nx, fx, fxt);
            dense::transpose(nx, nu, fu, fut);
            // W = Vxx' Fx and Wu = Vxx' Fu, then Fx^T W, Fx^T Wu, Fu^T Wu.
            dense::gemm_nn(nx, nx, nx, vxx_next, fx, ws.vxx_fx.as_mut_slice(), false);
            dense::gemm_nn(nx, nx, nu, vxx_next, fu, ws.vxx_fu.as_mut_slice(), false);
            ws.qxx.copy_from(&d.lxx);
            dense::gemm_nn(
                nx,
                nx,
                nx,
                fxt,
                ws.vxx_fx.as_slice(),
                ws.qxx.as_mut_slice(),
                true,
            );
            ws.qxu.copy_from(&d.lxu);
            dense::gemm_nn(
                nx,
                nx,
                nu,
                fxt,
                ws.vxx_fu.as_slice(),
                ws.qxu.as_mut_slice(),
                true,
            );
            ws.quu.copy_from(&d.luu);
            dense::gemm_nn(
                nu,
                nx,
                nu,
                fut,
                ws.vxx_fu.as_slice(),
                ws.quu.as_mut_slice(),
                true,
            );
            ws.qx.copy_from(&d.lx);
            dense::gemv_n(nx, fxt, vx_next, ws.qx.as_mut_slice());
            ws.qu[t].copy_from(&d.lu);
            dense::gemv_n(nu, fut, vx_next, ws.qu[t].as_mut_slice());
        }
        for i in 0..nu {
            ws.quu[(i, i)] += preg;
        }

        let bounds = problem.running()[t].bounds.as_ref();
        match bounds {
            Some(b) if use_box && is_feasible && b.is_active() => box_gains(ws, t, b)?,
            _ => unconstrained_gains(ws, t)?,
        }

        let vx = ws.vx[t].as_mut_slice();
        let vxx = ws.vxx[t].as_mut_slice();
        vx.copy_from_slice(ws.qx.as_slice());
        vxx.copy_from_slice(ws.qxx.as_slice());
        if nu > 0 {
            // Quu k, Vx -= K^T Qu, Vxx -= Qxu K.
            let quuk = ws.quuk[t].as_mut_slice();
            quuk.fill(0.0);
            dense::gemv_n(nu, ws.quu.as_slice(), ws.k[t].as_slice(), quuk);
            let gain = ws.gain[t].as_slice();
            let qu = ws.qu[t].as_slice();
            for (j, kj) in gain.chunks_exact(nu).enumerate() {
                vx[j] -= dense::dot(kj, qu);
            }
            dense::gemm_nn_sub(nx, nu, nx, ws.qxu.as_slice(), gain, vxx);
        }
        for j in 0..nx {
            for i in (j + 1)..nx {
                let s = 0.5 * (vxx[i + j * nx] + vxx[j + i * nx]);
                vxx[i + j * nx] = s;
                vxx[j + i * nx] = s;
            }
            vxx[j + j * nx] += preg;
        }
        if !is_feasible {
            dense::gemv_n(nx, vxx, ws.fs[t].as_slice(), vx);
        }
        if !dense::all_below(vx, 1e30) || !dense::all_below(vxx, 1e30) {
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
    let gain = ws.gain[t].as_mut_slice();
    gain.fill(0.0);
    // K[fa, j] = sum_b Hff^-1[a, b] Qxu[j, fb]; K is nu x nx, Qxu is nx x nu (column-major).
    let qxu = ws.qxu.as_slice();
    for (gain_col, j) in gain.chunks_exact_mut(nu).zip(0..nx) {
        for (a, &fa) in free.iter().enumerate() {
            let mut s = 0.0;
            for (b, &fb) in free.iter().enumerate() {
                s += hinv[a + b * nf] * qxu[j + fb * nx];
            }
            gain_col[fa] = s;
        }
    }
    for (k, &x) in ws.k[t].iter_mut().zip(ws.box_qp.x()) {
        *k = -x;
    }
    for &c in ws.box_qp.clamped() {
        ws.qu[t][c] = 0.0;
    }
    Ok(())
}
