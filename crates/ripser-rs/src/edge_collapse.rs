//! Edge collapse of a flag filtration (Boissonnat–Pritam 2020), in the backward "shift" form
//! (Glisse–Pritam 2022): edges are processed from the last to the first; while an edge `uv` is
//! dominated (some common neighbour `w` is adjacent to every other common neighbour of `u` and
//! `v`), removing it is a collapse of the flag complex, so its appearance is postponed to the next
//! time a new edge at `u` or `v` arrives (only those can break the domination), and it is deleted
//! if it stays dominated until the end. The resulting filtered flag complex has the same
//! persistence barcode with (usually far) fewer edges.
//!
//! Parallel form (deterministic): the edges are taken in batches; the domination tests of a
//! batch run in parallel against the graph as it is at the start of the batch, each test
//! refusing (a conflict) as soon as it would read a vertex that an earlier edge of the batch
//! touches; the results are then committed in order, and conflicting edges are recomputed on the
//! committed graph. An edge's test reads only the rows and processed lists of its endpoints and
//! of the dominator candidates it examines, and those change only when an edge at one of these
//! vertices is processed, so every committed result equals the sequential one.

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard, RwLock};

use rayon::prelude::*;

mod batch_sync;

use batch_sync::{Barrier, Shared, lock, read, test_batch, write};

use crate::error::RipserError;
use crate::value::Value;

struct Graph {
    n: usize,
    words: usize,
    /// Unprocessed edges (all present at every time considered).
    unproc: Vec<u64>,
    /// Processed, surviving edges with their final time key, sorted by key.
    proc: Vec<Vec<(u64, usize)>>,
    /// The processed, surviving edges as bit rows (whatever their time): with `unproc`, a superset of every
    /// neighbourhood, for rejecting a dominator candidate without building its neighbourhood.
    proc_bits: Vec<u64>,
}

impl Graph {
    #[inline]
    fn set(bits: &mut [u64], words: usize, a: usize, b: usize, on: bool) {
        let w = &mut bits[a * words + b / 64];
        if on {
            *w |= 1 << (b % 64);
        } else {
            *w &= !(1 << (b % 64));
        }
    }

    /// Whether `{u, x}` is an unprocessed edge.
    #[inline]
    fn is_unproc(&self, u: usize, x: usize) -> bool {
        self.unproc[u * self.words + x / 64] >> (x % 64) & 1 == 1
    }

    fn insert_proc(&mut self, u: usize, x: usize, k: u64) {
        let list = &mut self.proc[u];
        let pos = list.partition_point(|&(kk, _)| kk <= k);
        list.insert(pos, (k, x));
        Self::set(&mut self.proc_bits, self.words, u, x, true);
    }

    /// Whether every vertex of `c` (which may contain `w`) is `w` or a neighbour of `w` at time `t`.
    /// Most candidates fail on a vertex that is no neighbour at any time: that is decided word by word
    /// on the bit rows; only vertices joined to `w` by a processed edge need its time.
    fn covers(&self, w: usize, t: u64, c: &[u64], nw: &mut [u64]) -> bool {
        let row = w * self.words..(w + 1) * self.words;
        let (unproc, proc_bits) = (&self.unproc[row.clone()], &self.proc_bits[row]);
        let mut pending = false;
        for (k, ((&ck, &uk), &pk)) in c.iter().zip(unproc).zip(proc_bits).enumerate() {
            let mut missing = ck & !uk;
            if k == w / 64 {
                missing &= !(1 << (w % 64));
            }
            if missing & !pk != 0 {
                return false;
            }
            pending |= missing != 0;
        }
        if !pending {
            return true;
        }
        self.neighbourhood(w, t, nw);
        nw[w / 64] |= 1 << (w % 64);
        c.iter().zip(nw.iter()).all(|(&c, &nw)| c & !nw == 0)
    }

    /// Open neighbourhood of `u` at time `t` into `out`.
    fn neighbourhood(&self, u: usize, t: u64, out: &mut [u64]) {
        out.copy_from_slice(&self.unproc[u * self.words..(u + 1) * self.words]);
        for &(k, x) in &self.proc[u] {
            if k > t {
                break;
            }
            out[x / 64] |= 1 << (x % 64);
        }
    }
}

