//! `mom cluster`: persistent-homology clustering of trajectories from a `.npy` array or a dataset file, with
//! `clusters.json` and plots.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::ValueEnum;
use homology_cluster::{
    ClusterOptions, HalfLifeOptions, Step, cluster_trajectories_observed, memory_estimate,
    plot_barcode, plot_persistence_diagram, plot_trajectories,
};
use memory_of_motion::cluster_input::{ClusterSource, So2Mode};
use memory_of_motion::{MomError, dataset_file};
use traj_distance::{JoinMode, Trajectories};

use crate::generate_cmd::default_threads;
use crate::parse_list;

#[derive(Clone, Copy, ValueEnum)]
pub enum JoinArg {
    /// Join pairs whose points coincide within the tolerance.
    Auto,
    /// Join all pairs (an error if some points differ).
    Yes,
    /// Never join.
    No,
}

impl From<JoinArg> for JoinMode {
    fn from(j: JoinArg) -> Self {
        match j {
            JoinArg::Auto => JoinMode::Auto,
            JoinArg::Yes => JoinMode::Yes,
            JoinArg::No => JoinMode::No,
        }
    }
}

#[derive(clap::Args)]
pub struct ClusterArgs {
    /// Trajectories: a float64 `.npy` array of shape N x T x M (C order) or a dataset file (its state
    /// trajectories).
    input: PathBuf,
    /// Output folder for `clusters.json` and the plots.
    #[arg(long)]
    out: PathBuf,
    /// Dimensions to use, comma-separated indices (default: all).
    #[arg(long)]
    dims: Option<String>,
    /// One weight per used dimension, comma-separated (relative scaling of units).
    #[arg(long, allow_hyphen_values = true)]
    scale: Option<String>,
    /// Resample every trajectory to this many knots (natural cubic spline) first.
    #[arg(long)]
    resample: Option<usize>,
    /// Keep every k-th knot (and the last) of every trajectory.
    #[arg(long, default_value_t = 1)]
    knot_stride: usize,
    /// Douglas-Peucker tolerance: replace nearly straight runs of knots by one segment.
    #[arg(long)]
    simplify: Option<f64>,
    /// Persistent homology on every s-th trajectory only (labels use all).
    #[arg(long, default_value_t = 1)]
    filtration_stride: usize,
    /// ... and on every k-th knot of those.
    #[arg(long, default_value_t = 1)]
    filtration_knot_stride: usize,
    /// Half-life rule: stop at a lifetime below this fraction of the previous one.
    #[arg(long, default_value_t = 0.8)]
    cutoff_ratio: f64,
    /// Half-life rule: stop at a lifetime below this.
    #[arg(long, default_value_t = 0.1)]
    min_lifetime: f64,
    /// Join the first segments of trajectories that share their start.
    #[arg(long, value_enum, default_value_t = JoinArg::Auto)]
    join_starts: JoinArg,
    /// Join the last segments of trajectories that share their end.
    #[arg(long, value_enum, default_value_t = JoinArg::Auto)]
    join_ends: JoinArg,
    /// Absolute distance (in the scaled space) under which start or end points count as shared
    /// (default: 1e-9 of the bounding-box diagonal).
    #[arg(long)]
    join_tolerance: Option<f64>,
    /// Map paper-cartpole states to [x, cos th, sin th, xd, thd] (the default for paper-cartpole datasets).
    #[arg(long, conflicts_with = "no_so2")]
    so2: bool,
    /// Keep paper-cartpole states as [x, th, xd, thd].
    #[arg(long)]
    no_so2: bool,
    /// Dimensions (of the input, after --so2) of the trajectory plot.
    #[arg(long, default_value = "0,1")]
    plot_dims: String,
    /// Refuse inputs whose matrices would need more than this many GiB (default: the available memory).
    #[arg(long)]
    max_memory_gib: Option<f64>,
    /// Stop the filtration at this distance (default: the enclosing radius; bars alive there are essential).
    #[arg(long)]
    threshold: Option<f64>,
    /// Skip the edge collapse that runs before the persistent homology (it keeps the barcode and is usually
    /// much faster on trajectory data; turn it off to compare).
    #[arg(long)]
    no_collapse: bool,
    /// Worker threads.
    #[arg(long, default_value_t = default_threads())]
    threads: usize,
}

const GIB: f64 = (1u64 << 30) as f64;

fn parse_indices(what: &str, s: &str) -> Result<Vec<usize>, MomError> {
    s.split(',')
        .enumerate()
        .map(|(i, tok)| {
            let tok = tok.trim();
            tok.parse::<usize>().map_err(|_| {
                MomError::InvalidInput(format!("{what} entry {i} `{tok}` is not an index"))
            })
        })
        .collect()
}

