//! Which part of the authors' formulation of the maze makes cold starts fail: each part switched back to
//! the project's exact one in turn, measured on dataset generation (RRT-Connect guesses, the dataset's
//! acceptance rule) and on cold starts from the authors' evaluation box (success: final cost < 100).
//!
//! ```sh
//! cargo run --release -p memory-of-motion --example authors_ablation -- [STARTS] [TESTS] [SEED]
//! ```
//! Defaults: 300 generation starts, 300 cold starts, seed 0. Prints one row per configuration (the same
//! starts and guesses in every row) with the failures split by cause: a knot in collision, the goal
//! missed, a thrust above 5.1 N (generation), or a collision-free final cost >= 100 (cold starts).
#![allow(clippy::print_stdout)]

use std::sync::Arc;

use anyhow::Result;
use boxfddp::{DdpSolver, DdpVariant, SolverParams};
use dynamics::{AttitudeConvention, CollisionJacobian, Maze, MazeTask};
use memory_of_motion::ProblemFamily;
use memory_of_motion::families::{QuadrotorMazeFamily, authors_solver_params};
use ocp_core::{NoObserver, Solution, Solver};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

struct Config {
    name: &'static str,
    attitude: AttitudeConvention,
    jacobian: CollisionJacobian,
    exotica_fu: bool,
    solver: SolverParams,
}

#[derive(Default)]
struct Tally {
    ok: usize,
    collision: usize,
    goal: usize,
    thrust: usize,
    cost: usize,
    iterations: usize,
}

fn classify(
    family: &QuadrotorMazeFamily,
    problem: &ocp_core::Problem,
    s: &Solution,
    strict: bool,
    t: &mut Tally,
) {
    t.iterations += s.iterations;
    let xs = &s.trajectory.xs;
    let ok = if strict {
        family.accept(problem, s)
    } else {
        s.cost < 100.0
    };
    let g = &family.task.quadrotor.goal;
    let reached = xs.last().is_some_and(|x| {
        ((x[0] - g[0]).powi(2) + (x[1] - g[1]).powi(2) + (x[2] - g[2]).powi(2)).sqrt()
            <= family.goal_tolerance
    });
    if ok {
        t.ok += 1;
    } else if family.trajectory_collides(xs) {
        t.collision += 1;
    } else if !reached {
        t.goal += 1;
    } else if s
        .trajectory
        .us
        .iter()
        .any(|u| u.iter().any(|&v| v > family.max_thrust))
    {
        t.thrust += 1;
    } else {
        t.cost += 1;
    }
}

