//! `mom generate`: datasets of solutions, with a progress bar.

use std::path::{Path, PathBuf};

use memory_of_motion::families::CartpoleFamily;
use memory_of_motion::{
    CheckpointOptions, Family, GenerationParams, MomError, ProblemFamily, Registry, ShardSpec,
    dataset_file, generate_shard_resumable, merge, shard,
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
    /// Worker threads (at most 4 times the machine's parallelism, and at most 256).
    #[arg(long, default_value_t = default_threads())]
    threads: usize,
    /// Output file: the dataset, or with a shard the shard file (`mom merge` makes the dataset).
    #[arg(long)]
    out: PathBuf,
    /// Also export `states.npy`, `controls.npy` and `x0s.npy` into this folder (not with a shard).
    #[arg(long)]
    npy: Option<PathBuf>,
    /// Solve only shard I of N (0 <= I < N: the contiguous block of starts floor(I n/N)..floor((I+1) n/N))
    /// and write a shard file. Default: inside a SLURM job array (SLURM_ARRAY_TASK_ID and
    /// SLURM_ARRAY_TASK_COUNT set, the array 0-(N-1)), the task's shard; otherwise the whole run, a dataset.
    #[arg(long, value_parser = parse_shard)]
    shard: Option<ShardSpec>,
    /// Checkpoint file of the finished starts (default: the output's path with `.checkpoint` appended).
    /// A checkpoint of the same run found there is resumed; one of another run is refused.
    #[arg(long, conflicts_with = "no_checkpoint")]
    checkpoint: Option<PathBuf>,
    /// Seconds between checkpoints (written only when starts finished since the last).
    #[arg(long, default_value_t = 5.0)]
    checkpoint_every: f64,
    /// Neither write nor resume a checkpoint.
    #[arg(long)]
    no_checkpoint: bool,
}

fn parse_shard(s: &str) -> Result<ShardSpec, MomError> {
    s.parse()
}

/// The checkpoint options of a run writing `out`.
///
/// # Errors
/// [`MomError::InvalidInput`] for a bad interval or a checkpoint at the output's path.
pub fn checkpoint_options(
    out: &Path,
    checkpoint: Option<&Path>,
    every_s: f64,
    disabled: bool,
) -> Result<Option<CheckpointOptions>, MomError> {
    if !(every_s.is_finite() && (0.0..=1e6).contains(&every_s)) {
        return Err(MomError::InvalidInput(format!(
            "--checkpoint-every {every_s}: must be a number of seconds between 0 and 1e6"
        )));
    }
    if disabled {
        return Ok(None);
    }
    let path = checkpoint.map_or_else(
        || {
            let mut p = out.as_os_str().to_owned();
            p.push(".checkpoint");
            PathBuf::from(p)
        },
        Path::to_path_buf,
    );
    if path == out {
        return Err(MomError::InvalidInput(format!(
            "--checkpoint {}: the checkpoint must not be the output file",
            path.display()
        )));
    }
    crate::output::check_output_file(&path)?;
    Ok(Some(CheckpointOptions {
        path,
        every: std::time::Duration::from_secs_f64(every_s),
    }))
}

pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// The most `--threads` accepted: 4 times the machine's parallelism, at most
/// [`memory_of_motion::MAX_THREADS`].
pub fn max_threads() -> usize {
    default_threads()
        .saturating_mul(4)
        .min(memory_of_motion::MAX_THREADS)
}

