//! The reducer and a column's start: field arithmetic mod `p`, the pivot of a working heap, and
//! Ripser's `initialize_coboundary_and_pivot` (with the emergent-pair shortcut) and
//! `add_simplex_coboundary`. Coboundaries are never stored: they are enumerated on the fly from
//! the combinatorial number system ([`Complex::for_each_cofacet`]).

use super::edge_streams::{NeighborLists, StreamHeap, start_edge_stream};
use super::{Workspace, with_vertex};
use crate::adjacency_bits::AdjacencyBits;
use crate::binomial::BinomialTable;
use crate::complex::Complex;
use crate::heap_entry::HeapEntry;
use crate::memory_meter::OverCap;
use crate::pivot_map::PivotMap;
use crate::quaternary_heap::QuaternaryHeap;
use crate::value::Value;

/// How [`Reducer::init_column`] leaves a column: `Ok(pivot)` with the coboundary materialised,
/// or `Err((pivot, apparent))` for an emergent pair (`apparent`: a zero-apparent pair).
pub(super) type ColumnStart<E> = Result<Option<E>, (E, bool)>;

/// What every reduction step reads: the complex, the binomial table, the threshold and the
/// coefficient field (with its table of inverses).
pub(super) struct Reducer<'a, V: Value, C: Complex<V>> {
    pub(super) cx: &'a C,
    pub(super) binom: &'a BinomialTable,
    pub(super) n: usize,
    pub(super) thr: V,
    pub(super) p: u32,
    /// Sorted neighbour rows for the lazy edge coboundaries of dimension 1 (dense inputs whose
    /// rows the memory meter granted; see [`super::edge_streams`]).
    pub(super) lists: Option<NeighborLists<V>>,
    inverse: Vec<u32>,
    _v: std::marker::PhantomData<V>,
}

impl<'a, V: Value, C: Complex<V>> Reducer<'a, V, C> {
    /// The reducer of `cx` up to the diameter `thr`, with coefficients in Z/`p` (`p` prime).
    pub(super) fn new(cx: &'a C, binom: &'a BinomialTable, thr: V, p: u32) -> Self {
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
        Self {
            cx,
            binom,
            n: cx.n(),
            thr,
            p,
            lists: None,
            inverse,
            _v: std::marker::PhantomData,
        }
    }
}

