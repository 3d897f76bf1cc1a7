//! Closest distance between two line segments in R^M.
//!
//! The closed form follows Lumelsky (1985), "On fast computation of distance between line segments": minimise
//! `|P(s) - Q(t)|^2` over `(s, t) ∈ [0, 1]^2` with `P(s) = p0 + s (p1 - p0)` and `Q(t) = q0 + t (q1 - q0)`. The
//! unconstrained optimum in `s` is clamped to `[0, 1]`, the optimal `t` for that `s` is computed and clamped, and
//! `s` is re-optimised (and clamped) for that `t` (a no-op unless `t` was clamped; done unconditionally so the
//! kernel has no data-dependent branches).
//!
//! Robustness:
//! - the solve is written on normalised dot products (`b/a`, `c/a`, `b/e`, `f/e`, with the reciprocal squared
//!   lengths precomputed), so products such as `a e` can neither overflow nor underflow; coordinates of magnitude
//!   up to about `1e150` are fine, and segments shorter than about `1e-154` are treated as points;
//! - zero-length segments (points) are handled by their own branches (point–point, point–segment);
//! - (nearly) parallel segments, where `1 - cos^2 <= 1e-14` (the angle between them is below about `1e-7`), take
//!   the minimum over the four boundary candidates `s = 0`, `s = 1`, `t = 0`, `t = 1` (each optimised exactly in
//!   the other parameter). That is exact for parallel segments; for nearly parallel ones crossing inside both
//!   segments the error is at most `1e-7` times the segment length;
//! - every parameter goes through a clamp that maps NaN to 0, and the squared distance is a sum of squares of the
//!   final difference vector (not an expanded quadratic form), so the result is never NaN and never negative for
//!   finite inputs.
//!
//! The same kernel is used by the segment matrix and the pairwise trajectory distance, so all of them agree
//! bitwise.

/// Below this value of `1 - cos^2(angle)` two segments are treated as parallel.
const PARALLEL_SIN2: f64 = 1e-14;

/// Clamp to `[0, 1]`, mapping NaN to 0 (`f64::max` returns the non-NaN operand). Branch-free.
// `f64::clamp` would propagate NaN; this maps it to 0.
#[allow(clippy::manual_clamp)]
#[inline(always)]
fn clamp01(x: f64) -> f64 {
    x.max(0.0).min(1.0)
}

/// Reciprocal of a squared length, or 0 for a segment treated as a point (zero length, or so short that the
/// reciprocal overflows).
#[inline(always)]
pub(crate) fn inv_len2(a: f64) -> f64 {
    let inv = 1.0 / a;
    if a > 0.0 && inv.is_finite() { inv } else { 0.0 }
}

/// Minimises `eval(s, t) = |r + s d1 - t d2|^2` over `[0, 1]^2` given `ia = 1/(d1·d1)`, `ie = 1/(d2·d2)` (0 for
/// points), `b = d1·d2`, `c = d1·r`, `f = d2·r`. Returns the squared distance.
#[inline(always)]
fn solve(ia: f64, ie: f64, b: f64, c: f64, f: f64, eval: impl Fn(f64, f64) -> f64) -> f64 {
    if ia == 0.0 {
        if ie == 0.0 {
            eval(0.0, 0.0)
        } else {
            eval(0.0, clamp01(f * ie))
        }
    } else if ie == 0.0 {
        eval(clamp01(-c * ia), 0.0)
    } else {
        let ba = b * ia;
        let be = b * ie;
        let ca = c * ia;
        let fe = f * ie;
        let sin2 = 1.0 - ba * be;
        if sin2 > PARALLEL_SIN2 {
            // Branch-free: clamped optimum in s, optimal (clamped) t for it, optimal (clamped) s for that t.
            let s = clamp01((ba * fe - ca) / sin2);
            let t = clamp01(be * s + fe);
            let s = clamp01(ba * t - ca);
            eval(s, t)
        } else {
            // Parallel: the minimum is on the boundary of the parameter square.
            let e0 = eval(0.0, clamp01(fe));
            let e1 = eval(1.0, clamp01(be + fe));
            let e2 = eval(clamp01(-ca), 0.0);
            let e3 = eval(clamp01(ba - ca), 1.0);
            e0.min(e1).min(e2.min(e3))
        }
    }
}