/// Refuses a `--threads` of 0 or over [`max_threads`].
///
/// # Errors
/// [`MomError::InvalidInput`].
pub fn check_threads(threads: usize) -> Result<(), MomError> {
    let max = max_threads();
    if threads == 0 || threads > max {
        return Err(MomError::InvalidInput(format!(
            "--threads {threads}: must be between 1 and {max} (4 times this machine's {} threads, at \
             most {})",
            default_threads(),
            memory_of_motion::MAX_THREADS
        )));
    }
    Ok(())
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
    check_threads(args.threads)?;
    for (name, v) in [
        ("--starts", params.n_starts),
        ("--per-start", params.solutions_per_start),
        ("--max-attempts", params.max_attempts_per_start),
        ("--max-iter", params.max_iter),
    ] {
        if v == 0 {
            return Err(MomError::InvalidInput(format!(
                "{name} 0: the run would produce no solution (must be at least 1)"
            )));
        }
    }
    let shard_spec = match args.shard {
        Some(s) => Some(s),
        None => ShardSpec::from_slurm_env()?,
    };
    if let (Some(s), Some(_)) = (shard_spec, &args.npy) {
        return Err(MomError::InvalidInput(format!(
            "--npy with shard {s}: a shard has no arrays of its own; give --npy to `mom merge`"
        )));
    }
    // The outputs are checked before the work: a dataset file that cannot be written, or an --npy folder
    // that cannot be made, fails now rather than after the whole run.
    crate::output::check_output_file(&args.out)?;
    let checkpoint = checkpoint_options(
        &args.out,
        args.checkpoint.as_deref(),
        args.checkpoint_every,
        args.no_checkpoint,
    )?;
    let npy = args
        .npy
        .as_deref()
        .map(crate::output::Staging::new)
        .transpose()?;
    let spec = shard_spec.unwrap_or_else(ShardSpec::whole);
    let n_shard = spec.range(params.n_starts).len();
    if let Some(c) = checkpoint.as_ref().filter(|c| c.path.exists()) {
        crate::note(format_args!("resuming from {}", c.path.display()));
    }
    let bar = indicatif::ProgressBar::new(n_shard as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} starts ({eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message("solving");
    let t = std::time::Instant::now();
    let part = generate_shard_resumable(
        &*family,
        &params,
        spec,
        &Bar(bar.clone()),
        checkpoint.as_ref(),
    )?;
    bar.finish_and_clear();
    let remove_checkpoint = || {
        checkpoint
            .as_ref()
            .map_or(Ok(()), |c| shard::remove_checkpoint(&c.path))
    };
    if let Some(s) = shard_spec {
        let range = part.range();
        shard::save_shard(&args.out, &part)?;
        remove_checkpoint()?;
        crate::note(format_args!(
            "shard {s}: starts {}..{} of {}, {} solutions ({} attempts) in {:.1} s -> {}",
            range.start,
            range.end,
            params.n_starts,
            part.n_solutions(),
            part.n_attempts(),
            t.elapsed().as_secs_f64(),
            args.out.display()
        ));
        return Ok(());
    }
    let ds = merge(vec![(args.out.clone(), part)])?;
    if ds.is_empty() {
        remove_checkpoint()?;
        return Err(MomError::InvalidInput(format!(
            "no solution accepted: {} attempts from {} starts, none accepted by the `{}` family's rule \
             (raise --max-iter or --max-attempts); {} not written",
            ds.n_attempts,
            ds.n_starts,
            ds.family,
            args.out.display()
        )));
    }
    // The .npy arrays go to a hidden folder first, then the dataset (atomically), then the arrays are
    // moved into place: a failure leaves neither a dataset without its arrays nor arrays without it.
    if let Some(mut stage) = npy {
        let tmp = stage.path("states.npy");
        let dir = tmp.parent().unwrap_or(Path::new(".")).to_path_buf();
        stage.path("controls.npy");
        stage.path("x0s.npy");
        stage.run(|| ds.export_npy(&dir))?;
        dataset_file::save(&args.out, &ds)?;
        stage.commit()?;
    } else {
        dataset_file::save(&args.out, &ds)?;
    }
    remove_checkpoint()?;
    crate::note(format_args!(
        "{} solutions from {} starts ({} attempts, acceptance {:.1}%) in {:.1} s -> {}",
        ds.len(),
        ds.n_starts,
        ds.n_attempts,
        100.0 * ds.acceptance_rate(),
        t.elapsed().as_secs_f64(),
        args.out.display()
    ));
    Ok(())
}
