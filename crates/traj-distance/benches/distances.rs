//! Benchmarks: segment-pair distances per second, the segment matrix, and the pairwise trajectory matrix.
//!
//! `TRAJ_BENCH_N` sets the number of trajectories of the pairwise benchmark (default 1000; the paper-sized run is
//! 8454), `TRAJ_BENCH_THREADS` the threads (default 2).

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use traj_distance::{
    DistanceOptions, Polylines, Trajectories, pairwise_trajectory_distances,
    segment_distance_matrix, segment_distance_squared,
};

mod synthetic;

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn bench_segment_pairs(c: &mut Criterion) {
    let data = synthetic::quadrotor_like(64, 25, 1);
    let segs: Vec<(&[f64], &[f64])> = data
        .chunks_exact(3)
        .collect::<Vec<_>>()
        .windows(2)
        .map(|w| (w[0], w[1]))
        .collect();
    let mut g = c.benchmark_group("segment_distance");
    let n_pairs = 1000;
    g.throughput(Throughput::Elements(n_pairs as u64));
    g.bench_function("public_fn_3d_x1000", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for k in 0..n_pairs {
                let (p0, p1) = segs[k % segs.len()];
                let (q0, q1) = segs[(k * 7 + 13) % segs.len()];
                acc += segment_distance_squared(black_box(p0), p1, q0, q1);
            }
            acc
        })
    });
    g.finish();

    // The matrix kernel (precomputed directions): a 4800-segment matrix = 11.5 M pairs.
    let data = synthetic::quadrotor_like(200, 25, 2);
    let t = Trajectories::new(&data, 200, 25, 3).expect("valid synthetic data");
    let p = Polylines::from_trajectories(&t);
    let n_seg = p.total_segments() as u64;
    let mut g = c.benchmark_group("segment_matrix");
    g.sample_size(10);
    g.throughput(Throughput::Elements(n_seg * (n_seg - 1) / 2));
    for threads in [1, 2] {
        let opts = DistanceOptions {
            n_threads: threads,
            ..DistanceOptions::default()
        };
        g.bench_function(format!("f32_4800_segments_{threads}_threads"), |b| {
            b.iter(|| segment_distance_matrix::<f32>(black_box(&p), &opts).expect("fits"))
        });
    }
    g.finish();
}

fn bench_pairwise(c: &mut Criterion) {
    let n = env_usize("TRAJ_BENCH_N", 1000);
    let threads = env_usize("TRAJ_BENCH_THREADS", 2);
    let data = synthetic::quadrotor_like(n, 25, 3);
    let t = Trajectories::new(&data, n, 25, 3).expect("valid synthetic data");
    let p = Polylines::from_trajectories(&t);
    let opts = DistanceOptions {
        n_threads: threads,
        ..DistanceOptions::default()
    };
    let mut g = c.benchmark_group("pairwise");
    g.sample_size(10);
    g.throughput(Throughput::Elements((n * (n - 1) / 2) as u64));
    g.bench_function(format!("n{n}_t25_m3_{threads}_threads"), |b| {
        b.iter(|| pairwise_trajectory_distances(black_box(&p), &opts).expect("fits"))
    });
    g.finish();
}

criterion_group!(benches, bench_segment_pairs, bench_pairwise);
criterion_main!(benches);
