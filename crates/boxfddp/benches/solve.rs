//! Time per solve and per iteration of BoxFDDP on the oracle cases (single thread).
//!
//! `cargo bench -p boxfddp` prints, per problem, the median time of solving *all* its oracle cases once;
//! the total iteration count is printed first, so time per iteration = time / iterations. Per-case solve
//! times are benchmarked too (`paper_cartpole/case/...`).

#![allow(missing_docs, clippy::print_stdout)]

use boxfddp::{DdpSolver, DdpVariant, SolverParams};
use criterion::{Criterion, criterion_group, criterion_main};
use dynamics::{CartpoleTask, QuadrotorTask, paper_cartpole_problem, paper_quadrotor_problem};
use ocp_core::nalgebra::DVector;
use ocp_core::{InitialGuess, NoObserver, Problem, Solver};
use serde_json::Value;

fn cases(
    file: &str,
    build: &dyn Fn(DVector<f64>) -> Problem,
    cold_u: f64,
    nu: usize,
) -> Vec<(String, Problem, InitialGuess)> {
    let path = format!("{}/tests/data/{file}", env!("CARGO_MANIFEST_DIR"));
    let v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let nums = |v: &Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    v["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let problem = build(DVector::from_vec(nums(&c["x0"])));
            let init = &c["init"];
            let guess = if init["is_feasible"].as_bool().unwrap() {
                let us = init["us"].as_array().unwrap().iter().map(|u| match u {
                    Value::Array(_) => DVector::from_vec(nums(u)),
                    _ => DVector::from_element(nu, u.as_f64().unwrap()),
                });
                InitialGuess::from_controls(&problem, us.collect()).unwrap()
            } else {
                InitialGuess::cold(&problem, &DVector::from_element(nu, cold_u)).unwrap()
            };
            (c["id"].as_str().unwrap().to_string(), problem, guess)
        })
        .collect()
}

fn bench_problem(c: &mut Criterion, name: &str, cases: &[(String, Problem, InitialGuess)]) {
    // Crocoddyl's parameters: the iterations of the oracle files (Crocoddyl's), so time per iteration compares.
    let mut solver = DdpSolver::new(
        SolverParams::crocoddyl(DdpVariant::BoxFddp)
            .check()
            .unwrap(),
    );
    let iterations: usize = cases
        .iter()
        .map(|(_, p, g)| solver.solve(p, g, &mut NoObserver).unwrap().iterations)
        .sum();
    println!(
        "{name}: {} cases, {iterations} iterations in total",
        cases.len()
    );
    c.bench_function(&format!("{name}/all_cases"), |b| {
        b.iter(|| {
            for (_, p, g) in cases {
                std::hint::black_box(solver.solve(p, g, &mut NoObserver).unwrap());
            }
        });
    });
    for (id, p, g) in cases.iter().take(3) {
        c.bench_function(&format!("{name}/case/{id}"), |b| {
            b.iter(|| std::hint::black_box(solver.solve(p, g, &mut NoObserver).unwrap()));
        });
    }
}

fn benches(c: &mut Criterion) {
    let cartpole = cases(
        "paper_cartpole.json",
        &|x0| paper_cartpole_problem(x0, &CartpoleTask::default()).unwrap(),
        0.0,
        1,
    );
    bench_problem(c, "paper_cartpole", &cartpole);
    let quad = cases(
        "paper_quadrotor.json",
        &|x0| paper_quadrotor_problem(x0, &QuadrotorTask::default()).unwrap(),
        1.22625,
        4,
    );
    bench_problem(c, "paper_quadrotor", &quad);
}

criterion_group! {
    name = solve;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(4));
    targets = benches
}
criterion_main!(solve);
