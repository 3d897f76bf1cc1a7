//! What the solver reports beyond every solver's vocabulary: the metrics it puts in
//! [`ocp_core::IterationInfo::metrics`] and [`ocp_core::Solution::metrics`], and typed views of them.
//!
//! Per iteration: `stop` (`|d1 + d2/2|`, the stopping value), `step` (accepted step length, the smallest one
//! tried when none was), `preg` (regularisation after its update), `ffeas` (largest gap at the
//! linearisation point), `d1` and `d2` (the expected improvement's terms), `stationarity` (the projected
//! gradient of the Lagrangian, only with [`crate::StationarityTest`]). Per solution: `stop`, `preg`,
//! `ffeas`, and for a [`ocp_core::StopReason::Stalled`] solve `stalled_in` (see [`DdpStall`]).
//!
//! ```
//! use boxfddp::{DdpIteration, DdpSolver, DdpStats, DdpVariant};
//! use ocp_core::{InitialGuess, Recorder, Solver};
//! # use std::sync::Arc;
//! # use ocp_core::nalgebra::DVector;
//! # use dynamics::{CartpoleTask, paper_cartpole_problem};
//! let problem = paper_cartpole_problem(DVector::from_vec(vec![0.0, 0.3, 0.0, 0.0]), &CartpoleTask::default())?;
//! let guess = InitialGuess::cold(&problem, &DVector::zeros(1))?;
//! let mut recorder = Recorder::default();
//! let solution = DdpSolver::with_defaults(DdpVariant::BoxFddp).solve(&problem, &guess, &mut recorder)?;
//! let last = DdpIteration::of(recorder.history.last().unwrap());
//! assert!(last.preg > 0.0 && last.step > 0.0);
//! let stats = DdpStats::of(&solution);
//! assert_eq!(stats.stall, None);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use ocp_core::{IterationInfo, Metrics, Solution};

/// One iteration's numbers, typed ([`DdpIteration::of`] reads them from the metrics).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DdpIteration {
    /// Stopping value `|d1 + d2/2|` (expected improvement of a full step).
    pub stop: f64,
    /// Accepted step length (the smallest one tried when none was accepted).
    pub step: f64,
    /// Regularisation after its update.
    pub preg: f64,
    /// Largest gap (infinity norm) at the linearisation point.
    pub ffeas: f64,
    /// Linear term `d1` of the expected improvement.
    pub d1: f64,
    /// Quadratic term `d2` of the expected improvement.
    pub d2: f64,
    /// Largest projected control gradient of the Lagrangian (NaN unless the stationarity test runs).
    pub stationarity: f64,
}

impl DdpIteration {
    /// The numbers of an iteration this solver reported (NaN for any it did not).
    pub fn of(info: &IterationInfo) -> Self {
        let m = &info.metrics;
        Self {
            stop: m.get_or_nan("stop"),
            step: m.get_or_nan("step"),
            preg: m.get_or_nan("preg"),
            ffeas: m.get_or_nan("ffeas"),
            d1: m.get_or_nan("d1"),
            d2: m.get_or_nan("d2"),
            stationarity: m.get_or_nan("stationarity"),
        }
    }

    pub(crate) fn metrics(&self) -> Metrics {
        let m = Metrics::new()
            .with("stop", self.stop)
            .with("step", self.step)
            .with("preg", self.preg)
            .with("ffeas", self.ffeas)
            .with("d1", self.d1)
            .with("d2", self.d2);
        if self.stationarity.is_nan() {
            m
        } else {
            m.with("stationarity", self.stationarity)
        }
    }
}

/// Where a stalled solve ([`ocp_core::StopReason::Stalled`]) got stuck with its regularisation at the
/// maximum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DdpStall {
    /// The backward pass kept failing (a non-positive-definite `Quu`, non-finite values).
    BackwardPass,
    /// Line searches kept failing (tiny or rejected steps, non-finite rollouts).
    LineSearch,
}

impl DdpStall {
    fn code(self) -> f64 {
        match self {
            Self::BackwardPass => 1.0,
            Self::LineSearch => 2.0,
        }
    }

    /// A sentence for people.
    pub fn describe(self) -> &'static str {
        match self {
            Self::BackwardPass => {
                "backward pass failed (non-positive-definite Quu or non-finite values) with the regularisation at its maximum"
            }
            Self::LineSearch => {
                "line search failed repeatedly (tiny steps or non-finite rollouts) with the regularisation at its maximum"
            }
        }
    }
}

/// A solution's numbers, typed ([`DdpStats::of`] reads them from the metrics).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DdpStats {
    /// Last stopping value.
    pub stop: f64,
    /// Regularisation at the end.
    pub preg: f64,
    /// Largest gap (infinity norm) at the last linearisation point.
    pub ffeas: f64,
    /// Where a stalled solve got stuck (`None` unless it stalled).
    pub stall: Option<DdpStall>,
}

impl DdpStats {
    /// The numbers of a solution this solver returned (NaN for any it did not report).
    pub fn of(solution: &Solution) -> Self {
        let m = &solution.metrics;
        let stall = m.get("stalled_in").and_then(|c| {
            [DdpStall::BackwardPass, DdpStall::LineSearch]
                .into_iter()
                .find(|s| s.code() == c)
        });
        Self {
            stop: m.get_or_nan("stop"),
            preg: m.get_or_nan("preg"),
            ffeas: m.get_or_nan("ffeas"),
            stall,
        }
    }

    pub(crate) fn metrics(&self) -> Metrics {
        let m = Metrics::new()
            .with("stop", self.stop)
            .with("preg", self.preg)
            .with("ffeas", self.ffeas);
        match self.stall {
            Some(s) => m.with("stalled_in", s.code()),
            None => m,
        }
    }
}
