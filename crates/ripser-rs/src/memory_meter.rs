//! Runtime accounting of the bytes held by the growing structures of the reduction (columns to
//! reduce, pivot maps, stored reduction columns, working heaps), checked against the memory cap.
//!
//! Containers report their size to the meter only when their capacity changes (amortised
//! doubling), *before* the allocation happens, so a refused growth stops the computation with an
//! error before the memory is taken. The counts are capacities times element sizes (hash maps:
//! buckets times entry plus control byte), i.e. the heap memory the containers hold, not the
//! allocator's or the operating system's overhead.

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use crate::error::RipserError;

/// Shared byte counter with a cap; safe to use from the threads of the local pool.
pub(crate) struct MemoryMeter {
    cap: u64,
    used: AtomicU64,
    peak: AtomicU64,
    /// First refused request (bytes in use at the time, bytes requested); 0 if none.
    refused_used: AtomicU64,
    refused_request: AtomicU64,
    dim: AtomicUsize,
}

/// A refused growth; converted into [`RipserError::ReductionMemoryCap`] by [`MemoryMeter::error`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct OverCap;

impl MemoryMeter {
    /// A meter with `base` bytes already in use (input, tables) and the given cap.
    pub(crate) fn new(cap: u64, base: u64) -> Self {
        Self {
            cap,
            used: AtomicU64::new(base),
            peak: AtomicU64::new(base),
            refused_used: AtomicU64::new(0),
            refused_request: AtomicU64::new(0),
            dim: AtomicUsize::new(0),
        }
    }

    /// Sets the dimension reported in errors.
    pub(crate) fn set_dim(&self, dim: usize) {
        self.dim.store(dim, Ordering::Relaxed);
    }

    /// Claims `bytes` more; refuses (and records the refusal) if the total would exceed the cap.
    pub(crate) fn grow(&self, bytes: u64) -> Result<(), OverCap> {
        if bytes == 0 {
            return Ok(());
        }
        let before = self.used.fetch_add(bytes, Ordering::Relaxed);
        let after = before.saturating_add(bytes);
        if after > self.cap {
            self.used.fetch_sub(bytes, Ordering::Relaxed);
            if self.refused_request.load(Ordering::Relaxed) == 0 {
                self.refused_used.store(before, Ordering::Relaxed);
                self.refused_request.store(bytes, Ordering::Relaxed);
            }
            return Err(OverCap);
        }
        self.peak.fetch_max(after, Ordering::Relaxed);
        Ok(())
    }

    /// Whether claiming `bytes` more would stay within the cap now (another thread may claim
    /// first).
    pub(crate) fn would_fit(&self, bytes: u64) -> bool {
        self.used.load(Ordering::Relaxed).saturating_add(bytes) <= self.cap
    }

    /// Releases `bytes` claimed before.
    pub(crate) fn shrink(&self, bytes: u64) {
        if bytes != 0 {
            self.used.fetch_sub(bytes, Ordering::Relaxed);
        }
    }

    /// Largest total seen (base included).
    #[cfg(test)]
    pub(crate) fn peak(&self) -> u64 {
        self.peak.load(Ordering::Relaxed)
    }

    /// The error describing the first refused growth.
    pub(crate) fn error(&self) -> RipserError {
        RipserError::ReductionMemoryCap {
            dim: self.dim.load(Ordering::Relaxed),
            used_bytes: self.refused_used.load(Ordering::Relaxed),
            requested_bytes: self.refused_request.load(Ordering::Relaxed),
            cap_bytes: self.cap,
        }
    }
}

/// The bytes one container has claimed from a meter.
#[derive(Debug, Default)]
pub(crate) struct Claim {
    bytes: u64,
}

impl Claim {
    /// Brings the claim to `bytes` (claims more or releases the difference).
    #[inline]
    pub(crate) fn set(&mut self, meter: &MemoryMeter, bytes: u64) -> Result<(), OverCap> {
        if bytes > self.bytes {
            meter.grow(bytes - self.bytes)?;
        } else {
            meter.shrink(self.bytes - bytes);
        }
        self.bytes = bytes;
        Ok(())
    }

    /// Claims at least `bytes` (never releases).
    #[inline]
    pub(crate) fn at_least(&mut self, meter: &MemoryMeter, bytes: u64) -> Result<(), OverCap> {
        if bytes > self.bytes {
            meter.grow(bytes - self.bytes)?;
            self.bytes = bytes;
        }
        Ok(())
    }

    /// Claims `bytes` more.
    #[inline]
    pub(crate) fn grow_by(&mut self, meter: &MemoryMeter, bytes: u64) -> Result<(), OverCap> {
        meter.grow(bytes)?;
        self.bytes += bytes;
        Ok(())
    }

    /// Takes over `bytes` already granted by [`MemoryMeter::grow`].
    #[inline]
    pub(crate) fn grow_by_granted(&mut self, bytes: u64) {
        self.bytes += bytes;
    }

    /// Bytes claimed.
    pub(crate) fn bytes(&self) -> u64 {
        self.bytes
    }

