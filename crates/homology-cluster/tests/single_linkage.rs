//! Single linkage via the MST against brute-force agglomerative clustering.

use homology_cluster::single_linkage;
use proptest::prelude::*;
use traj_distance::CondensedMatrix;

/// O(N^3) agglomerative single linkage: merge the two closest clusters until `k` remain; labels by first
/// appearance.
fn brute_force(n: usize, d: &[f64], k: usize) -> Vec<usize> {
    let dist = |i: usize, j: usize| {
        if i > j {
            d[i * (i - 1) / 2 + j]
        } else {
            d[j * (j - 1) / 2 + i]
        }
    };
    let mut clusters: Vec<Vec<usize>> = (0..n).map(|i| vec![i]).collect();
    while clusters.len() > k.max(1) {
        let mut best = (f64::INFINITY, 0, 0);
        for a in 0..clusters.len() {
            for b in a + 1..clusters.len() {
                let mut m = f64::INFINITY;
                for &i in &clusters[a] {
                    for &j in &clusters[b] {
                        m = m.min(dist(i, j));
                    }
                }
                if m < best.0 {
                    best = (m, a, b);
                }
            }
        }
        let merged = clusters.remove(best.2);
        clusters[best.1].extend(merged);
    }
    let mut cluster_of = vec![0; n];
    for (c, members) in clusters.iter().enumerate() {
        for &i in members {
            cluster_of[i] = c;
        }
    }
    let mut relabel = vec![usize::MAX; clusters.len()];
    let mut next = 0;
    cluster_of
        .iter()
        .map(|&c| {
            if relabel[c] == usize::MAX {
                relabel[c] = next;
                next += 1;
            }
            relabel[c]
        })
        .collect()
}

/// Distinct distances: a random permutation of 1..=n(n-1)/2, scaled.
fn distinct_matrix() -> impl Strategy<Value = (usize, Vec<f64>)> {
    (2usize..28).prop_flat_map(|n| {
        let len = n * (n - 1) / 2;
        (
            Just(n),
            Just((1..=len).map(|v| v as f64 * 0.37).collect::<Vec<_>>()).prop_shuffle(),
        )
    })
}

/// Euclidean distances of random points in the plane (a metric; ties have probability 0).
fn planar_matrix() -> impl Strategy<Value = (usize, Vec<f64>)> {
    prop::collection::vec((-10.0..10.0f64, -10.0..10.0f64), 2..40).prop_map(|pts| {
        let n = pts.len();
        let mut d = Vec::new();
        for i in 1..n {
            for j in 0..i {
                d.push(((pts[i].0 - pts[j].0).powi(2) + (pts[i].1 - pts[j].1).powi(2)).sqrt());
            }
        }
        (n, d)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn matches_brute_force_on_distinct_distances((n, d) in distinct_matrix(), k in 1usize..30) {
        let m = CondensedMatrix::from_vec(n, d.clone()).unwrap();
        let r = single_linkage(&m, k).unwrap();
        prop_assert_eq!(&r.labels, &brute_force(n, &d, k.min(n)));
        prop_assert_eq!(r.num_clusters, k.min(n));
        prop_assert_eq!(r.warnings.is_empty(), k <= n);
        prop_assert_eq!(r.labels[0], 0);
    }

    #[test]
    fn matches_brute_force_on_planar_points((n, d) in planar_matrix(), k in 1usize..8) {
        let m = CondensedMatrix::from_vec(n, d.clone()).unwrap();
        let r = single_linkage(&m, k).unwrap();
        prop_assert_eq!(&r.labels, &brute_force(n, &d, k.min(n)));
        // The MST has n - 1 edges and its total length is minimal among spanning trees: check against Kruskal.
        prop_assert_eq!(r.mst.len(), n - 1);
        let mut edges: Vec<(f64, usize, usize)> = Vec::new();
        for i in 1..n {
            for j in 0..i {
                edges.push((d[i * (i - 1) / 2 + j], i, j));
            }
        }
        edges.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
        let mut parent: Vec<usize> = (0..n).collect();
        fn find(p: &mut [usize], mut x: usize) -> usize { while p[x] != x { x = p[x]; } x }
        let mut kruskal = 0.0;
        for (w, i, j) in edges {
            let (a, b) = (find(&mut parent, i), find(&mut parent, j));
            if a != b { parent[a] = b; kruskal += w; }
        }
        let prim: f64 = r.mst.iter().map(|e| e.distance).sum();
        prop_assert!((prim - kruskal).abs() <= 1e-9 * kruskal.max(1.0));
    }
}
