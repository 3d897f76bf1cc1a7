//! Bit-matrix adjacency of the edges not longer than the current column's diameter. It finds the
//! emergent-pair candidate of a column (its filtration-first cofacet of equal diameter) with a
//! word-wise AND instead of scanning every vertex.

use crate::binomial::BinomialTable;

/// One row of `words` 64-bit words per vertex; bit `j` of row `v` is set iff `{v, j}` is present.
pub(crate) struct AdjacencyBits {
    words: usize,
    bits: Vec<u64>,
    /// Per edge list: how many leading (longest) edges have been removed.
    removed: Vec<usize>,
    /// How many (shortest) edges of the apparent list are still present.
    apparent_left: usize,
    /// Every edge with length key `<= key` is present (and no longer one).
    key: u64,
}

/// The edges a bit matrix is built from: lists sorted by length key descending, and the vertex
/// pairs of the zero-apparent edges of dimension 0 in filtration order (their keys are read
/// from the complex).
pub(crate) struct EdgeSource<'a> {
    /// Lists of `(length key, edge index)`, each sorted by key descending.
    pub(crate) lists: Vec<&'a [(u64, u64)]>,
    /// Vertex pairs of edges sorted by length key ascending.
    pub(crate) apparent: &'a [(u32, u32)],
}

/// Largest `n` for which the bit matrix is used (`n^2 / 8` bytes: 200 MiB at 40 000).
pub(crate) const MAX_BITS_VERTICES: usize = 40_000;

impl AdjacencyBits {
    /// All edges of `src` present.
    pub(crate) fn new(n: usize, src: &EdgeSource<'_>, binom: &BinomialTable) -> Self {
        let words = n.div_ceil(64);
        let mut bits = vec![0u64; words * n];
        let mut verts = Vec::with_capacity(2);
        let listed = src.lists.iter().flat_map(|l| l.iter().map(|&(_, idx)| idx));
        for idx in listed {
            binom.vertices(idx, 1, n, &mut verts);
            let (a, b) = (verts[0], verts[1]);
            bits[a * words + b / 64] |= 1 << (b % 64);
            bits[b * words + a / 64] |= 1 << (a % 64);
        }
        for &(a, b) in src.apparent {
            let (a, b) = (a as usize, b as usize);
            bits[a * words + b / 64] |= 1 << (b % 64);
            bits[b * words + a / 64] |= 1 << (a % 64);
        }
        Self {
            words,
            bits,
            removed: vec![0; src.lists.len()],
            apparent_left: src.apparent.len(),
            key: u64::MAX,
        }
    }

    /// No edge present (grown with [`Self::add_up_to`]).
    pub(crate) fn empty(n: usize) -> Self {
        let words = n.div_ceil(64);
        Self {
            words,
            bits: vec![0u64; words * n],
            removed: Vec::new(),
            apparent_left: 0,
            key: 0,
        }
    }

    /// Adds the edges of `block` (which together with the edges already added are all edges of
    /// length key `<= key`, the largest key of the block).
    pub(crate) fn add_up_to(
        &mut self,
        key: u64,
        block: &[(u64, u64)],
        binom: &BinomialTable,
        n: usize,
    ) {
        let mut verts = Vec::with_capacity(2);
        for &(_, idx) in block {
            binom.vertices(idx, 1, n, &mut verts);
            let (a, b) = (verts[0], verts[1]);
            self.bits[a * self.words + b / 64] |= 1 << (b % 64);
            self.bits[b * self.words + a / 64] |= 1 << (a % 64);
        }
        self.key = key;
    }

    /// Removes every edge of `src` (the one given to `new`) whose length key exceeds `key`;
    /// `key_of(a, b)` is the length key of the edge `{a, b}`.
    pub(crate) fn shrink_to<K: Fn(usize, usize) -> u64>(
        &mut self,
        key: u64,
        src: &EdgeSource<'_>,
        binom: &BinomialTable,
        n: usize,
        key_of: K,
    ) {
        self.key = self.key.min(key);
        let mut verts = Vec::with_capacity(2);
        for (l, list) in src.lists.iter().enumerate() {
            let r = &mut self.removed[l];
            while *r < list.len() && list[*r].0 > key {
                binom.vertices(list[*r].1, 1, n, &mut verts);
                *r += 1;
                let (a, b) = (verts[0], verts[1]);
                self.bits[a * self.words + b / 64] &= !(1 << (b % 64));
                self.bits[b * self.words + a / 64] &= !(1 << (a % 64));
            }
        }
        while self.apparent_left > 0 {
            let (a, b) = src.apparent[self.apparent_left - 1];
            let (a, b) = (a as usize, b as usize);
            if key_of(a, b) <= key {
                break;
            }
            self.apparent_left -= 1;
            self.bits[a * self.words + b / 64] &= !(1 << (b % 64));
            self.bits[b * self.words + a / 64] &= !(1 << (a % 64));
        }
    }

    /// Whether every edge with length key `<= key` is present.
    #[inline]
    pub(crate) fn holds_all_up_to(&self, key: u64) -> bool {
        key <= self.key
    }

    /// Calls `f(j)` for the common neighbours `j` of all `verts`, in decreasing order, until `f`
    /// returns `false`.
    #[inline]
    pub(crate) fn for_each_common_desc<F: FnMut(usize) -> bool>(&self, verts: &[usize], mut f: F) {
        let w = self.words;
        for k in (0..w).rev() {
            let mut x = u64::MAX;
            for &v in verts {
                x &= self.bits[v * w + k];
                if x == 0 {
                    break;
                }
            }
            while x != 0 {
                let bit = 63 - x.leading_zeros() as usize;
                x &= !(1u64 << bit);
                if !f(k * 64 + bit) {
                    return;
                }
            }
        }
    }
}
