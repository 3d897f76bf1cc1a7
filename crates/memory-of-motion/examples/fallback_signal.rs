//! Whether a failing warm-started cart-pole solve can be told early: the gate's top two experts solved from
//! 300 validation starts of `cargo xtask warmstart --system cartpole` (seed 1), with the cost after each of
//! the first 40 iterations.
//!
//! ```sh
//! cargo run --release -p memory-of-motion --example fallback_signal -- results/warmstart/cartpole/model.mom > signal.txt
//! ```
//! One line per start; per expert (top first): `success probability iterations cost0,cost1,...`. Used in
//! `docs/warmstart.md` ("Trying more than the gate's choice") to show that failures converge like successes
//! and that the early cost separates them poorly.
#![allow(clippy::print_stdout)]
use anyhow::Result;
use boxfddp::{DdpSolver, DdpVariant, SolverParams};
use memory_of_motion::families::CartpoleFamily;
use memory_of_motion::{ProblemFamily, WarmStartModel, test_starts};
use ocp_core::{InitialGuess, IterationInfo, Observer, Solver};

struct Costs(Vec<f64>);
impl Observer for Costs {
    fn observe(&mut self, i: &IterationInfo) {
        self.0.push(i.cost);
    }
}

fn main() -> Result<()> {
    let Some(path) = std::env::args().nth(1) else {
        anyhow::bail!("usage: fallback_signal MODEL");
    };
    let model = WarmStartModel::load(std::path::Path::new(&path), None)?;
    let family = CartpoleFamily::random_starts();
    let starts = test_starts(&family, 300, 1);
    let mut solver = DdpSolver::new(SolverParams::new(DdpVariant::BoxFddp).check()?);
    for x0 in &starts {
        let problem = family.problem(x0)?;
        let ranked = model.predict_ranked(x0, 2)?;
        let mut line = String::new();
        for g in ranked {
            let guess = InitialGuess::from_states_controls(&problem, g.xs, g.us, false)?;
            let mut c = Costs(Vec::new());
            let s = solver.solve(&problem, &guess, &mut c)?;
            let ok = family.success(&problem, &s);
            let costs: Vec<String> = c.0.iter().take(40).map(|v| format!("{v:.4}")).collect();
            line += &format!(
                "{} {:.3} {} {} ",
                u8::from(ok),
                g.probability,
                s.iterations,
                costs.join(",")
            );
        }
        println!("{}", line.trim_end());
    }
    Ok(())
}
