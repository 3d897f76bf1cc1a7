//! `cargo xtask cartpole`: the paper's cart-pole swing-up clustering (Sec. "Cartpole swing-up").
//!
//! 1. Generate the zero-start set (`x0 = 0`, initial controls in +-5 N, 100 starts x 1 solution, seed 0) and
//!    the random-start set (starts uniform in +-(1 m, pi, 1 m/s, pi/2 rad/s), 40 starts x 10 solutions, seed 1;
//!    `--full`: the paper's 50 x 10 = 500) with Box-FDDP.
//! 2. Cluster both in SO(2) form `[x, cos th, sin th, xd, thd]` with the velocities scaled by
//!    `--velocity-scale` (default 0.2 = 1/5). Starts are joined only where they coincide (`JoinMode::Auto`):
//!    all of them in the zero-start set, none in the random one. Ends are joined within the tolerance
//!    implied by the acceptance test: the terminal cost is `w |phi(x_T) - phi(goal)|^2` (`w = 100`, `phi` the
//!    SO(2) map), so an accepted end lies within `sqrt(c_max / w)` of the goal and two accepted ends within
//!    `2 sqrt(c_max / w)` of each other (times the largest weight, which is 1): 0.2 for the zero-start set
//!    (`c_max = 1`), 0.063 for the random one (`c_max = 0.1`).
//! 3. The persistent homology is computed on a subsample (every s-th trajectory so that about 25 remain,
//!    every 2nd knot: about 600 segments); labels use every trajectory.
//! 4. Write `results/cartpole/summary.json`, the datasets (`*.momd` and `*_npy/`) and the plots.

use std::path::Path;
use std::time::Instant;

use anyhow::{Result, bail};
use homology_cluster::plot_persistence_diagram;
use memory_of_motion::families::CartpoleFamily;
use memory_of_motion::{
    Clustering, Dataset, FeatureSpace, GenerationParams, NoProgress, ProblemFamily, cluster_family,
    dataset_file, generate, label_agreement, mean_sd,
};
use serde_json::json;

use crate::plots::{Band, Line, Panel, class_colour, grid};

/// The swing direction of every solution (the ground truth the labels are compared with).
fn swing_direction(ds: &Dataset) -> Vec<usize> {
    CartpoleFamily::swing_direction(&ds.states, ds.knots())
}

struct SetResult {
    ds: Dataset,
    report: homology_cluster::ClusterReport,
    clustering: Clustering,
    generation_s: f64,
}

fn run_set(
    name: &str,
    family: &CartpoleFamily,
    params: &GenerationParams,
    out: &Path,
) -> Result<SetResult> {
    let t0 = Instant::now();
    let ds = generate(family, params, &NoProgress)?;
    let generation_s = t0.elapsed().as_secs_f64();
    if ds.len() < 2 {
        bail!("{name}: only {} accepted solutions", ds.len());
    }
    let npy = out.join(format!("{name}_npy"));
    std::fs::create_dir_all(&npy)?;
    ds.export_npy(&npy)?;
    let feats = family.features(&ds.states, ds.knots())?;
    std::fs::write(
        npy.join("states_so2.npy"),
        memory_of_motion::npy_bytes(
            &feats.data,
            &[ds.len() as u64, ds.knots() as u64, feats.n_dims as u64],
        )?,
    )?;
    let opts = family.cluster_options(ds.len()).threads(params.threads);
    let clustering = cluster_family(
        family,
        &ds,
        FeatureSpace::Family,
        &opts,
        &mut homology_cluster::NoClusterObserver,
    )?;
    let Some(report) = clustering.report.clone() else {
        bail!("{name}: the clustering kept no report");
    };
    let ds = ds.with_clustering(clustering.clone())?;
    dataset_file::save(&out.join(format!("{name}.momd")), &ds)?;
    println!(
        "{name}: {} solutions from {} starts (acceptance {:.1}%, {:.1} s); {} clusters (H1 lifetimes {:.3?}), \
         persistent homology of {} segments in {:.1} s",
        ds.len(),
        ds.n_starts,
        100.0 * ds.acceptance_rate(),
        generation_s,
        report.num_clusters,
        &report.half_life.lifetimes_desc[..report.half_life.lifetimes_desc.len().min(4)],
        report.n_segments,
        report.timings.segment_matrix_s + report.timings.persistence_s
    );
    plots(name, &ds, &report, out)?;
    Ok(SetResult {
        ds,
        report,
        clustering,
        generation_s,
    })
}