/// Squared closest distance between segments given as start point and direction (`p0`, `d1 = p1 - p0`) and
/// (`q0`, `d2 = q1 - q0`), with `ia = inv_len2(d1·d1)` and `ie = inv_len2(d2·d2)` precomputed. All slices have
/// the same length.
#[inline(always)]
pub(crate) fn seg_dist2_dir(
    p0: &[f64],
    d1: &[f64],
    ia: f64,
    q0: &[f64],
    d2: &[f64],
    ie: f64,
) -> f64 {
    let mut b = 0.0;
    let mut c = 0.0;
    let mut f = 0.0;
    for (((&p, &dp), &q), &dq) in p0.iter().zip(d1).zip(q0).zip(d2) {
        let r = p - q;
        b += dp * dq;
        c += dp * r;
        f += dq * r;
    }
    solve(ia, ie, b, c, f, |s, t| {
        let mut sum = 0.0;
        for (((&p, &dp), &q), &dq) in p0.iter().zip(d1).zip(q0).zip(d2) {
            let v = (p - q) + s * dp - t * dq;
            sum += v * v;
        }
        sum
    })
}

/// Same as [`seg_dist2_dir`] for a compile-time dimension (bitwise-identical results: same operations in the
/// same order).
#[inline(always)]
pub(crate) fn seg_dist2_dir_n<const M: usize>(
    p0: &[f64; M],
    d1: &[f64; M],
    ia: f64,
    q0: &[f64; M],
    d2: &[f64; M],
    ie: f64,
) -> f64 {
    let mut b = 0.0;
    let mut c = 0.0;
    let mut f = 0.0;
    for k in 0..M {
        let r = p0[k] - q0[k];
        b += d1[k] * d2[k];
        c += d1[k] * r;
        f += d2[k] * r;
    }
    solve(ia, ie, b, c, f, |s, t| {
        let mut sum = 0.0;
        for k in 0..M {
            let v = (p0[k] - q0[k]) + s * d1[k] - t * d2[k];
            sum += v * v;
        }
        sum
    })
}

/// Squared closest distance between the segments `[p0, p1]` and `[q0, q1]` in R^M.
///
/// All four slices must have the same length `M`; extra coordinates of longer slices are ignored (the shortest
/// length is used). Never NaN for finite inputs.
///
/// ```
/// use traj_distance::segment_distance_squared;
/// // Two crossing diagonals of the unit square lifted apart by 2 in z.
/// let d2 = segment_distance_squared(&[0.0, 0.0, 0.0], &[1.0, 1.0, 0.0], &[1.0, 0.0, 2.0], &[0.0, 1.0, 2.0]);
/// assert_eq!(d2, 4.0);
/// ```
pub fn segment_distance_squared(p0: &[f64], p1: &[f64], q0: &[f64], q1: &[f64]) -> f64 {
    let m = p0.len().min(p1.len()).min(q0.len()).min(q1.len());
    let (p0, p1, q0, q1) = (&p0[..m], &p1[..m], &q0[..m], &q1[..m]);
    // Same operations in the same order as the precomputed-direction kernel (bitwise-identical results), without
    // allocating.
    let mut a = 0.0;
    let mut e = 0.0;
    for k in 0..m {
        let d1 = p1[k] - p0[k];
        let d2 = q1[k] - q0[k];
        a += d1 * d1;
        e += d2 * d2;
    }
    let (ia, ie) = (inv_len2(a), inv_len2(e));
    let mut b = 0.0;
    let mut c = 0.0;
    let mut f = 0.0;
    for k in 0..m {
        let (d1, d2) = (p1[k] - p0[k], q1[k] - q0[k]);
        let r = p0[k] - q0[k];
        b += d1 * d2;
        c += d1 * r;
        f += d2 * r;
    }
    solve(ia, ie, b, c, f, |s, t| {
        let mut sum = 0.0;
        for k in 0..m {
            let v = (p0[k] - q0[k]) + s * (p1[k] - p0[k]) - t * (q1[k] - q0[k]);
            sum += v * v;
        }
        sum
    })
}

/// Closest (Euclidean) distance between the segments `[p0, p1]` and `[q0, q1]` in R^M.
///
/// See [`segment_distance_squared`]; this is its square root.
///
/// ```
/// use traj_distance::segment_distance;
/// // Parallel, overlapping segments one unit apart.
/// let d = segment_distance(&[0.0, 0.0], &[2.0, 0.0], &[1.0, 1.0], &[3.0, 1.0]);
/// assert_eq!(d, 1.0);
/// // A point (zero-length segment) against a segment.
/// let d = segment_distance(&[0.0, 3.0], &[0.0, 3.0], &[-1.0, 0.0], &[1.0, 0.0]);
/// assert_eq!(d, 3.0);
/// ```
pub fn segment_distance(p0: &[f64], p1: &[f64], q0: &[f64], q1: &[f64]) -> f64 {
    segment_distance_squared(p0, p1, q0, q1).sqrt()
}

