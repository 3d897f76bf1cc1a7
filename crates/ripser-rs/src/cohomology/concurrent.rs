//! Concurrent column reduction (threads > 1, no cocycles), in the style of the lock-free
//! reductions of Morozov and Nigmetov (2020) and giotto-ph: every worker takes the next column,
//! reduces it against the pivots claimed *so far*, and claims its pivot in a sharded table. When
//! a column meets a pivot claimed by a column that comes later in the processing order, it takes
//! the pivot over and the later column goes back to the queue, to be resumed from its reduction
//! column. Each column is reduced by left-to-right additions only, and a column's snapshot is
//! added exactly as it was when it claimed the pivot, so the table ends up holding the pivots of
//! a reduced matrix: those are unique, and so is the barcode, for any thread count and schedule.
//!
//! The reduction columns themselves (and with them the cocycles) may differ from the sequential
//! ones, so cocycles use the blocked scheme of [`Reducer::compute_pairs`].
//!
//! Columns are taken in phases of consecutive columns: a column of a later phase never takes a
//! pivot over from an earlier phase, and between phases the bit matrix of the emergent-pair test
//! shrinks to the next phase's longest edge.

use std::collections::HashMap;
use std::hash::BuildHasherDefault;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use super::{ColumnStore, Pairs, Reducer, VEntry, Workspace, with_vertex};
use crate::adjacency_bits::{AdjacencyBits, EdgeSource};
use crate::complex::Complex;
use crate::heap_entry::HeapEntry;
use crate::memory_meter::{Claim, MemoryMeter, OverCap, map_bytes, vec_bytes};
use crate::pivot_map::{IndexHasher, PivotMap, pack_pivot};
use crate::value::Value;

/// Columns per phase.
const PHASE: usize = 1 << 14;
/// Longest run of consecutive fresh columns a worker takes at once.
const MAX_RUN: usize = 64;
/// Shards of the pivot table (a power of two).
const SHARDS: usize = 64;
/// Bytes counted per table entry (key, owner, hash-map overhead).
const ENTRY_BYTES: u64 = 64;

/// The column that owns a pivot: its position, the pivot's length key and coefficient in its
/// reduced coboundary, and its reduction column (without its own simplex) when it claimed the
/// pivot; `None` when that is empty, as for every emergent pair (no allocation).
struct Owner {
    col: usize,
    key: u64,
    coef: u32,
    v: Option<Column>,
}

/// A stored reduction column (shared by the owner entry and the columns that add it).
type Column = Arc<Vec<VEntry>>;

/// Reduction columns of at least this many entries are handed over to their snapshot instead of
/// copied (no second buffer of that size, even for a moment). Tiny in the unit tests, so that
/// their multi-thread runs take this path.
const MOVE_COLUMN: usize = if cfg!(test) { 2 } else { 1 << 14 };

/// An earlier owner's pivot coefficient, position and reduction column.
type Snapshot = (u32, usize, Option<Column>);

type Shard = HashMap<u64, Owner, BuildHasherDefault<IndexHasher>>;

struct Table {
    shards: Vec<Mutex<Shard>>,
}

/// Locks `m`; a poisoned lock only means that another worker panicked, which the pool reports.
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

impl Table {
    fn new() -> Self {
        Self {
            shards: (0..SHARDS).map(|_| Mutex::new(Shard::default())).collect(),
        }
    }
    /// The locked shard of pivot `p`.
    fn lock(&self, p: u64) -> MutexGuard<'_, Shard> {
        let s = (p.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 58) as usize % SHARDS;
        lock(&self.shards[s])
    }
}

/// A column to (re)start: fresh, or resumed from the reduction column it had when another
/// column took its pivot over.
enum Task {
    Fresh(usize),
    Resume(usize, Option<Column>),
}

/// Shared state of one phase.
struct Phase<'t> {
    table: &'t Table,
    next: AtomicUsize,
    end: usize,
    requeue: Mutex<Vec<Task>>,
    /// Length of `requeue` (read without the lock).
    queued: AtomicUsize,
    /// Workers not idle (all of them at the start).
    busy: AtomicUsize,
    workers: usize,
    failed: AtomicBool,
    essential: Mutex<Vec<usize>>,
    /// Bytes claimed for the snapshots and table entries.
    held: &'t AtomicU64,
}

/// An addition of `factor` times the coboundaries of a simplex and of the simplices (with their
/// coefficients) of a reduction column to a working coboundary.
struct Addition {
    own: VEntry,
    rest: Option<Column>,
    factor: u32,
}

