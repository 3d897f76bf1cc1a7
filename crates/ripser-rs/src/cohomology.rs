//! The persistent cohomology reduction (Ripser's algorithm, Bauer 2021): dimension 0 by union–find,
//! higher dimensions by column reduction of the coboundary matrix in reverse filtration order with
//! clearing, implicit coboundaries, the emergent-pair shortcut, and a blocked parallel scheme whose
//! result is identical to the sequential reduction for any thread count. Zero-apparent pairs are
//! kept out of the pivot map: a pivot that misses the map is tested for a zero-apparent facet,
//! whose coboundary is then added (as in Ripser 1.2).
//!
//! Filtration order (Ripser's): simplices by diameter, ties by *decreasing* combinatorial index.
//! Columns are processed in the reverse order (diameter descending, index ascending); the pivot of
//! a coboundary column is its entry that comes first in the filtration.

use rayon::prelude::*;

mod concurrent;

use crate::adjacency_bits::{AdjacencyBits, EdgeSource, MAX_BITS_VERTICES};
use crate::barcodes::{Cocycle, CocycleEntry, Interval};
use crate::binomial::BinomialTable;
use crate::complex::{Complex, IndexCursor};
use crate::error::RipserError;
use crate::heap_entry::HeapEntry;
use crate::memory_meter::{
    Claim, MemoryMeter, OverCap, capacity_within_cap, grown_capacity, map_bytes,
    map_bytes_after_insert, vec_bytes,
};
use crate::pivot_map::{PivotMap, pack_pivot, pivot_map_with_capacity, unpack_pivot};
use crate::quaternary_heap::QuaternaryHeap;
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
    /// Number of edges of length `<= threshold` (capacity of the edge list).
    pub n_edges: usize,
}

/// Output of the engine, in Ripser's reporting order.
#[derive(Debug, Clone, Default)]
pub(crate) struct RawBarcodes {
    pub dims: Vec<Vec<Interval>>,
    pub cocycles: Option<Vec<Vec<Cocycle>>>,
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
    ranges_claim: Claim,
    entries_claim: Claim,
}

