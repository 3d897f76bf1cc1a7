//! Iteration trace of one warm-started maze solve: why did a guess need many iterations?
//!
//! ```sh
//! cargo run --release -p memory-of-motion --example solve_trace -- MODEL X0 [METHOD] [VARIANT]
//! ```
//! `MODEL` is a model file of `mom train` or `cargo xtask warmstart` (`results/warmstart/model.mom`), `X0` a
//! comma-separated 12-D start state, `METHOD` one of cold, mlp, knn, moe (default moe) and `VARIANT` one of
//! box-fddp (default), fddp (bounds ignored), box-ddp. Prints one line per iteration (the first 40, then every
//! 50th) and the result. The solver is the project's default; environment: `GAUSS_NEWTON=1` solves without the
//! dynamics' second-order terms, `COLLISION_WEIGHT=W` replaces the maze's collision weight (0: no obstacles).
#![allow(clippy::print_stdout)]

use anyhow::{Context, Result, bail};
use boxfddp::{DdpSolver, DdpVariant};
use memory_of_motion::families::QuadrotorMazeFamily;
use memory_of_motion::{Method, ProblemFamily, WarmStartModel};
use ocp_core::{InitialGuess, IterationInfo, Observer, Solver};

struct Printer;

impl Observer for Printer {
    fn observe(&mut self, i: &IterationInfo) {
        if i.iter < 40 || i.iter.is_multiple_of(50) {
            let d = boxfddp::DdpIteration::of(i);
            println!(
                "{:4}  cost {:.6}  stop {:.2e}  step {:.4}  accepted {:5}  reg {:.0e}  gap {:.1e}",
                i.iter, i.cost, d.stop, d.step, i.accepted, d.preg, d.ffeas
            );
        }
    }
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(model), Some(x0)) = (args.first(), args.get(1)) else {
        bail!("usage: solve_trace MODEL X0 [cold|mlp|knn|moe] [box-fddp|fddp|box-ddp]");
    };
    let x0: Vec<f64> = x0
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .context("X0: comma-separated numbers")?;
    let method: Method = args.get(2).map_or("moe", String::as_str).parse()?;
    let variant = match args.get(3).map_or("box-fddp", String::as_str) {
        "box-fddp" => DdpVariant::BoxFddp,
        "fddp" => DdpVariant::Fddp,
        "box-ddp" => DdpVariant::BoxDdp,
        v => bail!("unknown variant {v} (box-fddp, fddp, box-ddp)"),
    };
    let model = WarmStartModel::load(std::path::Path::new(model), Some("quadrotor-maze"))?;
    let mut family = QuadrotorMazeFamily::default();
    if let Some(w) = std::env::var("COLLISION_WEIGHT")
        .ok()
        .and_then(|w| w.parse().ok())
    {
        family.task.collision_weight = w;
    }
    let problem = family.problem(&x0)?;
    let (xs, us) = model.predict(method, &x0)?;
    println!("guess cost {:.4}", problem.cost(&xs, &us)?);
    let guess = InitialGuess::from_states_controls(&problem, xs, us, false)?;
    let mut params = boxfddp::SolverParams::new(variant);
    if std::env::var("GAUSS_NEWTON").is_ok_and(|v| v == "1") {
        params.second_order = boxfddp::SecondOrderTerms::Off;
    }
    let s = DdpSolver::new(params.check()?).solve(&problem, &guess, &mut Printer)?;
    println!(
        "{} iterations, cost {:.6}, converged {}",
        s.iterations, s.cost, s.converged
    );
    Ok(())
}
