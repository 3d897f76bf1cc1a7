//! The clustering pipeline: preprocess, segment matrix of a subsample, persistent homology, half-life rule,
//! pairwise trajectory distances of all trajectories, single linkage.

use std::time::Instant;

use serde::{Deserialize, Serialize};
use traj_distance::{
    DistanceOptions, JoinMode, Polylines, Preprocess, Trajectories, count_joined_pairs,
    pairwise_trajectory_distances, segment_distance_matrix,
};

use crate::error::HomologyClusterError;
use crate::filtration::filtration_subset;
use crate::half_life::{HalfLifeOptions, HalfLifeResult, half_life};
use crate::single_linkage::single_linkage;

/// Options of [`cluster_trajectories`]. Defaults follow the paper.
///
/// The preprocessing and the distance options are `traj-distance`'s own ([`Preprocess`],
/// [`DistanceOptions`]); this type adds what the clustering itself decides: the filtration subset, the
/// half-life rule, the persistent homology's settings, and an absolute join tolerance. It serialises
/// (JSON, bincode), so a result can record the options that produced it.
///
/// ```
/// use homology_cluster::ClusterOptions;
/// use traj_distance::Preprocess;
/// let opts = ClusterOptions {
///     preprocess: Preprocess::new().dims(vec![0, 1, 2]),
///     filtration_knot_stride: 2,
///     ..ClusterOptions::default()
/// }
/// .threads(2);
/// let json = serde_json::to_string(&opts).unwrap();
/// assert_eq!(serde_json::from_str::<ClusterOptions>(&json).unwrap(), opts);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ClusterOptions {
    /// Dimension selection, weights, resampling, knot stride and simplification, applied to every trajectory
    /// (default: none).
    pub preprocess: Preprocess,
    /// Joins of shared starts and ends, threads of the local pools (results do not depend on them) and the
    /// memory cap for each distance matrix (defaults: `Auto` joins within 1e-9 of the bounding-box diagonal,
    /// 1 thread, 4 GiB).
    pub distance: DistanceOptions,
    /// Absolute join tolerance, in the preprocessed (selected and weighted) space: two start (end) points are
    /// shared when they are at most this far apart. Overrides `distance.join_rel_tolerance`; use it when ends
    /// are only approximately equal (e.g. solutions accepted at a terminal-cost threshold). Default `None`.
    pub join_tolerance: Option<f64>,
    /// Persistent homology on every `s`-th trajectory only (default 1: all).
    pub filtration_trajectory_stride: usize,
    /// ... and on every `k`-th knot of those (after the preprocessing's knot stride; default 1).
    pub filtration_knot_stride: usize,
    /// Half-life rule parameters (paper: 0.8 and 0.1).
    pub half_life: HalfLifeOptions,
    /// Highest homology dimension (default 1; H1 is what the rule uses).
    pub max_dim: usize,
    /// Filtration threshold (default: Ripser's enclosing radius).
    pub threshold: Option<f64>,
    /// Cap on the persistent homology's peak memory in bytes, counting the segment matrix that the pipeline
    /// holds meanwhile (the engine gets the rest; default: ripser-rs's own cap, 16 GiB, for the engine alone).
    pub persistence_memory_cap_bytes: Option<u64>,
    /// Edge collapse before the persistent homology (ripser-rs `collapse`; same barcode, often much faster on
    /// trajectory data with many zero distances). Default `true`.
    pub collapse: bool,
}

impl Default for ClusterOptions {
    fn default() -> Self {
        Self {
            preprocess: Preprocess::new(),
            distance: DistanceOptions::default(),
            join_tolerance: None,
            filtration_trajectory_stride: 1,
            filtration_knot_stride: 1,
            half_life: HalfLifeOptions::default(),
            max_dim: 1,
            threshold: None,
            persistence_memory_cap_bytes: None,
            collapse: true,
        }
    }
}

impl ClusterOptions {
    /// The same options with `n` threads in the local pools (results do not depend on it).
    pub fn threads(mut self, n: usize) -> Self {
        self.distance.n_threads = n;
        self
    }

