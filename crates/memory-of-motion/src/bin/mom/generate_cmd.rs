//! `mom generate`: datasets of solutions, with a progress bar.

use std::path::PathBuf;

use clap::ValueEnum;
use memory_of_motion::scenarios::{CartpoleScenario, QuadrotorMazeScenario};
use memory_of_motion::{GenerationParams, MomError, Progress, Scenario, dataset_file, generate};

use crate::parse_list;

#[derive(Clone, Copy, ValueEnum)]
pub enum FamilyArg {
    /// The paper's cart-pole swing-up.
    Cartpole,
    /// The paper's quadrotor maze (RRT-Connect initial guesses).
    QuadrotorMaze,
}

#[derive(clap::Args)]
pub struct GenerateArgs {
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
    /// Accepted solutions per start (default: 10 for the cart-pole, 1 for the maze).
    #[arg(long)]
    per_start: Option<usize>,
    /// Attempts per start before giving up (default: 100 for the cart-pole, 1 for the maze).
    #[arg(long)]
    max_attempts: Option<usize>,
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

pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// A progress bar on standard error; indicatif hides it when standard error is not a terminal.
pub struct Bar(indicatif::ProgressBar);

impl Progress for Bar {
    fn advance(&self, done: usize, total: usize) {
        self.0.set_length(total as u64);
        self.0.set_position(done as u64);
    }
}

pub fn run_generate(args: &GenerateArgs) -> Result<(), MomError> {
    let cartpole;
    let maze;
    let (scenario, per_start, max_attempts): (&dyn Scenario, usize, usize) = match args.family {
        FamilyArg::Cartpole => {
            let mut sc = if args.zero_start {
                CartpoleScenario::zero_start()
            } else {
                CartpoleScenario::random_starts()
            };
            if let Some(b) = &args.start_box {
                let v = parse_list("--start-box", b)?;
                sc.start_box = v.try_into().map_err(|v: Vec<f64>| {
                    MomError::InvalidInput(format!("--start-box needs 4 values, got {}", v.len()))
                })?;
            }
            sc.check()?;
            cartpole = sc;
            (
                &cartpole,
                args.per_start.unwrap_or(10),
                args.max_attempts.unwrap_or(100),
            )
        }
        FamilyArg::QuadrotorMaze => {
            if args.zero_start || args.start_box.is_some() {
                return Err(MomError::InvalidInput(
                    "--zero-start and --start-box apply to the cart-pole only".into(),
                ));
            }
            maze = QuadrotorMazeScenario::default();
            (
                &maze,
                args.per_start.unwrap_or(1),
                args.max_attempts.unwrap_or(1),
            )
        }
    };
    let params = GenerationParams {
        n_starts: args.starts,
        solutions_per_start: per_start,
        max_attempts_per_start: max_attempts,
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
    let ds = generate(scenario, &params, &Bar(bar.clone()))?;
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
