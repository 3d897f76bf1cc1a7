//! Dimension 0 (Ripser's `compute_dim_0_pairs`): the edges in filtration order through a
//! union–find. An edge that joins two components is a death of dimension 0 (and an edge of the
//! spanning tree); one that closes a cycle becomes a column of dimension 1, unless it forms a
//! zero-apparent pair with a triangle: the apparent-edge filter recognises those (almost all the
//! edges of a point cloud) with a bit matrix of the edges so far, grown block by block, and they
//! never become columns.

use rayon::prelude::*;

use super::assembly::Assembled;
use super::{Params, Reducer, sort_columns};
use crate::adjacency_bits::{AdjacencyBits, EdgeSource, MAX_BITS_VERTICES};
use crate::barcodes::Interval;
use crate::complex::Complex;
use crate::memory_meter::{Claim, MemoryMeter, OverCap, grown_capacity, vec_bytes};
use crate::union_find::UnionFind;
use crate::value::Value;

/// Edges added to the bit matrix at a time by the apparent-edge filter of dimension 0.
const APPARENT_BLOCK: usize = 512;
/// The same with threads (a block's tests run in parallel).
const APPARENT_BLOCK_PARALLEL: usize = 1 << 14;

/// The simplices of the dimension being reduced and what the reduction and the assembly of the
/// next dimension read, with the bytes claimed for them.
#[derive(Default)]
pub(super) struct Columns {
    /// Edges in column order; kept after dimension 0 only when `max_dim >= 2` (to assemble
    /// dimension 2 and to fill the bit matrix of the reduction).
    pub(super) edges: Vec<(u64, u64)>,
    _edges_claim: Claim,
    /// The columns to reduce, in processing order.
    pub(super) cols: Vec<(u64, u64)>,
    cols_claim: Claim,
    /// The spanning tree's edges (claimed with the fixed structures of dimension 0).
    tree: Vec<(u64, u64)>,
    /// With `max_dim == 1`: the apparent edges, by their vertices, in filtration order.
    apparent: Vec<(u32, u32)>,
    apparent_claim: Claim,
    /// All simplices of the current dimension >= 2 (needed to assemble the next one).
    simplices: Vec<(u64, u64)>,
    simplices_claim: Claim,
    /// Union-find, the spanning tree and the intervals of dimension 0 (held to the end).
    _fixed: Claim,
}

impl Columns {
    /// Where the bit matrix of dimension `dim`'s reduction finds the edges: the edge list if it
    /// was kept, else the columns, the spanning tree and (in dimension 1) the apparent edges.
    pub(super) fn edge_source(&self, dim: usize) -> EdgeSource<'_> {
        if self.edges.is_empty() {
            EdgeSource {
                lists: vec![&self.cols, &self.tree],
                apparent: if dim == 1 { &self.apparent } else { &[] },
            }
        } else {
            EdgeSource {
                lists: vec![&self.edges],
                apparent: &[],
            }
        }
    }

    /// Drops the apparent edges (read by dimension 1's reduction only).
    pub(super) fn drop_apparent(&mut self, meter: &MemoryMeter) {
        self.apparent = Vec::new();
        self.apparent_claim.release(meter);
    }

    /// The simplices of dimension `dim` that the next dimension's columns are assembled from.
    pub(super) fn simplices(&self, dim: usize) -> &[(u64, u64)] {
        if dim == 1 {
            &self.edges
        } else {
            &self.simplices
        }
    }

    /// Moves on to the assembled columns of the next dimension (sorted in processing order).
    pub(super) fn advance(&mut self, next: Assembled, threads: usize, meter: &MemoryMeter) {
        let Assembled {
            cols: mut next_cols,
            all: next_all,
            claim: next_claim,
        } = next;
        sort_columns(&mut next_cols, threads);
        self.cols = next_cols;
        self.simplices = next_all;
        self.cols_claim.release(meter);
        self.simplices_claim.release(meter);
        // The assembled vectors' bytes now belong to `cols` and `simplices`.
        self.cols_claim = next_claim;
    }
}

