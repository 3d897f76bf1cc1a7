//! Clustering a dataset by persistent homology: the family's features, `homology-cluster`'s pipeline, and a
//! [`Clustering`] that the dataset then carries.

use std::path::Path;

use homology_cluster::{
    ClusterObserver, ClusterOptions, ClusterReport, NoClusterObserver,
    cluster_trajectories_observed,
};
use serde::{Deserialize, Serialize};
use traj_distance::Trajectories;

use crate::{Dataset, Features, MomError, ProblemFamily, Registry};

/// The topological classes of a dataset's solutions and what produced them.
///
/// Stored in the dataset file ([`Dataset::clustering`]); written as the core of `clusters.json`. Two
/// clusterings are equal when everything but the run's report is (a clustering read back from a file equals
/// the one that was written).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Clustering {
    /// Number of classes (accepted H1 bars + 1, capped to the number of solutions).
    pub num_clusters: usize,
    /// The class of every solution, numbered by first appearance.
    pub labels: Vec<usize>,
    /// The H1 bars `(birth, death)` of the filtration subset.
    pub h1: Vec<(f64, f64)>,
    /// The H1 lifetimes, longest first.
    pub h1_lifetimes: Vec<f64>,
    /// A filtration value separating the accepted bars from the rest, when there is one.
    pub separating_distance: Option<f64>,
    /// The space the trajectories were clustered in.
    pub features: String,
    /// The options that produced it.
    pub options: ClusterOptions,
    /// The full report of the run that made it (H0, timings, warnings); not stored in files.
    #[serde(skip)]
    pub report: Option<ClusterReport>,
}

impl PartialEq for Clustering {
    fn eq(&self, other: &Self) -> bool {
        self.num_clusters == other.num_clusters
            && self.labels == other.labels
            && self.h1 == other.h1
            && self.h1_lifetimes == other.h1_lifetimes
            && self.separating_distance == other.separating_distance
            && self.features == other.features
            && self.options == other.options
    }
}

impl Clustering {
    /// Solutions per class.
    pub fn sizes(&self) -> Vec<usize> {
        let mut sizes = vec![0; self.num_clusters];
        for &l in &self.labels {
            if let Some(s) = sizes.get_mut(l) {
                *s += 1;
            }
        }
        sizes
    }

    /// Checks one label per solution and labels in `0..num_clusters`, each used; no NaN among the bars,
    /// lifetimes and separating distance (infinite deaths are essential bars); options that pass their own
    /// check.
    ///
    /// # Errors
    /// [`MomError::LabelCount`] or [`MomError::BadLabels`]; [`MomError::Cluster`] for invalid options.
    pub fn check(&self, n_solutions: usize) -> Result<(), MomError> {
        check_labels(&self.labels, n_solutions)?;
        let values = self
            .h1
            .iter()
            .flat_map(|&(b, d)| [b, d])
            .chain(self.h1_lifetimes.iter().copied())
            .chain(self.separating_distance);
        if values.into_iter().any(f64::is_nan) {
            return Err(MomError::BadLabels {
                message: "the clustering's bars, lifetimes or separating distance contain NaN"
                    .into(),
            });
        }
        self.options.check()?;
        let k = self.labels.iter().max().map_or(0, |m| m + 1);
        if k != self.num_clusters {
            return Err(MomError::BadLabels {
                message: format!(
                    "labels use {k} classes but the clustering says {}",
                    self.num_clusters
                ),
            });
        }
        Ok(())
    }

    fn from_report(report: ClusterReport, features: String, options: ClusterOptions) -> Self {
        let mut lifetimes: Vec<f64> = report.h1.iter().map(|(b, d)| d - b).collect();
        lifetimes.sort_by(|a, b| b.total_cmp(a));
        Self {
            num_clusters: report.num_clusters,
            labels: report.labels.clone(),
            h1: report.h1.clone(),
            h1_lifetimes: lifetimes,
            separating_distance: report.separating_distance,
            features,
            options,
            report: Some(report),
        }
    }
}

