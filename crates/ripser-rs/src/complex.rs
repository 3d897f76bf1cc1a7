//! Filtered flag complexes the reduction runs on: a dense lower-triangular distance matrix or a
//! sparse neighbourhood graph. Both enumerate the cofacets of a simplex on the fly.

use crate::binomial::BinomialTable;
use crate::value::Value;

/// A flag complex given by its (thresholded) 1-skeleton with edge lengths.
#[allow(clippy::too_many_arguments)]
pub(crate) trait Complex<V: Value>: Sync {
    /// Number of vertices.
    fn n(&self) -> usize;
    /// Heap bytes held by the complex (counted by the memory meter).
    fn heap_bytes(&self) -> u64;
    /// Calls `f(c, d(v, c))` for every neighbour `c != v` of `v` with `d(v, c) <= thr`.
    fn for_each_neighbor<F: FnMut(usize, V)>(&self, v: usize, thr: V, mut f: F) {
        for c in 0..self.n() {
            if c != v {
                let d = self.edge_length(v, c);
                if d <= thr {
                    f(c, d);
                }
            }
        }
    }
    /// Length of the edge `{i, j}` (`i != j`), infinity if absent.
    fn edge_length(&self, i: usize, j: usize) -> V;
    /// All edges of length `<= thr` as `(length key, edge index)`, in no particular order, in a
    /// vector allocated with capacity `cap` (the caller's edge count).
    fn edge_keys(&self, thr: V, binom: &BinomialTable, cap: usize) -> Vec<(u64, u64)>;
    /// Calls `f(diameter, index, odd_sign, new_vertex)` for each cofacet of diameter `<= thr` of the
    /// simplex with vertices `verts` (strictly decreasing), diameter `diam` and index `idx`, in
    /// decreasing index order. With `only_above`, only cofacets whose new vertex exceeds `verts[0]`. Stops as soon as
    /// `f` returns `false`.
    fn for_each_cofacet<F: FnMut(V, u64, bool, usize) -> bool>(
        &self,
        verts: &[usize],
        diam: V,
        idx: u64,
        thr: V,
        binom: &BinomialTable,
        only_above: bool,
        f: F,
    );
}

/// Tracks the index bookkeeping of a cofacet enumeration: the new vertex `j` is inserted among the
/// simplex vertices (`t` of them are larger than `j`).
pub(crate) struct IndexCursor {
    pub(crate) t: usize,
    above: u64,
    below: u64,
}

impl IndexCursor {
    #[inline]
    pub(crate) fn new(idx: u64) -> Self {
        Self {
            t: 0,
            above: 0,
            below: idx,
        }
    }
    /// Moves past all simplex vertices larger than `j`; returns false if `j` is a simplex vertex.
    #[inline]
    pub(crate) fn advance(&mut self, verts: &[usize], j: usize, binom: &BinomialTable) -> bool {
        let d = verts.len() - 1;
        while self.t <= d && verts[self.t] > j {
            let v = verts[self.t];
            self.above += binom.get(v, d + 2 - self.t);
            self.below -= binom.get(v, d + 1 - self.t);
            self.t += 1;
        }
        !(self.t <= d && verts[self.t] == j)
    }
    #[inline]
    pub(crate) fn index(&self, j: usize, dim: usize, binom: &BinomialTable) -> u64 {
        self.above + binom.get(j, dim + 2 - self.t) + self.below
    }
}

/// All edges `{i, j}` (`j < i`) of length `<= thr` of a dense matrix whose row `i` below the
/// diagonal is `row(i)`, as `(length key, edge index)`.
fn lower_edge_keys<'a, V: Value + 'a, R: Fn(usize) -> &'a [V]>(
    n: usize,
    thr: V,
    binom: &BinomialTable,
    cap: usize,
    row: R,
) -> Vec<(u64, u64)> {
    let mut out = Vec::with_capacity(cap);
    for i in 1..n {
        let base = binom.get(i, 2);
        for (j, &d) in row(i).iter().enumerate() {
            if d <= thr {
                out.push((d.key(), base + j as u64));
            }
        }
    }
    out
}

