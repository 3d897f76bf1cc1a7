//! Edge collapse of a flag filtration (Boissonnat–Pritam 2020), in the backward "shift" form
//! (Glisse–Pritam 2022): edges are processed from the last to the first; while an edge `uv` is
//! dominated (some common neighbour `w` is adjacent to every other common neighbour of `u` and
//! `v`), removing it is a collapse of the flag complex, so its appearance is postponed to the next
//! time a new edge at `u` or `v` arrives (only those can break the domination), and it is deleted
//! if it stays dominated until the end. The resulting filtered flag complex has the same
//! persistence barcode with (usually far) fewer edges.

use crate::value::Value;

struct Graph {
    n: usize,
    words: usize,
    /// Unprocessed edges (all present at every time considered).
    unproc: Vec<u64>,
    /// Processed, surviving edges with their final time key, sorted by key.
    proc: Vec<Vec<(u64, usize)>>,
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

/// A vertex dominating the edge `uv` at time `t`, if one is found.
fn dominator(g: &Graph, s: &mut Scratch, u: usize, v: usize, t: u64, hint: usize) -> Option<usize> {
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
        return None;
    }
    let covers = |g: &Graph, s: &mut Scratch, w: usize| -> bool {
        g.neighbourhood(w, t, &mut s.nw);
        s.nw[w / 64] |= 1 << (w % 64);
        s.c.iter().zip(&s.nw).all(|(&c, &nw)| c & !nw == 0)
    };
    if hint < g.n && s.c[hint / 64] >> (hint % 64) & 1 == 1 && covers(g, s, hint) {
        return Some(hint);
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
            if covers(g, s, w) {
                return Some(w);
            }
        }
    }
    None
}

/// Returns a reduced edge list whose flag filtration has the same persistence barcode.
pub(crate) fn collapse_edges<V: Value>(
    n: usize,
    mut edges: Vec<(u32, u32, V)>,
) -> Vec<(u32, u32, V)> {
    if n < 3 || edges.is_empty() {
        return edges;
    }
    edges.sort_unstable_by(|a, b| {
        a.2.key()
            .cmp(&b.2.key())
            .then(a.0.max(a.1).cmp(&b.0.max(b.1)))
            .then(a.0.min(a.1).cmp(&b.0.min(b.1)))
    });
    let words = n.div_ceil(64);
    let mut g = Graph {
        n,
        words,
        unproc: vec![0; n * words],
        proc: vec![Vec::new(); n],
    };
    for &(a, b, _) in &edges {
        let (a, b) = (a as usize, b as usize);
        Graph::set(&mut g.unproc, words, a, b, true);
        Graph::set(&mut g.unproc, words, b, a, true);
    }
    let mut s = Scratch {
        nu: vec![0; words],
        c: vec![0; words],
        nw: vec![0; words],
        time_v: vec![u64::MAX; n],
        time_w: vec![u64::MAX; n],
    };
    let mut hint = vec![usize::MAX; n];
    let mut kept = Vec::new();
    for &(a32, b32, d) in edges.iter().rev() {
        let (a, b) = (a32 as usize, b32 as usize);
        Graph::set(&mut g.unproc, words, a, b, false);
        Graph::set(&mut g.unproc, words, b, a, false);
        let mut t = d.key();
        let survive_at = loop {
            let h = if hint[a] < n { hint[a] } else { hint[b] };
            match dominator(&g, &mut s, a, b, t, h) {
                None => break Some(t),
                Some(w) => {
                    hint[a] = w;
                    hint[b] = w;
                    match domination_breaks(&g, &mut s, a, b, w, t) {
                        Some(k) => t = k,
                        None => break None,
                    }
                }
            }
        };
        if let Some(k) = survive_at {
            g.insert_proc(a, b, k);
            g.insert_proc(b, a, k);
            kept.push((a32, b32, V::from_key(k)));
        }
    }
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
        let out = collapse_edges(6, edges.clone());
        assert!(out.len() < edges.len());
        assert!(out.len() >= 5);
    }

    #[test]
    fn square_is_kept() {
        // A 4-cycle has no dominated edge.
        let edges = vec![(1u32, 0u32, 1.0f64), (2, 1, 1.0), (3, 2, 1.0), (3, 0, 1.0)];
        assert_eq!(collapse_edges(4, edges).len(), 4);
    }
}
