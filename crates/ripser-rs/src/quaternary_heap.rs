//! A 4-ary max-heap whose sibling groups each fill one 64-byte cache line.
//!
//! The working coboundary of a hard column holds millions of entries, far beyond the caches, and
//! each pop walks a root-to-leaf path whose every step waits on a memory load. A binary heap takes
//! `log2 n` such dependent loads; this heap takes `log4 n` (half as many), the four children of a
//! node sit in one line (for 16-byte elements), so each step costs a single cache miss, and each
//! step starts the loads of the next level's four candidate lines before comparing.
//!
//! Layout: logical node `i` (root 0) has children `4i+1 ..= 4i+4` and is stored at `data[pad + i]`,
//! where `pad < 4` is chosen from the buffer's address so that `data[pad + 4i + 1]` starts a line.
//! The buffer is a plain `Vec`, so growing it can use the allocator's in-place `realloc` (no
//! transient second copy); if the address moves to another offset the elements are shifted.
//!
//! For a total order with no two distinct elements comparing equal, the sequence of popped
//! elements is the sorted order, the same as any other priority queue's.

/// A max-heap with four children per node (see the module doc).
#[derive(Debug, Clone)]
pub(crate) struct QuaternaryHeap<E> {
    /// `pad` filler slots, then the `len` elements.
    data: Vec<E>,
    pad: usize,
    len: usize,
    fill: E,
}

/// Elements per 64-byte line for `E` when it divides a line exactly (else 0: no alignment).
#[inline]
fn per_line<E>() -> usize {
    match std::mem::size_of::<E>() {
        16 => 4,
        _ => 0,
    }
}

impl<E: Copy + Ord> QuaternaryHeap<E> {
    /// An empty heap; `fill` only initialises the padding slots.
    pub(crate) fn new(fill: E) -> Self {
        Self {
            data: Vec::new(),
            pad: 0,
            len: 0,
            fill,
        }
    }

