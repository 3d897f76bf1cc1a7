//! Entries of the reduction's working heaps: a simplex (diameter key, combinatorial index) with a
//! coefficient, ordered so that a max-heap pops the filtration-first simplex first (smallest
//! diameter, then largest index).
//!
//! Entries with the same index always have the same diameter, so they pop consecutively whatever
//! the order among them; [`Packed32`] breaks such ties by coefficient, which only changes which of
//! two equal simplices pops first, never the combined coefficient.

use std::cmp::Ordering;

/// A heap entry: `(key, idx, coef)` with the heap order described in the module doc.
pub(crate) trait HeapEntry: Copy + Ord + Send + Sync + std::fmt::Debug + 'static {
    /// The entry of simplex `idx` with diameter key `key` and coefficient `coef`.
    fn new(key: u64, idx: u64, coef: u32) -> Self;
    /// The diameter key.
    fn key(self) -> u64;
    /// The combinatorial index.
    fn idx(self) -> u64;
    /// The coefficient.
    fn coef(self) -> u32;
    /// The same simplex with coefficient `c`.
    fn with_coef(self, c: u32) -> Self;
}

/// A 16-byte entry for 32-bit diameter keys: bits 96..128 hold the complemented key, bits 32..96
/// the index, bits 0..32 the coefficient, so the integer order is the heap order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Packed32(u128);

impl HeapEntry for Packed32 {
    #[inline]
    fn new(key: u64, idx: u64, coef: u32) -> Self {
        debug_assert!(key <= u64::from(u32::MAX));
        let k = u128::from(!(key as u32));
        Self((k << 96) | (u128::from(idx) << 32) | u128::from(coef))
    }
    #[inline]
    fn key(self) -> u64 {
        u64::from(!((self.0 >> 96) as u32))
    }
    #[inline]
    fn idx(self) -> u64 {
        (self.0 >> 32) as u64
    }
    #[inline]
    fn coef(self) -> u32 {
        self.0 as u32
    }
    #[inline]
    fn with_coef(self, c: u32) -> Self {
        Self((self.0 & !u128::from(u32::MAX)) | u128::from(c))
    }
}

/// An entry for 64-bit diameter keys (24 bytes): compared by key, then index.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Wide {
    key: u64,
    idx: u64,
    coef: u32,
}

impl PartialEq for Wide {
    #[inline]
    fn eq(&self, o: &Self) -> bool {
        self.key == o.key && self.idx == o.idx
    }
}
impl Eq for Wide {}
impl PartialOrd for Wide {
    #[inline]
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Wide {
    #[inline]
    fn cmp(&self, o: &Self) -> Ordering {
        o.key.cmp(&self.key).then(self.idx.cmp(&o.idx))
    }
}

impl HeapEntry for Wide {
    #[inline]
    fn new(key: u64, idx: u64, coef: u32) -> Self {
        Self { key, idx, coef }
    }
    #[inline]
    fn key(self) -> u64 {
        self.key
    }
    #[inline]
    fn idx(self) -> u64 {
        self.idx
    }
    #[inline]
    fn coef(self) -> u32 {
        self.coef
    }
    #[inline]
    fn with_coef(self, c: u32) -> Self {
        Self { coef: c, ..self }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BinaryHeap;

    /// Pops everything, combining equal indices (what the reduction does).
    fn drain<E: HeapEntry>(items: &[(u64, u64, u32)]) -> Vec<(u64, u64, u32)> {
        let mut h: BinaryHeap<E> = items.iter().map(|&(k, i, c)| E::new(k, i, c)).collect();
        let mut out: Vec<(u64, u64, u32)> = Vec::new();
        while let Some(e) = h.pop() {
            match out.last_mut() {
                Some(l) if l.1 == e.idx() => l.2 += e.coef(),
                _ => out.push((e.key(), e.idx(), e.coef())),
            }
        }
        out
    }

    #[test]
    fn round_trip_and_order() {
        let e = Packed32::new(u64::from(u32::MAX), u64::MAX, u32::MAX);
        assert_eq!(
            (e.key(), e.idx(), e.coef()),
            (u64::from(u32::MAX), u64::MAX, u32::MAX)
        );
        let e = Packed32::new(0, 0, 0).with_coef(7);
        assert_eq!((e.key(), e.idx(), e.coef()), (0, 0, 7));
        let items = [
            (5, 10, 1),
            (3, 2, 1),
            (3, 9, 2),
            (5, 10, 4),
            (3, 9, 1),
            (u64::from(u32::MAX), u64::MAX, 3),
            (0, u64::MAX, 1),
        ];
        let a = drain::<Packed32>(&items);
        let b = drain::<Wide>(&items);
        assert_eq!(a, b);
        // Filtration order: smallest key first, ties by largest index.
        let mut want: Vec<(u64, u64)> = items.iter().map(|&(k, i, _)| (k, i)).collect();
        want.sort_by(|x, y| x.0.cmp(&y.0).then(y.1.cmp(&x.1)));
        want.dedup();
        let got: Vec<(u64, u64)> = a.iter().map(|&(k, i, _)| (k, i)).collect();
        assert_eq!(got, want);
        assert_eq!(a[1], (3, 9, 3));
        assert_eq!(a[3], (5, 10, 5));
    }
}
