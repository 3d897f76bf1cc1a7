//! The coboundary of an edge as a lazy stream in filtration order.
//!
//! Ripser adds a simplex's coboundary to the working column by pushing every cofacet onto the
//! working heap. For an edge of `n` vertices that is up to `n - 2` triangles, and a hard column
//! of dimension 1 adds tens of thousands of edges: its heap holds tens of millions of entries,
//! most of which are never popped (the pivot is found long before), and every pop walks that
//! heap's height through memory (on the 1000-segment cart-pole matrix of `docs/benchmarks.md`,
//! 96 million entries were pushed, 74 million thrown away unpopped, and the heap's pops took 86 %
//! of the time).
//!
//! Here an added edge `{a, b}` becomes a *stream*: its triangles `{a, b, c}` are produced one at
//! a time in the working heap's pop order (diameter ascending, ties by decreasing index), and the
//! working column merges the streams through a small heap of their heads, next to the ordinary
//! heap. A triangle's diameter is `max(d(a, b), d(a, c), d(b, c))`. With every vertex's
//! neighbours sorted by length (ties by decreasing vertex; [`NeighborLists`]), the triangles
//! whose diameter exceeds `d(a, b)` come out of a merge of the two sorted rows of `a` and `b`:
//! the triangle of `c` is emitted when the merge reaches `c` in the row where its distance is the
//! larger one (in `a`'s row on ties), so it is emitted at its diameter, and the index of `{a, b,
//! c}` grows with `c`, so ties come out by decreasing index. The triangles of diameter exactly
//! `d(a, b)` (the `c` within `d(a, b)` of both ends) all share one key and would come out of the
//! merge in the wrong order; they are pushed onto the ordinary heap at once (for the short edges
//! of a hard column, a handful). The column's entries, its pivots and therefore the barcode are
//! exactly those of the eager enumeration; only the work differs: a triangle is produced only if
//! the reduction gets that far, and the heap of heads has one entry per added edge.
//!
//! Used for dimension 1 of dense inputs, whose rows cost `n^2` (value, vertex) pairs (twice the
//! full matrix for `f32`), and of sparse graphs (twice the edges; there an absent edge has
//! infinite length, so its triangles are never emitted). When the memory meter refuses the rows,
//! the eager enumeration is kept.

use rayon::prelude::*;

use crate::binomial::BinomialTable;
use crate::complex::Complex;
use crate::heap_entry::HeapEntry;
use crate::quaternary_heap::QuaternaryHeap;
use crate::value::Value;

/// Every vertex's neighbours within the threshold, by length ascending, ties by decreasing
/// vertex (the order in which their triangles pop).
pub(super) struct NeighborLists<V> {
    /// Row `v` is `items[starts[v]..starts[v + 1]]`.
    starts: Vec<usize>,
    items: Vec<(V, u32)>,
}

impl<V: Value> NeighborLists<V> {
    /// Bytes of the lists whose rows have the lengths `counts`.
    pub(super) fn bytes_for(counts: &[usize]) -> u64 {
        let items: u64 = counts.iter().map(|&c| c as u64).sum();
        items.saturating_mul(std::mem::size_of::<(V, u32)>() as u64)
            + (counts.len() as u64 + 1) * std::mem::size_of::<usize>() as u64
    }

    /// How many neighbours within `thr` each vertex of `cx` has (the rows' lengths); `None` if
    /// the allocator refuses the `n` counts.
    pub(super) fn row_lengths<C: Complex<V>>(cx: &C, thr: V, threads: usize) -> Option<Vec<usize>> {
        let mut counts = Vec::new();
        counts.try_reserve_exact(cx.n()).ok()?;
        counts.resize(cx.n(), 0usize);
        let count = |(v, k): (usize, &mut usize)| cx.for_each_neighbor(v, thr, |_, _| *k += 1);
        if threads > 1 {
            counts.par_iter_mut().enumerate().for_each(count);
        } else {
            counts.iter_mut().enumerate().for_each(count);
        }
        Some(counts)
    }

