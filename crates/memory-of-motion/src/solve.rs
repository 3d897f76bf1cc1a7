//! One solve from the command line's inputs: a problem family, a start state, an optional initial guess
//! file, a solver variant; the result as a JSON-ready report.

use std::path::Path;
use std::sync::Arc;

use boxfddp::{DdpSolver, DdpVariant, SolverParams};
use ocp_core::nalgebra::DVector;
use ocp_core::{ControlBounds, InitialGuess, Observer, Problem, RunningModel, Solver};
use serde::Serialize;
use serde_json::Value;

use crate::{Family, MomError};

/// What `mom solve` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolveReport {
    /// Whether the stopping criterion was met.
    pub converged: bool,
    /// Completed iterations (Crocoddyl's `iter + 1` on convergence).
    pub iterations: usize,
    /// Final cost.
    pub cost: f64,
    /// Final stopping criterion `|d1 + d2/2|`.
    pub stop: f64,
    /// Why the solve ended (`converged`, `max_iterations`, `stalled`).
    pub reason: ocp_core::StopReason,
    /// The reason in words (for a stalled solve: where it stalled).
    pub reason_text: &'static str,
    /// Final regularisation.
    pub preg: f64,
    /// States, `T + 1` rows.
    pub xs: Vec<Vec<f64>>,
    /// Controls, `T` rows.
    pub us: Vec<Vec<f64>>,
}

/// Inputs of one solve.
#[derive(Debug, Clone)]
pub struct SolveRequest {
    /// The problem family.
    pub problem: Family,
    /// Start state.
    pub x0: Vec<f64>,
    /// Initial guess; `None` for the cold start.
    pub init: Option<GuessFile>,
    /// The variant.
    pub variant: DdpVariant,
    /// Iteration limit.
    pub max_iter: usize,
    /// Control bounds replacing the problem's (lower, upper), each of length 1 (broadcast) or `nu`.
    pub bounds: Option<(Vec<f64>, Vec<f64>)>,
    /// Crocoddyl 3.2.1's parameters (`SolverParams::crocoddyl`) instead of the project's default
    /// (`SolverParams::new`).
    pub crocoddyl: bool,
}

/// An initial guess as read from a JSON file `{"us": [...], "xs": [...], "is_feasible": bool}`.
#[derive(Debug, Clone, PartialEq)]
pub struct GuessFile {
    /// Control rows (a number per knot is accepted for one control).
    pub us: Vec<Vec<f64>>,
    /// Optional state rows.
    pub xs: Option<Vec<Vec<f64>>>,
    /// Optional feasibility flag (default: true for a control-only guess, false with states).
    pub is_feasible: Option<bool>,
}

fn rows(path: &Path, key: &str, v: &Value) -> Result<Vec<Vec<f64>>, MomError> {
    let bad = |message: String| MomError::BadFile {
        path: path.to_path_buf(),
        message,
    };
    let arr = v
        .as_array()
        .ok_or_else(|| bad(format!("`{key}` must be an array")))?;
    arr.iter()
        .enumerate()
        .map(|(t, row)| match row {
            Value::Number(n) => n
                .as_f64()
                .map(|x| vec![x])
                .ok_or_else(|| bad(format!("{key}[{t}] is not a number"))),
            Value::Array(entries) => entries
                .iter()
                .enumerate()
                .map(|(i, x)| {
                    x.as_f64()
                        .ok_or_else(|| bad(format!("{key}[{t}][{i}] is not a number")))
                })
                .collect(),
            _ => Err(bad(format!(
                "{key}[{t}] must be a number or an array of numbers"
            ))),
        })
        .collect()
}

