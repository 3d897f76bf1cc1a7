//! The error type of this crate.

/// Errors raised while building or validating an optimal control problem or an initial guess.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OcpError {
    /// A vector or matrix has the wrong length.
    #[error("{what}: expected dimension {expected}, got {got}")]
    Dimension {
        /// What was being checked (e.g. `"x0"`, `"us[3]"`).
        what: String,
        /// The dimension the problem requires.
        expected: usize,
        /// The dimension given.
        got: usize,
    },
    /// A value is NaN or infinite.
    #[error("{what}[{index}] is not finite ({value})")]
    NonFinite {
        /// What was being checked (e.g. `"x0"`, `"us[3]"`).
        what: String,
        /// Index of the offending entry.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A lower bound is above its upper bound, or a bound is NaN.
    #[error("control bound {index}: lower bound {lower} is not <= upper bound {upper}")]
    InvalidBounds {
        /// Index of the control entry.
        index: usize,
        /// The lower bound.
        lower: f64,
        /// The upper bound.
        upper: f64,
    },
    /// A problem needs at least one running knot.
    #[error("a problem needs at least one running knot")]
    EmptyHorizon,
    /// Models along the horizon disagree on a dimension.
    #[error("running model {knot}: {what}")]
    InconsistentModel {
        /// The knot of the offending model.
        knot: usize,
        /// What disagrees.
        what: String,
    },
    /// A finite-difference step must be positive and finite.
    #[error("finite-difference step must be positive and finite, got {0}")]
    InvalidStep(f64),
}
