//! The error type of this crate.

/// Errors raised when building a system or its problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DynamicsError {
    /// A physical parameter is out of its range.
    #[error("invalid parameter {name} = {value}: {why}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is required.
        why: &'static str,
    },
    /// The problem could not be assembled (e.g. a start state of the wrong dimension).
    #[error(transparent)]
    Problem(#[from] ocp_core::OcpError),
}

pub(crate) fn positive(name: &'static str, value: f64) -> Result<(), DynamicsError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(DynamicsError::InvalidParameter {
            name,
            value,
            why: "must be positive and finite",
        })
    }
}

pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<(), DynamicsError> {
    if value >= 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(DynamicsError::InvalidParameter {
            name,
            value,
            why: "must be non-negative and finite",
        })
    }
}
