//! `mom generate`: datasets of solutions, with a progress bar.

use std::path::PathBuf;

use memory_of_motion::families::CartpoleFamily;
use memory_of_motion::{
    Family, GenerationParams, MomError, ProblemFamily, Registry, dataset_file, generate,
};

use crate::{Bar, parse_list};

#[derive(clap::Args)]
pub struct GenerateArgs {
    /// The problem family: paper-cartpole (alias cartpole), quadrotor-maze, paper-quadrotor,
    /// crocoddyl-cartpole.
    #[arg(value_parser = crate::parse_family)]
    family: Family,
    /// The family's settings as JSON (the `family_settings` a dataset records); default: the family's.
    #[arg(long)]
    settings: Option<String>,
    /// Start from x0 = 0 with initial controls in +-5 N (the two-mode set) instead of random starts
    /// (families with a start box and random initial controls: the cart-pole).
    #[arg(long, conflicts_with = "settings")]
    zero_start: bool,
    /// Half-widths of the start box, comma-separated (cart-pole default: 1,pi,1,pi/2).
    #[arg(
        long = "start-box",
        allow_hyphen_values = true,
        conflicts_with = "settings"
    )]
    start_box: Option<String>,
    /// Number of start states.
    #[arg(long, default_value_t = 100)]
    starts: usize,
    /// Accepted solutions per start (default: the family's; 10 for the cart-pole, 1 for the maze).
    #[arg(long)]
    per_start: Option<usize>,
    /// Attempts per start before giving up (default: the family's; 100 for the cart-pole, 1 for the maze).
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

/// The family with the settings the options ask for. `--zero-start` and `--start-box` edit the cart-pole's
/// settings; the registry's builder refuses them for a family without those settings.
fn family(args: &GenerateArgs) -> Result<Family, MomError> {
    let name = args.family.to_string();
    let registry = Registry::builtin();
    if let Some(s) = &args.settings {
        return registry.build(&name, s);
    }
    if !args.zero_start && args.start_box.is_none() {
        return Ok(args.family.clone());
    }
    let base = if args.zero_start {
        CartpoleFamily::zero_start()
    } else {
        CartpoleFamily::random_starts()
    };
    let mut settings: serde_json::Value = serde_json::from_str(&base.settings()?)
        .map_err(|e| MomError::InvalidInput(format!("cannot edit the settings: {e}")))?;
    if let Some(b) = &args.start_box {
        let v = parse_list("--start-box", b)?;
        settings["start_box"] = serde_json::json!(v);
    }
    registry
        .build(&name, &settings.to_string())
        .map_err(|e| match e {
            MomError::BadSettings { family, message } => MomError::BadSettings {
                family,
                message: format!(
                    "--zero-start and --start-box set a start box and random initial controls ({message})"
                ),
            },
            other => other,
        })
}

pub fn run_generate(args: &GenerateArgs) -> Result<(), MomError> {
    let family = family(args)?;
    let defaults = family.generation_params();
    let params = GenerationParams {
        n_starts: args.starts,
        solutions_per_start: args.per_start.unwrap_or(defaults.solutions_per_start),
        max_attempts_per_start: args.max_attempts.unwrap_or(defaults.max_attempts_per_start),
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
    let ds = generate(&*family, &params, &Bar(bar.clone()))?;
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