    /// Threads of the local pools.
    pub fn n_threads(&self) -> usize {
        self.distance.n_threads
    }

    /// The distance options for a set of preprocessed trajectories: [`ClusterOptions::distance`] with
    /// the absolute [`ClusterOptions::join_tolerance`], when given, turned into the relative tolerance
    /// that gives it on this set (the relative one is scaled by the set's bounding-box diagonal).
    pub fn distance_options_for(&self, p: &Polylines) -> DistanceOptions {
        let join_rel_tolerance = match self.join_tolerance {
            Some(abs) if p.scale() > 0.0 => abs / p.scale(),
            Some(_) => 0.0,
            None => self.distance.join_rel_tolerance,
        };
        DistanceOptions {
            join_rel_tolerance,
            ..self.distance
        }
    }

    /// Checks the options that do not depend on the data (the preprocessing's are checked when it runs
    /// on the trajectories) into [`ValidClusterOptions`]. [`cluster_trajectories`] checks its options so.
    ///
    /// # Errors
    /// [`HomologyClusterError::InvalidOption`] naming the option.
    pub fn check(&self) -> Result<ValidClusterOptions, HomologyClusterError> {
        let bad = |name: &'static str, reason: String| {
            Err(HomologyClusterError::InvalidOption { name, reason })
        };
        if self.max_dim < 1 {
            return bad(
                "max_dim",
                "must be >= 1 (the half-life rule uses H1)".into(),
            );
        }
        if let Some(tol) = self.join_tolerance
            && !(tol.is_finite() && tol >= 0.0)
        {
            return bad("join_tolerance", format!("{tol}; must be finite and >= 0"));
        }
        if self.distance.n_threads == 0 {
            return bad("n_threads", "must be >= 1".into());
        }
        let rel = self.distance.join_rel_tolerance;
        if !(rel.is_finite() && rel >= 0.0) {
            return bad(
                "join_rel_tolerance",
                format!("{rel}; must be finite and >= 0"),
            );
        }
        // The preprocessing's data-independent parts (the rest is checked when it runs).
        if self.preprocess.stride() == 0 {
            return bad("knot_stride", "must be >= 1".into());
        }
        if let Some(w) = self.preprocess.dim_weights()
            && let Some(v) = w.iter().find(|v| !(v.is_finite() && **v >= 0.0))
        {
            return bad("weights", format!("weight {v}; must be finite and >= 0"));
        }
        if let Some(t) = self.preprocess.simplify_tolerance()
            && !(t.is_finite() && t >= 0.0)
        {
            return bad(
                "simplify",
                format!("tolerance {t}; must be finite and >= 0"),
            );
        }
        let ratio = self.half_life.cutoff_ratio;
        if !(0.0..=1.0).contains(&ratio) {
            return bad(
                "cutoff_ratio",
                format!(
                    "{ratio}; must be in [0, 1] (a fraction of the previous accepted lifetime)"
                ),
            );
        }
        let min_lifetime = self.half_life.min_lifetime;
        if !(min_lifetime.is_finite() && min_lifetime >= 0.0) {
            return bad(
                "min_lifetime",
                format!("{min_lifetime}; must be finite and >= 0"),
            );
        }
        if self.filtration_trajectory_stride == 0 {
            return bad("filtration_trajectory_stride", "must be >= 1".into());
        }
        if self.filtration_knot_stride == 0 {
            return bad("filtration_knot_stride", "must be >= 1".into());
        }
        if let Some(th) = self.threshold
            && !(th.is_finite() && th >= 0.0)
        {
            return bad("threshold", format!("{th}; must be finite and >= 0"));
        }
        Ok(ValidClusterOptions(self.clone()))
    }
}

/// [`ClusterOptions`] that passed [`ClusterOptions::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidClusterOptions(ClusterOptions);

impl std::ops::Deref for ValidClusterOptions {
    type Target = ClusterOptions;
    fn deref(&self) -> &ClusterOptions {
        &self.0
    }
}

