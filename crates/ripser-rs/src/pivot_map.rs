//! Hash map from a pivot (cofacet index) to the column that owns it, with a cheap integer hasher.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Multiplicative (Fibonacci) hashing for `u64` keys.
#[derive(Default, Clone, Copy)]
pub(crate) struct IndexHasher(u64);

impl Hasher for IndexHasher {
    #[inline]
    fn finish(&self) -> u64 {
        self.0
    }
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0.rotate_left(8) ^ u64::from(b)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
    }
    #[inline]
    fn write_u64(&mut self, x: u64) {
        let h = (x ^ self.0).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        self.0 = h ^ (h >> 29);
    }
}

/// Pivot index -> packed (column position, coefficient of the pivot in that reduced column).
pub(crate) type PivotMap = HashMap<u64, u64, BuildHasherDefault<IndexHasher>>;

/// Packs a column position (< 2^48) and a coefficient (< 2^16).
#[inline]
pub(crate) fn pack_pivot(col: usize, coef: u32) -> u64 {
    ((col as u64) << 16) | u64::from(coef)
}

/// Inverse of [`pack_pivot`].
#[inline]
pub(crate) fn unpack_pivot(x: u64) -> (usize, u32) {
    ((x >> 16) as usize, (x & 0xffff) as u32)
}

/// An empty map with room for `cap` pivots.
pub(crate) fn pivot_map_with_capacity(cap: usize) -> PivotMap {
    HashMap::with_capacity_and_hasher(cap, BuildHasherDefault::default())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn insert_get() {
        let mut m = pivot_map_with_capacity(4);
        for i in 0..1000u64 {
            m.insert(i * 7919, pack_pivot(i as usize, 1));
        }
        for i in 0..1000u64 {
            assert_eq!(
                m.get(&(i * 7919)).map(|&x| unpack_pivot(x)),
                Some((i as usize, 1))
            );
        }
        assert!(!m.contains_key(&1));
    }
}
