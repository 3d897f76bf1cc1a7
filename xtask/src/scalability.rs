//! `cargo xtask scalability`: filtration time against the number of trajectories `N` and knots `T`
//! (Sec. "Scalability", Fig. 4).
//!
//! Trajectories are `N` evenly spaced solutions of the cart-pole random-start set
//! (`results/cartpole/random_start.momd` if `cargo xtask cartpole` wrote it, else generated the same way: 40
//! starts x 10, seed 1), in SO(2) form with the velocities scaled by 1/5, resampled in time to `T` knots with a
//! natural cubic spline. The filtration time is the segment distance matrix plus the persistent homology (H0
//! and H1) of all `N (T - 1)` segments; the labels are not part of it. A curve `a (N (T - 1))^2` is fitted
//! through the measurements by least squares (the paper's expected `O((N (T - 1))^2)`), and a power law
//! `b (N (T - 1))^p` on log-log axes for the observed exponent.
//!
//! Defaults: `N` in {8, 16, 32, 48}, `T` in {5, 10, ..., 30} (a few minutes on 2 cores); `--full`: `N` in
//! {8, 16, 32, 48} and `T` in {5, 11, ..., 47}.

use std::time::Instant;

use anyhow::Result;
use homology_cluster::{ClusterOptions, cluster_trajectories};
use memory_of_motion::families::CartpoleFamily;
use memory_of_motion::{GenerationParams, NoProgress, ProblemFamily, dataset_file, generate};
use serde_json::json;
use traj_distance::{Preprocess, Trajectories};

use crate::plots::{Line, Panel, class_colour, grid};

/// The authors' figures (Sec. "Scalability" and "Quadrotor", single core of an i7-9850H).
const PAPER_N48_ROW_SECONDS: f64 = 3657.0;
const PAPER_SE2_SEGMENTS: usize = 2450;
const PAPER_SE2_SECONDS: f64 = 204.0;

