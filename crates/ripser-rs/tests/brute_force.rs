//! Property tests against a brute-force persistent homology: enumerate every simplex up to
//! dimension `max_dim + 1`, order them by (diameter, dimension, Ripser's decreasing index), reduce
//! the boundary matrix over Z/p with the standard algorithm, and compare the barcode multisets.

use proptest::prelude::*;
use ripser_rs::{Barcodes, DenseStorage, RipsOptions, rips_lower_f32, rips_lower_f64, rips_sparse};

fn binom(n: usize, k: usize) -> u64 {
    if k > n {
        return 0;
    }
    let mut r = 1u64;
    for i in 0..k {
        r = r * (n - i) as u64 / (i + 1) as u64;
    }
    r
}

fn dist(lower: &[f64], i: usize, j: usize) -> f64 {
    use std::cmp::Ordering::*;
    match i.cmp(&j) {
        Greater => lower[i * (i - 1) / 2 + j],
        Less => lower[j * (j - 1) / 2 + i],
        Equal => 0.0,
    }
}

/// Barcode per dimension (sorted), zero-length intervals dropped.
fn brute_force(n: usize, lower: &[f64], max_dim: usize, thr: f64, p: u64) -> Vec<Vec<(f64, f64)>> {
    // All simplices (sorted vertex lists) with diameter <= thr, dims 0..=max_dim+1.
    let mut simplices: Vec<(f64, usize, u64, Vec<usize>)> = Vec::new();
    let top = (max_dim + 1).min(n.saturating_sub(1));
    // Every vertex set of at most top + 1 vertices, by extending sorted lists.
    let mut sets: Vec<Vec<usize>> = (0..n).map(|v| vec![v]).collect();
    let mut k = 0;
    while k < sets.len() {
        if sets[k].len() <= top {
            let last = *sets[k].last().unwrap();
            for v in last + 1..n {
                let mut t = sets[k].clone();
                t.push(v);
                sets.push(t);
            }
        }
        k += 1;
    }
    for verts in sets {
        let d = verts.len() - 1;
        let mut diam = 0.0f64;
        for a in 0..verts.len() {
            for b in 0..a {
                diam = diam.max(dist(lower, verts[a], verts[b]));
            }
        }
        if diam > thr {
            continue;
        }
        let idx: u64 = verts
            .iter()
            .enumerate()
            .map(|(k, &v)| binom(v, k + 1))
            .sum();
        simplices.push((diam, d, idx, verts));
    }
    simplices.sort_by(|a, b| {
        a.0.partial_cmp(&b.0)
            .unwrap()
            .then(a.1.cmp(&b.1))
            .then(b.2.cmp(&a.2))
    });
    let pos: std::collections::HashMap<Vec<usize>, usize> = simplices
        .iter()
        .enumerate()
        .map(|(i, s)| (s.3.clone(), i))
        .collect();
    // Columns: boundary as sparse map row -> coef.
    let m = simplices.len();
    let mut cols: Vec<std::collections::BTreeMap<usize, u64>> = Vec::with_capacity(m);
    for s in &simplices {
        let mut col = std::collections::BTreeMap::new();
        if s.3.len() > 1 {
            for k in 0..s.3.len() {
                let mut f = s.3.clone();
                f.remove(k);
                let c = if k % 2 == 0 { 1 } else { p - 1 };
                col.insert(pos[&f], c);
            }
        }
        cols.push(col);
    }
    let inv = |a: u64| -> u64 {
        let mut r = 1u64;
        for _ in 0..p - 2 {
            r = r * a % p;
        }
        r
    };
    let mut low_owner: std::collections::HashMap<usize, usize> = Default::default();
    let mut paired = vec![false; m];
    let mut pairs = Vec::new();
    for j in 0..m {
        while let Some((&low, &cl)) = cols[j].iter().next_back() {
            match low_owner.get(&low) {
                Some(&k) => {
                    let ck = *cols[k].get(&low).unwrap();
                    let factor = (p - cl * inv(ck) % p) % p;
                    let colk = cols[k].clone();
                    for (r, c) in colk {
                        let e = cols[j].entry(r).or_insert(0);
                        *e = (*e + factor * c) % p;
                        if *e == 0 {
                            cols[j].remove(&r);
                        }
                    }
                }
                None => {
                    low_owner.insert(low, j);
                    paired[low] = true;
                    paired[j] = true;
                    pairs.push((low, j));
                    break;
                }
            }
        }
    }
    let mut out = vec![Vec::new(); max_dim + 1];
    for &(b, d) in &pairs {
        let dim = simplices[b].1;
        if dim <= max_dim && simplices[d].0 > simplices[b].0 {
            out[dim].push((simplices[b].0, simplices[d].0));
        }
    }
    for (i, s) in simplices.iter().enumerate() {
        if !paired[i]
            && s.1 <= max_dim
            && s.1 <= top.saturating_sub(if top > max_dim { 1 } else { 0 })
        {
            out[s.1].push((s.0, f64::INFINITY));
        }
    }
    for d in &mut out {
        d.sort_by(|a, b| a.partial_cmp(b).unwrap());
    }
    out
}

