//! One solve of a built-in problem family (Box-FDDP and its relatives) from Python, as `mom solve` does.

use boxfddp::DdpVariant;
use memory_of_motion::{GuessFile, Registry, SolveRequest};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{bad_input, check_finite, mom};

fn rows(a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Vec<f64>>> {
    let cols = a.shape()[1];
    let data = a.as_slice().map_err(bad_input)?;
    if cols == 0 {
        return Ok(vec![Vec::new(); a.shape()[0]]);
    }
    Ok(data.chunks(cols).map(<[f64]>::to_vec).collect())
}

fn matrix(rows: Vec<Vec<f64>>) -> PyResult<Array2<f64>> {
    let (n, m) = (rows.len(), rows.first().map_or(0, Vec::len));
    Array2::from_shape_vec((n, m), rows.concat()).map_err(bad_input)
}

/// The registry names of the built-in problem families.
#[pyfunction]
pub fn families() -> Vec<&'static str> {
    Registry::builtin().names()
}

/// Solves the family's problem from `x0`, cold or from `init_us` (and optionally `init_xs`), with the
/// solver `"boxfddp"`, `"boxddp"`, `"fddp"` or `"ddp"`.
#[pyfunction]
#[pyo3(signature = (family, x0, init_xs=None, init_us=None, solver="boxfddp", max_iter=1000, settings=""))]
#[allow(clippy::too_many_arguments)]
pub fn solve<'py>(
    py: Python<'py>,
    family: &str,
    x0: PyReadonlyArray1<'py, f64>,
    init_xs: Option<PyReadonlyArray2<'py, f64>>,
    init_us: Option<PyReadonlyArray2<'py, f64>>,
    solver: &str,
    max_iter: usize,
    settings: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let variant = match solver {
        "boxfddp" => DdpVariant::BoxFddp,
        "boxddp" => DdpVariant::BoxDdp,
        "fddp" => DdpVariant::Fddp,
        "ddp" => DdpVariant::Ddp,
        other => {
            return Err(bad_input(format!(
                "unknown solver {other:?}: one of \"boxfddp\", \"boxddp\", \"fddp\", \"ddp\""
            )));
        }
    };
    let family = Registry::builtin().build(family, settings).map_err(mom)?;
    let x0 = x0.as_slice().map_err(bad_input)?.to_vec();
    check_finite("x0", &x0)?;
    let init = match (init_xs, init_us) {
        (None, None) => None,
        (xs, Some(us)) => Some(GuessFile {
            us: rows(&us)?,
            xs: xs.as_ref().map(rows).transpose()?,
            is_feasible: None,
        }),
        (Some(_), None) => {
            return Err(bad_input(
                "init_xs without init_us: give the controls of the guess too",
            ));
        }
    };
    let req = SolveRequest {
        problem: family,
        x0,
        init,
        variant,
        max_iter,
        bounds: None,
        crocoddyl: false,
    };
    let r = py
        .detach(|| memory_of_motion::solve(&req, &mut ocp_core::NoObserver))
        .map_err(mom)?;
    let d = PyDict::new(py);
    d.set_item("converged", r.converged)?;
    d.set_item("iterations", r.iterations)?;
    d.set_item("cost", r.cost)?;
    d.set_item("stop", r.stop)?;
    d.set_item("reason", r.reason_text)?;
    d.set_item("xs", matrix(r.xs)?.into_pyarray(py))?;
    d.set_item("us", matrix(r.us)?.into_pyarray(py))?;
    Ok(d)
}