    /// Hands the claimed bytes over to another owner (returned) without giving them back to the
    /// meter; this claim is left empty.
    pub(crate) fn hand_over(&mut self) -> u64 {
        std::mem::take(&mut self.bytes)
    }

    /// Releases everything.
    pub(crate) fn release(&mut self, meter: &MemoryMeter) {
        meter.shrink(self.bytes);
        self.bytes = 0;
    }
}

/// Capacity to grow a container of capacity `cap`, holding `claimed` bytes, to so that it holds
/// `needed` elements of `bytes_of(capacity)` bytes: the amortised doubling of [`grown_capacity`]
/// when the meter can grant it, else (near the cap) a sixteenth more than needed. Never just
/// `needed`: growing by one push at a time would copy the container at every push. The claim of
/// the result may still be refused.
pub(crate) fn capacity_within_cap(
    meter: &MemoryMeter,
    claimed: u64,
    cap: usize,
    needed: usize,
    bytes_of: impl Fn(usize) -> u64,
) -> usize {
    let doubled = grown_capacity(cap, needed);
    if meter.would_fit(bytes_of(doubled).saturating_sub(claimed)) {
        doubled
    } else {
        needed.saturating_add(needed / 16)
    }
}

/// Capacity a `Vec` of capacity `cap` grows to when it must hold `needed` elements (std's
/// amortised doubling, at least 4).
#[inline]
pub(crate) fn grown_capacity(cap: usize, needed: usize) -> usize {
    if needed <= cap {
        cap
    } else {
        needed.max(cap.saturating_mul(2)).max(4)
    }
}

/// Bytes of a `Vec<T>` of capacity `cap`.
#[inline]
pub(crate) fn vec_bytes<T>(cap: usize) -> u64 {
    (cap as u64).saturating_mul(std::mem::size_of::<T>() as u64)
}

/// Buckets of a hash map with room for `cap` entries (hashbrown: 4 or 8 buckets for small maps,
/// otherwise a power of two at 7/8 load).
#[inline]
fn buckets(cap: usize) -> u64 {
    match cap {
        0 => 0,
        1..=3 => 4,
        4..=7 => 8,
        _ => (cap.saturating_mul(8).div_ceil(7)).next_power_of_two() as u64,
    }
}

/// Bytes of a hash map with room for `cap` entries of `entry` bytes (one control byte per
/// bucket).
#[inline]
pub(crate) fn map_bytes(cap: usize, entry: usize) -> u64 {
    buckets(cap).saturating_mul(entry as u64 + 1)
}

/// Bytes a hash map of capacity `cap` and `len` entries holds after inserting one new key.
#[inline]
pub(crate) fn map_bytes_after_insert(len: usize, cap: usize, entry: usize) -> u64 {
    if len < cap {
        map_bytes(cap, entry)
    } else {
        (buckets(cap) * 2).max(4).saturating_mul(entry as u64 + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vec_growth_prediction_matches_std() {
        let mut v: Vec<u64> = Vec::new();
        for i in 0..10_000usize {
            let predicted = grown_capacity(v.capacity(), v.len() + 1);
            v.push(i as u64);
            assert_eq!(v.capacity(), predicted, "at length {}", v.len());
        }
        let mut w: Vec<u64> = vec![0; 5];
        let predicted = grown_capacity(w.capacity(), w.len() + 100);
        w.extend_from_slice(&[1; 100]);
        assert_eq!(w.capacity(), predicted);
    }

    #[test]
    fn map_growth_is_covered() {
        let mut m: std::collections::HashMap<u64, u64> = std::collections::HashMap::new();
        for i in 0..5000u64 {
            let predicted = map_bytes_after_insert(m.len(), m.capacity(), 16);
            m.insert(i, i);
            assert!(
                map_bytes(m.capacity(), 16) == predicted,
                "at {i}: {} > {predicted}",
                map_bytes(m.capacity(), 16)
            );
        }
    }

    #[test]
    fn map_with_capacity_is_covered() {
        for c in [1usize, 3, 4, 7, 8, 13, 100, 1000, 12345] {
            let m: std::collections::HashMap<u64, u64> =
                std::collections::HashMap::with_capacity(c);
            assert_eq!(
                map_bytes(c, 16),
                map_bytes(m.capacity(), 16),
                "capacity {c}"
            );
        }
    }

    #[test]
    fn meter_refuses_over_cap() {
        let m = MemoryMeter::new(100, 40);
        let mut a = Claim::default();
        assert!(a.set(&m, 50).is_ok());
        let mut b = Claim::default();
        assert_eq!(b.at_least(&m, 20), Err(OverCap));
        match m.error() {
            RipserError::ReductionMemoryCap {
                used_bytes,
                requested_bytes,
                cap_bytes,
                ..
            } => assert_eq!((used_bytes, requested_bytes, cap_bytes), (90, 20, 100)),
            e => panic!("{e}"),
        }
        a.release(&m);
        assert!(b.at_least(&m, 20).is_ok());
        assert_eq!(m.peak(), 90);
    }
}
