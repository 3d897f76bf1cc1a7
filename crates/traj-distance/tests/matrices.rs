//! Segment matrix post-processing invariants, pairwise distance vs brute force, and thread-count independence.

use proptest::prelude::*;
use traj_distance::{
    CondensedMatrix, DistanceOptions, JoinMode, Polylines, TrajDistanceError, matrix_bytes,
    pairwise_trajectory_distances, segment_distance, segment_distance_matrix,
};

/// Random ragged polylines: `n` polylines of 2..7 knots in `m` dims (random walks), optionally sharing the first
/// polyline's start and/or end.
fn polylines() -> impl Strategy<Value = Polylines> {
    (2usize..6, 1usize..=7, any::<bool>(), any::<bool>()).prop_flat_map(
        |(n, m, share_start, share_end)| {
            (
                prop::collection::vec(2usize..7, n),
                prop::collection::vec(-1.0..1.0f64, n * 7 * m),
                Just((m, share_start, share_end)),
            )
                .prop_map(|(counts, steps, (m, share_start, share_end))| {
                    let mut coords = Vec::new();
                    let mut it = steps.into_iter();
                    let mut first_start = Vec::new();
                    let mut first_end = Vec::new();
                    for (i, &c) in counts.iter().enumerate() {
                        let mut x: Vec<f64> =
                            (0..m).map(|_| 3.0 * it.next().unwrap_or(0.0)).collect();
                        let mut knots = Vec::new();
                        for _ in 0..c {
                            knots.extend_from_slice(&x);
                            for v in x.iter_mut() {
                                *v += it.next().unwrap_or(0.0);
                            }
                        }
                        if i == 0 {
                            first_start = knots[..m].to_vec();
                            first_end = knots[knots.len() - m..].to_vec();
                        } else {
                            if share_start {
                                knots[..m].copy_from_slice(&first_start);
                            }
                            if share_end {
                                let l = knots.len();
                                knots[l - m..].copy_from_slice(&first_end);
                            }
                        }
                        coords.extend(knots);
                    }
                    Polylines::new(coords, &counts, m).expect("valid random polylines")
                })
        },
    )
}

fn seg(p: &Polylines, i: usize, k: usize) -> (&[f64], &[f64]) {
    (p.knot(i, k), p.knot(i, k + 1))
}

/// Trajectory and local segment index of each global segment.
fn owners(p: &Polylines) -> Vec<(usize, usize)> {
    (0..p.n_polylines())
        .flat_map(|i| (0..p.n_segments(i)).map(move |k| (i, k)))
        .collect()
}

fn shares(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
        <= tol
}

/// Brute force: the Hausdorff distance from the full post-processed f64 segment matrix.
fn brute_pairwise(p: &Polylines, m: &CondensedMatrix<f64>) -> Vec<f64> {
    let off = p.segment_offsets();
    let n = p.n_polylines();
    let mut out = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            if i == j {
                continue;
            }
            let directed = |a: usize, b: usize| {
                (off[a]..off[a + 1])
                    .map(|s| {
                        (off[b]..off[b + 1])
                            .map(|t| m.get(s, t))
                            .fold(f64::INFINITY, f64::min)
                    })
                    .fold(0.0, f64::max)
            };
            out[i * n + j] = directed(i, j).max(directed(j, i));
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn segment_matrix_post_processing(p in polylines(), start_mode in 0u8..3, end_mode in 0u8..3) {
        let mode = |x: u8| [JoinMode::Auto, JoinMode::No, JoinMode::Yes][x as usize];
        let opts = DistanceOptions { join_starts: mode(start_mode), join_ends: mode(end_mode), ..Default::default() };
        let tol = 1e-9 * p.scale();
        let n = p.n_polylines();
        let all_share = |end: bool| (1..n).all(|i| (0..i).all(|j| {
            if end { shares(p.end(i), p.end(j), tol) } else { shares(p.start(i), p.start(j), tol) }
        }));
        let res = segment_distance_matrix::<f64>(&p, &opts);
        let yes_fails = (opts.join_starts == JoinMode::Yes && !all_share(false))
            || (opts.join_ends == JoinMode::Yes && !all_share(true));
        if yes_fails {
            let is_not_shared = matches!(res, Err(TrajDistanceError::EndsNotShared { .. }));
            prop_assert!(is_not_shared);
            return Ok(());
        }
        let m = res.expect("matrix");
        let own = owners(&p);
        prop_assert_eq!(m.n(), own.len());
        for g in 1..own.len() {
            for h in 0..g {
                let (ti, ki) = own[g];
                let (tj, kj) = own[h];
                let (p0, p1) = seg(&p, ti, ki);
                let (q0, q1) = seg(&p, tj, kj);
                let raw = segment_distance(p0, p1, q0, q1);
                let consecutive = ti == tj && ki == kj + 1;
                let joined_start = ti != tj && ki == 0 && kj == 0 && match opts.join_starts {
                    JoinMode::No => false,
                    JoinMode::Yes => true,
                    JoinMode::Auto => shares(p.start(ti), p.start(tj), tol),
                };
                let joined_end = ti != tj && ki + 1 == p.n_segments(ti) && kj + 1 == p.n_segments(tj)
                    && match opts.join_ends {
                        JoinMode::No => false,
                        JoinMode::Yes => true,
                        JoinMode::Auto => shares(p.end(ti), p.end(tj), tol),
                    };
                let expected = if consecutive || joined_start || joined_end { 0.0 } else { raw };
                prop_assert_eq!(m.get(g, h).to_bits(), expected.to_bits(), "entry ({}, {})", g, h);
                prop_assert_eq!(m.get(h, g), m.get(g, h));
            }
        }
        // f32 storage is the f64 matrix rounded.
        let m32 = segment_distance_matrix::<f32>(&p, &opts).expect("f32 matrix");
        for (a, b) in m32.as_slice().iter().zip(m.as_slice()) {
            prop_assert_eq!(*a, *b as f32);
        }
    }

    #[test]
    fn pairwise_matches_brute_force(p in polylines(), no_joins in any::<bool>()) {
        let mut opts = DistanceOptions::default();
        if no_joins {
            opts.join_starts = JoinMode::No;
            opts.join_ends = JoinMode::No;
        }
        let seg = segment_distance_matrix::<f64>(&p, &opts).expect("segment matrix");
        let brute = brute_pairwise(&p, &seg);
        let n = p.n_polylines();
        for threads in [1, 2, 3] {
            opts.n_threads = threads;
            let d = pairwise_trajectory_distances(&p, &opts).expect("pairwise");
            for i in 0..n {
                for j in 0..n {
                    prop_assert_eq!(d.get(i, j).to_bits(), brute[i * n + j].to_bits(), "({}, {}) threads {}", i, j, threads);
                }
            }
        }
    }
}

