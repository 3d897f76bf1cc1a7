//! The segment distance matrix of all segments of all trajectories, post-processed for time series.

use rayon::prelude::*;

use crate::condensed::{CondensedMatrix, Element, condensed_index, condensed_len, split_rows};
use crate::distance_options::DistanceOptions;
use crate::error::TrajDistanceError;
use crate::join::Joins;
use crate::pool::local_pool;
use crate::segment_set::{SegmentStore, with_segment_store};
use crate::trajectories::Polylines;

/// Bytes the condensed matrix of `n_items` rows needs with elements of type `F`.
///
/// ```
/// use traj_distance::matrix_bytes;
/// // 8454 trajectories x 24 segments as f32: about 76.7 GiB, far too much.
/// assert_eq!(matrix_bytes::<f32>(8454 * 24), 4 * (202_896u128 * 202_895 / 2));
/// ```
pub fn matrix_bytes<F: Element>(n_items: usize) -> u128 {
    condensed_len(n_items) * F::BYTES as u128
}

pub(crate) fn check_memory<F: Element>(
    n_items: usize,
    max_bytes: u64,
) -> Result<usize, TrajDistanceError> {
    let bytes = matrix_bytes::<F>(n_items);
    if bytes > u128::from(max_bytes) || usize::try_from(condensed_len(n_items)).is_err() {
        return Err(TrajDistanceError::MatrixTooLarge {
            n_items,
            bytes,
            max_bytes,
        });
    }
    // Fits in usize (checked above).
    Ok(condensed_len(n_items) as usize)
}

/// The `n_seg x n_seg` distance matrix of all segments of all polylines, in condensed lower-triangular storage
/// (Ripser's lower-distance order, see [`CondensedMatrix`]), post-processed for time series:
///
/// - consecutive segments of one trajectory are at distance 0;
/// - the first segments of two trajectories are at 0 when their starts are joined, and the last segments when
///   their ends are joined (see [`DistanceOptions::join_starts`], [`crate::JoinMode`]).
///
/// Segments are numbered trajectory-major ([`Polylines::segment_offsets`]). Each entry is the closest distance of
/// the two segments ([`crate::segment_distance`]), computed in `f64` and stored as `F`: use `f32` (half the
/// memory; what Ripser computes in anyway) or `f64`. The memory is estimated first and the call refused above
/// [`DistanceOptions::max_bytes`]. Parallel over rows on a local pool; the result is bitwise independent of the
/// thread count.
///
/// ```
/// use traj_distance::{segment_distance_matrix, DistanceOptions, Polylines};
/// // Two 2-D polylines of 3 knots sharing start and end: (0,0)-(1,1)-(2,0) and (0,0)-(1,-1)-(2,0).
/// let p = Polylines::new(vec![0., 0., 1., 1., 2., 0., 0., 0., 1., -1., 2., 0.], &[3, 3], 2).unwrap();
/// let m = segment_distance_matrix::<f32>(&p, &DistanceOptions::default()).unwrap();
/// assert_eq!(m.n(), 4);
/// assert_eq!(m.get(0, 1), 0.0); // consecutive
/// assert_eq!(m.get(0, 2), 0.0); // joined starts
/// assert_eq!(m.get(1, 3), 0.0); // joined ends
/// assert!((m.get(0, 3) - 2f32.sqrt()).abs() < 1e-6);
/// ```
pub fn segment_distance_matrix<F: Element>(
    p: &Polylines,
    opts: &DistanceOptions,
) -> Result<CondensedMatrix<F>, TrajDistanceError> {
    let n_seg = p.total_segments();
    let len = check_memory::<F>(n_seg, opts.max_bytes)?;
    let joins = Joins::new(p, opts.join_starts, opts.join_ends, opts.join_rel_tolerance)?;
    let pool = local_pool(opts.n_threads)?;
    let mut data = vec![F::default(); len];
    with_segment_store!(p, |store| pool
        .install(|| fill_rows(&store, &mut data, n_seg)));
    post_process(p, &joins, &mut data);
    // Length checked by construction.
    CondensedMatrix::from_vec(n_seg, data).ok_or(TrajDistanceError::InvalidOption {
        name: "internal",
        reason: "condensed length mismatch".into(),
    })
}

fn fill_rows<F: Element, S: SegmentStore>(store: &S, data: &mut [F], n: usize) {
    let rows = split_rows(data, n);
    rows.into_par_iter().enumerate().for_each(|(i, row)| {
        for (j, v) in row.iter_mut().enumerate() {
            *v = F::from_f64(store.d2(i, j).sqrt());
        }
    });
}

fn post_process<F: Element>(p: &Polylines, joins: &Joins, data: &mut [F]) {
    let offsets = p.segment_offsets();
    let n = p.n_polylines();
    let zero = F::default();
    for i in 0..n {
        for g in offsets[i] + 1..offsets[i + 1] {
            data[condensed_index(g, g - 1)] = zero;
        }
    }
    for i in 1..n {
        for j in 0..i {
            if joins.starts_joined(i, j) {
                data[condensed_index(offsets[i], offsets[j])] = zero;
            }
            if joins.ends_joined(i, j) {
                data[condensed_index(offsets[i + 1] - 1, offsets[j + 1] - 1)] = zero;
            }
        }
    }
}
