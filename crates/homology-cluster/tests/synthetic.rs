//! Synthetic datasets with known homotopy classes must be recovered exactly: the number of clusters from the
//! persistent H1 and every label.

use std::f64::consts::PI;

use homology_cluster::{ClusterOptions, ClusterReport, cluster_trajectories};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use traj_distance::{JoinMode, Trajectories};

/// Relabels by first appearance.
fn canonical(labels: &[usize]) -> Vec<usize> {
    let mut map = std::collections::HashMap::new();
    labels
        .iter()
        .map(|l| {
            let next = map.len();
            *map.entry(*l).or_insert(next)
        })
        .collect()
}

/// 2-D paths from `start` to (1, 0) passing above (class 0) or below (class 1) a disk of radius 0.4 at the
/// origin: a sine bump of height 0.7-0.8 plus knot noise of +-0.02 (end points exact).
fn disk_dataset(n: usize, t: usize, seed: u64, start_jitter: f64) -> (Vec<f64>, Vec<usize>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut data = Vec::with_capacity(n * t * 2);
    let mut classes = Vec::with_capacity(n);
    for _ in 0..n {
        let class = rng.random_range(0..2usize);
        classes.push(class);
        let side = if class == 0 { 1.0 } else { -1.0 };
        let height = rng.random_range(0.7..0.8);
        let start = [
            -1.0 + rng.random_range(-start_jitter..=start_jitter),
            rng.random_range(-start_jitter..=start_jitter),
        ];
        for k in 0..t {
            let u = k as f64 / (t - 1) as f64;
            let x = start[0] + u * (1.0 - start[0]);
            let y0 = start[1] * (1.0 - u);
            let interior = k > 0 && k + 1 < t;
            let noise = |rng: &mut ChaCha8Rng| {
                if interior {
                    rng.random_range(-0.02..0.02)
                } else {
                    0.0
                }
            };
            let nx = noise(&mut rng);
            let ny = noise(&mut rng);
            data.extend([x + nx, y0 + side * height * (PI * u).sin() + ny]);
        }
    }
    (data, classes)
}

/// 3-D paths from (-1, 0, 0) to (1, 0, 0) around a vertical cylinder of radius 0.3 on the z axis (|z| <= 0.5):
/// left (class 0, bump in +y), right (class 1, bump in -y) or over the top (class 2, bump in +z to clear it).
fn cylinder_dataset(n: usize, t: usize, seed: u64) -> (Vec<f64>, Vec<usize>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut data = Vec::with_capacity(n * t * 3);
    let mut classes = Vec::with_capacity(n);
    for _ in 0..n {
        let class = rng.random_range(0..3usize);
        classes.push(class);
        let height = rng.random_range(0.9..1.0);
        for k in 0..t {
            let u = k as f64 / (t - 1) as f64;
            let bump = height * (PI * u).sin();
            let interior = k > 0 && k + 1 < t;
            let mut noise = [0.0; 3];
            if interior {
                for v in &mut noise {
                    *v = rng.random_range(-0.02..0.02);
                }
            }
            let (y, z) = match class {
                0 => (bump, 0.0),
                1 => (-bump, 0.0),
                _ => (0.0, bump),
            };
            data.extend([-1.0 + 2.0 * u + noise[0], y + noise[1], z + noise[2]]);
        }
    }
    (data, classes)
}

fn assert_recovered(r: &ClusterReport, classes: &[usize], n_classes: usize) {
    let lifetimes: Vec<f64> = r.half_life.lifetimes_desc.iter().take(5).copied().collect();
    assert_eq!(
        r.num_clusters, n_classes,
        "longest H1 lifetimes {lifetimes:?}, warnings {:?}",
        r.warnings
    );
    assert_eq!(r.labels, canonical(classes), "labels");
    assert_eq!(r.labels.len(), classes.len());
}

