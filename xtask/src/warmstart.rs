//! `cargo xtask warmstart [--system quadrotor|cartpole]`: the warm-start benchmark.
//!
//! Trains the Mixture-of-Experts (one state and one control expert per topological class, and a gate) and the
//! baselines (one MLP per output, KNN, cold start) on the maze dataset of `cargo xtask quadrotor` (generated
//! here when missing), then solves test problems from fresh start states from each method's guess with
//! BoxFDDP (at most 1000 iterations). Writes `results/warmstart/summary.json` and the plots.
//!
//! Beyond the paper's methods: `moe-gated-P` (the gate's top two experts when it hesitates, `P` chosen on 200
//! validation starts), `moe-fallback`, and `moe-routed-M`, whose outcome gate
//! ([`memory_of_motion::OutcomeGate`]) is fitted on `--router-starts` starts (default 1000, every predictor
//! solved from each) and saved in the model; `M` is chosen on the same validation starts.
//!
//! `--system cartpole` runs the same benchmark on the paper's cart-pole: the random-start set of
//! `cargo xtask cartpole` (`results/cartpole/random_start.momd`, generated here when missing), labelled by the
//! same clustering (SO(2) form, velocities x 1/5), tests from the same start box; a success there is the dataset's
//! acceptance rule (converged, terminal cost below 0.1, |u| <= 10). Results go to `results/warmstart/cartpole/`.
//!
//! `--formulation authors` (quadrotor only) runs it under the authors' formulation of the maze, a fidelity
//! mode ([`memory_of_motion::families::Formulation::Authors`]: EXOTica's collision and control Jacobians,
//! the floating base's attitude convention, EXOTica's BoxFDDP settings), on its own dataset
//! (`results/quadrotor/maze_authors.momd`, generated and clustered here when missing), with test starts
//! from the authors' evaluation box (`(-1.75)^3 + U(-1, 1)^3`). Results go to `results/warmstart/authors/`,
//! with each failed solve classified (collision, stall at the iteration limit, a converged local minimum).

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Result, bail};

use crate::Flags;
use memory_of_motion::families::{CartpoleFamily, Formulation, QuadrotorMazeFamily};
use memory_of_motion::{
    Dataset, Evaluation, EvaluationOptions, Family, GenerationParams, Method, NoProgress,
    OutcomeGate, OutcomeGateParams, ProblemFamily, RunRecord, WarmStartModel, WarmStartParams,
    cluster, dataset_file, gate_threshold_sweep, generate, mean_sd, read_labels,
    routed_threshold_sweep, test_starts,
};
use plotters::prelude::*;
use serde_json::json;

/// Validation starts for the gate threshold of `moe-gated-P`.
const VALIDATION_STARTS: usize = 200;
/// Thresholds tried (percent; 1 never hesitates between two experts as probabilities sum to 1: the top one
/// of two is at least 50 %).
const GATE_THRESHOLDS: [u32; 10] = [1, 60, 70, 80, 85, 90, 95, 98, 99, 100];
/// Starts the outcome gate of `moe-routed-P` is fitted on (every predictor solved from each; their own
/// seed, apart from the validation and test starts').
const ROUTER_STARTS: usize = 1000;
/// Margins tried for `moe-routed-M` (percentage points of estimated success within which the outcome gate
/// hesitates; 0: only exact ties, 100: every predictor in turn).
const ROUTER_MARGINS: [u32; 9] = [0, 5, 10, 20, 30, 40, 50, 75, 100];
/// The gated mixture may cost at most this factor of the top expert's iterations.
const GATE_TIME_FACTOR: f64 = 1.3;

/// The benchmarked system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum System {
    Quadrotor,
    Cartpole,
}

#[derive(Debug, Clone)]
struct Options {
    system: System,
    formulation: Formulation,
    tests: usize,
    train_starts: usize,
    router_starts: usize,
    seed: u64,
    threads: usize,
    dataset: PathBuf,
    labels: Option<PathBuf>,
    out: PathBuf,
}

