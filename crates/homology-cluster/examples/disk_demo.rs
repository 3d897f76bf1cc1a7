//! Clusters 2-D paths that pass above or below a disk and writes the report and plots.
//!
//! `cargo run --release -p homology-cluster --example disk_demo -- OUT_DIR` (default `target/disk_demo`).

#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::f64::consts::PI;
use std::path::PathBuf;

use homology_cluster::{
    ClusterOptions, cluster_trajectories, plot_barcode, plot_persistence_diagram, plot_trajectories,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use traj_distance::Trajectories;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out: PathBuf = std::env::args()
        .nth(1)
        .map_or_else(|| PathBuf::from("target/disk_demo"), PathBuf::from);
    std::fs::create_dir_all(&out)?;
    let (n, t) = (20, 15);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut data = Vec::new();
    for _ in 0..n {
        let side = if rng.random_range(0..2) == 0 {
            1.0
        } else {
            -1.0
        };
        let h = rng.random_range(0.6..0.8);
        for k in 0..t {
            let u = k as f64 / (t - 1) as f64;
            let e = if k > 0 && k + 1 < t { 0.02 } else { 0.0 };
            data.extend([
                -1.0 + 2.0 * u + rng.random_range(-1.0..1.0) * e,
                side * h * (PI * u).sin() + rng.random_range(-1.0..1.0) * e,
            ]);
        }
    }
    let traj = Trajectories::new(&data, n, t, 2)?;
    let report = cluster_trajectories(&traj, &ClusterOptions::default())?;
    println!(
        "num_clusters {} labels {:?} separating distance {:?}",
        report.num_clusters, report.labels, report.separating_distance
    );
    let cut = Some(report.half_life.cut_lifetime);
    for ext in ["svg", "png"] {
        plot_persistence_diagram(
            &out.join(format!("diagram.{ext}")),
            &report.h0,
            &report.h1,
            cut,
            "disk: persistence",
        )?;
        plot_barcode(
            &out.join(format!("barcode.{ext}")),
            &report.h0,
            &report.h1,
            "disk: barcode",
        )?;
        plot_trajectories(
            &out.join(format!("trajectories.{ext}")),
            &traj,
            &report.labels,
            (0, 1),
            "disk: clusters",
        )?;
    }
    println!("plots in {}", out.display());
    Ok(())
}