impl ColumnStore {
    /// Stores column `j` (nothing if empty); refuses if the meter's cap would be exceeded.
    fn push_column(&mut self, j: usize, v: &[VEntry], meter: &MemoryMeter) -> Result<(), OverCap> {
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
    fn release(&mut self, meter: &MemoryMeter) {
        self.ranges_claim.release(meter);
        self.entries_claim.release(meter);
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

/// Grows `heap` to hold `k` more entries, claiming the new capacity from the meter first
/// (amortised doubling).
///
/// Near the memory cap, where doubling would be refused, the heap is compacted first: its entries
/// are sorted, those of one simplex merged (coefficients added mod `p`) and those that cancel
/// dropped (the working columns of hard reductions hold many such pairs). If that leaves less
/// than a quarter of the heap free, it grows by what the cap still allows (doubling, or just
/// enough to leave an eighth free); the growth is refused only if neither fits and less than an
/// eighth of it is free. Near the cap the reduction trades time for memory instead of stopping;
/// away from it none of this runs.
#[inline]
fn reserve_heap<E: HeapEntry>(
    heap: &mut QuaternaryHeap<E>,
    claim: &mut Claim,
    meter: &MemoryMeter,
    k: usize,
    p: u32,
) -> Result<(), OverCap> {
    if heap.len() + k <= heap.capacity() {
        return Ok(());
    }
    grow_heap(heap, claim, meter, k, p)
}

/// The growing part of [`reserve_heap`] (rare: out of line).
#[inline(never)]
fn grow_heap<E: HeapEntry>(
    heap: &mut QuaternaryHeap<E>,
    claim: &mut Claim,
    meter: &MemoryMeter,
    k: usize,
    p: u32,
) -> Result<(), OverCap> {
    let need = heap.len() + k;
    let bytes = |cap: usize| QuaternaryHeap::<E>::bytes_for(cap);
    let fits =
        |claim: &Claim, cap: usize| meter.would_fit(bytes(cap).saturating_sub(claim.bytes()));
    let grow = |heap: &mut QuaternaryHeap<E>, claim: &mut Claim, cap: usize| {
        claim.at_least(meter, bytes(cap))?;
        heap.reserve_total(cap);
        Ok(())
    };
    let doubled = grown_capacity(heap.capacity(), need);
    if fits(claim, doubled) {
        return grow(heap, claim, doubled);
    }
    if heap.is_empty() {
        // Nothing to compact (a capacity left from an earlier column).
        let c = capacity_within_cap(meter, claim.bytes(), heap.capacity(), need, bytes);
        return grow(heap, claim, c);
    }
    compact(heap, p);
    #[cfg(test)]
    COMPACTIONS.with(|c| c.set(c.get() + 1));
    let (need, cap) = (heap.len() + k, heap.capacity());
    if need <= cap && cap - need >= cap / 4 {
        return Ok(());
    }
    // Every growth from here leaves an eighth of the heap free, so that each compaction pays
    // for at least that many pushes; if none fits, go on in the room left only while that is an
    // eighth or more, else refuse (rather than compact at every push).
    let least = need.saturating_add(cap / 8);
    match [least.max(cap.saturating_mul(2)), least]
        .into_iter()
        .find(|&c| fits(claim, c))
    {
        Some(c) => grow(heap, claim, c),
        None if need <= cap && cap - need >= cap / 8 => Ok(()),
        None => grow(heap, claim, least),
    }
}

#[cfg(test)]
thread_local! {
    /// Compactions run on this thread (the tests check that capped runs take that path).
    pub(crate) static COMPACTIONS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// Sorts the heap's entries, merging those of one simplex and dropping those that cancel (see
/// [`reserve_heap`]). The pops that follow give the same column.
fn compact<E: HeapEntry>(heap: &mut QuaternaryHeap<E>, p: u32) {
    heap.rewrite(|v| {
        v.sort_unstable_by(|a, b| b.cmp(a));
        let (mut w, mut r) = (0, 0);
        while r < v.len() {
            let e = v[r];
            let mut c = e.coef();
            r += 1;
            while r < v.len() && v[r].idx() == e.idx() {
                c = (c + v[r].coef()) % p;
                r += 1;
            }
            if c != 0 {
                v[w] = e.with_coef(c);
                w += 1;
            }
        }
        w
    });
}

/// Per-thread scratch space. Its heaps and buffers claim their capacity from the meter before
/// they grow and give it back when the workspace is dropped.
struct Workspace<'m, E: HeapEntry> {
    cob: QuaternaryHeap<E>,
    red: QuaternaryHeap<E>,
    buf: Vec<E>,
    verts: Vec<usize>,
    /// Scratch vertex lists of the zero-apparent-pair test.
    tverts: Vec<usize>,
    fverts: Vec<usize>,
    v_out: Vec<VEntry>,
    meter: &'m MemoryMeter,
    cob_claim: Claim,
    red_claim: Claim,
    buf_claim: Claim,
    v_out_claim: Claim,
}

impl<'m, E: HeapEntry> Workspace<'m, E> {
    fn new(meter: &'m MemoryMeter) -> Self {
        Self {
            cob: QuaternaryHeap::new(E::new(0, 0, 0)),
            red: QuaternaryHeap::new(E::new(0, 0, 0)),
            buf: Vec::new(),
            verts: Vec::new(),
            tverts: Vec::new(),
            fverts: Vec::new(),
            v_out: Vec::new(),
            meter,
            cob_claim: Claim::default(),
            red_claim: Claim::default(),
            buf_claim: Claim::default(),
            v_out_claim: Claim::default(),
        }
    }

    /// Makes room for `k` more entries in the working coboundary.
    #[inline]
    fn reserve_cob(&mut self, k: usize, p: u32) -> Result<(), OverCap> {
        reserve_heap(&mut self.cob, &mut self.cob_claim, self.meter, k, p)
    }

    /// Makes room for `k` more entries in the working reduction column.
    #[inline]
    fn reserve_red(&mut self, k: usize, p: u32) -> Result<(), OverCap> {
        reserve_heap(&mut self.red, &mut self.red_claim, self.meter, k, p)
    }

    /// Makes room for the (at most `n`) cofacets of one simplex in the buffer.
    #[inline]
    fn reserve_buf(&mut self, n: usize) -> Result<(), OverCap> {
        if n > self.buf.capacity() {
            self.buf_claim.at_least(self.meter, vec_bytes::<E>(n))?;
            self.buf.reserve_exact(n - self.buf.len());
        }
        Ok(())
    }

    /// Makes room for `k` entries in the output reduction column (cleared before).
    #[inline]
    fn reserve_v_out(&mut self, k: usize) -> Result<(), OverCap> {
        if k > self.v_out.capacity() {
            let cap = capacity_within_cap(
                self.meter,
                self.v_out_claim.bytes(),
                self.v_out.capacity(),
                k,
                vec_bytes::<VEntry>,
            );
            self.v_out_claim
                .at_least(self.meter, vec_bytes::<VEntry>(cap))?;
            self.v_out.reserve_exact(cap - self.v_out.len());
        }
        Ok(())
    }
}

impl<E: HeapEntry> Drop for Workspace<'_, E> {
    fn drop(&mut self) {
        self.cob_claim.release(self.meter);
        self.red_claim.release(self.meter);
        self.buf_claim.release(self.meter);
        self.v_out_claim.release(self.meter);
    }
}

/// How a column ended.
#[derive(Clone, Copy, Debug)]
enum Outcome<E> {
    /// Paired with the given pivot.
    Pivot(E),
    /// A zero-apparent pair with the given pivot: neither stored in the pivot map nor recorded
    /// (it has zero persistence); later reductions find it through
    /// [`Reducer::zero_apparent_facet`].
    Apparent(E),
    /// Reduced to zero: an essential class.
    Essential,
}

/// How [`Reducer::init_column`] leaves a column: `Ok(pivot)` with the coboundary materialised,
/// or `Err((pivot, apparent))` for an emergent pair (`apparent`: a zero-apparent pair).
type ColumnStart<E> = Result<Option<E>, (E, bool)>;

/// Result of the parallel first pass over one column (reduced against the pivots known at the
/// start of the block).
struct FirstPass<E> {
    outcome: Result<Outcome<E>, OverCap>,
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

    /// `a b mod p`.
    #[inline]
    fn mul(&self, a: u32, b: u32) -> u32 {
        ((u64::from(a) * u64::from(b)) % u64::from(self.p)) as u32
    }

    /// The factor that cancels a pivot of coefficient `c` with a column whose pivot has
    /// coefficient `pivot_coef`: `-c / pivot_coef mod p`.
    #[inline]
    fn cancel_factor(&self, c: u32, pivot_coef: u32) -> u32 {
        self.neg(self.mul(c, self.inverse[pivot_coef as usize]))
    }

    /// Pops entries until a nonzero combined entry is found (the pivot), which is removed.
    #[inline]
    fn pop_pivot(&self, heap: &mut QuaternaryHeap<V::Entry>) -> Option<V::Entry> {
        while let Some(top) = heap.pop() {
            // Coefficients are reduced (< p < 2^16), so the running sum stays below 2p.
            let mut coef = top.coef();
            while let Some(nx) = heap.peek() {
                if nx.idx() != top.idx() {
                    break;
                }
                coef += nx.coef();
                if coef >= self.p {
                    coef -= self.p;
                }
                heap.pop();
            }
            if coef != 0 {
                return Some(top.with_coef(coef));
            }
        }
        None
    }

    #[inline]
    fn get_pivot(&self, heap: &mut QuaternaryHeap<V::Entry>) -> Option<V::Entry> {
        let p = self.pop_pivot(heap);
        if let Some(e) = p {
            heap.push(e);
        }
        p
    }

    /// Ripser's zero-apparent facet of the simplex `(key, idx)` of dimension `dim_t >= 2`: its
    /// filtration-last facet `f` of equal diameter, provided `(key, idx)` is the filtration-first
    /// cofacet of equal diameter of `f` (then `(f, (key, idx))` is a persistence pair of zero
    /// length). Returns `f`'s index and the coefficient of `(key, idx)` in the coboundary of `f`.
    /// `tv` and `fv` are scratch vertex lists; `adj`, when it holds every edge up to `key`, finds
    /// the cofacet candidates by word-wise AND.
    fn zero_apparent_facet(
        &self,
        key: u64,
        idx: u64,
        dim_t: usize,
        tv: &mut Vec<usize>,
        fv: &mut Vec<usize>,
        adj: Option<&AdjacencyBits>,
    ) -> Option<(u64, u32)> {
        if dim_t < 2 {
            return None;
        }
        self.binom.vertices(idx, dim_t, self.n, tv);
        self.zero_apparent_facet_of(key, idx, tv, fv, adj)
    }

    /// [`Self::zero_apparent_facet`] of the simplex `(key, idx)` with the vertices `tv`
    /// (strictly decreasing, at least three).
    fn zero_apparent_facet_of(
        &self,
        key: u64,
        idx: u64,
        tv: &[usize],
        fv: &mut Vec<usize>,
        adj: Option<&AdjacencyBits>,
    ) -> Option<(u64, u32)> {
        let dim_t = tv.len() - 1;
        // Facets in increasing index order (= decreasing filtration order among equal
        // diameters): remove the largest vertex first.
        let mut found = false;
        for r in 0..tv.len() {
            fv.clear();
            fv.extend(
                tv.iter()
                    .enumerate()
                    .filter(|&(q, _)| q != r)
                    .map(|(_, &v)| v),
            );
            found = fv.iter().enumerate().any(|(a, &u)| {
                fv[a + 1..]
                    .iter()
                    .any(|&w| self.cx.edge_length(u, w).key() == key)
            });
            if found {
                break;
            }
        }
        if !found {
            return None;
        }
        let fdim = dim_t - 1;
        let fidx: u64 = fv
            .iter()
            .enumerate()
            .map(|(q, &v)| self.binom.get(v, fdim + 1 - q))
            .sum();
        match self.first_equal_cofacet(key, fidx, fv, adj) {
            Some((i, odd, _)) if i == idx => Some((fidx, if odd { self.p - 1 } else { 1 })),
            _ => None,
        }
    }

    /// The filtration-first cofacet of equal diameter of the simplex `(key, idx)` with vertices
    /// `verts`: its index, whether its coefficient in the coboundary is odd (`-1`), and its new
    /// vertex. With `adj` holding every edge up to `key`, the candidates are the common
    /// neighbours (word-wise AND; the bits may hold longer edges too); otherwise every vertex,
    /// in a scan bounded by the diameter (a candidate drops at its first longer edge).
    fn first_equal_cofacet(
        &self,
        key: u64,
        idx: u64,
        verts: &[usize],
        adj: Option<&AdjacencyBits>,
    ) -> Option<(u64, bool, usize)> {
        let d = V::from_key(key);
        let dim = verts.len() - 1;
        let mut found = None;
        if let Some(adj) = adj.filter(|a| a.holds_all_up_to(key)) {
            adj.for_each_common_desc(verts, |w| {
                let mut cd = d;
                for &v in verts {
                    cd = cd.vmax(self.cx.edge_length(w, v));
                }
                if cd.key() == key {
                    let mut cur = IndexCursor::new(idx);
                    cur.advance(verts, w, self.binom);
                    found = Some((cur.index(w, dim, self.binom), cur.t % 2 == 1, w));
                    false
                } else {
                    true
                }
            });
        } else {
            self.cx
                .for_each_cofacet(verts, d, idx, d, self.binom, false, |_, i, odd, w| {
                    found = Some((i, odd, w));
                    false
                });
        }
        found
    }

    /// Whether the edge `(key, idx)` forms a zero-apparent pair with a triangle: its
    /// filtration-first cofacet of equal diameter has the edge as its zero-apparent facet. This
    /// depends on the filtration alone (not on the reduction), so such a column's outcome, a pair
    /// of length zero that stays out of the pivot map, is known without reducing it. `adj` must
    /// hold every edge up to `key`.
    fn is_apparent_edge(
        &self,
        key: u64,
        idx: u64,
        adj: &AdjacencyBits,
        verts: &mut Vec<usize>,
        tv: &mut Vec<usize>,
        fv: &mut Vec<usize>,
    ) -> bool {
        self.binom.vertices(idx, 1, self.n, verts);
        let Some((ci, _, w)) = self.first_equal_cofacet(key, idx, verts, Some(adj)) else {
            return false;
        };
        with_vertex(verts, w, tv);
        self.zero_apparent_facet_of(key, ci, tv, fv, Some(adj))
            .is_some_and(|(f, _)| f == idx)
    }

    /// Whether the simplex `(key, idx)` with vertices `verts` (dimension >= 2) is the facet of a
    /// zero-apparent pair: its filtration-first cofacet of equal diameter has it as zero-apparent
    /// facet. Like [`Self::is_apparent_edge`], without a bit matrix: the cofacet scan is bounded
    /// by the diameter, so most candidates drop at their first longer edge.
    fn is_apparent_column(
        &self,
        key: u64,
        idx: u64,
        verts: &[usize],
        rv: &mut Vec<usize>,
        fv: &mut Vec<usize>,
    ) -> bool {
        let Some((ci, _, w)) = self.first_equal_cofacet(key, idx, verts, None) else {
            return false;
        };
        with_vertex(verts, w, rv);
        self.zero_apparent_facet_of(key, ci, rv, fv, None)
            .is_some_and(|(f, _)| f == idx)
    }

    /// Pushes `coef * coboundary(simplex)` onto the working coboundary.
    fn add_simplex_coboundary(
        &self,
        ws: &mut Workspace<V::Entry>,
        key: u64,
        idx: u64,
        coef: u32,
        dim: usize,
    ) -> Result<(), OverCap> {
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
            |d, i, odd, _| {
                buf.push(V::Entry::new(d.key(), i, if odd { neg } else { coef }));
                true
            },
        );
        ws.reserve_cob(ws.buf.len(), self.p)?;
        ws.cob.append(&mut ws.buf);
        Ok(())
    }

    /// Initialises the working coboundary of column `(key, idx)`. Returns `Err((pivot,
    /// apparent))` for an emergent pair (coboundary not materialised; `apparent` if it is a
    /// zero-apparent pair), `Ok(pivot)` otherwise. A candidate that is not in `map` but forms a
    /// zero-apparent pair with another simplex is taken (that pair is not stored in `map`).
    fn init_column(
        &self,
        ws: &mut Workspace<V::Entry>,
        key: u64,
        idx: u64,
        dim: usize,
        map: &PivotMap,
        adj: Option<&AdjacencyBits>,
    ) -> Result<ColumnStart<V::Entry>, OverCap> {
        ws.cob.clear();
        ws.red.clear();
        ws.buf.clear();
        // A simplex has at most n cofacets: the buffer never grows past this.
        ws.reserve_buf(self.n)?;
        self.binom.vertices(idx, dim, self.n, &mut ws.verts);
        let mut check_emergent = true;
        if let Some(adj) = adj {
            // The bits hold every edge up to this column's diameter (they shrink with the
            // columns), so the candidate is found by word-wise AND.
            let verts = &ws.verts;
            if let Some((ci, odd, j)) = self.first_equal_cofacet(key, idx, verts, Some(adj))
                && !map.contains_key(&ci)
            {
                with_vertex(verts, j, &mut ws.tverts);
                let zaf =
                    self.zero_apparent_facet_of(key, ci, &ws.tverts, &mut ws.fverts, Some(adj));
                let apparent = zaf.is_some_and(|(f, _)| f == idx);
                if zaf.is_none() || apparent {
                    return Ok(Err((
                        V::Entry::new(key, ci, if odd { self.p - 1 } else { 1 }),
                        apparent,
                    )));
                }
            }
            check_emergent = false;
        }
        let mut emergent = None;
        let buf = &mut ws.buf;
        let (tv, fv) = (&mut ws.tverts, &mut ws.fverts);
        let p = self.p;
        let verts = &ws.verts;
        self.cx.for_each_cofacet(
            verts,
            V::from_key(key),
            idx,
            self.thr,
            self.binom,
            false,
            |d, i, odd, j| {
                let k = d.key();
                let item = V::Entry::new(k, i, if odd { p - 1 } else { 1 });
                if check_emergent && k == key {
                    if !map.contains_key(&i) {
                        with_vertex(verts, j, tv);
                        let zaf = self.zero_apparent_facet_of(key, i, tv, fv, None);
                        let apparent = zaf.is_some_and(|(f, _)| f == idx);
                        if zaf.is_none() || apparent {
                            emergent = Some((item, apparent));
                            return false;
                        }
                    }
                    check_emergent = false;
                }
                buf.push(item);
                true
            },
        );
        if let Some(e) = emergent {
            return Ok(Err(e));
        }
        ws.reserve_cob(ws.buf.len(), self.p)?;
        ws.cob.append(&mut ws.buf);
        Ok(Ok(self.get_pivot(&mut ws.cob)))
    }

    /// Adds columns from `map`, or the coboundaries of zero-apparent facets, until the pivot is
    /// in neither (or the column is zero).
    #[allow(clippy::too_many_arguments)]
    fn reduce(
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
                pivot = self.get_pivot(&mut ws.cob);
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
            pivot = self.get_pivot(&mut ws.cob);
        }
        Ok(None)
    }

