//! A small in-place Cholesky factorisation (`A = L L^T`) with solves, on column-major slices.
//!
//! The control Hessians factored by the solvers are `nu x nu` with `nu` a handful; a dedicated routine keeps
//! the backward pass free of allocation and of library call overhead.

/// Factors the leading `n x n` block of the column-major `a` (leading dimension `n`) in place: on success
/// the lower triangle holds `L`. Fails (returns `false`) when a pivot is not positive or not finite, like
/// Eigen's `LLT`.
pub(crate) fn factor(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j + j * n];
        for k in 0..j {
            d -= a[j + k * n] * a[j + k * n];
        }
        if !(d > 0.0) || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[j + j * n] = d;
        for i in (j + 1)..n {
            let mut s = a[i + j * n];
            for k in 0..j {
                s -= a[i + k * n] * a[j + k * n];
            }
            a[i + j * n] = s / d;
        }
    }
    true
}

/// Solves `L L^T x = b` in place (`b` becomes `x`), with `l` from [`factor`].
pub(crate) fn solve_in_place(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i + k * n] * b[k];
        }
        b[i] = s / l[i + i * n];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in (i + 1)..n {
            s -= l[k + i * n] * b[k];
        }
        b[i] = s / l[i + i * n];
    }
}

/// [`solve_in_place`] for the `m` columns of the column-major `n x m` matrix `b`, row by row across the
/// columns (independent division chains overlap); every column gets the operations of its own solve.
#[inline(always)]
pub(crate) fn solve_many_in_place(l: &[f64], n: usize, b: &mut [f64], m: usize) {
    if n == 0 {
        return;
    }
    let b = &mut b[..n * m];
    for i in 0..n {
        let d = l[i + i * n];
        for col in b.chunks_exact_mut(n) {
            let mut s = col[i];
            for k in 0..i {
                s -= l[i + k * n] * col[k];
            }
            col[i] = s / d;
        }
    }
    for i in (0..n).rev() {
        let d = l[i + i * n];
        for col in b.chunks_exact_mut(n) {
            let mut s = col[i];
            for k in (i + 1)..n {
                s -= l[k + i * n] * col[k];
            }
            col[i] = s / d;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_spd_system() {
        // A = [[4, 2], [2, 3]] (column-major), b = [2, 1] -> x = [0.5, 0].
        let mut a = [4.0, 2.0, 2.0, 3.0];
        assert!(factor(&mut a, 2));
        let mut b = [2.0, 1.0];
        solve_in_place(&a, 2, &mut b);
        assert!((b[0] - 0.5).abs() < 1e-15 && b[1].abs() < 1e-15);
    }

    #[test]
    fn many_right_hand_sides_equal_one_at_a_time() {
        let mut a = [4.0, 2.0, 0.5, 2.0, 3.0, 0.1, 0.5, 0.1, 2.0];
        assert!(factor(&mut a, 3));
        let rhs = [1.0, -2.0, 0.3, 0.7, 0.0, -1.1];
        let mut many = rhs;
        solve_many_in_place(&a, 3, &mut many, 2);
        for (c, col) in rhs.chunks(3).enumerate() {
            let mut one = [col[0], col[1], col[2]];
            solve_in_place(&a, 3, &mut one);
            assert_eq!(one, many[3 * c..3 * c + 3]);
        }
    }

    #[test]
    fn refuses_indefinite_and_nan() {
        let mut a = [1.0, 2.0, 2.0, 1.0];
        assert!(!factor(&mut a, 2));
        let mut a = [f64::NAN];
        assert!(!factor(&mut a, 1));
    }
}
