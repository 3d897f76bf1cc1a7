//! The reducer and a column's start: field arithmetic mod `p`, the pivot of a working heap, and
//! Ripser's `initialize_coboundary_and_pivot` (with the emergent-pair shortcut) and
//! `add_simplex_coboundary`. Coboundaries are never stored: they are enumerated on the fly from
//! the combinatorial number system ([`Complex::for_each_cofacet`]).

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
    pub(super) fn pop_pivot(&self, heap: &mut QuaternaryHeap<V::Entry>) -> Option<V::Entry> {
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
    pub(super) fn get_pivot(&self, heap: &mut QuaternaryHeap<V::Entry>) -> Option<V::Entry> {
        let p = self.pop_pivot(heap);
        if let Some(e) = p {
            heap.push(e);
        }
        p
    }

    /// Pushes `coef * coboundary(simplex)` onto the working coboundary.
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
}