fn sorted(b: &Barcodes, max_dim: usize) -> Vec<Vec<(f64, f64)>> {
    (0..=max_dim)
        .map(|d| {
            let mut v: Vec<(f64, f64)> =
                b.intervals(d).iter().map(|i| (i.birth, i.death)).collect();
            v.sort_by(|a, b| a.partial_cmp(b).unwrap());
            v
        })
        .collect()
}

fn enclosing(n: usize, lower: &[f64]) -> f64 {
    (0..n)
        .map(|i| (0..n).map(|j| dist(lower, i, j)).fold(0.0, f64::max))
        .fold(f64::INFINITY, f64::min)
}

fn input() -> impl Strategy<Value = (usize, Vec<f64>)> {
    (1usize..=12).prop_flat_map(|n| {
        (Just(n), prop::collection::vec(0u8..4, n * (n - 1) / 2))
            .prop_map(|(n, v)| (n, v.into_iter().map(f64::from).collect()))
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, .. ProptestConfig::default() })]

    #[test]
    fn matches_brute_force((n, lower) in input(), max_dim in 0usize..=2, p_idx in 0usize..3) {
        let p = [2u32, 3, 5][p_idx];
        let dims = if n >= 2 { max_dim.min(n - 2) } else { 0 };
        let thr = enclosing(n, &lower);
        let want = brute_force(n, &lower, dims, thr, u64::from(p));
        let opts = RipsOptions::new().max_dim(dims).modulus(p);
        let got = rips_lower_f64(n, &lower, &opts).unwrap();
        prop_assert_eq!(&sorted(&got, dims), &want);
        let lower32: Vec<f32> = lower.iter().map(|&x| x as f32).collect();
        let got32 = rips_lower_f32(n, &lower32, &opts).unwrap();
        prop_assert_eq!(&sorted(&got32, dims), &want);
        // The lower-triangle storage runs the same reduction: identical output.
        for storage in [DenseStorage::Lower, DenseStorage::Square] {
            let o = opts.clone().dense_storage(storage);
            prop_assert_eq!(&rips_lower_f64(n, &lower, &o).unwrap(), &got);
            prop_assert_eq!(&rips_lower_f32(n, &lower32, &o).unwrap(), &got32);
        }
        // The enclosing-radius default does not change the barcode.
        let full = brute_force(n, &lower, dims, f64::INFINITY, u64::from(p));
        prop_assert_eq!(&full, &want);
    }

    /// The lazy edge coboundaries (default) and the eager ones give the same intervals in the same
    /// order and the same cocycles, for every modulus, thread count and threshold, on dense inputs
    /// and sparse graphs.
    #[test]
    fn edge_streams_match_eager_coboundaries(
        (n, lower) in input(), max_dim in 1usize..=2, p_idx in 0usize..3, threads in 1usize..=2,
        t in 0u8..5,
    ) {
        let p = [2u32, 3, 5][p_idx];
        let dims = if n >= 2 { max_dim.min(n - 2) } else { 0 };
        let mut opts = RipsOptions::new().max_dim(dims).modulus(p).threads(threads).cocycles(true);
        if t < 4 {
            opts = opts.threshold(f64::from(t));
        }
        let eager = opts.clone().edge_streams(false);
        prop_assert_eq!(
            &rips_lower_f64(n, &lower, &opts).unwrap(),
            &rips_lower_f64(n, &lower, &eager).unwrap()
        );
        let lower32: Vec<f32> = lower.iter().map(|&x| x as f32).collect();
        let (o, e) = (opts.clone().cocycles(false), eager.clone().cocycles(false));
        prop_assert_eq!(
            &rips_lower_f32(n, &lower32, &o).unwrap(),
            &rips_lower_f32(n, &lower32, &e).unwrap()
        );
        // A sparse graph: the edges of length 0, 1 or 3 only (absent edges have infinite length).
        let mut edges = Vec::new();
        for i in 1..n {
            for j in 0..i {
                let d = lower[i * (i - 1) / 2 + j];
                if d != 2.0 {
                    edges.push((i, j, d));
                }
            }
        }
        prop_assert_eq!(
            &rips_sparse(n, &edges, &opts).unwrap(),
            &rips_sparse(n, &edges, &eager).unwrap()
        );
    }

    #[test]
    fn threshold_matches_brute_force((n, lower) in input(), max_dim in 0usize..=2, t in 0u8..4) {
        let dims = if n >= 2 { max_dim.min(n - 2) } else { 0 };
        let thr = f64::from(t);
        let want = brute_force(n, &lower, dims, thr, 2);
        let opts = RipsOptions::new().max_dim(dims).threshold(thr);
        let got = rips_lower_f64(n, &lower, &opts).unwrap();
        prop_assert_eq!(&sorted(&got, dims), &want);
        // Same through the sparse entry point (edges above the threshold left out).
        let mut edges = Vec::new();
        for i in 1..n {
            for j in 0..i {
                if dist(&lower, i, j) <= thr {
                    edges.push((i, j, dist(&lower, i, j)));
                }
            }
        }
        let sp = rips_sparse(n, &edges, &RipsOptions::new().max_dim(dims)).unwrap();
        prop_assert_eq!(&sorted(&sp, dims), &want);
    }

    #[test]
    fn thread_count_invariant((n, lower) in input(), max_dim in 0usize..=2, p_idx in 0usize..2) {
        let p = [2u32, 3][p_idx];
        let dims = if n >= 2 { max_dim.min(n - 2) } else { 0 };
        let base = rips_lower_f64(n, &lower, &RipsOptions::new().max_dim(dims).modulus(p).cocycles(true)).unwrap();
        for threads in [2usize, 3] {
            let o = RipsOptions::new().max_dim(dims).modulus(p).cocycles(true).threads(threads);
            let got = rips_lower_f64(n, &lower, &o).unwrap();
            prop_assert_eq!(&got, &base);
        }
        // Without cocycles, threads run the concurrent reduction: the same intervals in the same
        // order.
        let plain = rips_lower_f64(n, &lower, &RipsOptions::new().max_dim(dims).modulus(p)).unwrap();
        for threads in [2usize, 3, 8] {
            let o = RipsOptions::new().max_dim(dims).modulus(p).threads(threads);
            let got = rips_lower_f64(n, &lower, &o).unwrap();
            prop_assert_eq!(&got, &plain);
            for d in 0..=dims {
                prop_assert_eq!(got.intervals(d), base.intervals(d));
            }
        }
    }

    #[test]
    fn collapse_preserves_barcode((n, lower) in input(), max_dim in 0usize..=2) {
        let dims = if n >= 2 { max_dim.min(n - 2) } else { 0 };
        let base = rips_lower_f64(n, &lower, &RipsOptions::new().max_dim(dims)).unwrap();
        for (threads, parallel) in [(1usize, false), (2, false), (2, true), (3, true)] {
            let opts = RipsOptions::new().max_dim(dims).collapse(true).parallel_collapse(parallel).threads(threads);
            let got = rips_lower_f64(n, &lower, &opts).unwrap();
            prop_assert_eq!(sorted(&got, dims), sorted(&base, dims));
        }
    }
}

