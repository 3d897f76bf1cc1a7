//! `cargo xtask humanoid`: the paper's humanoid reaching memory, clustered in joint space and in
//! interaction-mesh space (Sec. "Humanoid Reaching: Filtration in alternate state spaces", issue 17).
//!
//! 1. Generate the memory ([`memory_of_motion::reaching`]): `--trajectories` (100) reaching motions of the
//!    Valkyrie-like upper body from its home pose to IK goals at the target behind the bar, planned by
//!    joint-space RRT-Connect, shortcut and resampled to `--knots` (200) knots; the truth of each is the
//!    side of the bar its arm passes.
//! 2. Cluster with the standard pipeline in two spaces: (a) the 10 joint angles per knot; (b) the Laplace
//!    coordinates of the interaction mesh of 7 robot points and 5 scene points
//!    ([`memory_of_motion::reaching::MeshPoints::paper`]), optionally with box-smoothed velocities
//!    (`--velocities W`, the filter width; 0: none, the default). Labels use every trajectory at every
//!    `--label-knot-stride`-th (4th) knot; the persistent homology uses every `s`-th trajectory so that
//!    about `--filtration-trajectories` (50) remain, at about `--filtration-segments` (9) segments each:
//!    450 segments, the scale of the authors' notebook (50 trajectories at 10 knots).
//!    IK seeds are drawn within `--seed-spread` (0.3) of each joint's range around home.
//! 3. Write `results/humanoid/summary.json` (clusters, top H1 lifetimes and the first/second ratio, the
//!    adjusted Rand index against the truth, class counts, timings, settings) and the plots:
//!    `persistence_h1.svg` (both H1 diagrams side by side), `persistence_{joint,imesh}.svg` and
//!    `hand_paths.svg` (the hand's paths, side and top views, coloured by the interaction-mesh class),
//!    `robot_poses.svg` (5 poses along the first path of each class, side view).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Result, bail};
use dynamics::ReachingScene;
use homology_cluster::{ClusterOptions, ClusterReport, cluster_trajectories};
use memory_of_motion::reaching::{
    MeshPoints, ReachingMemory, ReachingParams, adjusted_rand_index, generate_reaching_memory,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use serde_json::json;
use traj_distance::{InteractionMesh, Preprocess, Trajectories};

use crate::Flags;
use crate::plots::class_colour;

/// The paper's numbers (interaction-mesh space; its joint space is "less clearly defined").
const PAPER_H1_TOP: [f64; 2] = [0.4168, 0.1564];

/// Options of the experiment.
#[derive(Debug, Clone)]
pub struct Options {
    /// Trajectories in the memory.
    pub trajectories: usize,
    /// Knots per trajectory.
    pub knots: usize,
    /// Seed.
    pub seed: u64,
    /// Threads.
    pub threads: usize,
    /// About this many trajectories enter the filtration.
    pub filtration_trajectories: usize,
    /// Segments per trajectory in the filtration.
    pub filtration_segments: usize,
    /// Knot stride of the labelling (pairwise distances of all trajectories).
    pub label_knot_stride: usize,
    /// Box-filter width of the interaction-mesh velocities (0: no velocities).
    pub velocities: usize,
    /// Weight of the velocities (per unit of normalised time) against the positions.
    pub velocity_weight: f64,
    /// Shortcut attempts per path.
    pub shortcut_attempts: usize,
    /// Spread of the IK seeds around home (fraction of each joint's range).
    pub seed_spread: f64,
    /// Output folder.
    pub out: PathBuf,
    /// Also run the warm-start benchmark (`cargo xtask humanoid-warmstart`'s defaults) into
    /// `OUT/warmstart` (default; `--warmstart false` skips it).
    pub warmstart: bool,
}

impl Options {
    fn parse(flags: &Flags) -> Result<Self> {
        flags.allow_only(&[
            "trajectories",
            "knots",
            "seed",
            "threads",
            "filtration-trajectories",
            "filtration-segments",
            "label-knot-stride",
            "velocities",
            "velocity-weight",
            "shortcut-attempts",
            "seed-spread",
            "out",
            "warmstart",
        ])?;
        let o = Self {
            trajectories: flags.usize_or("trajectories", 100)?,
            knots: flags.usize_or("knots", 200)?,
            seed: flags.u64_or("seed", 0)?,
            threads: flags.threads()?,
            filtration_trajectories: flags.usize_or("filtration-trajectories", 50)?,
            filtration_segments: flags.usize_or("filtration-segments", 9)?,
            label_knot_stride: flags.usize_or("label-knot-stride", 4)?,
            velocities: flags.usize_or("velocities", 0)?,
            velocity_weight: flags.f64_or("velocity-weight", 1.0)?,
            shortcut_attempts: flags.usize_or("shortcut-attempts", 200)?,
            seed_spread: flags.f64_or("seed-spread", 0.3)?,
            out: flags.out_dir("humanoid")?,
            warmstart: match flags.path("warmstart")?.as_deref().and_then(|p| p.to_str()) {
                None | Some("true") => true,
                Some("false") => false,
                Some(v) => anyhow::bail!("--warmstart {v}: expected true or false"),
            },
        };
        if o.trajectories < 2 || o.knots < 2 || o.filtration_trajectories < 2 {
            bail!("--trajectories, --knots and --filtration-trajectories must be at least 2");
        }
        if o.threads == 0 || o.filtration_segments == 0 || o.label_knot_stride == 0 {
            bail!("--threads, --filtration-segments and --label-knot-stride must be at least 1");
        }
        if o.velocities > 0 && o.velocities.is_multiple_of(2) {
            bail!("--velocities (the box filter's width) must be odd");
        }
        if !(o.velocity_weight.is_finite() && o.velocity_weight >= 0.0) {
            bail!("--velocity-weight must be finite and >= 0");
        }
        Ok(o)
    }

    /// Knots per labelled trajectory after the label stride (every `s`-th and the last).
    fn label_knots(&self) -> usize {
        (self.knots - 1).div_ceil(self.label_knot_stride) + 1
    }
}

/// One space's clustering and its scores.
struct SpaceResult {
    name: &'static str,
    dim: usize,
    report: ClusterReport,
    ari: f64,
    /// `confusion[c] = [above, below]`: trajectories of class `c` on each side of the bar.
    confusion: Vec<[usize; 2]>,
    seconds: f64,
}

impl SpaceResult {
    fn lifetimes(&self) -> &[f64] {
        &self.report.half_life.lifetimes_desc
    }

    /// First over second H1 lifetime (`None` with fewer than two bars).
    fn ratio(&self) -> Option<f64> {
        let l = self.lifetimes();
        (l.len() >= 2 && l[1] > 0.0).then(|| l[0] / l[1])
    }

    fn json(&self) -> serde_json::Value {
        let r = &self.report;
        let sizes = (0..r.num_clusters)
            .map(|c| r.labels.iter().filter(|l| **l == c).count())
            .collect::<Vec<_>>();
        json!({
            "dim_per_knot": self.dim,
            "num_clusters": r.num_clusters,
            "cluster_sizes": sizes,
            "h1_lifetimes_top": &self.lifetimes()[..self.lifetimes().len().min(10)],
            "h1_ratio_first_second": self.ratio(),
            "ari": self.ari,
            "class_above_below": self.confusion,
            "n_h1_bars": r.h1.len(),
            "separating_distance": r.separating_distance,
            "cut_lifetime": r.half_life.cut_lifetime,
            "n_segments": r.n_segments,
            "n_filtration_trajectories": r.n_filtration_trajectories,
            "seconds": self.seconds,
            "timings": r.timings,
            "warnings": r.warnings,
        })
    }
}

/// Runs the experiment with command-line arguments.
///
/// # Errors
/// Bad options, generation, clustering, plotting or I/O failures.
pub fn run(flags: &Flags) -> Result<()> {
    let t_total = Instant::now();
    let o = Options::parse(flags)?;
    let scene = ReachingScene::paper()?;
    let params = ReachingParams {
        n_trajectories: o.trajectories,
        knots: o.knots,
        seed: o.seed,
        threads: o.threads,
        shortcut_attempts: o.shortcut_attempts,
        seed_spread: o.seed_spread,
        ..ReachingParams::default()
    };
    eprintln!(
        "planning {} reaching motions ({} knots, {} threads)...",
        o.trajectories, o.knots, o.threads
    );
    let t = Instant::now();
    let memory = generate_reaching_memory(&scene, &params)?;
    let generation_s = t.elapsed().as_secs_f64();
    let (above, below) = memory.side_counts();
    eprintln!("  {above} above the bar, {below} below, in {generation_s:.1} s");
    let truth = memory.side_labels();

    // Features of the interaction mesh.
    let t = Instant::now();
    let mesh_points = MeshPoints::paper(&scene)?;
    let points = mesh_points.of_memory(&scene, &memory)?;
    let mut mesh = InteractionMesh::new(mesh_points.len())?.n_threads(o.threads)?;
    if o.velocities > 0 {
        mesh = mesh.velocities(o.velocities)?;
    }
    let imesh = mesh.features(&points, memory.len(), memory.knots)?;
    let imesh_dim = mesh.feature_dim();
    let imesh_features_s = t.elapsed().as_secs_f64();

    let stride = (memory.len() / o.filtration_trajectories).max(1);
    let label_knots = o.label_knots();
    let filtration_knot_stride = (label_knots - 1).div_ceil(o.filtration_segments).max(1);
    let options = |weights: Option<Vec<f64>>| {
        let mut preprocess = Preprocess::new().knot_stride(o.label_knot_stride);
        if let Some(w) = weights {
            preprocess = preprocess.weights(w);
        }
        ClusterOptions {
            preprocess,
            filtration_trajectory_stride: stride,
            filtration_knot_stride,
            ..ClusterOptions::default()
        }
        .threads(o.threads)
    };
    let nq = memory.nq;
    let joint = cluster_space("joint", &memory.q, &memory, nq, &options(None), &truth)?;
    // Velocities are per knot: weigh them to per unit of normalised time (the motion's duration 1).
    let weights = (o.velocities > 0).then(|| {
        let half = imesh_dim / 2;
        (0..imesh_dim)
            .map(|d| {
                if d < half {
                    1.0
                } else {
                    o.velocity_weight * (memory.knots - 1) as f64
                }
            })
            .collect()
    });
    let imesh_result = cluster_space(
        "imesh",
        &imesh,
        &memory,
        imesh_dim,
        &options(weights),
        &truth,
    )?;
    for s in [&joint, &imesh_result] {
        let l = s.lifetimes();
        eprintln!(
            "  {}: {} classes {:?} (above, below), ARI {:.3}, H1 top {:?}, ratio {:.2}, {} segments, {:.1} s",
            s.name,
            s.report.num_clusters,
            s.confusion,
            s.ari,
            &l[..l.len().min(3)],
            s.ratio().unwrap_or(f64::NAN),
            s.report.n_segments,
            s.seconds
        );
        homology_cluster::plot_persistence_diagram(
            &o.out.join(format!("persistence_{}.svg", s.name)),
            &s.report.h0,
            &s.report.h1,
            Some(s.report.half_life.cut_lifetime),
            &format!(
                "humanoid reaching, {} space: {} classes",
                s.name, s.report.num_clusters
            ),
        )?;
    }

    let t = Instant::now();
    plot_h1_side_by_side(&o.out.join("persistence_h1.svg"), &imesh_result, &joint)?;
    plot_hand_paths(
        &o.out.join("hand_paths.svg"),
        &scene,
        &memory,
        &imesh_result.report.labels,
    )?;
    plot_robot_poses(
        &o.out.join("robot_poses.svg"),
        &scene,
        &memory,
        &imesh_result.report.labels,
    )?;
    let plots_s = t.elapsed().as_secs_f64();

    let total_s = t_total.elapsed().as_secs_f64();
    let summary = json!({
        "num_clusters_joint": joint.report.num_clusters,
        "num_clusters_imesh": imesh_result.report.num_clusters,
        "h1_lifetimes_top_joint": &joint.lifetimes()[..joint.lifetimes().len().min(10)],
        "h1_lifetimes_top_imesh": &imesh_result.lifetimes()[..imesh_result.lifetimes().len().min(10)],
        "h1_ratio_joint": joint.ratio(),
        "h1_ratio_imesh": imesh_result.ratio(),
        "ari_joint": joint.ari,
        "ari_imesh": imesh_result.ari,
        "class_counts": { "above": above, "below": below },
        "timings": {
            "generation_seconds": generation_s,
            "imesh_features_seconds": imesh_features_s,
            "clustering_joint_seconds": joint.seconds,
            "clustering_imesh_seconds": imesh_result.seconds,
            "plots_seconds": plots_s,
            "total_seconds": total_s,
        },
        "settings": {
            "trajectories": o.trajectories,
            "knots": o.knots,
            "seed": o.seed,
            "threads": o.threads,
            "ik": format!("{:?}", params.ik),
            "goal_margin": params.goal_margin,
            "path_margin": params.path_margin,
            "rrt_resolution": params.resolution,
            "rrt_max_samples": params.max_samples,
            "shortcut_attempts": params.shortcut_attempts,
            "ik_seed_spread": params.seed_spread,
            "label_knot_stride": o.label_knot_stride,
            "label_knots": label_knots,
            "filtration_trajectory_stride": stride,
            "filtration_knot_stride": filtration_knot_stride,
            "imesh_points": mesh_points.points.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
            "imesh_velocities_box_width": (o.velocities > 0).then_some(o.velocities),
            "imesh_velocity_weight": (o.velocities > 0).then_some(o.velocity_weight),
            "half_life": { "cutoff_ratio": 0.8, "min_lifetime": 0.1 },
        },
        "generation": {
            "goal_attempts_total": memory.goal_attempts.iter().sum::<usize>(),
            "plan_failures_total": memory.plan_failures.iter().sum::<usize>(),
        },
        "joint": joint.json(),
        "imesh": imesh_result.json(),
        "paper": {
            "trajectories": 100, "knots": 200,
            "h1_lifetimes_top_imesh": PAPER_H1_TOP,
            "h1_ratio_imesh": PAPER_H1_TOP[0] / PAPER_H1_TOP[1],
            "num_clusters_imesh": 2,
            "n_segments": 320,
            "joint_space": "less clearly defined topology (no numbers given)",
        },
    });
    let path = o.out.join("summary.json");
    let text = serde_json::to_string_pretty(&summary)? + "\n";
    memory_of_motion::dataset_file::write_atomic(&path, text.as_bytes())?;
    println!(
        "joint space: {} classes (ARI {:.3}); interaction mesh: {} classes (ARI {:.3}); {above} above, {below} below; {total_s:.1} s -> {}",
        joint.report.num_clusters,
        joint.ari,
        imesh_result.report.num_clusters,
        imesh_result.ari,
        o.out.display()
    );
    if o.warmstart {
        eprintln!("the warm-start benchmark on the reach (humanoid-warmstart's defaults)...");
        crate::humanoid_warmstart::run_options(&crate::humanoid_warmstart::Options::defaults(
            o.threads,
            o.seed,
            o.out.join("warmstart"),
        ))?;
    }
    println!(
        "cargo xtask humanoid: {:.1} s in all",
        t_total.elapsed().as_secs_f64()
    );
    Ok(())
}

fn cluster_space(
    name: &'static str,
    data: &[f64],
    memory: &ReachingMemory,
    dim: usize,
    opts: &ClusterOptions,
    truth: &[usize],
) -> Result<SpaceResult> {
    eprintln!("clustering in {name} space ({dim} values per knot)...");
    let t = Instant::now();
    let traj = Trajectories::new(data, memory.len(), memory.knots, dim)?;
    let report = cluster_trajectories(&traj, opts)?;
    let seconds = t.elapsed().as_secs_f64();
    let ari = adjusted_rand_index(&report.labels, truth)?;
    let mut confusion = vec![[0, 0]; report.num_clusters];
    for (&l, &t) in report.labels.iter().zip(truth) {
        if let Some(row) = confusion.get_mut(l) {
            row[t.min(1)] += 1;
        }
    }
    Ok(SpaceResult {
        name,
        dim,
        report,
        ari,
        confusion,
        seconds,
    })
}

fn draw_h1<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, s: &SpaceResult) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let h1 = &s.report.h1;
    let top = h1
        .iter()
        .flat_map(|b| [b.0, b.1])
        .filter(|v| v.is_finite())
        .fold(1e-6, f64::max)
        * 1.08;
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "{} space: H1, {} classes",
                if s.name == "imesh" {
                    "interaction-mesh"
                } else {
                    "joint"
                },
                s.report.num_clusters
            ),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..top, 0.0..top)?;
    chart
        .configure_mesh()
        .x_desc("birth")
        .y_desc("death")
        .draw()?;
    chart.draw_series(LineSeries::new([(0.0, 0.0), (top, top)], BLACK.mix(0.5)))?;
    let cut = s.report.half_life.cut_lifetime;
    chart.draw_series(LineSeries::new(
        [(0.0, cut), (top - cut, top)],
        RED.mix(0.6).stroke_width(1),
    ))?;
    chart.draw_series(
        h1.iter()
            .filter(|b| b.1.is_finite())
            .map(|&(b, d)| Circle::new((b, d), 4, class_colour(1).filled())),
    )?;
    Ok(())
}

