//! The crate's single error type.

use std::path::PathBuf;

/// Everything that can go wrong in this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MoeError {
    /// A hyper-parameter is out of its valid range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParam {
        /// Name of the parameter.
        name: &'static str,
        /// Why it was refused.
        reason: String,
    },
    /// An input has the wrong size.
    #[error("dimension mismatch in {what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// What was being checked.
        what: &'static str,
        /// The size that was expected.
        expected: usize,
        /// The size that was given.
        got: usize,
    },
    /// A NaN or infinite value was found in an input.
    #[error("non-finite value {value} in {what} at row {row}, column {col}")]
    NonFinite {
        /// Which input held the value.
        what: &'static str,
        /// Row (sample) index of the value.
        row: usize,
        /// Column (feature) index of the value.
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// A dataset with no samples (or no features) was given.
    #[error("empty dataset: {what}")]
    EmptyDataset {
        /// Which dataset was empty.
        what: &'static str,
    },
    /// A cluster label in `0..n_clusters` has no samples.
    #[error("cluster {cluster} has no samples (labels must cover 0..{n_clusters} without gaps)")]
    EmptyCluster {
        /// The label without samples.
        cluster: usize,
        /// Number of clusters implied by the largest label.
        n_clusters: usize,
    },
    /// A dataset is too small for the requested operation (e.g. the validation split).
    #[error("too few samples for {what}: need at least {needed}, got {got}")]
    TooFewSamples {
        /// What needed the samples.
        what: &'static str,
        /// Minimum number of samples.
        needed: usize,
        /// Number of samples given.
        got: usize,
    },
    /// A class label is out of range.
    #[error("label {label} at sample {index} is out of range for {n_classes} classes")]
    InvalidLabel {
        /// Index of the sample.
        index: usize,
        /// The label.
        label: usize,
        /// Number of classes.
        n_classes: usize,
    },
    /// The training loss became NaN or infinite.
    #[error("training of {model} diverged: non-finite loss at epoch {epoch}")]
    Diverged {
        /// Name of the model being trained.
        model: String,
        /// Epoch (0-based) at which the loss became non-finite.
        epoch: usize,
    },
    /// Reading or writing a file failed.
    #[error("i/o error on {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A file is not a model file of this crate (wrong format name or unreadable header).
    #[error("{path} is not a moe model file: {reason}")]
    NotAModelFile {
        /// The file.
        path: PathBuf,
        /// What was wrong.
        reason: String,
    },
    /// A model file was written by another version of the format.
    #[error("{path} has model-file version {found}, this build reads version {supported}")]
    VersionMismatch {
        /// The file.
        path: PathBuf,
        /// Version found in the file.
        found: u32,
        /// Version this build understands.
        supported: u32,
    },
    /// A model file holds a model of another kind (e.g. a KNN regressor where a mixture was expected).
    #[error("{path} holds a model of kind `{found}`, expected `{expected}`")]
    KindMismatch {
        /// The file.
        path: PathBuf,
        /// Kind that was expected.
        expected: String,
        /// Kind found in the file.
        found: String,
    },
    /// A model file was trained for another system.
    #[error("{path} holds a model for system `{found}`, expected `{expected}`")]
    SystemMismatch {
        /// The file.
        path: PathBuf,
        /// System that was expected.
        expected: String,
        /// System named in the file.
        found: String,
    },
    /// A model file is shorter than its header says.
    #[error("{path} is truncated: header announces {expected} payload bytes, found {found}")]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Payload length announced in the header.
        expected: u64,
        /// Payload bytes present.
        found: u64,
    },
    /// A model file's payload does not match its checksum or cannot be decoded.
    #[error("{path} is corrupt: {reason}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What was wrong.
        reason: String,
    },
    /// Encoding a model failed.
    #[error("cannot encode model: {reason}")]
    Encode {
        /// What went wrong.
        reason: String,
    },
}

/// Check that every value is finite; the error names the first offending `(row, col)`.
pub(crate) fn check_finite(what: &'static str, data: &[f64], cols: usize) -> Result<(), MoeError> {
    match data.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => {
            let cols = cols.max(1);
            Err(MoeError::NonFinite {
                what,
                row: i / cols,
                col: i % cols,
                value: data[i],
            })
        }
    }
}

/// Check that a slice has the expected length.
pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<(), MoeError> {
    if expected == got {
        Ok(())
    } else {
        Err(MoeError::DimensionMismatch {
            what,
            expected,
            got,
        })
    }
}
