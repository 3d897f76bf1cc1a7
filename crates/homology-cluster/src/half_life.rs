//! Number of clusters from H1 lifetimes: the paper's half-life rule (Algorithm 1), and a separating distance.
//!
//! Algorithm 1: sort the H1 lifetimes (`death - birth`) in descending order; start with `num_classes = 1`; for
//! each lifetime, stop if it is `< min_lifetime` or `< cutoff_ratio * previous`, otherwise count it
//! (`num_classes += 1`) and make it `previous`.
//!
//! The first (largest) lifetime has no predecessor and is tested against `min_lifetime` only. The paper's
//! pseudo-code initialises `previous_lifetime = infinity` instead, but read literally that makes the ratio test
//! `lifetime < 0.8 * inf` reject every finite lifetime, so the algorithm would always return 1; skipping the
//! ratio test for the first lifetime is the evident intent ("half-life between subsequent lifetimes").
//!
//! Essential bars (`death = +inf`, possible when the filtration is cut at a threshold below their death) have
//! lifetime `+inf`, exactly as `death - birth` gives: they are always accepted (a hole that outlives the
//! filtration is the most persistent feature there is), and since every finite lifetime is `< 0.8 * inf`, the
//! rule stops right after them. [`HalfLifeResult::n_essential`] reports how many there were so callers can warn;
//! with the default enclosing-radius threshold the Rips complex is a cone at the end of the filtration, so there
//! are none.
//!
//! Separating distance: a filtration value `r` at which every accepted bar is alive (`birth <= r < death`) and
//! every rejected bar is dead (`death <= r`). Such `r` form the interval
//! `[max(max accepted birth, max rejected death), min accepted death)`; the reported value is its start, with its
//! end; `None` when no bar is accepted or the interval is empty. In the paper's toy example this is the "> 0.3" read off the diagram: above where the short-lived
//! groups disappear, below where the long-lived ones die.

use serde::{Deserialize, Serialize};

/// Parameters of the half-life rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct HalfLifeOptions {
    /// Stop when a lifetime is below this fraction of the previous accepted one. Paper: 0.8.
    pub cutoff_ratio: f64,
    /// Stop when a lifetime is below this (in distance units). Paper: 0.1.
    pub min_lifetime: f64,
}

impl Default for HalfLifeOptions {
    fn default() -> Self {
        Self {
            cutoff_ratio: 0.8,
            min_lifetime: 0.1,
        }
    }
}

/// Result of the half-life rule.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HalfLifeResult {
    /// Number of clusters: accepted H1 bars + 1.
    pub num_clusters: usize,
    /// Indices (into the input) of the accepted bars, by decreasing lifetime.
    pub accepted: Vec<usize>,
    /// All lifetimes, sorted descending.
    pub lifetimes_desc: Vec<f64>,
    /// A lifetime that separates the accepted bars (lifetime `> cut`) from the rejected ones (`<= cut`): the
    /// midpoint between the smallest accepted and the largest rejected lifetime, or `min_lifetime` when one side
    /// is empty (or the smallest accepted one is infinite). Drawn as the rule's line in the persistence diagram.
    pub cut_lifetime: f64,
    /// Smallest separating distance (see the module docs), if any.
    pub separating_distance: Option<f64>,
    /// End of the interval of separating distances: `[separating_distance, separating_end)`.
    pub separating_end: Option<f64>,
    /// Number of essential (infinite) H1 bars in the input.
    pub n_essential: usize,
}

/// Applies the half-life rule to H1 bars `(birth, death)` (death `+inf` for essential bars).
///
/// NaN values sort last (as the smallest lifetimes) and are never accepted; the pipeline never passes them.
///
/// ```
/// use homology_cluster::{half_life, HalfLifeOptions};
/// // Two persistent holes (lifetimes 1.0 and 0.9) and noise.
/// let h1 = [(0.1, 1.1), (0.2, 0.25), (0.0, 0.9), (0.3, 0.32)];
/// let r = half_life(&h1, &HalfLifeOptions::default());
/// assert_eq!(r.num_clusters, 3);
/// assert_eq!(r.accepted, vec![0, 2]);
/// // Both long bars are alive and both short ones dead on [0.32, 0.9).
/// assert_eq!(r.separating_distance, Some(0.32));
/// assert_eq!(r.separating_end, Some(0.9));
/// ```
pub fn half_life(h1: &[(f64, f64)], opts: &HalfLifeOptions) -> HalfLifeResult {
    let lifetime = |k: usize| h1[k].1 - h1[k].0;
    let mut order: Vec<usize> = (0..h1.len()).collect();
    // Descending by lifetime, NaN last, ties by index (stable).
    order.sort_by(|&a, &b| {
        let (la, lb) = (lifetime(a), lifetime(b));
        match (la.is_nan(), lb.is_nan()) {
            (true, true) => std::cmp::Ordering::Equal,
            (true, false) => std::cmp::Ordering::Greater,
            (false, true) => std::cmp::Ordering::Less,
            (false, false) => lb.total_cmp(&la),
        }
    });
    let lifetimes_desc: Vec<f64> = order.iter().map(|&k| lifetime(k)).collect();
    let mut accepted = Vec::new();
    let mut previous: Option<f64> = None;
    for (&k, &l) in order.iter().zip(&lifetimes_desc) {
        let below_ratio = previous.is_some_and(|p| l < opts.cutoff_ratio * p);
        if l.is_nan() || l < opts.min_lifetime || below_ratio {
            break;
        }
        accepted.push(k);
        previous = Some(l);
    }
    let n_acc = accepted.len();
    let smallest_accepted = lifetimes_desc[..n_acc].last().copied();
    let largest_rejected = lifetimes_desc.get(n_acc).copied().filter(|l| !l.is_nan());
    let cut_lifetime = match (smallest_accepted, largest_rejected) {
        (Some(a), Some(r)) if a.is_finite() => 0.5 * (a + r),
        _ => opts.min_lifetime,
    };
    let (separating_distance, separating_end) = separating(h1, &accepted);
    HalfLifeResult {
        num_clusters: n_acc + 1,
        accepted,
        lifetimes_desc,
        cut_lifetime,
        separating_distance,
        separating_end,
        n_essential: h1.iter().filter(|b| b.1 == f64::INFINITY).count(),
    }
}

