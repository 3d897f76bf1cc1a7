//! `cargo xtask <experiment>`: the paper's experiments, each writing `results/<name>/`.
//!
//! Experiments are added here as their issues land; run `cargo xtask help` for the list.

#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::process::ExitCode;

mod quadrotor;
mod warmstart;

/// The experiments this binary knows, with a one-line description each.
const EXPERIMENTS: &[(&str, &str)] = &[
    (
        "quadrotor",
        "the quadrotor maze: dataset, six topological classes, pictures (--full: the paper's 10000 starts)",
    ),
    (
        "warmstart",
        "warm-start benchmark on the maze: mixture of experts vs MLP, KNN, cold start",
    ),
];

fn report(result: anyhow::Result<()>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn main() -> ExitCode {
    if let Err(e) = homology_cluster::register_plot_font() {
        eprintln!("warning: {e}");
    }
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        None | Some("help" | "--help" | "-h") => {
            println!("usage: cargo xtask <experiment> [options]\n\nexperiments:");
            for (name, what) in EXPERIMENTS {
                println!("  {name:<14} {what}");
            }
            ExitCode::SUCCESS
        }
        Some("quadrotor") => report(quadrotor::run(&args[1..])),
        Some("warmstart") => report(warmstart::run(&args[1..])),
        Some(other) => {
            eprintln!("error: unknown experiment `{other}` (try `cargo xtask help`)");
            ExitCode::from(2)
        }
    }
}
