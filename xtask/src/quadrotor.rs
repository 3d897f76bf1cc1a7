//! `cargo xtask quadrotor`: the paper's quadrotor maze dataset and its six topological classes.
//!
//! Generates the dataset (RRT-Connect initial guesses, BoxFDDP), clusters it in 3-D (position), 6-D
//! (position and attitude) and 12-D (all, velocities scaled by 1/5) with the filtration on a subset (every
//! s-th trajectory so that about `--filtration-trajectories` (default 100; `--full`: 212 as the authors) remain,
//! every 2nd knot) and labels for all
//! trajectories; writes `results/quadrotor/summary.json`, the dataset, and pictures: the maze with the
//! trajectories coloured by class (three projections and a 3-D view) and the persistence diagrams.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Result, bail};

use crate::Flags;
use homology_cluster::plot_persistence_diagram;
use memory_of_motion::families::QuadrotorMazeFamily;
use memory_of_motion::{
    Clustering, Dataset, FeatureSpace, GenerationParams, ProblemFamily, cluster_family,
    dataset_file, generate,
};
use plotters::prelude::*;
use serde_json::json;
use traj_distance::Preprocess;

/// Options of the experiment.
#[derive(Debug, Clone)]
pub struct Options {
    /// Start states (the paper: 10000).
    pub starts: usize,
    /// About this many trajectories enter the filtration.
    pub filtration_trajectories: usize,
    /// Seed.
    pub seed: u64,
    /// Threads.
    pub threads: usize,
    /// Output folder.
    pub out: PathBuf,
    /// Reuse this dataset instead of generating one.
    pub dataset: Option<PathBuf>,
}

impl Options {
    fn parse(flags: &Flags) -> Result<Self> {
        flags.allow_only(&[
            "full",
            "starts",
            "filtration-trajectories",
            "seed",
            "threads",
            "out",
            "dataset",
        ])?;
        let full = flags.flag("full");
        let o = Self {
            starts: flags.usize_or("starts", if full { 10_000 } else { 2000 })?,
            filtration_trajectories: flags
                .usize_or("filtration-trajectories", if full { 212 } else { 100 })?,
            seed: flags.u64_or("seed", 0)?,
            threads: flags.threads()?,
            out: flags.out_dir("quadrotor")?,
            dataset: flags.path("dataset")?,
        };
        if o.starts < 2 || o.filtration_trajectories < 2 || o.threads == 0 {
            bail!(
                "--starts and --filtration-trajectories must be at least 2, --threads at least 1"
            );
        }
        Ok(o)
    }
}

