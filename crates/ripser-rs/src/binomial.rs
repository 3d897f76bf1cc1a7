//! Binomial coefficient table for the combinatorial number system (simplex indices).
//!
//! A simplex with vertices `v_k > ... > v_1 > v_0` has index `sum_i C(v_i, i + 1)` (colexicographic rank).

use crate::error::RipserError;

/// `C(v, k)` for `v <= n`, `k <= k_max`, all checked to fit in `u64`.
#[derive(Debug, Clone)]
pub(crate) struct BinomialTable {
    /// Row-major: `table[k * (n + 1) + v]`.
    table: Vec<u64>,
    n: usize,
    k_max: usize,
}

impl BinomialTable {
    /// Builds the table for `n` points and simplices with up to `k_max` vertices; errors if
    /// `C(n, k_max)` (the number of such simplices) does not fit in `u64`.
    pub(crate) fn new(n: usize, k_max: usize, max_dim: usize) -> Result<Self, RipserError> {
        let w = n + 1;
        let mut table = vec![0u64; (k_max + 1) * w];
        table[..w].fill(1);
        for k in 1..=k_max {
            for v in 1..=n {
                let a = table[(k - 1) * w + v - 1];
                let b = table[k * w + v - 1];
                table[k * w + v] = a.checked_add(b).ok_or(RipserError::IndexOverflow {
                    n,
                    max_dim,
                    k: k_max,
                })?;
            }
        }
        Ok(Self { table, n, k_max })
    }

    /// Heap bytes of the table.
    pub(crate) fn heap_bytes(&self) -> u64 {
        (self.table.capacity() * std::mem::size_of::<u64>()) as u64
    }

    /// `C(v, k)`; zero when `k > v`.
    #[inline]
    pub(crate) fn get(&self, v: usize, k: usize) -> u64 {
        debug_assert!(v <= self.n && k <= self.k_max);
        self.table[k * (self.n + 1) + v]
    }

    /// Largest vertex `v < top` with `C(v, k) <= idx`.
    #[inline]
    fn max_vertex(&self, idx: u64, k: usize, top: usize) -> usize {
        // Binary search on v in [k - 1, top).
        let mut lo = k - 1; // C(k-1, k) = 0 <= idx
        let mut hi = top; // exclusive
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if self.get(mid, k) <= idx {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// Writes the vertices of simplex `idx` of dimension `dim` into `out`, largest first.
    pub(crate) fn vertices(&self, mut idx: u64, dim: usize, n: usize, out: &mut Vec<usize>) {
        out.clear();
        let mut top = n;
        for k in (1..=dim + 1).rev() {
            let v = match k {
                1 => idx as usize,
                2 => {
                    // Largest v with v (v - 1) / 2 <= idx.
                    let mut v = ((((8 * idx + 1) as f64).sqrt() + 1.0) / 2.0) as usize;
                    v = v.min(top - 1);
                    while v > 1 && self.get(v, 2) > idx {
                        v -= 1;
                    }
                    while v + 1 < top && self.get(v + 1, 2) <= idx {
                        v += 1;
                    }
                    v
                }
                _ => self.max_vertex(idx, k, top),
            };
            out.push(v);
            idx -= self.get(v, k);
            top = v;
        }
    }

    /// Index of the edge `{i, j}` (`i != j`).
    #[inline]
    pub(crate) fn edge_index(&self, i: usize, j: usize) -> u64 {
        let (a, b) = if i > j { (i, j) } else { (j, i) };
        self.get(a, 2) + b as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unranking finds the exact vertices for large n (every top vertex, the smallest, largest
    /// and a middle triangle with each).
    #[test]
    fn triangle_unranking_large_n() {
        let n = 1 << 16;
        let t = BinomialTable::new(n, 4, 2).unwrap();
        let mut out = Vec::new();
        for c in 2..n {
            for (b, a) in [(1, 0), (c - 1, c - 2), (c / 2 + 1, c / 3)] {
                if !(c > b && b > a) {
                    continue;
                }
                let idx = t.get(c, 3) + t.get(b, 2) + t.get(a, 1);
                t.vertices(idx, 2, n, &mut out);
                assert_eq!(out, vec![c, b, a]);
            }
        }
    }

    #[test]
    fn roundtrip_vertices() {
        let t = BinomialTable::new(10, 4, 2).unwrap();
        let mut out = Vec::new();
        let mut idx = 0u64;
        // All triangles in colex order.
        for c in 2..10 {
            for b in 1..c {
                for a in 0..b {
                    t.vertices(idx, 2, 10, &mut out);
                    assert_eq!(out, vec![c, b, a]);
                    assert_eq!(t.get(c, 3) + t.get(b, 2) + t.get(a, 1), idx);
                    idx += 1;
                }
            }
        }
        assert_eq!(idx, t.get(10, 3));
    }

    #[test]
    fn overflow_detected() {
        assert!(BinomialTable::new(100_000, 6, 4).is_err());
        assert!(BinomialTable::new(100_000, 3, 1).is_ok());
    }
}