    /// Drains the working reduction column into `ws.v_out` (combined, nonzero entries).
    fn drain_reduction(&self, ws: &mut Workspace<V::Entry>) -> Result<(), OverCap> {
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
    fn reduce_full(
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
    fn compute_pairs(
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
struct Pairs {
    outcomes: Vec<(usize, u64)>,
    store: ColumnStore,
    essential_v: Vec<Vec<VEntry>>,
    /// Bytes of `outcomes` and `essential_v`.
    claim: Claim,
}

impl Pairs {
    fn release(&mut self, meter: &MemoryMeter) {
        self.store.release(meter);
        self.claim.release(meter);
    }
}

/// `verts` (strictly decreasing) with `j` (not among them) inserted in its place, into `out`.
#[inline]
fn with_vertex(verts: &[usize], j: usize, out: &mut Vec<usize>) {
    out.clear();
    let at = verts.partition_point(|&v| v > j);
    out.extend_from_slice(&verts[..at]);
    out.push(j);
    out.extend_from_slice(&verts[at..]);
}

/// Edges added to the bit matrix at a time by the apparent-edge filter of dimension 0.
const APPARENT_BLOCK: usize = 512;
/// The same with threads (a block's tests run in parallel).
const APPARENT_BLOCK_PARALLEL: usize = 1 << 14;

/// Sorts columns in Ripser's processing order: diameter descending, index ascending.
fn sort_columns(cols: &mut [(u64, u64)], threads: usize) {
    let cmp = |a: &(u64, u64), b: &(u64, u64)| b.0.cmp(&a.0).then(a.1.cmp(&b.1));
    if threads > 1 {
        cols.par_sort_unstable_by(cmp);
    } else {
        cols.sort_unstable_by(cmp);
    }
}

/// Runs the whole computation. Must be called inside the caller's local rayon pool. The bytes of
/// every structure built here (edges, columns to reduce, pivot maps, reduction columns, working
/// heaps, cocycles) are claimed from `meter` before they grow; a refusal returns
/// [`RipserError::ReductionMemoryCap`].
pub(crate) fn compute_barcodes<V: Value, C: Complex<V>>(
    cx: &C,
    binom: &BinomialTable,
    params: &Params<V>,
    meter: &MemoryMeter,
) -> Result<RawBarcodes, RipserError> {
    compute_barcodes_metered(cx, binom, params, meter).map_err(|OverCap| meter.error())
}

fn compute_barcodes_metered<V: Value, C: Complex<V>>(
    cx: &C,
    binom: &BinomialTable,
    params: &Params<V>,
    meter: &MemoryMeter,
) -> Result<RawBarcodes, OverCap> {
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
    meter.set_dim(0);
    // Fixed-size structures of dimension 0: union-find, the spanning tree, the intervals.
    let mut fixed = Claim::default();
    fixed.set(
        meter,
        vec_bytes::<usize>(n) + n as u64 + vec_bytes::<(u64, u64)>(n) + vec_bytes::<Interval>(n),
    )?;

    // Dimension 0. Edges sorted in column order (diameter descending, index ascending) and
    // processed in reverse, i.e. in filtration order.
    let mut edges_claim = Claim::default();
    edges_claim.set(meter, vec_bytes::<(u64, u64)>(params.n_edges))?;
    let mut edges: Vec<(u64, u64)> = cx.edge_keys(params.threshold, binom, params.n_edges);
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
            a.add_up_to(edges[lo].0, &edges[lo..hi], binom, n);
        }
        flags.clear();
        if let (true, Some(a)) = (params.threads > 1, adj.as_ref()) {
            edges[lo..hi]
                .par_iter()
                .with_min_len(256)
                .map_init(
                    || (Vec::new(), Vec::new(), Vec::new()),
                    |(vs, tv, fv), &(key, idx)| red.is_apparent_edge(key, idx, a, vs, tv, fv),
                )
                .collect_into_vec(&mut flags);
        }
        for (off, &(key, idx)) in edges[lo..hi].iter().enumerate().rev() {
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
                let apparent_edge = match (flags.get(off), adj.as_ref()) {
                    (Some(&f), _) => f,
                    (None, Some(a)) => {
                        red.is_apparent_edge(key, idx, a, &mut verts, &mut tv, &mut fv)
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
            out.dims[0].push(Interval {
                birth: 0.0,
                death: f64::INFINITY,
            });
        }
    }
    if params.max_dim == 0 {
        return Ok(out);
    }
    cols.reverse();
    tree.reverse();
    if params.max_dim == 1 {
        // The edge list is only needed again to assemble dimension 2.
        edges = Vec::new();
        edges_claim.release(meter);
    }
    // All simplices of the current dimension (needed to assemble the next one; dimension 1
    // uses `edges`).
    let mut simplices: Vec<(u64, u64)> = Vec::new();
    let mut simplices_claim = Claim::default();
    let mut out_claim = Claim::default();

    for dim in 1..=params.max_dim {
        meter.set_dim(dim);
        let mut map_claim = Claim::default();
        // Zero-apparent pairs stay out of the map: it starts empty and claims on growth.
        let mut map = pivot_map_with_capacity(0);
        map_claim.set(meter, map_bytes(map.capacity(), 16))?;
        let lists = if edges.is_empty() {
            EdgeSource {
                lists: vec![&cols, &tree],
                apparent: if dim == 1 { &apparent } else { &[] },
            }
        } else {
            EdgeSource {
                lists: vec![&edges],
                apparent: &[],
            }
        };
        let mut pairs = red.compute_pairs(
            dim,
            &cols,
            &mut map,
            &mut map_claim,
            params.threads,
            params.cocycles,
            &lists,
            meter,
        )?;
        drop(lists);
        if dim == 1 {
            apparent = Vec::new();
            apparent_claim.release(meter);
        }
        let bar_bytes = vec_bytes::<Interval>(pairs.outcomes.len());
        out_claim.grow_by(meter, bar_bytes)?;
        let mut ess_it = std::mem::take(&mut pairs.essential_v).into_iter();
        for &(j, death_key) in &pairs.outcomes {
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
                    pairs.store.column(j).to_vec()
                };
                let per_entry = vec_bytes::<usize>(dim + 1) + vec_bytes::<CocycleEntry>(1);
                out_claim.grow_by(
                    meter,
                    per_entry * (v.len() as u64 + 1) + vec_bytes::<Cocycle>(1),
                )?;
                let mut entries = vec![cocycle_entry(binom, n, dim, idx, 1)];
                for e in v {
                    entries.push(cocycle_entry(binom, n, dim, e.idx, e.coef));
                }
                cc[dim].push(Cocycle { entries });
            }
        }
        drop(ess_it);
        pairs.release(meter);
        drop(pairs);
        if dim == params.max_dim {
            break;
        }
        // Assemble the columns of dimension dim + 1 (clearing: skip pivots of dimension dim).
        let thr = params.threshold;
        let keep_all = dim + 1 < params.max_dim;
        let gen_chunk = |chunk: &[(u64, u64)]| -> Result<Assembled, OverCap> {
            let mut verts = Vec::new();
            let (mut tv, mut fv, mut rv) = (Vec::new(), Vec::new(), Vec::new());
            let mut a = Assembled::default();
            let mut over = false;
            for &(key, idx) in chunk {
                binom.vertices(idx, dim, n, &mut verts);
                cx.for_each_cofacet(
                    &verts,
                    V::from_key(key),
                    idx,
                    thr,
                    binom,
                    true,
                    |d, i, _, j| {
                        let k = d.key();
                        if keep_all {
                            if a.all.len() == a.all.capacity() {
                                let cap = grown_capacity(a.all.capacity(), a.all.len() + 1);
                                let b = vec_bytes::<(u64, u64)>(cap - a.all.capacity());
                                if a.claim.grow_by(meter, b).is_err() {
                                    over = true;
                                    return false;
                                }
                            }
                            a.all.push((k, i));
                        }
                        // Clearing: skip the pivots of dimension `dim`, including those of the
                        // zero-apparent pairs (not in the map).
                        // (Only cofacets above `verts[0]`: the new vertex comes first.) A
                        // column that is the facet of a zero-apparent pair is left out too: its
                        // outcome, a pair of length zero outside the pivot map, is known.
                        // Both tests skip the column; the second is the one that usually
                        // holds (a torus sample: 5.9 M of 6.0 M triangles), so it goes first.
                        if !map.contains_key(&i) && {
                            tv.clear();
                            tv.push(j);
                            tv.extend_from_slice(&verts);
                            !red.is_apparent_column(k, i, &tv, &mut rv, &mut fv)
                                && red
                                    .zero_apparent_facet_of(k, i, &tv, &mut fv, None)
                                    .is_none()
                        } {
                            if a.cols.len() == a.cols.capacity() {
                                let cap = grown_capacity(a.cols.capacity(), a.cols.len() + 1);
                                let b = vec_bytes::<(u64, u64)>(cap - a.cols.capacity());
                                if a.claim.grow_by(meter, b).is_err() {
                                    over = true;
                                    return false;
                                }
                            }
                            a.cols.push((k, i));
                        }
                        true
                    },
                );
                if over {
                    a.claim.release(meter);
                    return Err(OverCap);
                }
            }
            Ok(a)
        };
        let current: &[(u64, u64)] = if dim == 1 { &edges } else { &simplices };
        let next = if params.threads > 1 {
            let parts: Vec<Result<Assembled, OverCap>> =
                current.par_chunks(4096).map(gen_chunk).collect();
            let mut parts_claim = Claim::default();
            let mut failed = false;
            for part in &parts {
                match part {
                    Ok(x) => parts_claim.grow_by_granted(x.claim.bytes()),
                    Err(OverCap) => failed = true,
                }
            }
            if failed {
                parts_claim.release(meter);
                return Err(OverCap);
            }
            let parts: Vec<Assembled> = parts.into_iter().flatten().collect();
            let n_cols: usize = parts.iter().map(|x| x.cols.len()).sum();
            let n_all: usize = parts.iter().map(|x| x.all.len()).sum();
            let mut joined = Assembled::default();
            joined.claim.grow_by(
                meter,
                vec_bytes::<(u64, u64)>(n_cols) + vec_bytes::<(u64, u64)>(n_all),
            )?;
            joined.cols.reserve_exact(n_cols);
            joined.all.reserve_exact(n_all);
            for x in parts {
                joined.cols.extend_from_slice(&x.cols);
                joined.all.extend_from_slice(&x.all);
            }
            parts_claim.release(meter);
            joined
        } else {
            gen_chunk(current)?
        };
        drop(map);
        map_claim.release(meter);
        let Assembled {
            cols: mut next_cols,
            all: next_all,
            claim: next_claim,
        } = next;
        sort_columns(&mut next_cols, params.threads);
        cols = next_cols;
        simplices = next_all;
        cols_claim.release(meter);
        simplices_claim.release(meter);
        // The assembled vectors' bytes now belong to `cols` and `simplices`.
        cols_claim = next_claim;
    }
    Ok(out)
}

/// Columns (and, when needed, all simplices) of the next dimension assembled from a chunk of
/// simplices, with the bytes claimed for them.
#[derive(Default)]
struct Assembled {
    cols: Vec<(u64, u64)>,
    all: Vec<(u64, u64)>,
    claim: Claim,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heap_entry::{Packed32, Wide};
    use proptest::prelude::*;
    use std::collections::BTreeMap;

    /// Pops the next simplex with a nonzero combined coefficient (what the reduction's pivot
    /// search does).
    fn pop_combined<E: HeapEntry>(h: &mut QuaternaryHeap<E>, p: u32) -> Option<(u64, u64, u32)> {
        while let Some(top) = h.pop() {
            let mut c = top.coef();
            while let Some(nx) = h.peek() {
                if nx.idx() != top.idx() {
                    break;
                }
                c = (c + nx.coef()) % p;
                h.pop();
            }
            if c != 0 {
                return Some((top.key(), top.idx(), c));
            }
        }
        None
    }

    /// Entries (key, idx, coef); the key is a function of the index, as for simplices.
    fn entry<E: HeapEntry>((idx, coef): (u64, u32)) -> E {
        E::new(idx / 4, idx, coef)
    }

    fn check_compaction<E: HeapEntry>(
        batches: &[Vec<(u64, u32)>],
        pops: &[usize],
        p: u32,
    ) -> Result<(), TestCaseError> {
        let mut plain = QuaternaryHeap::new(E::new(0, 0, 0));
        let mut compacted = QuaternaryHeap::new(E::new(0, 0, 0));
        for (b, &k) in batches.iter().zip(pops) {
            let mut buf: Vec<E> = b.iter().map(|&(i, c)| entry((i, c % p))).collect();
            buf.retain(|e| e.coef() != 0);
            let mut buf2 = buf.clone();
            plain.reserve_total(plain.len() + buf.len());
            plain.append(&mut buf);
            compacted.reserve_total(compacted.len() + buf2.len());
            compacted.append(&mut buf2);
            compact(&mut compacted, p);
            for _ in 0..k {
                prop_assert_eq!(pop_combined(&mut compacted, p), pop_combined(&mut plain, p));
            }
        }
        loop {
            let (a, b) = (pop_combined(&mut compacted, p), pop_combined(&mut plain, p));
            prop_assert_eq!(a, b);
            if a.is_none() {
                return Ok(());
            }
        }
    }

    proptest! {
        /// Compacting the working heap between additions and pops changes nothing the pivot
        /// search sees, for both entry layouts and several moduli.
        #[test]
        fn compaction_keeps_the_column(
            batches in proptest::collection::vec(
                proptest::collection::vec((0u64..60, 1u32..7), 0..40), 1..8),
            pops in proptest::collection::vec(0usize..6, 8),
            p in prop_oneof![Just(2u32), Just(3), Just(5), Just(7)],
        ) {
            check_compaction::<Packed32>(&batches, &pops, p)?;
            check_compaction::<Wide>(&batches, &pops, p)?;
        }
    }

    /// Regression for the capped reduction: a working column of cancelling pairs, whose raw
    /// entries need four times the cap, is held within it by compaction and keeps its content.
    #[test]
    fn heap_of_cancelling_pairs_stays_under_cap() {
        let p = 3;
        let cap_entries = 4096;
        let meter = MemoryMeter::new(QuaternaryHeap::<Packed32>::bytes_for(cap_entries), 0);
        let mut heap = QuaternaryHeap::new(Packed32::new(0, 0, 0));
        let mut claim = Claim::default();
        let mut reference: BTreeMap<u64, u32> = BTreeMap::new();
        // 8 rounds of 2048 entries on 1000 indices: at most 8 survive, the rest cancel mod 3.
        for round in 0..8u64 {
            let mut buf = Vec::new();
            for i in 0..1024u64 {
                let idx = (i * 7 + round) % 1000;
                // Coefficients 1 and 2 cancel mod 3, except at the round's own index.
                buf.push(entry::<Packed32>((idx, 1)));
                buf.push(entry::<Packed32>((idx, if i == round { 1 } else { 2 })));
                let c = reference.entry(idx).or_insert(0);
                *c = (*c + if i == round { 2 } else { 0 }) % p;
            }
            reserve_heap(&mut heap, &mut claim, &meter, buf.len(), p)
                .expect("fits after compaction");
            heap.append(&mut buf);
            // The claim is the heap's capacity, within the cap.
            assert_eq!(
                claim.bytes(),
                QuaternaryHeap::<Packed32>::bytes_for(heap.capacity())
            );
            assert!(heap.capacity() <= cap_entries);
        }
        assert!(
            COMPACTIONS.with(|c| c.get()) >= 2,
            "the cap never forced a compaction"
        );
        let mut got = Vec::new();
        while let Some((_, idx, c)) = pop_combined(&mut heap, p) {
            got.push((idx, c));
        }
        got.sort_unstable();
        let want: Vec<(u64, u32)> = reference.into_iter().filter(|&(_, c)| c != 0).collect();
        assert_eq!(got, want);
    }

    /// A column of distinct entries cannot be compacted: past the cap the growth is refused.
    #[test]
    fn heap_of_distinct_entries_is_refused_at_cap() {
        let cap_entries = 4096;
        let meter = MemoryMeter::new(QuaternaryHeap::<Packed32>::bytes_for(cap_entries), 0);
        let mut heap = QuaternaryHeap::new(Packed32::new(0, 0, 0));
        let mut claim = Claim::default();
        let mut refused = false;
        for round in 0..8u64 {
            let mut buf: Vec<Packed32> =
                (0..1024u64).map(|i| entry((round * 1024 + i, 1))).collect();
            if reserve_heap(&mut heap, &mut claim, &meter, buf.len(), 2).is_err() {
                refused = true;
                break;
            }
            heap.append(&mut buf);
        }
        assert!(refused);
        // Refused only once the distinct entries fill the cap (less than an eighth left).
        assert!(
            (heap.len() + 1024) * 8 > cap_entries * 7,
            "refused early at {} entries",
            heap.len()
        );
        assert_eq!(
            claim.bytes(),
            QuaternaryHeap::<Packed32>::bytes_for(heap.capacity())
        );
    }
}