/// Seconds spent in each step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Timings {
    /// Preprocessing and the filtration subset.
    pub preprocess_s: f64,
    /// Segment distance matrix of the subset.
    pub segment_matrix_s: f64,
    /// Persistent homology.
    pub persistence_s: f64,
    /// Pairwise trajectory distances of all trajectories.
    pub pairwise_s: f64,
    /// Single linkage.
    pub linkage_s: f64,
    /// Everything.
    pub total_s: f64,
}

/// What [`cluster_trajectories`] found. Serialises to JSON (`clusters.json`); note that `serde_json` writes the
/// infinite death of an essential bar as `null`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClusterReport {
    /// Number of clusters (H1 bars accepted by the half-life rule + 1, capped to the number of trajectories).
    pub num_clusters: usize,
    /// Cluster label of every trajectory, numbered by first appearance.
    pub labels: Vec<usize>,
    /// H1 bars `(birth, death)` of the filtration subset.
    pub h1: Vec<(f64, f64)>,
    /// H0 bars `(birth, death)`.
    pub h0: Vec<(f64, f64)>,
    /// Smallest filtration value at which all accepted H1 bars are alive and all rejected ones dead.
    pub separating_distance: Option<f64>,
    /// The half-life rule's details (accepted bars, lifetimes, cut line).
    pub half_life: HalfLifeResult,
    /// Segments (points) in the persistent homology computation.
    pub n_segments: usize,
    /// Trajectories in the persistent homology computation.
    pub n_filtration_trajectories: usize,
    /// Trajectories labelled.
    pub n_trajectories: usize,
    /// Length of the shortest MST edge cut by single linkage (`None` for one cluster).
    pub linkage_cut_distance: Option<f64>,
    /// Trajectory pairs (of the filtration subset) whose starts / ends were joined.
    pub joined_start_pairs: usize,
    /// See `joined_start_pairs`.
    pub joined_end_pairs: usize,
    /// Seconds per step.
    pub timings: Timings,
    /// Things the caller may want to show the user.
    pub warnings: Vec<String>,
}

/// Runs the whole clustering on `t`: the number of clusters from persistent H1 of the (subsampled) segment
/// matrix, labels for all trajectories by single linkage on the pairwise trajectory distance.
///
/// ```
/// use homology_cluster::{cluster_trajectories, ClusterOptions};
/// use traj_distance::Trajectories;
/// // 8 paths from (-1, 0) to (1, 0) in the plane, 4 above and 4 below the origin.
/// let mut data = Vec::new();
/// for i in 0..8 {
///     let side = if i % 2 == 0 { 1.0 } else { -1.0 };
///     let h = side * (0.8 + 0.02 * (i / 2) as f64);
///     for k in 0..9 {
///         let x = -1.0 + 0.25 * k as f64;
///         data.extend([x, h * (1.0 - x * x)]);
///     }
/// }
/// let t = Trajectories::new(&data, 8, 9, 2).unwrap();
/// let r = cluster_trajectories(&t, &ClusterOptions::default()).unwrap();
/// assert_eq!(r.num_clusters, 2);
/// assert_eq!(r.labels, vec![0, 1, 0, 1, 0, 1, 0, 1]);
/// ```
pub fn cluster_trajectories(
    t: &Trajectories<'_>,
    opts: &ClusterOptions,
) -> Result<ClusterReport, HomologyClusterError> {
    cluster_trajectories_observed(t, opts, &mut NoClusterObserver)
}

/// The steps of [`cluster_trajectories`], announced to the observer of [`cluster_trajectories_observed`] as
/// each one starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Step {
    /// Preprocessing, the filtration subset and the join counts.
    Preprocess,
    /// The segment distance matrix of the filtration subset (`n_segments` rows).
    SegmentMatrix {
        /// Segments in the matrix.
        n_segments: usize,
    },
    /// Persistent homology of that matrix.
    Persistence {
        /// Points of the filtration.
        n_segments: usize,
    },
    /// Pairwise trajectory distances of all trajectories.
    Pairwise {
        /// Trajectories.
        n_trajectories: usize,
    },
    /// Single-linkage labels.
    Linkage,
}