struct Scratch {
    nu: Vec<u64>,
    c: Vec<u64>,
    nw: Vec<u64>,
    /// Dense per-vertex time keys (u64::MAX = absent), reset after use.
    time_v: Vec<u64>,
    time_w: Vec<u64>,
}

/// Time key of edge `{u, x}`: 0 if unprocessed (present at every time considered), its key if
/// processed (from the dense scratch filled for `u`), `u64::MAX` if absent.
#[inline]
fn edge_time(g: &Graph, dense: &[u64], u: usize, x: usize) -> u64 {
    if g.is_unproc(u, x) { 0 } else { dense[x] }
}

/// Given that `w` dominates `uv` at time `t`, the first later time at which a new common
/// neighbour of `u` and `v` not adjacent to `w` appears (`None`: dominated forever).
fn domination_breaks(
    g: &Graph,
    s: &mut Scratch,
    u: usize,
    v: usize,
    w: usize,
    t: u64,
) -> Option<u64> {
    for &(k, x) in &g.proc[v] {
        s.time_v[x] = k;
    }
    for &(k, x) in &g.proc[w] {
        s.time_w[x] = k;
    }
    let mut best: Option<u64> = None;
    let mut consider = |x: usize, arrival: u64, s: &Scratch| {
        if arrival <= t || x == w || x == u || x == v {
            return;
        }
        let wx = edge_time(g, &s.time_w, w, x);
        if wx > arrival {
            best = Some(best.map_or(arrival, |b: u64| b.min(arrival)));
        }
    };
    // Common neighbours through a processed edge at u.
    for &(k1, x) in &g.proc[u] {
        let k2 = edge_time(g, &s.time_v, v, x);
        if k2 != u64::MAX {
            consider(x, k1.max(k2), s);
        }
    }
    // Through a processed edge at v whose edge at u is unprocessed.
    for &(k2, x) in &g.proc[v] {
        if g.is_unproc(u, x) {
            consider(x, k2, s);
        }
    }
    for &(_, x) in &g.proc[v] {
        s.time_v[x] = u64::MAX;
    }
    for &(_, x) in &g.proc[w] {
        s.time_w[x] = u64::MAX;
    }
    best
}

/// A speculative test read a vertex that an earlier edge of its batch touches.
struct Conflict;

/// Which vertices a domination test may read (see the module documentation).
trait ReadGuard {
    /// Whether `covers(w)` is exact for the common neighbourhood `c`.
    fn candidate_ok(&self, w: usize, c: &[u64]) -> bool;
    /// Whether everything about the dominator `w` (its row and processed list) is exact.
    fn dominator_ok(&self, w: usize) -> bool;
}

/// The committed graph: everything is exact.
struct Exact;

impl ReadGuard for Exact {
    #[inline]
    fn candidate_ok(&self, _: usize, _: &[u64]) -> bool {
        true
    }
    #[inline]
    fn dominator_ok(&self, _: usize) -> bool {
        true
    }
}

/// The graph at the start of a batch, read for the edge at position `i` of the batch.
struct BatchGuard<'a> {
    i: usize,
    /// Position of the first batch edge at each vertex (`u32::MAX`: none).
    first_pos: &'a [u32],
    /// Head of each vertex's list of batch edges in `touch` (`u32::MAX`: none).
    head: &'a [u32],
    /// (position, other endpoint, next) of the batch edges at a vertex.
    touch: &'a [(u32, u32, u32)],
}

impl ReadGuard for BatchGuard<'_> {
    #[inline]
    fn candidate_ok(&self, w: usize, c: &[u64]) -> bool {
        if self.first_pos[w] as usize >= self.i {
            return true;
        }
        // Earlier batch edges {w, y} change only bit y of w's neighbourhood, which matters only
        // if y is a common neighbour.
        let mut e = self.head[w];
        while let Some(&(pos, y, next)) = self.touch.get(e as usize) {
            let y = y as usize;
            if (pos as usize) < self.i && c[y / 64] >> (y % 64) & 1 == 1 {
                return false;
            }
            e = next;
        }
        true
    }
    #[inline]
    fn dominator_ok(&self, w: usize) -> bool {
        self.first_pos[w] as usize >= self.i
    }
}

