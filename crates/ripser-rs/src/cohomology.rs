//! The persistent cohomology reduction (Ripser's algorithm, Bauer 2021): dimension 0 by union–find,
//! higher dimensions by column reduction of the coboundary matrix in reverse filtration order with
//! clearing, implicit coboundaries, the emergent-pair shortcut, and a blocked parallel scheme whose
//! result is identical to the sequential reduction for any thread count.
//!
//! Filtration order (Ripser's): simplices by diameter, ties by *decreasing* combinatorial index.
//! Columns are processed in the reverse order (diameter descending, index ascending); the pivot of
//! a coboundary column is its entry that comes first in the filtration.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use rayon::prelude::*;

use crate::adjacency_bits::{AdjacencyBits, MAX_BITS_VERTICES};
use crate::barcodes::{Cocycle, CocycleEntry, Interval};
use crate::binomial::BinomialTable;
use crate::complex::{Complex, IndexCursor};
use crate::pivot_map::{PivotMap, pack_pivot, pivot_map_with_capacity, unpack_pivot};
use crate::union_find::UnionFind;
use crate::value::Value;

/// Parameters of one reduction run (already validated).
#[derive(Debug, Clone)]
pub(crate) struct Params<V> {
    pub max_dim: usize,
    pub threshold: V,
    pub modulus: u32,
    pub cocycles: bool,
    pub threads: usize,
}

/// Output of the engine, in Ripser's reporting order.
#[derive(Debug, Clone, Default)]
pub(crate) struct RawBarcodes {
    pub dims: Vec<Vec<Interval>>,
    pub cocycles: Option<Vec<Vec<Cocycle>>>,
}

/// A coboundary entry in a heap: pops the filtration-first entry (smallest diameter, then largest
/// index) first.
#[derive(Clone, Copy, Debug)]
struct HeapItem {
    key: u64,
    idx: u64,
    coef: u32,
}

impl PartialEq for HeapItem {
    fn eq(&self, o: &Self) -> bool {
        self.key == o.key && self.idx == o.idx
    }
}
impl Eq for HeapItem {}
impl PartialOrd for HeapItem {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for HeapItem {
    #[inline]
    fn cmp(&self, o: &Self) -> Ordering {
        o.key.cmp(&self.key).then(self.idx.cmp(&o.idx))
    }
}

/// A stored simplex of a reduction-matrix column.
#[derive(Clone, Copy, Debug)]
struct VEntry {
    key: u64,
    idx: u64,
    coef: u32,
}

/// Reduction matrix columns: only the (few) nonempty ones are stored.
#[derive(Default)]
struct ColumnStore {
    ranges: PivotMap,
    entries: Vec<VEntry>,
}

impl ColumnStore {
    fn push_column(&mut self, j: usize, v: &[VEntry]) {
        if !v.is_empty() {
            let start = self.entries.len() as u64;
            self.entries.extend_from_slice(v);
            self.ranges
                .insert(j as u64, (start << 24) | v.len().min((1 << 24) - 1) as u64);
            if v.len() >= (1 << 24) - 1 {
                // Very long columns: store the length in a second slot.
                self.ranges.insert(u64::MAX - j as u64, v.len() as u64);
            }
        }
    }
    fn column(&self, j: usize) -> &[VEntry] {
        match self.ranges.get(&(j as u64)) {
            None => &[],
            Some(&r) => {
                let start = (r >> 24) as usize;
                let mut len = (r & ((1 << 24) - 1)) as usize;
                if len == (1 << 24) - 1 {
                    len = self
                        .ranges
                        .get(&(u64::MAX - j as u64))
                        .map_or(len, |&l| l as usize);
                }
                &self.entries[start..start + len]
            }
        }
    }
}

/// Per-thread scratch space.
struct Workspace {
    cob: BinaryHeap<HeapItem>,
    red: BinaryHeap<HeapItem>,
    buf: Vec<HeapItem>,
    verts: Vec<usize>,
    v_out: Vec<VEntry>,
}

impl Workspace {
    fn new() -> Self {
        Self {
            cob: BinaryHeap::new(),
            red: BinaryHeap::new(),
            buf: Vec::new(),
            verts: Vec::new(),
            v_out: Vec::new(),
        }
    }
}

/// How a column ended.
#[derive(Clone, Copy, Debug)]
enum Outcome {
    /// Paired with the given pivot.
    Pivot(HeapItem),
    /// Reduced to zero: an essential class.
    Essential,
}

/// Result of the parallel first pass over one column (reduced against the pivots known at the
/// start of the block).
struct FirstPass {
    outcome: Outcome,
    v: Vec<VEntry>,
}

struct Reducer<'a, V: Value, C: Complex<V>> {
    cx: &'a C,
    binom: &'a BinomialTable,
    n: usize,
    thr: V,
    p: u32,
    inverse: Vec<u32>,
    _v: std::marker::PhantomData<V>,
}

