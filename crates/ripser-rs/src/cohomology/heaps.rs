//! Memory-capped growth of the working heaps. A heap grows by amortised doubling, claiming the
//! new capacity from the meter first. Near the memory cap, where doubling would be refused, the
//! heap is compacted instead (its entries sorted, those of one simplex merged, those that cancel
//! dropped: slower, same column) and grows only by what the cap still allows; the growth is
//! refused ([`OverCap`]) only when neither fits. Away from the cap none of this runs.

use crate::heap_entry::HeapEntry;
use crate::memory_meter::{Claim, MemoryMeter, OverCap, capacity_within_cap, grown_capacity};
use crate::quaternary_heap::QuaternaryHeap;

/// Grows `heap` to hold `k` more entries, claiming the new capacity from the meter first
/// (amortised doubling).
///
/// Near the memory cap, where doubling would be refused, the heap is compacted first: its entries
/// are sorted, those of one simplex merged (coefficients added mod `p`) and those that cancel
/// dropped (the working columns of hard reductions hold many such pairs). If that leaves less
/// than a quarter of the heap free, it grows by what the cap still allows (doubling, or just
/// enough to leave an eighth free); the growth is refused only if neither fits and less than an
/// eighth of it is free. Near the cap the reduction trades time for memory instead of stopping;
/// away from it none of this runs.
#[inline]
pub(super) fn reserve_heap<E: HeapEntry>(
    heap: &mut QuaternaryHeap<E>,
    claim: &mut Claim,
    meter: &MemoryMeter,
    k: usize,
    p: u32,
) -> Result<(), OverCap> {
    if heap.len() + k <= heap.capacity() {
        return Ok(());
    }
    grow_heap(heap, claim, meter, k, p)
}

/// The growing part of [`reserve_heap`] (rare: out of line).
#[inline(never)]
fn grow_heap<E: HeapEntry>(
    heap: &mut QuaternaryHeap<E>,
    claim: &mut Claim,
    meter: &MemoryMeter,
    k: usize,
    p: u32,
) -> Result<(), OverCap> {
    let need = heap.len() + k;
    let bytes = |cap: usize| QuaternaryHeap::<E>::bytes_for(cap);
    let fits =
        |claim: &Claim, cap: usize| meter.would_fit(bytes(cap).saturating_sub(claim.bytes()));
    let grow = |heap: &mut QuaternaryHeap<E>, claim: &mut Claim, cap: usize| {
        claim.at_least(meter, bytes(cap))?;
        heap.reserve_total(cap);
        Ok(())
    };
    let doubled = grown_capacity(heap.capacity(), need);
    if fits(claim, doubled) {
        return grow(heap, claim, doubled);
    }
    if heap.is_empty() {
        // Nothing to compact (a capacity left from an earlier column).
        let c = capacity_within_cap(meter, claim.bytes(), heap.capacity(), need, bytes);
        return grow(heap, claim, c);
    }
    compact(heap, p);
    #[cfg(test)]
    COMPACTIONS.with(|c| c.set(c.get() + 1));
    let (need, cap) = (heap.len() + k, heap.capacity());
    if need <= cap && cap - need >= cap / 4 {
        return Ok(());
    }
    // Every growth from here leaves an eighth of the heap free, so that each compaction pays
    // for at least that many pushes; if none fits, go on in the room left only while that is an
    // eighth or more, else refuse (rather than compact at every push).
    let least = need.saturating_add(cap / 8);
    match [least.max(cap.saturating_mul(2)), least]
        .into_iter()
        .find(|&c| fits(claim, c))
    {
        Some(c) => grow(heap, claim, c),
        None if need <= cap && cap - need >= cap / 8 => Ok(()),
        None => grow(heap, claim, least),
    }
}