/// A vertex dominating the edge `uv` at time `t`, if one is found; `guard` says which
/// candidates may be read (a refusal aborts with a conflict).
fn dominator<R: ReadGuard>(
    g: &Graph,
    s: &mut Scratch,
    u: usize,
    v: usize,
    t: u64,
    hint: usize,
    guard: &R,
) -> Result<Option<usize>, Conflict> {
    g.neighbourhood(u, t, &mut s.c);
    g.neighbourhood(v, t, &mut s.nu);
    let mut any = false;
    for (c, &b) in s.c.iter_mut().zip(&s.nu) {
        *c &= b;
        any |= *c != 0;
    }
    s.c[u / 64] &= !(1 << (u % 64));
    s.c[v / 64] &= !(1 << (v % 64));
    if !any || s.c.iter().all(|&x| x == 0) {
        return Ok(None);
    }
    let covers = |g: &Graph, s: &mut Scratch, w: usize| -> bool { g.covers(w, t, &s.c, &mut s.nw) };
    if hint < g.n && s.c[hint / 64] >> (hint % 64) & 1 == 1 {
        if !guard.candidate_ok(hint, &s.c) {
            return Err(Conflict);
        }
        if covers(g, s, hint) {
            return if guard.dominator_ok(hint) {
                Ok(Some(hint))
            } else {
                Err(Conflict)
            };
        }
    }
    for k in 0..g.words {
        let mut x = s.c[k];
        while x != 0 {
            let bit = x.trailing_zeros() as usize;
            x &= x - 1;
            let w = k * 64 + bit;
            if w == hint {
                continue;
            }
            if !guard.candidate_ok(w, &s.c) {
                return Err(Conflict);
            }
            if covers(g, s, w) {
                return if guard.dominator_ok(w) {
                    Ok(Some(w))
                } else {
                    Err(Conflict)
                };
            }
        }
    }
    Ok(None)
}

/// What processing one edge decides: the time it survives from (`None`: deleted) and the last
/// dominator found (the next hint of both endpoints).
#[derive(Clone, Copy)]
struct Decision {
    survive_at: Option<u64>,
    last_dominator: Option<usize>,
}

/// Processes edge `ab` of time key `t` (its unprocessed bit may still be set: the test never
/// reads it). `h0` is the hint of the endpoints.
fn decide<R: ReadGuard>(
    g: &Graph,
    s: &mut Scratch,
    a: usize,
    b: usize,
    mut t: u64,
    h0: usize,
    guard: &R,
) -> Result<Decision, Conflict> {
    let mut h = h0;
    let mut last = None;
    let survive_at = loop {
        match dominator(g, s, a, b, t, h, guard)? {
            None => break Some(t),
            Some(w) => {
                h = w;
                last = Some(w);
                match domination_breaks(g, s, a, b, w, t) {
                    Some(k) => t = k,
                    None => break None,
                }
            }
        }
    };
    Ok(Decision {
        survive_at,
        last_dominator: last,
    })
}

impl Scratch {
    fn new(n: usize, words: usize) -> Self {
        Self {
            nu: vec![0; words],
            c: vec![0; words],
            nw: vec![0; words],
            time_v: vec![u64::MAX; n],
            time_w: vec![u64::MAX; n],
        }
    }
}

/// Returns a reduced edge list whose flag filtration has the same persistence barcode. With
/// `threads > 1` the domination tests run in a local pool; the result does not depend on it.
pub(crate) fn collapse_edges<V: Value>(
    n: usize,
    edges: Vec<(u32, u32, V)>,
    threads: usize,
) -> Result<Vec<(u32, u32, V)>, RipserError> {
    if threads > 1 {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| RipserError::ThreadPool(e.to_string()))?;
        Ok(pool.install(|| collapse_in_pool(n, edges, threads)))
    } else {
        Ok(collapse_in_pool(n, edges, 1))
    }
}

/// Smallest and largest batch of the parallel form.
const MIN_BATCH: usize = 64;
const MAX_BATCH: usize = 8192;

