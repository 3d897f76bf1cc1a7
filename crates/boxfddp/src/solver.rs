//! The solve loop shared by the four variants (Crocoddyl 3.x's `SolverFDDP::solve` and `SolverDDP::solve`).

use ocp_core::{
    InitialGuess, IterationInfo, Observer, Problem, Solution, Solver, StopReason, Trajectory,
};

use crate::backward_pass::{BoxOptions, backward_pass, calc, calc_diff};
use crate::dense::{self, dot};
use crate::forward_pass::forward_pass;
use crate::kkt::projected_gradient;
use crate::stats::{DdpIteration, DdpStall, DdpStats};
use crate::workspace::Workspace;
use crate::{BoxFddpError, BoxQp, DdpVariant, SecondOrderTerms, SolverParams, ValidParams};

/// The DDP family's solver: DDP, FDDP, BoxDDP or BoxFDDP, chosen by [`SolverParams::variant`].
///
/// Its workspace is allocated on the first solve and reused by later solves of problems of the same shape,
/// so repeated solves (dataset generation, warm-start benchmarks) allocate only their returned solution.
#[derive(Debug, Clone)]
pub struct DdpSolver {
    params: ValidParams,
    ws: Option<Workspace>,
}

/// Expected-improvement bookkeeping of one solve.
#[derive(Debug, Clone, Copy, Default)]
struct Improvement {
    /// Gap-free parts, updated once per backward pass (FDDP family).
    dg: f64,
    dq: f64,
    /// `d1`, `d2` of the last evaluated trial.
    d1: f64,
    d2: f64,
}

impl DdpSolver {
    /// A solver with checked parameters.
    pub fn new(params: ValidParams) -> Self {
        Self { params, ws: None }
    }

    /// A solver of `variant` with the project's default parameters ([`SolverParams::new`], `max_iter =
    /// 1000`); `DdpSolver::new(SolverParams::crocoddyl(variant).check()?)` is Crocoddyl 3.2.1's solver.
    pub fn with_defaults(variant: DdpVariant) -> Self {
        Self::new(ValidParams::defaults(variant))
    }

    /// The parameters.
    pub fn params(&self) -> &SolverParams {
        self.params.get()
    }

    fn workspace(&mut self, problem: &Problem) -> Result<Workspace, BoxFddpError> {
        let (horizon, nx, nu) = (problem.horizon(), problem.nx(), problem.nu());
        // Every knot has `nu` controls: `Problem::new` refuses anything else.
        match self.ws.take() {
            Some(ws) if ws.fits(horizon, nx, nu) => Ok(ws),
            _ => Ok(Workspace::new(
                horizon,
                nx,
                nu,
                BoxQp::new(nu, self.params.box_qp.clone()),
            )),
        }
    }
}

impl Solver for DdpSolver {
    type Error = BoxFddpError;

    fn solve(
        &mut self,
        problem: &Problem,
        guess: &InitialGuess,
        observer: &mut dyn Observer,
    ) -> Result<Solution, BoxFddpError> {
        guess.check(problem)?;
        let mut ws = self.workspace(problem)?;
        for (dst, src) in ws.xs.iter_mut().zip(&guess.xs) {
            dst.copy_from(src);
        }
        for (dst, src) in ws.us.iter_mut().zip(&guess.us) {
            dst.copy_from(src);
        }
        // Gains start at zero, as in a freshly allocated Crocoddyl solver.
        ws.k.iter_mut().for_each(|k| k.fill(0.0));
        ws.gain.iter_mut().for_each(|k| k.fill(0.0));
        ws.set_bounds(problem);
        let mut is_feasible = guess.is_feasible;
        if self.params.project_guess && self.params.variant.is_box() {
            for ((u, m), bounded) in ws.us.iter_mut().zip(problem.running()).zip(&ws.bounded) {
                if let Some(b) = m.bounds.as_ref().filter(|_| *bounded) {
                    for ((v, &lo), &hi) in u.iter_mut().zip(b.lower().iter()).zip(b.upper().iter())
                    {
                        let c = v.max(lo).min(hi);
                        if c != *v {
                            *v = c;
                            is_feasible = false;
                        }
                    }
                }
            }
        }
        observer.observe_init(problem);
        let solution = run(problem, &self.params, &mut ws, is_feasible, observer);
        self.ws = Some(ws);
        observer.observe_final(&solution);
        Ok(solution)
    }
}