/// A state space for the filtration: name and preprocessing (dimensions, weights).
type StateSpace = (&'static str, Preprocess);

/// A progress bar for the generation.
pub struct Bar(pub indicatif::ProgressBar);

impl memory_of_motion::Progress for Bar {
    fn observe(&self, done: usize, total: usize) {
        self.0.set_length(total as u64);
        self.0.set_position(done as u64);
    }
}

/// Runs the experiment with command-line arguments.
///
/// # Errors
/// Bad options, generation, clustering or I/O failures.
pub fn run(flags: &Flags) -> Result<()> {
    let o = Options::parse(flags)?;
    let family = QuadrotorMazeFamily::default();
    let params = GenerationParams {
        n_starts: o.starts,
        solutions_per_start: 1,
        max_attempts_per_start: 1,
        max_iter: 1000,
        seed: o.seed,
        threads: o.threads,
    };
    let (ds, generation_seconds) = if let Some(path) = &o.dataset {
        let ds = dataset_file::load(path)?;
        if ds.family != family.name() {
            bail!(
                "{} holds a `{}` dataset, not a {} one",
                path.display(),
                ds.family,
                family.name()
            );
        }
        eprintln!("using {} ({} solutions)", path.display(), ds.len());
        (ds, f64::NAN)
    } else {
        eprintln!(
            "generating {} maze solutions ({} threads)...",
            o.starts, o.threads
        );
        let bar = indicatif::ProgressBar::new(o.starts as u64);
        let t = Instant::now();
        let ds = generate(&family, &params, &Bar(bar.clone()))?;
        bar.finish_and_clear();
        let seconds = t.elapsed().as_secs_f64();
        eprintln!(
            "{} of {} accepted in {seconds:.1} s",
            ds.len(),
            ds.n_attempts
        );
        ds.export_npy(&o.out)?;
        (ds, seconds)
    };

    let base = family.cluster_options_with(ds.len(), o.filtration_trajectories);
    let stride = base.filtration_trajectory_stride;
    let spaces: [StateSpace; 3] = [
        ("3d", Preprocess::new().dims((0..3).collect())),
        ("6d", Preprocess::new().dims((0..6).collect())),
        (
            "12d",
            Preprocess::new()
                .dims((0..12).collect())
                .weights((0..12).map(|i| if i < 6 { 1.0 } else { 0.2 }).collect()),
        ),
    ];
    let mut per_space = serde_json::Map::new();
    let mut clustering_3d: Option<Clustering> = None;
    for (name, preprocess) in spaces {
        let opts = homology_cluster::ClusterOptions {
            preprocess,
            ..base.clone()
        }
        .threads(o.threads);
        eprintln!(
            "clustering in {name} (filtration on every {stride}th trajectory, every 2nd knot)..."
        );
        let c = cluster_family(
            &family,
            &ds,
            FeatureSpace::Family,
            &opts,
            &mut homology_cluster::NoClusterObserver,
        )?;
        let Some(r) = c.report.as_ref() else {
            bail!("{name}: the clustering kept no report");
        };
        eprintln!(
            "  {name}: {} classes, {} segments, persistence {:.1} s, pairwise {:.1} s",
            r.num_clusters, r.n_segments, r.timings.persistence_s, r.timings.pairwise_s
        );
        plot_persistence_diagram(
            &o.out.join(format!("persistence_{name}.svg")),
            &r.h0,
            &r.h1,
            Some(r.half_life.cut_lifetime),
            &format!("quadrotor maze, {name}: {} classes", r.num_clusters),
        )?;
        per_space.insert(name.into(), space_summary(&c, r));
        if name == "3d" {
            clustering_3d = Some(c);
        }
    }
    let Some(clustering_3d) = clustering_3d else {
        bail!("no 3-D clustering");
    };
    let labels_3d = clustering_3d.labels.clone();
    // The dataset carries its 3-D classes (what `cargo xtask warmstart` trains on).
    let ds = ds.with_clustering(clustering_3d)?;
    dataset_file::save(&o.out.join("maze.momd"), &ds)?;
    let maze = &family.maze;
    for (a, b, name) in [(0, 1, "xy"), (0, 2, "xz"), (1, 2, "yz")] {
        plot_projection(
            &o.out.join(format!("maze_{name}.svg")),
            &ds,
            &labels_3d,
            maze,
            (a, b),
        )?;
    }
    plot_3d(&o.out.join("maze_3d.svg"), &ds, &labels_3d)?;

    let sizes = ds
        .clustering
        .as_ref()
        .map(Clustering::sizes)
        .unwrap_or_default();
    let summary = json!({
        "n_attempts": ds.n_attempts,
        "n_accepted": ds.len(),
        "acceptance_rate": ds.acceptance_rate(),
        "seed": o.seed,
        "threads": o.threads,
        "filtration_trajectory_stride": stride,
        "filtration_knot_stride": 2,
        "num_clusters": per_space.iter().map(|(k, v)| (k.clone(), v["num_clusters"].clone())).collect::<serde_json::Map<_, _>>(),
        "cluster_sizes": sizes,
        "h1_lifetimes": per_space.iter().map(|(k, v)| (k.clone(), v["h1_lifetimes_top"].clone())).collect::<serde_json::Map<_, _>>(),
        "filtration_seconds": per_space.iter().map(|(k, v)| (k.clone(), v["persistence_seconds"].clone())).collect::<serde_json::Map<_, _>>(),
        "pairwise_seconds": per_space["3d"]["pairwise_seconds"],
        "generation_seconds": generation_seconds,
        "state_spaces": per_space,
        "paper": {
            "n_attempts": 10000, "n_accepted": 9243, "n_clustered": 8454, "num_clusters": 6,
            "h1_lifetimes_top": [2.43, 2.39, 2.14, 2.13, 2.11, 0.49],
            "cluster_sizes": [1592, 1109, 2002, 1392, 1181, 1178],
            "filtration_seconds": 3650.0, "filtration_segments": 5088, "pairwise_seconds": 7734.0
        }
    });
    let path = o.out.join("summary.json");
    let text = serde_json::to_string_pretty(&summary)?;
    memory_of_motion::dataset_file::write_atomic(&path, text.as_bytes())?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

fn space_summary(c: &Clustering, r: &homology_cluster::ClusterReport) -> serde_json::Value {
    json!({
        "num_clusters": c.num_clusters,
        "cluster_sizes": c.sizes(),
        "h1_lifetimes_top": c.h1_lifetimes.iter().take(10).collect::<Vec<_>>(),
        "separating_distance": r.separating_distance,
        "n_segments": r.n_segments,
        "n_filtration_trajectories": r.n_filtration_trajectories,
        "persistence_seconds": r.timings.persistence_s,
        "segment_matrix_seconds": r.timings.segment_matrix_s,
        "pairwise_seconds": r.timings.pairwise_s,
        "warnings": r.warnings,
    })
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

fn knot(ds: &Dataset, i: usize, k: usize) -> &[f64] {
    &ds.states_of(i)[k * ds.nx..(k + 1) * ds.nx]
}

fn plot_projection(
    path: &Path,
    ds: &Dataset,
    labels: &[usize],
    maze: &dynamics::Maze,
    (a, b): (usize, usize),
) -> Result<()> {
    let names = ["x", "y", "z"];
    let root = SVGBackend::new(path, (640, 640)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "quadrotor maze: {}{} projection, {} classes",
                names[a],
                names[b],
                labels.iter().max().map_or(0, |m| m + 1)
            ),
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(40)
        .build_cartesian_2d(-4.0..3.0, -4.0..3.0)?;
    chart
        .configure_mesh()
        .x_desc(names[a])
        .y_desc(names[b])
        .draw()?;
    // Obstacles: a capsule along a projected axis is a band; along the dropped axis, a disk.
    for (p, q, r) in maze.capsules() {
        let axis = (0..3).find(|&i| (p[i] - q[i]).abs() > 1e-9).unwrap_or(0);
        let grey = RGBColor(190, 190, 190).filled();
        if axis == a {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(p[a] - r, -r), (q[a] + r, r)],
                grey,
            )))?;
        } else if axis == b {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(-r, p[b] - r), (r, q[b] + r)],
                grey,
            )))?;
        } else {
            let pts: Vec<(f64, f64)> = (0..=40)
                .map(|k| {
                    let t = k as f64 / 40.0 * std::f64::consts::TAU;
                    (r * t.cos(), r * t.sin())
                })
                .collect();
            chart.draw_series(std::iter::once(Polygon::new(pts, grey)))?;
        }
    }
    // At most about 400 trajectories keep the picture (and the SVG file) readable.
    let stride = (labels.len() / 400).max(1);
    for (i, &l) in labels.iter().enumerate().step_by(stride) {
        let pts: Vec<(f64, f64)> = (0..ds.knots())
            .map(|k| (knot(ds, i, k)[a], knot(ds, i, k)[b]))
            .collect();
        chart.draw_series(LineSeries::new(pts, PALETTE[l % PALETTE.len()].mix(0.5)))?;
    }
    root.present()?;
    Ok(())
}