#[test]
fn disk_above_or_below_shared_start_and_goal() {
    let (n, t) = (12, 11);
    let (data, classes) = disk_dataset(n, t, 7, 0.0);
    assert!(classes.contains(&0) && classes.contains(&1));
    let traj = Trajectories::new(&data, n, t, 2).unwrap();
    let r = cluster_trajectories(&traj, &ClusterOptions::default()).unwrap();
    assert_recovered(&r, &classes, 2);
    assert_eq!(r.n_segments, n * (t - 1));
    // Shared start and goal: all pairs joined at both ends, one connected component.
    assert_eq!(r.joined_start_pairs, n * (n - 1) / 2);
    assert_eq!(r.joined_end_pairs, n * (n - 1) / 2);
    assert_eq!(r.h0.iter().filter(|b| b.1.is_infinite()).count(), 1);
    // The persistent bar is far above the noise and a separating distance exists.
    let l = &r.half_life.lifetimes_desc;
    assert!(l[0] > 0.3 && l[1] < 0.1, "{l:?}");
    assert!(r.separating_distance.is_some());
    // Thread count changes nothing.
    let r2 = cluster_trajectories(&traj, &ClusterOptions::default().threads(2)).unwrap();
    assert_eq!(r2.labels, r.labels);
    assert_eq!(r2.h1, r.h1);
}

#[test]
fn disk_with_distinct_starts_is_not_start_joined() {
    // Starts jittered by up to 0.03: Auto joins no starts (they differ) but all ends.
    let (n, t) = (12, 11);
    let (data, classes) = disk_dataset(n, t, 11, 0.03);
    let traj = Trajectories::new(&data, n, t, 2).unwrap();
    let r = cluster_trajectories(&traj, &ClusterOptions::default()).unwrap();
    assert_eq!(r.joined_start_pairs, 0);
    assert_eq!(r.joined_end_pairs, n * (n - 1) / 2);
    assert_recovered(&r, &classes, 2);
    // Forcing the join of distinct starts is refused.
    let mut forced = ClusterOptions::default();
    forced.distance.join_starts = JoinMode::Yes;
    assert!(cluster_trajectories(&traj, &forced).is_err());
}

#[test]
fn cylinder_three_routes_in_3d() {
    let (n, t) = (15, 11);
    let (data, classes) = cylinder_dataset(n, t, 3);
    for c in 0..3 {
        assert!(classes.contains(&c));
    }
    let traj = Trajectories::new(&data, n, t, 3).unwrap();
    let r = cluster_trajectories(&traj, &ClusterOptions::default()).unwrap();
    assert_recovered(&r, &classes, 3);
}

#[test]
fn filtration_on_a_subsample_labels_everything() {
    // 30 trajectories: persistence on every 3rd trajectory and every 2nd knot, labels on all 30.
    let (n, t) = (30, 13);
    let (data, classes) = cylinder_dataset(n, t, 5);
    let traj = Trajectories::new(&data, n, t, 3).unwrap();
    let opts = ClusterOptions {
        filtration_trajectory_stride: 3,
        filtration_knot_stride: 2,
        ..ClusterOptions::default()
    }
    .threads(2);
    let r = cluster_trajectories(&traj, &opts).unwrap();
    assert_eq!(r.n_filtration_trajectories, 10);
    assert_eq!(r.n_segments, 10 * 6);
    assert_eq!(r.n_trajectories, 30);
    let sub: Vec<usize> = (0..n).step_by(3).map(|i| classes[i]).collect();
    assert!(
        (0..3).all(|c| sub.contains(&c)),
        "the subsample holds every class"
    );
    assert_recovered(&r, &classes, 3);
}

#[test]
fn report_serialises_to_json() {
    let (n, t) = (8, 9);
    let (data, _) = disk_dataset(n, t, 2, 0.0);
    let traj = Trajectories::new(&data, n, t, 2).unwrap();
    let r = cluster_trajectories(&traj, &ClusterOptions::default()).unwrap();
    let json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["num_clusters"], r.num_clusters);
    assert_eq!(json["labels"].as_array().unwrap().len(), n);
    assert_eq!(json["h1"].as_array().unwrap().len(), r.h1.len());
    assert!(json["timings"]["total_s"].as_f64().unwrap() >= 0.0);
}

