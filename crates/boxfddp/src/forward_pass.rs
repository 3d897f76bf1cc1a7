//! Trial steps: the feasibility-driven forward pass (gaps shrink to `(1 - alpha)` of their size) and the
//! single-shooting rollout of DDP, with clamping for the box variants.

use ocp_core::Problem;

use crate::workspace::{Workspace, inf_norm, is_bad};
use crate::{Variant, dense};

/// A trial produced NaN, infinity or values >= 1e30.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct ForwardFailure;

/// Runs the trial of step length `alpha` into `xs_try`/`us_try`, writing every knot's next state and cost
/// into the model data; returns the trial's total cost.
pub(crate) fn forward_pass(
    problem: &Problem,
    variant: Variant,
    ws: &mut Workspace,
    alpha: f64,
    is_feasible: bool,
) -> Result<f64, ForwardFailure> {
    let horizon = ws.horizon;
    let gapped = variant.is_feasibility_driven() && !is_feasible && alpha != 1.0;
    let mut cost = 0.0;
    for (t, m) in problem.running().iter().enumerate() {
        // The trial state at knot t.
        {
            let (prev, xs_try) = (
                if t == 0 {
                    problem.x0()
                } else {
                    &ws.xnext[t - 1]
                },
                &mut ws.xs_try[t],
            );
            if gapped {
                for i in 0..ws.nx {
                    xs_try[i] = prev[i] + ws.fs[t][i] * (alpha - 1.0);
                }
            } else {
                xs_try.copy_from(prev);
            }
        }
        for i in 0..ws.nx {
            ws.dx[i] = ws.xs_try[t][i] - ws.xs[t][i];
        }
        let u = &mut ws.us_try[t];
        for i in 0..ws.nu {
            u[i] = ws.us[t][i] - ws.k[t][i] * alpha;
        }
        dense::gemv_n_sub(
            ws.nu,
            ws.gain[t].as_slice(),
            ws.dx.as_slice(),
            u.as_mut_slice(),
        );
        if variant.is_box()
            && let Some(b) = m.bounds.as_ref().filter(|b| b.is_active())
        {
            b.clamp(u);
        }
        m.dynamics
            .step(&ws.xs_try[t], &ws.us_try[t], &mut ws.xnext[t]);
        ws.costs[t] = m.cost.value(&ws.xs_try[t], &ws.us_try[t]);
        cost += ws.costs[t];
        if is_bad(cost) || is_bad(inf_norm(ws.xnext[t].as_slice())) {
            return Err(ForwardFailure);
        }
    }
    // Terminal node. BoxDDP keeps the terminal gap on partial steps while infeasible (Crocoddyl's quirk).
    let terminal_gapped = match variant {
        Variant::Fddp | Variant::BoxFddp => gapped,
        Variant::BoxDdp => !is_feasible && alpha != 1.0,
        Variant::Ddp => false,
    };
    {
        let prev = &ws.xnext[horizon - 1];
        let x_t = &mut ws.xs_try[horizon];
        if terminal_gapped {
            for i in 0..ws.nx {
                x_t[i] = prev[i] + ws.fs[horizon][i] * (alpha - 1.0);
            }
        } else {
            x_t.copy_from(prev);
        }
    }
    ws.terminal_cost = problem.terminal().value(&ws.xs_try[horizon]);
    cost += ws.terminal_cost;
    if is_bad(cost) {
        return Err(ForwardFailure);
    }
    Ok(cost)
}