/// Squared distance from point `x` to segment `[p0, p1]`.
pub(crate) fn point_segment_distance2(x: &[f64], p0: &[f64], p1: &[f64]) -> f64 {
    let mut a = 0.0;
    let mut c = 0.0;
    for ((&xv, &p), &q) in x.iter().zip(p0).zip(p1) {
        let d = q - p;
        a += d * d;
        c += d * (p - xv);
    }
    let s = if a > 0.0 { clamp01(-c / a) } else { 0.0 };
    let mut sum = 0.0;
    for ((&xv, &p), &q) in x.iter().zip(p0).zip(p1) {
        let v = p + s * (q - p) - xv;
        sum += v * v;
    }
    sum
}

#[inline(always)]
pub(crate) fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut s = 0.0;
    for (a, b) in x.iter().zip(y) {
        s += a * b;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamp_maps_nan_to_zero() {
        assert_eq!(clamp01(f64::NAN), 0.0);
        assert_eq!(clamp01(-3.0), 0.0);
        assert_eq!(clamp01(3.0), 1.0);
        assert_eq!(clamp01(0.25), 0.25);
    }

    #[test]
    fn crossing_segments_are_at_zero() {
        let d = segment_distance(&[-1.0, 0.0], &[1.0, 0.0], &[0.0, -1.0], &[0.0, 1.0]);
        assert_eq!(d, 0.0);
    }

    #[test]
    fn both_points() {
        let d = segment_distance(&[1.0, 1.0], &[1.0, 1.0], &[4.0, 5.0], &[4.0, 5.0]);
        assert_eq!(d, 5.0);
    }

    #[test]
    fn collinear_disjoint() {
        let d = segment_distance(&[0.0], &[1.0], &[3.0], &[5.0]);
        assert_eq!(d, 2.0);
        let d = segment_distance(&[5.0], &[3.0], &[1.0], &[0.0]);
        assert_eq!(d, 2.0);
    }

    #[test]
    fn parallel_not_overlapping() {
        // Parallel, shifted along their direction: endpoint (1,0) to (2,1).
        let d = segment_distance(&[0.0, 0.0], &[1.0, 0.0], &[2.0, 1.0], &[3.0, 1.0]);
        assert!((d - 2f64.sqrt()).abs() < 1e-15);
    }

    /// Regression: nearly parallel segments (sin(angle) ~ 6e-8) whose closest pair is at an end point of q
    /// were off by 5e-7 with the `s = 0` shortcut alone (found by proptest); the boundary candidates of the
    /// parallel branch get it exactly. Kept since e72891f.
    #[test]
    fn nearly_parallel_regression() {
        let p0 = [0.0, 0.0];
        let p1 = [0.0, -8.91704121259032];
        let q0 = [2.9172900818152603, -8.098076538860429];
        let scale = -1.8816271488878489;
        let q1 = [q0[0] + 1e-6, q0[1] + scale * p1[1]];
        let d = segment_distance(&p0, &p1, &q0, &q1);
        assert!((d - q0[0]).abs() < 1e-12, "{d}");
    }

    #[test]
    fn skew_lines_in_3d() {
        // x-axis segment vs a segment parallel to y at z = 1, x = 0.5.
        let d = segment_distance(
            &[0.0, 0.0, 0.0],
            &[1.0, 0.0, 0.0],
            &[0.5, -1.0, 1.0],
            &[0.5, 1.0, 1.0],
        );
        assert_eq!(d, 1.0);
    }

    #[test]
    fn nan_params_never_escape() {
        // Huge but finite values: no NaN.
        let big = 1e150;
        let d = segment_distance(&[0.0, 0.0], &[big, 1.0], &[0.0, 1.0], &[big, 2.0]);
        assert!(!d.is_nan());
    }

    #[test]
    fn const_and_slice_kernels_agree_bitwise() {
        let p0 = [0.3, -1.2, 2.0];
        let d1 = [1.1, 0.7, -0.4];
        let q0 = [-0.5, 0.2, 1.0];
        let d2 = [0.9, -0.3, 0.8];
        let a = inv_len2(dot(&d1, &d1));
        let e = inv_len2(dot(&d2, &d2));
        assert_eq!(
            seg_dist2_dir(&p0, &d1, a, &q0, &d2, e).to_bits(),
            seg_dist2_dir_n::<3>(&p0, &d1, a, &q0, &d2, e).to_bits()
        );
    }

    #[test]
    fn point_segment() {
        assert_eq!(
            point_segment_distance2(&[0.0, 2.0], &[-1.0, 0.0], &[1.0, 0.0]),
            4.0
        );
        assert_eq!(
            point_segment_distance2(&[3.0, 0.0], &[-1.0, 0.0], &[1.0, 0.0]),
            4.0
        );
        assert_eq!(
            point_segment_distance2(&[3.0, 0.0], &[1.0, 0.0], &[1.0, 0.0]),
            4.0
        );
    }
}