impl Options {
    fn parse(flags: &Flags) -> Result<Self> {
        flags.allow_only(&[
            "system",
            "formulation",
            "tests",
            "train-starts",
            "router-starts",
            "seed",
            "threads",
            "dataset",
            "labels",
            "out",
        ])?;
        let system = match flags.path("system")?.as_deref().and_then(|p| p.to_str()) {
            None | Some("quadrotor") => System::Quadrotor,
            Some("cartpole") => System::Cartpole,
            Some(s) => bail!("--system {s}: expected quadrotor or cartpole"),
        };
        let formulation = match flags
            .path("formulation")?
            .as_deref()
            .and_then(|p| p.to_str())
        {
            None | Some("exact") => Formulation::Exact,
            Some("authors") if system == System::Quadrotor => Formulation::Authors,
            Some("authors") => {
                bail!("--formulation authors is a formulation of the quadrotor maze")
            }
            Some(s) => bail!("--formulation {s}: expected exact or authors"),
        };
        let root = crate::workspace_root().join("results");
        let (dataset, out) = match (system, formulation) {
            (System::Quadrotor, Formulation::Authors) => (
                root.join("quadrotor/maze_authors.momd"),
                "warmstart/authors",
            ),
            (System::Quadrotor, _) => (root.join("quadrotor/maze.momd"), "warmstart"),
            (System::Cartpole, _) => (
                root.join("cartpole/random_start.momd"),
                "warmstart/cartpole",
            ),
        };
        let o = Self {
            system,
            formulation,
            tests: flags.usize_or("tests", 500)?,
            // The authors sampled 10 000 starts; under their formulation most RRT-Connect guesses end
            // in collision and are not kept, so the same count is used to get a dataset of useful size.
            train_starts: flags.usize_or(
                "train-starts",
                if formulation == Formulation::Authors {
                    10_000
                } else {
                    2000
                },
            )?,
            router_starts: flags.usize_or("router-starts", ROUTER_STARTS)?,
            seed: flags.u64_or("seed", 0)?,
            threads: flags.threads()?,
            dataset: flags.path("dataset")?.unwrap_or(dataset),
            labels: flags.path("labels")?,
            out: flags.out_dir(out)?,
        };
        if o.tests == 0 || o.threads == 0 || o.train_starts < 2 || o.router_starts < 2 {
            bail!(
                "--tests and --threads must be at least 1, --train-starts and --router-starts at least 2"
            );
        }
        Ok(o)
    }

    /// The family, as `cargo xtask quadrotor` / `cargo xtask cartpole` generate it.
    fn family(&self) -> Family {
        match self.system {
            System::Quadrotor => {
                Family::new(QuadrotorMazeFamily::default().with_formulation(self.formulation))
            }
            System::Cartpole => Family::new(CartpoleFamily::random_starts()),
        }
    }

    /// The family the test (and validation) starts are drawn from: the training family, except under the
    /// authors' formulation, whose tests come from the authors' evaluation box `(-1.75)^3 + U(-1, 1)^3`.
    fn test_family(&self) -> Family {
        match (self.system, self.formulation) {
            (System::Quadrotor, Formulation::Authors) => Family::new(QuadrotorMazeFamily {
                start_lower: [-2.75; 3],
                start_upper: [-0.75; 3],
                ..QuadrotorMazeFamily::authors()
            }),
            _ => self.family(),
        }
    }
}

/// The dataset and its class labels: from `cargo xtask quadrotor` / `cargo xtask cartpole`'s results (the
/// classes the dataset carries, or `--labels`), or generated and clustered here with the family's defaults.
fn dataset_and_labels(o: &Options, family: &dyn ProblemFamily) -> Result<(Dataset, Vec<usize>)> {
    let ds = if o.dataset.exists() {
        let ds = dataset_file::load(&o.dataset)?;
        if ds.family != family.name() {
            bail!(
                "{} holds a `{}` dataset, not a {} one",
                o.dataset.display(),
                ds.family,
                family.name()
            );
        }
        eprintln!("using {} ({} solutions)", o.dataset.display(), ds.len());
        ds
    } else {
        let defaults = family.generation_params();
        let (n_starts, seed) = match o.system {
            System::Quadrotor => (o.train_starts, o.seed),
            System::Cartpole => (40, o.seed.wrapping_add(1)),
        };
        eprintln!(
            "no results found at {}: generating {n_starts} starts...",
            o.dataset.display()
        );
        let params = GenerationParams {
            n_starts,
            seed,
            threads: o.threads,
            ..defaults
        };
        generate(family, &params, &NoProgress)?
    };
    if let Some(path) = &o.labels {
        let labels = read_labels(path)?;
        memory_of_motion::check_labels(&labels, ds.len())?;
        eprintln!("labels from {}", path.display());
        return Ok((ds, labels));
    }
    if let Some(labels) = ds.labels() {
        let labels = labels.to_vec();
        return Ok((ds, labels));
    }
    let c = cluster(&ds, &family.cluster_options(ds.len()).threads(o.threads))?;
    eprintln!("{} solutions in {} classes", ds.len(), c.num_clusters);
    let labels = c.labels.clone();
    let ds = ds.with_clustering(c)?;
    if o.formulation == Formulation::Authors {
        // No other command makes this dataset: keep it for the next run.
        if let Some(dir) = o.dataset.parent() {
            std::fs::create_dir_all(dir)?;
        }
        dataset_file::save(&o.dataset, &ds)?;
        eprintln!("wrote {}", o.dataset.display());
    }
    Ok((ds, labels))
}