#[test]
fn absolute_join_tolerance_joins_approximately_shared_starts() {
    // Starts jittered by up to 0.03 (so at most 0.03 * 2 * sqrt 2 < 0.09 apart): not joined by the default
    // relative tolerance, all joined with an absolute tolerance of 0.09, and forcing them is then accepted.
    let (n, t) = (12, 11);
    let (data, classes) = disk_dataset(n, t, 11, 0.03);
    let traj = Trajectories::new(&data, n, t, 2).unwrap();
    let opts = ClusterOptions {
        join_tolerance: Some(0.09),
        ..ClusterOptions::default()
    };
    let r = cluster_trajectories(&traj, &opts).unwrap();
    assert_eq!(r.joined_start_pairs, n * (n - 1) / 2);
    assert_recovered(&r, &classes, 2);
    let mut forced = opts.clone();
    forced.distance.join_starts = JoinMode::Yes;
    assert!(cluster_trajectories(&traj, &forced).is_ok());
    // A tolerance below the largest start gap joins only some pairs and says so.
    let partial = ClusterOptions {
        join_tolerance: Some(0.02),
        ..ClusterOptions::default()
    };
    let r = cluster_trajectories(&traj, &partial).unwrap();
    assert!(r.joined_start_pairs < n * (n - 1) / 2);
    assert!(
        r.joined_start_pairs == 0 || r.warnings.iter().any(|w| w.contains("starts joined")),
        "{:?}",
        r.warnings
    );
    let bad = ClusterOptions {
        join_tolerance: Some(f64::NAN),
        ..ClusterOptions::default()
    };
    assert!(cluster_trajectories(&traj, &bad).is_err());
}

#[test]
fn observer_sees_every_step_in_order() {
    use homology_cluster::{Step, cluster_trajectories_observed};
    let (n, t) = (6, 7);
    let (data, _) = disk_dataset(n, t, 2, 0.0);
    let traj = Trajectories::new(&data, n, t, 2).unwrap();
    let mut steps = Vec::new();
    cluster_trajectories_observed(&traj, &ClusterOptions::default(), &mut |s: Step| {
        steps.push(s)
    })
    .unwrap();
    assert_eq!(
        steps,
        vec![
            Step::Preprocess,
            Step::SegmentMatrix { n_segments: 36 },
            Step::Persistence { n_segments: 36 },
            Step::Pairwise { n_trajectories: 6 },
            Step::Linkage
        ]
    );
}

/// A persistence memory cap too small for the segment matrix the pipeline holds gives a clear error, and a
/// generous one changes nothing. (The pipeline now subtracts the held matrix before handing the cap to the
/// engine; this test does not isolate that subtraction, it checks the error path and the result.)
#[test]
fn persistence_cap_counts_the_held_segment_matrix() {
    let (n, t) = (12, 11);
    let (data, _) = disk_dataset(n, t, 7, 0.0);
    let traj = Trajectories::new(&data, n, t, 2).unwrap();
    let segments = n * (t - 1);
    let matrix_bytes = (segments * (segments - 1) / 2 * 4) as u64;
    // A cap below the matrix alone leaves the engine nothing: a clear error, not an abort.
    let tight = ClusterOptions {
        persistence_memory_cap_bytes: Some(matrix_bytes / 2),
        ..ClusterOptions::default()
    };
    let err = cluster_trajectories(&traj, &tight).unwrap_err().to_string();
    assert!(err.contains("memory"), "{err}");
    // A generous cap gives the uncapped result.
    let roomy = ClusterOptions {
        persistence_memory_cap_bytes: Some(matrix_bytes + (1 << 26)),
        ..ClusterOptions::default()
    };
    let a = cluster_trajectories(&traj, &roomy).unwrap();
    let b = cluster_trajectories(&traj, &ClusterOptions::default()).unwrap();
    assert_eq!(a.labels, b.labels);
    assert_eq!(a.h1, b.h1);
}