    /// The lists of `cx` up to `thr`, whose rows have the lengths `counts`
    /// ([`row_lengths`](Self::row_lengths)); rows sorted in parallel on the caller's pool when
    /// `threads > 1` (the result does not depend on it). `None` if the allocator refuses them
    /// (the caller has claimed [`bytes_for`](Self::bytes_for) from the meter).
    pub(super) fn build<C: Complex<V>>(
        cx: &C,
        thr: V,
        counts: &[usize],
        threads: usize,
    ) -> Option<Self> {
        let n = cx.n();
        debug_assert_eq!(counts.len(), n);
        let mut starts = Vec::new();
        starts.try_reserve_exact(n + 1).ok()?;
        starts.push(0usize);
        for c in counts {
            starts.push(starts.last().copied().unwrap_or(0) + c);
        }
        let total = starts[n];
        let mut items = Vec::new();
        items.try_reserve_exact(total).ok()?;
        items.resize(total, (V::ZERO, 0u32));
        let mut rows: Vec<(usize, &mut [(V, u32)])> = Vec::with_capacity(n);
        let mut rest: &mut [(V, u32)] = &mut items;
        for (v, &c) in counts.iter().enumerate() {
            let (row, tail) = rest.split_at_mut(c);
            rows.push((v, row));
            rest = tail;
        }
        let fill = |(v, row): (usize, &mut [(V, u32)])| {
            let mut k = 0;
            cx.for_each_neighbor(v, thr, |c, d| {
                if let Some(slot) = row.get_mut(k) {
                    *slot = (d, c as u32);
                }
                k += 1;
            });
            row.sort_unstable_by(|x, y| x.0.key().cmp(&y.0.key()).then(y.1.cmp(&x.1)));
        };
        if threads > 1 {
            rows.into_par_iter().for_each(fill);
        } else {
            rows.into_iter().for_each(fill);
        }
        Some(Self { starts, items })
    }

    #[inline]
    fn row(&self, v: usize) -> &[(V, u32)] {
        &self.items[self.starts[v]..self.starts[v + 1]]
    }
}

/// Index of the triangle `{a, b, c}` (`a > b`, `c` neither) in the combinatorial number system.
#[inline]
fn triangle_index(a: usize, b: usize, c: usize, binom: &BinomialTable) -> u64 {
    if c > a {
        binom.get(c, 3) + binom.get(a, 2) + binom.get(b, 1)
    } else if c > b {
        binom.get(a, 3) + binom.get(c, 2) + binom.get(b, 1)
    } else {
        binom.get(a, 3) + binom.get(b, 2) + binom.get(c, 1)
    }
}

/// The rest of one added edge's coboundary: positions in the rows of `a` and `b`, the
/// coefficient of its triangles (`neg` for those whose new vertex lies between `b` and `a`) and
/// that of its current head.
#[derive(Clone, Copy, Debug)]
struct Stream {
    a: u32,
    b: u32,
    ia: u32,
    ib: u32,
    coef: u32,
    neg: u32,
    head_coef: u32,
}

/// The lazily enumerated part of a working coboundary: the streams of the added edges and a heap
/// of their next entries, each holding its stream's slot where the coefficient goes (the entry
/// order breaks ties of equal simplices by it: any fixed order will do).
#[derive(Debug)]
pub(super) struct StreamHeap<E> {
    heads: QuaternaryHeap<E>,
    streams: Vec<Stream>,
}

impl<E: HeapEntry> Default for StreamHeap<E> {
    fn default() -> Self {
        Self {
            heads: QuaternaryHeap::new(E::new(0, 0, 0)),
            streams: Vec::new(),
        }
    }
}

impl<E: HeapEntry> StreamHeap<E> {
    /// Drops every stream (keeps the allocations).
    #[inline]
    pub(super) fn clear(&mut self) {
        self.heads.clear();
        self.streams.clear();
    }

    /// The next entry of the merged streams, with its stream's slot in place of its coefficient
    /// (its position in the pop order is the entry's).
    #[inline]
    pub(super) fn peek_slotted(&self) -> Option<E> {
        self.heads.peek()
    }

    /// Number of streams started since the last [`clear`](Self::clear).
    #[inline]
    pub(super) fn streams(&self) -> usize {
        self.streams.len()
    }

    /// Streams the store and the heads can hold without reallocating.
    #[inline]
    pub(super) fn capacity(&self) -> usize {
        self.streams.capacity().min(self.heads.capacity())
    }

    /// Heap bytes of stores of `cap` streams.
    pub(super) fn bytes_for(cap: usize) -> u64 {
        (cap as u64) * std::mem::size_of::<Stream>() as u64 + QuaternaryHeap::<E>::bytes_for(cap)
    }

