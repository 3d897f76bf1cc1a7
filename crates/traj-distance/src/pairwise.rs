//! Pairwise trajectory distance: the symmetric Hausdorff distance between the segment sets of two trajectories.
//!
//! For trajectories `i` and `j` with segments `S_i`, `S_j` and the post-processed segment distance `d`:
//!
//! `D_ij = max( max_{s in S_i} min_{s' in S_j} d(s, s'), max_{s' in S_j} min_{s in S_i} d(s, s') )`,
//!
//! where joined starts (ends) put the first (last) segments of `i` and `j` at distance 0. This is the paper's
//! "maximum of the minimum distances across trajectory segments".
//!
//! It is computed per pair on the fly (the full segment matrix is never formed) and exactly: the pruning below
//! only skips work whose result cannot change the maximum.
//! - Working on squared distances and taking one square root at the end (the square root is monotone, so this
//!   equals the maximum of minima of the square roots bitwise).
//! - Upper bounds: the distance from segment `k` of `i` to the segment of `j` at the same relative time is an
//!   upper bound on its minimum; the segment with the largest bound is visited first, and a segment whose bound
//!   is `<=` the running maximum is skipped.
//! - Early exit (Taha & Hanbury 2015): the scan for a minimum stops as soon as a distance `<=` the running maximum
//!   is found; the scan starts at the same relative time and moves outwards, where the nearest segment usually is.
//! - Box bounds: a segment of `j` whose bounding box is farther (with a safe rounding margin) than the current
//!   minimum is not evaluated.
//! - The running maximum carries over from the first direction to the second.

use rayon::prelude::*;

use crate::condensed::{CondensedMatrix, split_rows};
use crate::distance_options::DistanceOptions;
use crate::error::TrajDistanceError;
use crate::join::Joins;
use crate::pool::local_pool;
use crate::segment_matrix::check_memory;
use crate::segment_set::{LB_REL, SegmentStore, with_segment_store};
use crate::trajectories::Polylines;

/// Computes the `N x N` pairwise trajectory distance matrix (see the module docs) in condensed storage, `f64`.
///
/// Parallel over rows on a local pool of [`DistanceOptions::n_threads`]; deterministic and bitwise independent of
/// the thread count. Refused above [`DistanceOptions::max_bytes`] (8 bytes per entry, `N (N - 1) / 2` entries).
///
/// ```
/// use traj_distance::{pairwise_trajectory_distances, DistanceOptions, Polylines};
/// // Three 2-D polylines from (0,0) to (2,0): over y = 1, over y = 0.9, and under y = -1.
/// let p = Polylines::new(
///     vec![
///         0., 0., 0.5, 1.0, 1.5, 1.0, 2., 0., //
///         0., 0., 0.5, 0.9, 1.5, 0.9, 2., 0., //
///         0., 0., 0.5, -1.0, 1.5, -1.0, 2., 0.,
///     ],
///     &[4, 4, 4],
///     2,
/// )
/// .unwrap();
/// let d = pairwise_trajectory_distances(&p, &DistanceOptions::default()).unwrap();
/// assert!((d.get(0, 1) - 0.1).abs() < 1e-12);
/// assert!((d.get(0, 2) - 1.25f64.sqrt()).abs() < 1e-12);
/// ```
pub fn pairwise_trajectory_distances(
    p: &Polylines,
    opts: &DistanceOptions,
) -> Result<CondensedMatrix<f64>, TrajDistanceError> {
    let n = p.n_polylines();
    let len = check_memory::<f64>(n, opts.max_bytes)?;
    let joins = Joins::new(p, opts.join_starts, opts.join_ends, opts.join_rel_tolerance)?;
    let pool = local_pool(opts.n_threads)?;
    let offsets = p.segment_offsets();
    let max_seg = (0..n).map(|i| p.n_segments(i)).max().unwrap_or(1);
    let mut data = vec![0.0; len];
    with_segment_store!(p, |store| pool.install(|| {
        let rows = split_rows(&mut data, n);
        rows.into_par_iter().enumerate().for_each_init(
            || Scratch::new(max_seg),
            |scratch, (i, row)| {
                for (j, v) in row.iter_mut().enumerate() {
                    let pair = Pair {
                        i: offsets[i]..offsets[i + 1],
                        j: offsets[j]..offsets[j + 1],
                        starts_joined: joins.starts_joined(i, j),
                        ends_joined: joins.ends_joined(i, j),
                    };
                    *v = pair_distance2(&store, &pair, scratch).sqrt();
                }
            },
        );
    }));
    CondensedMatrix::from_vec(n, data).ok_or(TrajDistanceError::InvalidOption {
        name: "internal",
        reason: "condensed length mismatch".into(),
    })
}