/// Edge streams against eager coboundaries where columns need long reductions: 120 vertices,
/// tied (5 levels) and untied distances, moduli 2 and 3, one and two threads.
#[test]
fn edge_streams_match_eager_on_larger_inputs() {
    use rand::{RngExt, SeedableRng};
    let n = 120;
    for (levels, p) in [(5u32, 2u32), (5, 3), (0, 2), (0, 3)] {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(u64::from(levels + p));
        let lower: Vec<f64> = (0..n * (n - 1) / 2)
            .map(|_| {
                if levels == 0 {
                    rng.random_range(0.0..1.0)
                } else {
                    f64::from(rng.random_range(0..levels))
                }
            })
            .collect();
        for threads in [1usize, 2] {
            let o = RipsOptions::new().max_dim(1).modulus(p).threads(threads);
            let streamed = rips_lower_f64(n, &lower, &o).unwrap();
            let eager = rips_lower_f64(n, &lower, &o.clone().edge_streams(false)).unwrap();
            assert_eq!(streamed, eager, "levels {levels} p {p} threads {threads}");
            assert!(!streamed.intervals(1).is_empty());
        }
    }
}

#[test]
fn larger_random_inputs_thread_invariant() {
    // Enough columns for several parallel blocks (adaptive block size starts at 64).
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    for &(n, modulus) in &[(60usize, 2u32), (45, 3)] {
        let lower: Vec<f64> = (0..n * (n - 1) / 2)
            .map(|_| f64::from(rng.random_range(0u8..6)))
            .collect();
        let o = RipsOptions::new()
            .max_dim(2)
            .modulus(modulus)
            .cocycles(true);
        let base = rips_lower_f64(n, &lower, &o).unwrap();
        for threads in [2usize, 3] {
            let got = rips_lower_f64(n, &lower, &o.clone().threads(threads)).unwrap();
            assert_eq!(got, base, "n {n} threads {threads}");
        }
        for threads in [1usize, 2] {
            let lo = o
                .clone()
                .threads(threads)
                .dense_storage(DenseStorage::Lower);
            assert_eq!(
                rips_lower_f64(n, &lower, &lo).unwrap(),
                base,
                "n {n} lower storage"
            );
        }
        // The concurrent reduction (no cocycles), with more workers than cores so that
        // columns are taken over and resumed: the same intervals in the same order.
        for threads in [2usize, 4, 8] {
            let c = o.clone().cocycles(false).threads(threads);
            let got = rips_lower_f64(n, &lower, &c).unwrap();
            for d in 0..=2 {
                assert_eq!(
                    got.intervals(d),
                    base.intervals(d),
                    "n {n} threads {threads} dim {d}"
                );
            }
        }
    }
}