fn main() -> Result<()> {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .map(|a| a.parse())
        .collect::<Result<_, _>>()?;
    let n_gen = args.first().copied().unwrap_or(300);
    let n_cold = args.get(1).copied().unwrap_or(300);
    let seed = args.get(2).copied().unwrap_or(0) as u64;
    let authors = MazeTask::authors();
    let croc = SolverParams::crocoddyl(DdpVariant::BoxFddp);
    let exo = authors_solver_params();
    let configs = [
        Config {
            name: "exact (the project's maze, Crocoddyl's settings)",
            attitude: AttitudeConvention::Zxy,
            jacobian: CollisionJacobian::Exact,
            exotica_fu: false,
            solver: croc.clone(),
        },
        Config {
            name: "authors (every part)",
            attitude: AttitudeConvention::Zyx,
            jacobian: authors.collision_jacobian,
            exotica_fu: true,
            solver: exo.clone(),
        },
        Config {
            name: "authors, exact collision Jacobian",
            attitude: AttitudeConvention::Zyx,
            jacobian: CollisionJacobian::Exact,
            exotica_fu: true,
            solver: exo.clone(),
        },
        Config {
            name: "authors, coded scale but the true normal inside",
            attitude: AttitudeConvention::Zyx,
            jacobian: CollisionJacobian::ExoticaScale,
            exotica_fu: true,
            solver: exo.clone(),
        },
        Config {
            name: "authors, exact control Jacobian",
            attitude: AttitudeConvention::Zyx,
            jacobian: CollisionJacobian::Exotica,
            exotica_fu: false,
            solver: exo.clone(),
        },
        Config {
            name: "authors, the dynamics' attitude convention",
            attitude: AttitudeConvention::Zxy,
            jacobian: CollisionJacobian::Exotica,
            exotica_fu: true,
            solver: exo.clone(),
        },
        Config {
            name: "authors, Crocoddyl's solver settings",
            attitude: AttitudeConvention::Zyx,
            jacobian: CollisionJacobian::Exotica,
            exotica_fu: true,
            solver: croc.clone(),
        },
        Config {
            name: "exact derivatives, EXOTica's solver settings",
            attitude: AttitudeConvention::Zxy,
            jacobian: CollisionJacobian::Exact,
            exotica_fu: false,
            solver: exo,
        },
    ];
    let base = QuadrotorMazeFamily::default();
    let tests_family = QuadrotorMazeFamily {
        start_lower: [-2.75; 3],
        start_upper: [-0.75; 3],
        ..QuadrotorMazeFamily::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let gen_starts: Vec<Vec<f64>> = (0..n_gen).map(|_| base.sample_start(&mut rng)).collect();
    let cold_starts: Vec<Vec<f64>> = (0..n_cold)
        .map(|_| tests_family.sample_start(&mut rng))
        .collect();
    println!(
        "{n_gen} generation starts (RRT-Connect guesses; kept: the dataset's rule), {n_cold} cold starts from (-1.75)^3 + U(-1, 1)^3 (success: cost < 100), seed {seed}"
    );
    println!(
        "{:<52} | {:>22} | {:>22}",
        "configuration", "generation kept", "cold-start success"
    );
    for c in &configs {
        let family = QuadrotorMazeFamily {
            maze: Arc::new(Maze::paper().with_attitude(c.attitude)),
            task: MazeTask {
                collision_jacobian: c.jacobian,
                exotica_control_jacobian: c.exotica_fu,
                ..MazeTask::default()
            },
            ..QuadrotorMazeFamily::default()
        };
        let mut solver = DdpSolver::new(c.solver.check()?);
        let mut generation = Tally::default();
        for (i, x0) in gen_starts.iter().enumerate() {
            let problem = family.problem(x0)?;
            let mut prng = ChaCha8Rng::seed_from_u64(seed.wrapping_add(1 + i as u64));
            let Ok(guess) = family.plan_guess(&problem, &mut prng) else {
                generation.goal += 1; // no plan: counted as a miss
                continue;
            };
            let s = solver.solve(&problem, &guess, &mut NoObserver)?;
            classify(&family, &problem, &s, true, &mut generation);
        }
        let mut cold = Tally::default();
        for x0 in &cold_starts {
            let problem = family.problem(x0)?;
            let guess = family.cold_guess(&problem)?;
            let s = solver.solve(&problem, &guess, &mut NoObserver)?;
            classify(&family, &problem, &s, false, &mut cold);
        }
        let pct = |k: usize, n: usize| 100.0 * k as f64 / n.max(1) as f64;
        println!(
            "{:<52} | {:5.1} % ({:4.1} it) c{:>3} g{:>3} t{:>3} | {:5.1} % ({:5.1} it) c{:>3} g{:>3} m{:>3}",
            c.name,
            pct(generation.ok, n_gen),
            generation.iterations as f64 / n_gen.max(1) as f64,
            generation.collision,
            generation.goal,
            generation.thrust,
            pct(cold.ok, n_cold),
            cold.iterations as f64 / n_cold.max(1) as f64,
            cold.collision,
            cold.goal,
            cold.cost + cold.thrust,
        );
    }
    println!(
        "(failures: c = a knot in collision, g = goal missed (or no plan), t = thrust above the limit, m = collision-free, goal reached, cost >= 100)"
    );
    Ok(())
}
