//! The warm-start models (`memory_of_motion::WarmStartModel`) fitted on arrays: a mixture of experts over
//! the classes, the MLP and KNN baselines; predictions as `(xs, us)` arrays; the model files `mom` reads.

use std::path::PathBuf;

use memory_of_motion::{Dataset, Method, WarmStartParams};
use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyReadonlyArray3,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{bad_input, check_finite, mom};

/// Warm-start predictors of one system: `fit` on solutions and their class labels, `predict` an initial
/// guess `(xs, us)` for a start state, `save` / `load` model files (the format of `mom train`).
#[pyclass(module = "memory_of_motion._native", frozen)]
pub struct WarmStartModel {
    inner: memory_of_motion::WarmStartModel,
}

/// States `(T + 1, nx)` and controls `(T, nu)` of a guess.
type GuessArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

fn guess_arrays<'py>(
    py: Python<'py>,
    xs: &[ocp_core::nalgebra::DVector<f64>],
    us: &[ocp_core::nalgebra::DVector<f64>],
    nx: usize,
    nu: usize,
) -> PyResult<GuessArrays<'py>> {
    let flat = |v: &[ocp_core::nalgebra::DVector<f64>]| -> Vec<f64> {
        v.iter().flat_map(|r| r.iter().copied()).collect()
    };
    let xs = Array2::from_shape_vec((xs.len(), nx), flat(xs)).map_err(bad_input)?;
    let us = Array2::from_shape_vec((us.len(), nu), flat(us)).map_err(bad_input)?;
    Ok((xs.into_pyarray(py), us.into_pyarray(py)))
}

#[pymethods]
impl WarmStartModel {
    /// Fits every predictor on `n` solutions: start states `x0s` `(n, nx)`, state trajectories `xs`
    /// `(n, T + 1, nx)`, control trajectories `us` `(n, T, nu)` and class labels `(n,)` (0-based, every
    /// class in `0..k` present).
    #[staticmethod]
    #[pyo3(signature = (x0s, xs, us, labels, family, cold_control, seed, max_epochs=None))]
    #[allow(clippy::too_many_arguments)]
    fn fit(
        py: Python<'_>,
        x0s: PyReadonlyArray2<'_, f64>,
        xs: PyReadonlyArray3<'_, f64>,
        us: PyReadonlyArray3<'_, f64>,
        labels: PyReadonlyArray1<'_, i64>,
        family: String,
        cold_control: PyReadonlyArray1<'_, f64>,
        seed: u64,
        max_epochs: Option<usize>,
    ) -> PyResult<Self> {
        let (n, nx) = (x0s.shape()[0], x0s.shape()[1]);
        let (xs_shape, us_shape) = (xs.shape().to_vec(), us.shape().to_vec());
        if xs_shape[0] != n || us_shape[0] != n || labels.len() != n {
            return Err(bad_input(format!(
                "x0s has {n} rows, xs {}, us {} and labels {}: one per solution",
                xs_shape[0],
                us_shape[0],
                labels.len()
            )));
        }
        if xs_shape[2] != nx {
            return Err(bad_input(format!(
                "xs has states of dimension {}, x0s of dimension {nx}",
                xs_shape[2]
            )));
        }
        if xs_shape[1] != us_shape[1] + 1 {
            return Err(bad_input(format!(
                "xs has {} knots and us {}: states need one knot more than controls (T + 1 and T)",
                xs_shape[1], us_shape[1]
            )));
        }
        let (horizon, nu) = (us_shape[1], us_shape[2]);
        let (x0s, xs, us) = (
            x0s.as_slice().map_err(bad_input)?.to_vec(),
            xs.as_slice().map_err(bad_input)?.to_vec(),
            us.as_slice().map_err(bad_input)?.to_vec(),
        );
        check_finite("x0s", &x0s)?;
        check_finite("xs", &xs)?;
        check_finite("us", &us)?;
        let labels: Vec<usize> = labels
            .as_slice()
            .map_err(bad_input)?
            .iter()
            .enumerate()
            .map(|(i, &l)| {
                usize::try_from(l)
                    .map_err(|_| bad_input(format!("labels[{i}] is {l}; labels are 0, 1, 2, ...")))
            })
            .collect::<PyResult<_>>()?;
        let cold = cold_control.as_slice().map_err(bad_input)?.to_vec();
        check_finite("cold_control", &cold)?;
        let ds = Dataset {
            family,
            family_settings: String::new(),
            description: "solutions given from Python".into(),
            seed,
            nx,
            nu,
            horizon,
            x0s,
            states: xs,
            controls: us,
            costs: vec![0.0; n],
            iterations: vec![0; n],
            start_index: (0..n as u32).collect(),
            n_starts: n,
            n_attempts: n,
            clustering: None,
        };
        ds.check().map_err(mom)?;
        let mut params = WarmStartParams::default().seeded(seed);
        if let Some(e) = max_epochs {
            params.expert = params.expert.max_epochs(e);
            params.gate = params.gate.max_epochs(e);
            params.baseline = params.baseline.max_epochs(e);
        }
        let inner = py
            .detach(|| {
                memory_of_motion::WarmStartModel::train_with_labels(
                    &ds,
                    &labels,
                    &cold,
                    &params,
                    &mut moe::NoTrainObserver,
                )
            })
            .map_err(mom)?;
        Ok(Self { inner })
    }