/// One pair: global segment ranges of `i` (the larger trajectory index) and `j`, and their joins.
pub(crate) struct Pair {
    pub i: std::ops::Range<usize>,
    pub j: std::ops::Range<usize>,
    pub starts_joined: bool,
    pub ends_joined: bool,
}

/// Per-thread workspace (allocated once per rayon job, not per pair).
pub(crate) struct Scratch {
    ub_i: Vec<f64>,
    ub_j: Vec<f64>,
}

impl Scratch {
    pub fn new(max_seg: usize) -> Self {
        Self {
            ub_i: vec![0.0; max_seg],
            ub_j: vec![0.0; max_seg],
        }
    }
}

/// Index in `0..nb` at the same relative time as `k` in `0..na` (rounded).
#[inline(always)]
fn map_index(k: usize, na: usize, nb: usize) -> usize {
    if na <= 1 {
        0
    } else {
        (k * (nb - 1) + (na - 1) / 2) / (na - 1)
    }
}

/// Squared pairwise distance of one pair.
pub(crate) fn pair_distance2<S: SegmentStore>(
    store: &S,
    pair: &Pair,
    scratch: &mut Scratch,
) -> f64 {
    let (oi, ni) = (pair.i.start, pair.i.len());
    let (oj, nj) = (pair.j.start, pair.j.len());
    // Distances are always evaluated as store.d2(segment of i, segment of j): i has the larger global indices.
    let skip =
        |k: usize, n: usize| (k == 0 && pair.starts_joined) || (k + 1 == n && pair.ends_joined);
    let ub_i = &mut scratch.ub_i[..ni];
    for (k, u) in ub_i.iter_mut().enumerate() {
        *u = if skip(k, ni) {
            0.0
        } else {
            store.d2(oi + k, oj + map_index(k, ni, nj))
        };
    }
    let ub_j = &mut scratch.ub_j[..nj];
    if ni == nj {
        ub_j.copy_from_slice(ub_i);
    } else {
        for (k, u) in ub_j.iter_mut().enumerate() {
            *u = if skip(k, nj) {
                0.0
            } else {
                store.d2(oi + map_index(k, nj, ni), oj + k)
            };
        }
    }
    let mut cmax = 0.0;
    cmax = directed::<S, false>(store, oi, ni, oj, nj, ub_i, cmax);
    directed::<S, true>(store, oj, nj, oi, ni, ub_j, cmax)
}

/// `max(cmax, max_{a} min_{b} d2(a, b))` over segments `a` of A (`oa..oa+na`) against B, given upper bounds
/// `ub[k] >= min_b d2(a_k, b)` (0 for joined segments, whose minimum is 0). With `SWAP`, A is trajectory `j` and
/// distances are evaluated as `d2(b, a)` to keep the orientation convention.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn directed<S: SegmentStore, const SWAP: bool>(
    store: &S,
    oa: usize,
    na: usize,
    ob: usize,
    nb: usize,
    ub: &[f64],
    mut cmax: f64,
) -> f64 {
    // Visit the segment with the largest upper bound first (it most likely holds the maximum), then the others
    // in time order, skipping those whose bound cannot raise the running maximum.
    let first = ub
        .iter()
        .enumerate()
        .fold((0usize, f64::NEG_INFINITY), |best, (k, &u)| {
            if u > best.1 { (k, u) } else { best }
        })
        .0;
    // Orientation convention: the segment of trajectory i first.
    let d2 = |a: usize, b: usize| {
        if SWAP {
            store.d2(ob + b, oa + a)
        } else {
            store.d2(oa + a, ob + b)
        }
    };
    let lb2 = |a: usize, b: usize| store.lb2(oa + a, ob + b);
    let slack = store.lb_slack();
    for k in std::iter::once(first).chain((0..na).filter(|&k| k != first)) {
        let mut cmin = ub[k];
        if cmin <= cmax {
            continue;
        }
        let mut skip_above = cmin * (1.0 + LB_REL) + slack;
        let mk = map_index(k, na, nb);
        // Scan outwards from mk (mk itself gave the bound), skipping segments whose box is too far to lower the
        // minimum, and stopping once the minimum cannot raise the maximum.
        let reach = mk.max(nb - 1 - mk);
        let mut visit = |b: usize, cmin: &mut f64| -> bool {
            if lb2(k, b) > skip_above {
                return false;
            }
            let d = d2(k, b);
            if d < *cmin {
                *cmin = d;
                if d <= cmax {
                    return true;
                }
                skip_above = d * (1.0 + LB_REL) + slack;
            }
            false
        };
        for delta in 1..=reach {
            if delta <= mk && visit(mk - delta, &mut cmin) {
                break;
            }
            if mk + delta < nb && visit(mk + delta, &mut cmin) {
                break;
            }
        }
        if cmin > cmax {
            cmax = cmin;
        }
    }
    cmax
}