/// Checks that `labels` has one entry per solution and covers `0..k` without gaps (every class used).
///
/// # Errors
/// [`MomError::LabelCount`] or [`MomError::BadLabels`].
pub fn check_labels(labels: &[usize], n_solutions: usize) -> Result<(), MomError> {
    if labels.len() != n_solutions {
        return Err(MomError::LabelCount {
            labels: labels.len(),
            solutions: n_solutions,
        });
    }
    let k = labels.iter().max().map_or(0, |m| m.saturating_add(1));
    if k > n_solutions {
        return Err(MomError::BadLabels {
            message: format!("label {} for {n_solutions} solutions", k - 1),
        });
    }
    let mut used = vec![false; k];
    for &l in labels {
        used[l] = true;
    }
    if let Some(c) = used.iter().position(|u| !u) {
        return Err(MomError::BadLabels {
            message: format!("class {c} is empty (labels must cover 0..{k} without gaps)"),
        });
    }
    Ok(())
}

/// Which space a dataset is clustered in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FeatureSpace {
    /// The family's features ([`ProblemFamily::features`]: SO(2) form for the cart-pole).
    #[default]
    Family,
    /// The states as they are.
    States,
}

/// The trajectories of `dataset` in `space`.
///
/// # Errors
/// The family's feature errors.
pub fn features_of(
    family: &dyn ProblemFamily,
    dataset: &Dataset,
    space: FeatureSpace,
) -> Result<Features, MomError> {
    match space {
        FeatureSpace::Family => family.features(&dataset.states, dataset.knots()),
        FeatureSpace::States => Ok(Features {
            data: dataset.states.clone(),
            n_dims: dataset.nx,
            description: format!("{} states", dataset.family),
        }),
    }
}

/// Clusters trajectories given as features (`n x knots x n_dims`) with `options`, telling `observer`.
///
/// # Errors
/// [`MomError::Cluster`] from the pipeline; [`MomError::ShapeMismatch`] for features of the wrong size.
pub fn cluster_features(
    features: &Features,
    n_trajectories: usize,
    knots: usize,
    options: &ClusterOptions,
    observer: &mut dyn ClusterObserver,
) -> Result<Clustering, MomError> {
    let t = Trajectories::new(&features.data, n_trajectories, knots, features.n_dims)?;
    let report = cluster_trajectories_observed(&t, options, observer)?;
    Ok(Clustering::from_report(
        report,
        features.description.clone(),
        options.clone(),
    ))
}

/// Clusters `dataset` with `family`'s features in `space` and `options`.
///
/// # Errors
/// As [`cluster_features`].
pub fn cluster_family(
    family: &dyn ProblemFamily,
    dataset: &Dataset,
    space: FeatureSpace,
    options: &ClusterOptions,
    observer: &mut dyn ClusterObserver,
) -> Result<Clustering, MomError> {
    if dataset.len() < 2 {
        return Err(MomError::TooFewSolutions {
            what: "clustering",
            needed: 2,
            got: dataset.len(),
        });
    }
    let features = features_of(family, dataset, space)?;
    cluster_features(&features, dataset.len(), dataset.knots(), options, observer)
}

/// Clusters `dataset` in its family's feature space (the family looked up in [`Registry::builtin`] with the
/// settings the dataset recorded) with `options`; [`ProblemFamily::cluster_options`] gives the family's
/// defaults.
///
/// ```
/// use memory_of_motion::{cluster, families::CartpoleFamily, generate, GenerationParams, NoProgress,
///     ProblemFamily};
/// let family = CartpoleFamily::zero_start();
/// let params = GenerationParams { n_starts: 12, seed: 0, ..GenerationParams::default() };
/// let ds = generate(&family, &params, &NoProgress)?;
/// let c = cluster(&ds, &family.cluster_options(ds.len()))?;
/// assert_eq!(c.labels.len(), ds.len());
/// let ds = ds.with_clustering(c)?;
/// assert!(ds.labels().is_some());
/// # Ok::<(), memory_of_motion::MomError>(())
/// ```
///
/// # Errors
/// [`MomError::UnknownFamily`]; the errors of [`cluster_family`].
pub fn cluster(dataset: &Dataset, options: &ClusterOptions) -> Result<Clustering, MomError> {
    let family = Registry::builtin().family_of(dataset)?;
    cluster_family(
        &*family,
        dataset,
        FeatureSpace::Family,
        options,
        &mut NoClusterObserver,
    )
}

