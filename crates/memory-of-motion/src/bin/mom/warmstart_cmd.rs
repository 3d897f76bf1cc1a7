//! `mom warmstart`: an initial guess from a trained model, optionally solved.

use std::path::PathBuf;

use boxfddp::{BoxFddp, Variant};
use memory_of_motion::scenarios::QuadrotorMazeScenario;
use memory_of_motion::{Method, MomError, ProblemKind, Scenario, WarmStartModel};
use ocp_core::{InitialGuess, NoObserver, Solver};
use serde_json::json;

use crate::parse_list;

#[derive(clap::Args)]
pub struct WarmstartArgs {
    /// The model file (from `mom train`).
    #[arg(long)]
    model: PathBuf,
    /// Start state, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    x0: String,
    /// cold, mlp, knn or moe.
    #[arg(long, default_value = "moe")]
    method: String,
    /// Also solve the problem from the guess with BoxFDDP and report the result.
    #[arg(long)]
    solve: bool,
    /// Print the result as one JSON object.
    #[arg(long)]
    json: bool,
}

pub fn run_warmstart(args: &WarmstartArgs) -> Result<(), MomError> {
    let model = WarmStartModel::load(&args.model, None)?;
    let x0 = parse_list("--x0", &args.x0)?;
    let method = Method::from_name(&args.method)?;
    let (xs, us) = model.predict(method, &x0)?;
    let mut out = json!({
        "system": model.system,
        "method": method.name(),
        "xs": xs.iter().map(|x| x.as_slice().to_vec()).collect::<Vec<_>>(),
        "us": us.iter().map(|u| u.as_slice().to_vec()).collect::<Vec<_>>(),
    });
    if args.solve {
        let problem = if model.system == "quadrotor-maze" {
            QuadrotorMazeScenario::default().problem(&x0)?
        } else {
            ProblemKind::from_name(&model.system)?.build(&x0)?
        };
        let guess = InitialGuess::from_states_controls(&problem, xs, us, false)?;
        let s =
            BoxFddp::with_defaults(Variant::BoxFddp).solve(&problem, &guess, &mut NoObserver)?;
        out["solution"] = json!({
            "converged": s.converged,
            "iterations": s.iterations,
            "cost": s.cost,
            "reason": s.reason,
            "xs": s.trajectory.xs_rows(),
            "us": s.trajectory.us_rows(),
        });
    }
    if args.json {
        println!("{out}");
    } else {
        println!(
            "{} guess for `{}` from x0 = {x0:?}",
            method.name(),
            model.system
        );
        if let Some(s) = out.get("solution") {
            println!(
                "solved: converged {} after {} iterations, cost {}",
                s["converged"], s["iterations"], s["cost"]
            );
        }
    }
    Ok(())
}
