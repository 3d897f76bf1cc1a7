//! `mom warmstart`: an initial guess from a trained model, optionally solved.

use std::path::PathBuf;

use boxfddp::{DdpSolver, DdpVariant};
use memory_of_motion::{Method, MomError, Registry, WarmStartModel, method_guesses, run_method};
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
    /// cold, mlp, knn, moe, moe-cost-ranked or moe-best-of-K.
    #[arg(long, default_value = "moe")]
    method: String,
    /// Also solve the problem from the guess with BoxFDDP (for best-of-K: from each, keeping the best) and
    /// report the result.
    #[arg(long)]
    solve: bool,
    /// Print the result as one JSON object.
    #[arg(long)]
    json: bool,
}

fn rows(v: &[ocp_core::nalgebra::DVector<f64>]) -> Vec<Vec<f64>> {
    v.iter().map(|x| x.as_slice().to_vec()).collect()
}

pub fn run_warmstart(args: &WarmstartArgs) -> Result<(), MomError> {
    let model = WarmStartModel::load(&args.model, None)?;
    let x0 = parse_list("--x0", &args.x0)?;
    let method: Method = args.method.parse()?;
    // Outside the training starts' range the networks extrapolate: say so, and keep the controls inside
    // the problem's bounds.
    for r in model.out_of_range(&x0) {
        crate::note(format_args!(
            "mom: warning: x0[{}] = {} is outside the training starts' range [{}, {}]; the prediction is an \
             extrapolation (its controls are clamped to the bounds)",
            r.dim, r.value, r.min, r.max
        ));
    }
    // A model of a family this build does not know still predicts (without clamping).
    let problem = match Registry::builtin().get(&model.family) {
        Ok(family) => Some(family.problem(&x0)?),
        Err(_) if method.is_direct() && !args.solve => None,
        Err(e) => return Err(e),
    };
    let mut guess = if method.is_direct() {
        model.predict(method, &x0)?
    } else {
        let Some(problem) = &problem else {
            return Err(MomError::NeedsProblem { method });
        };
        method_guesses(&model, method, problem, &x0)?
            .into_iter()
            .next()
            .ok_or(MomError::NoGuess { method })?
    };
    if let Some(problem) = &problem {
        let n = WarmStartModel::clamp_to_bounds(&mut guess, problem);
        if n > 0 {
            crate::note(format_args!(
                "mom: warning: {n} predicted control entries were outside the bounds and are clamped to them"
            ));
        }
    }
    let (xs, us) = guess;
    let mut out = json!({
        "system": model.family,
        "method": method.to_string(),
        "xs": rows(&xs),
        "us": rows(&us),
    });
    if args.solve {
        let family = Registry::builtin().get(&model.family)?;
        let problem = family.problem(&x0)?;
        let mut solver = DdpSolver::with_defaults(DdpVariant::BoxFddp);
        let (r, s) = run_method(&mut solver, &*family, &model, method, &problem, &x0, false)?;
        out["solution"] = json!({
            "converged": s.converged,
            "iterations": s.iterations,
            "cost": s.cost,
            "reason": s.reason,
            "success": r.success,
            "strict_success": r.strict,
            "xs": s.trajectory.xs_rows(),
            "us": s.trajectory.us_rows(),
        });
    }
    if args.json {
        crate::out_line(format_args!("{out}"))?;
    } else {
        crate::out_line(format_args!(
            "{method} guess for `{}` from x0 = {x0:?}",
            model.family
        ))?;
        if let Some(s) = out.get("solution") {
            crate::out_line(format_args!(
                "solved: converged {} after {} iterations, cost {}",
                s["converged"], s["iterations"], s["cost"]
            ))?;
        }
    }
    Ok(())
}
