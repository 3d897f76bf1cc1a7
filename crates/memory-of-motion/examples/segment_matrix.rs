//! Writes the segment distance matrix of a dataset's trajectories as a Ripser lower-distance file: the
//! real-data inputs (`quad_N`) of ripser-rs's side-by-side benchmark (`crates/ripser-rs/BENCHMARKS.md`).
//!
//! ```sh
//! cargo xtask quadrotor    # results/quadrotor/maze.momd
//! cargo run --release -p memory-of-motion --example segment_matrix -- \
//!     results/quadrotor/maze.momd 40 /tmp/rbench/quad_1000.ldm [DIMS=0,1,2] [KNOT_STRIDE=2]
//! ```
//! Takes every `s`-th trajectory (`s = max(1, n / N)`, the first `N` of them), the given state dimensions and
//! every `KNOT_STRIDE`-th knot (and the last), and computes `traj_distance::segment_distance_matrix::<f32>`
//! with the default post-processing (consecutive segments at 0; starts and ends joined where they coincide),
//! single thread. Each condensed row is printed with Rust's shortest round-trip formatting.
#![allow(clippy::print_stderr)]

use std::io::Write;

use anyhow::{Context, Result, bail};
use memory_of_motion::dataset_file;
use traj_distance::{DistanceOptions, Preprocess, Trajectories, segment_distance_matrix};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(input), Some(want), Some(out)) = (args.first(), args.get(1), args.get(2)) else {
        bail!("usage: segment_matrix DATASET N_TRAJECTORIES OUT.ldm [DIMS] [KNOT_STRIDE]");
    };
    let want: usize = want.parse().context("N_TRAJECTORIES: a positive integer")?;
    let dims: Vec<usize> = args
        .get(3)
        .map_or("0,1,2", String::as_str)
        .split(',')
        .map(|d| d.trim().parse::<usize>())
        .collect::<Result<_, _>>()
        .context("DIMS: comma-separated state indices")?;
    let knot_stride: usize = args
        .get(4)
        .map_or("2", String::as_str)
        .parse()
        .context("KNOT_STRIDE: a positive integer")?;
    if want == 0 || knot_stride == 0 {
        bail!("N_TRAJECTORIES and KNOT_STRIDE must be at least 1");
    }
    let ds = dataset_file::load(std::path::Path::new(input))?;
    let (n, knots, nx) = (ds.len(), ds.knots(), ds.nx);
    let stride = (n / want).max(1);
    let picked: Vec<usize> = (0..n).step_by(stride).take(want).collect();
    let mut states = Vec::with_capacity(picked.len() * knots * nx);
    for &i in &picked {
        states.extend_from_slice(ds.states_of(i));
    }
    let traj = Trajectories::new(&states, picked.len(), knots, nx)?;
    let lines = Preprocess::new()
        .dims(dims)
        .knot_stride(knot_stride)
        .apply(&traj)?;
    let opts = DistanceOptions {
        n_threads: 1,
        ..DistanceOptions::default()
    };
    let seg = segment_distance_matrix::<f32>(&lines, &opts)?;
    let file = std::fs::File::create(out).with_context(|| format!("creating {out}"))?;
    let mut w = std::io::BufWriter::new(file);
    let mut line = String::new();
    for i in 0..seg.n() {
        line.clear();
        for (j, v) in seg.row(i).iter().enumerate() {
            if j > 0 {
                line.push(',');
            }
            line.push_str(&v.to_string());
        }
        writeln!(w, "{line}")?;
    }
    w.flush()?;
    let zeros = seg.as_slice().iter().filter(|&&v| v == 0.0).count();
    eprintln!(
        "{} trajectories (every {stride}-th), {} segments, {zeros} zero entries -> {out}",
        picked.len(),
        seg.n()
    );
    Ok(())
}
