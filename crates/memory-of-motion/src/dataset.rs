//! A memory of motion: accepted solutions of one problem family, with what produced them and, once
//! clustered, their topological classes.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{Clustering, MomError};

/// Solutions of one problem family: start states, state and control trajectories, how they were made and,
/// once clustered ([`Dataset::with_clustering`]), the class of every solution with the options that found it.
///
/// Arrays are flat and C-ordered: `states` is `n x (horizon + 1) x nx`, `controls` is `n x horizon x nu`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Dataset {
    /// The problem family's registry name (`"paper-cartpole"`, `"quadrotor-maze"`, ...).
    pub family: String,
    /// The family's settings as JSON ([`crate::ProblemFamily::settings`]; empty: the defaults).
    pub family_settings: String,
    /// Free-form description of the generation settings.
    pub description: String,
    /// The seed that produced it.
    pub seed: u64,
    /// State dimension.
    pub nx: usize,
    /// Control dimension.
    pub nu: usize,
    /// Running knots `T` (states have `T + 1` knots).
    pub horizon: usize,
    /// Start states, `n x nx`.
    pub x0s: Vec<f64>,
    /// State trajectories, `n x (T + 1) x nx`.
    pub states: Vec<f64>,
    /// Control trajectories, `n x T x nu`.
    pub controls: Vec<f64>,
    /// Final cost of every solution.
    pub costs: Vec<f64>,
    /// Solver iterations of every solution.
    pub iterations: Vec<u32>,
    /// Index of the start state every solution came from.
    pub start_index: Vec<u32>,
    /// Number of distinct start states sampled.
    pub n_starts: usize,
    /// Solves attempted.
    pub n_attempts: usize,
    /// The clustering of the solutions, once clustered.
    pub clustering: Option<Clustering>,
}

impl Dataset {
    /// Number of solutions.
    pub fn len(&self) -> usize {
        self.costs.len()
    }

    /// True without solutions.
    pub fn is_empty(&self) -> bool {
        self.costs.is_empty()
    }

    /// Knots per state trajectory.
    pub fn knots(&self) -> usize {
        self.horizon + 1
    }

    /// The state trajectory of solution `i` (`(T + 1) x nx`, row-major).
    pub fn states_of(&self, i: usize) -> &[f64] {
        let len = self.knots() * self.nx;
        &self.states[i * len..(i + 1) * len]
    }

    /// The control trajectory of solution `i` (`T x nu`, row-major).
    pub fn controls_of(&self, i: usize) -> &[f64] {
        let len = self.horizon * self.nu;
        &self.controls[i * len..(i + 1) * len]
    }

    /// The class labels, once clustered.
    pub fn labels(&self) -> Option<&[usize]> {
        self.clustering.as_ref().map(|c| c.labels.as_slice())
    }

    /// The same dataset carrying `clustering`.
    ///
    /// # Errors
    /// [`MomError::LabelCount`] when the clustering has not one label per solution;
    /// [`MomError::BadLabels`] when its labels do not cover `0..num_clusters`.
    pub fn with_clustering(mut self, clustering: Clustering) -> Result<Self, MomError> {
        clustering.check(self.len())?;
        self.clustering = Some(clustering);
        Ok(self)
    }

    /// Accepted fraction of the attempted solves.
    pub fn acceptance_rate(&self) -> f64 {
        if self.n_attempts == 0 {
            0.0
        } else {
            self.len() as f64 / self.n_attempts as f64
        }
    }

