//! Per-thread scratch space of the reduction: the working coboundary and reduction-column heaps,
//! the cofacet buffer, vertex lists and the output reduction column. Every buffer that grows
//! claims its bytes from the meter first (the heaps through [`super::heaps::reserve_heap`]) and
//! gives them back when the workspace is dropped.

use super::VEntry;
use super::edge_streams::StreamHeap;
use super::heaps::reserve_heap;
use crate::heap_entry::HeapEntry;
use crate::memory_meter::{Claim, MemoryMeter, OverCap, capacity_within_cap, vec_bytes};
use crate::quaternary_heap::QuaternaryHeap;

/// Per-thread scratch space. Its heaps and buffers claim their capacity from the meter before
/// they grow and give it back when the workspace is dropped.
pub(super) struct Workspace<'m, E: HeapEntry> {
    pub(super) cob: QuaternaryHeap<E>,
    pub(super) red: QuaternaryHeap<E>,
    /// The lazily enumerated edge coboundaries of the working coboundary (dimension 1, dense).
    pub(super) streams: StreamHeap<E>,
    pub(super) buf: Vec<E>,
    pub(super) verts: Vec<usize>,
    /// Scratch vertex lists of the zero-apparent-pair test.
    pub(super) tverts: Vec<usize>,
    pub(super) fverts: Vec<usize>,
    pub(super) v_out: Vec<VEntry>,
    pub(super) meter: &'m MemoryMeter,
    cob_claim: Claim,
    red_claim: Claim,
    streams_claim: Claim,
    buf_claim: Claim,
    pub(super) v_out_claim: Claim,
}

impl<'m, E: HeapEntry> Workspace<'m, E> {
    pub(super) fn new(meter: &'m MemoryMeter) -> Self {
        Self {
            cob: QuaternaryHeap::new(E::new(0, 0, 0)),
            red: QuaternaryHeap::new(E::new(0, 0, 0)),
            streams: StreamHeap::default(),
            buf: Vec::new(),
            verts: Vec::new(),
            tverts: Vec::new(),
            fverts: Vec::new(),
            v_out: Vec::new(),
            meter,
            cob_claim: Claim::default(),
            red_claim: Claim::default(),
            streams_claim: Claim::default(),
            buf_claim: Claim::default(),
            v_out_claim: Claim::default(),
        }
    }

    /// Makes room for `k` more entries in the working coboundary.
    #[inline]
    pub(super) fn reserve_cob(&mut self, k: usize, p: u32) -> Result<(), OverCap> {
        reserve_heap(&mut self.cob, &mut self.cob_claim, self.meter, k, p)
    }

    /// Makes room for `k` more entries in the working reduction column.
    #[inline]
    pub(super) fn reserve_red(&mut self, k: usize, p: u32) -> Result<(), OverCap> {
        reserve_heap(&mut self.red, &mut self.red_claim, self.meter, k, p)
    }

    /// Makes room for one more stream in the working coboundary (amortised doubling).
    #[inline]
    pub(super) fn reserve_stream(&mut self) -> Result<(), OverCap> {
        let need = self.streams.streams() + 1;
        if need > self.streams.capacity() {
            let cap = capacity_within_cap(
                self.meter,
                self.streams_claim.bytes(),
                self.streams.capacity(),
                need.max(64),
                StreamHeap::<E>::bytes_for,
            );
            self.streams_claim
                .at_least(self.meter, StreamHeap::<E>::bytes_for(cap))?;
            self.streams.reserve_total(cap);
        }
        Ok(())
    }

    /// Makes room for the (at most `n`) cofacets of one simplex in the buffer.
    #[inline]
    pub(super) fn reserve_buf(&mut self, n: usize) -> Result<(), OverCap> {
        if n > self.buf.capacity() {
            self.buf_claim.at_least(self.meter, vec_bytes::<E>(n))?;
            self.buf.reserve_exact(n - self.buf.len());
        }
        Ok(())
    }

    /// Makes room for `k` entries in the output reduction column (cleared before).
    #[inline]
    pub(super) fn reserve_v_out(&mut self, k: usize) -> Result<(), OverCap> {
        if k > self.v_out.capacity() {
            let cap = capacity_within_cap(
                self.meter,
                self.v_out_claim.bytes(),
                self.v_out.capacity(),
                k,
                vec_bytes::<VEntry>,
            );
            self.v_out_claim
                .at_least(self.meter, vec_bytes::<VEntry>(cap))?;
            self.v_out.reserve_exact(cap - self.v_out.len());
        }
        Ok(())
    }
}

impl<E: HeapEntry> Drop for Workspace<'_, E> {
    fn drop(&mut self) {
        self.cob_claim.release(self.meter);
        self.red_claim.release(self.meter);
        self.streams_claim.release(self.meter);
        self.buf_claim.release(self.meter);
        self.v_out_claim.release(self.meter);
    }
}