impl std::fmt::Display for Step {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Step::Preprocess => write!(f, "preprocessing"),
            Step::SegmentMatrix { n_segments } => {
                write!(f, "segment distance matrix ({n_segments} segments)")
            }
            Step::Persistence { n_segments } => {
                write!(f, "persistent homology ({n_segments} points)")
            }
            Step::Pairwise { n_trajectories } => {
                write!(
                    f,
                    "pairwise trajectory distances ({n_trajectories} trajectories)"
                )
            }
            Step::Linkage => write!(f, "single linkage"),
        }
    }
}

/// Receives a clustering's progress, in the shape of the project's other observers (the solver's
/// `ocp_core::Observer`, training's `moe::TrainObserver`): `observe_init` with the number of trajectories,
/// `observe` as each [`Step`] starts, `observe_final` with the report. A closure `FnMut(Step)` is an observer
/// of the steps.
pub trait ClusterObserver {
    /// Called once before the work.
    fn observe_init(&mut self, n_trajectories: usize) {
        let _ = n_trajectories;
    }
    /// Called as each step starts.
    fn observe(&mut self, step: Step);
    /// Called once with the result.
    fn observe_final(&mut self, report: &ClusterReport) {
        let _ = report;
    }
}

impl<F: FnMut(Step)> ClusterObserver for F {
    fn observe(&mut self, step: Step) {
        self(step);
    }
}

/// Observes nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoClusterObserver;

impl ClusterObserver for NoClusterObserver {
    fn observe(&mut self, _step: Step) {}
}

