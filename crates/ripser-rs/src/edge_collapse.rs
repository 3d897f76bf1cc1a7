//! Edge collapse pre-pass (placeholder: returns the edges unchanged).

use crate::value::Value;

/// Returns a reduced edge list with the same flag-filtration persistence.
pub(crate) fn collapse_edges<V: Value>(
    _n: usize,
    edges: Vec<(usize, usize, V)>,
    _threads: usize,
) -> Vec<(usize, usize, V)> {
    edges
}