    /// The initial guess `(xs, us)` of `method` (`"moe"`, `"mlp"`, `"knn"`, `"cold"`) from `x0`: arrays
    /// `(T + 1, nx)` (the first row is `x0`) and `(T, nu)`.
    #[pyo3(signature = (x0, method="moe"))]
    fn predict<'py>(
        &self,
        py: Python<'py>,
        x0: PyReadonlyArray1<'py, f64>,
        method: &str,
    ) -> PyResult<GuessArrays<'py>> {
        let m: Method = method.parse().map_err(mom)?;
        if !m.is_direct() {
            return Err(bad_input(format!(
                "method {method:?} needs the problem; predict takes \"moe\", \"mlp\", \"knn\" or \"cold\" \
                 (predict_ranked gives every expert's guess)"
            )));
        }
        let x0 = x0.as_slice().map_err(bad_input)?;
        let (xs, us) = self.inner.predict(m, x0).map_err(mom)?;
        guess_arrays(py, &xs, &us, self.inner.nx, self.inner.nu)
    }

    /// The `top` most probable classes' guesses, by decreasing gate probability: a list of dicts with
    /// `cluster`, `probability`, `xs`, `us`.
    #[pyo3(signature = (x0, top=2))]
    fn predict_ranked<'py>(
        &self,
        py: Python<'py>,
        x0: PyReadonlyArray1<'py, f64>,
        top: usize,
    ) -> PyResult<Bound<'py, PyList>> {
        let x0 = x0.as_slice().map_err(bad_input)?;
        let ranked = self.inner.predict_ranked(x0, top).map_err(mom)?;
        let out = PyList::empty(py);
        for r in ranked {
            let d = PyDict::new(py);
            d.set_item("cluster", r.cluster)?;
            d.set_item("probability", r.probability)?;
            let (xs, us) = guess_arrays(py, &r.xs, &r.us, self.inner.nx, self.inner.nu)?;
            d.set_item("xs", xs)?;
            d.set_item("us", us)?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// Writes the model file (versioned, atomic; `mom warmstart --model` reads it).
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| self.inner.save(&path)).map_err(mom)
    }

    /// Reads a model file (written by `save` or `mom train`), refusing one of another family when
    /// `family` is given.
    #[staticmethod]
    #[pyo3(signature = (path, family=None))]
    fn load(py: Python<'_>, path: PathBuf, family: Option<String>) -> PyResult<Self> {
        let inner = py
            .detach(|| memory_of_motion::WarmStartModel::load(&path, family.as_deref()))
            .map_err(mom)?;
        Ok(Self { inner })
    }

    /// The problem family the model was trained on.
    #[getter]
    fn family(&self) -> &str {
        &self.inner.family
    }

    /// State dimension.
    #[getter]
    fn nx(&self) -> usize {
        self.inner.nx
    }

    /// Control dimension.
    #[getter]
    fn nu(&self) -> usize {
        self.inner.nu
    }

    /// Running knots `T`.
    #[getter]
    fn horizon(&self) -> usize {
        self.inner.horizon
    }

    /// Number of classes (experts) of the mixture.
    #[getter]
    fn n_clusters(&self) -> usize {
        self.inner.moe.n_clusters()
    }

    fn __repr__(&self) -> String {
        format!(
            "WarmStartModel(family={:?}, nx={}, nu={}, horizon={}, n_clusters={})",
            self.inner.family,
            self.inner.nx,
            self.inner.nu,
            self.inner.horizon,
            self.inner.moe.n_clusters()
        )
    }
}
