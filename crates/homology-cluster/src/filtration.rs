//! The subset used for the persistent homology: every `s`-th trajectory and every `k`-th knot.
//!
//! For large datasets the paper computes the persistence diagram on a subsample while the labels use all
//! trajectories; this module selects that subsample from preprocessed polylines.

use traj_distance::Polylines;

use crate::error::HomologyClusterError;

/// Keeps polylines `0, s, 2s, ...` and, of each, knots `0, k, 2k, ...` plus always the last knot.
///
/// Errors if a stride is 0 or fewer than two polylines remain.
///
/// ```
/// use homology_cluster::filtration_subset;
/// use traj_distance::Polylines;
/// let p = Polylines::new((0..30).map(f64::from).collect(), &[5, 5, 5, 5, 5, 5], 1).unwrap();
/// let s = filtration_subset(&p, 2, 3).unwrap();
/// assert_eq!(s.n_polylines(), 3); // polylines 0, 2, 4
/// assert_eq!(s.knots(1), &[10.0, 13.0, 14.0]); // knots 0, 3 and the last
/// ```
pub fn filtration_subset(
    p: &Polylines,
    trajectory_stride: usize,
    knot_stride: usize,
) -> Result<Polylines, HomologyClusterError> {
    if trajectory_stride == 0 || knot_stride == 0 {
        return Err(HomologyClusterError::InvalidOption {
            name: "filtration stride",
            reason: "strides must be >= 1".into(),
        });
    }
    let n = p.n_polylines();
    let selected: Vec<usize> = (0..n).step_by(trajectory_stride).collect();
    if selected.len() < 2 {
        return Err(HomologyClusterError::InvalidOption {
            name: "filtration trajectory stride",
            reason: format!(
                "stride {trajectory_stride} leaves {} of {n} trajectories; at least 2 are needed",
                selected.len()
            ),
        });
    }
    let mut coords = Vec::new();
    let mut counts = Vec::with_capacity(selected.len());
    for &i in &selected {
        let t = p.n_knots(i);
        let mut idx: Vec<usize> = (0..t).step_by(knot_stride).collect();
        if idx.last() != Some(&(t - 1)) {
            idx.push(t - 1);
        }
        for &k in &idx {
            coords.extend_from_slice(p.knot(i, k));
        }
        counts.push(idx.len());
    }
    Ok(Polylines::new(coords, &counts, p.n_dims())?)
}
