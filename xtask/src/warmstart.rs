//! `cargo xtask warmstart [--system quadrotor|cartpole]`: the warm-start benchmark.
//!
//! Trains the Mixture-of-Experts (one state and one control expert per topological class, and a gate) and the
//! baselines (one MLP per output, KNN, cold start) on the maze dataset of `cargo xtask quadrotor` (generated
//! here when missing), then solves test problems from fresh start states from each method's guess with
//! BoxFDDP (at most 1000 iterations). Writes `results/warmstart/summary.json` and the plots.
//!
//! `--system cartpole` runs the same benchmark on the paper's cart-pole: the random-start set of
//! `cargo xtask cartpole` (`results/cartpole/random_start.momd`, generated here when missing), labelled by the
//! same clustering (SO(2) form, velocities x 1/5), tests from the same start box; a success there is the dataset's
//! acceptance rule (converged, terminal cost below 0.1, |u| <= 10). Results go to `results/warmstart/cartpole/`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};

use crate::Flags;
use boxfddp::{BoxFddp, Variant};
use homology_cluster::{ClusterOptions, cluster_trajectories};
use memory_of_motion::scenarios::{CartpoleScenario, QuadrotorMazeScenario};
use memory_of_motion::{
    Dataset, GenerationParams, Method, NoProgress, Scenario, WarmStartModel, WarmStartParams,
    dataset_file, generate,
};
use ocp_core::nalgebra::DVector;
use ocp_core::{InitialGuess, IterationInfo, Observer, Problem, Solver};
use plotters::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde_json::json;
use traj_distance::Trajectories;

/// The guesses compared: the four methods of the paper, and two ways of using more than the gate's choice:
/// `moe-cost-ranked` evaluates every expert's predicted trajectory on the problem (one cost evaluation each)
/// and solves from the cheapest; `moe-best-of-3` solves from the gate's three most probable experts (in
/// parallel in a deployment; here one after the other, time summed) and keeps the best solution.
const METHODS: [&str; 6] = [
    "cold",
    "mlp",
    "knn",
    "moe",
    "moe-cost-ranked",
    "moe-best-of-3",
];

/// A quadrotor success in the authors' sense: final cost below 100.
const SUCCESS_COST: f64 = 100.0;

/// A solve "finds the best mode" when its final cost is within 1 % of the lowest any method reached.
const BEST_MODE_TOLERANCE: f64 = 1.01;

/// Iteration budgets of the success-within-budget profile.
const BUDGETS: [usize; 8] = [10, 20, 30, 50, 100, 200, 500, 1000];

/// The benchmarked system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum System {
    Quadrotor,
    Cartpole,
}

impl System {
    fn name(self) -> &'static str {
        match self {
            Self::Quadrotor => "quadrotor-maze",
            Self::Cartpole => "paper-cartpole",
        }
    }
}

#[derive(Debug, Clone)]
struct Options {
    system: System,
    tests: usize,
    train_starts: usize,
    seed: u64,
    threads: usize,
    dataset: PathBuf,
    labels: PathBuf,
    out: PathBuf,
}