    /// Makes room for `cap` streams in all (the caller has claimed the bytes).
    pub(super) fn reserve_total(&mut self, cap: usize) {
        if cap > self.streams.capacity() {
            self.streams.reserve_exact(cap - self.streams.len());
        }
        self.heads.reserve_total(cap);
    }

    /// Removes and returns the next entry of the merged streams, advancing its stream.
    #[inline]
    pub(super) fn pop<V: Value, C: Complex<V>>(
        &mut self,
        lists: &NeighborLists<V>,
        cx: &C,
        binom: &BinomialTable,
    ) -> Option<E> {
        let top = self.heads.peek()?;
        let slot = top.coef();
        let s = &mut self.streams[slot as usize];
        let entry = top.with_coef(s.head_coef);
        match next_entry::<V, C, E>(s, lists, cx, binom) {
            Some(e) => {
                s.head_coef = e.coef();
                self.heads.replace_top(e.with_coef(slot));
            }
            None => {
                self.heads.pop();
            }
        }
        if let Some(next) = self.heads.peek() {
            // Start loading the next stream's state and rows while the caller compares.
            let n = &self.streams[next.coef() as usize];
            std::hint::black_box(lists.items.get(lists.starts[n.a as usize] + n.ia as usize));
            std::hint::black_box(lists.items.get(lists.starts[n.b as usize] + n.ib as usize));
        }
        Some(entry)
    }
}

/// Starts the stream of `coef * coboundary({a, b})` (`a > b`, length key `key`): the triangles
/// of diameter `d(a, b)` go into `eager` (the caller pushes them onto the ordinary heap), the
/// rest into `heap`, which must have room for one more stream.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn start_edge_stream<V: Value, C: Complex<V>, E: HeapEntry>(
    heap: &mut StreamHeap<E>,
    eager: &mut Vec<E>,
    (a, b): (usize, usize),
    key: u64,
    (coef, neg): (u32, u32),
    lists: &NeighborLists<V>,
    cx: &C,
    binom: &BinomialTable,
) {
    let ra = lists.row(a);
    let mut ia = 0usize;
    while ia < ra.len() && ra[ia].0.key() <= key {
        let c = ra[ia].1 as usize;
        ia += 1;
        if c != b && cx.edge_length(b, c).key() <= key {
            let cf = if c > b && c < a { neg } else { coef };
            eager.push(E::new(key, triangle_index(a, b, c, binom), cf));
        }
    }
    let ib = lists.row(b).partition_point(|x| x.0.key() <= key);
    let mut s = Stream {
        a: a as u32,
        b: b as u32,
        ia: ia as u32,
        ib: ib as u32,
        coef,
        neg,
        head_coef: 0,
    };
    if let Some(e) = next_entry::<V, C, E>(&mut s, lists, cx, binom) {
        let slot = heap.streams.len() as u32;
        s.head_coef = e.coef();
        heap.streams.push(s);
        heap.heads.push(e.with_coef(slot));
    }
}

