//! The warm-start benchmark's solves under several BoxFDDP settings: which one should be the default?
//!
//! ```sh
//! cargo run --release -p memory-of-motion --example solver_settings -- MODEL [METHODS] [SETTINGS] [THREADS]
//! ```
//! `MODEL`: `results/warmstart/model.mom` of `cargo xtask warmstart` (or `results/warmstart/cartpole/model.mom`
//! of `--system cartpole`: the family is the model's); `METHODS`: comma-separated (default
//! `moe`); `SETTINGS`: comma-separated names from the list below (default all); the 500 test starts of the
//! benchmark (seed 0). Prints, per setting and method, success, iterations (mean, median, at the limit),
//! mean seconds, and the final costs against the `crocoddyl` setting's from the same guesses; writes
//! `solver_settings.json` into the current directory.
#![allow(clippy::print_stdout)]

use anyhow::{Result, bail};
use boxfddp::{DdpVariant, SolverParams, StationarityTest};
use memory_of_motion::families::{CartpoleFamily, QuadrotorMazeFamily};
use memory_of_motion::{
    EvaluationOptions, Family, Method, NoProgress, WarmStartModel, evaluate, test_starts,
};

/// The settings compared: Crocoddyl's, each remedy of the crawl alone and together, the project's default,
/// and the default with the stationarity test at three tolerances or Crocoddyl's regularisation schedule.
fn settings() -> Vec<(&'static str, SolverParams)> {
    let croc = SolverParams::crocoddyl(DdpVariant::BoxFddp);
    let default = SolverParams::new(DdpVariant::BoxFddp);
    let kkt = |g: f64| SolverParams {
        stationarity: Some(StationarityTest {
            gradient_tol: g,
            gap_tol: 1e-9,
        }),
        ..default.clone()
    };
    vec![
        ("crocoddyl", croc.clone()),
        (
            "project-guess",
            SolverParams {
                project_guess: true,
                ..croc.clone()
            },
        ),
        (
            "qp-when-infeasible",
            SolverParams {
                box_qp_when_infeasible: true,
                ..croc.clone()
            },
        ),
        (
            "interior-exact",
            SolverParams {
                interior_feedback: Some(0.0),
                ..croc.clone()
            },
        ),
        (
            "interior-1e-3",
            SolverParams {
                interior_feedback: Some(1e-3),
                ..croc.clone()
            },
        ),
        (
            "all-three",
            SolverParams {
                interior_feedback: Some(1e-3),
                project_guess: true,
                box_qp_when_infeasible: true,
                ..croc.clone()
            },
        ),
        (
            "default-interior-exact",
            SolverParams {
                interior_feedback: Some(0.0),
                ..default.clone()
            },
        ),
        ("default", default.clone()),
        (
            "default-without-qp-when-infeasible",
            SolverParams {
                box_qp_when_infeasible: false,
                ..default.clone()
            },
        ),
        (
            "default-without-stepinc",
            SolverParams {
                th_stepinc: 0.01,
                ..default.clone()
            },
        ),
        ("default+kkt0.02", kkt(0.02)),
        ("default+kkt0.05", kkt(0.05)),
        ("default+kkt0.1", kkt(0.1)),
        (
            "default-gauss-newton",
            SolverParams {
                second_order: boxfddp::SecondOrderTerms::Off,
                ..default.clone()
            },
        ),
    ]
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(model) = args.first() else {
        bail!("usage: solver_settings MODEL [METHODS] [SETTINGS] [THREADS]");
    };
    let methods: Vec<Method> = args
        .get(1)
        .map_or("moe", String::as_str)
        .split(',')
        .map(str::parse)
        .collect::<Result<_, _>>()?;
    let wanted: Option<Vec<&str>> = args.get(2).map(|s| s.split(',').collect());
    let threads: usize = args.get(3).map_or(Ok(2), |s| s.parse())?;
    let model = WarmStartModel::load(std::path::Path::new(model), None)?;
    // The families of `cargo xtask warmstart` and `--system cartpole`.
    let family = if model.family == "paper-cartpole" {
        Family::new(CartpoleFamily::random_starts())
    } else {
        Family::new(QuadrotorMazeFamily::default())
    };
    let starts = test_starts(&*family, 500, 0);
    let mut reference: Option<Vec<Vec<f64>>> = None;
    let mut out = serde_json::Map::new();
    for (name, solver) in settings() {
        if name != "crocoddyl" && wanted.as_ref().is_some_and(|w| !w.contains(&name)) {
            continue;
        }
        let opts = EvaluationOptions {
            methods: methods.clone(),
            threads,
            record_traces: false,
            solver,
            ..EvaluationOptions::default()
        };
        let eval = evaluate(&*family, &model, &starts, &opts, &NoProgress)?;
        let costs: Vec<Vec<f64>> = (0..methods.len())
            .map(|j| eval.runs_of(j).map(|r| r.cost).collect())
            .collect();
        let reference = reference.get_or_insert_with(|| costs.clone());
        let mut entry = serde_json::Map::new();
        for (j, (m, s)) in eval.methods.iter().zip(&eval.summaries).enumerate() {
            // Final costs against the Crocoddyl setting's from the same guess (both successful).
            let mut rel: Vec<f64> = eval
                .runs_of(j)
                .zip(&reference[j])
                .filter(|(r, c)| r.success && c.is_finite())
                .map(|(r, c)| (r.cost - c) / c)
                .collect();
            rel.sort_by(f64::total_cmp);
            let above = rel.iter().filter(|&&v| v > 1e-3).count();
            let below = rel.iter().filter(|&&v| v < -1e-3).count();
            let worst = rel.last().copied().unwrap_or(f64::NAN);
            // The starts above the band, with both costs.
            let above_starts: Vec<(usize, f64, f64)> = eval
                .runs_of(j)
                .zip(&reference[j])
                .enumerate()
                .filter(|(_, (r, c))| r.success && c.is_finite() && (r.cost - **c) / **c > 1e-3)
                .map(|(i, (r, c))| (i, r.cost, *c))
                .collect();
            println!(
                "{name:>18} {m:>10}: success {:5.1}%, iterations {:6.2} (median {:3}), at the limit {:3}, {:.4} s mean, cost vs crocoddyl: {above} above +0.1%, {below} below -0.1%, worst {worst:+.2e}, median {:+.1e}",
                100.0 * s.success_rate,
                s.iterations_mean,
                s.iterations_median,
                s.at_iteration_limit,
                s.seconds_mean,
                rel.get(rel.len() / 2).copied().unwrap_or(f64::NAN),
            );
            entry.insert(
                m.to_string(),
                serde_json::json!({
                    "summary": s,
                    "cost_vs_crocoddyl": {"above_0.1pct": above, "below_0.1pct": below, "worst": worst, "above_starts": above_starts, "relative": rel},
                }),
            );
        }
        out.insert(name.to_owned(), serde_json::Value::Object(entry));
    }
    std::fs::write(
        "solver_settings.json",
        serde_json::to_string_pretty(&serde_json::Value::Object(out))?,
    )?;
    Ok(())
}