/// The cofacet enumeration of a dense matrix (see [`Complex::for_each_cofacet`]), with the
/// distance `dist(j, v)` of a candidate `j` to a simplex vertex `v`: every candidate vertex from
/// the top, dropped at its first edge longer than `thr`.
#[allow(clippy::too_many_arguments)]
#[inline]
fn scan_cofacets<V: Value, D: Fn(usize, usize) -> V, F: FnMut(V, u64, bool, usize) -> bool>(
    n: usize,
    verts: &[usize],
    diam: V,
    idx: u64,
    thr: V,
    binom: &BinomialTable,
    only_above: bool,
    dist: D,
    mut f: F,
) {
    let dim = verts.len() - 1;
    let mut cur = IndexCursor::new(idx);
    let stop = if only_above { verts[0] + 1 } else { 0 };
    let mut j = n;
    while j > stop {
        j -= 1;
        if !cur.advance(verts, j, binom) {
            continue;
        }
        let mut cd = diam;
        let mut ok = true;
        for &v in verts {
            let d = dist(j, v);
            if d > cd {
                if d > thr {
                    ok = false;
                    break;
                }
                cd = d;
            }
        }
        if ok && !f(cd, cur.index(j, dim, binom), cur.t % 2 == 1, j) {
            return;
        }
    }
}

/// Dense distance matrix stored as its strict lower triangle (row `i` holds `d(i, 0..i)`).
#[derive(Debug, Clone)]
pub(crate) struct DenseLower<V> {
    n: usize,
    lower: Vec<V>,
}

impl<V: Value> DenseLower<V> {
    /// Wraps a validated lower triangle of length `n (n - 1) / 2`.
    pub(crate) fn new(n: usize, lower: Vec<V>) -> Self {
        debug_assert_eq!(lower.len(), n * n.saturating_sub(1) / 2);
        Self { n, lower }
    }
    /// `d(i, j)`, zero on the diagonal.
    #[inline]
    pub(crate) fn dist(&self, i: usize, j: usize) -> V {
        if i > j {
            self.lower[i * (i - 1) / 2 + j]
        } else if j > i {
            self.lower[j * (j - 1) / 2 + i]
        } else {
            V::ZERO
        }
    }
    /// The lower triangle.
    pub(crate) fn values(&self) -> &[V] {
        &self.lower
    }
}

impl<V: Value> Complex<V> for DenseLower<V> {
    fn n(&self) -> usize {
        self.n
    }
    fn heap_bytes(&self) -> u64 {
        (self.lower.capacity() * std::mem::size_of::<V>()) as u64
    }

    #[inline]
    fn edge_length(&self, i: usize, j: usize) -> V {
        self.dist(i, j)
    }

    fn edge_keys(&self, thr: V, binom: &BinomialTable, cap: usize) -> Vec<(u64, u64)> {
        lower_edge_keys(self.n, thr, binom, cap, |i| {
            &self.lower[i * (i - 1) / 2..i * (i - 1) / 2 + i]
        })
    }

    #[inline]
    fn for_each_cofacet<F: FnMut(V, u64, bool, usize) -> bool>(
        &self,
        verts: &[usize],
        diam: V,
        idx: u64,
        thr: V,
        binom: &BinomialTable,
        only_above: bool,
        f: F,
    ) {
        scan_cofacets(
            self.n,
            verts,
            diam,
            idx,
            thr,
            binom,
            only_above,
            |j, v| self.dist(j, v),
            f,
        );
    }
}

/// Dense distance matrix stored as full rows (`n x n`, row-major). The cofacet enumeration reads
/// the row of every simplex vertex as one contiguous stream, where the lower triangle would jump
/// to a different row for every candidate vertex; it costs twice the lower triangle's memory.
#[derive(Debug, Clone)]
pub(crate) struct DenseSquare<V> {
    n: usize,
    rows: Vec<V>,
}

