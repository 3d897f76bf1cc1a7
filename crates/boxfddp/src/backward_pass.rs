//! Linearisation (`calc` / `calcDiff`), the Riccati backward pass with regularisation, and the gains
//! (unconstrained Cholesky, or the box QP for the box variants once the iterate is feasible).

use ocp_core::Problem;

use crate::SecondOrderTerms;
use crate::workspace::{Workspace, inf_norm};
use crate::{cholesky, dense};

/// What the backward pass does at knots with control bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BoxOptions {
    /// Box variant (bounds honoured at all).
    pub use_box: bool,
    /// The box QP also while infeasible.
    pub when_infeasible: bool,
    /// `Vx` and `Qu` of the step the box QP takes (see `SolverParams::consistent_clamping`).
    pub consistent: bool,
    /// Feedback only for controls away from their bounds (see `SolverParams::interior_feedback`).
    pub interior_feedback: Option<f64>,
    /// The dynamics' second-order terms (see `SolverParams::second_order`).
    pub second_order: SecondOrderTerms,
}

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
    opts: BoxOptions,
) -> Result<(), BackwardFailure> {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::has_avx2() {
        #[allow(unsafe_code)]
        // SAFETY: the CPU supports AVX2 (checked on the line above), the only requirement of this
        // `#[target_feature(enable = "avx2")]` function; the function itself is safe code.
        return unsafe { backward_pass_avx2(problem, ws, preg, is_feasible, opts) };
    }
    backward_pass_sized(problem, ws, preg, is_feasible, opts)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn backward_pass_avx2(
    problem: &Problem,
    ws: &mut Workspace,
    preg: f64,
    is_feasible: bool,
    opts: BoxOptions,
) -> Result<(), BackwardFailure> {
    backward_pass_sized(problem, ws, preg, is_feasible, opts)
}

/// The recursion compiled for the state and control sizes of the bundled models (the cart-pole's
/// 4 x 1, the quadrotor's 12 x 4), so that every kernel's size is a constant, and for any other
/// size with the sizes read at run time: the same operations in the same order either way.
#[inline(always)]
fn backward_pass_sized(
    problem: &Problem,
    ws: &mut Workspace,
    preg: f64,
    is_feasible: bool,
    opts: BoxOptions,
) -> Result<(), BackwardFailure> {
    match compiled_sizes(ws) {
        (4, 1) => backward_pass_impl::<4, 1>(problem, ws, preg, is_feasible, opts),
        (12, 4) => backward_pass_impl::<12, 4>(problem, ws, preg, is_feasible, opts),
        _ => backward_pass_impl::<0, 0>(problem, ws, preg, is_feasible, opts),
    }
}

/// The `(nx, nu)` the passes dispatch on (in this crate's unit tests, `(0, 0)`, the run-time sizes'
/// path, while [`DYNAMIC_SIZES`] is set).
#[inline(always)]
pub(crate) fn compiled_sizes(ws: &Workspace) -> (usize, usize) {
    #[cfg(test)]
    if DYNAMIC_SIZES.with(std::cell::Cell::get) {
        return (0, 0);
    }
    (ws.nx, ws.nu)
}

#[cfg(test)]
thread_local! {
    /// Forces the passes onto their run-time-size path (the tests compare it with the fixed sizes').
    pub(crate) static DYNAMIC_SIZES: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// `NX`, `NU`: the sizes when known at compile time (0: read from the workspace).
#[inline(always)]
fn backward_pass_impl<const NX: usize, const NU: usize>(
    problem: &Problem,
    ws: &mut Workspace,
    preg: f64,
    is_feasible: bool,
    opts: BoxOptions,
) -> Result<(), BackwardFailure> {
    let nx = if NX > 0 { NX } else { ws.nx };
    let nu = if NX > 0 { NU } else { ws.nu };
    let horizon = ws.horizon;
    ws.so.used = false;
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
            let (vxx_lo, vxx_hi) = ws.vxx.split_at_mut(t + 1);
            let (vx_next, vxx_next) = (ws.vx[t + 1].as_slice(), vxx_hi[0].as_slice());
            let vxx_t = vxx_lo[t].as_mut_slice();
            let (fx, fu, d) = (ws.fx[t].as_slice(), ws.fu[t].as_slice(), &ws.cost_derivs[t]);
            // W = Vxx' Fx and Wu = Vxx' Fu, then Qxx = Lxx + Fx^T W, Qxu = Lxu + Fx^T Wu, Quu = Luu + Fu^T Wu.
            // The last three are computed transposed, as Lxx^T + W^T Fx etc., so that the sparse Jacobians
            // are the right factors whose zeros the products skip (dense::SparseCols); entry (i, j) of the
            // transpose sums the same products in the same order as entry (j, i) of the direct form, so the
            // result is the direct form's bit for bit.
            let (w, wu) = (ws.vxx_fx.as_mut_slice(), ws.vxx_fu.as_mut_slice());
            let (wt, wut) = (ws.fxt.as_mut_slice(), ws.fut.as_mut_slice());
            let (sfx, sfu) = (&mut ws.fx_sparse, &mut ws.fu_sparse);
            sfx.build(fx);
            sfu.build(fu);
            let vxx_finite = dense::is_finite(vxx_next);
            sfx.gemm_into(nx, vxx_next, fx, w, vxx_finite);
            sfu.gemm_into(nx, vxx_next, fu, wu, vxx_finite);
            let (w_finite, wu_finite) = (dense::is_finite(w), dense::is_finite(wu));
            dense::transpose(nx, nx, w, wt);
            dense::transpose(nx, nu, wu, wut);
            // Qxx^T (kept transposed in Vxx[t], which Vxx is built from: see below).
            dense::transpose(nx, nx, d.lxx.as_slice(), vxx_t);
            sfx.gemm::<true>(nx, wt, fx, vxx_t, w_finite);
            let qxu_t = &mut ws.qxu_t[..nu * nx];
            dense::transpose(nx, nu, d.lxu.as_slice(), qxu_t);
            sfx.gemm::<true>(nu, wut, fx, qxu_t, wu_finite);
            let quu = ws.quu.as_mut_slice();
            let quu_t = &mut ws.q_t[..nu * nu];
            dense::transpose(nu, nu, d.luu.as_slice(), quu_t);
            sfu.gemm::<true>(nu, wut, fu, quu_t, wu_finite);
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

        if opts.second_order != SecondOrderTerms::Off {
            add_second_order_terms(problem, ws, t, nx, nu, opts.second_order);
        }

        let boxed = match problem.running()[t].bounds.as_ref() {
            Some(b) if opts.use_box && (is_feasible || opts.when_infeasible) && ws.bounded[t] => {
                box_gains(ws, t, nx, nu, b, opts.consistent, opts.interior_feedback)?
            }
            _ => {
                unconstrained_gains(ws, t, nx, nu)?;
                false
            }
        };

        let vx = ws.vx[t].as_mut_slice();
        let vxx = ws.vxx[t].as_mut_slice();
        vx.copy_from_slice(ws.qx.as_slice());
        // Vxx[t] holds Qxx^T: Vxx = sym(Qxx - Qxu K) is computed as sym(Qxx^T - K^T Qxu^T), whose entry
        // (i, j) is entry (j, i) of the direct form bit for bit, so the symmetrised result is the same.
        if nu > 0 {
            // Quu k, Vx -= K^T Qu, Vxx^T -= K^T Qxu^T.
            let quuk = ws.quuk[t].as_mut_slice();
            quuk.fill(0.0);
            dense::gemv_n(nu, ws.quu.as_slice(), ws.k[t].as_slice(), quuk);
            let quuk = ws.quuk[t].as_slice();
            let gain = ws.gain[t].as_slice();
            let qu = ws.qu[t].as_slice();
            if boxed && (opts.consistent || opts.interior_feedback.is_some()) {
                // Vx = Qx + K^T (Quu k - Qu) - Qxu k: exact for the clamped feed-forward too.
                let (k, qxu_t) = (ws.k[t].as_slice(), &ws.qxu_t[..nu * nx]);
                for (j, (kj, qj)) in gain
                    .chunks_exact(nu)
                    .zip(qxu_t.chunks_exact(nu))
                    .enumerate()
                {
                    let mut s = 0.0;
                    for i in 0..nu {
                        s += kj[i] * (quuk[i] - qu[i]) - qj[i] * k[i];
                    }
                    vx[j] += s;
                }
            } else {
                for (j, kj) in gain.chunks_exact(nu).enumerate() {
                    vx[j] -= dense::dot(kj, qu);
                }
            }
            let kt = ws.gain_t.as_mut_slice();
            dense::transpose(nu, nx, gain, kt);
            dense::gemm_nn_sub(nx, nu, nx, kt, &ws.qxu_t[..nu * nx], vxx);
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

/// Adds the Hessian of `lambda^T f(x, u)` at knot `t` (`lambda` = the next knot's `Vx`) to `Qxx` (kept
/// transposed in `Vxx[t]`; symmetric), `Qxu^T` and `Quu`: the dynamics' own
/// ([`ocp_core::Dynamics::contracted_hessian`]) or, when they have none, by central differences of their
/// Jacobians.
#[inline(never)]
fn add_second_order_terms(
    problem: &Problem,
    ws: &mut Workspace,
    t: usize,
    nx: usize,
    nu: usize,
    which: SecondOrderTerms,
) {
    let n = nx + nu;
    let dynamics = problem.running()[t].dynamics.as_ref();
    ws.so.lambda.copy_from_slice(ws.vx[t + 1].as_slice());
    if !dynamics.contracted_hessian(&ws.xs[t], &ws.us[t], &ws.so.lambda, &mut ws.so.h) {
        if which != SecondOrderTerms::Everywhere {
            return;
        }
        numerical_contracted_hessian(dynamics, ws, t, nx, nu);
    }
    ws.so.used = true;
    let h = &ws.so.h;
    let qxx_t = ws.vxx[t].as_mut_slice();
    for c in 0..nx {
        for r in 0..nx {
            qxx_t[r + c * nx] += h[r + c * n];
        }
    }
    // Qxu^T is nu x nx: entry (a, j) is Qxu(j, a) = H(j, nx + a).
    let qxu_t = &mut ws.qxu_t[..nu * nx];
    for j in 0..nx {
        for a in 0..nu {
            qxu_t[a + j * nu] += h[j + (nx + a) * n];
        }
    }
    let quu = ws.quu.as_mut_slice();
    for b in 0..nu {
        for a in 0..nu {
            quu[a + b * nu] += h[(nx + a) + (nx + b) * n];
        }
    }
}

/// The contracted Hessian by central differences of the Jacobians (step `1e-5 (1 + |z_i|)`), symmetrised,
/// into `ws.so.h`.
fn numerical_contracted_hessian(
    dynamics: &dyn ocp_core::Dynamics,
    ws: &mut Workspace,
    t: usize,
    nx: usize,
    nu: usize,
) {
    let n = nx + nu;
    let so = &mut ws.so;
    // The gradient of lambda . f at so's (x, u): Fx^T lambda, then Fu^T lambda.
    let contract = |so: &mut crate::workspace::SecondOrderScratch, plus: bool| {
        dynamics.jacobians(&so.x, &so.u, &mut so.fx, &mut so.fu);
        let g = if plus {
            &mut so.g_plus
        } else {
            &mut so.g_minus
        };
        for (j, col) in so.fx.as_slice().chunks_exact(nx).enumerate() {
            g[j] = dense::dot(col, &so.lambda);
        }
        for (a, col) in so.fu.as_slice().chunks_exact(nx).enumerate() {
            g[nx + a] = dense::dot(col, &so.lambda);
        }
    };
    for i in 0..n {
        so.x.copy_from(&ws.xs[t]);
        so.u.copy_from(&ws.us[t]);
        let zi = if i < nx { so.x[i] } else { so.u[i - nx] };
        let step = 1e-5 * (1.0 + zi.abs());
        let set = |so: &mut crate::workspace::SecondOrderScratch, v: f64| {
            if i < nx {
                so.x[i] = v;
            } else {
                so.u[i - nx] = v;
            }
        };
        set(so, zi + step);
        contract(so, true);
        set(so, zi - step);
        contract(so, false);
        for r in 0..n {
            so.h[r + i * n] = (so.g_plus[r] - so.g_minus[r]) / (2.0 * step);
        }
    }
    for c in 0..n {
        for r in (c + 1)..n {
            let s = 0.5 * (so.h[r + c * n] + so.h[c + r * n]);
            so.h[r + c * n] = s;
            so.h[c + r * n] = s;
        }
    }
}

/// `k = Quu^-1 Qu`, `K = Quu^-1 Qxu^T` by Cholesky (DDP and FDDP, and the box variants without bounds or
/// while infeasible).
#[inline(always)]
fn unconstrained_gains(
    ws: &mut Workspace,
    t: usize,
    nx: usize,
    nu: usize,
) -> Result<(), BackwardFailure> {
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
    cholesky::solve_many_in_place(&ws.llt, nu, gain, nx);
    Ok(())
}

/// Gains from the projected-Newton box QP on `du` in `[u_lb - u, u_ub - u]`, warm-started at the previous
/// `k` (Crocoddyl's sign-flipped warm start); clamped rows of `K` are zeroed, and the clamped entries of `Qu`
/// unless `consistent`. Returns true (the knot's gains came from the box QP).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn box_gains(
    ws: &mut Workspace,
    t: usize,
    nx: usize,
    nu: usize,
    bounds: &ocp_core::ControlBounds,
    consistent: bool,
    interior: Option<f64>,
) -> Result<bool, BackwardFailure> {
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
    // The controls with feedback: the QP's free set, or (interior feedback) those of it farther than
    // `tol (1 + |bound|)` from both bounds, with the inverse of their block of Quu.
    let (free, hinv): (&[usize], &[f64]) = if let Some(tol) = interior {
        ws.fb_idx.clear();
        for &i in ws.box_qp.free() {
            let near = |b: f64| (u[i] - b).abs() <= tol * (1.0 + b.abs());
            if !near(lower[i]) && !near(upper[i]) {
                ws.fb_idx.push(i);
            }
        }
        if ws.fb_idx.len() == ws.box_qp.free().len() {
            (ws.box_qp.free(), ws.box_qp.hff_inv())
        } else {
            let nb = ws.fb_idx.len();
            let quu = ws.quu.as_slice();
            let llt = &mut ws.llt[..nb * nb];
            for (b, &j) in ws.fb_idx.iter().enumerate() {
                for (a, &i) in ws.fb_idx.iter().enumerate() {
                    llt[a + b * nb] = quu[i + j * nu];
                }
            }
            if !cholesky::factor(llt, nb) {
                return Err(BackwardFailure);
            }
            let inv = &mut ws.fb_inv[..nb * nb];
            inv.fill(0.0);
            for (b, col) in inv.chunks_exact_mut(nb.max(1)).enumerate().take(nb) {
                col[b] = 1.0;
                cholesky::solve_in_place(llt, nb, col);
            }
            (&ws.fb_idx, &ws.fb_inv[..nb * nb])
        }
    } else {
        (ws.box_qp.free(), ws.box_qp.hff_inv())
    };
    let nf = free.len();
    // K_f = Hff^-1 Qxu_f^T (nf x nx); the other rows of K are zero.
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
    if !(consistent || interior.is_some()) {
        for &c in ws.box_qp.clamped() {
            ws.qu[t][c] = 0.0;
        }
    }
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::DYNAMIC_SIZES;
    use crate::{DdpSolver, DdpVariant, SolverParams};
    use dynamics::{CartpoleTask, QuadrotorTask, paper_cartpole_problem, paper_quadrotor_problem};
    use ocp_core::nalgebra::DVector;
    use ocp_core::{InitialGuess, NoObserver, Problem, Solver};

    /// The passes compiled for the cart-pole's 4 x 1 and the quadrotor's 12 x 4 give the solves of the
    /// run-time-size path bit for bit (iterations, costs, every state and control), with Crocoddyl's
    /// parameters and the project's default, for Box-FDDP and FDDP, from feasible and infeasible starts.
    #[test]
    fn fixed_size_passes_equal_the_run_time_size_path_bit_for_bit() {
        let problems: Vec<(Problem, usize)> = vec![
            (
                paper_cartpole_problem(
                    DVector::from_vec(vec![0.3, 2.5, -0.4, 1.0]),
                    &CartpoleTask::default(),
                )
                .unwrap(),
                1,
            ),
            (
                paper_quadrotor_problem(
                    DVector::from_vec(vec![
                        -1.2, 0.8, 0.4, 0.1, -0.2, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                    ]),
                    &QuadrotorTask::default(),
                )
                .unwrap(),
                4,
            ),
        ];
        for (problem, nu) in &problems {
            let horizon = problem.running().len();
            let nx = problem.x0().len();
            let us = vec![DVector::from_element(*nu, 0.1); horizon];
            for feasible in [true, false] {
                let guess = if feasible {
                    InitialGuess::from_controls(problem, us.clone()).unwrap()
                } else {
                    let xs = vec![problem.x0().clone(); horizon + 1];
                    InitialGuess::from_states_controls(problem, xs, us.clone(), false).unwrap()
                };
                for variant in [DdpVariant::BoxFddp, DdpVariant::Fddp] {
                    for params in [SolverParams::crocoddyl(variant), SolverParams::new(variant)] {
                        let solve = |dynamic: bool| {
                            DYNAMIC_SIZES.with(|c| c.set(dynamic));
                            let mut s = DdpSolver::new(params.clone().check().unwrap());
                            let out = s.solve(problem, &guess, &mut NoObserver).unwrap();
                            DYNAMIC_SIZES.with(|c| c.set(false));
                            out
                        };
                        let (fixed, dynamic) = (solve(false), solve(true));
                        let what = format!("nx {nx} feasible {feasible} {variant:?}");
                        assert_eq!(fixed.iterations, dynamic.iterations, "{what}");
                        assert_eq!(fixed.cost.to_bits(), dynamic.cost.to_bits(), "{what}");
                        let bits = |v: &[DVector<f64>]| -> Vec<u64> {
                            v.iter()
                                .flat_map(|x| x.iter().map(|e| e.to_bits()))
                                .collect()
                        };
                        assert_eq!(
                            bits(&fixed.trajectory.xs),
                            bits(&dynamic.trajectory.xs),
                            "{what}"
                        );
                        assert_eq!(
                            bits(&fixed.trajectory.us),
                            bits(&dynamic.trajectory.us),
                            "{what}"
                        );
                        assert!(fixed.iterations > 1, "{what}");
                    }
                }
            }
        }
    }
}
