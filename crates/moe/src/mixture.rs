//! [`MixtureOfExperts`]: one expert regressor per cluster plus a gating classifier over clusters.

use serde::{Deserialize, Serialize};

use crate::error::{MoeError, check_len};
use crate::gating::{GatingNetwork, argmax};
use crate::matrix::Matrix;
use crate::mlp_regressor::MlpRegressor;
use crate::regressor::Regressor;
use crate::train::{TrainObserver, ValidMlpParams};

/// One expert's prediction with its gate probability (see [`MixtureOfExperts::predict_ranked`]).
#[derive(Clone, Debug, PartialEq)]
pub struct RankedPrediction {
    /// Cluster (expert) index.
    pub cluster: usize,
    /// Gate probability of this cluster.
    pub probability: f64,
    /// The expert's output.
    pub output: Vec<f64>,
}

/// A mixture of experts: a [`GatingNetwork`] over `k` clusters and one expert `E` per cluster,
/// each trained only on the samples with that cluster label.
///
/// [`Regressor::predict`] returns the output of the most probable expert (hard gating, as in
/// the paper); [`Self::predict_ranked`] returns several experts for a "try the best few" mode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MixtureOfExperts<E> {
    gate: GatingNetwork,
    experts: Vec<E>,
}

/// Sample indices of each cluster `0..=max(labels)`; errors for an empty cluster.
pub fn cluster_members(labels: &[usize]) -> Result<Vec<Vec<usize>>, MoeError> {
    let n_clusters = labels.iter().max().map_or(0, |m| m + 1);
    if n_clusters == 0 {
        return Err(MoeError::EmptyDataset {
            what: "no cluster labels",
        });
    }
    let mut members = vec![Vec::new(); n_clusters];
    for (i, &l) in labels.iter().enumerate() {
        members[l].push(i);
    }
    if let Some(c) = members.iter().position(Vec::is_empty) {
        return Err(MoeError::EmptyCluster {
            cluster: c,
            n_clusters,
        });
    }
    Ok(members)
}

fn check_parts<E: Regressor>(gate: &GatingNetwork, experts: &[E]) -> Result<(), MoeError> {
    check_len(
        "expert count (must equal gate classes)",
        gate.n_classes(),
        experts.len(),
    )?;
    let m = experts.first().map_or(0, Regressor::n_outputs);
    for e in experts {
        check_len(
            "expert inputs (must equal gate inputs)",
            gate.n_inputs(),
            e.n_inputs(),
        )?;
        check_len(
            "expert outputs (must agree across experts)",
            m,
            e.n_outputs(),
        )?;
    }
    Ok(())
}

