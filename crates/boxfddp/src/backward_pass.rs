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
///
/// Compiled twice (AVX2 and portable; the same operations, so the same result), chosen at run time.
pub(crate) fn backward_pass(
    problem: &Problem,
    ws: &mut Workspace,
    preg: f64,
    is_feasible: bool,
    use_box: bool,
) -> Result<(), BackwardFailure> {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::has_avx2() {
        #[allow(unsafe_code)]
        // SAFETY: the CPU supports AVX2 (checked on the line above), the only requirement of this
        // `#[target_feature(enable = "avx2")]` function; the function itself is safe code.
        return unsafe { backward_pass_avx2(problem, ws, preg, is_feasible, use_box) };
    }
    backward_pass_impl(problem, ws, preg, is_feasible, use_box)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn backward_pass_avx2(
    problem: &Problem,
    ws: &mut Workspace,
    preg: f64,
    is_feasible: bool,
    use_box: bool,
) -> Result<(), BackwardFailure> {
    backward_pass_impl(problem, ws, preg, is_feasible, use_box)
}

#[inline(always)]
fn backward_pass_impl(
    problem: &Problem,
    ws: &mut Workspace,
    preg: f64,
    is_feasible: bool,
    use_box: bool,
) -> Result<(), BackwardFailure> {
    let (nx, nu, horizon) = (ws.nx, ws.nu, ws.horizon);
    // Terminal node.
    {
        let vxx = ws.vxx[horizon].as_mut_slice();
        vxx.copy_from_slice(ws.terminal_derivs.lxx.as_slice());
        for i in 0..nx {
            vxx[i + i * nx] += preg;
        }
        let vx = ws.vx[horizon].as_mut_slice();
        vx.copy_from_slice(ws.terminal_derivs.lx.as_slice());
        if !is_feasible {
            dense::gemv_n(nx, vxx, ws.fs[horizon].as_slice(), vx);
        }
    }
    for t in (0..horizon).rev() {
        {
            let (vx_next, vxx_next) = (ws.vx[t + 1].as_slice(), ws.vxx[t + 1].as_slice());
            let (fx, fu, d) = (ws.fx[t].as_slice(), ws.fu[t].as_slice(), &ws.cost_derivs[t]);
            // W = Vxx' Fx and Wu = Vxx' Fu, then Qxx = Lxx + Fx^T W, Qxu = Lxu + Fx^T Wu, Quu = Luu + Fu^T Wu.
            // The last three are computed transposed, as Lxx^T + W^T Fx etc., so that the sparse Jacobians
            // are the right factors whose zeros the products skip; entry (i, j) of the transpose sums the
            // same products in the same order as entry (j, i) of the direct form, so the result is the
            // direct form's bit for bit.
            let (w, wu) = (ws.vxx_fx.as_mut_slice(), ws.vxx_fu.as_mut_slice());
            let (wt, wut) = (ws.fxt.as_mut_slice(), ws.fut.as_mut_slice());
            dense::gemm_nn(nx, nx, nx, vxx_next, fx, w, false);
            dense::gemm_nn(nx, nx, nu, vxx_next, fu, wu, false);
            dense::transpose(nx, nx, w, wt);
            dense::transpose(nx, nu, wu, wut);
            let (qxx, scratch) = (ws.qxx.as_mut_slice(), &mut ws.q_t[..nx * nx]);
            dense::transpose(nx, nx, d.lxx.as_slice(), scratch);
            dense::gemm_nn(nx, nx, nx, wt, fx, scratch, true);
            dense::transpose(nx, nx, scratch, qxx);
            let qxu_t = &mut ws.qxu_t[..nu * nx];
            dense::transpose(nx, nu, d.lxu.as_slice(), qxu_t);
            dense::gemm_nn(nu, nx, nx, wut, fx, qxu_t, true);
            dense::transpose(nu, nx, qxu_t, ws.qxu.as_mut_slice());
            let quu = ws.quu.as_mut_slice();
            let quu_t = &mut ws.q_t[..nu * nu];
            dense::transpose(nu, nu, d.luu.as_slice(), quu_t);
            dense::gemm_nn(nu, nx, nu, wut, fu, quu_t, true);
            dense::transpose(nu, nu, quu_t, quu);
            for i in 0..nu {
                quu[i + i * nu] += preg;
            }
            let qx = ws.qx.as_mut_slice();
            qx.copy_from_slice(d.lx.as_slice());
            dense::gemv_t(nx, fx, vx_next, qx);
            let qu = ws.qu[t].as_mut_slice();
            qu.copy_from_slice(d.lu.as_slice());
            dense::gemv_t(nx, fu, vx_next, qu);
        }

        match problem.running()[t].bounds.as_ref() {
            Some(b) if use_box && is_feasible && ws.bounded[t] => box_gains(ws, t, b)?,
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
#[inline(always)]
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
    // Column j of K is Quu^-1 times row j of Qxu (column j of Qxu^T).
    let gain = ws.gain[t].as_mut_slice();
    gain.copy_from_slice(&ws.qxu_t[..nu * nx]);
    for col in gain.chunks_exact_mut(nu) {
        cholesky::solve_in_place(&ws.llt, nu, col);
    }
    Ok(())
}

/// Gains from the projected-Newton box QP on `du` in `[u_lb - u, u_ub - u]`, warm-started at the previous
/// `k` (Crocoddyl's sign-flipped warm start); clamped rows of `K` and entries of `Qu` are zeroed.
#[inline(always)]
fn box_gains(
    ws: &mut Workspace,
    t: usize,
    bounds: &ocp_core::ControlBounds,
) -> Result<(), BackwardFailure> {
    let (nx, nu) = (ws.nx, ws.nu);
    let (lower, upper, u) = (
        bounds.lower().as_slice(),
        bounds.upper().as_slice(),
        ws.us[t].as_slice(),
    );
    let (du_lb, du_ub) = (ws.du_lb.as_mut_slice(), ws.du_ub.as_mut_slice());
    for i in 0..nu {
        du_lb[i] = lower[i] - u[i];
        du_ub[i] = upper[i] - u[i];
    }
    ws.box_qp
        .solve_slices(
            ws.quu.as_slice(),
            ws.qu[t].as_slice(),
            du_lb,
            du_ub,
            ws.k[t].as_slice(),
        )
        .map_err(|_| BackwardFailure)?;
    let free = ws.box_qp.free();
    let nf = free.len();
    let hinv = ws.box_qp.hff_inv();
    // K_f = Hff^-1 Qxu_f^T (nf x nx); the clamped rows of K are zero.
    let gain = ws.gain[t].as_mut_slice();
    if nf == nu {
        dense::gemm_nn(nu, nu, nx, hinv, &ws.qxu_t[..nu * nx], gain, false);
    } else {
        // Qxu_f^T: the free rows of Qxu^T.
        let qt = &mut ws.q_t[..nf * nx];
        if nf > 0 {
            for (qt_col, qxu_t_col) in qt.chunks_exact_mut(nf).zip(ws.qxu_t.chunks_exact(nu)) {
                for (q, &fb) in qt_col.iter_mut().zip(free) {
                    *q = qxu_t_col[fb];
                }
            }
        }
        let kf = &mut ws.k_free[..nf * nx];
        dense::gemm_nn(nf, nf, nx, hinv, qt, kf, false);
        gain.fill(0.0);
        if nf > 0 {
            for (gain_col, kf_col) in gain.chunks_exact_mut(nu).zip(kf.chunks_exact(nf)) {
                for (&fa, &v) in free.iter().zip(kf_col) {
                    gain_col[fa] = v;
                }
            }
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