/// Coboundary of a cochain (Z/p), restricted to simplices of diameter <= thr: map simplex ->
/// coefficient.
fn coboundary(
    n: usize,
    lower: &[f64],
    thr: f64,
    cochain: &[(Vec<usize>, u32)],
    p: u64,
) -> std::collections::BTreeMap<Vec<usize>, u64> {
    let mut out = std::collections::BTreeMap::new();
    for (verts, c) in cochain {
        for x in 0..n {
            if verts.contains(&x) {
                continue;
            }
            let mut t = verts.clone();
            t.push(x);
            t.sort_unstable();
            let mut diam = 0.0f64;
            for a in 0..t.len() {
                for b in 0..a {
                    diam = diam.max(dist(lower, t[a], t[b]));
                }
            }
            if diam > thr {
                continue;
            }
            // [t : verts] = (-1)^position of x in t.
            let pos = t.iter().position(|&v| v == x).unwrap_or(0);
            let sign = if pos % 2 == 0 { 1 } else { p - 1 };
            let e = out.entry(t).or_insert(0u64);
            *e = (*e + sign * u64::from(*c)) % p;
        }
    }
    out.retain(|_, c| *c != 0);
    out
}

fn diameter(lower: &[f64], t: &[usize]) -> f64 {
    let mut d = 0.0f64;
    for a in 0..t.len() {
        for b in 0..a {
            d = d.max(dist(lower, t[a], t[b]));
        }
    }
    d
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 150, .. ProptestConfig::default() })]

    /// Each representative is a cocycle up to its death: its coboundary only contains simplices
    /// of diameter >= death (and is zero for essential classes).
    #[test]
    fn cocycles_are_cocycles((n, lower) in input(), max_dim in 1usize..=2, p_idx in 0usize..2) {
        prop_assume!(n >= 3);
        let p = [2u32, 3][p_idx];
        let dims = max_dim.min(n - 2);
        let bars = rips_lower_f64(n, &lower, &RipsOptions::new().max_dim(dims).modulus(p).cocycles(true)).unwrap();
        let thr = bars.threshold();
        for dim in 1..=dims {
            let cocycles = bars.cocycles(dim).unwrap();
            prop_assert_eq!(cocycles.len(), bars.intervals(dim).len());
            for (iv, cc) in bars.intervals(dim).iter().zip(cocycles) {
                let chain: Vec<(Vec<usize>, u32)> =
                    cc.entries.iter().map(|e| (e.vertices.clone(), e.coefficient)).collect();
                // The birth simplex has the birth diameter.
                prop_assert_eq!(diameter(&lower, &chain[0].0), iv.birth);
                let cob = coboundary(n, &lower, thr, &chain, u64::from(p));
                for t in cob.keys() {
                    prop_assert!(diameter(&lower, t) >= iv.death, "coboundary entry {:?} below death {}", t, iv.death);
                }
            }
        }
    }
}