/// `MemAvailable` from `/proc/meminfo`, else 8 GiB.
fn available_memory_bytes() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("MemAvailable:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<u64>().ok())
        })
        .map_or(8 << 30, |kb| kb * 1024)
}

fn options(args: &ClusterArgs) -> Result<ClusterOptions, MomError> {
    let positive = |name: &str, v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(MomError::InvalidInput(format!(
                "{name} is {v}; it must be finite and >= 0"
            )))
        }
    };
    positive("--cutoff-ratio", args.cutoff_ratio)?;
    positive("--min-lifetime", args.min_lifetime)?;
    if args.threads == 0 {
        return Err(MomError::InvalidInput(
            "--threads must be at least 1".into(),
        ));
    }
    Ok(ClusterOptions {
        dims: args
            .dims
            .as_deref()
            .map(|d| parse_indices("--dims", d))
            .transpose()?,
        weights: args
            .scale
            .as_deref()
            .map(|s| parse_list("--scale", s))
            .transpose()?,
        resample: args.resample,
        knot_stride: args.knot_stride,
        simplify: args.simplify,
        filtration_trajectory_stride: args.filtration_stride,
        filtration_knot_stride: args.filtration_knot_stride,
        half_life: HalfLifeOptions {
            cutoff_ratio: args.cutoff_ratio,
            min_lifetime: args.min_lifetime,
        },
        join_starts: args.join_starts.into(),
        join_ends: args.join_ends.into(),
        join_tolerance: args.join_tolerance,
        n_threads: args.threads,
        collapse: !args.no_collapse,
        threshold: args.threshold,
        ..ClusterOptions::default()
    })
}

fn spinner() -> indicatif::ProgressBar {
    // Drawn on standard error; indicatif hides it when standard error is not a terminal.
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    bar.enable_steady_tick(Duration::from_millis(120));
    bar
}

