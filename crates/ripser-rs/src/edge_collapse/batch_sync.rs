//! The parallel collapse's synchronisation: the state shared by the threads of one batch, the spinning
//! barrier between batches, poison-tolerant lock helpers, and the per-thread domination tests of a batch
//! against the graph at its start (see the parent module's doc for the scheme).

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard, RwLock};

use super::{BatchGuard, Decision, Graph, Scratch, decide};
use crate::value::Value;

/// The graph and the batch's bookkeeping: written by the committing thread between batches,
/// read by every thread during a batch's tests.
pub(super) struct Shared {
    pub(super) g: Graph,
    pub(super) hint: Vec<usize>,
    /// Position in the batch of the first edge at each vertex (`u32::MAX`: none).
    pub(super) first_pos: Vec<u32>,
    /// Head of each vertex's list of batch edges in `touch` (`u32::MAX`: none).
    pub(super) head: Vec<u32>,
    /// (position, other endpoint, next) of the batch edges at a vertex.
    pub(super) touch: Vec<(u32, u32, u32)>,
    pub(super) start: usize,
    pub(super) end: usize,
}

/// A spinning barrier: the committing thread bumps `epoch` to start a batch and waits for
/// `done` helpers.
pub(super) struct Barrier {
    pub(super) epoch: AtomicU64,
    pub(super) done: AtomicUsize,
    pub(super) stop: AtomicBool,
}

/// Spins this many rounds before yielding the core (more threads than cores must still progress).
const SPINS: u32 = 1 << 12;

impl Barrier {
    /// Waits until the epoch differs from `seen`; returns the new one.
    pub(super) fn wait_epoch(&self, seen: u64) -> u64 {
        let mut spins = 0u32;
        loop {
            let e = self.epoch.load(Ordering::Acquire);
            if e != seen {
                return e;
            }
            spin(&mut spins);
        }
    }
    /// Waits until `k` helpers are done with the batch.
    pub(super) fn wait_done(&self, k: usize) {
        let mut spins = 0u32;
        while self.done.load(Ordering::Acquire) < k {
            spin(&mut spins);
        }
    }
}

#[inline]
fn spin(spins: &mut u32) {
    if *spins < SPINS {
        *spins += 1;
        std::hint::spin_loop();
    } else {
        std::thread::yield_now();
    }
}

pub(super) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}
pub(super) fn read<T>(m: &RwLock<T>) -> std::sync::RwLockReadGuard<'_, T> {
    m.read().unwrap_or_else(|e| e.into_inner())
}
pub(super) fn write<T>(m: &RwLock<T>) -> std::sync::RwLockWriteGuard<'_, T> {
    m.write().unwrap_or_else(|e| e.into_inner())
}

/// Tests the edges `i ≡ t (mod threads)` of the batch against the graph at its start, into
/// `out` (in order of `i`; `None`: refused, to be redone).
pub(super) fn test_batch<V: Value>(
    st: &Shared,
    edges: &[(u32, u32, V)],
    t: usize,
    threads: usize,
    sc: &mut Scratch,
    out: &mut Vec<Option<Decision>>,
) {
    let chunk = &edges[st.start..st.end];
    let n = st.g.n;
    for i in (t..chunk.len()).step_by(threads) {
        let (a, b, d) = chunk[i];
        let (a, b) = (a as usize, b as usize);
        if (st.first_pos[a] as usize) < i || (st.first_pos[b] as usize) < i {
            out.push(None);
            continue;
        }
        let guard = BatchGuard {
            i,
            first_pos: &st.first_pos,
            head: &st.head,
            touch: &st.touch,
        };
        let h = if st.hint[a] < n {
            st.hint[a]
        } else {
            st.hint[b]
        };
        out.push(decide(&st.g, sc, a, b, d.key(), h, &guard).ok());
    }
}
