//! A 4-ary max-heap whose sibling groups each fill one 64-byte line.
//!
//! The working coboundary of a hard column holds millions of entries, far beyond the caches, and
//! each pop walks a root-to-leaf path whose every step waits on a memory load. A binary heap takes
//! `log2 n` such dependent loads; this heap takes `log4 n` (half as many), and the four children of
//! a node sit in one aligned line, so each step costs a single cache miss.
//!
//! Layout: logical node `i` (root 0) has children `4i+1 ..= 4i+4`; node `i` is stored at flat slot
//! `i + 3`, so the children of node `i` are exactly the four slots of line `i + 1`.
//!
//! For a total order with no two distinct elements comparing equal, the sequence of popped
//! elements is the sorted order, the same as any other priority queue's.

/// Four heap slots, aligned to a cache line.
#[derive(Clone, Copy, Debug)]
#[repr(align(64))]
struct Line<E>([E; 4]);

/// A max-heap with four children per node (see the module doc).
#[derive(Debug, Clone)]
pub(crate) struct QuaternaryHeap<E> {
    lines: Vec<Line<E>>,
    len: usize,
    fill: E,
}

/// Lines needed to hold `n` elements.
#[inline]
fn lines_for(n: usize) -> usize {
    (n + 3).div_ceil(4).max(1)
}

impl<E: Copy + Ord> QuaternaryHeap<E> {
    /// An empty heap; `fill` only initialises unused slots.
    pub(crate) fn new(fill: E) -> Self {
        Self {
            lines: Vec::new(),
            len: 0,
            fill,
        }
    }

    /// Heap bytes of a heap with room for `cap` elements.
    pub(crate) fn bytes_for(cap: usize) -> u64 {
        (lines_for(cap) as u64).saturating_mul(std::mem::size_of::<Line<E>>() as u64)
    }

    /// Number of elements.
    #[inline]
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// Whether the heap is empty.
    #[inline]
    pub(crate) fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Elements the heap holds without reallocating.
    #[inline]
    pub(crate) fn capacity(&self) -> usize {
        (self.lines.capacity() * 4).saturating_sub(3)
    }

    /// Removes all elements (keeps the allocation).
    #[inline]
    pub(crate) fn clear(&mut self) {
        self.lines.clear();
        self.len = 0;
    }

    /// Makes the capacity at least `cap` elements (exactly that many lines if it grows).
    pub(crate) fn reserve_total(&mut self, cap: usize) {
        let want = lines_for(cap);
        if want > self.lines.capacity() {
            self.lines.reserve_exact(want - self.lines.len());
        }
    }

    #[inline]
    fn get(&self, flat: usize) -> E {
        self.lines[flat >> 2].0[flat & 3]
    }

    #[inline]
    fn set(&mut self, flat: usize, e: E) {
        self.lines[flat >> 2].0[flat & 3] = e;
    }

    /// Appends `e` at the end without restoring the heap order.
    #[inline]
    fn push_raw(&mut self, e: E) {
        let flat = self.len + 3;
        if flat >> 2 >= self.lines.len() {
            self.lines.push(Line([self.fill; 4]));
        }
        self.set(flat, e);
        self.len += 1;
    }

    /// Moves `e` up from the hole at logical position `i` and stores it.
    #[inline]
    fn sift_up(&mut self, mut i: usize, e: E) {
        while i > 0 {
            let p = (i - 1) >> 2;
            let pe = self.get(p + 3);
            if pe >= e {
                break;
            }
            self.set(i + 3, pe);
            i = p;
        }
        self.set(i + 3, e);
    }

    /// The largest child of node `i` and its logical position (`i` must have a child).
    #[inline]
    fn max_child(&self, i: usize) -> (E, usize) {
        let c = 4 * i + 1;
        let l = &self.lines[i + 1].0;
        if c + 3 < self.len {
            let (a, ia) = if l[1] > l[0] { (l[1], 1) } else { (l[0], 0) };
            let (b, ib) = if l[3] > l[2] { (l[3], 3) } else { (l[2], 2) };
            if b > a { (b, c + ib) } else { (a, c + ia) }
        } else {
            let mut best = (l[0], c);
            for (s, &x) in l.iter().enumerate().take(self.len - c).skip(1) {
                if x > best.0 {
                    best = (x, c + s);
                }
            }
            best
        }
    }