fn plots(name: &str, ds: &Dataset, r: &homology_cluster::ClusterReport, out: &Path) -> Result<()> {
    let dt = 1.0 / ds.horizon as f64; // plotted against normalised time
    let k = r.num_clusters;
    let names = ["x (m)", "theta (rad)", "xdot (m/s)", "thetadot (rad/s)"];
    let mut panels: Vec<Panel> = names
        .iter()
        .map(|n| Panel {
            title: n.to_string(),
            x_desc: "time (normalised)".into(),
            y_desc: n.to_string(),
            lines: Vec::new(),
            bands: Vec::new(),
            log: false,
        })
        .collect();
    let mut seen = vec![false; k];
    for i in 0..ds.len() {
        let s = ds.states_of(i);
        let c = r.labels[i];
        for (d, p) in panels.iter_mut().enumerate() {
            p.lines.push(Line {
                points: (0..ds.knots())
                    .map(|t| (t as f64 * dt, s[t * 4 + d]))
                    .collect(),
                colour: class_colour(c),
                width: 1,
                label: (!seen[c] && d == 0).then(|| format!("class {c}")),
            });
        }
        seen[c] = true;
    }
    grid(&out.join(format!("{name}_states")), &panels, 2, (520, 360))?;

    let controls: Vec<&[f64]> = (0..ds.len()).map(|i| ds.controls_of(i)).collect();
    let mut lines = Vec::new();
    let mut seen = vec![false; k];
    for (i, u) in controls.iter().enumerate() {
        let c = r.labels[i];
        lines.push(Line {
            points: u
                .iter()
                .enumerate()
                .map(|(t, v)| (t as f64 * dt, *v))
                .collect(),
            colour: class_colour(c),
            width: 1,
            label: (!seen[c]).then(|| format!("class {c}")),
        });
        seen[c] = true;
    }
    let ctrl = Panel {
        title: format!("{name}: controls by class"),
        x_desc: "time (normalised)".into(),
        y_desc: "u (N)".into(),
        lines,
        bands: Vec::new(),
        log: false,
    };
    let mut mean_lines = Vec::new();
    let mut bands = Vec::new();
    let mut add = |rows: &[&[f64]], colour, label: String| {
        let len = rows.first().map_or(0, |r| r.len());
        let ms: Vec<(f64, f64)> = (0..len)
            .map(|k| mean_sd(&rows.iter().map(|r| r[k]).collect::<Vec<_>>()))
            .collect();
        mean_lines.push(Line {
            points: ms
                .iter()
                .enumerate()
                .map(|(t, m)| (t as f64 * dt, m.0))
                .collect(),
            colour,
            width: 3,
            label: Some(label),
        });
        bands.push(Band {
            points: ms
                .iter()
                .enumerate()
                .map(|(t, m)| (t as f64 * dt, m.0 - m.1, m.0 + m.1))
                .collect(),
            colour,
        });
    };
    for c in 0..k {
        let rows: Vec<&[f64]> = controls
            .iter()
            .zip(&r.labels)
            .filter(|(_, l)| **l == c)
            .map(|(u, _)| *u)
            .collect();
        add(&rows, class_colour(c), format!("class {c} mean +- std"));
    }
    add(&controls, plotters::style::BLACK, "all: mean +- std".into());
    let means = Panel {
        title: format!("{name}: control mean and std"),
        x_desc: "time (normalised)".into(),
        y_desc: "u (N)".into(),
        lines: mean_lines,
        bands,
        log: false,
    };
    grid(
        &out.join(format!("{name}_controls")),
        &[ctrl, means],
        2,
        (560, 400),
    )?;
    for ext in ["svg", "png"] {
        plot_persistence_diagram(
            &out.join(format!("{name}_diagram.{ext}")),
            &r.h0,
            &r.h1,
            Some(r.half_life.cut_lifetime),
            &format!("cart-pole {name}: {} classes", r.num_clusters),
        )?;
    }
    Ok(())
}