impl<V: Value, C: Complex<V>> Reducer<'_, V, C> {
    #[inline]
    pub(super) fn neg(&self, c: u32) -> u32 {
        if c == 0 { 0 } else { self.p - c }
    }

    /// `a b mod p`.
    #[inline]
    pub(super) fn mul(&self, a: u32, b: u32) -> u32 {
        ((u64::from(a) * u64::from(b)) % u64::from(self.p)) as u32
    }

    /// The factor that cancels a pivot of coefficient `c` with a column whose pivot has
    /// coefficient `pivot_coef`: `-c / pivot_coef mod p`.
    #[inline]
    pub(super) fn cancel_factor(&self, c: u32, pivot_coef: u32) -> u32 {
        self.neg(self.mul(c, self.inverse[pivot_coef as usize]))
    }

    /// Pops entries until a nonzero combined entry is found (the pivot), which is removed.
    #[inline]
    pub(super) fn pop_pivot<H: PivotSource<V::Entry>>(&self, heap: &mut H) -> Option<V::Entry> {
        while let Some(top) = heap.pop() {
            // Coefficients are reduced (< p < 2^16), so the running sum stays below 2p.
            let mut coef = top.coef();
            while heap.peek_idx() == Some(top.idx()) {
                let Some(nx) = heap.pop() else { break };
                coef += nx.coef();
                if coef >= self.p {
                    coef -= self.p;
                }
            }
            if coef != 0 {
                return Some(top.with_coef(coef));
            }
        }
        None
    }

    /// The pivot of the working coboundary (its heap and its edge streams), left in place.
    #[inline]
    pub(super) fn get_pivot(
        &self,
        ws: &mut Workspace<V::Entry>,
    ) -> Result<Option<V::Entry>, OverCap> {
        let Some(lists) = self.lists.as_ref().filter(|_| ws.streams.streams() > 0) else {
            let p = self.pop_pivot(&mut ws.cob);
            if let Some(e) = p {
                ws.cob.push(e);
            }
            return Ok(p);
        };
        let p = self.pop_pivot(&mut Merged {
            heap: &mut ws.cob,
            streams: &mut ws.streams,
            lists,
            cx: self.cx,
            binom: self.binom,
        });
        if let Some(e) = p {
            ws.reserve_cob(1, self.p)?;
            ws.cob.push(e);
        }
        Ok(p)
    }

    /// Pushes `coef * coboundary(simplex)` onto the working coboundary (for an edge with the
    /// neighbour rows: its triangles of the edge's own diameter onto the heap, the rest as a
    /// stream).
    pub(super) fn add_simplex_coboundary(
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
        if let (Some(lists), &[a, b]) = (self.lists.as_ref(), &ws.verts[..]) {
            ws.reserve_stream()?;
            start_edge_stream(
                &mut ws.streams,
                &mut ws.buf,
                (a, b),
                key,
                (coef, neg),
                lists,
                self.cx,
                self.binom,
            );
        } else {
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
        }
        ws.reserve_cob(ws.buf.len(), self.p)?;
        ws.cob.append(&mut ws.buf);
        Ok(())
    }

    /// Initialises the working coboundary of column `(key, idx)`. Returns `Err((pivot,
    /// apparent))` for an emergent pair (coboundary not materialised; `apparent` if it is a
    /// zero-apparent pair), `Ok(pivot)` otherwise. A candidate that is not in `map` but forms a
    /// zero-apparent pair with another simplex is taken (that pair is not stored in `map`).
    pub(super) fn init_column(
        &self,
        ws: &mut Workspace<V::Entry>,
        key: u64,
        idx: u64,
        dim: usize,
        map: &PivotMap,
        adj: Option<&AdjacencyBits>,
    ) -> Result<ColumnStart<V::Entry>, OverCap> {
        ws.cob.clear();
        ws.streams.clear();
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
            if self.lists.is_some() && dim == 1 {
                // The emergent test is done: the coboundary can be a stream.
                self.add_simplex_coboundary(ws, key, idx, 1, dim)?;
                return Ok(Ok(self.get_pivot(ws)?));
            }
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
        Ok(Ok(self.get_pivot(ws)?))
    }
}

/// What [`Reducer::pop_pivot`] pops from: a heap, or a heap merged with edge streams.
pub(super) trait PivotSource<E> {
    fn pop(&mut self) -> Option<E>;
    /// The index of the entry [`pop`](Self::pop) would return.
    fn peek_idx(&self) -> Option<u64>;
}

impl<E: HeapEntry> PivotSource<E> for QuaternaryHeap<E> {
    #[inline]
    fn pop(&mut self) -> Option<E> {
        QuaternaryHeap::pop(self)
    }
    #[inline]
    fn peek_idx(&self) -> Option<u64> {
        QuaternaryHeap::peek(self).map(E::idx)
    }
}

/// The working coboundary: its heap and its edge streams, popped in one order.
struct Merged<'w, 'c, E, V, C> {
    heap: &'w mut QuaternaryHeap<E>,
    streams: &'w mut StreamHeap<E>,
    lists: &'c NeighborLists<V>,
    cx: &'c C,
    binom: &'c BinomialTable,
}

impl<E: HeapEntry, V: Value, C: Complex<V>> PivotSource<E> for Merged<'_, '_, E, V, C> {
    #[inline]
    fn pop(&mut self) -> Option<E> {
        match (self.heap.peek(), self.streams.peek_slotted()) {
            (Some(h), Some(s)) if s > h => self.streams.pop(self.lists, self.cx, self.binom),
            (Some(_), _) => self.heap.pop(),
            (None, Some(_)) => self.streams.pop(self.lists, self.cx, self.binom),
            (None, None) => None,
        }
    }
    #[inline]
    fn peek_idx(&self) -> Option<u64> {
        match (self.heap.peek(), self.streams.peek_slotted()) {
            (Some(h), Some(s)) => Some(h.max(s).idx()),
            (h, s) => h.or(s).map(E::idx),
        }
    }
}