/// Reads class labels from JSON: an array of non-negative integers, or an object whose `labels` key holds one
/// (`clusters.json`).
///
/// # Errors
/// [`MomError::Io`]; [`MomError::BadFile`] naming what is wrong.
pub fn read_labels(path: &Path) -> Result<Vec<usize>, MomError> {
    let bad = |message: String| MomError::BadFile {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|source| MomError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(format!("not valid JSON: {e}")))?;
    let shape = "expected a JSON array or an object with an array `labels`";
    let arr = match &v {
        serde_json::Value::Array(a) => a,
        serde_json::Value::Object(o) => o
            .get("labels")
            .and_then(|l| l.as_array())
            .ok_or_else(|| bad(shape.into()))?,
        _ => return Err(bad(shape.into())),
    };
    arr.iter()
        .enumerate()
        .map(|(i, l)| {
            l.as_u64()
                .and_then(|x| usize::try_from(x).ok())
                .ok_or_else(|| bad(format!("label {i} is not a non-negative integer")))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_must_cover_their_classes() {
        assert!(check_labels(&[0, 1, 1, 0], 4).is_ok());
        assert!(matches!(
            check_labels(&[0, 1], 3),
            Err(MomError::LabelCount { .. })
        ));
        assert!(matches!(
            check_labels(&[0, 2, 2], 3),
            Err(MomError::BadLabels { .. })
        ));
        // A huge label is refused without allocating for it.
        assert!(matches!(
            check_labels(&[0, 1 << 40], 2),
            Err(MomError::BadLabels { .. })
        ));
    }

    /// Issue 15: labels of 2^32 and `usize::MAX` are clean errors (the latter overflowed `max + 1`).
    /// Fixed in 341cf2b.
    #[test]
    fn huge_labels_are_errors_not_panics() {
        assert!(check_labels(&[0, 1 << 32], 2).is_err());
        assert!(check_labels(&[usize::MAX, 0], 2).is_err());
    }

    #[test]
    fn label_files_of_both_shapes() {
        let dir = std::env::temp_dir().join(format!("mom-labels-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.json");
        std::fs::write(&a, "[0, 1, 1]").unwrap();
        assert_eq!(read_labels(&a).unwrap(), vec![0, 1, 1]);
        let b = dir.join("b.json");
        std::fs::write(&b, r#"{"num_clusters": 2, "labels": [1, 0]}"#).unwrap();
        assert_eq!(read_labels(&b).unwrap(), vec![1, 0]);
        std::fs::write(&b, r#"{"labels": [1, -1]}"#).unwrap();
        assert!(read_labels(&b).unwrap_err().to_string().contains("label 1"));
        std::fs::write(&b, r#""labels""#).unwrap();
        assert!(
            read_labels(&b)
                .unwrap_err()
                .to_string()
                .contains("JSON array")
        );
    }

    #[test]
    fn sizes_count_each_class() {
        let c = Clustering {
            num_clusters: 2,
            labels: vec![0, 1, 1],
            h1: vec![],
            h1_lifetimes: vec![],
            separating_distance: None,
            features: String::new(),
            options: ClusterOptions::default(),
            report: None,
        };
        assert_eq!(c.sizes(), vec![1, 2]);
        assert!(c.check(3).is_ok());
        assert!(c.check(4).is_err());
    }
}
