//! The Adam optimiser (Kingma & Ba, 2015) with bias correction and optional L2 weight decay.

use serde::{Deserialize, Serialize};

use crate::error::{MoeError, check_len};

/// Adam hyper-parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdamParams {
    /// Step size (default `1e-3`).
    pub learning_rate: f64,
    /// Decay of the first-moment estimate (default `0.9`).
    pub beta1: f64,
    /// Decay of the second-moment estimate (default `0.999`).
    pub beta2: f64,
    /// Denominator guard (default `1e-8`).
    pub eps: f64,
    /// L2 penalty coefficient added to the gradient, `g += weight_decay * theta`
    /// (classic, not decoupled; default `0`).
    pub weight_decay: f64,
}

impl Default for AdamParams {
    fn default() -> Self {
        Self {
            learning_rate: 1e-3,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
            weight_decay: 0.0,
        }
    }
}

impl AdamParams {
    /// Validate the ranges (`lr > 0`, `0 <= beta < 1`, `eps > 0`, `weight_decay >= 0`, all finite).
    ///
    /// # Errors
    /// [`MoeError::InvalidParam`] naming the first bad field.
    pub fn check(&self) -> Result<(), MoeError> {
        let bad = |name: &'static str, v: f64, want: &str| MoeError::InvalidParam {
            name,
            reason: format!("must be {want}, got {v}"),
        };
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0) {
            return Err(bad("learning_rate", self.learning_rate, "finite and > 0"));
        }
        if !(0.0..1.0).contains(&self.beta1) {
            return Err(bad("beta1", self.beta1, "in [0, 1)"));
        }
        if !(0.0..1.0).contains(&self.beta2) {
            return Err(bad("beta2", self.beta2, "in [0, 1)"));
        }
        if !(self.eps.is_finite() && self.eps > 0.0) {
            return Err(bad("eps", self.eps, "finite and > 0"));
        }
        if !(self.weight_decay.is_finite() && self.weight_decay >= 0.0) {
            return Err(bad("weight_decay", self.weight_decay, "finite and >= 0"));
        }
        Ok(())
    }
}

/// Adam state for a parameter vector of fixed length.
#[derive(Clone, Debug)]
pub struct Adam {
    params: AdamParams,
    m: Vec<f64>,
    v: Vec<f64>,
    t: u64,
    beta1_pow: f64,
    beta2_pow: f64,
}

impl Adam {
    /// Optimiser for `n` parameters.
    ///
    /// # Errors
    /// [`MoeError::InvalidParam`] if `params` is out of range.
    pub fn new(params: AdamParams, n: usize) -> Result<Self, MoeError> {
        params.check()?;
        Ok(Self {
            params,
            m: vec![0.0; n],
            v: vec![0.0; n],
            t: 0,
            beta1_pow: 1.0,
            beta2_pow: 1.0,
        })
    }

    /// Number of steps taken.
    pub fn steps(&self) -> u64 {
        self.t
    }

    /// One bias-corrected Adam update of `theta` with gradient `grad`.
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] if a slice length differs from the optimiser's.
    pub fn step(&mut self, theta: &mut [f64], grad: &[f64]) -> Result<(), MoeError> {
        check_len("adam parameter length", self.m.len(), theta.len())?;
        check_len("adam gradient length", self.m.len(), grad.len())?;
        let AdamParams {
            learning_rate,
            beta1,
            beta2,
            eps,
            weight_decay,
        } = self.params;
        self.t += 1;
        self.beta1_pow *= beta1;
        self.beta2_pow *= beta2;
        let c1 = 1.0 / (1.0 - self.beta1_pow);
        let c2 = 1.0 / (1.0 - self.beta2_pow);
        for (((p, &g), m), v) in theta
            .iter_mut()
            .zip(grad)
            .zip(self.m.iter_mut())
            .zip(self.v.iter_mut())
        {
            let g = g + weight_decay * *p;
            *m = beta1 * *m + (1.0 - beta1) * g;
            *v = beta2 * *v + (1.0 - beta2) * g * g;
            let m_hat = *m * c1;
            let v_hat = *v * c2;
            *p -= learning_rate * m_hat / (v_hat.sqrt() + eps);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_step_has_size_lr() {
        // With bias correction the first step is lr * g / (|g| + eps) ~ lr * sign(g).
        let mut a = Adam::new(AdamParams::default(), 2).unwrap();
        let mut th = [1.0, -1.0];
        a.step(&mut th, &[5.0, -0.01]).unwrap();
        assert!((th[0] - (1.0 - 1e-3)).abs() < 1e-9);
        assert!((th[1] - (-1.0 + 1e-3)).abs() < 1e-6);
    }

    #[test]
    fn converges_on_a_quadratic() {
        // f(x) = sum_i c_i (x_i - a_i)^2 with very different curvatures.
        let a_star = [3.0, -2.0, 0.5];
        let c = [1.0, 100.0, 0.01];
        let p = AdamParams {
            learning_rate: 0.05,
            ..AdamParams::default()
        };
        let mut opt = Adam::new(p, 3).unwrap();
        let mut x = [0.0; 3];
        let mut g = [0.0; 3];
        for _ in 0..5000 {
            for i in 0..3 {
                g[i] = 2.0 * c[i] * (x[i] - a_star[i]);
            }
            opt.step(&mut x, &g).unwrap();
        }
        for i in 0..3 {
            assert!((x[i] - a_star[i]).abs() < 1e-3, "x[{i}] = {}", x[i]);
        }
    }

    #[test]
    fn weight_decay_shrinks_towards_zero() {
        let p = AdamParams {
            learning_rate: 0.01,
            weight_decay: 1.0,
            ..AdamParams::default()
        };
        let mut opt = Adam::new(p, 1).unwrap();
        let mut x = [2.0];
        for _ in 0..3000 {
            opt.step(&mut x, &[0.0]).unwrap();
        }
        assert!(x[0].abs() < 1e-2, "{}", x[0]);
    }

    #[test]
    fn rejects_bad_params() {
        for p in [
            AdamParams {
                learning_rate: 0.0,
                ..AdamParams::default()
            },
            AdamParams {
                beta1: 1.0,
                ..AdamParams::default()
            },
            AdamParams {
                beta2: -0.1,
                ..AdamParams::default()
            },
            AdamParams {
                eps: f64::NAN,
                ..AdamParams::default()
            },
            AdamParams {
                weight_decay: -1.0,
                ..AdamParams::default()
            },
        ] {
            assert!(Adam::new(p, 1).is_err());
        }
        let mut a = Adam::new(AdamParams::default(), 2).unwrap();
        assert!(a.step(&mut [0.0; 3], &[0.0; 3]).is_err());
    }
}
