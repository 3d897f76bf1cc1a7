//! The three dense products of a fully connected layer, on row-major slices, via faer.
//!
//! faer is used single-threaded (`Par::Seq`); it dispatches to the best SIMD kernel at run time,
//! which for these shapes is 5-9x faster than cache-friendly scalar loops (see the crate docs).

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

fn view(x: &[f64], rows: usize, cols: usize) -> MatRef<'_, f64> {
    MatRef::from_row_major_slice(x, rows, cols)
}

fn view_mut(x: &mut [f64], rows: usize, cols: usize) -> MatMut<'_, f64> {
    MatMut::from_row_major_slice_mut(x, rows, cols)
}

/// `out (n x m) = x (n x k) * w (k x m) + 1 * b^T`.
pub(crate) fn affine(
    x: &[f64],
    w: &[f64],
    b: &[f64],
    out: &mut [f64],
    n: usize,
    k: usize,
    m: usize,
) {
    let out = &mut out[..n * m];
    for row in out.chunks_exact_mut(m) {
        row.copy_from_slice(b);
    }
    matmul(
        view_mut(out, n, m),
        Accum::Add,
        view(&x[..n * k], n, k),
        view(w, k, m),
        1.0,
        Par::Seq,
    );
}

/// `gw (k x m) = x^T (k x n) * d (n x m)` and `gb (m) = sum of the rows of d`.
pub(crate) fn weight_grad(
    x: &[f64],
    d: &[f64],
    gw: &mut [f64],
    gb: &mut [f64],
    n: usize,
    k: usize,
    m: usize,
) {
    matmul(
        view_mut(gw, k, m),
        Accum::Replace,
        view(&x[..n * k], n, k).transpose(),
        view(&d[..n * m], n, m),
        1.0,
        Par::Seq,
    );
    gb.fill(0.0);
    for row in d[..n * m].chunks_exact(m) {
        for (g, &v) in gb.iter_mut().zip(row) {
            *g += v;
        }
    }
}

/// `dx (n x k) = d (n x m) * w^T (m x k)`.
pub(crate) fn input_grad(d: &[f64], w: &[f64], dx: &mut [f64], n: usize, k: usize, m: usize) {
    matmul(
        view_mut(&mut dx[..n * k], n, k),
        Accum::Replace,
        view(&d[..n * m], n, m),
        view(w, k, m).transpose(),
        1.0,
        Par::Seq,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_match_naive_loops() {
        let (n, k, m) = (5, 3, 4);
        let x: Vec<f64> = (0..n * k).map(|i| (i as f64 * 0.37).sin()).collect();
        let w: Vec<f64> = (0..k * m).map(|i| (i as f64 * 0.11).cos()).collect();
        let b: Vec<f64> = (0..m).map(|i| i as f64 - 1.5).collect();
        let d: Vec<f64> = (0..n * m).map(|i| (i as f64 * 0.71).sin()).collect();
        let mut out = vec![0.0; n * m];
        affine(&x, &w, &b, &mut out, n, k, m);
        for i in 0..n {
            for j in 0..m {
                let e: f64 = b[j] + (0..k).map(|l| x[i * k + l] * w[l * m + j]).sum::<f64>();
                assert!((out[i * m + j] - e).abs() < 1e-12);
            }
        }
        let (mut gw, mut gb) = (vec![9.0; k * m], vec![9.0; m]);
        weight_grad(&x, &d, &mut gw, &mut gb, n, k, m);
        for l in 0..k {
            for j in 0..m {
                let e: f64 = (0..n).map(|i| x[i * k + l] * d[i * m + j]).sum();
                assert!((gw[l * m + j] - e).abs() < 1e-12);
            }
        }
        for j in 0..m {
            let e: f64 = (0..n).map(|i| d[i * m + j]).sum();
            assert!((gb[j] - e).abs() < 1e-12);
        }
        let mut dx = vec![9.0; n * k];
        input_grad(&d, &w, &mut dx, n, k, m);
        for i in 0..n {
            for l in 0..k {
                let e: f64 = (0..m).map(|j| d[i * m + j] * w[l * m + j]).sum();
                assert!((dx[i * k + l] - e).abs() < 1e-12);
            }
        }
    }
}
