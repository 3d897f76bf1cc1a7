//! Joining the starts and ends of trajectories that share them.

use crate::error::{End, TrajDistanceError};
use crate::trajectories::Polylines;

/// Whether to join (set to distance 0) the first segments of trajectories that share their start point, and
/// likewise the last segments of trajectories that share their end point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JoinMode {
    /// Join each pair of trajectories whose end points (start or end) are within the tolerance; leave the others.
    #[default]
    Auto,
    /// Join all pairs, and return [`TrajDistanceError::EndsNotShared`] if some pair's points are farther apart
    /// than the tolerance (joining distinct points makes nonsense clusters).
    Yes,
    /// Never join.
    No,
}

/// Resolved join rule for one end.
#[derive(Debug, Clone, Copy)]
pub(crate) enum JoinRule {
    Never,
    Always,
    /// Joined iff the squared distance is `<= tol2`.
    Within {
        tol2: f64,
    },
}

/// Both ends' rules plus the points they test.
#[derive(Debug, Clone)]
pub(crate) struct Joins {
    pub start: JoinRule,
    pub end: JoinRule,
    starts: Vec<f64>,
    ends: Vec<f64>,
    m: usize,
}

impl Joins {
    /// Resolves the modes against the data. `rel_tolerance` is relative to [`Polylines::scale`].
    pub fn new(
        p: &Polylines,
        start: JoinMode,
        end: JoinMode,
        rel_tolerance: f64,
    ) -> Result<Self, TrajDistanceError> {
        if !(rel_tolerance.is_finite() && rel_tolerance >= 0.0) {
            return Err(TrajDistanceError::InvalidOption {
                name: "join_rel_tolerance",
                reason: format!("{rel_tolerance}; must be finite and >= 0"),
            });
        }
        let n = p.n_polylines();
        let m = p.n_dims();
        let tol = rel_tolerance * p.scale();
        let starts: Vec<f64> = (0..n).flat_map(|i| p.start(i).iter().copied()).collect();
        let ends: Vec<f64> = (0..n).flat_map(|i| p.end(i).iter().copied()).collect();
        let resolve =
            |mode: JoinMode, pts: &[f64], which: End| -> Result<JoinRule, TrajDistanceError> {
                Ok(match mode {
                    JoinMode::No => JoinRule::Never,
                    JoinMode::Auto => JoinRule::Within { tol2: tol * tol },
                    JoinMode::Yes => {
                        for i in 1..n {
                            for j in 0..i {
                                let d2 = dist2(&pts[i * m..(i + 1) * m], &pts[j * m..(j + 1) * m]);
                                if d2 > tol * tol {
                                    return Err(TrajDistanceError::EndsNotShared {
                                        end: which,
                                        i,
                                        j,
                                        distance: d2.sqrt(),
                                        tolerance: tol,
                                    });
                                }
                            }
                        }
                        JoinRule::Always
                    }
                })
            };
        Ok(Self {
            start: resolve(start, &starts, End::Start)?,
            end: resolve(end, &ends, End::End)?,
            starts,
            ends,
            m,
        })
    }

    #[inline]
    fn test(&self, rule: JoinRule, pts: &[f64], i: usize, j: usize) -> bool {
        match rule {
            JoinRule::Never => false,
            JoinRule::Always => true,
            JoinRule::Within { tol2 } => {
                let m = self.m;
                dist2(&pts[i * m..(i + 1) * m], &pts[j * m..(j + 1) * m]) <= tol2
            }
        }
    }

    /// Whether the first segments of trajectories `i` and `j` are joined.
    #[inline]
    pub fn starts_joined(&self, i: usize, j: usize) -> bool {
        self.test(self.start, &self.starts, i, j)
    }

    /// Whether the last segments of trajectories `i` and `j` are joined.
    #[inline]
    pub fn ends_joined(&self, i: usize, j: usize) -> bool {
        self.test(self.end, &self.ends, i, j)
    }
}

#[inline]
fn dist2(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| (a - b) * (a - b)).sum()
}

/// How many unordered trajectory pairs get their starts and their ends joined under the given modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct JoinCounts {
    /// Pairs whose first segments are joined.
    pub start_pairs: usize,
    /// Pairs whose last segments are joined.
    pub end_pairs: usize,
    /// All unordered pairs, `N (N - 1) / 2`.
    pub total_pairs: usize,
}

/// Counts the joined pairs (O(N^2 M)); useful to report, e.g. "starts not joined: they differ".
///
/// ```
/// use traj_distance::{count_joined_pairs, JoinMode, Polylines};
/// // Three 1-D polylines: two share their start, all share their end.
/// let p = Polylines::new(vec![0.0, 5.0, 0.0, 5.0, 1.0, 5.0], &[2, 2, 2], 1).unwrap();
/// let c = count_joined_pairs(&p, JoinMode::Auto, JoinMode::Auto, 1e-9).unwrap();
/// assert_eq!((c.start_pairs, c.end_pairs, c.total_pairs), (1, 3, 3));
/// ```
pub fn count_joined_pairs(
    p: &Polylines,
    starts: JoinMode,
    ends: JoinMode,
    rel_tolerance: f64,
) -> Result<JoinCounts, TrajDistanceError> {
    let joins = Joins::new(p, starts, ends, rel_tolerance)?;
    let n = p.n_polylines();
    let mut c = JoinCounts {
        start_pairs: 0,
        end_pairs: 0,
        total_pairs: n * (n - 1) / 2,
    };
    for i in 1..n {
        for j in 0..i {
            c.start_pairs += usize::from(joins.starts_joined(i, j));
            c.end_pairs += usize::from(joins.ends_joined(i, j));
        }
    }
    Ok(c)
}
