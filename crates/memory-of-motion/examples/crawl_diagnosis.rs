//! Why a warm-started maze solve crawls: one test start of `cargo xtask warmstart`, solved from a method's
//! guess with several BoxFDDP settings, with the per-iteration trace (cost, Crocoddyl's stopping value, step,
//! regularisation, gaps, projected gradient of the Lagrangian) and the controls at or near their bounds.
//!
//! ```sh
//! cargo run --release -p memory-of-motion --example crawl_diagnosis -- MODEL [START] [METHOD] [TRACE]
//! ```
//! `MODEL`: `results/warmstart/model.mom`; `START`: index into the benchmark's 500 test starts (seed 0;
//! default 233); `METHOD`: cold, mlp, knn, moe (default moe); `TRACE`: settings whose full trace to print
//! (default: none, summaries only).
#![allow(clippy::print_stdout)]

use anyhow::{Result, bail};
use boxfddp::{DdpIteration, DdpSolver, DdpVariant, SolverParams, StationarityTest};
use memory_of_motion::families::QuadrotorMazeFamily;
use memory_of_motion::{Method, ProblemFamily, WarmStartModel, test_starts};
use ocp_core::nalgebra::{DMatrix, DVector};
use ocp_core::{
    CostDerivatives, InitialGuess, IterationInfo, Observer, Problem, Solver, TerminalDerivatives,
};

/// The largest projected control gradients of the Lagrangian (adjoint sweep), per knot: `(t, i, u, g, r)`.
fn residuals(
    problem: &Problem,
    xs: &[DVector<f64>],
    us: &[DVector<f64>],
) -> Vec<(usize, usize, f64, f64, f64)> {
    let (nx, nu) = (problem.nx(), problem.nu());
    let mut td = TerminalDerivatives::zeros(nx);
    problem
        .terminal()
        .derivatives(&xs[problem.horizon()], &mut td);
    let mut lambda = td.lx.clone();
    let mut out = Vec::new();
    let (mut fx, mut fu) = (DMatrix::zeros(nx, nx), DMatrix::zeros(nx, nu));
    for t in (0..problem.horizon()).rev() {
        let m = &problem.running()[t];
        m.dynamics.jacobians(&xs[t], &us[t], &mut fx, &mut fu);
        let mut d = CostDerivatives::zeros(nx, nu);
        m.cost.derivatives(&xs[t], &us[t], &mut d);
        let g = &d.lu + fu.transpose() * &lambda;
        for i in 0..nu {
            let (lb, ub) = m
                .bounds
                .as_ref()
                .map_or((f64::NEG_INFINITY, f64::INFINITY), |b| {
                    (b.lower()[i], b.upper()[i])
                });
            let r = us[t][i] - (us[t][i] - g[i]).max(lb).min(ub);
            out.push((t, i, us[t][i], g[i], r));
        }
        lambda = &d.lx + fx.transpose() * &lambda;
    }
    out.sort_by(|a, b| b.4.abs().total_cmp(&a.4.abs()));
    out.truncate(6);
    out
}

/// Each iteration, with the solver's numbers typed.
#[derive(Default)]
struct Log(Vec<(IterationInfo, DdpIteration)>);