impl<V: Value, C: Complex<V>> Reducer<'_, V, C> {
    #[inline]
    fn neg(&self, c: u32) -> u32 {
        if c == 0 { 0 } else { self.p - c }
    }

    /// Pops entries until a nonzero combined entry is found (the pivot), which is removed.
    #[inline]
    fn pop_pivot(&self, heap: &mut BinaryHeap<HeapItem>) -> Option<HeapItem> {
        while let Some(mut top) = heap.pop() {
            while let Some(nx) = heap.peek() {
                if nx.idx != top.idx {
                    break;
                }
                top.coef = ((top.coef as u64 + nx.coef as u64) % self.p as u64) as u32;
                heap.pop();
            }
            if top.coef != 0 {
                return Some(top);
            }
        }
        None
    }

    #[inline]
    fn get_pivot(&self, heap: &mut BinaryHeap<HeapItem>) -> Option<HeapItem> {
        let p = self.pop_pivot(heap);
        if let Some(e) = p {
            heap.push(e);
        }
        p
    }

    /// Pushes `coef * coboundary(simplex)` onto the working coboundary.
    fn add_simplex_coboundary(
        &self,
        ws: &mut Workspace,
        key: u64,
        idx: u64,
        coef: u32,
        dim: usize,
    ) {
        self.binom.vertices(idx, dim, self.n, &mut ws.verts);
        let neg = self.neg(coef);
        let buf = &mut ws.buf;
        buf.clear();
        self.cx.for_each_cofacet(
            &ws.verts,
            V::from_key(key),
            idx,
            self.thr,
            self.binom,
            false,
            |d, i, odd| {
                buf.push(HeapItem {
                    key: d.key(),
                    idx: i,
                    coef: if odd { neg } else { coef },
                });
                true
            },
        );
        merge_into_heap(&mut ws.cob, &mut ws.buf);
    }

    /// Initialises the working coboundary of column `(key, idx)`. Returns `Err(pivot)` for an
    /// emergent pair (coboundary not materialised), `Ok(pivot)` otherwise.
    fn init_column(
        &self,
        ws: &mut Workspace,
        key: u64,
        idx: u64,
        dim: usize,
        map: &PivotMap,
        adj: Option<&AdjacencyBits>,
    ) -> Result<Option<HeapItem>, HeapItem> {
        ws.cob.clear();
        ws.red.clear();
        ws.buf.clear();
        self.binom.vertices(idx, dim, self.n, &mut ws.verts);
        let mut check_emergent = true;
        if let Some(adj) = adj {
            // The filtration-first cofacet of equal diameter: the largest common neighbour j
            // with all d(j, v) <= diam.
            let d = V::from_key(key);
            let verts = &ws.verts;
            let mut found = None;
            adj.for_each_common_desc(verts, |j| {
                let mut cd = d;
                for &v in verts {
                    cd = cd.vmax(self.cx.edge_length(j, v));
                }
                if cd.key() == key {
                    found = Some(j);
                    false
                } else {
                    true
                }
            });
            if let Some(j) = found {
                let mut cur = IndexCursor::new(idx);
                cur.advance(verts, j, self.binom);
                let ci = cur.index(j, dim, self.binom);
                if !map.contains_key(&ci) {
                    return Err(HeapItem {
                        key,
                        idx: ci,
                        coef: if cur.t % 2 == 1 { self.p - 1 } else { 1 },
                    });
                }
            }
            check_emergent = false;
        }
        let mut emergent = None;
        let buf = &mut ws.buf;
        let p = self.p;
        self.cx.for_each_cofacet(
            &ws.verts,
            V::from_key(key),
            idx,
            self.thr,
            self.binom,
            false,
            |d, i, odd| {
                let item = HeapItem {
                    key: d.key(),
                    idx: i,
                    coef: if odd { p - 1 } else { 1 },
                };
                if check_emergent && item.key == key {
                    if !map.contains_key(&i) {
                        emergent = Some(item);
                        return false;
                    }
                    check_emergent = false;
                }
                buf.push(item);
                true
            },
        );
        if let Some(e) = emergent {
            return Err(e);
        }
        merge_into_heap(&mut ws.cob, &mut ws.buf);
        Ok(self.get_pivot(&mut ws.cob))
    }

    /// Adds columns from `map` until the pivot is not in `map` (or the column is zero).
    fn reduce(
        &self,
        ws: &mut Workspace,
        dim: usize,
        cols: &[(u64, u64)],
        map: &PivotMap,
        store: &ColumnStore,
        mut pivot: Option<HeapItem>,
    ) -> Option<HeapItem> {
        while let Some(pv) = pivot {
            let Some(&packed) = map.get(&pv.idx) else {
                return Some(pv);
            };
            let (k, ck) = unpack_pivot(packed);
            let factor = self
                .neg(((pv.coef as u64 * self.inverse[ck as usize] as u64) % self.p as u64) as u32);
            let (kk, ki) = cols[k];
            ws.red.push(HeapItem {
                key: kk,
                idx: ki,
                coef: factor,
            });
            self.add_simplex_coboundary(ws, kk, ki, factor, dim);
            for e in store.column(k) {
                let c = ((e.coef as u64 * factor as u64) % self.p as u64) as u32;
                ws.red.push(HeapItem {
                    key: e.key,
                    idx: e.idx,
                    coef: c,
                });
                self.add_simplex_coboundary(ws, e.key, e.idx, c, dim);
            }
            pivot = self.get_pivot(&mut ws.cob);
        }
        None
    }

    /// Drains the working reduction column into `ws.v_out` (combined, nonzero entries).
    fn drain_reduction(&self, ws: &mut Workspace) {
        ws.v_out.clear();
        while let Some(e) = self.pop_pivot(&mut ws.red) {
            ws.v_out.push(VEntry {
                key: e.key,
                idx: e.idx,
                coef: e.coef,
            });
        }
    }

    /// Fully reduces column `j` against `map`; the reduction column is left in `ws.v_out`.
    #[allow(clippy::too_many_arguments)]
    fn reduce_full(
        &self,
        ws: &mut Workspace,
        dim: usize,
        cols: &[(u64, u64)],
        j: usize,
        map: &PivotMap,
        store: &ColumnStore,
        adj: Option<&AdjacencyBits>,
    ) -> Outcome {
        let (key, idx) = cols[j];
        let outcome = match self.init_column(ws, key, idx, dim, map, adj) {
            Err(e) => Outcome::Pivot(e),
            Ok(pivot) => match self.reduce(ws, dim, cols, map, store, pivot) {
                Some(pv) => Outcome::Pivot(pv),
                None => Outcome::Essential,
            },
        };
        if let Outcome::Pivot(_) = outcome {
            self.drain_reduction(ws);
        } else {
            ws.v_out.clear();
            if !ws.red.is_empty() {
                self.drain_reduction(ws);
            }
        }
        outcome
    }

    /// Reduces all columns of dimension `dim`; returns the outcome of each column and the
    /// reduction columns (for cocycles), and fills `map` with the pivots.
    fn compute_pairs(
        &self,
        dim: usize,
        cols: &[(u64, u64)],
        map: &mut PivotMap,
        threads: usize,
        keep_v_for_cocycles: bool,
        edge_lists: &[&[(u64, u64)]],
    ) -> (Vec<(usize, u64)>, ColumnStore, Vec<Vec<VEntry>>) {
        let mut adj = (self.n <= MAX_BITS_VERTICES && self.n > 0)
            .then(|| AdjacencyBits::new(self.n, edge_lists, self.binom));
        let mut store = ColumnStore::default();
        // (column, death key) of the intervals of positive length; u64::MAX = essential.
        let mut outcomes: Vec<(usize, u64)> = Vec::new();
        let mut essential_v: Vec<Vec<VEntry>> = Vec::new();
        let mut ws = Workspace::new();
        let mut record = |j: usize,
                          outcome: Outcome,
                          v: &[VEntry],
                          map: &mut PivotMap,
                          store: &mut ColumnStore,
                          outcomes: &mut Vec<(usize, u64)>| {
            match outcome {
                Outcome::Pivot(pv) => {
                    map.insert(pv.idx, pack_pivot(j, pv.coef));
                    store.push_column(j, v);
                    if pv.key > cols[j].0 {
                        outcomes.push((j, pv.key));
                    }
                }
                Outcome::Essential => {
                    if keep_v_for_cocycles {
                        essential_v.push(v.to_vec());
                    }
                    outcomes.push((j, u64::MAX));
                }
            }
        };
        if threads <= 1 {
            for j in 0..cols.len() {
                if let Some(a) = adj.as_mut() {
                    a.shrink_to(cols[j].0, edge_lists, self.binom, self.n);
                }
                let outcome = self.reduce_full(&mut ws, dim, cols, j, map, &store, adj.as_ref());
                let v = std::mem::take(&mut ws.v_out);
                record(j, outcome, &v, map, &mut store, &mut outcomes);
                ws.v_out = v;
            }
        } else {
            let mut start = 0usize;
            let mut block = 64usize;
            while start < cols.len() {
                let end = (start + block).min(cols.len());
                if let Some(a) = adj.as_mut() {
                    a.shrink_to(cols[start].0, edge_lists, self.binom, self.n);
                }
                let adj_ro = adj.as_ref();
                let first: Vec<FirstPass> = {
                    let map_ro: &PivotMap = map;
                    let store_ro = &store;
                    (start..end)
                        .into_par_iter()
                        .with_min_len(16)
                        .map_init(Workspace::new, |ws, j| {
                            let outcome =
                                self.reduce_full(ws, dim, cols, j, map_ro, store_ro, adj_ro);
                            FirstPass {
                                outcome,
                                v: if ws.v_out.is_empty() {
                                    Vec::new()
                                } else {
                                    ws.v_out.clone()
                                },
                            }
                        })
                        .collect()
                };
                let mut redone = 0usize;
                for (off, fp) in first.into_iter().enumerate() {
                    let j = start + off;
                    let mut conflict = false;
                    if let Outcome::Pivot(pv) = fp.outcome {
                        // One probe both checks for a conflict and claims the pivot.
                        match map.entry(pv.idx) {
                            std::collections::hash_map::Entry::Vacant(e) => {
                                e.insert(pack_pivot(j, pv.coef));
                                store.push_column(j, &fp.v);
                                if pv.key > cols[j].0 {
                                    outcomes.push((j, pv.key));
                                }
                                continue;
                            }
                            std::collections::hash_map::Entry::Occupied(_) => conflict = true,
                        }
                    }
                    if conflict {
                        redone += 1;
                        let outcome = self.reduce_full(&mut ws, dim, cols, j, map, &store, adj_ro);
                        let v = std::mem::take(&mut ws.v_out);
                        record(j, outcome, &v, map, &mut store, &mut outcomes);
                        ws.v_out = v;
                    } else {
                        record(j, fp.outcome, &fp.v, map, &mut store, &mut outcomes);
                    }
                }
                let len = end - start;
                start = end;
                // Adapt the block size to the conflict rate (does not affect the result).
                if redone * 8 > len {
                    block = (block / 2).max(32);
                } else if redone * 32 < len {
                    block = (block * 2).min(1 << 16);
                }
            }
        }
        (outcomes, store, essential_v)
    }
}

