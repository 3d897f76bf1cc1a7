//! Dense multi-layer perceptron: ReLU hidden layers, linear output, batched forward and backward.
//!
//! All weights and biases live in one flat parameter vector (layer by layer: the `n_in x n_out`
//! row-major weight matrix, then the `n_out` biases), so the optimiser, the early-stopping
//! snapshot and the model file treat them as one slice.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{MoeError, check_len};
use crate::matmul;

/// A fully connected network `n_in -> hidden... -> n_out` with ReLU hidden activations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mlp {
    sizes: Vec<usize>,
    params: Vec<f64>,
}

/// Number of trainable parameters of an MLP with these layer widths (`[n_in, hidden.., n_out]`).
pub fn param_count(sizes: &[usize]) -> usize {
    checked_param_count(sizes).unwrap_or(usize::MAX)
}

/// [`param_count`], `None` when it overflows `usize` (layer sizes of a crafted model file).
pub fn checked_param_count(sizes: &[usize]) -> Option<usize> {
    sizes.windows(2).try_fold(0usize, |acc, w| {
        w[0].checked_mul(w[1])?.checked_add(w[1])?.checked_add(acc)
    })
}

impl Mlp {
    /// A network with layer widths `sizes = [n_in, hidden.., n_out]`, initialised from `seed`:
    /// He-uniform (`±sqrt(6 / fan_in)`) weights for the ReLU layers, Glorot-uniform
    /// (`±sqrt(6 / (fan_in + fan_out))`) for the linear output layer, zero biases.
    ///
    /// # Errors
    /// [`MoeError::InvalidParam`] if fewer than two sizes are given or any size is zero.
    pub fn new(sizes: &[usize], seed: u64) -> Result<Self, MoeError> {
        if sizes.len() < 2 {
            return Err(MoeError::InvalidParam {
                name: "layer sizes",
                reason: format!("need at least input and output sizes, got {sizes:?}"),
            });
        }
        if sizes.contains(&0) {
            return Err(MoeError::InvalidParam {
                name: "layer sizes",
                reason: format!("every layer needs at least one unit, got {sizes:?}"),
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut params = Vec::with_capacity(param_count(sizes));
        let n_layers = sizes.len() - 1;
        for (l, w) in sizes.windows(2).enumerate() {
            let (fan_in, fan_out) = (w[0], w[1]);
            let limit = if l + 1 < n_layers {
                (6.0 / fan_in as f64).sqrt()
            } else {
                (6.0 / (fan_in + fan_out) as f64).sqrt()
            };
            for _ in 0..fan_in * fan_out {
                params.push(rng.random_range(-limit..limit));
            }
            params.extend(std::iter::repeat_n(0.0, fan_out));
        }
        Ok(Self {
            sizes: sizes.to_vec(),
            params,
        })
    }

    /// Layer widths `[n_in, hidden.., n_out]`.
    pub fn layer_sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// Input dimension.
    pub fn n_inputs(&self) -> usize {
        self.sizes.first().copied().unwrap_or(0)
    }

    /// Output dimension.
    pub fn n_outputs(&self) -> usize {
        self.sizes.last().copied().unwrap_or(0)
    }

    /// Number of trainable parameters.
    pub fn n_params(&self) -> usize {
        self.params.len()
    }

    /// The flat parameter vector.
    pub fn params(&self) -> &[f64] {
        &self.params
    }

    /// The flat parameter vector, mutable (for optimisers).
    pub fn params_mut(&mut self) -> &mut [f64] {
        &mut self.params
    }

    /// Check that a deserialised network is self-consistent.
    pub(crate) fn validate(&self) -> Result<(), MoeError> {
        if self.sizes.len() < 2 || self.sizes.contains(&0) {
            return Err(MoeError::InvalidParam {
                name: "layer sizes",
                reason: format!("invalid stored layer sizes {:?}", self.sizes),
            });
        }
        let count = checked_param_count(&self.sizes).ok_or_else(|| MoeError::InvalidParam {
            name: "layer sizes",
            reason: format!(
                "stored layer sizes {:?} overflow the parameter count",
                self.sizes
            ),
        })?;
        check_len("stored parameter count", count, self.params.len())?;
        crate::error::check_finite("stored parameters", &self.params, 1)
    }

    /// Forward pass of `n` row-major samples `x` (`n x n_in`); returns the `n x n_out` outputs,
    /// which stay in `ws` (with every hidden activation, for [`Self::backward`]).
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] if `ws` was made for another network, `n` exceeds its
    /// batch capacity, or `x.len() != n * n_in`.
    pub fn forward<'w>(
        &self,
        x: &[f64],
        n: usize,
        ws: &'w mut MlpWorkspace,
    ) -> Result<&'w [f64], MoeError> {
        self.check_workspace(ws, n)?;
        check_len("forward input length", n * self.n_inputs(), x.len())?;
        let n_out = self.n_outputs();
        if n == 0 {
            return Ok(&ws.acts[self.sizes.len() - 2][..0]);
        }
        let n_layers = self.sizes.len() - 1;
        let mut off = 0;
        for l in 0..n_layers {
            let (k, m) = (self.sizes[l], self.sizes[l + 1]);
            let w = &self.params[off..off + k * m];
            let b = &self.params[off + k * m..off + k * m + m];
            off += k * m + m;
            let (before, rest) = ws.acts.split_at_mut(l);
            let input: &[f64] = if l == 0 { x } else { &before[l - 1] };
            let out = &mut rest[0];
            matmul::affine(input, w, b, out, n, k, m);
            if l + 1 < n_layers {
                out[..n * m].iter_mut().for_each(|v| *v = v.max(0.0));
            }
        }
        Ok(&ws.acts[n_layers - 1][..n * n_out])
    }