    /// Adds `e`.
    #[inline]
    pub(crate) fn push(&mut self, e: E) {
        self.push_raw(e);
        self.sift_up(self.len - 1, e);
    }

    /// The largest element.
    #[inline]
    pub(crate) fn peek(&self) -> Option<E> {
        (self.len > 0).then(|| self.get(3))
    }

    /// Removes and returns the largest element.
    #[inline]
    pub(crate) fn pop(&mut self) -> Option<E> {
        if self.len == 0 {
            return None;
        }
        let top = self.get(3);
        self.len -= 1;
        if self.len > 0 {
            let last = self.get(self.len + 3);
            // Move the hole down to a leaf along the largest children, then sift `last` up
            // from there (it usually belongs near the bottom).
            let mut i = 0;
            while 4 * i + 1 < self.len {
                let (m, c) = self.max_child(i);
                self.set(i + 3, m);
                i = c;
            }
            self.sift_up(i, last);
        }
        Some(top)
    }

    /// Moves the element at node `i` down to its place.
    fn sift_down(&mut self, mut i: usize) {
        let e = self.get(i + 3);
        while 4 * i + 1 < self.len {
            let (m, c) = self.max_child(i);
            if e >= m {
                break;
            }
            self.set(i + 3, m);
            i = c;
        }
        self.set(i + 3, e);
    }

    /// Moves all of `buf` into the heap: pushes one by one, or re-heapifies everything when that
    /// is cheaper. Room for them must have been reserved.
    pub(crate) fn append(&mut self, buf: &mut Vec<E>) {
        let k = buf.len();
        let total = self.len + k;
        let log = ((usize::BITS - total.leading_zeros()) as usize).div_ceil(2);
        if k * log > 2 * total {
            for &x in buf.iter() {
                self.push_raw(x);
            }
            if self.len > 1 {
                for i in (0..=(self.len - 2) / 4).rev() {
                    self.sift_down(i);
                }
            }
        } else {
            for &x in buf.iter() {
                self.push(x);
            }
        }
        buf.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn pops_in_sorted_order(ops in proptest::collection::vec((any::<bool>(), 0u32..1000, 0usize..40), 1..200)) {
            let mut h = QuaternaryHeap::new(0u32);
            let mut reference: Vec<u32> = Vec::new();
            let mut buf = Vec::new();
            for (is_push, x, batch) in ops {
                if is_push {
                    buf.clear();
                    for j in 0..batch {
                        buf.push(x.wrapping_mul(j as u32 + 1) % 1000);
                    }
                    reference.extend_from_slice(&buf);
                    h.reserve_total(h.len() + buf.len());
                    h.append(&mut buf);
                    h.push(x);
                    reference.push(x);
                } else {
                    reference.sort_unstable();
                    prop_assert_eq!(h.pop(), reference.pop());
                }
                prop_assert_eq!(h.len(), reference.len());
                reference.sort_unstable();
                prop_assert_eq!(h.peek(), reference.last().copied());
            }
            reference.sort_unstable();
            while let Some(x) = h.pop() {
                prop_assert_eq!(Some(x), reference.pop());
            }
            prop_assert!(reference.is_empty());
            h.clear();
            prop_assert!(h.is_empty());
        }
    }

    #[test]
    fn capacity_matches_bytes() {
        let mut h = QuaternaryHeap::new(0u128);
        h.reserve_total(1000);
        assert!(h.capacity() >= 1000);
        assert_eq!(std::mem::size_of::<Line<u128>>(), 64);
        assert_eq!(QuaternaryHeap::<u128>::bytes_for(1000), 64 * 251);
    }
}
