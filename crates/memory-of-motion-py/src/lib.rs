//! # memory-of-motion-py: the Python package `memory_of_motion`
//!
//! Scope: conversions and errors between numpy / Python and the workspace's libraries, nothing else (no
//! algorithm lives here). The extension module `memory_of_motion._native` holds:
//! - the persistent homology of `ripser-rs` on dense and sparse distance matrices, the greedy permutation
//!   and point-cloud distances ([`rips`]): the Python wrapper `memory_of_motion.ripser` gives them
//!   ripser.py's signature and return dictionary;
//! - the segment distance matrix, the pairwise trajectory distance and the whole clustering of
//!   `homology-cluster` on `(N, T, D)` arrays ([`trajectories`]);
//! - the warm-start models of `memory-of-motion` (mixture of experts, MLP and KNN baselines) fitted on
//!   arrays, predicting `(xs, us)`, saved and loaded in the files `mom` reads ([`models`]);
//! - one solve of a built-in problem family with Box-FDDP ([`solve`]).
//!
//! Long computations release the GIL. Every library error becomes a Python exception: `ValueError` (the
//! `MemoryOfMotionError` subclass) for bad input with the message the command line prints, `OSError` for
//! files, `MemoryError` for a refused memory estimate. The crate is built by maturin
//! (`pip install crates/memory-of-motion-py`) and tested from Python (`tests/`, pytest); `docs/python.md`
//! walks through it.

mod errors;
pub mod models;
pub mod rips;
pub mod solve;
pub mod trajectories;

use pyo3::prelude::*;

/// The extension module `memory_of_motion._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add(
        "MemoryOfMotionError",
        m.py().get_type::<errors::MemoryOfMotionError>(),
    )?;
    m.add_function(wrap_pyfunction!(rips::rips_dense, m)?)?;
    m.add_function(wrap_pyfunction!(rips::rips_sparse, m)?)?;
    m.add_function(wrap_pyfunction!(rips::point_cloud_distances, m)?)?;
    m.add_function(wrap_pyfunction!(rips::greedy_permutation, m)?)?;
    m.add_function(wrap_pyfunction!(trajectories::segment_distance_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(trajectories::trajectory_distances, m)?)?;
    m.add_function(wrap_pyfunction!(trajectories::cluster_trajectories, m)?)?;
    m.add_function(wrap_pyfunction!(solve::solve, m)?)?;
    m.add_function(wrap_pyfunction!(solve::families, m)?)?;
    m.add_class::<models::WarmStartModel>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
