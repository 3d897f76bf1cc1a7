//! `cargo xtask humanoid-warmstart`: the warm-start benchmark on the humanoid's kinematic reach
//! (`humanoid-reach`, beyond the paper).
//!
//! Generates a memory of solutions from `--train-starts` starts (home plus noise, one RRT-Connect guess
//! per attempt), clusters it in the family's interaction-mesh space, trains the mixture of experts and the baselines with
//! the clustering's labels, and solves `--tests` fresh starts from the cold, MLP, KNN and mixture guesses.
//! Besides the library's summary it counts the guesses that collide before solving (at a knot or at the
//! family's interpolated points of a segment) and the bar side of each guess's final pose. Writes
//! `results/humanoid_warmstart/summary.json`. `--labels side` trains the mixture on the truth instead (each
//! solution's bar side), written to `results/humanoid_warmstart/side_labels/`.

use std::time::Instant;

use anyhow::{Result, bail};
use dynamics::BarSide;
use memory_of_motion::families::HumanoidReachFamily;
use memory_of_motion::{
    EvaluationOptions, GenerationParams, Method, NoProgress, ProblemFamily, WarmStartModel,
    WarmStartParams, cluster, generate, method_guesses, test_starts,
};
use serde_json::json;

use crate::Flags;

struct Quiet;

impl moe::TrainObserver for Quiet {
    fn observe(&mut self, _info: &moe::EpochInfo<'_>) {}
}

fn side_name(s: Option<BarSide>) -> &'static str {
    match s {
        Some(BarSide::Above) => "above",
        Some(BarSide::Below) => "below",
        None => "none",
    }
}

/// The benchmark's settings.
#[derive(Debug, Clone)]
pub struct Options {
    /// Test starts.
    pub tests: usize,
    /// Generation starts of the memory.
    pub train_starts: usize,
    /// The seed (generation, training, tests).
    pub seed: u64,
    /// Worker threads.
    pub threads: usize,
    /// Output folder.
    pub out: std::path::PathBuf,
    /// Train the mixture on each solution's bar side (the truth) instead of the clustering.
    pub by_side: bool,
}

impl Options {
    /// The defaults (600 generation starts, 400 tests, seed 0) writing to `out`.
    pub fn defaults(threads: usize, seed: u64, out: std::path::PathBuf) -> Self {
        Self {
            tests: 400,
            train_starts: 600,
            seed,
            threads,
            out,
            by_side: false,
        }
    }
}

/// Runs the benchmark with command-line arguments.
///
/// # Errors
/// Bad options, generation, training, solving or I/O failures.
pub fn run(flags: &Flags) -> Result<()> {
    flags.allow_only(&["tests", "train-starts", "seed", "threads", "out", "labels"])?;
    let by_side = match flags.path("labels")?.as_deref().and_then(|p| p.to_str()) {
        None | Some("cluster") => false,
        Some("side") => true,
        Some(s) => bail!("--labels {s}: expected cluster or side"),
    };
    let o = Options {
        tests: flags.usize_or("tests", 400)?,
        train_starts: flags.usize_or("train-starts", 600)?,
        seed: flags.u64_or("seed", 0)?,
        threads: flags.threads()?,
        out: flags.out_dir(if by_side {
            "humanoid_warmstart/side_labels"
        } else {
            "humanoid_warmstart"
        })?,
        by_side,
    };
    run_options(&o)
}