/// The next triangle of stream `s` whose diameter exceeds its edge's length (see the module doc).
#[inline]
fn next_entry<V: Value, C: Complex<V>, E: HeapEntry>(
    s: &mut Stream,
    lists: &NeighborLists<V>,
    cx: &C,
    binom: &BinomialTable,
) -> Option<E> {
    let (a, b) = (s.a as usize, s.b as usize);
    let (ra, rb) = (lists.row(a), lists.row(b));
    loop {
        let from_a = match (ra.get(s.ia as usize), rb.get(s.ib as usize)) {
            (None, None) => return None,
            (Some(_), None) => true,
            (None, Some(_)) => false,
            (Some(&(da, ca)), Some(&(db, cb))) => {
                let (ka, kb) = (da.key(), db.key());
                ka < kb || (ka == kb && ca >= cb)
            }
        };
        let (d, c, emit) = if from_a {
            let (d, c) = ra[s.ia as usize];
            s.ia += 1;
            let c = c as usize;
            (d, c, c != b && cx.edge_length(b, c).key() <= d.key())
        } else {
            let (d, c) = rb[s.ib as usize];
            s.ib += 1;
            let c = c as usize;
            (d, c, c != a && cx.edge_length(a, c).key() < d.key())
        };
        if emit {
            let cf = if c > b && c < a { s.neg } else { s.coef };
            return Some(E::new(d.key(), triangle_index(a, b, c, binom), cf));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::complex::DenseSquare;
    use crate::heap_entry::Packed32;
    use proptest::prelude::*;

    /// The eager enumeration's entries of `coboundary({a, b})`, sorted in pop order.
    fn eager_sorted(
        cx: &DenseSquare<f32>,
        a: usize,
        b: usize,
        thr: f32,
        binom: &BinomialTable,
    ) -> Vec<(u64, u64, u32)> {
        let verts = [a, b];
        let d = cx.edge_length(a, b);
        let idx = binom.get(a, 2) + binom.get(b, 1);
        let mut out: Vec<Packed32> = Vec::new();
        cx.for_each_cofacet(&verts, d, idx, thr, binom, false, |dd, i, odd, _| {
            out.push(Packed32::new(dd.key(), i, if odd { 6 } else { 1 }));
            true
        });
        out.sort_unstable_by(|x, y| y.cmp(x));
        out.iter().map(|e| (e.key(), e.idx(), e.coef())).collect()
    }

    fn streamed_sorted(
        cx: &DenseSquare<f32>,
        lists: &NeighborLists<f32>,
        a: usize,
        b: usize,
        binom: &BinomialTable,
    ) -> Vec<(u64, u64, u32)> {
        let mut heap = StreamHeap::<Packed32>::default();
        let mut eager = Vec::new();
        let key = cx.edge_length(a, b).key();
        start_edge_stream(&mut heap, &mut eager, (a, b), key, (1, 6), lists, cx, binom);
        eager.sort_unstable_by(|x, y| y.cmp(x));
        let mut out: Vec<(u64, u64, u32)> =
            eager.iter().map(|e| (e.key(), e.idx(), e.coef())).collect();
        // Every eager entry comes before every streamed one, and the stream is in pop order.
        while let Some(e) = heap.pop(lists, cx, binom) {
            out.push((e.key(), e.idx(), e.coef()));
        }
        out
    }

    fn matrix(n: usize, vals: &[u8]) -> DenseSquare<f32> {
        // Few distinct values: many ties, as in integer-valued or rounded inputs.
        let lower: Vec<f32> = (0..n * (n - 1) / 2)
            .map(|k| f32::from(vals[k % vals.len()] % 7))
            .collect();
        DenseSquare::from_lower(n, lower)
    }

    proptest! {
        #[test]
        fn stream_is_the_eager_coboundary_in_pop_order(
            n in 3usize..14,
            vals in proptest::collection::vec(any::<u8>(), 1..120),
            thr in 0u8..8,
            pick in any::<(usize, usize)>(),
        ) {
            let cx = matrix(n, &vals);
            let thr = f32::from(thr);
            let binom = BinomialTable::new(n, 4, 2).unwrap();
            let a = 1 + pick.0 % (n - 1);
            let b = pick.1 % a;
            prop_assume!(cx.edge_length(a, b) <= thr);
            let lists = NeighborLists::build(&cx, thr, &NeighborLists::row_lengths(&cx, thr, 1).unwrap(), 1).unwrap();
            let want = eager_sorted(&cx, a, b, thr, &binom);
            let got = streamed_sorted(&cx, &lists, a, b, &binom);
            prop_assert_eq!(got, want);
        }
    }

    #[test]
    fn parallel_build_equals_sequential() {
        let cx = matrix(40, &[3, 1, 4, 1, 5, 9, 2, 6, 5, 3, 5, 8, 9, 7]);
        let counts = NeighborLists::row_lengths(&cx, 5.0, 1).unwrap();
        let seq = NeighborLists::build(&cx, 5.0, &counts, 1).unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let par = pool.install(|| {
            let counts = NeighborLists::row_lengths(&cx, 5.0, 2).unwrap();
            NeighborLists::build(&cx, 5.0, &counts, 2).unwrap()
        });
        assert_eq!(seq.starts, par.starts);
        assert!(seq.items.iter().zip(&par.items).all(|(x, y)| x == y));
        // Every row sorted by (length, decreasing vertex).
        for v in 0..40 {
            let row = seq.row(v);
            assert!(
                row.windows(2)
                    .all(|w| (w[0].0, std::cmp::Reverse(w[0].1))
                        < (w[1].0, std::cmp::Reverse(w[1].1)))
            );
        }
    }
}