struct TrainLog;

/// Why the failed solves of one method failed ([`failure_causes`]).
#[derive(Debug, Default, serde::Serialize)]
struct FailureCauses {
    collision: usize,
    stall: usize,
    local_minimum: usize,
    other: usize,
    /// Starts whose guess has a knot in collision (one-guess methods on the maze).
    #[serde(skip_serializing_if = "Option::is_none")]
    guess_in_collision: Option<usize>,
    /// Of which the solve failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    guess_in_collision_and_failed: Option<usize>,
}

/// Classifies the failed runs: in collision, else stalled at the iteration limit, else a converged
/// collision-free local minimum, else other.
fn failure_causes<'a>(runs: impl Iterator<Item = &'a RunRecord>) -> FailureCauses {
    let mut c = FailureCauses::default();
    for r in runs.filter(|r| !r.success) {
        if r.in_collision == Some(true) {
            c.collision += 1;
        } else if r.at_limit {
            c.stall += 1;
        } else if r.converged {
            c.local_minimum += 1;
        } else {
            c.other += 1;
        }
    }
    c
}

impl moe::TrainObserver for TrainLog {
    fn observe(&mut self, _info: &moe::EpochInfo<'_>) {}
    fn observe_final(&mut self, model: &str, report: &moe::TrainReport) {
        eprintln!(
            "  trained {model}: {} epochs, best loss {:.4e}",
            report.epochs_run, report.best_loss
        );
    }
}

/// Runs the benchmark with command-line arguments.
///
/// # Errors
/// Bad options, training, solving or I/O failures.
pub fn run(flags: &Flags) -> Result<()> {
    let o = Options::parse(flags)?;
    let family = o.family();
    let (ds, labels) = dataset_and_labels(&o, &*family)?;
    eprintln!(
        "training the mixture of experts and the baselines on {} solutions...",
        ds.len()
    );
    let t = Instant::now();
    let model = WarmStartModel::train_with_labels(
        &ds,
        &labels,
        family.cold_control().as_slice(),
        &WarmStartParams::default().seeded(o.seed),
        &mut TrainLog,
    )?;
    let training_seconds = t.elapsed().as_secs_f64();
    let (moe_params, mlp_params) = model.parameter_counts();
    eprintln!(
        "trained in {training_seconds:.1} s (mixture {moe_params} parameters, MLP {mlp_params})"
    );
    let test_family = o.test_family();
    let base = EvaluationOptions {
        threads: o.threads,
        solver: family
            .solver_params()
            .unwrap_or_else(|| EvaluationOptions::default().solver),
        ..EvaluationOptions::default()
    };

    // The outcome gate of `moe-routed-P`: every predictor solved from starts of its own seed.
    let n_predictors = model.moe.n_clusters() + 3;
    eprintln!(
        "fitting the outcome gate: {} starts x {n_predictors} predictors...",
        o.router_starts
    );
    let t = Instant::now();
    let router_starts = test_starts(&*test_family, o.router_starts, o.seed.wrapping_add(2));
    let bar = crate::quadrotor::Bar(indicatif::ProgressBar::new(o.router_starts as u64));
    let gate = OutcomeGate::fit(
        &*family,
        &model,
        &router_starts,
        &base,
        &OutcomeGateParams {
            seed: o.seed,
            ..OutcomeGateParams::default()
        },
        &bar,
    )?;
    bar.0.finish_and_clear();
    let outcome_gate_seconds = t.elapsed().as_secs_f64();
    let outcomes = gate.training_outcomes();
    eprintln!(
        "outcome gate in {outcome_gate_seconds:.1} s, k = {}; success on its starts: {}",
        gate.k(),
        outcomes
            .iter()
            .map(|p| format!("{} {:.1} %", p.predictor, 100.0 * p.success_rate))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let outcome_gate_k = gate.k();
    let model = model.with_outcome_gate(gate)?;
    model.save(&o.out.join("model.mom"))?;

    // The gated mixture's threshold, chosen on validation starts of their own seed (not the tests').
    let validation = test_starts(&*test_family, VALIDATION_STARTS, o.seed.wrapping_add(1));
    let (threshold, sweep) = gate_threshold_sweep(
        &*family,
        &model,
        &validation,
        &GATE_THRESHOLDS,
        GATE_TIME_FACTOR,
        &base,
    )?;
    eprintln!(
        "gate threshold {threshold} % (validation on {VALIDATION_STARTS} starts: {})",
        sweep
            .iter()
            .map(|s| format!(
                "{}: {:.1} % in {:.2}x",
                s.threshold,
                100.0 * s.success_rate,
                s.iterations_mean / sweep[0].iterations_mean.max(1e-12)
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let (routed_margin, routed_sweep, moe_validation_iterations) = routed_threshold_sweep(
        &*family,
        &model,
        &validation,
        &ROUTER_MARGINS,
        GATE_TIME_FACTOR,
        &base,
    )?;
    eprintln!(
        "outcome-gate margin {routed_margin} points (validation, moe {moe_validation_iterations:.1} iterations per start: {})",
        routed_sweep
            .iter()
            .map(|s| format!(
                "{}: {:.1} % in {:.2}x",
                s.margin,
                100.0 * s.success_rate,
                s.iterations_mean / moe_validation_iterations.max(1e-12)
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let starts = test_starts(&*test_family, o.tests, o.seed);
    let mut methods_run = Method::BENCHMARK.to_vec();
    methods_run.push(Method::MoeGated(threshold));
    methods_run.push(Method::MoeFallback);
    methods_run.push(Method::MoeRouted(routed_margin));
    let opts = EvaluationOptions {
        methods: methods_run,
        ..base
    };
    eprintln!(
        "solving {} test problems from {} guesses each...",
        o.tests,
        opts.methods.len()
    );
    let bar = crate::quadrotor::Bar(indicatif::ProgressBar::new(o.tests as u64));
    let eval = memory_of_motion::evaluate(&*family, &model, &starts, &opts, &bar)?;
    bar.0.finish_and_clear();

    // The same guesses of the mixture and the cold start under Crocoddyl 3.2.1's exact parameters: what
    // the project's solver default changes (iterations, time, final costs from the same guess).
    eprintln!("the mixture and the cold start again with Crocoddyl 3.2.1's parameters...");
    let croc_methods = vec![Method::Cold, Method::Moe];
    let croc = memory_of_motion::evaluate(
        &*family,
        &model,
        &starts,
        &EvaluationOptions {
            methods: croc_methods.clone(),
            record_traces: false,
            solver: boxfddp::SolverParams::crocoddyl(boxfddp::DdpVariant::BoxFddp),
            ..opts.clone()
        },
        &NoProgress,
    )?;
    let mut crocoddyl_mode = serde_json::Map::new();
    for (jc, m) in croc_methods.iter().enumerate() {
        let Some(jd) = eval.methods.iter().position(|x| x == m) else {
            continue;
        };
        let mut rel: Vec<f64> = eval
            .runs_of(jd)
            .zip(croc.runs_of(jc))
            .filter(|(d, c)| d.success && c.success)
            .map(|(d, c)| (d.cost - c.cost) / c.cost)
            .collect();
        rel.sort_by(f64::total_cmp);
        let s = &croc.summaries[jc];
        let above = rel.iter().filter(|&&v| v > 1e-3).count();
        let below = rel.iter().filter(|&&v| v < -1e-3).count();
        eprintln!(
            "  {:>15} (Crocoddyl's parameters): success {:5.1}%, iterations {:.1} +- {:.1} (median {}), {} at the limit, {:.4} s; the default's final costs from the same guesses: {above} above +0.1 %, {below} below -0.1 %, worst {:+.2e}",
            m.to_string(),
            100.0 * s.success_rate,
            s.iterations_mean,
            s.iterations_sd,
            s.iterations_median,
            s.at_iteration_limit,
            s.seconds_mean,
            rel.last().copied().unwrap_or(f64::NAN),
        );
        crocoddyl_mode.insert(
            m.to_string(),
            json!({
                "summary": s,
                "default_cost_relative_to_crocoddyl": {
                    "above_plus_0.1_percent": above,
                    "below_minus_0.1_percent": below,
                    "max": rel.last(),
                    "min": rel.first(),
                    "median": rel.get(rel.len() / 2),
                    "compared": rel.len(),
                },
            }),
        );
    }

    let mut methods = serde_json::Map::new();
    for (m, s) in eval.methods.iter().zip(&eval.summaries) {
        methods.insert(m.to_string(), serde_json::to_value(s)?);
        eprintln!(
            "  {:>15}: success {:5.1}% (strict {:5.1}%), iterations {:.1} +- {:.1} (median {}), {} at the limit, {:.2} solves, {:.1} iterations and {:.3} ms per start, {:.4} s per success (prediction {:.4} s); within {}",
            m.to_string(),
            100.0 * s.success_rate,
            100.0 * s.strict_success_rate,
            s.iterations_mean,
            s.iterations_sd,
            s.iterations_median,
            s.at_iteration_limit,
            s.solves_mean,
            s.total_iterations_mean,
            1e3 * s.seconds_per_start_mean,
            s.seconds_mean,
            s.prediction_seconds_mean,
            s.success_within_time
                .iter()
                .map(|b| format!("{:.0} ms: {:.1} %", 1e3 * b.seconds, 100.0 * b.rate))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    plot_cost_vs_time(&o.out.join("cost_vs_time.svg"), family.name(), &eval)?;
    plot_boxes(
        &o.out.join("iterations.svg"),
        "iterations (successful solves)",
        &eval,
        |r| r.iterations as f64,
        false,
    )?;
    plot_boxes(
        &o.out.join("final_cost.svg"),
        "final cost (successful solves)",
        &eval,
        |r| r.cost,
        true,
    )?;
    plot_success(&o.out.join("success.svg"), &eval)?;
    plot_budget(&o.out.join("success_vs_budget.svg"), &eval)?;
    plot_time_budget(&o.out.join("success_vs_time_budget.svg"), &eval)?;

    // Starts that no method solves: their best known cost shows whether the threshold or the guesses fail.
    let names: Vec<String> = eval.methods.iter().map(Method::to_string).collect();
    let mut causes = serde_json::Map::new();
    for (j, name) in names.iter().enumerate() {
        let mut c = failure_causes(eval.runs_of(j));
        // Where the guess itself starts: a knot of the guess in collision (the maze, one-guess methods).
        if o.system == System::Quadrotor && eval.methods[j].is_direct() {
            let maze = QuadrotorMazeFamily::default().with_formulation(o.formulation);
            let (mut colliding, mut colliding_failed) = (0, 0);
            for (start, run) in starts.iter().zip(eval.runs_of(j)) {
                let problem = family.problem(start)?;
                let guesses =
                    memory_of_motion::method_guesses(&model, eval.methods[j], &problem, start)?;
                if guesses.iter().any(|(xs, _)| maze.trajectory_collides(xs)) {
                    colliding += 1;
                    colliding_failed += usize::from(!run.success);
                }
            }
            c.guess_in_collision = Some(colliding);
            c.guess_in_collision_and_failed = Some(colliding_failed);
        }
        eprintln!(
            "  {name:>15} failures: {} in collision, {} stalled at the iteration limit, {} converged to a collision-free local minimum, {} other; guesses with a knot in collision: {} ({} of them failed)",
            c.collision,
            c.stall,
            c.local_minimum,
            c.other,
            c.guess_in_collision.map_or("-".into(), |v| v.to_string()),
            c.guess_in_collision_and_failed
                .map_or("-".into(), |v| v.to_string()),
        );
        causes.insert(name.clone(), serde_json::to_value(&c)?);
    }
    let failures_shared = json!({
        "causes": causes,
        "causes_rule": "a failed solve (the success rule not met) ends in collision (a knot collides), else stalled (at the iteration limit), else a local minimum (converged, collision-free), else other (stopped otherwise)",
        "unsolved_by_every_method": eval.unsolved.len(),
        "their_best_known_cost": eval.unsolved.iter().map(|&i| eval.best_known_cost[i]).collect::<Vec<_>>(),
        "failures_per_method": names.iter().enumerate().map(|(j, name)| {
            (name.clone(), json!(eval.runs_of(j).filter(|r| !r.success).count()))
        }).collect::<serde_json::Map<_, _>>(),
    });
    eprintln!(
        "  {} starts are solved by no method (best known costs {:?})",
        eval.unsolved.len(),
        eval.unsolved
            .iter()
            .map(|&i| (eval.best_known_cost[i] * 10.0).round() / 10.0)
            .collect::<Vec<_>>()
    );
    let per_start = json!({
        "format": "mom-warmstart-runs",
        "version": 1,
        "methods": names,
        "starts": eval.starts,
    });
    memory_of_motion::dataset_file::write_atomic(
        &o.out.join("runs.json"),
        serde_json::to_string(&per_start)?.as_bytes(),
    )?;

    let mut sizes = vec![0usize; labels.iter().max().map_or(0, |m| m + 1)];
    for &l in &labels {
        sizes[l] += 1;
    }
    let summary = json!({
        "format": "mom-warmstart-summary",
        "version": 1,
        "system": family.name(),
        "formulation": format!("{:?}", o.formulation).to_lowercase(),
        "family": family.description(),
        "test_starts": test_family.description(),
        "n_train": ds.len(),
        "train_cluster_sizes": sizes,
        "n_tests": o.tests,
        "seed": o.seed,
        "threads": o.threads,
        "max_iter": opts.max_iter,
        "solver": format!("{:?}", opts.solver),
        "load_average": std::fs::read_to_string("/proc/loadavg").ok(),
        "success_rule": format!("{} (strict: {})", eval.success_rule, eval.strict_rule),
        "parameters": {"moe": moe_params, "mlp": mlp_params},
        "training_seconds": training_seconds,
        "benchmark_seconds": eval.seconds,
        "methods": methods,
        "gate_threshold": {
            "chosen_percent": threshold,
            "rule": format!("highest validation success with mean iterations <= {GATE_TIME_FACTOR} x the top expert's alone"),
            "validation_starts": VALIDATION_STARTS,
            "validation_seed": o.seed.wrapping_add(1),
            "sweep": sweep,
        },
        "outcome_gate": {
            "starts": o.router_starts,
            "seed": o.seed.wrapping_add(2),
            "k": outcome_gate_k,
            "seconds": outcome_gate_seconds,
            "training_outcomes": outcomes,
            "chosen_margin_points": routed_margin,
            "rule": format!("highest validation success with mean iterations <= {GATE_TIME_FACTOR} x the gate's top expert's alone (moe), the narrowest margin among equals"),
            "moe_validation_iterations_mean": moe_validation_iterations,
            "sweep": routed_sweep,
        },
        "best_mode_rule": format!("final cost <= {} x the lowest final cost of any method from that start", opts.best_mode_tolerance),
        "failures": failures_shared,
        "crocoddyl_parameters": crocoddyl_mode,
        "paper": if o.system == System::Cartpole { serde_json::Value::Null } else { json!({
            "success_rate": {"cold": 0.024, "mlp": 0.172, "knn": 0.264, "moe": 0.998},
            "iterations_mean": {"cold": 36.3, "mlp": 37.6, "knn": 41.3, "moe": 31.1},
            "iterations_sd": {"cold": 14.7, "mlp": 42.7, "knn": 61.9, "moe": 7.9},
            "seconds_mean": {"cold": 0.14, "mlp": 0.14, "knn": 0.15, "moe": 0.12},
            "parameters": {"moe": 252472, "mlp": 245596}
        })}
    });
    let path = o.out.join("summary.json");
    memory_of_motion::dataset_file::write_atomic(
        &path,
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

const COLORS: [RGBColor; 8] = [
    RGBColor(127, 127, 127),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(188, 189, 34),
];

/// One method's solves: the guess's cost and the `(seconds, cost)` trace of each.
type Curve = (String, Vec<(f64, Vec<(f64, f64)>)>);

/// Mean and standard deviation of log10(cost) against wall-clock time, per method.
fn plot_cost_vs_time(path: &Path, system: &str, eval: &Evaluation) -> Result<()> {
    let curves: Vec<Curve> = (0..eval.methods.len())
        .map(|j| {
            (
                eval.methods[j].to_string(),
                eval.runs_of(j)
                    .map(|r| (r.initial_cost, r.trace.clone()))
                    .collect(),
            )
        })
        .collect();
    // Up to the time by which 95 % of the solves have ended.
    let mut ends: Vec<f64> = curves
        .iter()
        .flat_map(|(_, runs)| runs.iter().filter_map(|(_, tr)| tr.last().map(|p| p.0)))
        .collect();
    ends.sort_by(f64::total_cmp);
    let t_max = ends
        .get(ends.len() * 95 / 100)
        .copied()
        .unwrap_or(1.0)
        .clamp(1e-3, 1.0);
    let grid: Vec<f64> = (0..=100).map(|k| t_max * k as f64 / 100.0).collect();
    let root = SVGBackend::new(path, (760, 480)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{system}: cost against time (mean +- sd of log10 cost)"),
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..t_max, 0.0..7.0)?;
    chart
        .configure_mesh()
        .x_desc("wall-clock time (s)")
        .y_desc("log10 cost")
        .draw()?;
    for (c, (name, runs)) in curves.iter().enumerate() {
        let at = |t: f64, (c0, tr): &(f64, Vec<(f64, f64)>)| {
            let mut v = *c0;
            for &(ti, ci) in tr {
                if ti <= t {
                    v = ci;
                } else {
                    break;
                }
            }
            v.max(1e-3).log10()
        };
        let stats: Vec<(f64, f64, f64)> = grid
            .iter()
            .map(|&t| {
                let v: Vec<f64> = runs.iter().map(|r| at(t, r)).collect();
                let (m, s) = mean_sd(&v);
                (t, m, s)
            })
            .collect();
        let color = COLORS[c % COLORS.len()];
        let band: Vec<(f64, f64)> = stats
            .iter()
            .map(|&(t, m, s)| (t, m + s))
            .chain(stats.iter().rev().map(|&(t, m, s)| (t, m - s)))
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(band, color.mix(0.15))))?;
        chart
            .draw_series(LineSeries::new(
                stats.iter().map(|&(t, m, _)| (t, m)),
                color.stroke_width(2),
            ))?
            .label(name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

fn plot_boxes(
    path: &Path,
    title: &str,
    eval: &Evaluation,
    f: impl Fn(&RunRecord) -> f64,
    log: bool,
) -> Result<()> {
    let n_methods = eval.methods.len();
    let label = |x: &f64| method_label(&eval.methods, x);
    let values: Vec<Vec<f64>> = (0..n_methods)
        .map(|j| {
            eval.runs_of(j)
                .filter(|r| r.success)
                .map(|r| if log { f(r).max(1e-6).log10() } else { f(r) })
                .collect()
        })
        .collect();
    let lo = values
        .iter()
        .flatten()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let hi = values
        .iter()
        .flatten()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = if lo.is_finite() && hi > lo {
        (lo, hi)
    } else {
        (0.0, 1.0)
    };
    let pad = 0.05 * (hi - lo);
    let root = SVGBackend::new(path, (700, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            if log {
                format!("{title}, log10")
            } else {
                title.to_string()
            },
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..n_methods as f64, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_labels(n_methods * 2 + 1)
        .x_label_formatter(&label)
        .draw()?;
    for (j, v) in values.iter().enumerate() {
        if v.is_empty() {
            continue;
        }
        let mut s = v.clone();
        s.sort_by(f64::total_cmp);
        let q = |p: f64| s[((s.len() - 1) as f64 * p).round() as usize];
        let (x0, x1, xm) = (j as f64 + 0.2, j as f64 + 0.8, j as f64 + 0.5);
        let color = COLORS[j % COLORS.len()];
        chart.draw_series(std::iter::once(Rectangle::new(
            [(x0, q(0.25)), (x1, q(0.75))],
            color.mix(0.3).filled(),
        )))?;
        chart.draw_series(std::iter::once(Rectangle::new(
            [(x0, q(0.25)), (x1, q(0.75))],
            color.stroke_width(1),
        )))?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x0, q(0.5)), (x1, q(0.5))],
            color.stroke_width(2),
        )))?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(xm, q(0.0)), (xm, q(0.25))],
            color,
        )))?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(xm, q(0.75)), (xm, q(1.0))],
            color,
        )))?;
    }
    root.present()?;
    Ok(())
}

/// The method's name under the middle of its column (columns are `[j, j + 1)`), nothing elsewhere.
fn method_label(methods: &[Method], x: &f64) -> String {
    let i = (*x - 0.5).round();
    if (x - 0.5 - i).abs() < 1e-6 && i >= 0.0 {
        methods
            .get(i as usize)
            .map_or(String::new(), Method::to_string)
    } else {
        String::new()
    }
}

fn plot_success(path: &Path, eval: &Evaluation) -> Result<()> {
    let n_methods = eval.methods.len();
    let label = |x: &f64| method_label(&eval.methods, x);
    let root = SVGBackend::new(path, (700, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption("success rate (final cost < 100)", ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..n_methods as f64, 0.0..1.0)?;
    chart
        .configure_mesh()
        .x_labels(n_methods * 2 + 1)
        .x_label_formatter(&label)
        .draw()?;
    for (j, s) in eval.summaries.iter().enumerate() {
        let rate = s.success_rate;
        let color = COLORS[j % COLORS.len()];
        chart.draw_series(std::iter::once(Rectangle::new(
            [(j as f64 + 0.2, 0.0), (j as f64 + 0.8, rate)],
            color.filled(),
        )))?;
    }
    root.present()?;
    Ok(())
}

/// Success rate (cost rule, converged or not) within an iteration budget, per method: how the guesses fare
/// when the solver may run only `k` iterations.
fn plot_budget(path: &Path, eval: &Evaluation) -> Result<()> {
    let n = eval.starts.len().max(1) as f64;
    let max_k = eval
        .starts
        .iter()
        .flat_map(|s| &s.runs)
        .map(|r| r.iterations)
        .max()
        .unwrap_or(1)
        .max(2);
    let root = SVGBackend::new(path, (700, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption("success within an iteration budget", ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d((1.0..max_k as f64).log_scale(), 0.0..1.0)?;
    chart
        .configure_mesh()
        .x_desc("iteration budget")
        .y_desc("fraction of test starts")
        .draw()?;
    for (j, m) in eval.methods.iter().enumerate() {
        let name = m.to_string();
        let mut its: Vec<usize> = eval
            .runs_of(j)
            .filter(|r| r.success)
            .map(|r| r.iterations.max(1))
            .collect();
        its.sort_unstable();
        let mut pts = vec![(1.0, 0.0)];
        for (c, &k) in its.iter().enumerate() {
            pts.push((k as f64, c as f64 / n));
            pts.push((k as f64, (c + 1) as f64 / n));
        }
        pts.push((max_k as f64, its.len() as f64 / n));
        let color = COLORS[j % COLORS.len()];
        chart
            .draw_series(LineSeries::new(pts, color.stroke_width(2)))?
            .label(name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 15, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// Success within a wall-clock budget (prediction included), per method: the fraction of test starts whose
/// solve meets the success rule and ends within the budget, as a controller with that much time per
/// problem would see it; the budgets of the summary (5, 10, 20, 50 ms) are marked.
fn plot_time_budget(path: &Path, eval: &Evaluation) -> Result<()> {
    let n = eval.starts.len().max(1) as f64;
    let max_s = eval
        .starts
        .iter()
        .flat_map(|s| &s.runs)
        .map(|r| r.seconds)
        .fold(0.1f64, f64::max);
    let root = SVGBackend::new(path, (700, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "success within a wall-clock budget (prediction included)",
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d((1e-3..max_s).log_scale(), 0.0..1.0)?;
    chart
        .configure_mesh()
        .x_desc("budget per problem (s)")
        .y_desc("fraction of test starts")
        .draw()?;
    for &b in &eval.options.time_budgets_s {
        chart.draw_series(LineSeries::new(
            vec![(b, 0.0), (b, 1.0)],
            BLACK.mix(0.3).stroke_width(1),
        ))?;
    }
    for (j, m) in eval.methods.iter().enumerate() {
        let mut secs: Vec<f64> = eval
            .runs_of(j)
            .filter(|r| r.success)
            .map(|r| r.seconds.max(1e-3))
            .collect();
        secs.sort_by(f64::total_cmp);
        let mut pts = vec![(1e-3, 0.0)];
        for (c, &t) in secs.iter().enumerate() {
            pts.push((t, c as f64 / n));
            pts.push((t, (c + 1) as f64 / n));
        }
        pts.push((max_s, secs.len() as f64 / n));
        let color = COLORS[j % COLORS.len()];
        chart
            .draw_series(LineSeries::new(pts, color.stroke_width(2)))?
            .label(m.to_string())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 15, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}
