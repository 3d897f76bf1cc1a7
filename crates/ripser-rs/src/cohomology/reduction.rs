//! The reduction of one dimension (Ripser's `compute_pairs`): every column is reduced against
//! the pivots found so far, adding stored columns (or the coboundaries of zero-apparent facets)
//! until its pivot is new or the column is zero. Sequential with one thread; with threads and
//! cocycles in parallel blocks (each column first reduced against the pivots known at the start
//! of its block, committed in order, a column whose pivot an earlier column of the block took is
//! redone), so that the reduction columns, and the cocycles, are the sequential ones; with
//! threads and without cocycles the reduction is [`super::concurrent`]'s.

use rayon::prelude::*;

use super::{Outcome, Reducer, VEntry, Workspace};
use crate::adjacency_bits::{AdjacencyBits, EdgeSource, MAX_BITS_VERTICES};
use crate::complex::Complex;
use crate::heap_entry::HeapEntry;
use crate::memory_meter::{
    Claim, MemoryMeter, OverCap, capacity_within_cap, grown_capacity, map_bytes_after_insert,
    vec_bytes,
};
use crate::pivot_map::{PivotMap, pack_pivot, unpack_pivot};
use crate::value::Value;

/// Reduction matrix columns: only the (few) nonempty ones are stored.
#[derive(Default)]
pub(super) struct ColumnStore {
    ranges: PivotMap,
    entries: Vec<VEntry>,
    ranges_claim: Claim,
    entries_claim: Claim,
}

impl ColumnStore {
    /// Stores column `j` (nothing if empty); refuses if the meter's cap would be exceeded.
    pub(super) fn push_column(
        &mut self,
        j: usize,
        v: &[VEntry],
        meter: &MemoryMeter,
    ) -> Result<(), OverCap> {
        if !v.is_empty() {
            let need = self.entries.len() + v.len();
            if need > self.entries.capacity() {
                let cap = capacity_within_cap(
                    meter,
                    self.entries_claim.bytes(),
                    self.entries.capacity(),
                    need,
                    vec_bytes::<VEntry>,
                );
                self.entries_claim
                    .at_least(meter, vec_bytes::<VEntry>(cap))?;
                self.entries.reserve_exact(cap - self.entries.len());
            }
            let slots = if v.len() >= (1 << 24) - 1 { 2 } else { 1 };
            if self.ranges.len() + slots > self.ranges.capacity() {
                let bytes = map_bytes_after_insert(
                    self.ranges.len() + slots - 1,
                    self.ranges.capacity(),
                    16,
                );
                self.ranges_claim.at_least(meter, bytes)?;
            }
            let start = self.entries.len() as u64;
            self.entries.extend_from_slice(v);
            self.ranges
                .insert(j as u64, (start << 24) | v.len().min((1 << 24) - 1) as u64);
            if v.len() >= (1 << 24) - 1 {
                // Very long columns: store the length in a second slot.
                self.ranges.insert(u64::MAX - j as u64, v.len() as u64);
            }
        }
        Ok(())
    }
    /// Releases the claims (the store is about to be dropped).
    pub(super) fn release(&mut self, meter: &MemoryMeter) {
        self.ranges_claim.release(meter);
        self.entries_claim.release(meter);
    }
    pub(super) fn column(&self, j: usize) -> &[VEntry] {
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

/// Result of the parallel first pass over one column (reduced against the pivots known at the
/// start of the block).
struct FirstPass<E> {
    outcome: Result<Outcome<E>, OverCap>,
    v: Vec<VEntry>,
}

impl<V: Value, C: Complex<V>> Reducer<'_, V, C> {
    /// Adds columns from `map`, or the coboundaries of zero-apparent facets, until the pivot is
    /// in neither (or the column is zero).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn reduce(
        &self,
        ws: &mut Workspace<V::Entry>,
        dim: usize,
        cols: &[(u64, u64)],
        map: &PivotMap,
        store: &ColumnStore,
        mut pivot: Option<V::Entry>,
        adj: Option<&AdjacencyBits>,
    ) -> Result<Option<V::Entry>, OverCap> {
        while let Some(pv) = pivot {
            let Some(&packed) = map.get(&pv.idx()) else {
                let zaf = self.zero_apparent_facet(
                    pv.key(),
                    pv.idx(),
                    dim + 1,
                    &mut ws.tverts,
                    &mut ws.fverts,
                    adj,
                );
                let Some((fidx, cf)) = zaf else {
                    return Ok(Some(pv));
                };
                // The pivot is paired with its zero-apparent facet (equal diameter), whose
                // reduction column is the facet itself.
                let factor = self.cancel_factor(pv.coef(), cf);
                ws.reserve_red(1, self.p)?;
                ws.red.push(V::Entry::new(pv.key(), fidx, factor));
                self.add_simplex_coboundary(ws, pv.key(), fidx, factor, dim)?;
                pivot = self.get_pivot(ws)?;
                continue;
            };
            let (k, ck) = unpack_pivot(packed);
            let factor = self.cancel_factor(pv.coef(), ck);
            let (kk, ki) = cols[k];
            let stored = store.column(k);
            ws.reserve_red(stored.len() + 1, self.p)?;
            ws.red.push(V::Entry::new(kk, ki, factor));
            self.add_simplex_coboundary(ws, kk, ki, factor, dim)?;
            for e in stored {
                let c = self.mul(e.coef, factor);
                ws.red.push(V::Entry::new(e.key, e.idx, c));
                self.add_simplex_coboundary(ws, e.key, e.idx, c, dim)?;
            }
            pivot = self.get_pivot(ws)?;
        }
        Ok(None)
    }