/// Runs the benchmark.
///
/// # Errors
/// Bad options, generation, training, solving or I/O failures.
pub fn run_options(o: &Options) -> Result<()> {
    let Options {
        tests,
        train_starts,
        seed,
        threads,
        ref out,
        by_side,
    } = *o;
    if tests == 0 || threads == 0 || train_starts < 2 {
        bail!("--tests and --threads must be at least 1, --train-starts at least 2");
    }
    std::fs::create_dir_all(out)?;
    let family = HumanoidReachFamily::default();
    let scene = family.scene();
    let mut data = scene.data();

    eprintln!("generating the memory from {train_starts} starts...");
    let t = Instant::now();
    let params = GenerationParams {
        n_starts: train_starts,
        seed,
        threads,
        ..family.generation_params()
    };
    let ds = generate(&family, &params, &NoProgress)?;
    let generation_seconds = t.elapsed().as_secs_f64();
    let knots = ds.horizon + 1;
    let mut train_sides = [0usize; 3];
    let mut side_labels = Vec::with_capacity(ds.len());
    for i in 0..ds.len() {
        let s = ds.states_of(i);
        let last = &s[(knots - 1) * ds.nx..knots * ds.nx];
        let k = match scene.bar_side(last, &mut data)? {
            Some(BarSide::Above) => 0,
            Some(BarSide::Below) => 1,
            None => 2,
        };
        train_sides[k] += 1;
        side_labels.push(k);
    }
    eprintln!(
        "{} solutions in {generation_seconds:.1} s: {} above the bar, {} below, {} neither",
        ds.len(),
        train_sides[0],
        train_sides[1],
        train_sides[2]
    );
    if ds.len() < 2 {
        bail!("too few solutions to train on");
    }
    let c = cluster(&ds, &family.cluster_options(ds.len()).threads(threads))?;
    let ari = memory_of_motion::reaching::adjusted_rand_index(&c.labels, &side_labels)?;
    eprintln!(
        "clustering in the interaction-mesh space: {} classes (adjusted Rand index against the bar side {ari:.3})",
        c.num_clusters
    );
    let labels = if by_side {
        // The truth as classes (above 0, below 1; a pose crossing neither would be a third class).
        let mut l = side_labels.clone();
        if !l.contains(&1) && l.contains(&2) {
            l.iter_mut().for_each(|v| *v = (*v).min(1));
        }
        l
    } else {
        c.labels.clone()
    };
    let mut sizes = vec![0usize; labels.iter().max().map_or(0, |m| m + 1)];
    for &l in &labels {
        sizes[l] += 1;
    }

    let t = Instant::now();
    let model = WarmStartModel::train_with_labels(
        &ds,
        &labels,
        family.cold_control().as_slice(),
        &WarmStartParams::default().seeded(seed),
        &mut Quiet,
    )?;
    let training_seconds = t.elapsed().as_secs_f64();

    let starts = test_starts(&family, tests, seed);
    let methods = vec![Method::Cold, Method::Mlp, Method::Knn, Method::Moe];
    let opts = EvaluationOptions {
        methods: methods.clone(),
        threads,
        record_traces: false,
        ..EvaluationOptions::default()
    };
    eprintln!("solving {tests} test problems from 4 guesses each...");
    let eval = memory_of_motion::evaluate(&family, &model, &starts, &opts, &NoProgress)?;

    let mut table = serde_json::Map::new();
    eprintln!(
        "| method | success | iterations (mean) | time (ms, mean) | guesses colliding | guess end above / below / neither |"
    );
    eprintln!("|---|---|---|---|---|---|");
    for (j, m) in methods.iter().enumerate() {
        let (mut colliding, mut sides) = (0usize, [0usize; 3]);
        for start in &starts {
            let problem = family.problem(start)?;
            let guesses = method_guesses(&model, *m, &problem, start)?;
            let Some((xs, _)) = guesses.first() else {
                continue;
            };
            colliding += usize::from(family.trajectory_collides(xs));
            let side = match xs.last() {
                Some(q) => scene.bar_side(q.as_slice(), &mut data)?,
                None => None,
            };
            sides[match side {
                Some(BarSide::Above) => 0,
                Some(BarSide::Below) => 1,
                None => 2,
            }] += 1;
        }
        let s = &eval.summaries[j];
        let frac = colliding as f64 / tests as f64;
        eprintln!(
            "| {m} | {:.1} % | {:.1} | {:.1} | {:.1} % | {} / {} / {} |",
            100.0 * s.success_rate,
            s.iterations_mean,
            1e3 * s.seconds_mean,
            100.0 * frac,
            sides[0],
            sides[1],
            sides[2]
        );
        table.insert(
            m.to_string(),
            json!({
                "summary": s,
                "guess_collides_fraction": frac,
                "guess_end_side": {
                    side_name(Some(BarSide::Above)): sides[0],
                    side_name(Some(BarSide::Below)): sides[1],
                    side_name(None): sides[2],
                },
            }),
        );
    }
    let summary = json!({
        "format": "mom-humanoid-warmstart-summary",
        "version": 1,
        "command": format!("cargo xtask humanoid-warmstart --train-starts {train_starts} --tests {tests} --seed {seed} --threads {threads}{}", if by_side { " --labels side" } else { "" }),
        "system": family.name(),
        "family": family.description(),
        "success_rule": eval.success_rule,
        "train_starts": train_starts,
        "n_train": ds.len(),
        "train_end_side": {"above": train_sides[0], "below": train_sides[1], "neither": train_sides[2]},
        "labels": if by_side { "bar side of each solution's final pose (the truth)" } else { "clustering in the family's interaction-mesh space (its default options)" },
        "classes": c.num_clusters,
        "ari_classes_vs_bar_side": ari,
        "feature_space": c.features,
        "h1_lifetimes_top": c.h1_lifetimes.iter().take(4).collect::<Vec<_>>(),
        "train_class_sizes": sizes,
        "n_tests": tests,
        "seed": seed,
        "threads": threads,
        "timings": {
            "generation_seconds": generation_seconds,
            "training_seconds": training_seconds,
            "benchmark_seconds": eval.seconds,
            "load_average": std::fs::read_to_string("/proc/loadavg").ok(),
        },
        "methods": table,
        "unsolved_by_every_method": eval.unsolved.len(),
    });
    let path = out.join("summary.json");
    memory_of_motion::dataset_file::write_atomic(
        &path,
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    eprintln!("wrote {}", path.display());
    Ok(())
}