impl<E: Regressor> MixtureOfExperts<E> {
    /// Assemble from a trained gate and one expert per gate class.
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] if the expert count differs from the gate's class count,
    /// or the experts' input/output dimensions disagree with each other or the gate.
    pub fn from_parts(gate: GatingNetwork, experts: Vec<E>) -> Result<Self, MoeError> {
        check_parts(&gate, &experts)?;
        Ok(Self { gate, experts })
    }

    /// Check the dimensions of a (possibly deserialised) mixture.
    pub(crate) fn validate_parts(&self) -> Result<(), MoeError> {
        check_parts(&self.gate, &self.experts)
    }

    /// Train with caller-supplied experts: for every cluster `c`,
    /// `train_expert(c, x_c, y_c, observer)` gets the rows with label `c` and returns its expert
    /// (e.g. a [`crate::ConcatRegressor`] of a state and a control MLP, trained on column
    /// ranges of `y_c`); then the gate is trained on all of `x` and `labels`.
    ///
    /// # Errors
    /// [`MoeError::EmptyCluster`] if a label in `0..=max(labels)` has no samples,
    /// [`MoeError::DimensionMismatch`] if `x`, `y` and `labels` disagree in length or an expert
    /// has the wrong dimensions, and any error of `train_expert` or the gate's training.
    pub fn fit_with<F>(
        x: &Matrix,
        y: &Matrix,
        labels: &[usize],
        gate_params: &ValidMlpParams,
        observer: &mut dyn TrainObserver,
        mut train_expert: F,
    ) -> Result<Self, MoeError>
    where
        F: FnMut(usize, &Matrix, &Matrix, &mut dyn TrainObserver) -> Result<E, MoeError>,
    {
        if x.rows() == 0 {
            return Err(MoeError::EmptyDataset {
                what: "mixture inputs",
            });
        }
        check_len("target rows (must equal input rows)", x.rows(), y.rows())?;
        check_len(
            "label count (must equal input rows)",
            x.rows(),
            labels.len(),
        )?;
        let members = cluster_members(labels)?;
        let mut experts = Vec::with_capacity(members.len());
        for (c, idx) in members.iter().enumerate() {
            let e = train_expert(c, &x.select_rows(idx)?, &y.select_rows(idx)?, observer)?;
            check_len("expert inputs", x.cols(), e.n_inputs())?;
            check_len(
                "expert outputs (must equal target columns)",
                y.cols(),
                e.n_outputs(),
            )?;
            experts.push(e);
        }
        let gate = GatingNetwork::fit(gate_params, x, labels, members.len(), observer)?;
        Self::from_parts(gate, experts)
    }

    /// The gating network.
    pub fn gate(&self) -> &GatingNetwork {
        &self.gate
    }

    /// The experts, by cluster.
    pub fn experts(&self) -> &[E] {
        &self.experts
    }

    /// Number of clusters (experts).
    pub fn n_clusters(&self) -> usize {
        self.experts.len()
    }

    /// The cluster the gate picks for `x`.
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] / [`MoeError::NonFinite`] for a bad input.
    pub fn predict_cluster(&self, x: &[f64]) -> Result<usize, MoeError> {
        self.gate.predict(x)
    }

    /// The `top` most probable experts (all if `top >= n_clusters`) with their outputs, by
    /// decreasing gate probability (ties: lower cluster index first).
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] / [`MoeError::NonFinite`] for a bad input.
    pub fn predict_ranked(&self, x: &[f64], top: usize) -> Result<Vec<RankedPrediction>, MoeError> {
        let p = self.gate.predict_proba(x)?;
        let mut order: Vec<usize> = (0..p.len()).collect();
        order.sort_by(|&a, &b| p[b].total_cmp(&p[a]).then(a.cmp(&b)));
        order
            .into_iter()
            .take(top)
            .map(|c| {
                let expert = self.experts.get(c).ok_or(MoeError::DimensionMismatch {
                    what: "gate class (expected < expert count)",
                    expected: self.experts.len(),
                    got: c,
                })?;
                Ok(RankedPrediction {
                    cluster: c,
                    probability: p[c],
                    output: expert.predict(x)?,
                })
            })
            .collect()
    }
}

impl MixtureOfExperts<MlpRegressor> {
    /// Train one [`MlpRegressor`] expert per cluster on all target columns (expert `c` uses
    /// seed `expert_params.seed() + 1 + c`), then the gate.
    ///
    /// # Errors
    /// As [`Self::fit_with`].
    pub fn fit(
        x: &Matrix,
        y: &Matrix,
        labels: &[usize],
        expert_params: &ValidMlpParams,
        gate_params: &ValidMlpParams,
        observer: &mut dyn TrainObserver,
    ) -> Result<Self, MoeError> {
        Self::fit_with(x, y, labels, gate_params, observer, |c, xc, yc, obs| {
            let p = expert_params.with_seed(expert_params.seed().wrapping_add(1 + c as u64));
            p.fit_observed(xc, yc, &format!("expert {c}"), obs)
        })
    }
}

impl<E: Regressor> Regressor for MixtureOfExperts<E> {
    fn n_inputs(&self) -> usize {
        self.gate.n_inputs()
    }

    fn n_outputs(&self) -> usize {
        self.experts.first().map_or(0, Regressor::n_outputs)
    }

    fn n_params(&self) -> usize {
        self.gate.n_params() + self.experts.iter().map(Regressor::n_params).sum::<usize>()
    }

    fn predict_into(&self, x: &[f64], out: &mut [f64]) -> Result<(), MoeError> {
        let p = self.gate.predict_proba(x)?;
        let c = argmax(&p);
        match self.experts.get(c) {
            Some(e) => e.predict_into(x, out),
            None => Err(MoeError::DimensionMismatch {
                what: "gate class (expected < expert count)",
                expected: self.experts.len(),
                got: c,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cluster_members_finds_gaps() {
        assert_eq!(
            cluster_members(&[1, 0, 1]).unwrap(),
            vec![vec![1], vec![0, 2]]
        );
        assert!(matches!(
            cluster_members(&[0, 2, 2]),
            Err(MoeError::EmptyCluster {
                cluster: 1,
                n_clusters: 3
            })
        ));
        assert!(cluster_members(&[]).is_err());
    }
}
