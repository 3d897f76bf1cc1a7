//! Single-linkage agglomerative clustering on a precomputed distance matrix, via a minimum spanning tree.
//!
//! Single linkage merges, at each step, the two clusters with the smallest distance between any two of their
//! members. Its dendrogram is the minimum spanning tree (MST) of the complete graph: cutting the `k - 1` longest
//! MST edges leaves exactly the `k` clusters that single linkage has when `k` remain. The MST is built with Prim's
//! algorithm on the dense matrix in O(N^2) time and O(N) extra memory.
//!
//! Ties: Prim picks the smallest index among equally close vertices; among MST edges of equal length, the one
//! added later by Prim is cut first. Without ties the partition is unique and equals scikit-learn's
//! `AgglomerativeClustering(n_clusters=k, linkage="single", metric="precomputed")` (up to label names).
//!
//! Labels are numbered by first appearance: item 0 has label 0, the next item not in cluster 0 gets label 1, and
//! so on.

use serde::Serialize;
use traj_distance::CondensedMatrix;

use crate::error::HomologyClusterError;

/// One edge of the minimum spanning tree.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MstEdge {
    /// The vertex already in the tree.
    pub from: usize,
    /// The vertex it brought in.
    pub to: usize,
    /// Its length.
    pub distance: f64,
}

/// Result of [`single_linkage`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SingleLinkage {
    /// Cluster label of each item, numbered by first appearance.
    pub labels: Vec<usize>,
    /// Number of clusters (`k`, capped to `N`).
    pub num_clusters: usize,
    /// MST edges in the order Prim added them.
    pub mst: Vec<MstEdge>,
    /// Length of the shortest removed MST edge (the merge height that `k` clusters stop short of); `None` for
    /// `k = 1`.
    pub cut_distance: Option<f64>,
    /// Human-readable warnings (e.g. `k > N` capped).
    pub warnings: Vec<String>,
}