/// The two H1 diagrams (birth against death), interaction mesh left, joint space right, each with the
/// half-life rule's cut (the line `death = birth + cut`).
fn plot_h1_side_by_side(path: &Path, imesh: &SpaceResult, joint: &SpaceResult) -> Result<()> {
    let size = (1200, 560);
    draw_h1_pair(
        SVGBackend::new(&path.with_extension("svg"), size).into_drawing_area(),
        imesh,
        joint,
    )?;
    draw_h1_pair(
        BitMapBackend::new(&path.with_extension("png"), size).into_drawing_area(),
        imesh,
        joint,
    )
}

fn draw_h1_pair<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    imesh: &SpaceResult,
    joint: &SpaceResult,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let areas = root.split_evenly((1, 2));
    draw_h1(&areas[0], imesh)?;
    draw_h1(&areas[1], joint)?;
    root.present()?;
    Ok(())
}

/// The hand's paths in the side view (x-z) and the top view (x-y), coloured by class, with the bar and
/// the target.
/// The hand's paths in 3-D (an oblique view), coloured by class, with the bar and the target.
fn plot_hand_paths_3d(
    path: &Path,
    scene: &ReachingScene,
    paths: &[Vec<[f64; 3]>],
    labels: &[usize],
) -> Result<()> {
    let root = SVGBackend::new(path, (720, 640)).into_drawing_area();
    root.fill(&WHITE)?;
    // Plotters' 3-D axes are (x, y up, z): the world's (x, z, y).
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "hand paths by interaction-mesh class (3-D)",
            ("sans-serif", 18),
        )
        .margin(10)
        .build_cartesian_3d(-0.35f64..0.9, -0.4f64..0.85, -1.05f64..-0.25)?;
    chart.with_projection(|mut p| {
        p.yaw = 0.9;
        p.pitch = 0.3;
        p.scale = 0.85;
        p.into_matrix()
    });
    chart.configure_axes().draw()?;
    let bar = scene.bar();
    let grey = RGBColor(120, 120, 120);
    chart.draw_series(LineSeries::new(
        [(bar.a.x, bar.a.z, bar.a.y), (bar.b.x, bar.b.z, bar.b.y)]
            .into_iter()
            .map(|(x, y, z)| (x, y, z.clamp(-1.05, -0.25))),
        grey.stroke_width(6),
    ))?;
    for (p, &l) in paths.iter().zip(labels) {
        chart.draw_series(LineSeries::new(
            p.iter().map(|h| (h[0], h[2], h[1])),
            class_colour(l).mix(0.5),
        ))?;
    }
    let t = scene.target();
    chart.draw_series(std::iter::once(Cross::new(
        (t.x, t.z, t.y),
        6,
        RED.stroke_width(2),
    )))?;
    root.present()?;
    Ok(())
}