fn collapse_in_pool<V: Value>(
    n: usize,
    mut edges: Vec<(u32, u32, V)>,
    threads: usize,
) -> Vec<(u32, u32, V)> {
    if n < 3 || edges.is_empty() {
        return edges;
    }
    let cmp = |a: &(u32, u32, V), b: &(u32, u32, V)| {
        a.2.key()
            .cmp(&b.2.key())
            .then(a.0.max(a.1).cmp(&b.0.max(b.1)))
            .then(a.0.min(a.1).cmp(&b.0.min(b.1)))
    };
    if threads > 1 {
        edges.par_sort_unstable_by(cmp);
    } else {
        edges.sort_unstable_by(cmp);
    }
    edges.reverse();
    let words = n.div_ceil(64);
    let mut g = Graph {
        n,
        words,
        unproc: vec![0; n * words],
        proc: vec![Vec::new(); n],
        proc_bits: vec![0; n * words],
    };
    for &(a, b, _) in &edges {
        let (a, b) = (a as usize, b as usize);
        Graph::set(&mut g.unproc, words, a, b, true);
        Graph::set(&mut g.unproc, words, b, a, true);
    }
    let mut s = Scratch::new(n, words);
    let mut hint = vec![usize::MAX; n];
    let mut kept = Vec::new();
    let commit = |g: &mut Graph,
                  hint: &mut [usize],
                  (a32, b32, _): (u32, u32, V),
                  d: Decision,
                  kept: &mut Vec<(u32, u32, V)>| {
        let (a, b) = (a32 as usize, b32 as usize);
        if let Some(w) = d.last_dominator {
            hint[a] = w;
            hint[b] = w;
        }
        if let Some(k) = d.survive_at {
            g.insert_proc(a, b, k);
            g.insert_proc(b, a, k);
            kept.push((a32, b32, V::from_key(k)));
        }
    };
    let hint_of = |hint: &[usize], a: usize, b: usize| {
        if hint[a] < n { hint[a] } else { hint[b] }
    };
    if threads <= 1 {
        for &e in &edges {
            let (a, b) = (e.0 as usize, e.1 as usize);
            Graph::set(&mut g.unproc, words, a, b, false);
            Graph::set(&mut g.unproc, words, b, a, false);
            let h = hint_of(&hint, a, b);
            let Ok(d) = decide(&g, &mut s, a, b, e.2.key(), h, &Exact) else {
                continue; // unreachable: `Exact` never refuses
            };
            commit(&mut g, &mut hint, e, d, &mut kept);
        }
        return kept;
    }
    // Parallel form: `threads - 1` helper threads and this one test the edges of a batch (edge
    // `i` on thread `i % threads`) against the graph as it is at the start of the batch; this
    // thread then commits in order and redoes the refused tests. The threads stay alive for the
    // whole collapse and meet at a spinning barrier: batches are small (tens of edges, a few
    // microseconds of work each), far too small for a task pool's wake-ups.
    let state = RwLock::new(Shared {
        g,
        hint,
        first_pos: vec![u32::MAX; n],
        head: vec![u32::MAX; n],
        touch: Vec::with_capacity(2 * MAX_BATCH),
        start: 0,
        end: 0,
    });
    let sync = Barrier {
        epoch: AtomicU64::new(0),
        done: AtomicUsize::new(0),
        stop: AtomicBool::new(false),
    };
    let results: Vec<Mutex<Vec<Option<Decision>>>> =
        (0..threads).map(|_| Mutex::new(Vec::new())).collect();
    let edges = &edges;
    std::thread::scope(|scope| {
        for (t, out) in results.iter().enumerate().skip(1) {
            let (state, sync) = (&state, &sync);
            scope.spawn(move || {
                let mut sc = Scratch::new(n, words);
                let mut seen = 0u64;
                loop {
                    seen = sync.wait_epoch(seen);
                    if sync.stop.load(Ordering::Acquire) {
                        return;
                    }
                    {
                        let st = read(state);
                        let mut out = lock(out);
                        out.clear();
                        test_batch(&st, edges, t, threads, &mut sc, &mut out);
                    }
                    sync.done.fetch_add(1, Ordering::AcqRel);
                }
            });
        }
        let mut mine: Vec<Option<Decision>> = Vec::new();
        let mut batch = 256usize;
        let mut start = 0usize;
        while start < edges.len() {
            let end = (start + batch).min(edges.len());
            {
                let mut st = write(&state);
                let st = &mut *st;
                st.touch.clear();
                for (i, &(a, b, _)) in edges[start..end].iter().enumerate() {
                    for (v, other) in [(a, b), (b, a)] {
                        let v = v as usize;
                        if st.first_pos[v] == u32::MAX {
                            st.first_pos[v] = i as u32;
                        }
                        st.touch.push((i as u32, other, st.head[v]));
                        st.head[v] = (st.touch.len() - 1) as u32;
                    }
                }
                st.start = start;
                st.end = end;
            }
            sync.done.store(0, Ordering::Release);
            sync.epoch.fetch_add(1, Ordering::AcqRel);
            {
                let st = read(&state);
                mine.clear();
                test_batch(&st, edges, 0, threads, &mut s, &mut mine);
            }
            sync.wait_done(threads - 1);
            let mut st = write(&state);
            let st = &mut *st;
            let outs: Vec<MutexGuard<'_, Vec<Option<Decision>>>> =
                results[1..].iter().map(lock).collect();
            let mut redone = 0usize;
            for (i, &e) in edges[start..end].iter().enumerate() {
                let (a, b) = (e.0 as usize, e.1 as usize);
                Graph::set(&mut st.g.unproc, words, a, b, false);
                Graph::set(&mut st.g.unproc, words, b, a, false);
                let (t, k) = (i % threads, i / threads);
                let got = if t == 0 { mine[k] } else { outs[t - 1][k] };
                let d = match got {
                    Some(d) => d,
                    None => {
                        redone += 1;
                        let h = hint_of(&st.hint, a, b);
                        let Ok(d) = decide(&st.g, &mut s, a, b, e.2.key(), h, &Exact) else {
                            continue; // unreachable: `Exact` never refuses
                        };
                        d
                    }
                };
                commit(&mut st.g, &mut st.hint, e, d, &mut kept);
            }
            drop(outs);
            for &(a, b, _) in &edges[start..end] {
                for v in [a as usize, b as usize] {
                    st.first_pos[v] = u32::MAX;
                    st.head[v] = u32::MAX;
                }
            }
            // Adapt the batch to the conflict rate (the result does not depend on it).
            let len = end - start;
            if redone * 8 > len {
                batch = (batch / 2).max(MIN_BATCH);
            } else if redone * 32 < len {
                batch = (batch * 2).min(MAX_BATCH);
            }
            start = end;
        }
        sync.stop.store(true, Ordering::Release);
        sync.epoch.fetch_add(1, Ordering::AcqRel);
    });
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cone_collapses_to_tree_like() {
        // A complete graph on 6 vertices with distinct lengths: its flag complex is a simplex,
        // so after collapse only a few edges remain, and never more than the input.
        let mut edges = Vec::new();
        let mut k = 1.0f64;
        for i in 0..6 {
            for j in 0..i {
                edges.push((i as u32, j as u32, k));
                k += 1.0;
            }
        }
        let out = collapse_edges(6, edges.clone(), 1).unwrap();
        assert!(out.len() < edges.len());
        assert!(out.len() >= 5);
    }

    #[test]
    fn square_is_kept() {
        // A 4-cycle has no dominated edge.
        let edges = vec![(1u32, 0u32, 1.0f64), (2, 1, 1.0), (3, 2, 1.0), (3, 0, 1.0)];
        assert_eq!(collapse_edges(4, edges, 1).unwrap().len(), 4);
    }

    /// The batched parallel form commits exactly the sequential decisions: the kept edges (and
    /// their times) are identical for every thread count, with ties and without.
    #[test]
    fn thread_count_invariance() {
        use rand::{RngExt, SeedableRng};
        for (seed, n, levels) in [(1u64, 40usize, 0u32), (2, 90, 4), (3, 120, 0), (4, 70, 2)] {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            // Points in the unit square; edges up to 0.6, lengths rounded to `levels` values
            // (ties) unless `levels` is 0.
            let pts: Vec<(f64, f64)> = (0..n)
                .map(|_| (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0)))
                .collect();
            let mut edges = Vec::new();
            for i in 1..n {
                for j in 0..i {
                    let d = ((pts[i].0 - pts[j].0).powi(2) + (pts[i].1 - pts[j].1).powi(2)).sqrt();
                    if d < 0.6 {
                        let d = if levels == 0 {
                            d
                        } else {
                            (d * f64::from(levels)).floor()
                        };
                        edges.push((i as u32, j as u32, d));
                    }
                }
            }
            let seq = collapse_edges(n, edges.clone(), 1).unwrap();
            assert!(
                seq.len() < edges.len(),
                "seed {seed}: {} of {}",
                seq.len(),
                edges.len()
            );
            for threads in [2, 3, 5] {
                let par = collapse_edges(n, edges.clone(), threads).unwrap();
                assert_eq!(par, seq, "seed {seed} threads {threads}");
            }
        }
    }
}
