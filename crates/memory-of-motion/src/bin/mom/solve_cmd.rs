//! `mom solve`: one solve from the command line.

use std::path::PathBuf;

use boxfddp::DdpVariant;
use clap::ValueEnum;
use memory_of_motion::{Family, GuessFile, MomError, SolveRequest, solve};
use ocp_core::{NoObserver, ObserverMode, VerbosePrinter};

use crate::parse_list;

#[derive(Clone, Copy, ValueEnum)]
pub enum SolverArg {
    Boxfddp,
    Boxddp,
    Fddp,
    Ddp,
}

#[derive(clap::Args)]
pub struct SolveArgs {
    /// The problem family: paper-cartpole, quadrotor-maze, paper-quadrotor or crocoddyl-cartpole.
    #[arg(long, value_parser = crate::parse_family)]
    problem: Family,
    /// Start state, comma-separated (e.g. `0.1,-3.14,0,0`).
    #[arg(long, allow_hyphen_values = true)]
    x0: String,
    /// Initial guess: JSON `{"us": [[...], ...]}`, optionally with `"xs"` (then infeasible unless
    /// `"is_feasible": true`). Without it: the cold start.
    #[arg(long)]
    init: Option<PathBuf>,
    /// The solver.
    #[arg(long, value_enum, default_value = "boxfddp")]
    solver: SolverArg,
    /// Iteration limit.
    #[arg(long, default_value_t = 1000)]
    max_iter: usize,
    /// Lower control bound(s) replacing the problem's: one value or one per control, comma-separated.
    #[arg(long, allow_hyphen_values = true, requires = "u_ub")]
    u_lb: Option<String>,
    /// Upper control bound(s) replacing the problem's.
    #[arg(long, allow_hyphen_values = true, requires = "u_lb")]
    u_ub: Option<String>,
    /// Crocoddyl 3.2.1's solver parameters exactly (default: the project's, which add interior feedback,
    /// guess projection, the box QP while infeasible and a faster regularisation schedule).
    #[arg(long)]
    crocoddyl: bool,
    /// Print every iteration to standard error.
    #[arg(long)]
    verbose: bool,
    /// Print the result as one JSON object.
    #[arg(long)]
    json: bool,
}

pub fn run_solve(args: &SolveArgs) -> Result<(), MomError> {
    let problem = args.problem.clone();
    let variant = match args.solver {
        SolverArg::Boxfddp => DdpVariant::BoxFddp,
        SolverArg::Boxddp => DdpVariant::BoxDdp,
        SolverArg::Fddp => DdpVariant::Fddp,
        SolverArg::Ddp => DdpVariant::Ddp,
    };
    let bounds = match (&args.u_lb, &args.u_ub) {
        (Some(lb), Some(ub)) => Some((parse_list("--u-lb", lb)?, parse_list("--u-ub", ub)?)),
        _ => None,
    };
    let req = SolveRequest {
        problem,
        x0: parse_list("--x0", &args.x0)?,
        init: args.init.as_deref().map(GuessFile::read).transpose()?,
        variant,
        max_iter: args.max_iter,
        bounds,
        crocoddyl: args.crocoddyl,
    };
    let report = if args.verbose {
        let mut printer = VerbosePrinter::new(std::io::stderr(), ObserverMode::Always);
        solve(&req, &mut printer)?
    } else {
        solve(&req, &mut NoObserver)?
    };
    if args.json {
        let text = serde_json::to_string(&report).map_err(|e| {
            MomError::InvalidInput(format!("cannot encode the result as JSON: {e}"))
        })?;
        crate::out_line(format_args!("{text}"))?;
    } else {
        crate::out_line(format_args!(
            "{} after {} iterations: cost {:.10e}, stop {:.3e} ({})",
            if report.converged {
                "converged"
            } else {
                "NOT converged"
            },
            report.iterations,
            report.cost,
            report.stop,
            report.reason_text
        ))?;
        if let Some(x) = report.xs.last() {
            crate::out_line(format_args!("final state: {x:?}"))?;
        }
    }
    Ok(())
}