/// A capsule's axis in a side view: `((x, z), (x, z))`.
type Axis2 = ((f64, f64), (f64, f64));

/// A few robot poses along the first path of each interaction-mesh class, side view (x-z): the axes of the
/// robot's collision capsules at 5 knots (lighter earlier), the bar and the target.
fn plot_robot_poses(
    path: &Path,
    scene: &ReachingScene,
    memory: &ReachingMemory,
    labels: &[usize],
) -> Result<()> {
    let n_classes = labels.iter().max().map_or(0, |m| m + 1);
    let firsts: Vec<usize> = (0..n_classes)
        .filter_map(|c| labels.iter().position(|&l| l == c))
        .take(4)
        .collect();
    let mut data = scene.data();
    // Per chosen path: per shown knot: the capsule axes in the world (x, z).
    let mut poses: Vec<Vec<Vec<Axis2>>> = Vec::new();
    for &i in &firsts {
        let traj = memory.trajectory(i);
        let knots = memory.knots;
        let mut shown = Vec::new();
        for k in 0..5 {
            let knot = k * (knots - 1) / 4;
            let q = &traj[knot * memory.nq..(knot + 1) * memory.nq];
            scene.tree().forward_kinematics(q, &mut data)?;
            let axes = scene
                .bodies()
                .iter()
                .map(|b| {
                    let pose = data.poses()[b.link];
                    let (a, e) = (pose * b.a, pose * b.b);
                    ((a.x, a.z), (e.x, e.z))
                })
                .collect();
            shown.push(axes);
        }
        poses.push(shown);
    }
    let size = (600 * poses.len().max(1) as u32, 560);
    let firsts_labels: Vec<(usize, usize)> = firsts.iter().map(|&i| (i, labels[i])).collect();
    draw_robot_poses(
        SVGBackend::new(&path.with_extension("svg"), size).into_drawing_area(),
        scene,
        &poses,
        &firsts_labels,
    )?;
    draw_robot_poses(
        BitMapBackend::new(&path.with_extension("png"), size).into_drawing_area(),
        scene,
        &poses,
        &firsts_labels,
    )
}