impl Addition {
    fn entries(&self) -> impl Iterator<Item = &VEntry> {
        std::iter::once(&self.own).chain(self.rest.iter().flat_map(|r| r.iter()))
    }
}

impl Phase<'_> {
    /// Queues a column that lost its pivot.
    fn push(&self, t: Task) {
        let mut q = lock(&self.requeue);
        q.push(t);
        self.queued.fetch_add(1, Ordering::SeqCst);
    }
    /// A queued column, if any (the lock is taken only when the count says there is one).
    fn pop(&self) -> Option<Task> {
        if self.queued.load(Ordering::SeqCst) == 0 {
            return None;
        }
        let mut q = lock(&self.requeue);
        let t = q.pop();
        if t.is_some() {
            self.queued.fetch_sub(1, Ordering::SeqCst);
        }
        t
    }
}

impl<V: Value, C: Complex<V>> Reducer<'_, V, C> {
    /// Reduces the columns of dimension `dim` concurrently on `threads` tasks of the current
    /// pool; returns the same pairs (and fills `map` with the same pivots) as the sequential
    /// reduction, without stored reduction columns.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn compute_pairs_concurrent(
        &self,
        dim: usize,
        cols: &[(u64, u64)],
        map: &mut PivotMap,
        map_claim: &mut Claim,
        threads: usize,
        adj: &mut Option<AdjacencyBits>,
        edge_lists: &EdgeSource<'_>,
        meter: &MemoryMeter,
    ) -> Result<Pairs, OverCap> {
        let table = Table::new();
        let held = AtomicU64::new(0);
        let mut essential = Vec::new();
        let key_of = |a: usize, b: usize| self.cx.edge_length(a, b).key();
        let mut start = 0;
        let mut failed = false;
        while start < cols.len() {
            let end = (start + PHASE).min(cols.len());
            if let Some(a) = adj.as_mut() {
                a.shrink_to(cols[start].0, edge_lists, self.binom, self.n, key_of);
            }
            let phase = Phase {
                table: &table,
                next: AtomicUsize::new(start),
                end,
                requeue: Mutex::new(Vec::new()),
                queued: AtomicUsize::new(0),
                busy: AtomicUsize::new(threads),
                workers: threads,
                failed: AtomicBool::new(false),
                essential: Mutex::new(Vec::new()),
                held: &held,
            };
            let adj_ro = adj.as_ref();
            rayon::scope(|s| {
                for _ in 0..threads {
                    s.spawn(|_| self.worker(dim, cols, &phase, adj_ro, meter));
                }
            });
            essential.extend(
                phase
                    .essential
                    .into_inner()
                    .unwrap_or_else(|e| e.into_inner()),
            );
            if phase.failed.load(Ordering::Relaxed) {
                failed = true;
                break;
            }
            start = end;
        }
        let result = if failed {
            Err(OverCap)
        } else {
            self.collect_pairs(cols, &table, essential, map, map_claim, meter)
        };
        drop(table);
        meter.shrink(held.load(Ordering::Relaxed));
        result
    }

    /// The pairs of the final table, in column order (as the sequential reduction records them).
    fn collect_pairs(
        &self,
        cols: &[(u64, u64)],
        table: &Table,
        essential: Vec<usize>,
        map: &mut PivotMap,
        map_claim: &mut Claim,
        meter: &MemoryMeter,
    ) -> Result<Pairs, OverCap> {
        let entries: usize = table.shards.iter().map(|s| lock(s).len()).sum();
        map_claim.at_least(meter, map_bytes(entries, 16))?;
        map.reserve(entries);
        let mut claim = Claim::default();
        claim.set(meter, vec_bytes::<(usize, u64)>(entries + essential.len()))?;
        let mut outcomes: Vec<(usize, u64)> = Vec::with_capacity(entries + essential.len());
        for shard in &table.shards {
            for (&p, o) in lock(shard).iter() {
                map.insert(p, pack_pivot(o.col, o.coef));
                if o.key > cols[o.col].0 {
                    outcomes.push((o.col, o.key));
                }
            }
        }
        outcomes.extend(essential.into_iter().map(|j| (j, u64::MAX)));
        outcomes.sort_unstable();
        Ok(Pairs {
            outcomes,
            store: ColumnStore::default(),
            essential_v: Vec::new(),
            claim,
        })
    }

    /// One worker: takes columns (resumed ones first; fresh ones in small runs of consecutive
    /// columns) until the phase has none left and no worker is busy (a busy worker may still
    /// send a column back to the queue).
    fn worker(
        &self,
        dim: usize,
        cols: &[(u64, u64)],
        phase: &Phase<'_>,
        adj: Option<&AdjacencyBits>,
        meter: &MemoryMeter,
    ) {
        let mut ws = Workspace::new(meter);
        let mut run = 0..0;
        loop {
            if phase.failed.load(Ordering::Relaxed) {
                return;
            }
            let task = phase.pop().or_else(|| {
                if run.is_empty() {
                    // Guided runs: long while many columns remain, single columns at the end.
                    let left = phase.end.saturating_sub(phase.next.load(Ordering::Relaxed));
                    let len = (left / (8 * phase.workers)).clamp(1, MAX_RUN);
                    let a = phase.next.fetch_add(len, Ordering::SeqCst);
                    run = a.min(phase.end)..(a + len).min(phase.end);
                }
                run.next().map(Task::Fresh)
            });
            if let Some(task) = task {
                if self.run_task(&mut ws, dim, cols, phase, adj, task).is_err() {
                    phase.failed.store(true, Ordering::Relaxed);
                }
                continue;
            }
            // Idle: the phase is done once no worker is busy and nothing is queued (only a busy
            // worker queues a column, and it looks at the queue again before going idle).
            phase.busy.fetch_sub(1, Ordering::SeqCst);
            loop {
                if phase.queued.load(Ordering::SeqCst) > 0 {
                    phase.busy.fetch_add(1, Ordering::SeqCst);
                    break;
                }
                if phase.busy.load(Ordering::SeqCst) == 0 || phase.failed.load(Ordering::Relaxed) {
                    return;
                }
                std::thread::yield_now();
            }
        }
    }

    /// Claims pivot `pv` for column `j` unless an earlier column owns it (then returns that
    /// owner's coefficient and snapshot); a later owner is sent back to the queue.
    fn claim(
        &self,
        ws: &mut Workspace<V::Entry>,
        phase: &Phase<'_>,
        j: usize,
        pv: V::Entry,
    ) -> Result<Option<Snapshot>, OverCap> {
        {
            let shard = phase.table.lock(pv.idx());
            if let Some(o) = shard.get(&pv.idx())
                && o.col < j
            {
                return Ok(Some((o.coef, o.col, o.v.clone())));
            }
        }
        // The snapshot: the (combined) reduction column.
        let mut handed = 0;
        let v: Option<Column> = if ws.red.is_empty() {
            None
        } else {
            self.drain_reduction(ws)?;
            if ws.v_out.is_empty() {
                None
            } else if ws.v_out.len() >= MOVE_COLUMN {
                // The buffer itself becomes the snapshot, and its claim passes to the snapshot's.
                let mut taken = std::mem::take(&mut ws.v_out);
                taken.shrink_to_fit();
                handed = ws.v_out_claim.hand_over();
                Some(Arc::new(taken))
            } else {
                Some(Arc::new(ws.v_out.clone()))
            }
        };
        let bytes = v
            .as_ref()
            .map_or(0, |v| vec_bytes::<VEntry>(v.capacity()) + 40)
            + ENTRY_BYTES;
        if bytes >= handed {
            ws.meter.grow(bytes - handed)?;
        } else {
            ws.meter.shrink(handed - bytes);
        }
        phase.held.fetch_add(bytes, Ordering::Relaxed);
        let mut shard = phase.table.lock(pv.idx());
        match shard.get_mut(&pv.idx()) {
            Some(o) if o.col < j => {
                // Claimed by an earlier column in the meantime: put the reduction column back.
                let got = (o.coef, o.col, o.v.clone());
                drop(shard);
                for e in v.iter().flat_map(|v| v.iter()) {
                    ws.red.push(V::Entry::new(e.key, e.idx, e.coef));
                }
                return Ok(Some(got));
            }
            Some(o) => {
                let old = std::mem::replace(
                    o,
                    Owner {
                        col: j,
                        key: pv.key(),
                        coef: pv.coef(),
                        v,
                    },
                );
                drop(shard);
                phase.push(Task::Resume(old.col, old.v));
            }
            None => {
                shard.insert(
                    pv.idx(),
                    Owner {
                        col: j,
                        key: pv.key(),
                        coef: pv.coef(),
                        v,
                    },
                );
            }
        }
        Ok(None)
    }

    /// Reduces one column until it owns its pivot or is zero.
    fn run_task(
        &self,
        ws: &mut Workspace<V::Entry>,
        dim: usize,
        cols: &[(u64, u64)],
        phase: &Phase<'_>,
        adj: Option<&AdjacencyBits>,
        task: Task,
    ) -> Result<(), OverCap> {
        ws.cob.clear();
        ws.streams.clear();
        ws.red.clear();
        let j = match task {
            Task::Fresh(j) => {
                let (key, idx) = cols[j];
                self.binom.vertices(idx, dim, self.n, &mut ws.verts);
                if let Some((ci, odd, w)) = self.first_equal_cofacet(key, idx, &ws.verts, adj) {
                    let coef = if odd { self.p - 1 } else { 1 };
                    with_vertex(&ws.verts, w, &mut ws.tverts);
                    let zaf = self.zero_apparent_facet_of(key, ci, &ws.tverts, &mut ws.fverts, adj);
                    if zaf.is_some_and(|(f, _)| f == idx) {
                        // A zero-apparent pair: nothing to record.
                        return Ok(());
                    }
                    if zaf.is_none()
                        && self
                            .claim(ws, phase, j, V::Entry::new(key, ci, coef))?
                            .is_none()
                    {
                        // An emergent pair.
                        return Ok(());
                    }
                    ws.red.clear();
                }
                self.add_simplex_coboundary(ws, key, idx, 1, dim)?;
                j
            }
            Task::Resume(j, v) => {
                let (key, idx) = cols[j];
                self.add_simplex_coboundary(ws, key, idx, 1, dim)?;
                for e in v.iter().flat_map(|v| v.iter()) {
                    ws.reserve_red(1, self.p)?;
                    ws.red.push(V::Entry::new(e.key, e.idx, e.coef));
                    self.add_simplex_coboundary(ws, e.key, e.idx, e.coef, dim)?;
                }
                j
            }
        };
        let mut pivot = self.get_pivot(ws)?;
        while let Some(pv) = pivot {
            let Some(add) = self.next_addition(ws, dim, cols, phase, adj, j, pv)? else {
                return Ok(());
            };
            for e in add.entries() {
                let c = self.mul(e.coef, add.factor);
                self.add_simplex_coboundary(ws, e.key, e.idx, c, dim)?;
            }
            pivot = self.get_pivot(ws)?;
        }
        lock(&phase.essential).push(j);
        Ok(())
    }

    /// What column `j` adds at its pivot `pv`: an earlier owner's snapshot or a zero-apparent
    /// facet (their entries are pushed onto the reduction column `ws.red`), or nothing when `j`
    /// has claimed `pv`.
    #[allow(clippy::too_many_arguments)]
    fn next_addition(
        &self,
        ws: &mut Workspace<V::Entry>,
        dim: usize,
        cols: &[(u64, u64)],
        phase: &Phase<'_>,
        adj: Option<&AdjacencyBits>,
        j: usize,
        pv: V::Entry,
    ) -> Result<Option<Addition>, OverCap> {
        let owner = {
            let shard = phase.table.lock(pv.idx());
            shard
                .get(&pv.idx())
                .filter(|o| o.col < j)
                .map(|o| (o.coef, o.col, o.v.clone()))
        };
        let (ocoef, ocol, rest) = match owner {
            Some(o) => o,
            None => {
                let zaf = self.zero_apparent_facet(
                    pv.key(),
                    pv.idx(),
                    dim + 1,
                    &mut ws.tverts,
                    &mut ws.fverts,
                    adj,
                );
                if let Some((fidx, cf)) = zaf {
                    // Paired with its zero-apparent facet, whose reduction column is the facet.
                    let factor = self.cancel_factor(pv.coef(), cf);
                    ws.reserve_red(1, self.p)?;
                    ws.red.push(V::Entry::new(pv.key(), fidx, factor));
                    let own = VEntry {
                        key: pv.key(),
                        idx: fidx,
                        coef: 1,
                    };
                    return Ok(Some(Addition {
                        own,
                        rest: None,
                        factor,
                    }));
                }
                match self.claim(ws, phase, j, pv)? {
                    None => return Ok(None),
                    Some(o) => o,
                }
            }
        };
        let factor = self.cancel_factor(pv.coef(), ocoef);
        let (key, idx) = cols[ocol];
        let add = Addition {
            own: VEntry { key, idx, coef: 1 },
            rest,
            factor,
        };
        ws.reserve_red(add.rest.as_ref().map_or(0, |r| r.len()) + 1, self.p)?;
        for e in add.entries() {
            ws.red
                .push(V::Entry::new(e.key, e.idx, self.mul(e.coef, factor)));
        }
        Ok(Some(add))
    }
}
