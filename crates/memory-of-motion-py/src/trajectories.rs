//! Trajectory distances and clustering on `(N, T, D)` float64 arrays (the authors' layout), with the
//! options of `homology_cluster::ClusterOptions` as keywords.

use homology_cluster::{ClusterOptions, ClusterReport};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use traj_distance::{JoinMode, Preprocess, Trajectories};

use crate::errors::{bad_input, check_finite, cluster, distance};

/// The keywords [`options`] accepts.
pub const OPTION_NAMES: [&str; 19] = [
    "dims",
    "weights",
    "resample",
    "knot_stride",
    "simplify",
    "join_starts",
    "join_ends",
    "join_rel_tolerance",
    "join_tolerance",
    "filtration_trajectory_stride",
    "filtration_knot_stride",
    "cutoff_ratio",
    "min_lifetime",
    "max_dim",
    "threshold",
    "collapse",
    "n_threads",
    "memory_cap_mb",
    "max_matrix_mb",
];

fn join_mode(key: &str, v: &Bound<'_, PyAny>) -> PyResult<JoinMode> {
    if let Ok(b) = v.extract::<bool>() {
        return Ok(if b { JoinMode::Yes } else { JoinMode::No });
    }
    match v.extract::<String>()?.as_str() {
        "auto" => Ok(JoinMode::Auto),
        "yes" => Ok(JoinMode::Yes),
        "no" => Ok(JoinMode::No),
        other => Err(bad_input(format!(
            "{key} = {other:?}: must be \"auto\", \"yes\" or \"no\" (or True / False)"
        ))),
    }
}

fn megabytes(key: &str, v: &Bound<'_, PyAny>) -> PyResult<u64> {
    let mb: f64 = v.extract()?;
    if !(mb.is_finite() && mb > 0.0) {
        return Err(bad_input(format!(
            "{key} = {mb}: must be a positive number of megabytes"
        )));
    }
    Ok((mb * 1024.0 * 1024.0) as u64)
}

/// The library's default [`ClusterOptions`] with the given keywords applied (`None` values keep the
/// default); an unknown keyword is refused with the list of known ones, and the result is checked.
pub fn options(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<ClusterOptions> {
    let mut o = ClusterOptions::default();
    let mut pre = Preprocess::new();
    let Some(kwargs) = kwargs else {
        return Ok(o);
    };
    for (k, v) in kwargs.iter() {
        let key: String = k.extract()?;
        if v.is_none() {
            continue;
        }
        let wrap = |e: PyErr| bad_input(format!("option {key}: {e}"));
        match key.as_str() {
            "dims" => pre = pre.dims(v.extract().map_err(wrap)?),
            "weights" => pre = pre.weights(v.extract().map_err(wrap)?),
            "resample" => pre = pre.resample(v.extract().map_err(wrap)?),
            "knot_stride" => pre = pre.knot_stride(v.extract().map_err(wrap)?),
            "simplify" => pre = pre.simplify(v.extract().map_err(wrap)?),
            "join_starts" => o.distance.join_starts = join_mode(&key, &v)?,
            "join_ends" => o.distance.join_ends = join_mode(&key, &v)?,
            "join_rel_tolerance" => o.distance.join_rel_tolerance = v.extract().map_err(wrap)?,
            "join_tolerance" => o.join_tolerance = Some(v.extract().map_err(wrap)?),
            "filtration_trajectory_stride" => {
                o.filtration_trajectory_stride = v.extract().map_err(wrap)?
            }
            "filtration_knot_stride" => o.filtration_knot_stride = v.extract().map_err(wrap)?,
            "cutoff_ratio" => o.half_life.cutoff_ratio = v.extract().map_err(wrap)?,
            "min_lifetime" => o.half_life.min_lifetime = v.extract().map_err(wrap)?,
            "max_dim" => o.max_dim = v.extract().map_err(wrap)?,
            "threshold" => o.threshold = Some(v.extract().map_err(wrap)?),
            "collapse" => o.collapse = v.extract().map_err(wrap)?,
            "n_threads" => o.distance.n_threads = v.extract().map_err(wrap)?,
            "memory_cap_mb" => o.persistence_memory_cap_bytes = Some(megabytes(&key, &v)?),
            "max_matrix_mb" => o.distance.max_bytes = megabytes(&key, &v)?,
            other => {
                return Err(bad_input(format!(
                    "unknown option {other:?}; the options are: {}",
                    OPTION_NAMES.join(", ")
                )));
            }
        }
    }
    o.preprocess = pre;
    o.check().map_err(cluster)?;
    Ok(o)
}

/// The trajectories of an `(N, T, D)` array, checked (finite, at least 2 trajectories of 2 knots).
fn trajectories<'a>(data: &'a [f64], shape: &[usize]) -> PyResult<Trajectories<'a>> {
    check_finite("trajectories", data)?;
    Trajectories::new(data, shape[0], shape[1], shape[2]).map_err(distance)
}

fn square(n: usize, get: impl Fn(usize, usize) -> f64) -> Array2<f64> {
    let mut m = Array2::<f64>::zeros((n, n));
    for i in 1..n {
        for j in 0..i {
            let d = get(i, j);
            m[[i, j]] = d;
            m[[j, i]] = d;
        }
    }
    m
}

