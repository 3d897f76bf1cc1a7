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
    /// A URDF file could not be read: malformed XML, a missing or bad attribute, an unsupported joint type,
    /// or links and joints that do not form one tree.
    #[error("URDF {element}: {message}")]
    Urdf {
        /// The element at fault, e.g. `joint "elbow" <origin>`.
        element: String,
        /// What is wrong with it.
        message: String,
    },
    /// An argument of a kinematics call has the wrong size (a configuration vector, a Jacobian matrix, a
    /// pose buffer) or indexes past the end (a link index).
    #[error("{what}: expected {expected}, got {found}")]
    Dimension {
        /// What was checked.
        what: &'static str,
        /// The size required (for an index: the number of items, which the index must be below).
        expected: usize,
        /// The size (or index) given.
        found: usize,
    },
    /// Inverse kinematics stopped short of its target: the iteration budget ran out, or the joint limits
    /// (or a singularity) left no step that brings the point closer.
    #[error(
        "inverse kinematics did not converge: {residual} m from the target after {iterations} iterations"
    )]
    IkNotConverged {
        /// The distance left between the point and its target (m).
        residual: f64,
        /// The iterations run.
        iterations: usize,
    },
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