pub fn run(args: &crate::Flags) -> Result<()> {
    let out = args.out_dir("cartpole")?;
    let threads = args.threads()?;
    let full = args.flag("full");
    let velocity_scale = args.f64_or("velocity-scale", 0.2)?;
    let zero_starts = args.usize_or("zero-starts", 100)?;
    let random_starts = args.usize_or("random-starts", if full { 50 } else { 40 })?;
    let per_start = args.usize_or("per-start", 10)?;
    let seed = args.usize_or("seed", 0)? as u64;
    let params = |n_starts, solutions_per_start, seed| GenerationParams {
        n_starts,
        solutions_per_start,
        max_attempts_per_start: 100,
        max_iter: 1000,
        seed,
        threads,
    };
    let zero_sc = CartpoleFamily {
        velocity_scale,
        ..CartpoleFamily::zero_start()
    };
    let zero = run_set("zero_start", &zero_sc, &params(zero_starts, 1, seed), &out)?;
    let rand_sc = CartpoleFamily {
        velocity_scale,
        ..CartpoleFamily::random_starts()
    };
    let random = run_set(
        "random_start",
        &rand_sc,
        &params(random_starts, per_start, seed + 1),
        &out,
    )?;

    // The velocity scaling: how many classes each set gives (random set only: its filtration is fast).
    let mut sweep = Vec::new();
    for s in [1.0, 0.5, 0.2, 0.1, 0.05] {
        let opts = rand_sc
            .cluster_options_scaled(random.ds.len(), s)
            .threads(threads);
        let r = cluster_family(
            &rand_sc,
            &random.ds,
            FeatureSpace::Family,
            &opts,
            &mut homology_cluster::NoClusterObserver,
        )?;
        sweep.push(json!({
            "velocity_scale": s,
            "num_clusters_random_start": r.num_clusters,
            "h1_lifetimes_desc": &r.h1_lifetimes[..r.h1_lifetimes.len().min(4)],
        }));
        println!(
            "velocity scale {s}: random start {} clusters",
            r.num_clusters
        );
    }

    let swing = swing_direction(&zero.ds);
    let set_json = |s: &SetResult, sc: &CartpoleFamily| {
        let r = &s.report;
        json!({
            "n_solutions": s.ds.len(),
            "n_starts": s.ds.n_starts,
            "n_attempts": s.ds.n_attempts,
            "acceptance_rate": s.ds.acceptance_rate(),
            "seed": s.ds.seed,
            "num_clusters": r.num_clusters,
            "cluster_sizes": s.clustering.sizes(),
            "h1": r.h1,
            "h1_lifetimes_desc": &r.half_life.lifetimes_desc[..r.half_life.lifetimes_desc.len().min(8)],
            "separating_distance": r.separating_distance,
            "n_segments": r.n_segments,
            "n_filtration_trajectories": r.n_filtration_trajectories,
            "joined_start_pairs": r.joined_start_pairs,
            "joined_end_pairs": r.joined_end_pairs,
            "end_join_tolerance": sc.end_tolerance(),
            "labels_match_swing_direction": label_agreement(&r.labels, &swing_direction(&s.ds)),
            "generation_seconds": s.generation_s,
            "filtration_seconds": r.timings.segment_matrix_s + r.timings.persistence_s,
            "timings": r.timings,
            "warnings": r.warnings,
        })
    };
    let summary = json!({
        "n_solutions": zero.ds.len() + random.ds.len(),
        "n_starts": zero.ds.n_starts + random.ds.n_starts,
        "acceptance_rate": (zero.ds.len() + random.ds.len()) as f64
            / (zero.ds.n_attempts + random.ds.n_attempts).max(1) as f64,
        "num_clusters_zero_start": zero.report.num_clusters,
        "num_clusters_random_start": random.report.num_clusters,
        "cluster_sizes": {
            "zero_start": zero.clustering.sizes(),
            "random_start": random.clustering.sizes(),
        },
        "labels_match_swing_direction": label_agreement(&zero.report.labels, &swing),
        "generation_seconds": zero.generation_s + random.generation_s,
        "filtration_seconds": zero.report.timings.segment_matrix_s + zero.report.timings.persistence_s
            + random.report.timings.segment_matrix_s + random.report.timings.persistence_s,
        "velocity_scale": velocity_scale,
        "features": "[x, cos th, sin th, xd, thd], velocities scaled",
        "threads": threads,
        "full": full,
        "zero_start": set_json(&zero, &zero_sc),
        "random_start": set_json(&random, &rand_sc),
        "velocity_scale_sweep": sweep,
    });
    crate::write_json(&out.join("summary.json"), &summary)?;
    println!(
        "zero start: {} classes, labels match the swing direction: {:.3}; random start: {} classes -> {}",
        zero.report.num_clusters,
        label_agreement(&zero.report.labels, &swing),
        random.report.num_clusters,
        out.display()
    );
    Ok(())
}