fn plot_3d(path: &Path, ds: &Dataset, labels: &[usize]) -> Result<()> {
    let root = SVGBackend::new(path, (720, 640)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption("quadrotor maze: trajectories by class", ("sans-serif", 18))
        .margin(10)
        .build_cartesian_3d(-4.0..3.0, -4.0..3.0, -4.0..3.0)?;
    chart.with_projection(|mut p| {
        p.yaw = 0.6;
        p.pitch = 0.35;
        p.scale = 0.85;
        p.into_matrix()
    });
    chart.configure_axes().draw()?;
    let grey = RGBColor(120, 120, 120);
    for axis in 0..3 {
        let end = |s: f64| {
            let mut v = [0.0; 3];
            v[axis] = s;
            (v[0], v[2], v[1])
        };
        chart.draw_series(LineSeries::new([end(-4.0), end(3.0)], grey.stroke_width(6)))?;
    }
    let stride = (labels.len() / 400).max(1);
    for (i, &l) in labels.iter().enumerate().step_by(stride) {
        let pts: Vec<(f64, f64, f64)> = (0..ds.knots())
            .map(|k| {
                let x = knot(ds, i, k);
                (x[0], x[2], x[1])
            })
            .collect();
        chart.draw_series(LineSeries::new(pts, PALETTE[l % PALETTE.len()].mix(0.4)))?;
    }
    root.present()?;
    Ok(())
}