/// As [`cluster_trajectories`], telling `observer` as each [`Step`] starts (for progress displays).
pub fn cluster_trajectories_observed(
    t: &Trajectories<'_>,
    opts: &ClusterOptions,
    observer: &mut dyn ClusterObserver,
) -> Result<ClusterReport, HomologyClusterError> {
    let start = Instant::now();
    let mut timings = Timings::default();
    let mut warnings = Vec::new();
    let valid = opts.check()?;
    let opts: &ClusterOptions = &valid;
    observer.observe_init(t.n_trajectories());
    observer.observe(Step::Preprocess);

    // Preprocessing.
    let pre = &opts.preprocess;
    let all: Polylines = pre.apply(t)?;
    let subset = filtration_subset(
        &all,
        opts.filtration_trajectory_stride,
        opts.filtration_knot_stride,
    )?;
    let rel_for = |p: &Polylines| opts.distance_options_for(p).join_rel_tolerance;
    let dist_opts_for = |p: &Polylines| opts.distance_options_for(p);
    let (join_starts, join_ends) = (opts.distance.join_starts, opts.distance.join_ends);
    let joins = count_joined_pairs(&subset, join_starts, join_ends, rel_for(&subset))?;
    if join_starts == JoinMode::Auto
        && joins.start_pairs > 0
        && joins.start_pairs < joins.total_pairs
    {
        warnings.push(format!(
            "starts joined for only {} of {} trajectory pairs (some start points differ)",
            joins.start_pairs, joins.total_pairs
        ));
    }
    if join_ends == JoinMode::Auto && joins.end_pairs > 0 && joins.end_pairs < joins.total_pairs {
        warnings.push(format!(
            "ends joined for only {} of {} trajectory pairs (some end points differ)",
            joins.end_pairs, joins.total_pairs
        ));
    }
    timings.preprocess_s = start.elapsed().as_secs_f64();

    // Segment matrix of the subset and its persistent homology.
    let t0 = Instant::now();
    observer.observe(Step::SegmentMatrix {
        n_segments: subset.total_segments(),
    });
    let seg = segment_distance_matrix::<f32>(&subset, &dist_opts_for(&subset))?;
    timings.segment_matrix_s = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    // Edge collapse (Boissonnat-Pritam, on by default) keeps the barcode and makes trajectory matrices, whose
    // zero-length cliques defeat Ripser's apparent pairs, an order of magnitude cheaper.
    observer.observe(Step::Persistence {
        n_segments: seg.n(),
    });
    let mut rips = ripser_rs::RipsOptions::new()
        .max_dim(opts.max_dim)
        .threads(opts.distance.n_threads)
        .collapse(opts.collapse);
    if let Some(cap) = opts.persistence_memory_cap_bytes {
        let held = std::mem::size_of_val(seg.as_slice()) as u64;
        rips = rips.memory_cap_bytes(cap.saturating_sub(held));
    }
    if let Some(th) = opts.threshold {
        rips = rips.threshold(th);
    }
    let bars = ripser_rs::rips_lower_f32(seg.n(), seg.as_slice(), &rips)?;
    let to_pairs = |dim: usize| -> Vec<(f64, f64)> {
        bars.intervals(dim)
            .iter()
            .map(|i| (i.birth, i.death))
            .collect()
    };
    let h0 = to_pairs(0);
    let h1 = to_pairs(1);
    let n_segments = seg.n();
    drop(seg);
    timings.persistence_s = t0.elapsed().as_secs_f64();

    let hl = half_life(&h1, &opts.half_life);
    if hl.n_essential > 0 {
        warnings.push(format!(
            "{} essential H1 bar(s) (alive at the threshold) counted with infinite lifetime",
            hl.n_essential
        ));
    }
    let h0_components = h0.iter().filter(|b| b.1 == f64::INFINITY).count();
    if h0_components > 1 {
        warnings.push(format!(
            "{h0_components} connected components in H0 at the threshold (expected 1 with joined ends)"
        ));
    }

    // Labels for all trajectories.
    let t0 = Instant::now();
    observer.observe(Step::Pairwise {
        n_trajectories: all.n_polylines(),
    });
    let pairwise = pairwise_trajectory_distances(&all, &dist_opts_for(&all))?;
    timings.pairwise_s = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    observer.observe(Step::Linkage);
    let sl = single_linkage(&pairwise, hl.num_clusters)?;
    timings.linkage_s = t0.elapsed().as_secs_f64();
    warnings.extend(sl.warnings.iter().cloned());
    timings.total_s = start.elapsed().as_secs_f64();

    let report = ClusterReport {
        num_clusters: sl.num_clusters,
        labels: sl.labels,
        h1,
        h0,
        separating_distance: hl.separating_distance,
        half_life: hl,
        n_segments,
        n_filtration_trajectories: subset.n_polylines(),
        n_trajectories: all.n_polylines(),
        linkage_cut_distance: sl.cut_distance,
        joined_start_pairs: joins.start_pairs,
        joined_end_pairs: joins.end_pairs,
        timings,
        warnings,
    };
    observer.observe_final(&report);
    Ok(report)
}

/// Memory the matrices of [`cluster_trajectories`] will need, estimated from the sizes alone (before any
/// work): simplification can only lower it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct MemoryEstimate {
    /// Segments in the persistent homology (upper bound when simplifying).
    pub n_segments: u64,
    /// Bytes of the condensed `f32` segment matrix.
    pub segment_matrix_bytes: u64,
    /// Bytes of the condensed `f64` pairwise trajectory matrix.
    pub pairwise_bytes: u64,
    /// Bytes of the preprocessed trajectories (two copies: all and the filtration subset).
    pub trajectories_bytes: u64,
    /// The sum.
    pub total_bytes: u64,
}