#[allow(clippy::too_many_lines)]
fn run(
    problem: &Problem,
    p: &ValidParams,
    ws: &mut Workspace,
    mut is_feasible: bool,
    observer: &mut dyn Observer,
) -> Solution {
    let variant = p.variant;
    let fddp = variant.is_feasibility_driven();
    let box_opts = BoxOptions {
        use_box: variant.is_box(),
        when_infeasible: p.box_qp_when_infeasible,
        consistent: p.consistent_clamping,
        interior_feedback: p.interior_feedback,
        second_order: p.second_order,
    };
    let mut preg = p.init_reg.unwrap_or(p.reg_min);
    let mut was_feasible = false;
    let mut recalc = true;
    let mut cost = f64::NAN;
    let mut ffeas = f64::NAN;
    let mut stop = f64::NAN;
    let mut stationarity = f64::NAN;
    let mut imp = Improvement::default();
    let mut iterations = 0;
    let increase = |preg: f64| (preg * p.reg_incfactor).min(p.reg_max);
    let decrease = |preg: f64| (preg / p.reg_decfactor).max(p.reg_min);

    let finish = |ws: &Workspace, cost, iterations, reason, stop, preg, ffeas, stall| Solution {
        trajectory: Trajectory {
            xs: ws.xs.clone(),
            us: ws.us.clone(),
        },
        cost,
        iterations,
        converged: reason == StopReason::Converged,
        reason,
        metrics: DdpStats {
            stop,
            preg,
            ffeas,
            stall,
        }
        .metrics(),
    };

    for iter in 0..p.max_iter {
        let mut opts = box_opts;
        // Direction, retried with more regularisation while the backward pass fails.
        loop {
            if recalc {
                if iter == 0 {
                    calc(problem, ws);
                }
                (cost, ffeas) = calc_diff(problem, ws);
                if let Some(test) = p.stationarity {
                    stationarity = projected_gradient(problem, ws, variant.is_box());
                    if stationarity <= test.gradient_tol && ffeas <= test.gap_tol {
                        return finish(
                            ws,
                            cost,
                            iterations,
                            StopReason::Converged,
                            stop,
                            preg,
                            ffeas,
                            None,
                        );
                    }
                }
            }
            match backward_pass(problem, ws, preg, is_feasible, opts) {
                Ok(()) => break,
                // The second-order terms made Quu indefinite: Gauss-Newton at the same regularisation.
                Err(_) if opts.second_order != SecondOrderTerms::Off && ws.so.used => {
                    recalc = false;
                    opts.second_order = SecondOrderTerms::Off;
                }
                Err(_) => {
                    recalc = false;
                    preg = increase(preg);
                    if preg == p.reg_max {
                        return finish(
                            ws,
                            cost,
                            iterations,
                            StopReason::Stalled,
                            stop,
                            preg,
                            ffeas,
                            Some(DdpStall::BackwardPass),
                        );
                    }
                }
            }
        }
        if fddp {
            update_expected_improvement(ws, is_feasible, &mut imp);
        } else {
            ddp_expected_improvement(ws, &mut imp);
        }
        recalc = false;

        let mut steplength = p.alphas[p.alphas.len() - 1];
        let mut accepted = false;
        for &alpha in &p.alphas {
            steplength = alpha;
            let Ok(cost_try) = forward_pass(problem, variant, ws, alpha, is_feasible) else {
                continue;
            };
            let dv_actual = cost - cost_try;
            if fddp {
                fddp_expected_improvement(ws, is_feasible, &mut imp);
            }
            let dv_exp = alpha * (imp.d1 + 0.5 * alpha * imp.d2);
            let accept = if dv_exp >= 0.0 {
                imp.d1.abs() < p.th_grad
                    || dv_actual > p.th_acceptstep * dv_exp
                    || (!fddp && !is_feasible)
            } else {
                fddp && !is_feasible && dv_actual > p.th_acceptnegstep * dv_exp
            };
            if accept {
                was_feasible = is_feasible;
                std::mem::swap(&mut ws.xs, &mut ws.xs_try);
                std::mem::swap(&mut ws.us, &mut ws.us_try);
                is_feasible = if fddp {
                    was_feasible || alpha == 1.0
                } else {
                    true
                };
                cost = cost_try;
                recalc = true;
                accepted = true;
                break;
            }
        }
        if steplength > p.th_stepdec {
            preg = decrease(preg);
        }
        if steplength <= p.th_stepinc {
            preg = increase(preg);
            if preg == p.reg_max {
                return finish(
                    ws,
                    cost,
                    iterations,
                    StopReason::Stalled,
                    stop,
                    preg,
                    ffeas,
                    Some(DdpStall::LineSearch),
                );
            }
        }
        stop = (imp.d1 + 0.5 * imp.d2).abs();
        iterations = iter + 1;
        observer.observe(&IterationInfo {
            iter,
            cost,
            accepted,
            metrics: DdpIteration {
                stop,
                step: steplength,
                preg,
                ffeas,
                d1: imp.d1,
                d2: imp.d2,
                stationarity,
            }
            .metrics(),
        });
        if was_feasible && stop < p.th_stop {
            return finish(
                ws,
                cost,
                iterations,
                StopReason::Converged,
                stop,
                preg,
                ffeas,
                None,
            );
        }
    }
    finish(
        ws,
        cost,
        iterations,
        StopReason::MaxIterations,
        stop,
        preg,
        ffeas,
        None,
    )
}