impl<V: Value> DenseSquare<V> {
    /// Expands a validated lower triangle of length `n (n - 1) / 2` in place (the vector grows to
    /// `n^2` entries; no second copy of the matrix is held).
    pub(crate) fn from_lower(n: usize, mut lower: Vec<V>) -> Self {
        debug_assert_eq!(lower.len(), n * n.saturating_sub(1) / 2);
        lower.resize(n * n, V::ZERO);
        let mut rows = lower;
        // Row i of the triangle, d(i, 0..i), starts at i (i - 1) / 2 and ends at i (i + 1) / 2 <=
        // i n: moving the rows from the last to the first never overwrites a row still to move.
        for i in (1..n).rev() {
            let src = i * (i - 1) / 2;
            rows.copy_within(src..src + i, i * n);
        }
        // Diagonal and upper part by symmetry, in cache-sized blocks.
        const B: usize = 64;
        for bi in (0..n).step_by(B) {
            for bj in (bi..n).step_by(B) {
                for i in bi..(bi + B).min(n) {
                    for j in bj.max(i)..(bj + B).min(n) {
                        rows[i * n + j] = if i == j { V::ZERO } else { rows[j * n + i] };
                    }
                }
            }
        }
        Self { n, rows }
    }

    /// Matrix bytes for `n` vertices.
    pub(crate) fn bytes_for(n: usize) -> u64 {
        (n as u64) * (n as u64) * std::mem::size_of::<V>() as u64
    }

    /// Number of edges `{i, j}` of length `<= thr`.
    pub(crate) fn count_edges_below(&self, thr: V) -> usize {
        (1..self.n)
            .map(|i| {
                self.rows[i * self.n..i * self.n + i]
                    .iter()
                    .filter(|&&d| d <= thr)
                    .count()
            })
            .sum()
    }
}

impl<V: Value> Complex<V> for DenseSquare<V> {
    fn n(&self) -> usize {
        self.n
    }
    fn heap_bytes(&self) -> u64 {
        (self.rows.capacity() * std::mem::size_of::<V>()) as u64
    }

    #[inline]
    fn edge_length(&self, i: usize, j: usize) -> V {
        self.rows[i * self.n + j]
    }

    fn edge_keys(&self, thr: V, binom: &BinomialTable, cap: usize) -> Vec<(u64, u64)> {
        lower_edge_keys(self.n, thr, binom, cap, |i| {
            &self.rows[i * self.n..i * self.n + i]
        })
    }

    #[inline]
    fn for_each_cofacet<F: FnMut(V, u64, bool, usize) -> bool>(
        &self,
        verts: &[usize],
        diam: V,
        idx: u64,
        thr: V,
        binom: &BinomialTable,
        only_above: bool,
        mut f: F,
    ) {
        let n = self.n;
        let dim = verts.len() - 1;
        let mut cur = IndexCursor::new(idx);
        let stop = if only_above { verts[0] + 1 } else { 0 };
        let mut j = n;
        if let &[a, b] = verts {
            // Edges (the bulk of the work): two row streams.
            let (ra, rb) = (&self.rows[a * n..a * n + n], &self.rows[b * n..b * n + n]);
            while j > stop {
                j -= 1;
                if !cur.advance(verts, j, binom) {
                    continue;
                }
                let (da, db) = (ra[j], rb[j]);
                if da > thr || db > thr {
                    continue;
                }
                if !f(
                    diam.vmax(da).vmax(db),
                    cur.index(j, dim, binom),
                    cur.t % 2 == 1,
                    j,
                ) {
                    return;
                }
            }
            return;
        }
        scan_cofacets(
            n,
            verts,
            diam,
            idx,
            thr,
            binom,
            only_above,
            |j, v| self.rows[v * n + j],
            f,
        );
    }
}

/// Sparse neighbourhood graph: `neighbors[v]` sorted by neighbour index, with edge lengths.
#[derive(Debug, Clone)]
pub(crate) struct SparseGraph<V> {
    neighbors: Vec<Vec<(usize, V)>>,
}

impl<V: Value> SparseGraph<V> {
    /// Builds from undirected edges (`i != j`, each listed once; duplicates keep the minimum).
    pub(crate) fn from_edges<I: IntoIterator<Item = (usize, usize, V)>>(
        n: usize,
        edges: I,
    ) -> Self {
        let mut neighbors: Vec<Vec<(usize, V)>> = vec![Vec::new(); n];
        for (i, j, d) in edges {
            if i != j {
                neighbors[i].push((j, d));
                neighbors[j].push((i, d));
            }
        }
        for list in &mut neighbors {
            list.sort_by(|a, b| {
                a.0.cmp(&b.0)
                    .then(a.1.partial_cmp(&b.1).unwrap_or(std::cmp::Ordering::Equal))
            });
            list.dedup_by_key(|e| e.0);
        }
        Self { neighbors }
    }

