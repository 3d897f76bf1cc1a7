//! Training throughput at the paper's quadrotor sizes: input 12 (start state), outputs
//! 50x12 = 600 (states) and 49x4 = 196 (controls), 5000 samples, 6 clusters.
//!
//! Each iteration is a complete `fit` of `EPOCHS` epochs with the default 10% validation split
//! (standardisation, initialisation, shuffles, validation passes included); the reported
//! throughput counts training samples processed: `EPOCHS * 4500` per iteration.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use moe::{GatingNetwork, KnnParams, Matrix, MlpParams, NoTrainObserver};

const N: usize = 5000;
const D: usize = 12;
const EPOCHS: usize = 5;
const N_TRAIN: usize = 4500;

/// Deterministic values in [-1, 1).
fn values(n: usize, salt: u64) -> Vec<f64> {
    (0..n as u64)
        .map(|i| {
            let h = (i + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15)
                ^ salt.wrapping_mul(0xbf58_476d_1ce4_e5b9);
            let h = (h ^ (h >> 31)).wrapping_mul(0x94d0_49bb_1331_11eb);
            (h >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let x = Matrix::new(N, D, values(N * D, 1)).unwrap();
    let states = Matrix::new(N, 600, values(N * 600, 2)).unwrap();
    let controls = Matrix::new(N, 196, values(N * 196, 3)).unwrap();
    let labels: Vec<usize> = (0..N).map(|i| i % 6).collect();

    let mut g = c.benchmark_group("train_5000");
    g.sample_size(10);
    g.warm_up_time(Duration::from_secs(1));
    g.measurement_time(Duration::from_secs(6));
    g.throughput(Throughput::Elements((EPOCHS * N_TRAIN) as u64));
    let cases: [(&str, Vec<usize>, &Matrix, usize); 6] = [
        ("mlp_12-200-200-600_b64", vec![200, 200], &states, 64),
        ("mlp_12-200-200-600_b256", vec![200, 200], &states, 256),
        ("mlp_12-200-200-196_b64", vec![200, 200], &controls, 64),
        ("expert_12-50-600_b64", vec![50], &states, 64),
        ("expert_12-50-196_b64", vec![50], &controls, 64),
        ("expert_12-50-600_b256", vec![50], &states, 256),
    ];
    for (name, hidden, y, batch) in cases {
        let p = MlpParams::new()
            .hidden_layers(hidden)
            .batch_size(batch)
            .max_epochs(EPOCHS)
            .patience(EPOCHS)
            .check()
            .unwrap();
        g.bench_function(name, |b| b.iter(|| black_box(p.fit(&x, y).unwrap())));
    }
    let gp = MlpParams::gating()
        .max_epochs(EPOCHS)
        .patience(EPOCHS)
        .check()
        .unwrap();
    g.bench_function("gate_12-100-6_b64", |b| {
        b.iter(|| black_box(GatingNetwork::fit(&gp, &x, &labels, 6, &mut NoTrainObserver).unwrap()))
    });
    g.finish();
    // KNN "training" is the choice of k on a 20% split: 1000 queries against 4000 samples.
    let mut g = c.benchmark_group("knn_5000");
    g.sample_size(10);
    g.throughput(Throughput::Elements(N as u64));
    let kp = KnnParams::new().check().unwrap();
    g.bench_function("select_k_1-10", |b| {
        b.iter(|| black_box(kp.fit(&x, &states).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