#[cfg(test)]
thread_local! {
    /// Compactions run on this thread (the tests check that capped runs take that path).
    pub(crate) static COMPACTIONS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// Sorts the heap's entries, merging those of one simplex and dropping those that cancel (see
/// [`reserve_heap`]). The pops that follow give the same column.
fn compact<E: HeapEntry>(heap: &mut QuaternaryHeap<E>, p: u32) {
    heap.rewrite(|v| {
        v.sort_unstable_by(|a, b| b.cmp(a));
        let (mut w, mut r) = (0, 0);
        while r < v.len() {
            let e = v[r];
            let mut c = e.coef();
            r += 1;
            while r < v.len() && v[r].idx() == e.idx() {
                c = (c + v[r].coef()) % p;
                r += 1;
            }
            if c != 0 {
                v[w] = e.with_coef(c);
                w += 1;
            }
        }
        w
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heap_entry::{Packed32, Wide};
    use proptest::prelude::*;
    use std::collections::BTreeMap;

    /// Pops the next simplex with a nonzero combined coefficient (what the reduction's pivot
    /// search does).
    fn pop_combined<E: HeapEntry>(h: &mut QuaternaryHeap<E>, p: u32) -> Option<(u64, u64, u32)> {
        while let Some(top) = h.pop() {
            let mut c = top.coef();
            while let Some(nx) = h.peek() {
                if nx.idx() != top.idx() {
                    break;
                }
                c = (c + nx.coef()) % p;
                h.pop();
            }
            if c != 0 {
                return Some((top.key(), top.idx(), c));
            }
        }
        None
    }

    /// Entries (key, idx, coef); the key is a function of the index, as for simplices.
    fn entry<E: HeapEntry>((idx, coef): (u64, u32)) -> E {
        E::new(idx / 4, idx, coef)
    }

    fn check_compaction<E: HeapEntry>(
        batches: &[Vec<(u64, u32)>],
        pops: &[usize],
        p: u32,
    ) -> Result<(), TestCaseError> {
        let mut plain = QuaternaryHeap::new(E::new(0, 0, 0));
        let mut compacted = QuaternaryHeap::new(E::new(0, 0, 0));
        for (b, &k) in batches.iter().zip(pops) {
            let mut buf: Vec<E> = b.iter().map(|&(i, c)| entry((i, c % p))).collect();
            buf.retain(|e| e.coef() != 0);
            let mut buf2 = buf.clone();
            plain.reserve_total(plain.len() + buf.len());
            plain.append(&mut buf);
            compacted.reserve_total(compacted.len() + buf2.len());
            compacted.append(&mut buf2);
            compact(&mut compacted, p);
            for _ in 0..k {
                prop_assert_eq!(pop_combined(&mut compacted, p), pop_combined(&mut plain, p));
            }
        }
        loop {
            let (a, b) = (pop_combined(&mut compacted, p), pop_combined(&mut plain, p));
            prop_assert_eq!(a, b);
            if a.is_none() {
                return Ok(());
            }
        }
    }

    proptest! {
        /// Compacting the working heap between additions and pops changes nothing the pivot
        /// search sees, for both entry layouts and several moduli.
        #[test]
        fn compaction_keeps_the_column(
            batches in proptest::collection::vec(
                proptest::collection::vec((0u64..60, 1u32..7), 0..40), 1..8),
            pops in proptest::collection::vec(0usize..6, 8),
            p in prop_oneof![Just(2u32), Just(3), Just(5), Just(7)],
        ) {
            check_compaction::<Packed32>(&batches, &pops, p)?;
            check_compaction::<Wide>(&batches, &pops, p)?;
        }
    }

    /// Regression: under a tight cap the reduction stopped with `ReductionMemoryCap` on working
    /// columns that were mostly cancelling pairs. Fixed in f15fc16 (compaction near the cap): a
    /// column whose raw entries need four times the cap is held within it and keeps its content.
    #[test]
    fn heap_of_cancelling_pairs_stays_under_cap() {
        let p = 3;
        let cap_entries = 4096;
        let meter = MemoryMeter::new(QuaternaryHeap::<Packed32>::bytes_for(cap_entries), 0);
        let mut heap = QuaternaryHeap::new(Packed32::new(0, 0, 0));
        let mut claim = Claim::default();
        let mut reference: BTreeMap<u64, u32> = BTreeMap::new();
        // 8 rounds of 2048 entries on 1000 indices: at most 8 survive, the rest cancel mod 3.
        for round in 0..8u64 {
            let mut buf = Vec::new();
            for i in 0..1024u64 {
                let idx = (i * 7 + round) % 1000;
                // Coefficients 1 and 2 cancel mod 3, except at the round's own index.
                buf.push(entry::<Packed32>((idx, 1)));
                buf.push(entry::<Packed32>((idx, if i == round { 1 } else { 2 })));
                let c = reference.entry(idx).or_insert(0);
                *c = (*c + if i == round { 2 } else { 0 }) % p;
            }
            reserve_heap(&mut heap, &mut claim, &meter, buf.len(), p)
                .expect("fits after compaction");
            heap.append(&mut buf);
            // The claim is the heap's capacity, within the cap.
            assert_eq!(
                claim.bytes(),
                QuaternaryHeap::<Packed32>::bytes_for(heap.capacity())
            );
            assert!(heap.capacity() <= cap_entries);
        }
        assert!(
            COMPACTIONS.with(|c| c.get()) >= 2,
            "the cap never forced a compaction"
        );
        let mut got = Vec::new();
        while let Some((_, idx, c)) = pop_combined(&mut heap, p) {
            got.push((idx, c));
        }
        got.sort_unstable();
        let want: Vec<(u64, u32)> = reference.into_iter().filter(|&(_, c)| c != 0).collect();
        assert_eq!(got, want);
    }

    /// A column of distinct entries cannot be compacted: past the cap the growth is refused.
    #[test]
    fn heap_of_distinct_entries_is_refused_at_cap() {
        let cap_entries = 4096;
        let meter = MemoryMeter::new(QuaternaryHeap::<Packed32>::bytes_for(cap_entries), 0);
        let mut heap = QuaternaryHeap::new(Packed32::new(0, 0, 0));
        let mut claim = Claim::default();
        let mut refused = false;
        for round in 0..8u64 {
            let mut buf: Vec<Packed32> =
                (0..1024u64).map(|i| entry((round * 1024 + i, 1))).collect();
            if reserve_heap(&mut heap, &mut claim, &meter, buf.len(), 2).is_err() {
                refused = true;
                break;
            }
            heap.append(&mut buf);
        }
        assert!(refused);
        // Refused only once the distinct entries fill the cap (less than an eighth left).
        assert!(
            (heap.len() + 1024) * 8 > cap_entries * 7,
            "refused early at {} entries",
            heap.len()
        );
        assert_eq!(
            claim.bytes(),
            QuaternaryHeap::<Packed32>::bytes_for(heap.capacity())
        );
    }
}
