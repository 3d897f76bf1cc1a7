//! Parameter counts, and sizing a single-MLP baseline to the capacity of a mixture of experts.
//!
//! The paper compares methods of matched capacity. On the quadrotor it reports 245,596
//! parameters for the single MLPs, which is exactly one MLP each for states
//! (`12 -> 200 -> 200 -> 600`) and controls (`12 -> 200 -> 200 -> 196`), i.e. two hidden layers
//! of 200 (the text says one). It reports 252,472 for the mixture; six clusters with a
//! `12 -> 50 -> 600` and a `12 -> 50 -> 196` expert each and a `12 -> 100 -> 6` gate give
//! 253,282 ([`mixture_param_count`]), and no obvious variant reproduces the paper's figure.

use crate::error::MoeError;
use crate::mlp::param_count;

/// Trainable parameters of an MLP `n_in -> hidden.. -> n_out`.
pub fn mlp_param_count(n_in: usize, hidden: &[usize], n_out: usize) -> usize {
    let mut s = Vec::with_capacity(hidden.len() + 2);
    s.push(n_in);
    s.extend_from_slice(hidden);
    s.push(n_out);
    param_count(&s)
}

/// Trainable parameters of a mixture with `n_clusters` clusters, each having one MLP
/// `n_in -> expert_hidden -> o` per entry `o` of `expert_outputs` (e.g. `[600, 196]` for separate
/// state and control experts), plus a gate `n_in -> gate_hidden -> n_clusters`.
pub fn mixture_param_count(
    n_in: usize,
    n_clusters: usize,
    expert_hidden: &[usize],
    expert_outputs: &[usize],
    gate_hidden: &[usize],
) -> usize {
    let per_cluster: usize = expert_outputs
        .iter()
        .map(|&o| mlp_param_count(n_in, expert_hidden, o))
        .sum();
    n_clusters * per_cluster + mlp_param_count(n_in, gate_hidden, n_clusters)
}

/// The width `h` of `n_hidden_layers` equal hidden layers such that one MLP
/// `n_in -> h.. -> o` per entry `o` of `outputs` has a total parameter count closest to
/// `budget` (ties: the smaller width).
///
/// # Errors
/// [`MoeError::InvalidParam`] if `n_hidden_layers`, `n_in` or `outputs` is zero/empty.
pub fn hidden_width_for_budget(
    n_in: usize,
    n_hidden_layers: usize,
    outputs: &[usize],
    budget: usize,
) -> Result<usize, MoeError> {
    if n_hidden_layers == 0 || n_in == 0 || outputs.is_empty() || outputs.contains(&0) {
        return Err(MoeError::InvalidParam {
            name: "baseline shape",
            reason: format!(
                "need >= 1 hidden layer, inputs and non-zero outputs; got {n_hidden_layers} layers, {n_in} inputs, outputs {outputs:?}"
            ),
        });
    }
    let count = |h: usize| -> usize {
        let hidden = vec![h; n_hidden_layers];
        outputs
            .iter()
            .map(|&o| mlp_param_count(n_in, &hidden, o))
            .sum()
    };
    // count(h) >= h and is increasing, so the answer lies in 1..=max(budget, 1).
    let (mut lo, mut hi) = (1usize, budget.max(1));
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if count(mid) < budget {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    // lo is the smallest width reaching the budget; the closest is lo or lo - 1.
    if lo > 1 && budget.abs_diff(count(lo - 1)) <= budget.abs_diff(count(lo)) {
        Ok(lo - 1)
    } else {
        Ok(lo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_baseline_count() {
        // Two 2x200 MLPs for the quadrotor's 50x12 states and 49x4 controls.
        let n = mlp_param_count(12, &[200, 200], 600) + mlp_param_count(12, &[200, 200], 196);
        assert_eq!(n, 245_596);
        assert_eq!(
            mixture_param_count(12, 6, &[50], &[600, 196], &[100]),
            253_282
        );
    }

    #[test]
    fn width_is_closest_to_budget() {
        let outs = [600, 196];
        let budget = mixture_param_count(12, 6, &[50], &outs, &[100]);
        let h = hidden_width_for_budget(12, 2, &outs, budget).unwrap();
        let c = |h: usize| -> usize { outs.iter().map(|&o| mlp_param_count(12, &[h, h], o)).sum() };
        for other in [h - 1, h + 1] {
            assert!(budget.abs_diff(c(h)) <= budget.abs_diff(c(other)));
        }
        assert!(hidden_width_for_budget(12, 0, &outs, budget).is_err());
        assert_eq!(hidden_width_for_budget(2, 1, &[1], 0).unwrap(), 1);
    }
}
