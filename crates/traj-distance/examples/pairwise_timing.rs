//! One-shot timing of the pairwise trajectory distance matrix on synthetic quadrotor-shaped data.
//!
//! `cargo run --release -p traj-distance --example pairwise_timing -- [N] [THREADS]` (defaults 8454, 2).

#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::time::Instant;

use traj_distance::{DistanceOptions, Polylines, Trajectories, pairwise_trajectory_distances};

#[path = "../benches/synthetic.rs"]
mod synthetic;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map(|a| a.parse()).transpose()?.unwrap_or(8454);
    let threads: usize = args.next().map(|a| a.parse()).transpose()?.unwrap_or(2);
    let data = synthetic::quadrotor_like(n, 25, 3);
    let t = Trajectories::new(&data, n, 25, 3)?;
    let p = Polylines::from_trajectories(&t);
    let opts = DistanceOptions {
        n_threads: threads,
        ..DistanceOptions::default()
    };
    let start = Instant::now();
    let d = pairwise_trajectory_distances(&p, &opts)?;
    let secs = start.elapsed().as_secs_f64();
    let pairs = n * (n - 1) / 2;
    let checksum: f64 = d.as_slice().iter().sum();
    println!(
        "pairwise N={n} T=25 M=3 threads={threads}: {secs:.2} s ({:.1} M pairs/s), checksum {checksum:.6e}",
        pairs as f64 / secs / 1e6
    );
    Ok(())
}