pub fn run(args: &crate::Flags) -> Result<()> {
    let out = args.out_dir("scalability")?;
    let threads = args.threads()?;
    let full = args.flag("full");
    let ns: Vec<usize> = match args.usize_list("n")? {
        Some(v) => v,
        None if full => vec![8, 16, 32, 48],
        None => vec![8, 16, 32, 48],
    };
    let ts: Vec<usize> = match args.usize_list("t")? {
        Some(v) => v,
        None if full => (5..=47).step_by(6).collect(),
        None => vec![5, 10, 15, 20, 25, 30],
    };
    let family = CartpoleFamily::random_starts();
    let cached = crate::workspace_root().join("results/cartpole/random_start.momd");
    let ds = if cached.exists() && !args.flag("regenerate") {
        dataset_file::load(&cached)?
    } else {
        let p = GenerationParams {
            n_starts: 40,
            solutions_per_start: 10,
            max_attempts_per_start: 100,
            max_iter: 1000,
            seed: 1,
            threads,
        };
        generate(&family, &p, &NoProgress)?
    };
    let feats = family.features(&ds.states, ds.knots())?.data;
    let (n_all, knots) = (ds.len(), ds.knots());
    let mut rows = Vec::new();
    for &n in &ns {
        let n = n.min(n_all);
        let idx: Vec<usize> = (0..n).map(|i| i * n_all / n).collect();
        let mut sub = Vec::with_capacity(n * knots * 5);
        for &i in &idx {
            sub.extend_from_slice(&feats[i * knots * 5..(i + 1) * knots * 5]);
        }
        let traj = Trajectories::new(&sub, n, knots, 5)?;
        for &t in &ts {
            let opts = ClusterOptions {
                preprocess: Preprocess::new()
                    .weights(vec![1.0, 1.0, 1.0, 0.2, 0.2])
                    .resample(t),
                join_tolerance: Some(family.end_tolerance()),
                ..ClusterOptions::default()
            }
            .threads(threads);
            let t0 = Instant::now();
            let r = cluster_trajectories(&traj, &opts)?;
            let wall = t0.elapsed().as_secs_f64();
            let filtration = r.timings.segment_matrix_s + r.timings.persistence_s;
            println!(
                "N = {n:3}, T = {t:3}: {:5} segments, filtration {filtration:8.3} s ({} clusters)",
                r.n_segments, r.num_clusters
            );
            rows.push(json!({
                "n": n, "t": t, "segments": r.n_segments,
                "segment_matrix_s": r.timings.segment_matrix_s,
                "persistence_s": r.timings.persistence_s,
                "filtration_s": filtration,
                "total_s": wall,
                "num_clusters": r.num_clusters,
            }));
        }
    }
    let get = |r: &serde_json::Value, k: &str| r[k].as_f64().unwrap_or(0.0);
    // Least squares a x^2 through the origin, x = N (T - 1).
    let (sxy, sxx) = rows.iter().fold((0.0, 0.0), |(a, b), r| {
        let x2 = get(r, "segments").powi(2);
        (a + get(r, "filtration_s") * x2, b + x2 * x2)
    });
    let a = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    // Power law on log-log axes.
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| get(r, "filtration_s") > 0.0)
        .map(|r| (get(r, "segments").ln(), get(r, "filtration_s").ln()))
        .collect();
    let m = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / m,
        pts.iter().map(|p| p.1).sum::<f64>() / m,
    );
    let cov = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>();
    let var = pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    let exponent = if var > 0.0 { cov / var } else { f64::NAN };
    let prefactor = (my - exponent * mx).exp();
    let power = |x: f64| prefactor * x.powf(exponent);
    let n48_row: Vec<f64> = (5..=47).map(|t| 48.0 * (t as f64 - 1.0)).collect();
    let n48_quadratic: f64 = n48_row.iter().map(|x| a * x * x).sum();
    let n48_power: f64 = n48_row.iter().map(|&x| power(x)).sum();
    let se2 = PAPER_SE2_SEGMENTS as f64;

    // Plot: time against T per N with the fitted curves; time against N (T - 1) on log-log axes.
    let mut by_t = Vec::new();
    for (c, &n) in ns.iter().enumerate() {
        let n = n.min(n_all);
        let colour = class_colour(c);
        let mine: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r["n"] == n)
            .map(|r| (get(r, "t"), get(r, "filtration_s")))
            .collect();
        by_t.push(Line {
            points: ts
                .iter()
                .map(|&t| (t as f64, a * (n as f64 * (t as f64 - 1.0)).powi(2)))
                .collect(),
            colour,
            width: 1,
            label: None,
        });
        by_t.push(Line {
            points: mine,
            colour,
            width: 3,
            label: Some(format!("N = {n} (thin: a (N(T-1))^2)")),
        });
    }
    let xs: Vec<f64> = {
        let mut v: Vec<f64> = rows.iter().map(|r| get(r, "segments")).collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let mut loglog = vec![
        Line {
            points: xs.iter().map(|&x| (x, a * x * x)).collect(),
            colour: plotters::style::BLACK,
            width: 1,
            label: Some(format!("a x^2, a = {a:.3e} s")),
        },
        Line {
            points: xs.iter().map(|&x| (x, power(x))).collect(),
            colour: plotters::style::RED,
            width: 1,
            label: Some(format!("fit x^{exponent:.2}")),
        },
    ];
    // Measurements as short horizontal ticks.
    for r in &rows {
        let (x, y) = (get(r, "segments"), get(r, "filtration_s"));
        if y > 0.0 {
            loglog.push(Line {
                points: vec![(x / 1.06, y), (x * 1.06, y)],
                colour: class_colour(1),
                width: 3,
                label: None,
            });
        }
    }
    grid(
        &out.join("scalability"),
        &[
            Panel {
                title: "filtration time against T".into(),
                x_desc: "T (knots)".into(),
                y_desc: "seconds".into(),
                lines: by_t,
                bands: Vec::new(),
                log: false,
            },
            Panel {
                title: "filtration time against N (T - 1)".into(),
                x_desc: "segments N (T - 1)".into(),
                y_desc: "seconds".into(),
                lines: loglog,
                bands: Vec::new(),
                log: true,
            },
        ],
        2,
        (560, 420),
    )?;
    let summary = json!({
        "dataset": "cart-pole random starts, SO(2) form, velocities x 0.2, cubic resampling in time",
        "threads": threads,
        "ns": ns,
        "ts": ts,
        "rows": rows,
        "fit_quadratic_a_seconds": a,
        "fit_power_law": {"prefactor": prefactor, "exponent": exponent},
        "paper": {
            "n48_row_t5_to_47_seconds": PAPER_N48_ROW_SECONDS,
            "se2_segments": PAPER_SE2_SEGMENTS,
            "se2_seconds": PAPER_SE2_SECONDS,
            "machine": "one core of an Intel Core i7-9850H (Ripser)",
        },
        "ours_extrapolated": {
            "n48_row_t5_to_47_seconds_quadratic": n48_quadratic,
            "n48_row_t5_to_47_seconds_power_law": n48_power,
            "segments_2450_seconds_quadratic": a * se2 * se2,
            "segments_2450_seconds_power_law": power(se2),
            "note": "extrapolated from the fits (T = 5, 6, ..., 47 for the N = 48 row); not measured",
        },
    });
    crate::write_json(&out.join("summary.json"), &summary)?;
    println!(
        "fit: a = {a:.3e} s per segment^2, power law exponent {exponent:.2}; N = 48 row (T = 5..47) extrapolated \
         {n48_quadratic:.0} s (quadratic) / {n48_power:.0} s (power law) vs the paper's {PAPER_N48_ROW_SECONDS} s; \
         2450 segments {:.0} s / {:.0} s vs {PAPER_SE2_SECONDS} s -> {}",
        a * se2 * se2,
        power(se2),
        out.display()
    );
    Ok(())
}
