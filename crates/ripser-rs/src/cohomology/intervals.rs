//! A dimension's intervals (and cocycles) from the outcome of its reduction, in Ripser's
//! reporting order.

use super::reduction::Pairs;
use super::{RawBarcodes, Reducer};
use crate::barcodes::{Cocycle, CocycleEntry, Interval};
use crate::binomial::BinomialTable;
use crate::complex::Complex;
use crate::memory_meter::{Claim, MemoryMeter, OverCap, vec_bytes};
use crate::value::Value;

impl<V: Value, C: Complex<V>> Reducer<'_, V, C> {
    /// Appends the intervals of positive length of dimension `dim` (and, when `out` has them,
    /// their cocycles) to `out`, claiming their bytes in `out_claim`. `cols` are the columns
    /// that `pairs` refers to.
    pub(super) fn record_intervals(
        &self,
        dim: usize,
        cols: &[(u64, u64)],
        pairs: &mut Pairs,
        out: &mut RawBarcodes,
        out_claim: &mut Claim,
        meter: &MemoryMeter,
    ) -> Result<(), OverCap> {
        let (binom, n) = (self.binom, self.n);
        let bar_bytes = vec_bytes::<Interval>(pairs.outcomes.len());
        out_claim.grow_by(meter, bar_bytes)?;
        let mut ess_it = std::mem::take(&mut pairs.essential_v).into_iter();
        for &(j, death_key) in &pairs.outcomes {
            let (key, idx) = cols[j];
            let birth = V::from_key(key).to_f64();
            let essential = death_key == u64::MAX;
            out.dims[dim].push(Interval {
                birth,
                death: if essential {
                    f64::INFINITY
                } else {
                    V::from_key(death_key).to_f64()
                },
            });
            if let Some(cc) = out.cocycles.as_mut() {
                let v = if essential {
                    ess_it.next().unwrap_or_default()
                } else {
                    pairs.store.column(j).to_vec()
                };
                let per_entry = vec_bytes::<usize>(dim + 1) + vec_bytes::<CocycleEntry>(1);
                out_claim.grow_by(
                    meter,
                    per_entry * (v.len() as u64 + 1) + vec_bytes::<Cocycle>(1),
                )?;
                let mut entries = vec![cocycle_entry(binom, n, dim, idx, 1)];
                for e in v {
                    entries.push(cocycle_entry(binom, n, dim, e.idx, e.coef));
                }
                cc[dim].push(Cocycle { entries });
            }
        }
        Ok(())
    }
}

fn cocycle_entry(binom: &BinomialTable, n: usize, dim: usize, idx: u64, coef: u32) -> CocycleEntry {
    let mut verts = Vec::with_capacity(dim + 1);
    binom.vertices(idx, dim, n, &mut verts);
    verts.reverse();
    CocycleEntry {
        vertices: verts,
        coefficient: coef,
    }
}
