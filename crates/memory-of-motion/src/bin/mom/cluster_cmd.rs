//! `mom cluster`: persistent-homology clustering of trajectories from a `.npy` array or a dataset file, with
//! `clusters.json` and plots.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::ValueEnum;
use homology_cluster::{
    ClusterOptions, Step, memory_estimate, plot_barcode, plot_persistence_diagram,
    plot_trajectories,
};
use memory_of_motion::cluster_input::ClusterSource;
use memory_of_motion::{
    Clustering, FeatureSpace, Features, MomError, cluster_features, dataset_file,
};
use traj_distance::{JoinMode, Preprocess, Trajectories};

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
    /// Output folder for `clusters.json` and the plots (and, for a dataset file, `labelled.momd`: the dataset
    /// carrying its clustering, for `mom train`).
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
    /// Keep every k-th knot (and the last) of every trajectory (default 1).
    #[arg(long)]
    knot_stride: Option<usize>,
    /// Douglas-Peucker tolerance: replace nearly straight runs of knots by one segment.
    #[arg(long)]
    simplify: Option<f64>,
    /// Persistent homology on every s-th trajectory only (labels use all; default 1, or the family's).
    #[arg(long)]
    filtration_stride: Option<usize>,
    /// ... and on every k-th knot of those (default 1, or the family's).
    #[arg(long)]
    filtration_knot_stride: Option<usize>,
    /// Half-life rule: stop at a lifetime below this fraction of the previous one (default 0.8).
    #[arg(long)]
    cutoff_ratio: Option<f64>,
    /// Half-life rule: stop at a lifetime below this (default 0.1).
    #[arg(long)]
    min_lifetime: Option<f64>,
    /// Join the first segments of trajectories that share their start (default auto).
    #[arg(long, value_enum)]
    join_starts: Option<JoinArg>,
    /// Join the last segments of trajectories that share their end (default auto).
    #[arg(long, value_enum)]
    join_ends: Option<JoinArg>,
    /// Absolute distance (in the scaled space) under which start or end points count as shared
    /// (default: 1e-9 of the bounding-box diagonal, or the family's).
    #[arg(long)]
    join_tolerance: Option<f64>,
    /// Cluster a dataset in its family's feature space (the default; for paper-cartpole the SO(2) form
    /// [x, cos th, sin th, xd, thd] with its weights, strides and end tolerance).
    #[arg(long, conflicts_with = "no_so2")]
    so2: bool,
    /// Cluster a dataset's states as they are (paper-cartpole: [x, th, xd, thd]) with the generic defaults.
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

