//! Finite-difference checks of the MLP backward pass for both losses.

use moe::loss::{mean_squared_error, softmax_cross_entropy};
use moe::{Mlp, MlpWorkspace};

/// Deterministic pseudo-random values in [-1, 1).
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

/// A loss of the network output; writes its gradient when given a buffer.
type Loss<'a> = &'a dyn Fn(&[f64], Option<&mut [f64]>) -> f64;

/// Compare `backward` with central differences of `loss(params)`.
fn check_gradient(sizes: &[usize], n: usize, loss: Loss<'_>) {
    let mut mlp = Mlp::new(sizes, 3).unwrap();
    // Non-zero biases so every layer's bias gradient is exercised.
    let p = values(mlp.n_params(), 11);
    for (w, v) in mlp.params_mut().iter_mut().zip(&p) {
        *w += 0.1 * v;
    }
    let x = values(n * sizes[0], 5);
    let n_out = sizes[sizes.len() - 1];
    let mut ws = MlpWorkspace::new(&mlp, n);
    let mut grad_out = vec![0.0; n * n_out];
    let out = mlp.forward(&x, n, &mut ws).unwrap().to_vec();
    loss(&out, Some(&mut grad_out));
    let mut grad = vec![0.0; mlp.n_params()];
    mlp.backward(&x, n, &mut ws, &grad_out, &mut grad).unwrap();

    let h = 1e-6;
    for (i, &g) in grad.iter().enumerate() {
        let orig = mlp.params()[i];
        mlp.params_mut()[i] = orig + h;
        let lp = loss(mlp.forward(&x, n, &mut ws).unwrap(), None);
        mlp.params_mut()[i] = orig - h;
        let lm = loss(mlp.forward(&x, n, &mut ws).unwrap(), None);
        mlp.params_mut()[i] = orig;
        let fd = (lp - lm) / (2.0 * h);
        let err = (fd - g).abs() / g.abs().max(1e-3);
        assert!(
            err < 1e-5,
            "param {i}: backward {g} vs finite difference {fd}"
        );
    }
    assert!(
        grad.iter().any(|g| g.abs() > 1e-3),
        "gradient should not vanish"
    );
}

#[test]
fn backward_matches_finite_differences_for_mse() {
    let sizes = [3, 7, 5, 4];
    let n = 6;
    let target = values(n * 4, 17);
    check_gradient(&sizes, n, &|out, g| {
        mean_squared_error(out, &target, g).unwrap()
    });
}

#[test]
fn backward_matches_finite_differences_for_cross_entropy() {
    let sizes = [4, 9, 3];
    let labels = [0usize, 2, 1, 1, 0, 2, 2];
    check_gradient(&sizes, labels.len(), &|out, g| {
        softmax_cross_entropy(out, 3, &labels, g).unwrap()
    });
}

#[test]
fn backward_of_a_linear_model() {
    // No hidden layer: the gradient of MSE is exact in closed form.
    let sizes = [2, 1];
    let n = 3;
    let target = [1.0, -2.0, 0.5];
    check_gradient(&sizes, n, &|out, g| {
        mean_squared_error(out, &target, g).unwrap()
    });
}
