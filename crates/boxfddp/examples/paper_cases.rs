//! Our side of the side-by-side timing against Crocoddyl 3.2.1 (`benches/side_by_side_crocoddyl.sh`).
//!
//! Reads the case lines of the Crocoddyl harness (`../shared/bench/crocoddyl/`, `make_cases.py`) from stdin:
//! `x0[nx] is_feasible(0|1) xsinit(0 = x0 at every knot, 1 = rollout of us) us[T*nu]` (time-major), and
//! prints one JSON line per case, with the fields the harness's `paper_oracles solve` prints for timing:
//! `i`, `iter`, `n_iterations`, `converged`, `cost`, `stop`, and the thread CPU time of the timed solves
//! (`cpu_us_min`, `cpu_us_med`, `wall_us_min`, `cpu_us_all`). Solve 0 is untimed (it also warms the
//! workspace); solves 1..=REPS are timed, each from the same guess with the solver's reused workspace.
//!
//! usage: `paper_cases cartpole|quadrotor|maze MAXITER REPS [crocoddyl|default] < cases.txt > ours.jsonl`
//! (the solver's parameters: Crocoddyl 3.2.1's, the default here, or the project's `SolverParams::new`)
//!
//! `maze` solves the quadrotor's case lines in the paper's maze (`dynamics::quadrotor_maze_problem`, the
//! same dynamics, bounds and goal plus the collision cost): no Crocoddyl counterpart, it measures what the
//! collision cost adds to an iteration.
//!
//! With `MAXITER` fixed to the case's iteration count the solve is identical; the time per iteration is
//! `cpu_us_med / n_iterations`, the same division as for Crocoddyl's output.

#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::io::{BufRead, Write};
use std::time::Instant;

use boxfddp::{DdpSolver, DdpVariant};
use dynamics::{
    CartpoleTask, Maze, MazeTask, QuadrotorTask, paper_cartpole_problem, paper_quadrotor_problem,
    quadrotor_maze_problem,
};
use ocp_core::nalgebra::DVector;
use ocp_core::{InitialGuess, NoObserver, Problem, Solver};

/// Thread CPU time in microseconds (`CLOCK_THREAD_CPUTIME_ID`, as the Crocoddyl harness measures).
fn thread_cpu_us() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    #[allow(unsafe_code)]
    // SAFETY: `ts` is a valid, writable timespec; clock_gettime only writes into it.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    ts.tv_sec as f64 * 1e6 + ts.tv_nsec as f64 * 1e-3
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if !(4..=5).contains(&args.len()) {
        eprintln!(
            "usage: paper_cases cartpole|quadrotor|maze MAXITER REPS [crocoddyl|default] < cases > out.jsonl"
        );
        std::process::exit(2);
    }
    let which = args[1].as_str();
    let max_iter: usize = args[2].parse()?;
    let reps: usize = args[3].parse()?;
    let (nx, nu, horizon) = match which {
        "cartpole" => (4, 1, CartpoleTask::default().horizon),
        "quadrotor" | "maze" => (12, 4, QuadrotorTask::default().horizon),
        _ => return Err(format!("unknown model {which}").into()),
    };
    let maze = std::sync::Arc::new(Maze::paper());
    let build = |x0: DVector<f64>| -> Result<Problem, dynamics::DynamicsError> {
        match which {
            "cartpole" => paper_cartpole_problem(x0, &CartpoleTask::default()),
            "maze" => {
                quadrotor_maze_problem(x0, std::sync::Arc::clone(&maze), &MazeTask::default())
            }
            _ => paper_quadrotor_problem(x0, &QuadrotorTask::default()),
        }
    };
    // Crocoddyl 3.2.1's parameters: the same iterates as Crocoddyl's, so the time per iteration compares.
    let mut params = match args.get(4).map_or("crocoddyl", String::as_str) {
        "crocoddyl" => boxfddp::SolverParams::crocoddyl(DdpVariant::BoxFddp),
        "default" => boxfddp::SolverParams::new(DdpVariant::BoxFddp),
        other => return Err(format!("unknown parameters {other}").into()),
    };
    params.max_iter = max_iter;
    let mut solver = DdpSolver::new(params.clone().check()?);
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    for (i, line) in std::io::stdin().lock().lines().enumerate() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        let v: Vec<f64> = line
            .split_whitespace()
            .map(str::parse)
            .collect::<Result<_, _>>()?;
        if v.len() != nx + 2 + horizon * nu {
            return Err(format!("case line {i}: {} numbers", v.len()).into());
        }
        let x0 = DVector::from_column_slice(&v[..nx]);
        let feasible = v[nx] != 0.0;
        let rollout = v[nx + 1] != 0.0;
        let us: Vec<DVector<f64>> = v[nx + 2..]
            .chunks_exact(nu)
            .map(DVector::from_column_slice)
            .collect();
        let problem = build(x0.clone())?;
        let guess = if rollout {
            let mut g = InitialGuess::from_controls(&problem, us)?;
            g.is_feasible = feasible;
            g
        } else {
            InitialGuess::from_states_controls(&problem, vec![x0; horizon + 1], us, feasible)?
        };
        let mut rec = ocp_core::Recorder::default();
        let first = solver.solve(&problem, &guess, &mut rec)?;
        // Line-search trials (forward passes): an accepted step 2^-k took k + 1, a rejection all of them.
        let n_forward: usize = rec
            .history
            .iter()
            .map(|h| {
                if h.accepted {
                    params
                        .alphas
                        .iter()
                        .position(|&a| a == boxfddp::DdpIteration::of(h).step)
                        .map_or(1, |k| k + 1)
                } else {
                    params.alphas.len()
                }
            })
            .sum();
        let (mut cpus, mut walls) = (Vec::with_capacity(reps), Vec::with_capacity(reps));
        let mut deterministic = true;
        for _ in 0..reps {
            let w0 = Instant::now();
            let c0 = thread_cpu_us();
            let s = solver.solve(&problem, &guess, &mut NoObserver)?;
            let c1 = thread_cpu_us();
            walls.push(w0.elapsed().as_secs_f64() * 1e6);
            cpus.push(c1 - c0);
            deterministic &= s.iterations == first.iterations && s.cost == first.cost;
        }
        cpus.sort_by(f64::total_cmp);
        walls.sort_by(f64::total_cmp);
        let all: Vec<String> = cpus.iter().map(|c| format!("{c:.3}")).collect();
        let (cmin, cmed, wmin) = if cpus.is_empty() {
            (f64::NAN, f64::NAN, f64::NAN)
        } else {
            (cpus[0], cpus[cpus.len() / 2], walls[0])
        };
        writeln!(
            out,
            "{{\"i\":{i},\"iter\":{},\"n_iterations\":{},\"n_forward\":{n_forward},\"converged\":{},\"cost\":{:e},\"stop\":{:e},\
             \"deterministic\":{deterministic},\"cpu_us_min\":{cmin:.3},\"cpu_us_med\":{cmed:.3},\
             \"wall_us_min\":{wmin:.3},\"cpu_us_all\":[{}]}}",
            first.iterations.saturating_sub(1),
            first.iterations,
            first.converged,
            first.cost,
            boxfddp::DdpStats::of(&first).stop,
            all.join(",")
        )?;
        out.flush()?;
    }
    Ok(())
}