fn draw_robot_poses<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    scene: &ReachingScene,
    poses: &[Vec<Vec<Axis2>>],
    firsts: &[(usize, usize)],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let areas = root.split_evenly((1, poses.len().max(1)));
    let bar = scene.bar();
    let target = scene.target();
    for (j, shown) in poses.iter().enumerate() {
        let mut chart = ChartBuilder::on(&areas[j])
            .caption(
                format!(
                    "interaction-mesh class {} (trajectory {}), side view",
                    firsts[j].1, firsts[j].0
                ),
                ("sans-serif", 16),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(-0.3f64..0.8, -0.45f64..0.75)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("z (m)")
            .draw()?;
        let grey = RGBColor(120, 120, 120);
        let disk: Vec<(f64, f64)> = (0..=40)
            .map(|k| {
                let t = k as f64 / 40.0 * std::f64::consts::TAU;
                (
                    bar.a.x + bar.radius * t.cos(),
                    bar.a.z + bar.radius * t.sin(),
                )
            })
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(disk, grey.filled())))?;
        for (k, axes) in shown.iter().enumerate() {
            let shade = 0.25 + 0.75 * k as f64 / 4.0;
            let colour = RGBColor(31, 119, 180).mix(shade);
            chart.draw_series(
                axes.iter()
                    .map(|&(a, b)| PathElement::new(vec![a, b], colour.stroke_width(3))),
            )?;
        }
        chart.draw_series(std::iter::once(Cross::new(
            (target.x, target.z),
            6,
            RED.stroke_width(2),
        )))?;
    }
    root.present()?;
    Ok(())
}