fn input_wide() -> impl Strategy<Value = (usize, Vec<f64>)> {
    (3usize..=13).prop_flat_map(|n| {
        (Just(n), prop::collection::vec(0u16..40, n * (n - 1) / 2))
            .prop_map(|(n, v)| (n, v.into_iter().map(|x| f64::from(x) / 4.0).collect()))
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, .. ProptestConfig::default() })]

    /// The edge collapse preserves the barcode (dense, thresholded dense and sparse paths), on
    /// inputs with both ties and mostly distinct values.
    #[test]
    fn collapse_matches_brute_force((n, lower) in input_wide(), max_dim in 1usize..=2, t in 0u16..40) {
        let dims = max_dim.min(n - 2);
        let thr = enclosing(n, &lower);
        let want = brute_force(n, &lower, dims, thr, 2);
        let got = rips_lower_f64(n, &lower, &RipsOptions::new().max_dim(dims).collapse(true)).unwrap();
        prop_assert_eq!(&sorted(&got, dims), &want);
        let tt = f64::from(t) / 4.0;
        let want_t = brute_force(n, &lower, dims, tt, 2);
        let got_t = rips_lower_f64(n, &lower, &RipsOptions::new().max_dim(dims).threshold(tt).collapse(true)).unwrap();
        prop_assert_eq!(&sorted(&got_t, dims), &want_t);
        let mut edges = Vec::new();
        for i in 1..n {
            for j in 0..i {
                edges.push((i, j, dist(&lower, i, j)));
            }
        }
        let sp = rips_sparse(n, &edges, &RipsOptions::new().max_dim(dims).threshold(tt).collapse(true).threads(2)).unwrap();
        prop_assert_eq!(&sorted(&sp, dims), &want_t);
    }
}

/// Regression: wrong dimension-1 deaths on tied trajectory matrices (which the small inputs above
/// did not show) when the zero-apparent edges dropped from the columns in the dimension-0 pass
/// were also missing from the reduction's bit matrix. Fixed in 83d2999 (the commit that drops
/// those edges, before it was committed): the bit matrix must still hold them.
#[test]
fn apparent_edges_dropped_keep_bit_matrix_complete() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
    for &(n, levels) in &[(36usize, 3u8), (40, 8), (44, 30)] {
        // Few distinct lengths (ties) and a chain of zero-length edges, as in trajectory matrices.
        let mut lower: Vec<f64> = (0..n * (n - 1) / 2)
            .map(|_| f64::from(rng.random_range(1..=levels)))
            .collect();
        for i in 1..n {
            if i % 4 != 0 {
                lower[i * (i - 1) / 2 + i - 1] = 0.0;
            }
        }
        let thr = enclosing(n, &lower);
        let want = brute_force(n, &lower, 1, thr, 2);
        for storage in [DenseStorage::Auto, DenseStorage::Lower] {
            for threads in [1usize, 2] {
                let o = RipsOptions::new()
                    .max_dim(1)
                    .threads(threads)
                    .dense_storage(storage);
                let got = rips_lower_f64(n, &lower, &o).unwrap();
                assert_eq!(sorted(&got, 1), want, "n {n} {storage:?} threads {threads}");
            }
        }
    }
}

/// Columns of dimension 2 that are facets of zero-apparent pairs are left out during assembly;
/// checked against the brute force on tied inputs large enough to have many of them.
#[test]
fn apparent_columns_dropped_in_dimension_two() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    for &(n, levels, p) in &[(20usize, 3u8, 2u32), (22, 6, 3), (24, 40, 2)] {
        let lower: Vec<f64> = (0..n * (n - 1) / 2)
            .map(|_| f64::from(rng.random_range(0..=levels)))
            .collect();
        let thr = enclosing(n, &lower);
        let want = brute_force(n, &lower, 2, thr, u64::from(p));
        for threads in [1usize, 2] {
            let o = RipsOptions::new().max_dim(2).modulus(p).threads(threads);
            let got = rips_lower_f64(n, &lower, &o).unwrap();
            assert_eq!(sorted(&got, 2), want, "n {n} threads {threads}");
        }
    }
}