/// The `(S, S)` distance matrix of all segments of all (preprocessed) trajectories, post-processed for
/// time series (consecutive segments at 0, shared starts and ends joined), in float64 or computed in
/// float32 (`float32=True`, as the clustering computes it).
#[pyfunction]
#[pyo3(signature = (trajectories, float32, options=None))]
pub fn segment_distance_matrix<'py>(
    py: Python<'py>,
    trajectories: PyReadonlyArray3<'py, f64>,
    float32: bool,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let o = self::options(options)?;
    let shape = trajectories.shape().to_vec();
    let data = trajectories.as_slice().map_err(bad_input)?;
    let t = self::trajectories(data, &shape)?;
    let m = py.detach(|| -> PyResult<Array2<f64>> {
        let p = o.preprocess.apply(&t).map_err(distance)?;
        let d = o.distance_options_for(&p);
        Ok(if float32 {
            let c = traj_distance::segment_distance_matrix::<f32>(&p, &d).map_err(distance)?;
            square(c.n(), |i, j| f64::from(c.get(i, j)))
        } else {
            let c = traj_distance::segment_distance_matrix::<f64>(&p, &d).map_err(distance)?;
            square(c.n(), |i, j| c.get(i, j))
        })
    })?;
    Ok(m.into_pyarray(py))
}

/// The `(N, N)` Hausdorff distance between the trajectories' segment sets (the distance single linkage
/// labels with).
#[pyfunction]
#[pyo3(signature = (trajectories, options=None))]
pub fn trajectory_distances<'py>(
    py: Python<'py>,
    trajectories: PyReadonlyArray3<'py, f64>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let o = self::options(options)?;
    let shape = trajectories.shape().to_vec();
    let data = trajectories.as_slice().map_err(bad_input)?;
    let t = self::trajectories(data, &shape)?;
    let m = py.detach(|| -> PyResult<Array2<f64>> {
        let p = o.preprocess.apply(&t).map_err(distance)?;
        let d = o.distance_options_for(&p);
        let c = traj_distance::pairwise_trajectory_distances(&p, &d).map_err(distance)?;
        Ok(square(c.n(), |i, j| c.get(i, j)))
    })?;
    Ok(m.into_pyarray(py))
}

fn bars<'py>(py: Python<'py>, b: &[(f64, f64)]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let flat: Vec<f64> = b.iter().flat_map(|&(x, y)| [x, y]).collect();
    Ok(Array2::from_shape_vec((b.len(), 2), flat)
        .map_err(bad_input)?
        .into_pyarray(py))
}

fn report_dict<'py>(py: Python<'py>, r: &ClusterReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("num_clusters", r.num_clusters)?;
    let labels: Vec<i64> = r.labels.iter().map(|&l| l as i64).collect();
    d.set_item("labels", labels.into_pyarray(py))?;
    d.set_item("h1", bars(py, &r.h1)?)?;
    d.set_item("h0", bars(py, &r.h0)?)?;
    d.set_item(
        "h1_lifetimes",
        r.half_life.lifetimes_desc.clone().into_pyarray(py),
    )?;
    d.set_item("accepted_bars", r.half_life.accepted.clone())?;
    d.set_item("cut_lifetime", r.half_life.cut_lifetime)?;
    d.set_item("separating_distance", r.separating_distance)?;
    d.set_item("linkage_cut_distance", r.linkage_cut_distance)?;
    d.set_item("n_segments", r.n_segments)?;
    d.set_item("n_filtration_trajectories", r.n_filtration_trajectories)?;
    d.set_item("n_trajectories", r.n_trajectories)?;
    d.set_item("joined_start_pairs", r.joined_start_pairs)?;
    d.set_item("joined_end_pairs", r.joined_end_pairs)?;
    let t = PyDict::new(py);
    for (k, v) in [
        ("preprocess_s", r.timings.preprocess_s),
        ("segment_matrix_s", r.timings.segment_matrix_s),
        ("persistence_s", r.timings.persistence_s),
        ("pairwise_s", r.timings.pairwise_s),
        ("linkage_s", r.timings.linkage_s),
        ("total_s", r.timings.total_s),
    ] {
        t.set_item(k, v)?;
    }
    d.set_item("timings", t)?;
    d.set_item("warnings", PyList::new(py, &r.warnings)?)?;
    Ok(d)
}

/// The whole clustering: the number of clusters from persistent H1 of the segment matrix (half-life
/// rule), labels by single linkage on the trajectory distance.
#[pyfunction]
#[pyo3(signature = (trajectories, options=None))]
pub fn cluster_trajectories<'py>(
    py: Python<'py>,
    trajectories: PyReadonlyArray3<'py, f64>,
    options: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let o = self::options(options)?;
    let shape = trajectories.shape().to_vec();
    let data = trajectories.as_slice().map_err(bad_input)?;
    let t = self::trajectories(data, &shape)?;
    let r = py
        .detach(|| homology_cluster::cluster_trajectories(&t, &o))
        .map_err(cluster)?;
    report_dict(py, &r)
}