/// A larger deterministic case: parallel results equal the sequential ones bitwise.
#[test]
fn parallel_equals_sequential_bitwise() {
    let n = 60;
    let t = 12;
    let m = 3;
    let mut coords = Vec::with_capacity(n * t * m);
    for i in 0..n {
        for k in 0..t {
            let u = k as f64 / (t - 1) as f64;
            let phase = (i as f64 * 0.37).sin();
            coords.extend([
                u,
                (3.0 * u + phase).sin() * (1.0 - u) * u,
                ((i % 3) as f64) * u * (1.0 - u),
            ]);
        }
    }
    let p = Polylines::new(coords, &vec![t; n], m).expect("valid");
    let seq = DistanceOptions::default();
    let par = DistanceOptions {
        n_threads: 2,
        ..DistanceOptions::default()
    };
    let a = segment_distance_matrix::<f32>(&p, &seq).expect("seq");
    let b = segment_distance_matrix::<f32>(&p, &par).expect("par");
    assert!(
        a.as_slice()
            .iter()
            .zip(b.as_slice())
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );
    let a = pairwise_trajectory_distances(&p, &seq).expect("seq");
    let b = pairwise_trajectory_distances(&p, &par).expect("par");
    assert!(
        a.as_slice()
            .iter()
            .zip(b.as_slice())
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );
    // The pairwise distances of this family are not all zero (the test is not vacuous).
    assert!(a.as_slice().iter().any(|&x| x > 0.01));
}

#[test]
fn memory_cap_refuses_with_numbers() {
    let p = Polylines::new(vec![0.0, 1.0, 0.0, 2.0, 5.0, 6.0], &[3, 3], 1).expect("valid");
    let opts = DistanceOptions {
        max_bytes: 10,
        ..DistanceOptions::default()
    };
    match segment_distance_matrix::<f32>(&p, &opts) {
        Err(TrajDistanceError::MatrixTooLarge {
            n_items,
            bytes,
            max_bytes,
        }) => {
            assert_eq!(n_items, 4);
            assert_eq!(bytes, 24);
            assert_eq!(max_bytes, 10);
        }
        other => panic!("expected MatrixTooLarge, got {other:?}"),
    }
    assert_eq!(matrix_bytes::<f64>(4), 48);
    assert!(segment_distance_matrix::<f32>(&p, &DistanceOptions::default()).is_ok());
}

#[test]
fn distinct_starts_are_not_joined_in_auto() {
    // Start points differ by 1e-3 of the scale: Auto leaves them, Yes refuses, No leaves them.
    let p =
        Polylines::new(vec![0.0, 0.0, 1.0, 0.0, 0.001, 0.0, 1.0, 0.0], &[2, 2], 2).expect("valid");
    let auto = segment_distance_matrix::<f64>(&p, &DistanceOptions::default()).expect("auto");
    // Single-segment polylines: the shared end joins them.
    assert_eq!(auto.get(1, 0), 0.0);
    let no = DistanceOptions {
        join_ends: JoinMode::No,
        ..DistanceOptions::default()
    };
    // The two segments overlap: raw distance 0 anyway. Use separated ones instead.
    let q = Polylines::new(
        vec![0.0, 0.0, 1.0, 0.0, 2.0, 0.0, 0.001, 1.0, 1.0, 1.0, 2.0, 0.0],
        &[3, 3],
        2,
    )
    .expect("valid");
    let m = segment_distance_matrix::<f64>(&q, &no).expect("no");
    assert!(
        (m.get(2, 0) - 1.0).abs() < 1e-12,
        "first segments not joined: {}",
        m.get(2, 0)
    );
    let yes = DistanceOptions {
        join_starts: JoinMode::Yes,
        ..DistanceOptions::default()
    };
    assert!(matches!(
        segment_distance_matrix::<f64>(&q, &yes),
        Err(TrajDistanceError::EndsNotShared { i: 1, j: 0, .. })
    ));
}