fn separating(h1: &[(f64, f64)], accepted: &[usize]) -> (Option<f64>, Option<f64>) {
    if accepted.is_empty() {
        return (None, None);
    }
    let mut is_acc = vec![false; h1.len()];
    for &k in accepted {
        is_acc[k] = true;
    }
    let lo = accepted
        .iter()
        .map(|&k| h1[k].0)
        .fold(f64::NEG_INFINITY, f64::max);
    let hi = accepted
        .iter()
        .map(|&k| h1[k].1)
        .fold(f64::INFINITY, f64::min);
    let rejected_dead = h1
        .iter()
        .zip(&is_acc)
        .filter(|(_, a)| !**a)
        .map(|(b, _)| b.1)
        .fold(f64::NEG_INFINITY, f64::max);
    let r = lo.max(rejected_dead);
    if r < hi {
        (Some(r), Some(hi))
    } else {
        (None, None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_bars_is_one_cluster() {
        let r = half_life(&[], &HalfLifeOptions::default());
        assert_eq!(r.num_clusters, 1);
        assert_eq!(r.separating_distance, None);
        assert_eq!(r.cut_lifetime, 0.1);
    }

    #[test]
    fn ratio_stops_the_count() {
        // Lifetimes 1.0, 0.85 (accepted: >= 0.8), 0.6 (< 0.68: stop), 0.59.
        let h1 = [(0.0, 1.0), (0.0, 0.85), (0.0, 0.6), (0.0, 0.59)];
        let r = half_life(&h1, &HalfLifeOptions::default());
        assert_eq!(r.num_clusters, 3);
        assert!((r.cut_lifetime - 0.725).abs() < 1e-12);
        // All born at 0 and the rejected ones alive until 0.6: separated on [0.6, 0.85).
        assert_eq!(r.separating_distance, Some(0.6));
        assert_eq!(r.separating_end, Some(0.85));
    }

    #[test]
    fn min_lifetime_stops_the_count() {
        let h1 = [(0.0, 0.09), (0.0, 0.085)];
        let r = half_life(&h1, &HalfLifeOptions::default());
        assert_eq!(r.num_clusters, 1);
        assert!(r.accepted.is_empty());
    }

    #[test]
    fn essential_bars_are_accepted_and_stop_the_rule() {
        let h1 = [(0.5, f64::INFINITY), (0.1, 2.0), (0.2, f64::INFINITY)];
        let r = half_life(&h1, &HalfLifeOptions::default());
        assert_eq!(r.num_clusters, 3);
        assert_eq!(r.accepted, vec![0, 2]);
        assert_eq!(r.n_essential, 2);
        assert_eq!(r.cut_lifetime, 0.1);
        // The finite rejected bar [0.1, 2) is alive from 0.5 until 2: separated on [2, inf).
        assert_eq!(r.separating_distance, Some(2.0));
        assert_eq!(r.separating_end, Some(f64::INFINITY));
    }

    #[test]
    fn no_separating_distance_when_a_rejected_bar_outlives_an_accepted_one() {
        // Accepted [0, 1); rejected [0.2, 1.05) (lifetime 0.85 < 0.8 * 1.0? no: 0.85 >= 0.8 -> accepted).
        // Use a ratio that rejects it.
        let opts = HalfLifeOptions {
            cutoff_ratio: 0.9,
            min_lifetime: 0.1,
        };
        let h1 = [(0.0, 1.0), (0.2, 1.05)];
        let r = half_life(&h1, &opts);
        assert_eq!(r.num_clusters, 2);
        assert_eq!(r.separating_distance, None);
    }
}
