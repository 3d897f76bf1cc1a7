//! Resampling a trajectory in time with a natural cubic spline.
//!
//! The knots are taken as equally spaced in time (`u_k = k`, `k = 0..T`). The interpolant is the natural cubic
//! spline (C^2, second derivative zero at both ends), evaluated at `T'` equally spaced times from the first to the
//! last knot, so the first and last knots are kept exactly. With `T = 2` it is the straight line.

/// Resamples `knots` (`n_knots x n_dims`, C order) to `n_out >= 2` knots; returns `n_out x n_dims` values.
///
/// Workspaces are allocated once per call (per trajectory), not per knot.
pub(crate) fn resample_natural_cubic(
    knots: &[f64],
    n_knots: usize,
    n_dims: usize,
    n_out: usize,
) -> Vec<f64> {
    let t = n_knots;
    let mut out = vec![0.0; n_out * n_dims];
    // Second derivatives per knot for one dimension, and Thomas-algorithm scratch.
    let mut m2 = vec![0.0; t];
    let mut cprime = vec![0.0; t];
    let mut y = vec![0.0; t];
    for d in 0..n_dims {
        for k in 0..t {
            y[k] = knots[k * n_dims + d];
        }
        natural_second_derivatives(&y, &mut m2, &mut cprime);
        for i in 0..n_out {
            let value = if i + 1 == n_out {
                y[t - 1]
            } else if i == 0 {
                y[0]
            } else {
                let u = i as f64 * (t - 1) as f64 / (n_out - 1) as f64;
                let j = (u.floor() as usize).min(t - 2);
                let tau = u - j as f64;
                let om = 1.0 - tau;
                om * y[j]
                    + tau * y[j + 1]
                    + ((om * om * om - om) * m2[j] + (tau * tau * tau - tau) * m2[j + 1]) / 6.0
            };
            out[i * n_dims + d] = value;
        }
    }
    out
}

/// Natural spline second derivatives for unit spacing: `m[0] = m[T-1] = 0` and
/// `m[k-1] + 4 m[k] + m[k+1] = 6 (y[k+1] - 2 y[k] + y[k-1])`, solved by the Thomas algorithm.
fn natural_second_derivatives(y: &[f64], m: &mut [f64], cprime: &mut [f64]) {
    let t = y.len();
    m.iter_mut().for_each(|v| *v = 0.0);
    if t < 3 {
        return;
    }
    // Unknowns m[1..t-1]; diagonal 4, off-diagonals 1.
    // Forward sweep: cprime[k] = 1 / (4 - cprime[k-1]); dprime stored in m.
    let mut prev_c = 0.0;
    let mut prev_d = 0.0;
    for k in 1..t - 1 {
        let rhs = 6.0 * (y[k + 1] - 2.0 * y[k] + y[k - 1]);
        let denom = 4.0 - prev_c;
        let c = 1.0 / denom;
        let dd = (rhs - prev_d) / denom;
        cprime[k] = c;
        m[k] = dd;
        prev_c = c;
        prev_d = dd;
    }
    // Back substitution.
    for k in (1..t - 2).rev() {
        m[k] -= cprime[k] * m[k + 1];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_data_is_reproduced() {
        let knots: Vec<f64> = (0..5)
            .flat_map(|k| [k as f64, 2.0 * k as f64 - 1.0])
            .collect();
        let out = resample_natural_cubic(&knots, 5, 2, 9);
        for i in 0..9 {
            let u = i as f64 * 0.5;
            assert!((out[2 * i] - u).abs() < 1e-12);
            assert!((out[2 * i + 1] - (2.0 * u - 1.0)).abs() < 1e-12);
        }
    }

    #[test]
    fn interpolates_original_knots() {
        let knots: Vec<f64> = (0..6).map(|k| ((k as f64) * 0.9).sin()).collect();
        // 6 knots -> 11 knots: every second output knot is an original knot.
        let out = resample_natural_cubic(&knots, 6, 1, 11);
        for k in 0..6 {
            assert!((out[2 * k] - knots[k]).abs() < 1e-12, "knot {k}");
        }
    }

    #[test]
    #[allow(clippy::needless_range_loop)]
    fn matches_a_dense_solve_of_the_spline_system() {
        // Compare the Thomas solve with Gaussian elimination on the same tridiagonal system.
        let y = [0.0, 1.0, -2.0, 0.5, 3.0, 1.0];
        let t = y.len();
        let mut m = vec![0.0; t];
        let mut c = vec![0.0; t];
        natural_second_derivatives(&y, &mut m, &mut c);
        let n = t - 2;
        let mut a = vec![vec![0.0; n + 1]; n];
        for r in 0..n {
            a[r][r] = 4.0;
            if r > 0 {
                a[r][r - 1] = 1.0;
            }
            if r + 1 < n {
                a[r][r + 1] = 1.0;
            }
            let k = r + 1;
            a[r][n] = 6.0 * (y[k + 1] - 2.0 * y[k] + y[k - 1]);
        }
        for col in 0..n {
            for r in col + 1..n {
                let f = a[r][col] / a[col][col];
                for cc in col..=n {
                    a[r][cc] -= f * a[col][cc];
                }
            }
        }
        let mut x = vec![0.0; n];
        for r in (0..n).rev() {
            let mut s = a[r][n];
            for cc in r + 1..n {
                s -= a[r][cc] * x[cc];
            }
            x[r] = s / a[r][r];
        }
        for r in 0..n {
            assert!((m[r + 1] - x[r]).abs() < 1e-12);
        }
        assert_eq!(m[0], 0.0);
        assert_eq!(m[t - 1], 0.0);
    }
}
