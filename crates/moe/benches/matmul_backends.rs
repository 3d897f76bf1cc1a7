//! Why the layer products use faer: the forward product `X·W` (`n x k` times `k x m`) and the
//! weight gradient `Xᵀ·Δ` at layer shapes of the paper's networks, with cache-friendly scalar
//! loops (row-by-row axpy, what the crate would use without faer) against faer (`Par::Seq`).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

/// `c = a (n x k) * b (k x m)`, row-major, i-k-j loop order (contiguous inner loop).
fn loops_ab(a: &[f64], b: &[f64], c: &mut [f64], n: usize, k: usize, m: usize) {
    for (ci, ai) in c.chunks_exact_mut(m).zip(a.chunks_exact(k)).take(n) {
        ci.fill(0.0);
        for (&aik, bk) in ai.iter().zip(b.chunks_exact(m)) {
            for (cj, &bj) in ci.iter_mut().zip(bk) {
                *cj += aik * bj;
            }
        }
    }
}

/// `g = a^T (k x n) * d (n x m)`, row-major, accumulating one sample at a time.
fn loops_atd(a: &[f64], d: &[f64], g: &mut [f64], k: usize, m: usize) {
    g.fill(0.0);
    for (ai, di) in a.chunks_exact(k).zip(d.chunks_exact(m)) {
        for (&aik, gk) in ai.iter().zip(g.chunks_exact_mut(m)) {
            for (gj, &dj) in gk.iter_mut().zip(di) {
                *gj += aik * dj;
            }
        }
    }
}

fn values(n: usize, salt: usize) -> Vec<f64> {
    (0..n)
        .map(|i| ((i * 7919 + salt * 104_729) % 1000) as f64 / 1000.0 - 0.5)
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("layer_products");
    g.sample_size(20);
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(2));
    // (batch, fan_in, fan_out): baseline hidden/output layers, expert output, gate output.
    for (n, k, m) in [
        (64, 200, 200),
        (64, 200, 600),
        (256, 200, 600),
        (64, 50, 600),
        (64, 100, 6),
    ] {
        let (a, b, d) = (values(n * k, 1), values(k * m, 2), values(n * m, 3));
        let mut out = vec![0.0; n * m];
        let mut gw = vec![0.0; k * m];
        g.throughput(Throughput::Elements((2 * n * k * m) as u64)); // flops
        g.bench_function(format!("loops_XW_{n}x{k}x{m}"), |bn| {
            bn.iter(|| loops_ab(black_box(&a), &b, &mut out, n, k, m))
        });
        g.bench_function(format!("faer_XW_{n}x{k}x{m}"), |bn| {
            bn.iter(|| {
                matmul(
                    MatMut::from_row_major_slice_mut(&mut out, n, m),
                    Accum::Replace,
                    MatRef::from_row_major_slice(black_box(&a), n, k),
                    MatRef::from_row_major_slice(&b, k, m),
                    1.0,
                    Par::Seq,
                )
            })
        });
        g.bench_function(format!("loops_XtD_{n}x{k}x{m}"), |bn| {
            bn.iter(|| loops_atd(black_box(&a), &d, &mut gw, k, m))
        });
        g.bench_function(format!("faer_XtD_{n}x{k}x{m}"), |bn| {
            bn.iter(|| {
                matmul(
                    MatMut::from_row_major_slice_mut(&mut gw, k, m),
                    Accum::Replace,
                    MatRef::from_row_major_slice(black_box(&a), n, k).transpose(),
                    MatRef::from_row_major_slice(&d, n, m),
                    1.0,
                    Par::Seq,
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