fn plot_hand_paths(
    path: &Path,
    scene: &ReachingScene,
    memory: &ReachingMemory,
    labels: &[usize],
) -> Result<()> {
    let mut data = scene.data();
    let mut paths = Vec::with_capacity(memory.len());
    for i in 0..memory.len() {
        let mut p = Vec::with_capacity(memory.knots);
        for q in memory.trajectory(i).chunks_exact(memory.nq) {
            let h = scene.hand_position(q, &mut data)?;
            p.push([h.x, h.y, h.z]);
        }
        paths.push(p);
    }
    plot_hand_paths_3d(
        &path.with_file_name("hand_paths_3d.svg"),
        scene,
        &paths,
        labels,
    )?;
    let size = (1200, 600);
    let (svg, png) = (path.with_extension("svg"), path.with_extension("png"));
    draw_hand_paths(
        SVGBackend::new(&svg, size).into_drawing_area(),
        scene,
        &paths,
        labels,
    )?;
    draw_hand_paths(
        BitMapBackend::new(&png, size).into_drawing_area(),
        scene,
        &paths,
        labels,
    )
}

fn draw_hand_paths<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    scene: &ReachingScene,
    paths: &[Vec<[f64; 3]>],
    labels: &[usize],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let areas = root.split_evenly((1, 2));
    let bar = scene.bar();
    let target = scene.target();
    let bounds = |a: usize, b: usize| {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        let extra = [[target.x, target.y, target.z], [bar.a.x, -0.6, bar.a.z]];
        for p in paths.iter().flatten().chain(extra.iter()) {
            for (k, axis) in [a, b].into_iter().enumerate() {
                lo[k] = lo[k].min(p[axis]);
                hi[k] = hi[k].max(p[axis]);
            }
        }
        let pad = |k: usize| 0.05 * (hi[k] - lo[k]).max(1e-3);
        (
            (lo[0] - pad(0))..(hi[0] + pad(0)),
            (lo[1] - pad(1))..(hi[1] + pad(1)),
        )
    };
    for (area, (a, b), title) in [
        (&areas[0], (0, 2), "side view (x-z)"),
        (&areas[1], (0, 1), "top view (x-y)"),
    ] {
        let names = ["x (m)", "y (m)", "z (m)"];
        let (xr, yr) = bounds(a, b);
        let (y_lo, y_hi) = (yr.start, yr.end);
        let mut chart = ChartBuilder::on(area)
            .caption(
                format!("hand paths, {title}, by interaction-mesh class"),
                ("sans-serif", 16),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(xr, yr)?;
        chart
            .configure_mesh()
            .x_desc(names[a])
            .y_desc(names[b])
            .draw()?;
        let grey = RGBColor(120, 120, 120);
        if b == 2 {
            // The bar runs along y: a disk in the side view.
            let pts: Vec<(f64, f64)> = (0..=40)
                .map(|k| {
                    let t = k as f64 / 40.0 * std::f64::consts::TAU;
                    (
                        bar.a.x + bar.radius * t.cos(),
                        bar.a.z + bar.radius * t.sin(),
                    )
                })
                .collect();
            chart.draw_series(std::iter::once(Polygon::new(pts, grey.filled())))?;
        } else {
            chart.draw_series(std::iter::once(Rectangle::new(
                [
                    (bar.a.x - bar.radius, y_lo.max(bar.a.y)),
                    (bar.a.x + bar.radius, y_hi.min(bar.b.y)),
                ],
                grey.filled(),
            )))?;
        }
        for (p, &l) in paths.iter().zip(labels) {
            chart.draw_series(LineSeries::new(
                p.iter().map(|v| (v[a], v[b])),
                class_colour(l).mix(0.6),
            ))?;
        }
        let (tx, ty) = (
            [target.x, target.y, target.z][a],
            [target.x, target.y, target.z][b],
        );
        chart.draw_series(std::iter::once(Cross::new(
            (tx, ty),
            8,
            BLACK.stroke_width(2),
        )))?;
    }
    root.present()?;
    Ok(())
}