/// `f^T Vxx g` for the gap terms.
fn quad_form(
    tmp: &mut nalgebra::DVector<f64>,
    vxx: &nalgebra::DMatrix<f64>,
    f: &nalgebra::DVector<f64>,
    g: &nalgebra::DVector<f64>,
) -> f64 {
    let tmp = tmp.as_mut_slice();
    tmp.fill(0.0);
    dense::gemv_n(f.len(), vxx.as_slice(), g.as_slice(), tmp);
    dot(f.as_slice(), tmp)
}

/// FDDP: the gap-free parts `dg = sum Qu k`, `dq = -sum k Quu k` plus the gaps' contributions, once per
/// backward pass.
fn update_expected_improvement(ws: &mut Workspace, is_feasible: bool, imp: &mut Improvement) {
    let horizon = ws.horizon;
    imp.dg = 0.0;
    imp.dq = 0.0;
    if !is_feasible {
        imp.dg -= dot(ws.vx[horizon].as_slice(), ws.fs[horizon].as_slice());
        imp.dq += quad_form(
            &mut ws.tmp_x,
            &ws.vxx[horizon],
            &ws.fs[horizon],
            &ws.fs[horizon],
        );
    }
    for t in 0..horizon {
        imp.dg += dot(ws.qu[t].as_slice(), ws.k[t].as_slice());
        imp.dq -= dot(ws.k[t].as_slice(), ws.quuk[t].as_slice());
        if !is_feasible {
            imp.dg -= dot(ws.vx[t].as_slice(), ws.fs[t].as_slice());
            imp.dq += quad_form(&mut ws.tmp_x, &ws.vxx[t], &ws.fs[t], &ws.fs[t]);
        }
    }
}

/// FDDP: `d1 = dg + dv`, `d2 = dq - 2 dv` with `dv = -sum fs^T Vxx (xs - xs_try)`, per trial.
fn fddp_expected_improvement(ws: &mut Workspace, is_feasible: bool, imp: &mut Improvement) {
    let mut dv = 0.0;
    if !is_feasible {
        let horizon = ws.horizon;
        for t in (0..=horizon).rev().take(1).chain(0..horizon) {
            for i in 0..ws.nx {
                ws.dx[i] = ws.xs[t][i] - ws.xs_try[t][i];
            }
            dv -= quad_form(&mut ws.tmp_x, &ws.vxx[t], &ws.fs[t], &ws.dx);
        }
    }
    imp.d1 = imp.dg + dv;
    imp.d2 = imp.dq - 2.0 * dv;
}

/// DDP: `d1 = sum Qu k`, `d2 = -sum k Quu k`, once per backward pass, no gap terms.
fn ddp_expected_improvement(ws: &Workspace, imp: &mut Improvement) {
    imp.d1 = 0.0;
    imp.d2 = 0.0;
    for t in 0..ws.horizon {
        imp.d1 += dot(ws.qu[t].as_slice(), ws.k[t].as_slice());
        imp.d2 -= dot(ws.k[t].as_slice(), ws.quuk[t].as_slice());
    }
}
