//! Assembly of the next dimension's columns (Ripser's `assemble_columns_to_reduce`): the
//! cofacets of the current dimension's simplices, with clearing (the pivots of the current
//! dimension are not columns) and without the facets of zero-apparent pairs (their outcome, a
//! pair of length zero outside the pivot map, is known). With threads, chunks of simplices are
//! assembled in parallel and joined in order.

use rayon::prelude::*;

use super::Reducer;
use crate::complex::Complex;
use crate::memory_meter::{Claim, MemoryMeter, OverCap, grown_capacity, vec_bytes};
use crate::pivot_map::PivotMap;
use crate::value::Value;

/// Columns (and, when needed, all simplices) of the next dimension assembled from a chunk of
/// simplices, with the bytes claimed for them.
#[derive(Default)]
pub(super) struct Assembled {
    pub(super) cols: Vec<(u64, u64)>,
    pub(super) all: Vec<(u64, u64)>,
    pub(super) claim: Claim,
}

impl<V: Value, C: Complex<V>> Reducer<'_, V, C> {
    /// The columns of dimension `dim + 1` (unsorted) from the simplices `current` of dimension
    /// `dim`, skipping the pivots in `map`; with `keep_all`, all simplices of dimension `dim + 1`
    /// too (to assemble the dimension after).
    pub(super) fn assemble_columns(
        &self,
        dim: usize,
        current: &[(u64, u64)],
        map: &PivotMap,
        keep_all: bool,
        threads: usize,
        meter: &MemoryMeter,
    ) -> Result<Assembled, OverCap> {
        let (cx, binom, n, thr) = (self.cx, self.binom, self.n, self.thr);
        let gen_chunk = |chunk: &[(u64, u64)]| -> Result<Assembled, OverCap> {
            let mut verts = Vec::new();
            let (mut tv, mut fv, mut rv) = (Vec::new(), Vec::new(), Vec::new());
            let mut a = Assembled::default();
            let mut over = false;
            for &(key, idx) in chunk {
                binom.vertices(idx, dim, n, &mut verts);
                cx.for_each_cofacet(
                    &verts,
                    V::from_key(key),
                    idx,
                    thr,
                    binom,
                    true,
                    |d, i, _, j| {
                        let k = d.key();
                        if keep_all {
                            if a.all.len() == a.all.capacity() {
                                let cap = grown_capacity(a.all.capacity(), a.all.len() + 1);
                                let b = vec_bytes::<(u64, u64)>(cap - a.all.capacity());
                                if a.claim.grow_by(meter, b).is_err() {
                                    over = true;
                                    return false;
                                }
                            }
                            a.all.push((k, i));
                        }
                        // Clearing: skip the pivots of dimension `dim`, including those of the
                        // zero-apparent pairs (not in the map).
                        // (Only cofacets above `verts[0]`: the new vertex comes first.) A
                        // column that is the facet of a zero-apparent pair is left out too: its
                        // outcome, a pair of length zero outside the pivot map, is known.
                        // Both tests skip the column; the second is the one that usually
                        // holds (a torus sample: 5.9 M of 6.0 M triangles), so it goes first.
                        if !map.contains_key(&i) && {
                            tv.clear();
                            tv.push(j);
                            tv.extend_from_slice(&verts);
                            !self.is_apparent_column(k, i, &tv, &mut rv, &mut fv)
                                && self
                                    .zero_apparent_facet_of(k, i, &tv, &mut fv, None)
                                    .is_none()
                        } {
                            if a.cols.len() == a.cols.capacity() {
                                let cap = grown_capacity(a.cols.capacity(), a.cols.len() + 1);
                                let b = vec_bytes::<(u64, u64)>(cap - a.cols.capacity());
                                if a.claim.grow_by(meter, b).is_err() {
                                    over = true;
                                    return false;
                                }
                            }
                            a.cols.push((k, i));
                        }
                        true
                    },
                );
                if over {
                    a.claim.release(meter);
                    return Err(OverCap);
                }
            }
            Ok(a)
        };
        let next = if threads > 1 {
            let parts: Vec<Result<Assembled, OverCap>> =
                current.par_chunks(4096).map(gen_chunk).collect();
            let mut parts_claim = Claim::default();
            let mut failed = false;
            for part in &parts {
                match part {
                    Ok(x) => parts_claim.grow_by_granted(x.claim.bytes()),
                    Err(OverCap) => failed = true,
                }
            }
            if failed {
                parts_claim.release(meter);
                return Err(OverCap);
            }
            let parts: Vec<Assembled> = parts.into_iter().flatten().collect();
            let n_cols: usize = parts.iter().map(|x| x.cols.len()).sum();
            let n_all: usize = parts.iter().map(|x| x.all.len()).sum();
            let mut joined = Assembled::default();
            joined.claim.grow_by(
                meter,
                vec_bytes::<(u64, u64)>(n_cols) + vec_bytes::<(u64, u64)>(n_all),
            )?;
            joined.cols.reserve_exact(n_cols);
            joined.all.reserve_exact(n_all);
            for x in parts {
                joined.cols.extend_from_slice(&x.cols);
                joined.all.extend_from_slice(&x.all);
            }
            parts_claim.release(meter);
            joined
        } else {
            gen_chunk(current)?
        };
        Ok(next)
    }
}
