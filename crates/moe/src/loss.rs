//! Training losses and their gradients with respect to the network output.

use crate::error::{MoeError, check_len};
use crate::exp_log::{exp, ln};

/// Mean squared error over all entries, `mean((pred - target)^2)`; if `grad` is given it is
/// overwritten with `d loss / d pred`.
///
/// # Errors
/// [`MoeError::DimensionMismatch`] if the lengths differ; [`MoeError::EmptyDataset`] if empty.
pub fn mean_squared_error(
    pred: &[f64],
    target: &[f64],
    grad: Option<&mut [f64]>,
) -> Result<f64, MoeError> {
    check_len("mse target length", pred.len(), target.len())?;
    if pred.is_empty() {
        return Err(MoeError::EmptyDataset { what: "mse input" });
    }
    let inv = 1.0 / pred.len() as f64;
    let mut sum = 0.0;
    match grad {
        Some(g) => {
            check_len("mse gradient length", pred.len(), g.len())?;
            for ((g, &p), &t) in g.iter_mut().zip(pred).zip(target) {
                let e = p - t;
                sum += e * e;
                *g = 2.0 * e * inv;
            }
        }
        None => {
            for (&p, &t) in pred.iter().zip(target) {
                let e = p - t;
                sum += e * e;
            }
        }
    }
    Ok(sum * inv)
}

/// Numerically stable `log(sum(exp(z)))`.
pub fn log_sum_exp(z: &[f64]) -> f64 {
    let max = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !max.is_finite() {
        return max;
    }
    max + ln(z.iter().map(|&v| exp(v - max)).sum::<f64>())
}

/// Softmax of `z` in place (stable: the maximum is subtracted first).
pub fn softmax_in_place(z: &mut [f64]) {
    let max = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut sum = 0.0;
    for v in z.iter_mut() {
        *v = exp(*v - max);
        sum += *v;
    }
    z.iter_mut().for_each(|v| *v /= sum);
}

/// Mean softmax cross-entropy of row-major `logits` (`labels.len() x n_classes`) against class
/// `labels`: `mean_i(logsumexp(z_i) - z_i[label_i])`. If `grad` is given it is overwritten with
/// `d loss / d logits = (softmax(z_i) - onehot(label_i)) / n`.
///
/// # Errors
/// [`MoeError::DimensionMismatch`] on size mismatch, [`MoeError::InvalidLabel`] for a label
/// `>= n_classes`, [`MoeError::EmptyDataset`] if there are no rows.
pub fn softmax_cross_entropy(
    logits: &[f64],
    n_classes: usize,
    labels: &[usize],
    mut grad: Option<&mut [f64]>,
) -> Result<f64, MoeError> {
    check_len("logits length", labels.len() * n_classes, logits.len())?;
    if labels.is_empty() || n_classes == 0 {
        return Err(MoeError::EmptyDataset {
            what: "cross-entropy input",
        });
    }
    if let Some(g) = grad.as_deref() {
        check_len("cross-entropy gradient length", logits.len(), g.len())?;
    }
    let inv = 1.0 / labels.len() as f64;
    let mut sum = 0.0;
    for (i, (z, &y)) in logits.chunks_exact(n_classes).zip(labels).enumerate() {
        if y >= n_classes {
            return Err(MoeError::InvalidLabel {
                index: i,
                label: y,
                n_classes,
            });
        }
        let lse = log_sum_exp(z);
        sum += lse - z[y];
        if let Some(g) = grad.as_deref_mut() {
            let gi = &mut g[i * n_classes..(i + 1) * n_classes];
            for (gv, &zv) in gi.iter_mut().zip(z) {
                *gv = exp(zv - lse) * inv;
            }
            gi[y] -= inv;
        }
    }
    Ok(sum * inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mse_value_and_gradient() {
        let mut g = [0.0; 3];
        let l = mean_squared_error(&[1.0, 2.0, 3.0], &[1.0, 0.0, 4.0], Some(&mut g)).unwrap();
        assert!((l - 5.0 / 3.0).abs() < 1e-15);
        assert_eq!(g, [0.0, 4.0 / 3.0, -2.0 / 3.0]);
        assert!(mean_squared_error(&[1.0], &[1.0, 2.0], None).is_err());
        assert!(mean_squared_error(&[], &[], None).is_err());
    }

    #[test]
    fn log_sum_exp_is_stable() {
        let v = log_sum_exp(&[1000.0, 1000.0]);
        assert!((v - (1000.0 + 2f64.ln())).abs() < 1e-12);
        let v = log_sum_exp(&[-1000.0, -1001.0]);
        assert!((v - (-1000.0 + (1.0 + (-1f64).exp()).ln())).abs() < 1e-12);
    }

    #[test]
    fn cross_entropy_matches_definition_and_is_stable() {
        let z = [0.5, -1.0, 2.0, 800.0, 0.0, -800.0];
        let mut g = [0.0; 6];
        let l = softmax_cross_entropy(&z, 3, &[2, 0], Some(&mut g)).unwrap();
        let e0 = -(2f64.exp() / (0.5f64.exp() + (-1f64).exp() + 2f64.exp())).ln();
        let e1 = 0.0; // softmax of the huge logit is 1
        assert!((l - (e0 + e1) / 2.0).abs() < 1e-12, "{l}");
        assert!(g.iter().all(|v| v.is_finite()));
        // Each gradient row sums to zero.
        for r in g.chunks(3) {
            assert!(r.iter().sum::<f64>().abs() < 1e-15);
        }
        assert!(matches!(
            softmax_cross_entropy(&z, 3, &[3, 0], None),
            Err(MoeError::InvalidLabel {
                index: 0,
                label: 3,
                ..
            })
        ));
        let mut p = [1.0, 2.0, 3.0];
        softmax_in_place(&mut p);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    }
}