impl GuessFile {
    /// Reads and parses a guess file.
    ///
    /// # Errors
    /// [`MomError::Io`] or [`MomError::BadFile`] naming what is wrong.
    pub fn read(path: &Path) -> Result<Self, MomError> {
        let text = std::fs::read_to_string(path).map_err(|source| MomError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(path, &text)
    }

    /// Parses guess JSON (`path` is used in messages).
    ///
    /// # Errors
    /// [`MomError::BadFile`].
    pub fn parse(path: &Path, text: &str) -> Result<Self, MomError> {
        let bad = |message: String| MomError::BadFile {
            path: path.to_path_buf(),
            message,
        };
        let v: Value = serde_json::from_str(text).map_err(|e| {
            let hint = if text.contains("NaN") || text.contains("Infinity") {
                " (NaN and Infinity are not JSON numbers, and a guess must be finite)"
            } else {
                ""
            };
            bad(format!("not valid JSON: {e}{hint}"))
        })?;
        let obj = v
            .as_object()
            .ok_or_else(|| bad("expected a JSON object with key `us`".into()))?;
        let us = rows(
            path,
            "us",
            obj.get("us")
                .ok_or_else(|| bad("missing key `us`".into()))?,
        )?;
        let xs = obj.get("xs").map(|x| rows(path, "xs", x)).transpose()?;
        let is_feasible = match obj.get("is_feasible") {
            None => None,
            Some(Value::Bool(b)) => Some(*b),
            Some(_) => return Err(bad("`is_feasible` must be true or false".into())),
        };
        Ok(Self {
            us,
            xs,
            is_feasible,
        })
    }

    /// The initial guess for `problem`.
    ///
    /// # Errors
    /// [`MomError::Ocp`] for wrong dimensions or non-finite values (naming knot and entry).
    pub fn to_guess(&self, problem: &Problem) -> Result<InitialGuess, MomError> {
        let us: Vec<_> = self.us.iter().map(|u| DVector::from_row_slice(u)).collect();
        Ok(match &self.xs {
            None => {
                let mut g = InitialGuess::from_controls(problem, us)?;
                g.is_feasible = self.is_feasible.unwrap_or(true);
                g
            }
            Some(xs) => {
                let xs = xs.iter().map(|x| DVector::from_row_slice(x)).collect();
                InitialGuess::from_states_controls(
                    problem,
                    xs,
                    us,
                    self.is_feasible.unwrap_or(false),
                )?
            }
        })
    }
}

fn broadcast(what: &'static str, v: &[f64], nu: usize) -> Result<DVector<f64>, MomError> {
    match v.len() {
        1 => Ok(DVector::from_element(nu, v[0])),
        n if n == nu => Ok(DVector::from_row_slice(v)),
        n => Err(MomError::InvalidParam {
            name: what,
            reason: format!("{n} entries; expected 1 or {nu}"),
        }),
    }
}

/// Builds the problem and guess of a request (checked) without solving.
///
/// # Errors
/// [`MomError`] naming the bad input.
pub fn prepare(req: &SolveRequest) -> Result<(Problem, InitialGuess), MomError> {
    let mut problem = req.problem.problem(&req.x0)?;
    if let Some((lb, ub)) = &req.bounds {
        let nu = problem.nu();
        let b = ControlBounds::new(
            broadcast("lower bound", lb, nu)?,
            broadcast("upper bound", ub, nu)?,
        )?;
        problem = with_bounds(&problem, b)?;
    }
    let guess = match &req.init {
        Some(g) => g.to_guess(&problem)?,
        None => req.problem.cold_guess(&problem)?,
    };
    Ok((problem, guess))
}

/// Runs one solve.
///
/// # Errors
/// [`MomError`] for bad input; a solve that does not converge is reported, not an error.
pub fn solve(req: &SolveRequest, observer: &mut dyn Observer) -> Result<SolveReport, MomError> {
    let (problem, guess) = prepare(req)?;
    if req.max_iter == 0 {
        return Err(MomError::InvalidParam {
            name: "max_iter",
            reason: "must be at least 1".into(),
        });
    }
    let mut params = if req.crocoddyl {
        SolverParams::crocoddyl(req.variant)
    } else {
        SolverParams::new(req.variant)
    };
    params.max_iter = req.max_iter;
    let mut solver = DdpSolver::new(params.check()?);
    let s = solver.solve(&problem, &guess, observer)?;
    let stats = boxfddp::DdpStats::of(&s);
    Ok(SolveReport {
        converged: s.converged,
        iterations: s.iterations,
        cost: s.cost,
        stop: stats.stop,
        reason: s.reason,
        reason_text: stats
            .stall
            .map_or_else(|| s.reason.describe(), boxfddp::DdpStall::describe),
        preg: stats.preg,
        xs: s.trajectory.xs_rows(),
        us: s.trajectory.us_rows(),
    })
}

/// The same problem with other control bounds on every knot.
///
/// # Errors
/// [`MomError::Ocp`] when the bounds do not fit the problem.
pub fn with_bounds(problem: &Problem, bounds: ControlBounds) -> Result<Problem, MomError> {
    let running = problem
        .running()
        .iter()
        .map(|m| {
            RunningModel::new(
                Arc::clone(&m.dynamics),
                Arc::clone(&m.cost),
                Some(bounds.clone()),
            )
        })
        .collect();
    Ok(Problem::new(
        problem.x0().clone(),
        running,
        Arc::clone(problem.terminal()),
    )?)
}
