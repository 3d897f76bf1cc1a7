//! Benchmark inputs: random point clouds, sphere/torus samples and trajectory segment matrices.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n` uniform points in `[0, 1]^dim`, row-major.
pub fn random_cloud(n: usize, dim: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n * dim).map(|_| rng.random::<f64>()).collect()
}

/// `n` points on the unit 2-sphere (normalised Gaussians).
pub fn sphere(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(3 * n);
    while out.len() < 3 * n {
        let v: [f64; 3] = [
            rng.random::<f64>() - 0.5,
            rng.random::<f64>() - 0.5,
            rng.random::<f64>() - 0.5,
        ];
        let r = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if r > 1e-3 && r <= 0.5 {
            out.extend(v.iter().map(|x| x / r));
        }
    }
    out
}

/// `n` points on a torus of radii 2 and 1 in R^3.
pub fn torus(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(3 * n);
    for _ in 0..n {
        let (a, b) = (
            rng.random::<f64>() * std::f64::consts::TAU,
            rng.random::<f64>() * std::f64::consts::TAU,
        );
        out.extend([
            (2.0 + b.cos()) * a.cos(),
            (2.0 + b.cos()) * a.sin(),
            b.sin(),
        ]);
    }
    out
}

fn seg_dist(p0: [f64; 3], p1: [f64; 3], q0: [f64; 3], q1: [f64; 3]) -> f64 {
    // Distance between segments, by sampling both (exact enough for a benchmark and exactly 0
    // for shared endpoints).
    let mut best = f64::INFINITY;
    const S: usize = 4;
    for a in 0..=S {
        let s = a as f64 / S as f64;
        let p = [0, 1, 2].map(|k| p0[k] + s * (p1[k] - p0[k]));
        for b in 0..=S {
            let t = b as f64 / S as f64;
            let q = [0, 1, 2].map(|k| q0[k] + t * (q1[k] - q0[k]));
            let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
            best = best.min(d);
        }
    }
    best
}

/// Lower-triangular segment-distance matrix of `n_segments` segments of random smooth curves with
/// `per_curve` segments each, all curves sharing the same start and the same end point
/// (consecutive segments and joined starts/ends are at distance exactly 0).
pub fn trajectory_lower(n_segments: usize, per_curve: usize, seed: u64) -> Vec<f32> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let curves = n_segments.div_ceil(per_curve);
    let mut segs: Vec<([f64; 3], [f64; 3])> = Vec::with_capacity(n_segments);
    for _ in 0..curves {
        let amp: Vec<[f64; 3]> = (1..=3)
            .map(|k| [0, 1, 2].map(|_| (rng.random::<f64>() - 0.5) * 0.6 / k as f64))
            .collect();
        let knot = |i: usize| -> [f64; 3] {
            let t = i as f64 / per_curve as f64;
            let mut p = [t, 0.0, 0.0];
            for (k, a) in amp.iter().enumerate() {
                let s = (std::f64::consts::PI * (k + 1) as f64 * t).sin();
                for c in 0..3 {
                    p[c] += s * a[c];
                }
            }
            p
        };
        for i in 0..per_curve {
            if segs.len() < n_segments {
                segs.push((knot(i), knot(i + 1)));
            }
        }
    }
    let n = segs.len();
    let mut lower = Vec::with_capacity(n * (n - 1) / 2);
    for i in 0..n {
        for j in 0..i {
            let d = seg_dist(segs[i].0, segs[i].1, segs[j].0, segs[j].1);
            lower.push(if d < 1e-12 { 0.0 } else { d as f32 });
        }
    }
    lower
}