    /// Heap bytes of a heap with room for `cap` elements (three more for the padding).
    pub(crate) fn bytes_for(cap: usize) -> u64 {
        (cap.saturating_add(3) as u64).saturating_mul(std::mem::size_of::<E>() as u64)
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

    /// Elements the heap surely holds without reallocating.
    #[inline]
    pub(crate) fn capacity(&self) -> usize {
        self.data.capacity().saturating_sub(3)
    }

    /// Removes all elements (keeps the allocation).
    #[inline]
    pub(crate) fn clear(&mut self) {
        self.data.truncate(self.pad);
        self.len = 0;
    }

    /// The padding that puts the children of the root at the start of a line.
    fn wanted_pad(&self) -> usize {
        let k = per_line::<E>();
        if k == 0 {
            return 0;
        }
        let slot = self.data.as_ptr() as usize / std::mem::size_of::<E>();
        (k - (slot + 1) % k) % k
    }

    /// Makes the capacity at least `cap` elements (exactly that, plus the padding, if it grows).
    pub(crate) fn reserve_total(&mut self, cap: usize) {
        if cap <= self.capacity() && !self.data.is_empty() {
            return;
        }
        let want = cap + 3;
        if want > self.data.capacity() {
            self.data.reserve_exact(want - self.data.len());
        }
        let pad = self.wanted_pad();
        if pad != self.pad {
            let (old, len) = (self.pad, self.len);
            if pad > old {
                self.data.resize(pad + len, self.fill);
                self.data.copy_within(old..old + len, pad);
            } else {
                self.data.copy_within(old..old + len, pad);
                self.data.truncate(pad + len);
            }
            self.pad = pad;
        } else if self.data.len() < pad {
            self.data.resize(pad, self.fill);
        }
    }

    #[inline]
    fn get(&self, i: usize) -> E {
        self.data[self.pad + i]
    }

    #[inline]
    fn set(&mut self, i: usize, e: E) {
        self.data[self.pad + i] = e;
    }

    /// Appends `e` at the end without restoring the heap order.
    #[inline]
    fn push_raw(&mut self, e: E) {
        if self.data.len() < self.pad {
            self.data.resize(self.pad, self.fill);
        }
        self.data.push(e);
        self.len += 1;
    }

    /// Moves `e` up from the hole at position `i` and stores it.
    #[inline]
    fn sift_up(&mut self, mut i: usize, e: E) {
        while i > 0 {
            let p = (i - 1) >> 2;
            let pe = self.get(p);
            if pe >= e {
                break;
            }
            self.set(i, pe);
            i = p;
        }
        self.set(i, e);
    }

    /// The largest child of node `i` and its position (`i` must have a child).
    #[inline]
    fn max_child(&self, i: usize) -> (E, usize) {
        let c = 4 * i + 1;
        if c + 3 < self.len {
            let l = &self.data[self.pad + c..self.pad + c + 4];
            let (a, ia) = if l[1] > l[0] { (l[1], 1) } else { (l[0], 0) };
            let (b, ib) = if l[3] > l[2] { (l[3], 3) } else { (l[2], 2) };
            if b > a { (b, c + ib) } else { (a, c + ia) }
        } else {
            let l = &self.data[self.pad + c..self.pad + self.len];
            let mut best = (l[0], c);
            for (s, &x) in l.iter().enumerate().skip(1) {
                if x > best.0 {
                    best = (x, c + s);
                }
            }
            best
        }
    }

    /// Starts the loads of the four lines holding the grandchildren of node `i` (positions
    /// `16i+5 ..= 16i+20`), so that the next level of a sift-down finds its line in cache instead
    /// of waiting for memory after this level's comparison.
    #[inline]
    fn touch_grandchildren(&self, i: usize) {
        let g = self.pad + 16 * i + 5;
        if let Some(ls) = self.data.get(g..g + 16) {
            for k in 0..4 {
                std::hint::black_box(ls[4 * k]);
            }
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
        (self.len > 0).then(|| self.get(0))
    }

    /// Removes and returns the largest element.
    #[inline]
    pub(crate) fn pop(&mut self) -> Option<E> {
        if self.len == 0 {
            return None;
        }
        let top = self.get(0);
        let last = self.data.pop().unwrap_or(top);
        self.len -= 1;
        if self.len > 0 {
            self.replace_top(last);
        }
        Some(top)
    }

    /// Replaces the largest element by `e` (the heap must not be empty): one sift instead of a
    /// pop and a push.
    #[inline]
    pub(crate) fn replace_top(&mut self, e: E) {
        debug_assert!(self.len > 0);
        // Move the hole down to a leaf along the largest children, then sift `e` up from there
        // (it usually belongs near the bottom).
        let mut i = 0;
        while 4 * i + 1 < self.len {
            self.touch_grandchildren(i);
            let (m, c) = self.max_child(i);
            self.set(i, m);
            i = c;
        }
        self.sift_up(i, e);
    }

    /// Moves the element at node `i` down to its place.
    fn sift_down(&mut self, mut i: usize) {
        let e = self.get(i);
        while 4 * i + 1 < self.len {
            let (m, c) = self.max_child(i);
            if e >= m {
                break;
            }
            self.set(i, m);
            i = c;
        }
        self.set(i, e);
    }

    /// Rewrites the elements in place: `f` gets them (in no particular order), must leave the
    /// first `m` of them in descending order and return `m`; the heap keeps those `m` (a
    /// descending array is a heap). For merging duplicate entries without a second buffer.
    pub(crate) fn rewrite(&mut self, f: impl FnOnce(&mut [E]) -> usize) {
        let m = f(&mut self.data[self.pad..]).min(self.len);
        self.data.truncate(self.pad + m);
        self.len = m;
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
            let mut h = QuaternaryHeap::new(0u128);
            let mut reference: Vec<u128> = Vec::new();
            let mut buf = Vec::new();
            for (is_push, x, batch) in ops {
                if is_push {
                    buf.clear();
                    for j in 0..batch {
                        buf.push(u128::from(x.wrapping_mul(j as u32 + 1) % 1000));
                    }
                    reference.extend_from_slice(&buf);
                    h.reserve_total(h.len() + buf.len());
                    h.append(&mut buf);
                    h.push(u128::from(x));
                    reference.push(u128::from(x));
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
        assert_eq!(QuaternaryHeap::<u128>::bytes_for(1000), 16 * 1003);
        // The children of the root start a 64-byte line.
        let first_child = h.data.as_ptr() as usize + 16 * (h.pad + 1);
        assert_eq!(first_child % 64, 0);
        for x in 0..1000u128 {
            h.push(x * 7919 % 1000);
        }
        let first_child = h.data.as_ptr() as usize + 16 * (h.pad + 1);
        assert_eq!(first_child % 64, 0);
        let popped: Vec<u128> = std::iter::from_fn(|| h.pop()).collect();
        let want: Vec<u128> = (0..1000u128).rev().collect();
        assert_eq!(popped, want);
        // Elements of other sizes are not aligned (no padding).
        let mut g = QuaternaryHeap::new(0u32);
        g.reserve_total(10);
        assert_eq!(g.pad, 0);
        g.push(3);
        g.push(5);
        assert_eq!((g.pop(), g.pop(), g.pop()), (Some(5), Some(3), None));
    }
}
