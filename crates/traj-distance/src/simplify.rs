//! Adaptive piecewise-linear simplification (Douglas–Peucker).
//!
//! A run of knots that lies within `tolerance` of the segment joining its first and last knot is replaced by that
//! one segment. The first and last knots are always kept. Every removed knot is within `tolerance` (Euclidean,
//! point-to-segment) of the segment that replaces it. Different trajectories end up with different numbers of
//! segments.

use crate::segment_distance::point_segment_distance2;

/// Indices of the knots kept by Douglas–Peucker on `knots` (`n_knots x n_dims`), ascending, first and last
/// included. Iterative (explicit stack), no recursion.
pub(crate) fn douglas_peucker(
    knots: &[f64],
    n_knots: usize,
    n_dims: usize,
    tolerance: f64,
) -> Vec<usize> {
    let mut keep = vec![false; n_knots];
    keep[0] = true;
    keep[n_knots - 1] = true;
    let tol2 = tolerance * tolerance;
    let knot = |k: usize| &knots[k * n_dims..(k + 1) * n_dims];
    let mut stack = vec![(0usize, n_knots - 1)];
    while let Some((lo, hi)) = stack.pop() {
        if hi <= lo + 1 {
            continue;
        }
        let mut best = lo;
        let mut best_d2 = -1.0;
        for k in lo + 1..hi {
            let d2 = point_segment_distance2(knot(k), knot(lo), knot(hi));
            if d2 > best_d2 {
                best_d2 = d2;
                best = k;
            }
        }
        if best_d2 > tol2 {
            keep[best] = true;
            stack.push((best, hi));
            stack.push((lo, best));
        }
    }
    keep.iter()
        .enumerate()
        .filter_map(|(k, &kp)| kp.then_some(k))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_collapses_to_one_segment() {
        let knots: Vec<f64> = (0..10).flat_map(|k| [k as f64, 0.5 * k as f64]).collect();
        assert_eq!(douglas_peucker(&knots, 10, 2, 1e-9), vec![0, 9]);
    }

    #[test]
    fn corner_is_kept() {
        // An L shape: (0,0) .. (4,0) .. (4,4).
        let mut knots = Vec::new();
        for k in 0..=4 {
            knots.extend([k as f64, 0.0]);
        }
        for k in 1..=4 {
            knots.extend([4.0, k as f64]);
        }
        assert_eq!(douglas_peucker(&knots, 9, 2, 1e-6), vec![0, 4, 8]);
    }

    #[test]
    fn removed_knots_are_within_tolerance() {
        let n = 40;
        let knots: Vec<f64> = (0..n)
            .flat_map(|k| {
                let u = k as f64 / (n - 1) as f64 * 6.0;
                [u, u.sin()]
            })
            .collect();
        for &tol in &[0.001, 0.01, 0.1, 0.5] {
            let kept = douglas_peucker(&knots, n, 2, tol);
            for w in kept.windows(2) {
                for k in w[0] + 1..w[1] {
                    let d2 = point_segment_distance2(
                        &knots[2 * k..2 * k + 2],
                        &knots[2 * w[0]..2 * w[0] + 2],
                        &knots[2 * w[1]..2 * w[1] + 2],
                    );
                    assert!(d2.sqrt() <= tol, "knot {k} at {} > {tol}", d2.sqrt());
                }
            }
        }
    }
}
