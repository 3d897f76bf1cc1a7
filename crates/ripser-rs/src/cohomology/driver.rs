//! The barcode driver (Ripser's `compute_barcodes`): dimension 0, then for each dimension the
//! reduction, its intervals and the assembly of the next dimension's columns.

use super::edge_streams::NeighborLists;
use super::{Params, RawBarcodes, Reducer};
use crate::binomial::BinomialTable;
use crate::complex::Complex;
use crate::error::RipserError;
use crate::memory_meter::{Claim, MemoryMeter, OverCap, map_bytes, vec_bytes};
use crate::pivot_map::pivot_map_with_capacity;
use crate::value::Value;

/// Runs the whole computation. Must be called inside the caller's local rayon pool. The bytes of
/// every structure built here (edges, columns to reduce, pivot maps, reduction columns, working
/// heaps, cocycles) are claimed from `meter` before they grow; a refusal returns
/// [`RipserError::ReductionMemoryCap`].
pub(crate) fn compute_barcodes<V: Value, C: Complex<V>>(
    cx: &C,
    binom: &BinomialTable,
    params: &Params<V>,
    meter: &MemoryMeter,
) -> Result<RawBarcodes, RipserError> {
    let mut red = Reducer::new(cx, binom, params.threshold, params.modulus);
    let mut out = RawBarcodes {
        dims: vec![Vec::new(); params.max_dim + 1],
        cocycles: params
            .cocycles
            .then(|| vec![Vec::new(); params.max_dim + 1]),
    };
    let mut run = |out: &mut RawBarcodes| -> Result<(), OverCap> {
        meter.set_dim(0);
        let mut columns = red.compute_dim_0_pairs(params, meter, &mut out.dims[0])?;
        let mut out_claim = Claim::default();
        let mut lists_claim = Claim::default();
        for dim in 1..=params.max_dim {
            meter.set_dim(dim);
            // Lazy edge coboundaries, if the meter and the allocator grant their rows (else the
            // eager ones). Rows hold vertices as `u32`.
            if dim == 1 && params.edge_streams && u32::try_from(cx.n()).is_ok() {
                let mut counts_claim = Claim::default();
                if counts_claim.set(meter, vec_bytes::<usize>(cx.n())).is_ok()
                    && let Some(counts) =
                        NeighborLists::<V>::row_lengths(cx, params.threshold, params.threads)
                    && lists_claim
                        .set(meter, NeighborLists::<V>::bytes_for(&counts))
                        .is_ok()
                {
                    red.lists = NeighborLists::build(cx, params.threshold, &counts, params.threads);
                    if red.lists.is_none() {
                        lists_claim.release(meter);
                    }
                }
                counts_claim.release(meter);
            }
            // Zero-apparent pairs stay out of the map: it starts empty and claims on growth.
            let mut map = pivot_map_with_capacity(0);
            let mut map_claim = Claim::default();
            map_claim.set(meter, map_bytes(map.capacity(), 16))?;
            let (cols, cocycles) = (&columns.cols, params.cocycles);
            let edges = columns.edge_source(dim);
            let mut pairs = red.compute_pairs(
                dim,
                cols,
                &mut map,
                &mut map_claim,
                params.threads,
                cocycles,
                &edges,
                meter,
            )?;
            drop(edges);
            if dim == 1 {
                columns.drop_apparent(meter);
                red.lists = None;
                lists_claim.release(meter);
            }
            red.record_intervals(dim, &columns.cols, &mut pairs, out, &mut out_claim, meter)?;
            pairs.release(meter);
            drop(pairs);
            if dim == params.max_dim {
                break;
            }
            // Clearing: the pivots of dimension `dim` are not columns of dimension `dim + 1`.
            let current = columns.simplices(dim);
            let keep_all = dim + 1 < params.max_dim;
            let next = red.assemble_columns(dim, current, &map, keep_all, params.threads, meter)?;
            drop(map);
            map_claim.release(meter);
            columns.advance(next, params.threads, meter);
        }
        Ok(())
    };
    run(&mut out).map_err(|OverCap| meter.error())?;
    Ok(out)
}
