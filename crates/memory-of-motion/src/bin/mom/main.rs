//! `mom`: the memory-of-motion command line.
//!
//! `mom solve --problem paper-cartpole --x0 0.1,0.2,0,0 --json` solves one problem and prints the result.
//! Errors go to standard error with exit code 2; a solve that does not converge is a result
//! (`"converged": false` with its `reason`), not an error.
//!
//! Output never panics: a standard output that cannot be written (a full disk) is an error, exit 2; a
//! closed pipe (`mom solve ... | head -c 10`) ends the program quietly with status 141 (128 + SIGPIPE, what
//! the shell reports for a program killed by the signal); notes on standard error that cannot be written
//! are dropped.

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use memory_of_motion::{Family, MomError};

mod cluster_cmd;
mod generate_cmd;
mod merge_cmd;
mod output;
mod solve_cmd;
mod train_cmd;
mod warmstart_cmd;

use cluster_cmd::{ClusterArgs, run_cluster};
use generate_cmd::{GenerateArgs, run_generate};
use merge_cmd::{MergeArgs, run_merge};
use solve_cmd::{SolveArgs, run_solve};
use train_cmd::{TrainArgs, run_train};
use warmstart_cmd::{WarmstartArgs, run_warmstart};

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
    /// Merge the shard files of a sharded generation run into its dataset.
    Merge(MergeArgs),
    /// Train the warm-start predictors (mixture of experts and baselines) on a dataset and its labels.
    Train(TrainArgs),
    /// Predict an initial guess from a trained model (and optionally solve from it).
    Warmstart(WarmstartArgs),
    /// Cluster trajectories by persistent homology (clusters.json and plots).
    Cluster(ClusterArgs),
}

pub(crate) fn parse_list(what: &str, s: &str) -> Result<Vec<f64>, MomError> {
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

/// A family name of the built-in registry, for clap.
pub(crate) fn parse_family(name: &str) -> Result<Family, MomError> {
    name.parse()
}

/// A progress bar on standard error for `(done, total)` progress; indicatif hides it off a terminal.
pub(crate) struct Bar(pub indicatif::ProgressBar);

impl memory_of_motion::Progress for Bar {
    fn observe(&self, done: usize, total: usize) {
        self.0.set_length(total as u64);
        self.0.set_position(done as u64);
    }
}

/// Exit status after a closed pipe: 128 + SIGPIPE.
const BROKEN_PIPE_STATUS: u8 = 141;

/// Writes one line to standard output (flushed).
///
/// # Errors
/// [`MomError::Io`] naming standard output.
pub(crate) fn out_line(line: impl std::fmt::Display) -> Result<(), MomError> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{line}")
        .and_then(|()| out.flush())
        .map_err(|source| MomError::Io {
            path: "<standard output>".into(),
            source,
        })
}

/// Writes one line to standard error; a standard error that cannot be written is ignored.
pub(crate) fn note(line: impl std::fmt::Display) {
    let mut err = std::io::stderr().lock();
    let _ = writeln!(err, "{line}");
}

fn is_broken_pipe(e: &MomError) -> bool {
    matches!(e, MomError::Io { source, .. } if source.kind() == std::io::ErrorKind::BrokenPipe)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Solve(args) => run_solve(args),
        Command::Generate(args) => run_generate(args),
        Command::Merge(args) => run_merge(args),
        Command::Train(args) => run_train(args),
        Command::Warmstart(args) => run_warmstart(args),
        Command::Cluster(args) => run_cluster(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if is_broken_pipe(&e) => ExitCode::from(BROKEN_PIPE_STATUS),
        Err(e) => {
            note(format_args!("mom: error: {e}"));
            ExitCode::from(2)
        }
    }
}