/// Estimates the memory for `n_trajectories x n_knots x n_dims` input under `opts` (saturating arithmetic).
///
/// ```
/// use homology_cluster::{memory_estimate, ClusterOptions};
/// let e = memory_estimate(100, 50, 5, &ClusterOptions::default());
/// assert_eq!(e.n_segments, 4900);
/// assert_eq!(e.segment_matrix_bytes, 4900 * 4899 / 2 * 4);
/// assert_eq!(e.pairwise_bytes, 100 * 99 / 2 * 8);
/// ```
pub fn memory_estimate(
    n_trajectories: usize,
    n_knots: usize,
    n_dims: usize,
    opts: &ClusterOptions,
) -> MemoryEstimate {
    let strided = |t: u64, k: usize| -> u64 {
        let k = k.max(1) as u64;
        if t < 2 { t } else { (t - 1).div_ceil(k) + 1 }
    };
    let t = opts.preprocess.resample_knots().unwrap_or(n_knots) as u64;
    let t = strided(t, opts.preprocess.stride());
    let tf = strided(t, opts.filtration_knot_stride);
    let n = n_trajectories as u64;
    let nf = n.div_ceil(opts.filtration_trajectory_stride.max(1) as u64);
    let n_segments = nf.saturating_mul(tf.saturating_sub(1));
    let condensed = |k: u64| k.saturating_mul(k.saturating_sub(1)) / 2;
    let segment_matrix_bytes = condensed(n_segments).saturating_mul(4);
    let pairwise_bytes = condensed(n).saturating_mul(8);
    let m = opts
        .preprocess
        .selected_dims()
        .map_or(n_dims, <[usize]>::len) as u64;
    let trajectories_bytes = n
        .saturating_mul(t)
        .saturating_add(nf.saturating_mul(tf))
        .saturating_mul(m)
        .saturating_mul(8);
    MemoryEstimate {
        n_segments,
        segment_matrix_bytes,
        pairwise_bytes,
        trajectories_bytes,
        total_bytes: segment_matrix_bytes
            .saturating_add(pairwise_bytes)
            .saturating_add(trajectories_bytes),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_refusal_names_its_option() {
        let ok = ClusterOptions::default();
        assert_eq!(*ok.check().unwrap(), ok);
        type Edit = fn(&mut ClusterOptions);
        let cases: [(&str, Edit); 11] = [
            ("max_dim", |o| o.max_dim = 0),
            ("join_tolerance", |o| o.join_tolerance = Some(f64::NAN)),
            ("n_threads", |o| o.distance.n_threads = 0),
            ("cutoff_ratio", |o| o.half_life.cutoff_ratio = -1.0),
            ("cutoff_ratio", |o| o.half_life.cutoff_ratio = 2.0),
            ("cutoff_ratio", |o| o.half_life.cutoff_ratio = f64::NAN),
            ("min_lifetime", |o| o.half_life.min_lifetime = f64::INFINITY),
            ("filtration_trajectory_stride", |o| {
                o.filtration_trajectory_stride = 0;
            }),
            ("filtration_knot_stride", |o| o.filtration_knot_stride = 0),
            ("threshold", |o| o.threshold = Some(-0.5)),
            ("join_tolerance", |o| o.join_tolerance = Some(-1.0)),
        ];
        for (name, edit) in cases {
            let mut o = ok.clone();
            edit(&mut o);
            match o.check() {
                Err(HomologyClusterError::InvalidOption { name: got, .. }) => assert_eq!(got, name),
                other => panic!("{name}: {other:?}"),
            }
        }
    }

    #[test]
    fn options_round_trip_through_json_and_fill_defaults() {
        let o = ClusterOptions {
            preprocess: Preprocess::new().dims(vec![0, 2]).weights(vec![1.0, 0.2]),
            join_tolerance: Some(0.2),
            ..ClusterOptions::default()
        }
        .threads(3);
        let text = serde_json::to_string(&o).unwrap();
        assert_eq!(serde_json::from_str::<ClusterOptions>(&text).unwrap(), o);
        let partial: ClusterOptions = serde_json::from_str(r#"{"max_dim": 2}"#).unwrap();
        assert_eq!(partial.max_dim, 2);
        assert_eq!(partial.filtration_knot_stride, 1);
        assert!(serde_json::from_str::<ClusterOptions>(r#"{"max_dimension": 2}"#).is_err());
    }
}