    /// Backward pass after [`Self::forward`] on the same `x`, `n` and `ws`: given
    /// `grad_out = dL/d(output)` (`n x n_out`), overwrite `grad` (same layout as
    /// [`Self::params`]) with `dL/d(params)`.
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] on any size mismatch.
    pub fn backward(
        &self,
        x: &[f64],
        n: usize,
        ws: &mut MlpWorkspace,
        grad_out: &[f64],
        grad: &mut [f64],
    ) -> Result<(), MoeError> {
        self.check_workspace(ws, n)?;
        check_len("backward input length", n * self.n_inputs(), x.len())?;
        check_len(
            "output gradient length",
            n * self.n_outputs(),
            grad_out.len(),
        )?;
        check_len("parameter gradient length", self.params.len(), grad.len())?;
        if n == 0 {
            grad.fill(0.0);
            return Ok(());
        }
        let n_layers = self.sizes.len() - 1;
        // Walk the layers backwards; `off` is the start of layer l's block.
        let mut off = self.params.len();
        let MlpWorkspace {
            acts,
            delta,
            delta_prev,
            ..
        } = ws;
        delta[..grad_out.len()].copy_from_slice(grad_out);
        for l in (0..n_layers).rev() {
            let (k, m) = (self.sizes[l], self.sizes[l + 1]);
            off -= k * m + m;
            let input: &[f64] = if l == 0 { x } else { &acts[l - 1] };
            let (gw, gb) = grad[off..off + k * m + m].split_at_mut(k * m);
            matmul::weight_grad(input, delta, gw, gb, n, k, m);
            if l > 0 {
                let w = &self.params[off..off + k * m];
                matmul::input_grad(delta, w, delta_prev, n, k, m);
                // ReLU derivative: the activation was clamped where it is zero.
                for (d, &a) in delta_prev[..n * k].iter_mut().zip(&acts[l - 1][..n * k]) {
                    if a <= 0.0 {
                        *d = 0.0;
                    }
                }
                std::mem::swap(delta, delta_prev);
            }
        }
        Ok(())
    }

    fn check_workspace(&self, ws: &MlpWorkspace, n: usize) -> Result<(), MoeError> {
        // Guards networks deserialised without `validate` as well.
        if self.sizes.len() < 2 {
            return Err(MoeError::InvalidParam {
                name: "layer sizes",
                reason: format!("need at least input and output sizes, got {:?}", self.sizes),
            });
        }
        check_len(
            "parameter count",
            param_count(&self.sizes),
            self.params.len(),
        )?;
        if ws.sizes != self.sizes {
            return Err(MoeError::DimensionMismatch {
                what: "workspace layer count/sizes (workspace made for another network)",
                expected: self.sizes.len(),
                got: ws.sizes.len(),
            });
        }
        if n > ws.capacity {
            return Err(MoeError::DimensionMismatch {
                what: "batch size (expected <= workspace capacity)",
                expected: ws.capacity,
                got: n,
            });
        }
        Ok(())
    }
}