pub fn run_cluster(args: &ClusterArgs) -> Result<(), MomError> {
    let total = Instant::now();
    let mut opts = options(args)?;
    let plot_dims = parse_indices("--plot-dims", &args.plot_dims)?;
    let [pa, pb] = plot_dims[..] else {
        return Err(MomError::InvalidInput(format!(
            "--plot-dims needs two indices, got {}",
            plot_dims.len()
        )));
    };
    let so2 = match (args.so2, args.no_so2) {
        (true, _) => So2Mode::Yes,
        (_, true) => So2Mode::No,
        _ => So2Mode::Auto,
    };
    let bar = spinner();
    bar.set_message(format!("reading {}", args.input.display()));
    let t0 = Instant::now();
    let source = ClusterSource::open(&args.input, so2)?;
    let (n, t, m) = source.shape();
    // Refuse before reading the values (or allocating any matrix) if it cannot fit.
    let limit = args
        .max_memory_gib
        .map_or_else(available_memory_bytes, |g| {
            if g.is_finite() && g > 0.0 {
                (g * GIB) as u64
            } else {
                0
            }
        });
    let est = memory_estimate(n, t, m, &opts);
    let input_bytes = (n as u64)
        .saturating_mul(t as u64 * m as u64)
        .saturating_mul(8);
    let needed = if opts.simplify.is_some() {
        // Simplification can shrink the segment matrix a lot; the library's cap checks the real size.
        est.total_bytes - est.segment_matrix_bytes + input_bytes
    } else {
        est.total_bytes + input_bytes
    };
    if needed > limit {
        bar.finish_and_clear();
        return Err(MomError::InvalidInput(format!(
            "{}: {n} x {t} x {m} would need about {:.2} GiB ({} segments: segment matrix {:.2} GiB; pairwise \
             matrix {:.2} GiB; trajectories {:.2} GiB) but the limit is {:.2} GiB{}; reduce it with \
             --filtration-stride, --filtration-knot-stride, --knot-stride or --simplify",
            args.input.display(),
            needed as f64 / GIB,
            est.n_segments,
            est.segment_matrix_bytes as f64 / GIB,
            est.pairwise_bytes as f64 / GIB,
            (est.trajectories_bytes + input_bytes) as f64 / GIB,
            limit as f64 / GIB,
            if args.max_memory_gib.is_some() {
                " (--max-memory-gib)"
            } else {
                " (available memory)"
            }
        )));
    }
    opts.max_matrix_bytes = limit;
    // The pipeline counts the segment matrix it holds (its real size, after any simplification) against
    // this cap and gives ripser-rs the rest.
    opts.persistence_memory_cap_bytes = Some(
        limit
            .saturating_sub(est.total_bytes.saturating_sub(est.segment_matrix_bytes) + input_bytes),
    );
    let input = source.load()?;
    let read_s = t0.elapsed().as_secs_f64();
    let traj = Trajectories::new(&input.data, n, t, m)
        .map_err(|e| MomError::InvalidInput(e.to_string()))?;
    if pa >= m || pb >= m {
        bar.finish_and_clear();
        return Err(MomError::InvalidInput(format!(
            "--plot-dims {pa},{pb} out of range for {m} dimensions"
        )));
    }
    let report = cluster_trajectories_observed(&traj, &opts, &mut |step: Step| {
        bar.set_message(step.to_string());
    })
    .map_err(|e| {
        bar.finish_and_clear();
        MomError::InvalidInput(e.to_string())
    })?;

    bar.set_message("plots");
    let t0 = Instant::now();
    std::fs::create_dir_all(&args.out).map_err(|source| MomError::Io {
        path: args.out.clone(),
        source,
    })?;
    let name = args
        .input
        .file_name()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let plot_err =
        |e: homology_cluster::HomologyClusterError| MomError::InvalidInput(e.to_string());
    let cut = Some(report.half_life.cut_lifetime);
    for ext in ["svg", "png"] {
        let file = |stem: &str| args.out.join(format!("{stem}.{ext}"));
        plot_persistence_diagram(
            &file("diagram"),
            &report.h0,
            &report.h1,
            cut,
            &format!("{name}: persistence ({} clusters)", report.num_clusters),
        )
        .map_err(plot_err)?;
        plot_barcode(
            &file("barcode"),
            &report.h0,
            &report.h1,
            &format!("{name}: barcode"),
        )
        .map_err(plot_err)?;
        plot_trajectories(
            &file("trajectories"),
            &traj,
            &report.labels,
            (pa, pb),
            &format!("{name}: clusters"),
        )
        .map_err(plot_err)?;
    }
    let plots_s = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();

    let json = clusters_json(
        args,
        &input.description,
        (n, t, m),
        &opts,
        &report,
        est,
        read_s,
        plots_s,
        total,
    )?;
    let path = args.out.join("clusters.json");
    dataset_file::write_atomic(&path, json.as_bytes())?;
    for w in &report.warnings {
        eprintln!("mom: warning: {w}");
    }
    eprintln!(
        "{} clusters of {n} trajectories ({} segments in the filtration) in {:.2} s -> {}",
        report.num_clusters,
        report.n_segments,
        total.elapsed().as_secs_f64(),
        path.display()
    );
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn clusters_json(
    args: &ClusterArgs,
    description: &str,
    (n, t, m): (usize, usize, usize),
    opts: &ClusterOptions,
    report: &homology_cluster::ClusterReport,
    est: homology_cluster::MemoryEstimate,
    read_s: f64,
    plots_s: f64,
    total: Instant,
) -> Result<String, MomError> {
    let mut obj = match serde_json::to_value(report) {
        Ok(serde_json::Value::Object(o)) => o,
        _ => return Err(MomError::InvalidInput("cannot encode the report".into())),
    };
    let mut timings = match obj.remove("timings") {
        Some(serde_json::Value::Object(o)) => o,
        _ => serde_json::Map::new(),
    };
    timings.insert("read_s".into(), read_s.into());
    timings.insert("plots_s".into(), plots_s.into());
    timings.insert("command_s".into(), total.elapsed().as_secs_f64().into());
    obj.insert("timings".into(), timings.into());
    obj.insert("input".into(), path_str(&args.input).into());
    obj.insert("input_description".into(), description.into());
    obj.insert("shape".into(), serde_json::json!([n, t, m]));
    obj.insert(
        "memory_estimate".into(),
        serde_json::to_value(est).unwrap_or(serde_json::Value::Null),
    );
    obj.insert(
        "options".into(),
        serde_json::json!({
            "dims": opts.dims,
            "scale": opts.weights,
            "resample": opts.resample,
            "knot_stride": opts.knot_stride,
            "simplify": opts.simplify,
            "filtration_stride": opts.filtration_trajectory_stride,
            "filtration_knot_stride": opts.filtration_knot_stride,
            "cutoff_ratio": opts.half_life.cutoff_ratio,
            "min_lifetime": opts.half_life.min_lifetime,
            "join_starts": format!("{:?}", opts.join_starts).to_lowercase(),
            "join_ends": format!("{:?}", opts.join_ends).to_lowercase(),
            "join_tolerance": opts.join_tolerance,
            "threads": opts.n_threads,
            "collapse": opts.collapse,
            "threshold": opts.threshold,
        }),
    );
    serde_json::to_string_pretty(&serde_json::Value::Object(obj))
        .map_err(|e| MomError::InvalidInput(format!("cannot encode the report: {e}")))
}

fn path_str(p: &Path) -> String {
    p.display().to_string()
}