/// Clusters the `N` items of the precomputed symmetric distance matrix `d` into `k >= 1` clusters.
///
/// `k > N` is capped to `N` (each item alone) with a warning in the result. NaN distances are an error naming
/// the entry; `+inf` is allowed (never merged before finite distances).
///
/// ```
/// use homology_cluster::single_linkage;
/// use traj_distance::CondensedMatrix;
/// // Items 0, 1 close; 2, 3 close; the groups far apart. Condensed order: (1,0), (2,0), (2,1), (3,0), (3,1), (3,2).
/// let d = CondensedMatrix::from_vec(4, vec![0.1, 5.0, 5.1, 5.2, 5.3, 0.2]).unwrap();
/// let r = single_linkage(&d, 2).unwrap();
/// assert_eq!(r.labels, vec![0, 0, 1, 1]);
/// assert_eq!(r.cut_distance, Some(5.0));
/// ```
pub fn single_linkage(
    d: &CondensedMatrix<f64>,
    k: usize,
) -> Result<SingleLinkage, HomologyClusterError> {
    let n = d.n();
    if k == 0 {
        return Err(HomologyClusterError::InvalidOption {
            name: "num_clusters",
            reason: "must be >= 1".into(),
        });
    }
    if let Some(index) = d.as_slice().iter().position(|v| v.is_nan()) {
        // Invert index = i (i - 1) / 2 + j.
        let i = (1..n).find(|&i| i * (i + 1) / 2 > index).unwrap_or(0);
        let j = index - i * i.saturating_sub(1) / 2;
        return Err(HomologyClusterError::NanDistance { index, i, j });
    }
    let mut warnings = Vec::new();
    let k_eff = if k > n {
        warnings.push(format!(
            "{k} clusters requested for {n} items: capped to {n}"
        ));
        n
    } else {
        k
    };
    let mst = prim(d);
    // Cut the k - 1 longest edges: order edges by (distance desc, Prim order desc).
    let mut by_len: Vec<usize> = (0..mst.len()).collect();
    by_len.sort_by(|&a, &b| mst[b].distance.total_cmp(&mst[a].distance).then(b.cmp(&a)));
    let mut cut = vec![false; mst.len()];
    for &e in by_len.iter().take(k_eff.saturating_sub(1)) {
        cut[e] = true;
    }
    let cut_distance = by_len
        .get(..k_eff.saturating_sub(1))
        .and_then(|c| c.last())
        .map(|&e| mst[e].distance);
    // Components of the kept forest.
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for (e, edge) in mst.iter().enumerate() {
        if !cut[e] {
            let (a, b) = (find(&mut parent, edge.from), find(&mut parent, edge.to));
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut label_of_root = vec![usize::MAX; n];
    let mut labels = vec![0; n];
    let mut next = 0;
    for (x, label) in labels.iter_mut().enumerate() {
        let r = find(&mut parent, x);
        if label_of_root[r] == usize::MAX {
            label_of_root[r] = next;
            next += 1;
        }
        *label = label_of_root[r];
    }
    Ok(SingleLinkage {
        labels,
        num_clusters: next,
        mst,
        cut_distance,
        warnings,
    })
}

/// Prim's MST from vertex 0 on the dense matrix; ties pick the smallest vertex index.
fn prim(d: &CondensedMatrix<f64>) -> Vec<MstEdge> {
    let n = d.n();
    let mut in_tree = vec![false; n];
    let mut best = vec![f64::INFINITY; n];
    let mut from = vec![0usize; n];
    let mut edges = Vec::with_capacity(n.saturating_sub(1));
    if n == 0 {
        return edges;
    }
    let mut current = 0;
    in_tree[0] = true;
    for _ in 1..n {
        // Relax from the vertex just added (row access through the condensed layout).
        let row = d.row(current);
        for (v, &dv) in row.iter().enumerate() {
            if !in_tree[v] && dv < best[v] {
                best[v] = dv;
                from[v] = current;
            }
        }
        for v in current + 1..n {
            if !in_tree[v] {
                let dv = d.get(v, current);
                if dv < best[v] {
                    best[v] = dv;
                    from[v] = current;
                }
            }
        }
        // Pick the closest vertex outside the tree (smallest index on ties; +inf edges still connect).
        let mut next = usize::MAX;
        let mut next_d = f64::INFINITY;
        for v in 0..n {
            if !in_tree[v] && (next == usize::MAX || best[v] < next_d) {
                next = v;
                next_d = best[v];
            }
        }
        in_tree[next] = true;
        edges.push(MstEdge {
            from: from[next],
            to: next,
            distance: next_d,
        });
        current = next;
    }
    edges
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_above_n_is_capped_with_a_warning() {
        let d = CondensedMatrix::from_vec(3, vec![1.0, 2.0, 3.0]).unwrap();
        let r = single_linkage(&d, 5).unwrap();
        assert_eq!(r.labels, vec![0, 1, 2]);
        assert_eq!(r.num_clusters, 3);
        assert_eq!(r.warnings.len(), 1);
        assert!(single_linkage(&d, 0).is_err());
    }

    #[test]
    fn nan_is_named() {
        let d = CondensedMatrix::from_vec(3, vec![1.0, 2.0, f64::NAN]).unwrap();
        match single_linkage(&d, 2) {
            Err(HomologyClusterError::NanDistance {
                index: 2,
                i: 2,
                j: 1,
            }) => {}
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn chain_is_cut_at_its_longest_link() {
        // Points on a line at 0, 1, 3, 3.5: gaps 1, 2, 0.5.
        let x = [0.0f64, 1.0, 3.0, 3.5];
        let mut v = Vec::new();
        for i in 1..4 {
            for j in 0..i {
                v.push((x[i] - x[j]).abs());
            }
        }
        let d = CondensedMatrix::from_vec(4, v).unwrap();
        assert_eq!(single_linkage(&d, 2).unwrap().labels, vec![0, 0, 1, 1]);
        assert_eq!(single_linkage(&d, 3).unwrap().labels, vec![0, 1, 2, 2]);
        assert_eq!(single_linkage(&d, 1).unwrap().labels, vec![0, 0, 0, 0]);
        assert_eq!(single_linkage(&d, 1).unwrap().cut_distance, None);
    }
}