/// The options: the family's defaults for a dataset in its feature space, the generic ones otherwise, with
/// every option given on the command line in their place.
fn options(args: &ClusterArgs, base: ClusterOptions) -> Result<ClusterOptions, MomError> {
    let mut o = base;
    let given_pre = args.dims.is_some()
        || args.scale.is_some()
        || args.resample.is_some()
        || args.knot_stride.is_some()
        || args.simplify.is_some();
    if given_pre {
        // The preprocessing is rebuilt from what was given and what the base had.
        let old = o.preprocess.clone();
        let mut pre = Preprocess::new().knot_stride(args.knot_stride.unwrap_or(old.stride()));
        let dims = match &args.dims {
            Some(d) => {
                let dims = parse_indices("--dims", d)?;
                if let Some((i, &d)) = dims
                    .iter()
                    .enumerate()
                    .find(|&(i, d)| dims[..i].contains(d))
                {
                    return Err(MomError::InvalidInput(format!(
                        "--dims entry {i} repeats dimension {d}; each dimension may be used once"
                    )));
                }
                Some(dims)
            }
            None => old.selected_dims().map(<[usize]>::to_vec),
        };
        if let Some(d) = dims {
            pre = pre.dims(d);
        }
        let weights = match &args.scale {
            Some(s) => {
                let w = parse_list("--scale", s)?;
                let max = memory_of_motion::cluster_input::MAX_DIM_WEIGHT;
                if let Some((i, v)) = w.iter().enumerate().find(|(_, v)| v.abs() > max) {
                    return Err(MomError::InvalidInput(format!(
                        "--scale entry {i} is {v}; weights are at most {max:e} (segment distances are \
                         stored as f32)"
                    )));
                }
                Some(w)
            }
            None if args.dims.is_none() => old.dim_weights().map(<[f64]>::to_vec),
            None => None,
        };
        if let Some(w) = weights {
            pre = pre.weights(w);
        }
        if let Some(r) = args.resample.or(old.resample_knots()) {
            pre = pre.resample(r);
        }
        if let Some(t) = args.simplify.or(old.simplify_tolerance()) {
            pre = pre.simplify(t);
        }
        o.preprocess = pre;
    }
    if let Some(v) = args.filtration_stride {
        o.filtration_trajectory_stride = v;
    }
    if let Some(v) = args.filtration_knot_stride {
        o.filtration_knot_stride = v;
    }
    if let Some(v) = args.cutoff_ratio {
        o.half_life.cutoff_ratio = v;
    }
    if let Some(v) = args.min_lifetime {
        o.half_life.min_lifetime = v;
    }
    if let Some(j) = args.join_starts {
        o.distance.join_starts = j.into();
    }
    if let Some(j) = args.join_ends {
        o.distance.join_ends = j.into();
    }
    if args.join_tolerance.is_some() {
        o.join_tolerance = args.join_tolerance;
    }
    if args.no_collapse {
        o.collapse = false;
    }
    if args.threshold.is_some() {
        o.threshold = args.threshold;
    }
    o.distance.n_threads = args.threads;
    o.check()?;
    Ok(o)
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
    let plot_dims = parse_indices("--plot-dims", &args.plot_dims)?;
    let [pa, pb] = plot_dims[..] else {
        return Err(MomError::InvalidInput(format!(
            "--plot-dims needs two indices, got {}",
            plot_dims.len()
        )));
    };
    let space = if args.no_so2 {
        FeatureSpace::States
    } else {
        FeatureSpace::Family
    };
    crate::generate_cmd::check_threads(args.threads)?;
    // The output folder is checked (made, writable) before the work; every output is written to a hidden
    // folder in it and moved into place only once all are written.
    let mut stage = crate::output::Staging::new(&args.out)?;
    let bar = spinner();
    bar.set_message(format!("reading {}", args.input.display()));
    let t0 = Instant::now();
    let source = ClusterSource::open(&args.input, space)?;
    if args.so2 && !source.is_dataset() {
        bar.finish_and_clear();
        return Err(MomError::InvalidInput(
            "--so2 needs a dataset file of a family with its own features (e.g. paper-cartpole), not a .npy array"
                .into(),
        ));
    }
    let (n, t, m) = source.shape();
    let base = match (source.family(), space) {
        (Some(f), FeatureSpace::Family) => f.cluster_options(n),
        _ => ClusterOptions::default(),
    };
    let mut opts = options(args, base)?;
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
    // Saturating: a shape whose size overflows u64 needs more than any limit, never wraps below it.
    let input_bytes = (n as u64)
        .saturating_mul(t as u64)
        .saturating_mul(m as u64)
        .saturating_mul(8);
    let needed = if opts.preprocess.simplify_tolerance().is_some() {
        // Simplification can shrink the segment matrix a lot; the library's cap checks the real size.
        est.total_bytes
            .saturating_sub(est.segment_matrix_bytes)
            .saturating_add(input_bytes)
    } else {
        est.total_bytes.saturating_add(input_bytes)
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
    opts.distance.max_bytes = limit;
    // The pipeline counts the segment matrix it holds (its real size, after any simplification) against
    // this cap and gives ripser-rs the rest.
    opts.persistence_memory_cap_bytes = Some(
        limit.saturating_sub(
            est.total_bytes
                .saturating_sub(est.segment_matrix_bytes)
                .saturating_add(input_bytes),
        ),
    );
    let input = source.load()?;
    let read_s = t0.elapsed().as_secs_f64();
    if pa >= m || pb >= m {
        bar.finish_and_clear();
        return Err(MomError::InvalidInput(format!(
            "--plot-dims {pa},{pb} out of range for {m} dimensions"
        )));
    }
    let features = Features {
        data: input.data,
        n_dims: m,
        description: input.description,
    };
    let clustering = cluster_features(&features, n, t, &opts, &mut |step: Step| {
        bar.set_message(step.to_string());
    })
    .inspect_err(|_| bar.finish_and_clear())?;
    let traj = Trajectories::new(&features.data, n, t, m)?;
    let Some(report) = clustering.report.as_ref() else {
        return Err(MomError::InvalidInput(
            "the clustering kept no report".into(),
        ));
    };

    bar.set_message("plots");
    let t0 = Instant::now();
    let name = args
        .input
        .file_name()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let cut = Some(report.half_life.cut_lifetime);
    for ext in ["svg", "png"] {
        for stem in ["diagram", "barcode", "trajectories"] {
            stage.path(&format!("{stem}.{ext}"));
        }
    }
    stage.run(|| {
        for ext in ["svg", "png"] {
            let file = |stem: &str| stage.temp(&format!("{stem}.{ext}"));
            plot_persistence_diagram(
                &file("diagram"),
                &report.h0,
                &report.h1,
                cut,
                &format!("{name}: persistence ({} clusters)", report.num_clusters),
            )?;
            plot_barcode(
                &file("barcode"),
                &report.h0,
                &report.h1,
                &format!("{name}: barcode"),
            )?;
            plot_trajectories(
                &file("trajectories"),
                &traj,
                &report.labels,
                (pa, pb),
                &format!("{name}: clusters"),
            )?;
        }
        Ok(())
    })?;
    let plots_s = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();

    let json = clusters_json(
        args,
        &features.description,
        (n, t, m),
        &clustering,
        report,
        est,
        read_s,
        plots_s,
        total,
    )?;
    let path = stage.target("clusters.json");
    let tmp = stage.path("clusters.json");
    stage.run(|| dataset_file::write_atomic(&tmp, json.as_bytes()))?;
    if let Some((dataset, _)) = input.dataset {
        let labelled = stage.target("labelled.momd");
        let tmp = stage.path("labelled.momd");
        let warnings = report.warnings.clone();
        stage.run(|| dataset_file::save(&tmp, &dataset.with_clustering(clustering.clone())?))?;
        stage.commit()?;
        for w in &warnings {
            crate::note(format_args!("mom: warning: {w}"));
        }
        crate::note(format_args!(
            "{} clusters of {n} trajectories ({} segments in the filtration) in {:.2} s -> {} and {}",
            clustering.num_clusters,
            report.n_segments,
            total.elapsed().as_secs_f64(),
            path.display(),
            labelled.display()
        ));
        return Ok(());
    }
    stage.commit()?;
    for w in &report.warnings {
        crate::note(format_args!("mom: warning: {w}"));
    }
    crate::note(format_args!(
        "{} clusters of {n} trajectories ({} segments in the filtration) in {:.2} s -> {}",
        report.num_clusters,
        report.n_segments,
        total.elapsed().as_secs_f64(),
        path.display()
    ));
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn clusters_json(
    args: &ClusterArgs,
    description: &str,
    (n, t, m): (usize, usize, usize),
    clustering: &Clustering,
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
        serde_json::to_value(&clustering.options)
            .map_err(|e| MomError::InvalidInput(format!("cannot encode the options: {e}")))?,
    );
    obj.insert(
        "h1_lifetimes".into(),
        serde_json::json!(clustering.h1_lifetimes),
    );
    serde_json::to_string_pretty(&serde_json::Value::Object(obj))
        .map_err(|e| MomError::InvalidInput(format!("cannot encode the report: {e}")))
}

fn path_str(p: &Path) -> String {
    p.display().to_string()
}
