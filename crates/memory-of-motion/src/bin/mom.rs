//! `mom`: the memory-of-motion command line.
//!
//! `mom solve --problem paper-cartpole --x0 0.1,0.2,0,0 --json` solves one problem and prints the result.
//! Errors go to standard error with exit code 2; a solve that does not converge is a result
//! (`"converged": false` with its `reason`), not an error.

#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::path::PathBuf;
use std::process::ExitCode;

use boxfddp::Variant;
use clap::{Parser, Subcommand, ValueEnum};
use memory_of_motion::scenarios::CartpoleScenario;
use memory_of_motion::{
    GenerationParams, GuessFile, MomError, ProblemKind, Progress, SolveRequest, dataset_file,
    generate, solve,
};
use ocp_core::{NoObserver, ObserverMode, VerbosePrinter};

#[derive(Parser)]
#[command(
    name = "mom",
    version,
    about = "Memory of motion: solve, cluster and warm-start optimal control problems"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Solve one optimal control problem from a start state.
    Solve(SolveArgs),
    /// Generate a dataset (a memory of motion) by solving many problems of one family.
    Generate(GenerateArgs),
}

#[derive(Clone, Copy, ValueEnum)]
enum FamilyArg {
    /// The paper's cart-pole swing-up.
    Cartpole,
}

#[derive(clap::Args)]
struct GenerateArgs {
    /// The problem family.
    #[arg(value_enum)]
    family: FamilyArg,
    /// Start from x0 = 0 with initial controls in +-5 N (the two-mode set) instead of random starts.
    #[arg(long)]
    zero_start: bool,
    /// Half-widths of the start box, comma-separated (cart-pole default: 1,pi,1,pi/2).
    #[arg(long = "start-box", allow_hyphen_values = true)]
    start_box: Option<String>,
    /// Number of start states.
    #[arg(long, default_value_t = 100)]
    starts: usize,
    /// Accepted solutions per start.
    #[arg(long, default_value_t = 10)]
    per_start: usize,
    /// Attempts per start before giving up.
    #[arg(long, default_value_t = 100)]
    max_attempts: usize,
    /// Solver iteration limit.
    #[arg(long, default_value_t = 1000)]
    max_iter: usize,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Worker threads.
    #[arg(long, default_value_t = default_threads())]
    threads: usize,
    /// Output dataset file.
    #[arg(long)]
    out: PathBuf,
    /// Also export `states.npy`, `controls.npy` and `x0s.npy` into this folder.
    #[arg(long)]
    npy: Option<PathBuf>,
}

fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// A progress bar on standard error; indicatif hides it when standard error is not a terminal.
struct Bar(indicatif::ProgressBar);

impl Progress for Bar {
    fn advance(&self, done: usize, total: usize) {
        self.0.set_length(total as u64);
        self.0.set_position(done as u64);
    }
}

fn run_generate(args: &GenerateArgs) -> Result<(), MomError> {
    let FamilyArg::Cartpole = args.family;
    let mut scenario = if args.zero_start {
        CartpoleScenario::zero_start()
    } else {
        CartpoleScenario::random_starts()
    };
    if let Some(b) = &args.start_box {
        let v = parse_list("--start-box", b)?;
        scenario.start_box = v.try_into().map_err(|v: Vec<f64>| {
            MomError::InvalidInput(format!("--start-box needs 4 values, got {}", v.len()))
        })?;
    }
    scenario.check()?;
    let params = GenerationParams {
        n_starts: args.starts,
        solutions_per_start: args.per_start,
        max_attempts_per_start: args.max_attempts,
        max_iter: args.max_iter,
        seed: args.seed,
        threads: args.threads,
    };
    let bar = indicatif::ProgressBar::new(params.n_starts as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} starts ({eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message("solving");
    let t = std::time::Instant::now();
    let ds = generate(&scenario, &params, &Bar(bar.clone()))?;
    bar.finish_and_clear();
    dataset_file::save(&args.out, &ds)?;
    if let Some(dir) = &args.npy {
        ds.export_npy(dir)?;
    }
    eprintln!(
        "{} solutions from {} starts ({} attempts, acceptance {:.1}%) in {:.1} s -> {}",
        ds.len(),
        ds.n_starts,
        ds.n_attempts,
        100.0 * ds.acceptance_rate(),
        t.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}

#[derive(Clone, Copy, ValueEnum)]
enum ProblemArg {
    PaperCartpole,
    PaperQuadrotor,
    CrocoddylCartpole,
}

#[derive(Clone, Copy, ValueEnum)]
enum SolverArg {
    Boxfddp,
    Boxddp,
    Fddp,
    Ddp,
}

#[derive(clap::Args)]
struct SolveArgs {
    /// The problem.
    #[arg(long, value_enum)]
    problem: ProblemArg,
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
    /// Print every iteration to standard error.
    #[arg(long)]
    verbose: bool,
    /// Print the result as one JSON object.
    #[arg(long)]
    json: bool,
}

fn parse_list(what: &str, s: &str) -> Result<Vec<f64>, MomError> {
    s.split(',')
        .enumerate()
        .map(|(i, tok)| {
            let tok = tok.trim();
            tok.parse::<f64>().map_err(|_| {
                MomError::InvalidInput(format!("{what} entry {i} `{tok}` is not a number"))
            })
        })
        .collect()
}

fn run_solve(args: &SolveArgs) -> Result<(), MomError> {
    let problem = match args.problem {
        ProblemArg::PaperCartpole => ProblemKind::PaperCartpole,
        ProblemArg::PaperQuadrotor => ProblemKind::PaperQuadrotor,
        ProblemArg::CrocoddylCartpole => ProblemKind::CrocoddylCartpole,
    };
    let variant = match args.solver {
        SolverArg::Boxfddp => Variant::BoxFddp,
        SolverArg::Boxddp => Variant::BoxDdp,
        SolverArg::Fddp => Variant::Fddp,
        SolverArg::Ddp => Variant::Ddp,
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
        println!("{text}");
    } else {
        println!(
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
        );
        if let Some(x) = report.xs.last() {
            println!("final state: {x:?}");
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Solve(args) => run_solve(args),
        Command::Generate(args) => run_generate(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("mom: error: {e}");
            ExitCode::from(2)
        }
    }
}
