//! Per-iteration observers: a recorder, a verbose printer, and the trait to plug in your own.

use std::io::Write;

use serde::Serialize;

use crate::Metrics;

/// What a solver reports after each completed iteration: what every solver has, and the solver's own
/// numbers in [`IterationInfo::metrics`] (boxfddp: the stopping value, step, regularisation, gaps...).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IterationInfo {
    /// Iteration index, from 0.
    pub iter: usize,
    /// Cost of the current iterate after the iteration.
    pub cost: f64,
    /// Whether the iteration changed the iterate (a step was accepted).
    pub accepted: bool,
    /// The solver's own numbers, by name (documented by the solver).
    pub metrics: Metrics,
}

/// How often an observer wants to hear about iterations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ObserverMode {
    /// Every iteration.
    #[default]
    Always,
    /// Every `n`-th iteration (and the first).
    Every(usize),
    /// Never.
    Never,
}

impl ObserverMode {
    /// Whether iteration `iter` is to be observed.
    pub fn wants(self, iter: usize) -> bool {
        match self {
            Self::Always => true,
            Self::Every(n) => n > 0 && iter.is_multiple_of(n),
            Self::Never => false,
        }
    }
}

/// Receives a solve's progress: its start, every completed iteration, its end (argmin's
/// `observe_init` / `observe_iter` / `observe_final`).
///
/// The project's other long computations report through observers of the same shape: dataset generation
/// (`memory_of_motion::Progress`), training (`moe::TrainObserver`) and clustering
/// (`homology_cluster::ClusterObserver`): `observe_init`, `observe`, `observe_final`, the first and last
/// with empty defaults.
///
/// ```
/// use ocp_core::{IterationInfo, Observer, Problem, Solution};
/// #[derive(Default)]
/// struct Count { started: bool, iterations: usize, ended: bool }
/// impl Observer for Count {
///     fn observe_init(&mut self, _problem: &Problem) { self.started = true; }
///     fn observe(&mut self, _info: &IterationInfo) { self.iterations += 1; }
///     fn observe_final(&mut self, _solution: &Solution) { self.ended = true; }
/// }
/// let c = Count::default();
/// assert!(!c.started && !c.ended && c.iterations == 0);
/// ```
pub trait Observer {
    /// Called once before the first iteration.
    fn observe_init(&mut self, problem: &crate::Problem) {
        let _ = problem;
    }
    /// Called after every completed iteration.
    fn observe(&mut self, info: &IterationInfo);
    /// Called once with the solution, after the last iteration.
    fn observe_final(&mut self, solution: &crate::Solution) {
        let _ = solution;
    }
}

/// Observes nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl Observer for NoObserver {
    fn observe(&mut self, _info: &IterationInfo) {}
}

/// Keeps every iteration in memory.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recorder {
    /// The iterations, in order.
    pub history: Vec<IterationInfo>,
}

impl Observer for Recorder {
    fn observe(&mut self, info: &IterationInfo) {
        self.history.push(*info);
    }
}

/// Writes a table row per observed iteration to a writer (e.g. `std::io::stderr()`): the iteration, whether
/// it was accepted, the cost, then the solver's metrics in its order (boxfddp: Crocoddyl's columns).
///
/// Write errors are ignored: logging never stops a solve.
#[derive(Debug)]
pub struct VerbosePrinter<W: Write> {
    out: W,
    mode: ObserverMode,
    rows: usize,
}

impl<W: Write> VerbosePrinter<W> {
    /// A printer writing to `out`.
    pub fn new(out: W, mode: ObserverMode) -> Self {
        Self { out, mode, rows: 0 }
    }

    /// Gives the writer back.
    pub fn into_inner(self) -> W {
        self.out
    }
}

impl<W: Write> Observer for VerbosePrinter<W> {
    fn observe(&mut self, info: &IterationInfo) {
        if !self.mode.wants(info.iter) {
            return;
        }
        if self.rows.is_multiple_of(10) {
            let mut header = String::from("iter  accepted  cost        ");
            for (name, _) in info.metrics.iter() {
                header.push_str(&format!("  {name:<10}"));
            }
            let _ = writeln!(self.out, "{}", header.trim_end());
        }
        self.rows += 1;
        let mut row = format!(
            "{:4}  {:8}  {:.6e}",
            info.iter,
            if info.accepted { "yes" } else { "no" },
            info.cost
        );
        for (_, value) in info.metrics.iter() {
            row.push_str(&format!("  {value:.4e}"));
        }
        let _ = writeln!(self.out, "{row}");
    }
}

impl<T: Observer + ?Sized> Observer for &mut T {
    fn observe_init(&mut self, problem: &crate::Problem) {
        (**self).observe_init(problem);
    }
    fn observe(&mut self, info: &IterationInfo) {
        (**self).observe(info);
    }
    fn observe_final(&mut self, solution: &crate::Solution) {
        (**self).observe_final(solution);
    }
}
