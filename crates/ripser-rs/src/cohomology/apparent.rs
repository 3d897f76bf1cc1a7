//! Zero-apparent pairs (Ripser's `get_zero_apparent_facet` / `get_zero_apparent_cofacet`): a
//! simplex and its cofacet of equal diameter that are each other's filtration-last facet and
//! filtration-first cofacet form a persistence pair of length zero, known from the filtration
//! alone. Such pairs stay out of the pivot map; the tests here find them again where they are
//! needed (the dimension-0 apparent-edge filter, the assembly of the next dimension, the
//! emergent-pair shortcut and the reduction).
//!
//! With an [`AdjacencyBits`] matrix holding every edge up to the current diameter, the candidate
//! cofacets are the common neighbours of the simplex's vertices (word-wise AND); without it, a
//! cofacet scan bounded by the diameter.

use super::{Reducer, with_vertex};
use crate::adjacency_bits::AdjacencyBits;
use crate::complex::{Complex, IndexCursor};
use crate::value::Value;

impl<V: Value, C: Complex<V>> Reducer<'_, V, C> {
    /// Ripser's zero-apparent facet of the simplex `(key, idx)` of dimension `dim_t >= 2`: its
    /// filtration-last facet `f` of equal diameter, provided `(key, idx)` is the filtration-first
    /// cofacet of equal diameter of `f` (then `(f, (key, idx))` is a persistence pair of zero
    /// length). Returns `f`'s index and the coefficient of `(key, idx)` in the coboundary of `f`.
    /// `tv` and `fv` are scratch vertex lists; `adj`, when it holds every edge up to `key`, finds
    /// the cofacet candidates by word-wise AND.
    pub(super) fn zero_apparent_facet(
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
    pub(super) fn zero_apparent_facet_of(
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
    pub(super) fn first_equal_cofacet(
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
    pub(super) fn is_apparent_edge(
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
    pub(super) fn is_apparent_column(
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
}