impl Options {
    fn parse(flags: &Flags) -> Result<Self> {
        flags.allow_only(&[
            "system",
            "tests",
            "train-starts",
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
        let root = crate::workspace_root().join("results");
        let (dataset, out) = match system {
            System::Quadrotor => (root.join("quadrotor/maze.momd"), "warmstart"),
            System::Cartpole => (
                root.join("cartpole/random_start.momd"),
                "warmstart/cartpole",
            ),
        };
        let o = Self {
            system,
            tests: flags.usize_or("tests", 500)?,
            train_starts: flags.usize_or("train-starts", 2000)?,
            seed: flags.u64_or("seed", 0)?,
            threads: flags.threads()?,
            dataset: flags.path("dataset")?.unwrap_or(dataset),
            labels: flags
                .path("labels")?
                .unwrap_or_else(|| root.join("quadrotor/labels.json")),
            out: flags.out_dir(out)?,
        };
        if o.tests == 0 || o.threads == 0 || o.train_starts < 2 {
            bail!("--tests and --threads must be at least 1, --train-starts at least 2");
        }
        Ok(o)
    }
}

/// Records the cost after every iteration with its wall-clock time since the solve began.
struct Timed {
    start: Instant,
    trace: Vec<(f64, f64)>,
}

impl Observer for Timed {
    fn observe(&mut self, info: &IterationInfo) {
        self.trace
            .push((self.start.elapsed().as_secs_f64(), info.cost));
    }
}

#[derive(Debug, Clone)]
struct Run {
    converged: bool,
    iterations: usize,
    cost: f64,
    seconds: f64,
    success: bool,
    strict: bool,
    initial_cost: f64,
    trace: Vec<(f64, f64)>,
}

fn solve_from(
    solver: &mut BoxFddp,
    problem: &Problem,
    scenario: &dyn Scenario,
    xs: Vec<DVector<f64>>,
    us: Vec<DVector<f64>>,
) -> Result<Run> {
    let initial_cost = problem.cost(&xs, &us)?;
    let guess = InitialGuess::from_states_controls(problem, xs, us, false)?;
    let mut obs = Timed {
        start: Instant::now(),
        trace: Vec::new(),
    };
    let s = solver.solve(problem, &guess, &mut obs)?;
    let seconds = obs.start.elapsed().as_secs_f64();
    Ok(Run {
        converged: s.converged,
        iterations: s.iterations,
        cost: s.cost,
        seconds,
        success: if scenario.system() == System::Quadrotor.name() {
            s.cost < SUCCESS_COST
        } else {
            scenario.accept(problem, &s)
        },
        strict: scenario.accept(problem, &s),
        initial_cost,
        trace: obs.trace,
    })
}

fn run_method(
    method: &str,
    model: &WarmStartModel,
    solver: &mut BoxFddp,
    problem: &Problem,
    scenario: &dyn Scenario,
    x0: &[f64],
) -> Result<Run> {
    if method == "moe-best-of-3" {
        let mut best: Option<Run> = None;
        let mut total = 0.0;
        for g in model.predict_ranked(x0, 3)? {
            let r = solve_from(solver, problem, scenario, g.xs, g.us)?;
            total += r.seconds;
            if best.as_ref().is_none_or(|b| r.cost < b.cost) {
                best = Some(r);
            }
        }
        let mut best = best.context("the mixture has no experts")?;
        // Sequential cost of trying them all: the time a single core needs.
        best.seconds = total;
        return Ok(best);
    }
    if method == "moe-cost-ranked" {
        let t = Instant::now();
        let mut best: Option<(f64, memory_of_motion::RankedGuess)> = None;
        for g in model.predict_ranked(x0, model.moe.n_clusters())? {
            let c = problem.cost(&g.xs, &g.us)?;
            if best.as_ref().is_none_or(|(bc, _)| c < *bc) {
                best = Some((c, g));
            }
        }
        let (_, g) = best.context("the mixture has no experts")?;
        let ranking = t.elapsed().as_secs_f64();
        let mut r = solve_from(solver, problem, scenario, g.xs, g.us)?;
        r.seconds += ranking;
        return Ok(r);
    }
    let (xs, us) = model.predict(Method::from_name(method)?, x0)?;
    solve_from(solver, problem, scenario, xs, us)
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64;
    (m, var.sqrt())
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    if s.is_empty() {
        f64::NAN
    } else {
        s[s.len() / 2]
    }
}

/// The dataset and its class labels: from `cargo xtask quadrotor`'s results, or made here.
fn dataset_and_labels(o: &Options) -> Result<(Dataset, Vec<usize>)> {
    if o.system == System::Cartpole {
        return cartpole_dataset_and_labels(o);
    }
    if o.dataset.exists() && o.labels.exists() {
        let ds = dataset_file::load(&o.dataset)?;
        let text = std::fs::read_to_string(&o.labels)
            .with_context(|| format!("reading {}", o.labels.display()))?;
        let labels: Vec<usize> = serde_json::from_str(&text)
            .with_context(|| format!("parsing {}", o.labels.display()))?;
        if labels.len() != ds.len() {
            bail!(
                "{} has {} labels for {} solutions in {}",
                o.labels.display(),
                labels.len(),
                ds.len(),
                o.dataset.display()
            );
        }
        eprintln!(
            "using {} ({} solutions) and its labels",
            o.dataset.display(),
            ds.len()
        );
        return Ok((ds, labels));
    }
    eprintln!(
        "no quadrotor results found: generating {} training solutions...",
        o.train_starts
    );
    let scenario = QuadrotorMazeScenario::default();
    let params = GenerationParams {
        n_starts: o.train_starts,
        solutions_per_start: 1,
        max_attempts_per_start: 1,
        max_iter: 1000,
        seed: o.seed,
        threads: o.threads,
    };
    let ds = generate(&scenario, &params, &NoProgress)?;
    let t = Trajectories::new(&ds.states, ds.len(), ds.knots(), ds.nx)?;
    let opts = ClusterOptions {
        dims: Some(vec![0, 1, 2]),
        filtration_trajectory_stride: (ds.len() / 50).max(1),
        filtration_knot_stride: 2,
        n_threads: o.threads,
        ..ClusterOptions::default()
    };
    let r = cluster_trajectories(&t, &opts)?;
    eprintln!("{} solutions in {} classes", ds.len(), r.num_clusters);
    Ok((ds, r.labels))
}

/// The cart-pole random-start set and its labels from the same clustering as `cargo xtask cartpole`.
fn cartpole_dataset_and_labels(o: &Options) -> Result<(Dataset, Vec<usize>)> {
    let scenario = CartpoleScenario::random_starts();
    let ds = if o.dataset.exists() {
        let ds = dataset_file::load(&o.dataset)?;
        if ds.system != System::Cartpole.name() {
            bail!(
                "{} holds a `{}` dataset, not a paper-cartpole one",
                o.dataset.display(),
                ds.system
            );
        }
        eprintln!("using {} ({} solutions)", o.dataset.display(), ds.len());
        ds
    } else {
        eprintln!("no cart-pole results found: generating 40 starts x 10 solutions...");
        let params = GenerationParams {
            n_starts: 40,
            solutions_per_start: 10,
            max_attempts_per_start: 100,
            max_iter: 1000,
            seed: o.seed.wrapping_add(1),
            threads: o.threads,
        };
        generate(&scenario, &params, &NoProgress)?
    };
    let feats = crate::cartpole::so2_states(&ds);
    let t = Trajectories::new(&feats, ds.len(), ds.knots(), 5)?;
    let opts = crate::cartpole::options(ds.len(), 0.2, scenario.terminal_cost_max, o.threads);
    let r = cluster_trajectories(&t, &opts)?;
    eprintln!("{} solutions in {} classes", ds.len(), r.num_clusters);
    Ok((ds, r.labels))
}

struct TrainLog;

impl moe::TrainObserver for TrainLog {
    fn on_epoch(&mut self, _info: &moe::EpochInfo<'_>) {}
    fn on_end(&mut self, model: &str, report: &moe::TrainReport) {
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
    let (ds, labels) = dataset_and_labels(&o)?;
    let maze = QuadrotorMazeScenario::default();
    let cartpole = CartpoleScenario::random_starts();
    let (scenario, cold): (&dyn Scenario, Vec<f64>) = match o.system {
        System::Quadrotor => (&maze, vec![maze.task.quadrotor.params.hover_thrust(); 4]),
        System::Cartpole => (&cartpole, vec![0.0]),
    };
    eprintln!(
        "training the mixture of experts and the baselines on {} solutions...",
        ds.len()
    );
    let t = Instant::now();
    let model = WarmStartModel::train(
        &ds,
        &labels,
        &cold,
        &WarmStartParams::default().seeded(o.seed),
        &mut TrainLog,
    )?;
    let training_seconds = t.elapsed().as_secs_f64();
    model.save(&o.out.join("model.mom"))?;
    let (moe_params, mlp_params) = model.parameter_counts();
    eprintln!(
        "trained in {training_seconds:.1} s (mixture {moe_params} parameters, MLP {mlp_params})"
    );

    // Test starts from the training box, from a seed stream of their own.
    let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
    rng.set_stream(u64::MAX);
    let starts: Vec<Vec<f64>> = (0..o.tests)
        .map(|_| scenario.sample_start(&mut rng))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(o.threads)
        .build()?;
    eprintln!(
        "solving {} test problems from {} guesses each...",
        o.tests,
        METHODS.len()
    );
    let bar = indicatif::ProgressBar::new(o.tests as u64);
    let t = Instant::now();
    let results: Vec<Result<Vec<Run>>> = pool.install(|| {
        starts
            .par_iter()
            .map_init(
                || BoxFddp::with_defaults(Variant::BoxFddp),
                |solver, x0| {
                    let problem = scenario.problem(x0)?;
                    let runs = METHODS
                        .iter()
                        .map(|m| run_method(m, &model, solver, &problem, scenario, x0))
                        .collect::<Result<Vec<_>>>();
                    bar.inc(1);
                    runs
                },
            )
            .collect()
    });
    bar.finish_and_clear();
    let runs: Vec<Vec<Run>> = results.into_iter().collect::<Result<_>>()?;
    let benchmark_seconds = t.elapsed().as_secs_f64();

    // The lowest final cost any method reached from each start: the best known local minimum.
    let best_known: Vec<f64> = runs
        .iter()
        .map(|r| r.iter().map(|m| m.cost).fold(f64::INFINITY, f64::min))
        .collect();
    let mut methods = serde_json::Map::new();
    let mut curves = Vec::new();
    for (j, name) in METHODS.iter().enumerate() {
        let all: Vec<&Run> = runs.iter().map(|r| &r[j]).collect();
        let ok: Vec<&Run> = all.iter().copied().filter(|r| r.success).collect();
        let it: Vec<f64> = ok.iter().map(|r| r.iterations as f64).collect();
        let secs: Vec<f64> = ok.iter().map(|r| r.seconds).collect();
        let cost: Vec<f64> = ok.iter().map(|r| r.cost).collect();
        let init: Vec<f64> = all.iter().map(|r| r.initial_cost).collect();
        let n = all.len() as f64;
        methods.insert(
            (*name).to_string(),
            json!({
                "success_rate": ok.len() as f64 / n,
                "strict_success_rate": all.iter().filter(|r| r.strict).count() as f64 / n,
                "converged_rate": all.iter().filter(|r| r.converged).count() as f64 / n,
                "iterations_mean": mean_sd(&it).0, "iterations_sd": mean_sd(&it).1, "iterations_median": median(&it),
                "seconds_mean": mean_sd(&secs).0, "seconds_sd": mean_sd(&secs).1, "seconds_median": median(&secs),
                "final_cost_mean": mean_sd(&cost).0, "final_cost_sd": mean_sd(&cost).1, "final_cost_median": median(&cost),
                "initial_cost_median": median(&init),
                "best_mode_rate": runs.iter().zip(&best_known)
                    .filter(|(r, b)| r[j].cost <= BEST_MODE_TOLERANCE * **b).count() as f64 / n,
                "success_within_budget": BUDGETS.iter().map(|&k| {
                    let c = all.iter().filter(|r| r.success && r.iterations <= k).count();
                    json!({"iterations": k, "rate": c as f64 / n})
                }).collect::<Vec<_>>(),
            }),
        );
        curves.push((
            *name,
            all.iter()
                .map(|r| (r.initial_cost, r.trace.clone()))
                .collect::<Vec<_>>(),
        ));
        eprintln!(
            "  {name:>14}: success {:5.1}% (strict {:5.1}%), iterations {:.1} +- {:.1}, {:.3} s",
            100.0 * ok.len() as f64 / n,
            100.0 * all.iter().filter(|r| r.strict).count() as f64 / n,
            mean_sd(&it).0,
            mean_sd(&it).1,
            mean_sd(&secs).0
        );
    }
    plot_cost_vs_time(&o.out.join("cost_vs_time.svg"), o.system.name(), &curves)?;
    plot_boxes(
        &o.out.join("iterations.svg"),
        "iterations (successful solves)",
        &runs,
        |r| r.iterations as f64,
        false,
    )?;
    plot_boxes(
        &o.out.join("final_cost.svg"),
        "final cost (successful solves)",
        &runs,
        |r| r.cost,
        true,
    )?;
    plot_success(&o.out.join("success.svg"), &methods)?;
    plot_budget(&o.out.join("success_vs_budget.svg"), &runs)?;

    // Starts that no method solves: their best known cost shows whether the threshold or the guesses fail.
    let unsolved: Vec<usize> = (0..runs.len())
        .filter(|&i| runs[i].iter().all(|r| !r.success))
        .collect();
    let failures_shared = json!({
        "unsolved_by_every_method": unsolved.len(),
        "their_best_known_cost": unsolved.iter().map(|&i| best_known[i]).collect::<Vec<_>>(),
        "failures_per_method": METHODS.iter().enumerate().map(|(j, name)| {
            let own = runs.iter().filter(|r| !r[j].success).count();
            ((*name).to_string(), json!(own))
        }).collect::<serde_json::Map<_, _>>(),
    });
    eprintln!(
        "  {} starts are solved by no method (best known costs {:?})",
        unsolved.len(),
        unsolved
            .iter()
            .map(|&i| (best_known[i] * 10.0).round() / 10.0)
            .collect::<Vec<_>>()
    );
    let per_start = json!({
        "format": "mom-warmstart-runs",
        "version": 1,
        "methods": METHODS,
        "starts": starts.iter().zip(&runs).map(|(x0, r)| json!({
            "x0": x0,
            "runs": r.iter().map(|m| json!({
                "success": m.success, "strict": m.strict, "converged": m.converged,
                "iterations": m.iterations, "cost": m.cost, "seconds": m.seconds,
                "initial_cost": m.initial_cost,
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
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
        "system": o.system.name(),
        "n_train": ds.len(),
        "train_cluster_sizes": sizes,
        "n_tests": o.tests,
        "seed": o.seed,
        "threads": o.threads,
        "max_iter": 1000,
        "success_rule": match o.system {
            System::Quadrotor => "final cost < 100 (strict: also reaches the goal within 0.02 m, no collision, thrust <= 5.1 N)",
            System::Cartpole => "converged, terminal cost < 0.1 and |u| <= 10 (the dataset's acceptance rule; strict: the same)",
        },
        "parameters": {"moe": moe_params, "mlp": mlp_params},
        "training_seconds": training_seconds,
        "benchmark_seconds": benchmark_seconds,
        "methods": methods,
        "best_mode_rule": format!("final cost <= {BEST_MODE_TOLERANCE} x the lowest final cost of any method from that start"),
        "failures": failures_shared,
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

const COLORS: [RGBColor; 6] = [
    RGBColor(127, 127, 127),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
];

type Curves<'a> = [(&'a str, Vec<(f64, Vec<(f64, f64)>)>)];

/// Mean and standard deviation of log10(cost) against wall-clock time, per method.
fn plot_cost_vs_time(path: &Path, system: &str, curves: &Curves<'_>) -> Result<()> {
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
            .label(*name)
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
    runs: &[Vec<Run>],
    f: impl Fn(&Run) -> f64,
    log: bool,
) -> Result<()> {
    let values: Vec<Vec<f64>> = (0..METHODS.len())
        .map(|j| {
            runs.iter()
                .map(|r| &r[j])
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
        .build_cartesian_2d(0.0..METHODS.len() as f64, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .x_labels(METHODS.len() * 2 + 1)
        .x_label_formatter(&method_label)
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
fn method_label(x: &f64) -> String {
    let i = (*x - 0.5).round();
    if (x - 0.5 - i).abs() < 1e-6 && i >= 0.0 {
        METHODS
            .get(i as usize)
            .map_or(String::new(), |s| s.to_string())
    } else {
        String::new()
    }
}

fn plot_success(path: &Path, methods: &serde_json::Map<String, serde_json::Value>) -> Result<()> {
    let root = SVGBackend::new(path, (700, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption("success rate (final cost < 100)", ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..METHODS.len() as f64, 0.0..1.0)?;
    chart
        .configure_mesh()
        .x_labels(METHODS.len() * 2 + 1)
        .x_label_formatter(&method_label)
        .draw()?;
    for (j, name) in METHODS.iter().enumerate() {
        let rate = methods[*name]["success_rate"].as_f64().unwrap_or(0.0);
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
fn plot_budget(path: &Path, runs: &[Vec<Run>]) -> Result<()> {
    let n = runs.len().max(1) as f64;
    let max_k = runs
        .iter()
        .flatten()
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
    for (j, name) in METHODS.iter().enumerate() {
        let mut its: Vec<usize> = runs
            .iter()
            .map(|r| &r[j])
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
            .label(*name)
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