impl<V: Value, C: Complex<V>> Reducer<'_, V, C> {
    /// The intervals of dimension 0, pushed onto `bars` in Ripser's order, and the columns of
    /// dimension 1 (none when `max_dim == 0`). Edges sorted in column order (diameter
    /// descending, index ascending) and processed in reverse, i.e. in filtration order.
    pub(super) fn compute_dim_0_pairs(
        &self,
        params: &Params<V>,
        meter: &MemoryMeter,
        bars: &mut Vec<Interval>,
    ) -> Result<Columns, OverCap> {
        let n = self.n;
        // Fixed-size structures of dimension 0: union-find, the spanning tree, the intervals.
        let mut fixed = Claim::default();
        fixed.set(
            meter,
            vec_bytes::<usize>(n)
                + n as u64
                + vec_bytes::<(u64, u64)>(n)
                + vec_bytes::<Interval>(n),
        )?;

        // Dimension 0. Edges sorted in column order (diameter descending, index ascending) and
        // processed in reverse, i.e. in filtration order.
        let mut edges_claim = Claim::default();
        edges_claim.set(meter, vec_bytes::<(u64, u64)>(params.n_edges))?;
        let mut edges: Vec<(u64, u64)> =
            self.cx
                .edge_keys(params.threshold, self.binom, params.n_edges);
        edges_claim.set(meter, vec_bytes::<(u64, u64)>(edges.capacity()))?;
        sort_columns(&mut edges, params.threads);
        let mut uf = UnionFind::new(n);
        let mut cols: Vec<(u64, u64)> = Vec::new();
        let mut cols_claim = Claim::default();
        let mut tree: Vec<(u64, u64)> = Vec::with_capacity(n.saturating_sub(1));
        let mut verts = Vec::with_capacity(2);
        let (mut tv, mut fv) = (Vec::new(), Vec::new());
        // Edges that close a cycle and form a zero-apparent pair with a triangle never become columns
        // (their outcome is known, see `is_apparent_edge`). The test needs every edge up to the
        // current one in a bit matrix, grown block by block in filtration order (a block never
        // splits a tie of lengths).
        let mut bits_claim = Claim::default();
        let mut adj = if params.max_dim >= 1 && n <= MAX_BITS_VERTICES && n > 0 {
            bits_claim.set(meter, vec_bytes::<u64>(n * n.div_ceil(64)))?;
            Some(AdjacencyBits::empty(n))
        } else {
            None
        };
        // With `max_dim == 1` the edge list is dropped after this pass; the bit matrix of the
        // reduction then needs the apparent edges listed (their indices, in filtration order).
        let keep_apparent = params.max_dim == 1;
        let mut apparent: Vec<(u32, u32)> = Vec::new();
        let mut apparent_claim = Claim::default();
        // With threads, the tests of a block run in parallel (for every edge of the block: the
        // few spanning-tree edges among them are tested in vain).
        let block = if params.threads > 1 {
            APPARENT_BLOCK_PARALLEL
        } else {
            APPARENT_BLOCK
        };
        let mut flags: Vec<bool> = Vec::new();
        if params.threads > 1 && adj.is_some() {
            bits_claim.grow_by(meter, vec_bytes::<bool>(block))?;
        }
        let mut hi = edges.len();
        while hi > 0 {
            let mut lo = hi.saturating_sub(block);
            while lo > 0 && edges[lo - 1].0 == edges[lo].0 {
                lo -= 1;
            }
            if let Some(a) = adj.as_mut() {
                a.add_up_to(edges[lo].0, &edges[lo..hi], self.binom, n);
            }
            flags.clear();
            if let (true, Some(a)) = (params.threads > 1, adj.as_ref()) {
                edges[lo..hi]
                    .par_iter()
                    .with_min_len(256)
                    .map_init(
                        || (Vec::new(), Vec::new(), Vec::new()),
                        |(vs, tv, fv), &(key, idx)| self.is_apparent_edge(key, idx, a, vs, tv, fv),
                    )
                    .collect_into_vec(&mut flags);
            }
            for (off, &(key, idx)) in edges[lo..hi].iter().enumerate().rev() {
                self.binom.vertices(idx, 1, n, &mut verts);
                let (u, v) = (uf.find(verts[0]), uf.find(verts[1]));
                if u != v {
                    uf.link_roots(u, v);
                    tree.push((key, idx));
                    let d = V::from_key(key);
                    if d > V::ZERO {
                        bars.push(Interval {
                            birth: 0.0,
                            death: d.to_f64(),
                        });
                    }
                } else if params.max_dim >= 1 {
                    let apparent_edge = match (flags.get(off), adj.as_ref()) {
                        (Some(&f), _) => f,
                        (None, Some(a)) => {
                            self.is_apparent_edge(key, idx, a, &mut verts, &mut tv, &mut fv)
                        }
                        (None, None) => false,
                    };
                    if apparent_edge {
                        if keep_apparent {
                            if apparent.len() == apparent.capacity() {
                                let cap = grown_capacity(apparent.capacity(), apparent.len() + 1);
                                apparent_claim.at_least(meter, vec_bytes::<(u32, u32)>(cap))?;
                            }
                            // Vertex indices fit in u32: the bit matrix is only built for n <=
                            // MAX_BITS_VERTICES.
                            apparent.push((verts[0] as u32, verts[1] as u32));
                        }
                        continue;
                    }
                    if cols.len() == cols.capacity() {
                        let cap = grown_capacity(cols.capacity(), cols.len() + 1);
                        cols_claim.at_least(meter, vec_bytes::<(u64, u64)>(cap))?;
                    }
                    cols.push((key, idx));
                }
            }
            hi = lo;
        }
        drop(adj);
        bits_claim.release(meter);
        for i in 0..n {
            if uf.find(i) == i {
                bars.push(Interval {
                    birth: 0.0,
                    death: f64::INFINITY,
                });
            }
        }
        if params.max_dim >= 1 {
            cols.reverse();
            tree.reverse();
        }
        if params.max_dim == 1 {
            // The edge list is only needed again to assemble dimension 2.
            edges = Vec::new();
            edges_claim.release(meter);
        }
        Ok(Columns {
            edges,
            _edges_claim: edges_claim,
            cols,
            cols_claim,
            tree,
            apparent,
            apparent_claim,
            simplices: Vec::new(),
            simplices_claim: Claim::default(),
            _fixed: fixed,
        })
    }
}
