//! Property tests of the closed-form segment distance against dense sampling and its invariances.

use proptest::prelude::*;
use traj_distance::{segment_distance, segment_distance_squared};

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn sub(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

/// Minimum over a `k x k` grid of parameter pairs, and the grid's worst-case error bound.
fn sampled(p0: &[f64], p1: &[f64], q0: &[f64], q1: &[f64], k: usize) -> (f64, f64) {
    let m = p0.len();
    let mut best = f64::INFINITY;
    let mut x = vec![0.0; m];
    for a in 0..=k {
        let s = a as f64 / k as f64;
        for (c, xc) in x.iter_mut().enumerate() {
            *xc = p0[c] + s * (p1[c] - p0[c]);
        }
        for b in 0..=k {
            let t = b as f64 / k as f64;
            let mut d2 = 0.0;
            for c in 0..m {
                let y = q0[c] + t * (q1[c] - q0[c]);
                d2 += (x[c] - y) * (x[c] - y);
            }
            best = best.min(d2);
        }
    }
    let bound = (norm(&sub(p1, p0)) + norm(&sub(q1, q0))) / (2.0 * k as f64);
    (best.sqrt(), bound)
}

fn point(m: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-10.0..10.0f64, m)
}

fn four_points() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>)> {
    (1usize..=4).prop_flat_map(|m| (point(m), point(m), point(m), point(m)))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn closed_form_matches_dense_sampling((p0, p1, q0, q1) in four_points()) {
        let d = segment_distance(&p0, &p1, &q0, &q1);
        prop_assert!(d.is_finite() && d >= 0.0);
        let (ds, bound) = sampled(&p0, &p1, &q0, &q1, 300);
        // Sampling only sees points of the segments: never below the true minimum.
        prop_assert!(ds >= d - 1e-9, "sampled {ds} < closed form {d}");
        // And the grid comes within its resolution of it.
        prop_assert!(ds <= d + bound + 1e-9, "sampled {ds} > closed form {d} + {bound}");
    }

    #[test]
    fn symmetric_and_endpoint_swap_invariant((p0, p1, q0, q1) in four_points()) {
        let d = segment_distance(&p0, &p1, &q0, &q1);
        let tol = 1e-12 * 40.0;
        prop_assert!((d - segment_distance(&q0, &q1, &p0, &p1)).abs() <= tol);
        prop_assert!((d - segment_distance(&p1, &p0, &q0, &q1)).abs() <= tol);
        prop_assert!((d - segment_distance(&p0, &p1, &q1, &q0)).abs() <= tol);
        prop_assert!((d - segment_distance(&q1, &q0, &p1, &p0)).abs() <= tol);
    }

    #[test]
    fn intersecting_segments_are_at_zero(
        (x, u, v) in (1usize..=4).prop_flat_map(|m| (point(m), point(m), point(m))),
        s in 0.0..1.0f64,
        t in 0.0..1.0f64,
    ) {
        // Both segments pass through x.
        let p0: Vec<f64> = x.iter().zip(&u).map(|(x, u)| x - s * u).collect();
        let p1: Vec<f64> = x.iter().zip(&u).map(|(x, u)| x + (1.0 - s) * u).collect();
        let q0: Vec<f64> = x.iter().zip(&v).map(|(x, v)| x - t * v).collect();
        let q1: Vec<f64> = x.iter().zip(&v).map(|(x, v)| x + (1.0 - t) * v).collect();
        let d = segment_distance(&p0, &p1, &q0, &q1);
        prop_assert!(d <= 1e-9, "d = {d}");
    }

    #[test]
    fn parallel_and_nearly_parallel((p0, dir, off) in (1usize..=4).prop_flat_map(|m| (point(m), point(m), point(m))),
                                    scale in -2.0..2.0f64, tilt in prop::sample::select(vec![0.0, 1e-12, 1e-9, 1e-6])) {
        let p1: Vec<f64> = p0.iter().zip(&dir).map(|(p, d)| p + d).collect();
        let q0: Vec<f64> = p0.iter().zip(&off).map(|(p, o)| p + o).collect();
        let mut q1: Vec<f64> = q0.iter().zip(&dir).map(|(q, d)| q + scale * d).collect();
        q1[0] += tilt;
        let d = segment_distance(&p0, &p1, &q0, &q1);
        prop_assert!(d.is_finite());
        let (ds, bound) = sampled(&p0, &p1, &q0, &q1, 300);
        prop_assert!(ds >= d - 1e-9);
        prop_assert!(ds <= d + bound + 1e-9);
    }

    #[test]
    fn degenerate_segments((p0, q0, q1) in (1usize..=4).prop_flat_map(|m| (point(m), point(m), point(m)))) {
        // A point against a segment: dense sampling of the one parameter.
        let d = segment_distance(&p0, &p0, &q0, &q1);
        let mut best = f64::INFINITY;
        for b in 0..=20000 {
            let t = b as f64 / 20000.0;
            let y: Vec<f64> = q0.iter().zip(&q1).map(|(a, c)| a + t * (c - a)).collect();
            best = best.min(norm(&sub(&p0, &y)));
        }
        prop_assert!(best >= d - 1e-9 && best <= d + norm(&sub(&q1, &q0)) / 40000.0 + 1e-9);
        // The same with the roles swapped.
        prop_assert!((segment_distance(&q0, &q1, &p0, &p0) - d).abs() <= 1e-12 * 40.0);
        // Two points.
        let dp = segment_distance(&p0, &p0, &q0, &q0);
        prop_assert!((dp - norm(&sub(&p0, &q0))).abs() <= 1e-12 * 40.0);
        // Squared version.
        let d2 = segment_distance_squared(&p0, &p0, &q0, &q1);
        prop_assert_eq!(d2.sqrt(), d);
    }
}

#[test]
fn huge_and_tiny_values_are_finite() {
    for &s in &[1e-300, 1e-150, 1.0, 1e100, 1e150, 1e300] {
        let d = segment_distance(&[0.0, 0.0], &[s, s], &[s, 0.0], &[0.0, s]);
        // Squares overflow above ~1e154: then +inf is possible, but never NaN.
        assert!(!d.is_nan() && d >= 0.0, "scale {s}: {d}");
        if (1e-150..=1e150).contains(&s) {
            assert!(d <= 1e-9 * s, "crossing diagonals at scale {s}: {d}");
        }
    }
}
