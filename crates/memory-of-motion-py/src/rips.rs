//! Persistent homology for the ripser.py drop-in (`memory_of_motion.ripser`): the engine on dense lower
//! triangles and sparse edge lists in `f32` (as ripser.py computes), the greedy permutation of its
//! `n_perm` option and point-cloud distances. The Python wrapper handles the signature, scipy.sparse
//! and the return dictionary.

use numpy::ndarray::Array2;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyList;
use ripser_rs::{Barcodes, Metric, PermutationSource, RipsInput, RipsOptions};

use crate::errors::{bad_input, ripser};

/// Diagrams (one `(k, 2)` float64 array per dimension), cocycles (per dimension, one `(m, d + 2)` int64
/// array per interval) and the number of edges at or below the threshold.
type RipsResult<'py> = (Bound<'py, PyList>, Bound<'py, PyList>, usize);

/// The metric of a name as scikit-learn spells it.
pub(crate) fn metric(name: &str) -> PyResult<Metric> {
    match name {
        "euclidean" | "l2" => Ok(Metric::Euclidean),
        "manhattan" | "cityblock" | "l1" => Ok(Metric::Manhattan),
        "chebyshev" | "infinity" => Ok(Metric::Chebyshev),
        other => Err(bad_input(format!(
            "unknown metric {other:?}: the supported metrics are \"euclidean\" (\"l2\"), \"manhattan\" \
             (\"cityblock\", \"l1\") and \"chebyshev\"; for any other, pass a distance matrix with \
             distance_matrix=True"
        ))),
    }
}

fn options(
    maxdim: usize,
    thresh: Option<f64>,
    coeff: u32,
    do_cocycles: bool,
    collapse: bool,
    n_threads: usize,
    memory_cap_mb: Option<f64>,
) -> PyResult<RipsOptions> {
    let mut o = RipsOptions::new()
        .max_dim(maxdim)
        .modulus(coeff)
        .cocycles(do_cocycles)
        .collapse(collapse)
        .threads(n_threads);
    if let Some(t) = thresh {
        o = o.threshold(t);
    }
    if let Some(mb) = memory_cap_mb {
        if !(mb.is_finite() && mb > 0.0) {
            return Err(bad_input(format!(
                "memory_cap_mb {mb}: must be a positive number of megabytes"
            )));
        }
        o = o.memory_cap_bytes((mb * 1024.0 * 1024.0) as u64);
    }
    Ok(o)
}

fn to_python<'py>(
    py: Python<'py>,
    bars: &Barcodes,
    maxdim: usize,
    modulus: u32,
) -> PyResult<(Bound<'py, PyList>, Bound<'py, PyList>)> {
    let dgms = PyList::empty(py);
    let cocycles = PyList::empty(py);
    for d in 0..=maxdim {
        let iv = bars.intervals(d);
        let flat: Vec<f64> = iv.iter().flat_map(|i| [i.birth, i.death]).collect();
        let arr = Array2::from_shape_vec((iv.len(), 2), flat).map_err(bad_input)?;
        dgms.append(arr.into_pyarray(py))?;
        let per_dim = PyList::empty(py);
        if d > 0
            && let Some(cs) = bars.cocycles(d)
        {
            for c in cs {
                let mut flat = Vec::with_capacity(c.entries.len() * (d + 2));
                for e in &c.entries {
                    // ripser.py lists a simplex's vertices in decreasing order.
                    flat.extend(e.vertices.iter().rev().map(|&v| v as i64));
                    flat.push(i64::from(e.coefficient % modulus));
                }
                let arr =
                    Array2::from_shape_vec((c.entries.len(), d + 2), flat).map_err(bad_input)?;
                per_dim.append(arr.into_pyarray(py))?;
            }
        }
        cocycles.append(per_dim)?;
    }
    Ok((dgms, cocycles))
}

/// Barcodes of a dense distance matrix given as its lower triangle in Ripser's order
/// (`d(1,0), d(2,0), d(2,1), ...`), in `f32`.
#[pyfunction]
#[pyo3(signature = (lower, n, maxdim, thresh, coeff, do_cocycles, collapse, n_threads, memory_cap_mb))]
#[allow(clippy::too_many_arguments)]
pub fn rips_dense<'py>(
    py: Python<'py>,
    lower: PyReadonlyArray1<'py, f32>,
    n: usize,
    maxdim: usize,
    thresh: Option<f64>,
    coeff: u32,
    do_cocycles: bool,
    collapse: bool,
    n_threads: usize,
    memory_cap_mb: Option<f64>,
) -> PyResult<RipsResult<'py>> {
    let lower = lower.as_slice().map_err(bad_input)?;
    let opts = options(
        maxdim,
        thresh,
        coeff,
        do_cocycles,
        collapse,
        n_threads,
        memory_cap_mb,
    )?;
    let bars = py
        .detach(|| ripser_rs::rips(&RipsInput::LowerF32 { n, lower }, &opts))
        .map_err(ripser)?;
    // The engine's threshold is an f32 value (the enclosing radius or the given one, rounded).
    let thr = bars.threshold() as f32;
    let num_edges = lower.iter().filter(|&&d| d <= thr).count();
    let (dgms, cocycles) = to_python(py, &bars, maxdim, coeff)?;
    Ok((dgms, cocycles, num_edges))
}

