//! The half-life rule against a direct transcription of Algorithm 1, and the separating distance's definition.

use homology_cluster::{HalfLifeOptions, half_life};
use proptest::prelude::*;

/// Algorithm 1, line by line (the first lifetime has no predecessor: see the module docs on why).
fn algorithm1(h1: &[(f64, f64)], cutoff_ratio: f64, min_lifetime: f64) -> usize {
    let mut num_classes = 1;
    let mut lifetimes: Vec<f64> = h1.iter().map(|(b, d)| d - b).collect();
    lifetimes.sort_by(|a, b| b.partial_cmp(a).unwrap());
    let mut previous_lifetime: Option<f64> = None;
    for lifetime in lifetimes {
        let ratio_stop = match previous_lifetime {
            Some(p) => lifetime < cutoff_ratio * p,
            None => false,
        };
        if lifetime < min_lifetime || ratio_stop {
            return num_classes;
        } else {
            num_classes += 1;
            previous_lifetime = Some(lifetime);
        }
    }
    num_classes
}

fn bars() -> impl Strategy<Value = Vec<(f64, f64)>> {
    prop::collection::vec(
        (
            0.0..2.0f64,
            prop_oneof![
                4 => 0.0..2.0f64,
                1 => prop::sample::select(vec![0.1, 0.5, 1.0, f64::INFINITY]),
            ],
        )
            .prop_map(|(b, l)| (b, b + l)),
        0..25,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn matches_algorithm_1(h1 in bars(), cutoff in 0.3..1.0f64, min_l in 0.0..0.6f64) {
        let opts = HalfLifeOptions { cutoff_ratio: cutoff, min_lifetime: min_l };
        let r = half_life(&h1, &opts);
        prop_assert_eq!(r.num_clusters, algorithm1(&h1, cutoff, min_l));
        prop_assert_eq!(r.accepted.len() + 1, r.num_clusters);
        // The accepted bars are the longest ones.
        let acc_min = r.accepted.iter().map(|&k| h1[k].1 - h1[k].0).fold(f64::INFINITY, f64::min);
        for (k, b) in h1.iter().enumerate() {
            if !r.accepted.contains(&k) {
                prop_assert!(b.1 - b.0 <= acc_min);
            }
        }
        // The cut line separates them (when both sides are finite and non-empty).
        if !r.accepted.is_empty() && acc_min.is_finite() && r.accepted.len() < h1.len() {
            for (k, b) in h1.iter().enumerate() {
                let l = b.1 - b.0;
                if r.accepted.contains(&k) {
                    prop_assert!(l >= r.cut_lifetime);
                } else {
                    prop_assert!(l <= r.cut_lifetime);
                }
            }
        }
    }

    #[test]
    fn separating_distance_definition(h1 in bars(), cutoff in 0.3..1.0f64) {
        let opts = HalfLifeOptions { cutoff_ratio: cutoff, min_lifetime: 0.05 };
        let r = half_life(&h1, &opts);
        let ok_at = |x: f64| {
            !r.accepted.is_empty()
                && h1.iter().enumerate().all(|(k, b)| {
                    if r.accepted.contains(&k) { b.0 <= x && x < b.1 } else { b.1 <= x }
                })
        };
        // Candidates: every birth and death (the feasible set is an interval starting at one of them).
        let candidates: Vec<f64> = h1.iter().flat_map(|b| [b.0, b.1]).filter(|v| v.is_finite()).collect();
        match r.separating_distance {
            Some(x) => {
                prop_assert!(ok_at(x));
                // Smallest: no candidate below it works.
                for &c in &candidates {
                    if c < x {
                        prop_assert!(!ok_at(c));
                    }
                }
                let end = r.separating_end.unwrap();
                prop_assert!(end > x);
                if end.is_finite() {
                    prop_assert!(!ok_at(end));
                }
            }
            None => {
                for &c in &candidates {
                    prop_assert!(!ok_at(c), "r = {} separates", c);
                }
            }
        }
    }
}