/// Moves `buf` into `heap`: one heapify when that is cheaper than pushing one by one.
fn merge_into_heap(heap: &mut BinaryHeap<HeapItem>, buf: &mut Vec<HeapItem>) {
    let k = buf.len();
    let total = heap.len() + k;
    let log = (usize::BITS - total.leading_zeros()) as usize;
    if k * log > 2 * total {
        let mut v = std::mem::take(heap).into_vec();
        v.append(buf);
        *heap = BinaryHeap::from(v);
    } else {
        for x in buf.drain(..) {
            heap.push(x);
        }
    }
}

/// Sorts columns in Ripser's processing order: diameter descending, index ascending.
fn sort_columns(cols: &mut [(u64, u64)], threads: usize) {
    let cmp = |a: &(u64, u64), b: &(u64, u64)| b.0.cmp(&a.0).then(a.1.cmp(&b.1));
    if threads > 1 {
        cols.par_sort_unstable_by(cmp);
    } else {
        cols.sort_unstable_by(cmp);
    }
}

/// Runs the whole computation. Must be called inside the caller's local rayon pool.
pub(crate) fn compute_barcodes<V: Value, C: Complex<V>>(
    cx: &C,
    binom: &BinomialTable,
    params: &Params<V>,
) -> RawBarcodes {
    let n = cx.n();
    let p = params.modulus;
    let mut inverse = vec![0u32; p as usize];
    for a in 1..p {
        // Fermat: a^(p-2) mod p.
        let mut r = 1u64;
        let mut b = a as u64;
        let mut e = p - 2;
        while e > 0 {
            if e & 1 == 1 {
                r = r * b % p as u64;
            }
            b = b * b % p as u64;
            e >>= 1;
        }
        inverse[a as usize] = r as u32;
    }
    let red = Reducer {
        cx,
        binom,
        n,
        thr: params.threshold,
        p,
        inverse,
        _v: std::marker::PhantomData,
    };
    let mut out = RawBarcodes {
        dims: vec![Vec::new(); params.max_dim + 1],
        cocycles: params
            .cocycles
            .then(|| vec![Vec::new(); params.max_dim + 1]),
    };

    // Dimension 0. Edges sorted in column order (diameter descending, index ascending) and
    // processed in reverse, i.e. in filtration order.
    let mut edges: Vec<(u64, u64)> = cx.edge_keys(params.threshold, binom);
    sort_columns(&mut edges, params.threads);
    let mut uf = UnionFind::new(n);
    let mut cols: Vec<(u64, u64)> = Vec::new();
    let mut tree: Vec<(u64, u64)> = Vec::with_capacity(n.saturating_sub(1));
    let mut verts = Vec::with_capacity(2);
    for &(key, idx) in edges.iter().rev() {
        binom.vertices(idx, 1, n, &mut verts);
        let (u, v) = (uf.find(verts[0]), uf.find(verts[1]));
        if u != v {
            uf.link_roots(u, v);
            tree.push((key, idx));
            let d = V::from_key(key);
            if d > V::ZERO {
                out.dims[0].push(Interval {
                    birth: 0.0,
                    death: d.to_f64(),
                });
            }
        } else if params.max_dim >= 1 {
            cols.push((key, idx));
        }
    }
    for i in 0..n {
        if uf.find(i) == i {
            out.dims[0].push(Interval {
                birth: 0.0,
                death: f64::INFINITY,
            });
        }
    }
    if params.max_dim == 0 {
        return out;
    }
    cols.reverse();
    tree.reverse();
    if params.max_dim == 1 {
        // The edge list is only needed again to assemble dimension 2.
        edges = Vec::new();
    }
    // All simplices of the current dimension (needed to assemble the next one; dimension 1
    // uses `edges`).
    let mut simplices: Vec<(u64, u64)> = Vec::new();

    for dim in 1..=params.max_dim {
        let mut map = pivot_map_with_capacity(cols.len());
        let lists: Vec<&[(u64, u64)]> = if edges.is_empty() {
            vec![&cols, &tree]
        } else {
            vec![&edges]
        };
        let (reported, store, essential_v) = red.compute_pairs(
            dim,
            &cols,
            &mut map,
            params.threads,
            params.cocycles,
            &lists,
        );
        drop(lists);
        let mut ess_it = essential_v.into_iter();
        for &(j, death_key) in &reported {
            let (key, idx) = cols[j];
            let birth = V::from_key(key).to_f64();
            let essential = death_key == u64::MAX;
            out.dims[dim].push(Interval {
                birth,
                death: if essential {
                    f64::INFINITY
                } else {
                    V::from_key(death_key).to_f64()
                },
            });
            if let Some(cc) = out.cocycles.as_mut() {
                let v = if essential {
                    ess_it.next().unwrap_or_default()
                } else {
                    store.column(j).to_vec()
                };
                let mut entries = vec![cocycle_entry(binom, n, dim, idx, 1)];
                for e in v {
                    entries.push(cocycle_entry(binom, n, dim, e.idx, e.coef));
                }
                cc[dim].push(Cocycle { entries });
            }
        }
        drop(store);
        if dim == params.max_dim {
            break;
        }
        // Assemble the columns of dimension dim + 1 (clearing: skip pivots of dimension dim).
        let thr = params.threshold;
        let keep_all = dim + 1 < params.max_dim;
        let gen_chunk = |chunk: &[(u64, u64)]| {
            let mut verts = Vec::new();
            let mut next_cols = Vec::new();
            let mut next_all = Vec::new();
            for &(key, idx) in chunk {
                binom.vertices(idx, dim, n, &mut verts);
                cx.for_each_cofacet(
                    &verts,
                    V::from_key(key),
                    idx,
                    thr,
                    binom,
                    true,
                    |d, i, _| {
                        let k = d.key();
                        if keep_all {
                            next_all.push((k, i));
                        }
                        if !map.contains_key(&i) {
                            next_cols.push((k, i));
                        }
                        true
                    },
                );
            }
            (next_cols, next_all)
        };
        let current: &[(u64, u64)] = if dim == 1 { &edges } else { &simplices };
        let (mut next_cols, next_all) = if params.threads > 1 {
            let parts: Vec<_> = current.par_chunks(4096).map(gen_chunk).collect();
            let mut a = Vec::new();
            let mut b = Vec::new();
            for (x, y) in parts {
                a.extend(x);
                b.extend(y);
            }
            (a, b)
        } else {
            gen_chunk(current)
        };
        sort_columns(&mut next_cols, params.threads);
        cols = next_cols;
        simplices = next_all;
    }
    out
}

fn cocycle_entry(binom: &BinomialTable, n: usize, dim: usize, idx: u64, coef: u32) -> CocycleEntry {
    let mut verts = Vec::with_capacity(dim + 1);
    binom.vertices(idx, dim, n, &mut verts);
    verts.reverse();
    CocycleEntry {
        vertices: verts,
        coefficient: coef,
    }
}