    /// `d(i, j)` if `{i, j}` is an edge.
    #[inline]
    pub(crate) fn dist(&self, i: usize, j: usize) -> Option<V> {
        let list = &self.neighbors[i];
        list.binary_search_by(|e| e.0.cmp(&j))
            .ok()
            .map(|p| list[p].1)
    }
}

impl<V: Value> Complex<V> for SparseGraph<V> {
    fn n(&self) -> usize {
        self.neighbors.len()
    }
    fn for_each_neighbor<F: FnMut(usize, V)>(&self, v: usize, thr: V, mut f: F) {
        for &(c, d) in &self.neighbors[v] {
            if c != v && d <= thr {
                f(c, d);
            }
        }
    }
    fn heap_bytes(&self) -> u64 {
        let per = std::mem::size_of::<(usize, V)>() as u64;
        self.neighbors
            .iter()
            .map(|l| l.capacity() as u64 * per + 24)
            .sum()
    }

    #[inline]
    fn edge_length(&self, i: usize, j: usize) -> V {
        self.dist(i, j).unwrap_or(V::INFINITY)
    }

    fn edge_keys(&self, thr: V, binom: &BinomialTable, cap: usize) -> Vec<(u64, u64)> {
        let mut out = Vec::with_capacity(cap);
        for (i, list) in self.neighbors.iter().enumerate() {
            for &(j, d) in list {
                if j < i && d <= thr {
                    out.push((d.key(), binom.edge_index(i, j)));
                }
            }
        }
        out
    }

    #[inline]
    fn for_each_cofacet<F: FnMut(V, u64, bool, usize) -> bool>(
        &self,
        verts: &[usize],
        diam: V,
        idx: u64,
        thr: V,
        binom: &BinomialTable,
        only_above: bool,
        mut f: F,
    ) {
        let dim = verts.len() - 1;
        // Iterate over the smallest neighbour list.
        let mut best = verts[0];
        for &v in verts {
            if self.neighbors[v].len() < self.neighbors[best].len() {
                best = v;
            }
        }
        let mut cur = IndexCursor::new(idx);
        for &(j, dj) in self.neighbors[best].iter().rev() {
            if only_above && j <= verts[0] {
                return;
            }
            if !cur.advance(verts, j, binom) {
                continue;
            }
            if dj > thr {
                continue;
            }
            let mut cd = diam.vmax(dj);
            let mut ok = true;
            for &v in verts {
                if v == best {
                    continue;
                }
                match self.dist(v, j) {
                    Some(d) if d <= thr => cd = cd.vmax(d),
                    _ => {
                        ok = false;
                        break;
                    }
                }
            }
            if ok && !f(cd, cur.index(j, dim, binom), cur.t % 2 == 1, j) {
                return;
            }
        }
    }
}

impl<V: Value> SparseGraph<V> {
    /// Number of edges of length `<= thr`.
    pub(crate) fn count_edges_below(&self, thr: V) -> usize {
        self.neighbors
            .iter()
            .enumerate()
            .map(|(i, l)| l.iter().filter(|&&(j, d)| j < i && d <= thr).count())
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The in-place expansion gives the symmetric matrix of the triangle, for every size around
    /// the 64-wide blocks of the symmetric fill.
    #[test]
    fn square_from_lower_in_place() {
        for n in [0usize, 1, 2, 3, 63, 64, 65, 130] {
            let lower: Vec<f64> = (0..n * n.saturating_sub(1) / 2)
                .map(|k| k as f64 + 1.0)
                .collect();
            let tri = DenseLower::new(n, lower.clone());
            let sq = DenseSquare::from_lower(n, lower);
            for i in 0..n {
                for j in 0..n {
                    assert_eq!(sq.edge_length(i, j), tri.dist(i, j), "n {n} ({i}, {j})");
                }
            }
        }
    }
}
