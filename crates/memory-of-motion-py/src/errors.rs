//! Library errors as Python exceptions.

use pyo3::exceptions::{PyMemoryError, PyOSError, PyValueError};
use pyo3::{PyErr, create_exception};

create_exception!(
    _native,
    MemoryOfMotionError,
    PyValueError,
    "Bad input to memory_of_motion (a ValueError), with the message the `mom` command line gives."
);

/// A bad-input error with the library's message.
pub(crate) fn bad_input(message: impl std::fmt::Display) -> PyErr {
    MemoryOfMotionError::new_err(message.to_string())
}

/// A `ripser-rs` error: a refused memory estimate is a `MemoryError`, anything else bad input.
pub(crate) fn ripser(e: ripser_rs::RipserError) -> PyErr {
    match e {
        ripser_rs::RipserError::MemoryCap { .. }
        | ripser_rs::RipserError::ReductionMemoryCap { .. }
        | ripser_rs::RipserError::Allocation { .. } => PyMemoryError::new_err(e.to_string()),
        e => bad_input(e),
    }
}

/// A `memory-of-motion` error: files are `OSError`s, anything else bad input.
pub(crate) fn mom(e: memory_of_motion::MomError) -> PyErr {
    use memory_of_motion::MomError;
    match &e {
        MomError::Io { .. } => PyOSError::new_err(e.to_string()),
        MomError::Model(moe::MoeError::Io { .. }) => PyOSError::new_err(e.to_string()),
        _ => bad_input(e),
    }
}

/// A `homology-cluster` error.
pub(crate) fn cluster(e: homology_cluster::HomologyClusterError) -> PyErr {
    bad_input(e)
}

/// A `traj-distance` error.
pub(crate) fn distance(e: traj_distance::TrajDistanceError) -> PyErr {
    bad_input(e)
}

/// Checks that every value is finite, naming the first that is not.
pub(crate) fn check_finite(what: &str, values: &[f64]) -> Result<(), PyErr> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(bad_input(format!(
            "{what}: entry {i} is {}; values must be finite",
            values[i]
        ))),
    }
}
