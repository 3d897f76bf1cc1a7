//! The local rayon pool.

use crate::error::TrajDistanceError;

/// Builds a local pool of `n_threads >= 1` threads.
pub(crate) fn local_pool(n_threads: usize) -> Result<rayon::ThreadPool, TrajDistanceError> {
    if n_threads == 0 {
        return Err(TrajDistanceError::InvalidOption {
            name: "n_threads",
            reason: "must be >= 1".into(),
        });
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n_threads)
        .build()
        .map_err(|e| TrajDistanceError::ThreadPool(e.to_string()))
}