/// Preallocated buffers for batched forward/backward passes of one [`Mlp`] shape.
#[derive(Clone, Debug)]
pub struct MlpWorkspace {
    sizes: Vec<usize>,
    capacity: usize,
    acts: Vec<Vec<f64>>,
    delta: Vec<f64>,
    delta_prev: Vec<f64>,
}

impl MlpWorkspace {
    /// Buffers for batches of up to `capacity` samples through `mlp`.
    pub fn new(mlp: &Mlp, capacity: usize) -> Self {
        let widest = mlp.sizes[1..].iter().copied().max().unwrap_or(1);
        Self {
            sizes: mlp.sizes.clone(),
            capacity,
            acts: mlp.sizes[1..]
                .iter()
                .map(|&m| vec![0.0; capacity * m])
                .collect(),
            delta: vec![0.0; capacity * widest],
            delta_prev: vec![0.0; capacity * widest],
        }
    }

    /// Largest batch this workspace takes.
    pub fn capacity(&self) -> usize {
        self.capacity
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn param_count_matches_layout() {
        let m = Mlp::new(&[3, 5, 4, 2], 1).unwrap();
        assert_eq!(m.n_params(), 3 * 5 + 5 + 5 * 4 + 4 + 4 * 2 + 2);
        assert_eq!(param_count(&[3, 5, 4, 2]), m.n_params());
    }

    #[test]
    fn rejects_bad_sizes_and_workspace() {
        assert!(Mlp::new(&[3], 0).is_err());
        assert!(Mlp::new(&[3, 0, 2], 0).is_err());
        let m = Mlp::new(&[2, 3, 1], 0).unwrap();
        let other = Mlp::new(&[2, 4, 1], 0).unwrap();
        let mut ws = MlpWorkspace::new(&other, 4);
        assert!(m.forward(&[0.0; 2], 1, &mut ws).is_err());
        let mut ws = MlpWorkspace::new(&m, 1);
        assert!(m.forward(&[0.0; 4], 2, &mut ws).is_err());
        assert!(m.forward(&[0.0; 3], 1, &mut ws).is_err());
    }

    #[test]
    fn forward_matches_hand_computation() {
        let mut m = Mlp::new(&[2, 2, 1], 0).unwrap();
        // W1 = [[1, -1], [2, 0.5]], b1 = [0.5, -3], W2 = [[2], [-1]], b2 = [0.25]
        m.params_mut()
            .copy_from_slice(&[1.0, -1.0, 2.0, 0.5, 0.5, -3.0, 2.0, -1.0, 0.25]);
        let mut ws = MlpWorkspace::new(&m, 2);
        let y = m.forward(&[1.0, 1.0, -1.0, 2.0], 2, &mut ws).unwrap();
        // sample 1: h = relu([1+2+0.5, -1+0.5-3]) = [3.5, 0]; y = 7 + 0.25
        // sample 2: h = relu([-1+4+0.5, 1+1-3]) = [3.5, 0]; y = 7.25
        assert_eq!(y, &[7.25, 7.25]);
    }

    #[test]
    fn same_seed_same_weights() {
        let a = Mlp::new(&[4, 8, 3], 42).unwrap();
        let b = Mlp::new(&[4, 8, 3], 42).unwrap();
        let c = Mlp::new(&[4, 8, 3], 43).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.params(), c.params());
    }
}
