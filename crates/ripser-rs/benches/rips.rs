//! Criterion benchmarks: random point clouds in R^3 and R^12 (dim 1), sphere and torus samples
//! (dim 2), trajectory segment matrices (dim 1, zeroed consecutive segments, joined starts/ends),
//! with and without edge collapse, 1 and 2 threads.
//!
//! `cargo bench -p ripser-rs` runs the moderate sizes; `RIPSER_BENCH_FULL=1` adds the large ones
//! (R^3/R^12 n = 4000, trajectories of 2500 and 5000 segments), which take minutes.

mod workloads;

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use ripser_rs::{RipsOptions, rips_lower_f32, rips_point_cloud};

fn full() -> bool {
    std::env::var_os("RIPSER_BENCH_FULL").is_some()
}

fn clouds(c: &mut Criterion) {
    let mut g = c.benchmark_group("point_cloud_dim1");
    g.sample_size(10);
    let mut sizes = vec![1000usize, 2000];
    if full() {
        sizes.push(4000);
    }
    for &ambient in &[3usize, 12] {
        for &n in &sizes {
            let pts = workloads::random_cloud(n, ambient, 2);
            for &(threads, collapse) in &[(1usize, false), (2, false), (1, true)] {
                let opts = RipsOptions::new()
                    .max_dim(1)
                    .threads(threads)
                    .collapse(collapse);
                let name = format!(
                    "R{ambient}_n{n}_t{threads}{}",
                    if collapse { "_collapse" } else { "" }
                );
                g.bench_function(name, |b| {
                    b.iter(|| {
                        rips_point_cloud(n, ambient, black_box(&pts), &opts)
                            .map(|r| r.intervals(1).len())
                    })
                });
            }
        }
    }
    g.finish();
}

fn manifolds(c: &mut Criterion) {
    let mut g = c.benchmark_group("manifold_dim2");
    g.sample_size(10);
    let n = 400;
    for (name, pts) in [
        ("sphere", workloads::sphere(n, 4)),
        ("torus", workloads::torus(n, 5)),
    ] {
        for &threads in &[1usize, 2] {
            let opts = RipsOptions::new().max_dim(2).threads(threads);
            g.bench_function(format!("{name}_n{n}_t{threads}"), |b| {
                b.iter(|| {
                    rips_point_cloud(n, 3, black_box(&pts), &opts).map(|r| r.intervals(2).len())
                })
            });
        }
    }
    g.finish();
}

fn trajectories(c: &mut Criterion) {
    let mut g = c.benchmark_group("trajectory_dim1");
    g.sample_size(10);
    let mut sizes = vec![1000usize];
    if full() {
        sizes.extend([2500, 5000]);
    }
    for &n in &sizes {
        let lower = workloads::trajectory_lower(n, 25, 1);
        let mut configs = vec![(1usize, true), (2, true)];
        if n <= 2500 {
            configs.extend([(1, false), (2, false)]);
        }
        for &(threads, collapse) in &configs {
            let opts = RipsOptions::new()
                .max_dim(1)
                .threads(threads)
                .collapse(collapse);
            let name = format!(
                "traj{n}_t{threads}{}",
                if collapse { "_collapse" } else { "" }
            );
            g.bench_function(name, |b| {
                b.iter(|| rips_lower_f32(n, black_box(&lower), &opts).map(|r| r.intervals(1).len()))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, clouds, manifolds, trajectories);
criterion_main!(benches);
