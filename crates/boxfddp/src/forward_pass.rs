//! Trial steps: the feasibility-driven forward pass (gaps shrink to `(1 - alpha)` of their size) and the
//! single-shooting rollout of DDP, with clamping for the box variants.

use ocp_core::Problem;

use crate::workspace::{Workspace, is_bad};
use crate::{DdpVariant, dense};

/// A trial produced NaN, infinity or values >= 1e30.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct ForwardFailure;

/// Runs the trial of step length `alpha` into `xs_try`/`us_try`, writing every knot's next state and cost
/// into the model data; returns the trial's total cost.
///
/// Compiled twice (AVX2 and portable; the same operations, so the same result), chosen at run time.
pub(crate) fn forward_pass(
    problem: &Problem,
    variant: DdpVariant,
    ws: &mut Workspace,
    alpha: f64,
    is_feasible: bool,
) -> Result<f64, ForwardFailure> {
    #[cfg(target_arch = "x86_64")]
    if crate::simd::has_avx2() {
        #[allow(unsafe_code)]
        // SAFETY: the CPU supports AVX2 (checked on the line above), the only requirement of this
        // `#[target_feature(enable = "avx2")]` function; the function itself is safe code.
        return unsafe { forward_pass_avx2(problem, variant, ws, alpha, is_feasible) };
    }
    forward_pass_sized(problem, variant, ws, alpha, is_feasible)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn forward_pass_avx2(
    problem: &Problem,
    variant: DdpVariant,
    ws: &mut Workspace,
    alpha: f64,
    is_feasible: bool,
) -> Result<f64, ForwardFailure> {
    forward_pass_sized(problem, variant, ws, alpha, is_feasible)
}

/// The trial compiled for the bundled models' sizes (as the backward pass: cart-pole 4 x 1,
/// quadrotor 12 x 4) and for any other size read at run time; the same operations either way.
#[inline(always)]
fn forward_pass_sized(
    problem: &Problem,
    variant: DdpVariant,
    ws: &mut Workspace,
    alpha: f64,
    is_feasible: bool,
) -> Result<f64, ForwardFailure> {
    match crate::backward_pass::compiled_sizes(ws) {
        (4, 1) => forward_pass_impl::<4, 1>(problem, variant, ws, alpha, is_feasible),
        (12, 4) => forward_pass_impl::<12, 4>(problem, variant, ws, alpha, is_feasible),
        _ => forward_pass_impl::<0, 0>(problem, variant, ws, alpha, is_feasible),
    }
}

/// `NX`, `NU`: the sizes when known at compile time (0: read from the workspace).
#[inline(always)]
fn forward_pass_impl<const NX: usize, const NU: usize>(
    problem: &Problem,
    variant: DdpVariant,
    ws: &mut Workspace,
    alpha: f64,
    is_feasible: bool,
) -> Result<f64, ForwardFailure> {
    let nx = if NX > 0 { NX } else { ws.nx };
    let nu = if NX > 0 { NU } else { ws.nu };
    let horizon = ws.horizon;
    let gapped = variant.is_feasibility_driven() && !is_feasible && alpha != 1.0;
    let clamp = variant.is_box();
    let mut cost = 0.0;
    for (t, m) in problem.running().iter().enumerate() {
        // The trial state at knot t.
        {
            let prev = if t == 0 {
                problem.x0().as_slice()
            } else {
                ws.xnext[t - 1].as_slice()
            };
            let xs_try = &mut ws.xs_try[t].as_mut_slice()[..nx];
            if gapped {
                let fs = ws.fs[t].as_slice();
                for i in 0..nx {
                    xs_try[i] = prev[i] + fs[i] * (alpha - 1.0);
                }
            } else {
                xs_try.copy_from_slice(&prev[..nx]);
            }
            let (xs, dx) = (ws.xs[t].as_slice(), &mut ws.dx.as_mut_slice()[..nx]);
            for i in 0..nx {
                dx[i] = xs_try[i] - xs[i];
            }
        }
        {
            let u = &mut ws.us_try[t].as_mut_slice()[..nu];
            let (us, k) = (ws.us[t].as_slice(), ws.k[t].as_slice());
            for i in 0..nu {
                u[i] = us[i] - k[i] * alpha;
            }
            dense::gemv_n_sub(nu, ws.gain[t].as_slice(), ws.dx.as_slice(), u);
            if clamp
                && ws.bounded[t]
                && let Some(b) = m.bounds.as_ref()
            {
                // ControlBounds::clamp, inline.
                let (lo, hi) = (b.lower().as_slice(), b.upper().as_slice());
                for ((v, &lo), &hi) in u.iter_mut().zip(lo).zip(hi) {
                    *v = v.max(lo).min(hi);
                }
            }
        }
        m.dynamics
            .step(&ws.xs_try[t], &ws.us_try[t], &mut ws.xnext[t]);
        ws.costs[t] = m.cost.value(&ws.xs_try[t], &ws.us_try[t]);
        cost += ws.costs[t];
        // is_bad(inf_norm(xnext)), branch-free: NaN, infinite or >= 1e30 anywhere.
        if is_bad(cost) || !dense::all_below(ws.xnext[t].as_slice(), 1e30) {
            return Err(ForwardFailure);
        }
    }
    // Terminal node. BoxDDP keeps the terminal gap on partial steps while infeasible (Crocoddyl's quirk).
    let terminal_gapped = match variant {
        DdpVariant::Fddp | DdpVariant::BoxFddp => gapped,
        DdpVariant::BoxDdp => !is_feasible && alpha != 1.0,
        DdpVariant::Ddp => false,
    };
    {
        let prev = ws.xnext[horizon - 1].as_slice();
        let x_t = ws.xs_try[horizon].as_mut_slice();
        if terminal_gapped {
            let fs = ws.fs[horizon].as_slice();
            for i in 0..nx {
                x_t[i] = prev[i] + fs[i] * (alpha - 1.0);
            }
        } else {
            x_t.copy_from_slice(prev);
        }
    }
    ws.terminal_cost = problem.terminal().value(&ws.xs_try[horizon]);
    cost += ws.terminal_cost;
    if is_bad(cost) {
        return Err(ForwardFailure);
    }
    Ok(cost)
}
