//! Runs the full computation on tiny structured inputs (n <= 12 points, dimension <= 2) through
//! every library entry point with fuzzed options. Checks: no panic, and the documented
//! invariants: the result does not depend on the thread count, and the edge collapse leaves the
//! barcode (as a multiset of intervals per dimension) unchanged.
//!
//! Layout: byte 0: n (1..=12); byte 1: dimension (0..=2), collapse, cocycles, entry point;
//! byte 2: modulus; byte 3: threshold; byte 4: memory cap; then one byte per distance (small
//! integers for many ties; a few byte values map to 0.5, NaN, infinity and -1, which must be
//! refused or, for infinity in the `f32` matrix, handled).
#![no_main]

use libfuzzer_sys::fuzz_target;
use ripser_rs::{
    Barcodes, DenseStorage, RipsOptions, RipserError, rips_full, rips_lower_f32, rips_lower_f64,
    rips_point_cloud, rips_sparse, rips_sparse_f32,
};

const MODULI: [u32; 6] = [2, 3, 5, 65521, 4, 0];
const THRESHOLDS: [Option<f64>; 6] = [
    None,
    Some(0.0),
    Some(1.0),
    Some(2.5),
    Some(f64::INFINITY),
    Some(-1.0),
];
const CAPS: [u64; 3] = [u64::MAX, 1 << 30, 64];
const MAX_N: usize = 12;

fn value(b: u8) -> f64 {
    match b {
        250 => f64::NAN,
        251 => f64::INFINITY,
        252 => -1.0,
        253 => 0.5,
        _ => f64::from(b % 6),
    }
}

fn sorted(bars: &Barcodes) -> Vec<Vec<(u64, u64)>> {
    (0..=bars.max_dim())
        .map(|d| {
            let mut v: Vec<(u64, u64)> = bars
                .intervals(d)
                .iter()
                .map(|iv| (iv.birth.to_bits(), iv.death.to_bits()))
                .collect();
            v.sort_unstable();
            v
        })
        .collect()
}

fn check(run: impl Fn(&RipsOptions) -> Result<Barcodes, RipserError>, opts: &RipsOptions) {
    let one = run(&opts.clone().threads(1));
    let three = run(&opts.clone().threads(3));
    assert_eq!(one, three, "result depends on the thread count");
    // The lower-triangle storage runs the same reduction (its smaller matrix may fit a cap that
    // the full rows do not).
    let lower = run(&opts.clone().threads(1).dense_storage(DenseStorage::Lower));
    match (&one, &lower) {
        (Ok(a), Ok(b)) => assert_eq!(a, b, "the dense storage changed the result"),
        (Err(_), Err(_)) => {}
        (Err(RipserError::MemoryCap { .. } | RipserError::ReductionMemoryCap { .. }), Ok(_)) => {}
        (a, b) => panic!("dense storage changed success: {a:?} vs {b:?}"),
    }
    let collapsed = run(&opts.clone().collapse(true));
    let parallel = run(&opts.clone().collapse(true).parallel_collapse(true).threads(3));
    assert_eq!(collapsed, parallel, "the parallel collapse changed the result");
    match (&one, &collapsed) {
        (Ok(a), Ok(b)) => assert_eq!(sorted(a), sorted(b), "edge collapse changed the barcode"),
        (Err(_), Err(_)) => {}
        // The memory estimate may differ with the collapse; anything else is a bug.
        (Err(RipserError::MemoryCap { .. }), Ok(_))
        | (Ok(_), Err(RipserError::MemoryCap { .. })) => {}
        (a, b) => panic!("collapse changed success: {a:?} vs {b:?}"),
    }
}

fuzz_target!(|data: &[u8]| {
    if data.len() < 5 {
        return;
    }
    let n = 1 + data[0] as usize % MAX_N;
    let flags = data[1];
    let mut opts = RipsOptions::new()
        .max_dim(flags as usize % 3)
        .modulus(MODULI[data[2] as usize % MODULI.len()])
        .memory_cap_bytes(CAPS[data[4] as usize % CAPS.len()])
        .cocycles(flags & 0x08 != 0);
    if let Some(t) = THRESHOLDS[data[3] as usize % THRESHOLDS.len()] {
        opts = opts.threshold(t);
    }
    let vals: Vec<f64> = data[5..].iter().map(|&b| value(b)).collect();
    let m = n * (n - 1) / 2;
    match (flags >> 4) % 5 {
        0 => {
            let lower: Vec<f64> = vals.iter().copied().take(m).collect();
            check(|o| rips_lower_f64(n, &lower, o), &opts);
        }
        1 => {
            let lower: Vec<f32> = vals.iter().take(m).map(|&v| v as f32).collect();
            check(|o| rips_lower_f32(n, &lower, o), &opts);
        }
        2 => {
            // Full matrix from the lower triangle (symmetric unless a byte says otherwise).
            let mut full = vec![0.0; n * n];
            let mut k = 0;
            for i in 0..n {
                for j in 0..i {
                    let v = vals.get(k).copied().unwrap_or(1.0);
                    full[i * n + j] = v;
                    full[j * n + i] = if flags & 0x04 != 0 && k == 0 {
                        v + 1.0
                    } else {
                        v
                    };
                    k += 1;
                }
            }
            check(|o| rips_full(n, &full, o), &opts);
        }
        3 => {
            let dim = 1 + (flags as usize >> 2) % 3;
            let coords: Vec<f64> = vals.iter().copied().take(n * dim).collect();
            check(|o| rips_point_cloud(n, dim, &coords, o), &opts);
        }
        _ => {
            // Edges (i, j, d) from byte triples; vertex indices may be out of range.
            let edges: Vec<(usize, usize, f64)> = data[5..]
                .chunks_exact(3)
                .take(40)
                .map(|c| {
                    (
                        c[0] as usize % (n + 1),
                        c[1] as usize % (n + 1),
                        value(c[2]),
                    )
                })
                .collect();
            check(|o| rips_sparse(n, &edges, o), &opts);
            let edges32: Vec<(usize, usize, f32)> =
                edges.iter().map(|&(i, j, d)| (i, j, d as f32)).collect();
            check(|o| rips_sparse_f32(n, &edges32, o), &opts);
        }
    }
});