    /// Checks that the array lengths agree with the dimensions and that the values can be trained on: every
    /// start, state, control and cost finite, every start index below [`Dataset::n_starts`].
    ///
    /// # Errors
    /// [`MomError::ShapeMismatch`] naming the inconsistent array; the errors of [`Dataset::with_clustering`];
    /// [`MomError::InvalidInput`] naming a non-finite value (solution, knot, dimension) or a start index out of
    /// range.
    pub fn check(&self) -> Result<(), MomError> {
        let n = self.len();
        let checks = [
            ("x0s", self.x0s.len(), n.saturating_mul(self.nx)),
            (
                "states",
                self.states.len(),
                n.saturating_mul(self.horizon.saturating_add(1))
                    .saturating_mul(self.nx),
            ),
            (
                "controls",
                self.controls.len(),
                n.saturating_mul(self.horizon).saturating_mul(self.nu),
            ),
            ("iterations", self.iterations.len(), n),
            ("start_index", self.start_index.len(), n),
        ];
        for (what, got, want) in checks {
            if got != want {
                return Err(MomError::ShapeMismatch {
                    what,
                    expected: want,
                    got,
                });
            }
        }
        if let Some(c) = &self.clustering {
            c.check(n)?;
        }
        self.check_values()
    }

    /// Checks the values: every start, state, control and cost finite, every start index below
    /// [`Dataset::n_starts`], at least as many attempts as solutions. A non-finite value is named by its
    /// solution, knot and dimension.
    fn check_values(&self) -> Result<(), MomError> {
        let bad = |message: String| MomError::InvalidInput(message);
        let arrays: [(&str, &[f64], usize, usize); 3] = [
            ("start state", &self.x0s, 1, self.nx),
            ("state", &self.states, self.knots(), self.nx),
            ("control", &self.controls, self.horizon, self.nu),
        ];
        for (what, data, knots, dims) in arrays {
            if let Some(pos) = data.iter().position(|v| !v.is_finite()) {
                let per = knots.saturating_mul(dims).max(1);
                let (solution, within) = (pos / per, pos % per);
                let dims = dims.max(1);
                return Err(bad(format!(
                    "non-finite {what} value {} at solution {solution}, knot {}, dimension {}",
                    data[pos],
                    within / dims,
                    within % dims
                )));
            }
        }
        if let Some((i, c)) = self.costs.iter().enumerate().find(|(_, c)| !c.is_finite()) {
            return Err(bad(format!("non-finite cost {c} of solution {i}")));
        }
        if let Some((i, s)) = self
            .start_index
            .iter()
            .enumerate()
            .find(|(_, s)| **s as usize >= self.n_starts)
        {
            return Err(bad(format!(
                "solution {i} has start index {s} but the dataset has {} starts",
                self.n_starts
            )));
        }
        if self.n_attempts < self.len() {
            return Err(bad(format!(
                "{} solutions from {} attempts",
                self.len(),
                self.n_attempts
            )));
        }
        Ok(())
    }

    /// Writes `states.npy` (`n x (T + 1) x nx`), `controls.npy` (`n x T x nu`) and `x0s.npy` (`n x nx`),
    /// float64, C order, into `dir` (each atomically).
    ///
    /// # Errors
    /// [`MomError::Io`].
    pub fn export_npy(&self, dir: &Path) -> Result<(), MomError> {
        let n = self.len() as u64;
        let arrays: [(&str, &[f64], Vec<u64>); 3] = [
            (
                "states.npy",
                &self.states,
                vec![n, self.knots() as u64, self.nx as u64],
            ),
            (
                "controls.npy",
                &self.controls,
                vec![n, self.horizon as u64, self.nu as u64],
            ),
            ("x0s.npy", &self.x0s, vec![n, self.nx as u64]),
        ];
        for (name, data, shape) in arrays {
            let path = dir.join(name);
            let bytes = npy_bytes(data, &shape).map_err(|source| MomError::Io {
                path: path.clone(),
                source,
            })?;
            crate::dataset_file::write_atomic(&path, &bytes)?;
        }
        Ok(())
    }
}

/// Encodes a C-ordered float64 array as `.npy` bytes.
///
/// # Errors
/// I/O errors of the encoder (none for an in-memory buffer in practice).
pub fn npy_bytes(data: &[f64], shape: &[u64]) -> std::io::Result<Vec<u8>> {
    use npyz::WriterBuilder;
    let mut buf = Vec::new();
    {
        let mut w = npyz::WriteOptions::new()
            .default_dtype()
            .shape(shape)
            .writer(&mut buf)
            .begin_nd()?;
        w.extend(data.iter().copied())?;
        w.finish()?;
    }
    Ok(buf)
}