/// Barcodes of a sparse distance matrix given as COO entries (`rows`, `cols`, `values` in `f32`): entries
/// with `row < col` are the edges, as in ripser.py; entries with `row > col` are ignored; diagonal
/// entries must be 0 (vertex births are not supported).
#[pyfunction]
#[pyo3(signature = (rows, cols, values, n, maxdim, thresh, coeff, do_cocycles, collapse, n_threads, memory_cap_mb))]
#[allow(clippy::too_many_arguments)]
pub fn rips_sparse<'py>(
    py: Python<'py>,
    rows: PyReadonlyArray1<'py, i64>,
    cols: PyReadonlyArray1<'py, i64>,
    values: PyReadonlyArray1<'py, f32>,
    n: usize,
    maxdim: usize,
    thresh: Option<f64>,
    coeff: u32,
    do_cocycles: bool,
    collapse: bool,
    n_threads: usize,
    memory_cap_mb: Option<f64>,
) -> PyResult<RipsResult<'py>> {
    let (rows, cols, values) = (
        rows.as_slice().map_err(bad_input)?,
        cols.as_slice().map_err(bad_input)?,
        values.as_slice().map_err(bad_input)?,
    );
    if rows.len() != cols.len() || rows.len() != values.len() {
        return Err(bad_input(format!(
            "sparse matrix: {} rows, {} columns and {} values",
            rows.len(),
            cols.len(),
            values.len()
        )));
    }
    let mut edges = Vec::with_capacity(rows.len());
    for (k, ((&i, &j), &v)) in rows.iter().zip(cols).zip(values).enumerate() {
        let in_range = |x: i64| usize::try_from(x).ok().filter(|&x| x < n);
        let (Some(i), Some(j)) = (in_range(i), in_range(j)) else {
            return Err(bad_input(format!(
                "sparse matrix entry {k} at ({i}, {j}) is outside a {n} x {n} matrix"
            )));
        };
        if i == j && v != 0.0 {
            return Err(bad_input(format!(
                "sparse matrix entry {k}: diagonal value {v} at ({i}, {i}); vertex births (a nonzero \
                 diagonal) are not supported"
            )));
        }
        if i < j {
            edges.push((i, j, v));
        }
    }
    let opts = options(
        maxdim,
        thresh,
        coeff,
        do_cocycles,
        collapse,
        n_threads,
        memory_cap_mb,
    )?;
    let bars = py
        .detach(|| ripser_rs::rips(&RipsInput::SparseF32 { n, edges: &edges }, &opts))
        .map_err(ripser)?;
    let thr = thresh.map_or(f32::INFINITY, |t| t as f32);
    let num_edges = edges.iter().filter(|e| e.2 <= thr).count();
    let (dgms, cocycles) = to_python(py, &bars, maxdim, coeff)?;
    Ok((dgms, cocycles, num_edges))
}

/// The full `(n, n)` distance matrix of a point cloud `(n, d)` (float64).
#[pyfunction]
pub fn point_cloud_distances<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    metric_name: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let m = metric(metric_name)?;
    let (n, dim) = (x.shape()[0], x.shape()[1]);
    let coords = x.as_slice().map_err(bad_input)?;
    let lower = py
        .detach(|| ripser_rs::point_cloud_distances(n, dim, coords, m))
        .map_err(ripser)?;
    let mut full = Array2::<f64>::zeros((n, n));
    for i in 1..n {
        for j in 0..i {
            let d = lower[i * (i - 1) / 2 + j];
            full[[i, j]] = d;
            full[[j, i]] = d;
        }
    }
    Ok(full.into_pyarray(py))
}

/// The greedy permutation of `n_perm` points of a point cloud (`distance_matrix=False`) or a full
/// distance matrix: the chosen indices, the covering radii and the `(n_perm, n)` distances of the chosen
/// points to all points.
#[allow(clippy::type_complexity)]
#[pyfunction]
pub fn greedy_permutation<'py>(
    py: Python<'py>,
    x: PyReadonlyArray2<'py, f64>,
    n_perm: usize,
    distance_matrix: bool,
    metric_name: &str,
) -> PyResult<(
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
)> {
    let (n, dim) = (x.shape()[0], x.shape()[1]);
    let data = x.as_slice().map_err(bad_input)?;
    let source = if distance_matrix {
        if n != dim {
            return Err(bad_input(format!(
                "distance matrix of shape ({n}, {dim}) is not square"
            )));
        }
        PermutationSource::Full { n, full: data }
    } else {
        PermutationSource::PointCloud {
            n_points: n,
            ambient_dim: dim,
            coords: data,
            metric: metric(metric_name)?,
        }
    };
    let p = py
        .detach(|| ripser_rs::greedy_permutation(&source, n_perm))
        .map_err(ripser)?;
    let idx: Vec<i64> = p.indices.iter().map(|&i| i as i64).collect();
    let dperm =
        Array2::from_shape_vec((p.indices.len(), p.n_points), p.distances).map_err(bad_input)?;
    Ok((
        idx.into_pyarray(py),
        p.radii.into_pyarray(py),
        dperm.into_pyarray(py),
    ))
}
