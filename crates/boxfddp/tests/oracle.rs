//! Crocoddyl 3.2.1 parity: every case of the oracle files in `tests/data/` (copied from the project's
//! shared oracles; see `tests/data/ALGORITHM.md`) must give Crocoddyl's iteration count and cost.

use boxfddp::{DdpSolver, DdpVariant, SolverParams};
use dynamics::{
    CartpoleTask, QuadrotorTask, crocoddyl_cartpole_problem, paper_cartpole_problem,
    paper_quadrotor_problem,
};
use ocp_core::nalgebra::DVector;
use ocp_core::{InitialGuess, NoObserver, Problem, Recorder, Solver};
use serde_json::Value;

fn load(name: &str) -> Value {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap()
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn controls(v: &Value, nu: usize) -> Vec<DVector<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|u| match u {
            Value::Array(_) => DVector::from_vec(vec_of(u)),
            _ => DVector::from_element(nu, u.as_f64().unwrap()),
        })
        .collect()
}

struct Outcome {
    iterations: usize,
    cost: f64,
    x_t: Vec<f64>,
    converged: bool,
    history: Recorder,
}

fn solve(problem: &Problem, guess: &InitialGuess, variant: DdpVariant) -> Outcome {
    let mut solver = DdpSolver::new(SolverParams::crocoddyl(variant).check().unwrap());
    let mut history = Recorder::default();
    let s = solver.solve(problem, guess, &mut history).unwrap();
    Outcome {
        iterations: s.iterations,
        cost: s.cost,
        x_t: s.trajectory.xs.last().unwrap().as_slice().to_vec(),
        converged: s.converged,
        history,
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// The paper's problems: exact parity (same iterations, cost within 1e-8 relative, x_T within 1e-6) and
/// the per-iteration trace.
fn check_paper_file(file: &str, build: impl Fn(DVector<f64>) -> Problem, cold_u: f64, nu: usize) {
    let oracle = load(file);
    let mut failures = Vec::new();
    for case in oracle["cases"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let x0 = DVector::from_vec(vec_of(&case["x0"]));
        let problem = build(x0.clone());
        let init = &case["init"];
        let guess = if init["is_feasible"].as_bool().unwrap() {
            InitialGuess::from_controls(&problem, controls(&init["us"], nu)).unwrap()
        } else {
            InitialGuess::cold(&problem, &DVector::from_element(nu, cold_u)).unwrap()
        };
        let out = solve(&problem, &guess, DdpVariant::BoxFddp);
        let want_iters = case["n_iterations"].as_u64().unwrap() as usize;
        let want_cost = case["cost"].as_f64().unwrap();
        let want_xt = vec_of(&case["xT"]);
        let xt_err = out
            .x_t
            .iter()
            .zip(&want_xt)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let trace_cost = vec_of(&case["trace"]["cost"]);
        let trace_err = out
            .history
            .history
            .iter()
            .zip(&trace_cost)
            .map(|(h, c)| rel(h.cost, *c))
            .fold(0.0, f64::max);
        let ok = out.converged == case["converged"].as_bool().unwrap()
            && out.iterations == want_iters
            && rel(out.cost, want_cost) < 1e-8
            && xt_err < 1e-6
            && trace_err < 1e-8;
        if !ok {
            failures.push(format!(
                "{id}: iterations {} (want {want_iters}), cost {} (want {want_cost}, rel {:.2e}), xT err {xt_err:.2e}, trace rel {trace_err:.2e}",
                out.iterations,
                out.cost,
                rel(out.cost, want_cost)
            ));
        }
    }
    assert!(failures.is_empty(), "{file}:\n{}", failures.join("\n"));
}

#[test]
fn paper_cartpole_matches_crocoddyl() {
    check_paper_file(
        "paper_cartpole.json",
        |x0| paper_cartpole_problem(x0, &CartpoleTask::default()).unwrap(),
        0.0,
        1,
    );
}

#[test]
fn paper_quadrotor_matches_crocoddyl() {
    check_paper_file(
        "paper_quadrotor.json",
        |x0| paper_quadrotor_problem(x0, &QuadrotorTask::default()).unwrap(),
        1.22625,
        4,
    );
}

/// Crocoddyl's own cart-pole, BoxFDDP and the three other variants.
///
/// Some of these starts are chaotic (ALGORITHM.md: spinning local minima; also the diverging DDP runs):
/// perturbing `x0` by 1e-14 changes which local minimum the solve ends in, so floating-point evaluation
/// order decides the result. We detect them with our own probes (x0 + 1e-14 and x0 - 1e-14): a case is
/// chaotic when the probes disagree with each other or with the unperturbed solve (iterations differ or
/// cost beyond 1e-8 relative). Non-chaotic cases must match exactly (same iterations, cost within 1e-8).
/// For a chaotic case the oracle's outcome must be reproduced, within ALGORITHM.md's chaotic tolerance
/// (cost 1e-5 relative, iterations within 10%), by the unperturbed solve or one of the probes at
/// +-1e-14 or +-1e-13: the oracle is one draw from the outcomes that rounding can produce. A chaotic case
/// that Crocoddyl fails to solve (DDP diverging to costs ~1e27 from an infeasible cold start) must fail
/// here too: rounding decides the divergent rollout's values, not whether it diverges.
#[test]
fn crocoddyl_cartpole_all_variants_match() {
    let oracle = load("crocoddyl_cartpole.json");
    let horizon = oracle["problem"]["params"]["T"].as_u64().unwrap() as usize;
    let cases = oracle["cases"].as_array().unwrap();
    let mut failures = Vec::new();
    let mut n_chaotic = 0;
    let variants = [
        ("boxfddp", DdpVariant::BoxFddp),
        ("fddp", DdpVariant::Fddp),
        ("boxddp", DdpVariant::BoxDdp),
        ("ddp", DdpVariant::Ddp),
    ];
    for (name, variant) in variants {
        for (i, case) in cases.iter().enumerate() {
            let want = if name == "boxfddp" {
                case
            } else {
                &oracle["other_solvers"][name][i]
            };
            let x0 = DVector::from_vec(vec_of(&case["x0"]));
            let run = |eps: f64| {
                let problem = crocoddyl_cartpole_problem(x0.add_scalar(eps), horizon).unwrap();
                let guess = InitialGuess::cold(&problem, &DVector::zeros(1)).unwrap();
                solve(&problem, &guess, variant)
            };
            let want_iters = want["n_iterations"].as_u64().unwrap() as usize;
            let want_cost = want["cost"].as_f64().unwrap();
            let want_converged = want["converged"].as_bool().unwrap();
            let out = run(0.0);
            let probes = [run(1e-14), run(-1e-14)];
            let same = |a: &Outcome, b: &Outcome| {
                a.iterations == b.iterations && rel(a.cost, b.cost) < 1e-8
            };
            let chaotic = probes.iter().any(|p| !same(p, &out));
            let matches = |o: &Outcome, cost_tol: f64, exact_iters: bool| {
                let iter_ok = if exact_iters {
                    o.iterations == want_iters
                } else {
                    (o.iterations as f64 - want_iters as f64).abs() <= 0.1 * want_iters as f64
                };
                o.converged == want_converged && iter_ok && rel(o.cost, want_cost) < cost_tol
            };
            let ok = if chaotic {
                n_chaotic += 1;
                let more = [run(1e-13), run(-1e-13)];
                if want_converged {
                    [&out]
                        .into_iter()
                        .chain(&probes)
                        .chain(&more)
                        .any(|o| matches(o, 1e-5, false))
                } else {
                    [&out]
                        .into_iter()
                        .chain(&probes)
                        .all(|o| !o.converged && o.cost > 1e20)
                }
            } else {
                matches(&out, 1e-8, true)
            };
            if !ok {
                failures.push(format!(
                    "{name} case {i}{}: iterations {} (want {want_iters}), cost {} (want {want_cost}, rel {:.2e})",
                    if chaotic { " (chaotic)" } else { "" },
                    out.iterations,
                    out.cost,
                    rel(out.cost, want_cost)
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "crocoddyl_cartpole.json:\n{}",
        failures.join("\n")
    );
    // Most cases are well conditioned: the exact comparison must carry the bulk of this test.
    assert!(n_chaotic <= 6, "{n_chaotic} of 40 cases look chaotic");
}

#[test]
fn solves_are_repeatable_with_a_reused_workspace() {
    let x0 = DVector::from_row_slice(&[0.3, -2.5, 0.2, 1.2]);
    let problem = paper_cartpole_problem(x0, &CartpoleTask::default()).unwrap();
    let guess = InitialGuess::cold(&problem, &DVector::zeros(1)).unwrap();
    let mut solver = DdpSolver::new(
        SolverParams::crocoddyl(DdpVariant::BoxFddp)
            .check()
            .unwrap(),
    );
    let a = solver.solve(&problem, &guess, &mut NoObserver).unwrap();
    let b = solver.solve(&problem, &guess, &mut NoObserver).unwrap();
    assert_eq!(a, b);
}