    /// Drains the working reduction column into `ws.v_out` (combined, nonzero entries).
    pub(super) fn drain_reduction(&self, ws: &mut Workspace<V::Entry>) -> Result<(), OverCap> {
        ws.v_out.clear();
        ws.reserve_v_out(ws.red.len())?;
        while let Some(e) = self.pop_pivot(&mut ws.red) {
            ws.v_out.push(VEntry {
                key: e.key(),
                idx: e.idx(),
                coef: e.coef(),
            });
        }
        Ok(())
    }

    /// Fully reduces column `j` against `map`; the reduction column is left in `ws.v_out`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn reduce_full(
        &self,
        ws: &mut Workspace<V::Entry>,
        dim: usize,
        cols: &[(u64, u64)],
        j: usize,
        map: &PivotMap,
        store: &ColumnStore,
        adj: Option<&AdjacencyBits>,
    ) -> Result<Outcome<V::Entry>, OverCap> {
        let (key, idx) = cols[j];
        let outcome = match self.init_column(ws, key, idx, dim, map, adj)? {
            Err((e, false)) => Outcome::Pivot(e),
            Err((e, true)) => Outcome::Apparent(e),
            Ok(pivot) => match self.reduce(ws, dim, cols, map, store, pivot, adj)? {
                Some(pv) => Outcome::Pivot(pv),
                None => Outcome::Essential,
            },
        };
        if let Outcome::Pivot(_) | Outcome::Apparent(_) = outcome {
            self.drain_reduction(ws)?;
        } else {
            ws.v_out.clear();
            if !ws.red.is_empty() {
                self.drain_reduction(ws)?;
            }
        }
        Ok(outcome)
    }

    /// Reduces all columns of dimension `dim`; returns the outcome of each column and the
    /// reduction columns (for cocycles), and fills `map` with the pivots. Every structure that
    /// grows claims its bytes from `meter` first; a refusal stops the reduction.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn compute_pairs(
        &self,
        dim: usize,
        cols: &[(u64, u64)],
        map: &mut PivotMap,
        map_claim: &mut Claim,
        threads: usize,
        keep_v_for_cocycles: bool,
        edge_lists: &EdgeSource<'_>,
        meter: &MemoryMeter,
    ) -> Result<Pairs, OverCap> {
        let mut adj_claim = Claim::default();
        let use_bits = self.n <= MAX_BITS_VERTICES && self.n > 0;
        if use_bits {
            adj_claim.set(meter, vec_bytes::<u64>(self.n * self.n.div_ceil(64)))?;
        }
        let mut adj = use_bits.then(|| AdjacencyBits::new(self.n, edge_lists, self.binom));
        if threads > 1 && !keep_v_for_cocycles {
            let pairs = self.compute_pairs_concurrent(
                dim, cols, map, map_claim, threads, &mut adj, edge_lists, meter,
            );
            drop(adj);
            adj_claim.release(meter);
            return pairs;
        }
        let key_of = |a: usize, b: usize| self.cx.edge_length(a, b).key();
        let mut pairs = Pairs {
            outcomes: Vec::new(),
            store: ColumnStore::default(),
            essential_v: Vec::new(),
            claim: Claim::default(),
        };
        let mut ws = Workspace::new(meter);
        // Records a column's outcome (the pivot must not be in `map` yet).
        let record = |j: usize,
                      outcome: Outcome<V::Entry>,
                      v: &[VEntry],
                      map: &mut PivotMap,
                      map_claim: &mut Claim,
                      pairs: &mut Pairs|
         -> Result<(), OverCap> {
            let o = &mut pairs.outcomes;
            if o.len() == o.capacity() {
                let cap = grown_capacity(o.capacity(), o.len() + 1);
                pairs
                    .claim
                    .grow_by(meter, vec_bytes::<(usize, u64)>(cap - o.capacity()))?;
            }
            match outcome {
                Outcome::Pivot(pv) => {
                    if map.len() >= map.capacity() {
                        map_claim.at_least(
                            meter,
                            map_bytes_after_insert(map.len(), map.capacity(), 16),
                        )?;
                    }
                    pairs.store.push_column(j, v, meter)?;
                    map.insert(pv.idx(), pack_pivot(j, pv.coef()));
                    if pv.key() > cols[j].0 {
                        pairs.outcomes.push((j, pv.key()));
                    }
                }
                // Zero length, and found again through the zero-apparent facet test.
                Outcome::Apparent(_) => {}
                Outcome::Essential => {
                    if keep_v_for_cocycles {
                        let e = &pairs.essential_v;
                        let mut bytes = vec_bytes::<VEntry>(v.len());
                        if e.len() == e.capacity() {
                            let cap = grown_capacity(e.capacity(), e.len() + 1);
                            bytes += vec_bytes::<Vec<VEntry>>(cap - e.capacity());
                        }
                        pairs.claim.grow_by(meter, bytes)?;
                        pairs.essential_v.push(v.to_vec());
                    }
                    pairs.outcomes.push((j, u64::MAX));
                }
            }
            Ok(())
        };
        if threads <= 1 {
            for j in 0..cols.len() {
                if let Some(a) = adj.as_mut() {
                    a.shrink_to(cols[j].0, edge_lists, self.binom, self.n, key_of);
                }
                let outcome =
                    self.reduce_full(&mut ws, dim, cols, j, map, &pairs.store, adj.as_ref())?;
                let v = std::mem::take(&mut ws.v_out);
                let r = record(j, outcome, &v, map, map_claim, &mut pairs);
                ws.v_out = v;
                r?;
            }
        } else {
            let mut start = 0usize;
            let mut block = 64usize;
            while start < cols.len() {
                let end = (start + block).min(cols.len());
                if let Some(a) = adj.as_mut() {
                    a.shrink_to(cols[start].0, edge_lists, self.binom, self.n, key_of);
                }
                let adj_ro = adj.as_ref();
                // The block's first-pass results (their reduction columns are claimed one by one).
                let mut block_claim = Claim::default();
                block_claim.set(meter, vec_bytes::<FirstPass<V::Entry>>(end - start))?;
                let first: Vec<FirstPass<V::Entry>> = {
                    let map_ro: &PivotMap = map;
                    let store_ro = &pairs.store;
                    (start..end)
                        .into_par_iter()
                        .with_min_len(16)
                        .map_init(
                            || Workspace::new(meter),
                            |ws, j| {
                                let outcome =
                                    self.reduce_full(ws, dim, cols, j, map_ro, store_ro, adj_ro);
                                let v = if outcome.is_err() || ws.v_out.is_empty() {
                                    Vec::new()
                                } else if meter.grow(vec_bytes::<VEntry>(ws.v_out.len())).is_err() {
                                    return FirstPass {
                                        outcome: Err(OverCap),
                                        v: Vec::new(),
                                    };
                                } else {
                                    ws.v_out.clone()
                                };
                                FirstPass { outcome, v }
                            },
                        )
                        .collect()
                };
                let first_v_bytes: u64 =
                    first.iter().map(|fp| vec_bytes::<VEntry>(fp.v.len())).sum();
                block_claim.grow_by_granted(first_v_bytes);
                if first.iter().any(|fp| fp.outcome.is_err()) {
                    return Err(OverCap);
                }
                let mut redone = 0usize;
                for (off, fp) in first.into_iter().enumerate() {
                    let j = start + off;
                    let Ok(outcome) = fp.outcome else {
                        return Err(OverCap);
                    };
                    if let Outcome::Pivot(pv) = outcome
                        && map.contains_key(&pv.idx())
                    {
                        // Conflict: the pivot was claimed earlier in this block; redo.
                        redone += 1;
                        let outcome =
                            self.reduce_full(&mut ws, dim, cols, j, map, &pairs.store, adj_ro)?;
                        let v = std::mem::take(&mut ws.v_out);
                        let r = record(j, outcome, &v, map, map_claim, &mut pairs);
                        ws.v_out = v;
                        r?;
                    } else {
                        record(j, outcome, &fp.v, map, map_claim, &mut pairs)?;
                    }
                }
                block_claim.release(meter);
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
        drop(adj);
        adj_claim.release(meter);
        Ok(pairs)
    }
}

/// What [`Reducer::compute_pairs`] returns: `(column, death key)` of the intervals of positive
/// length (`u64::MAX` = essential), the stored reduction columns, and the reduction columns of
/// the essential classes (only for cocycles).
pub(super) struct Pairs {
    pub(super) outcomes: Vec<(usize, u64)>,
    pub(super) store: ColumnStore,
    pub(super) essential_v: Vec<Vec<VEntry>>,
    /// Bytes of `outcomes` and `essential_v`.
    pub(super) claim: Claim,
}

impl Pairs {
    pub(super) fn release(&mut self, meter: &MemoryMeter) {
        self.store.release(meter);
        self.claim.release(meter);
    }
}