impl Observer for Log {
    fn observe(&mut self, i: &IterationInfo) {
        self.0.push((*i, DdpIteration::of(i)));
    }
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(model) = args.first() else {
        bail!("usage: crawl_diagnosis MODEL [START] [METHOD] [TRACE]");
    };
    let index: usize = args.get(1).map_or(Ok(233), |s| s.parse())?;
    let method: Method = args.get(2).map_or("moe", String::as_str).parse()?;
    let trace = args.get(3).cloned().unwrap_or_default();
    let family = QuadrotorMazeFamily::default();
    let starts = test_starts(&family, 500, 0);
    let Some(x0) = starts.get(index) else {
        bail!("start {index}: only 500");
    };
    println!("start {index}: x0 {x0:?}");
    let model = WarmStartModel::load(std::path::Path::new(model), Some("quadrotor-maze"))?;
    let problem = family.problem(x0)?;
    let (xs, us) = model.predict(method, x0)?;
    println!("guess cost {:.6}", problem.cost(&xs, &us)?);
    let guess = InitialGuess::from_states_controls(&problem, xs, us, false)?;
    // Stationarity computed for the trace only (a tolerance no iterate meets).
    let watch = Some(StationarityTest {
        gradient_tol: f64::MIN_POSITIVE,
        gap_tol: f64::MIN_POSITIVE,
    });
    let base = SolverParams {
        stationarity: watch,
        ..SolverParams::crocoddyl(DdpVariant::BoxFddp)
    };
    let settings: Vec<(&str, SolverParams)> = vec![
        ("crocoddyl", base.clone()),
        (
            "fddp",
            SolverParams {
                stationarity: watch,
                ..SolverParams::crocoddyl(DdpVariant::Fddp)
            },
        ),
        (
            "consistent",
            SolverParams {
                consistent_clamping: true,
                ..base.clone()
            },
        ),
        (
            "qp-when-infeasible",
            SolverParams {
                box_qp_when_infeasible: true,
                ..base.clone()
            },
        ),
        (
            "project-guess",
            SolverParams {
                project_guess: true,
                ..base.clone()
            },
        ),
        (
            "interior-exact",
            SolverParams {
                interior_feedback: Some(0.0),
                ..base.clone()
            },
        ),
        (
            "default",
            SolverParams {
                stationarity: watch,
                ..SolverParams::new(DdpVariant::BoxFddp)
            },
        ),
    ];
    let max_iter: usize = std::env::var("MAX_ITER")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000);
    for (name, mut params) in settings {
        params.max_iter = max_iter;
        let mut log = Log::default();
        let s = DdpSolver::new(params.check()?).solve(&problem, &guess, &mut log)?;
        let (lb, ub) = (0.0, 5.0);
        let at = s
            .trajectory
            .us
            .iter()
            .flat_map(|u| u.iter())
            .filter(|&&v| v == lb || v == ub)
            .count();
        let near = s
            .trajectory
            .us
            .iter()
            .flat_map(|u| u.iter())
            .filter(|&&v| v != lb && v != ub && (v - lb < 1e-3 || ub - v < 1e-3))
            .count();
        let rejected = log.0.iter().filter(|(i, _)| !i.accepted).count();
        let full = log
            .0
            .iter()
            .filter(|(i, d)| i.accepted && d.step == 1.0)
            .count();
        println!(
            "{name:>14}: {} iterations, cost {:.8}, converged {}, reason {:?}, rejected line searches {rejected}, full steps {full}, controls at a bound {at}, within 1e-3 of one {near}, last stationarity {:.2e}",
            s.iterations,
            s.cost,
            s.converged,
            s.reason,
            log.0.last().map_or(f64::NAN, |(_, d)| d.stationarity)
        );
        if std::env::var_os("TRACE_CSV").is_some() && trace == name {
            for (i, d) in &log.0 {
                println!(
                    "csv,{index},{},{:.12},{:.6e},{:.6e},{},{:.4},{:.3e},{:.12}",
                    i.iter, i.cost, d.stop, d.stationarity, i.accepted, d.step, d.ffeas, s.cost
                );
            }
            continue;
        }
        if trace == name || trace == "all" {
            for (t, i, u, g, r) in residuals(&problem, &s.trajectory.xs, &s.trajectory.us) {
                println!("    residual knot {t} control {i}: u {u:.6e} g {g:.4e} r {r:.4e}");
            }
            for (i, d) in &log.0 {
                println!(
                    "    {:4} cost {:.8} stop {:.2e} step {:.4} acc {:5} preg {:.0e} gap {:.1e} kkt {:.2e} d1 {:.2e} d2 {:.2e}",
                    i.iter,
                    i.cost,
                    d.stop,
                    d.step,
                    i.accepted,
                    d.preg,
                    d.ffeas,
                    d.stationarity,
                    d.d1,
                    d.d2
                );
            }
        }
    }
    Ok(())
}
