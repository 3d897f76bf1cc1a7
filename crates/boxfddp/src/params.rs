//! Solver parameters, checked once into [`ValidParams`] (linfa's `Params` / `ValidParams` pattern).

use crate::BoxFddpError;

/// Which member of the family runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DdpVariant {
    /// Classic DDP: single shooting, every trial is a rollout from `x0`.
    Ddp,
    /// Feasibility-driven DDP: multiple shooting, gaps closed gradually.
    Fddp,
    /// DDP with control bounds (projected-Newton box QP in the backward pass, clamped rollouts).
    BoxDdp,
    /// FDDP with control bounds: the paper's solver.
    BoxFddp,
}

impl DdpVariant {
    /// Whether the variant handles control bounds.
    pub fn is_box(self) -> bool {
        matches!(self, Self::BoxDdp | Self::BoxFddp)
    }

    /// Whether the variant is feasibility-driven (multiple shooting).
    pub fn is_feasibility_driven(self) -> bool {
        matches!(self, Self::Fddp | Self::BoxFddp)
    }

    /// The command-line name (`ddp`, `fddp`, `boxddp`, `boxfddp`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Ddp => "ddp",
            Self::Fddp => "fddp",
            Self::BoxDdp => "boxddp",
            Self::BoxFddp => "boxfddp",
        }
    }

    /// Parses a command-line name.
    pub fn from_name(name: &str) -> Option<Self> {
        [Self::Ddp, Self::Fddp, Self::BoxDdp, Self::BoxFddp]
            .into_iter()
            .find(|v| v.name() == name)
    }
}

/// Parameters of the projected-Newton box QP used inside the box variants.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxQpParams {
    /// Maximum Newton iterations (Crocoddyl in the solver: 100).
    pub max_iter: usize,
    /// Line-search acceptance ratio (0.1).
    pub th_acceptstep: f64,
    /// Free-gradient infinity-norm threshold (in the solver: 1e-5).
    pub th_grad: f64,
    /// Regularisation added to the free Hessian (in the solver: 0).
    pub reg: f64,
    /// Step lengths tried by its line search (1, 1/2, ..., 1/512).
    pub alphas: Vec<f64>,
}

impl Default for BoxQpParams {
    /// The values Crocoddyl's box solvers construct their QP with.
    fn default() -> Self {
        Self {
            max_iter: 100,
            th_acceptstep: 0.1,
            th_grad: 1e-5,
            reg: 0.0,
            alphas: halvings(10),
        }
    }
}

/// `1, 1/2, ..., 2^-(n-1)`.
pub(crate) fn halvings(n: usize) -> Vec<f64> {
    (0..n).map(|i| 1.0 / 2f64.powi(i as i32)).collect()
}

/// The stationarity (first-order optimality, KKT) test of the box-constrained problem, checked at every new
/// iterate before its backward pass: the solve has converged when
///
/// - every projected control gradient of the Lagrangian is at most `gradient_tol`:
///   `max_t |u_t - clamp(u_t - g_t, lb, ub)|_inf <= gradient_tol` with `g_t = l_u + F_u^T lambda_{t+1}` and the
///   multipliers of the adjoint sweep `lambda_T = l_T,x`, `lambda_t = l_x + F_x^T lambda_{t+1}` (for the
///   variants without bounds, `|g_t|_inf`); units: cost per control unit;
/// - and every dynamics gap is at most `gap_tol`: `max_t |f(x_t, u_t) - x_{t+1}|_inf` and `|x0 - x_0|_inf`
///   (state units).
///
/// mim-solvers' SQP stops on the same two quantities. Near a minimum with control Hessians of at least
/// `mu` (cost per control unit squared), a projected gradient of `eps` leaves at most about `n eps^2 / (2 mu)`
/// of cost on the table (`n` controls in all).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationarityTest {
    /// Largest projected control gradient (cost per control unit).
    pub gradient_tol: f64,
    /// Largest dynamics gap (state units).
    pub gap_tol: f64,
}

/// Solver parameters: Crocoddyl 3.2.1's ([`SolverParams::crocoddyl`]) or the project's default
/// ([`SolverParams::new`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SolverParams {
    /// The variant.
    pub variant: DdpVariant,
    /// Maximum iterations (the `mom` CLI uses 1000; Crocoddyl's `solve()` default is 100).
    pub max_iter: usize,
    /// Stopping threshold on `|d1 + d2/2|` (1e-9 for DDP/FDDP, 5e-5 for the box variants).
    pub th_stop: f64,
    /// Armijo-like acceptance ratio of the line search (0.1).
    pub th_acceptstep: f64,
    /// Accepted cost increase ratio while infeasible (2, FDDP family only).
    pub th_acceptnegstep: f64,
    /// Gradient threshold under which any step is accepted (1e-12).
    pub th_grad: f64,
    /// Steps above this decrease the regularisation (0.5).
    pub th_stepdec: f64,
    /// Steps at or below this increase the regularisation (Crocoddyl 0.01; the project's box default 0.5).
    pub th_stepinc: f64,
    /// Regularisation increase factor (10).
    pub reg_incfactor: f64,
    /// Regularisation decrease factor (10).
    pub reg_decfactor: f64,
    /// Minimum regularisation, also the initial one (1e-9).
    pub reg_min: f64,
    /// Maximum regularisation (1e9); reaching it ends the solve.
    pub reg_max: f64,
    /// Initial regularisation; `None` means `reg_min`.
    pub init_reg: Option<f64>,
    /// Step lengths tried by the line search, in order (1, 1/2, ..., 1/512).
    pub alphas: Vec<f64>,
    /// Box-QP parameters (box variants only).
    pub box_qp: BoxQpParams,
    /// Also stop at a stationary iterate ([`StationarityTest`]); `None` (Crocoddyl): only `th_stop`.
    pub stationarity: Option<StationarityTest>,
    /// Box variants: the value-function gradient and the expected improvement of the step the box QP takes,
    /// including the feed-forward of clamped controls that are not yet at their bound (`Vx = Qx + K^T (Quu
    /// k - Qu) - Qxu k` and `d1 = sum Qu^T k` with all of `Qu`). `false` (Crocoddyl): `Vx = Qx - K^T Qu` and
    /// the clamped entries of `Qu` zeroed, which is the same model once every clamped control sits on its
    /// bound.
    pub consistent_clamping: bool,
    /// Box variants: feedback gains only for the controls farther than `tol * (1 + |bound|)` from both
    /// their bounds (`Some(tol)`; a free control on or next to a bound moves by its feed-forward alone, the
    /// others' feedback is re-optimised without it), and `Vx` as in `consistent_clamping`. `None`
    /// (Crocoddyl): a free control on its bound has feedback, and whenever the feedback pushes it out the
    /// rollout clamps it, at any step length: the model's first-order decrease is then wrong and whole line
    /// searches are rejected (the crawl of `docs/warmstart.md`); a control a hair inside its bound (as a
    /// step to an upper bound may leave it) is clamped from tiny steps on.
    pub interior_feedback: Option<f64>,
    /// Box variants: clamp the guess's controls into their bounds before the first iteration (the guess
    /// is then infeasible if a control moved). `false` (Crocoddyl): the guess's cost and gaps are those of
    /// its own controls, while every trial clamps, so a guess outside the bounds is a reference no trial
    /// can reach and line searches are rejected until the regularisation is large.
    pub project_guess: bool,
    /// Box variants: solve the box QP also while the iterate is infeasible (`false`, Crocoddyl: the
    /// unconstrained gains until a full step makes it feasible; the rollout clamps either way).
    pub box_qp_when_infeasible: bool,
    /// Which of the dynamics' second-order terms the backward pass adds to the Q function (`Qxx +=
    /// lambda . f_xx`, likewise `Qxu`, `Quu`, with `lambda` the next knot's value gradient: DDP proper
    /// instead of Gauss-Newton). Where the terms make the backward pass fail (`Quu` not positive
    /// definite), it is redone without them at the same regularisation before the regularisation grows.
    /// [`SecondOrderTerms::Off`] (Crocoddyl): Gauss-Newton.
    pub second_order: SecondOrderTerms,
}

/// The dynamics' second-order terms in the backward pass ([`SolverParams::second_order`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SecondOrderTerms {
    /// None: Gauss-Newton (Crocoddyl).
    #[default]
    Off,
    /// The dynamics' own contracted Hessian where they provide one
    /// ([`ocp_core::Dynamics::contracted_hessian`]: exact, a few flops), none elsewhere.
    WhereProvided,
    /// As `WhereProvided`, and by central differences of the Jacobians where the dynamics provide none
    /// (`2 (nx + nu)` Jacobian evaluations per knot and backward pass).
    Everywhere,
}

impl SolverParams {
    /// The project's default for `variant`, `max_iter = 1000`: Crocoddyl 3.2.1's parameters
    /// ([`SolverParams::crocoddyl`]) and, for the box variants, the remedies of the crawl near active
    /// control bounds that the warm-start benchmark measured (`docs/warmstart.md`, "Stop when done"):
    /// feedback only for controls away from their bounds (`interior_feedback`, 1e-3), the guess's controls
    /// clamped into the bounds (`project_guess`), the box QP also while infeasible
    /// (`box_qp_when_infeasible`), more regularisation after every partial step (`th_stepinc = 0.5`) and
    /// the dynamics' second-order terms where the dynamics provide them exactly
    /// ([`SecondOrderTerms::WhereProvided`]: the quadrotor; near the optimum Gauss-Newton's model of its
    /// rotations accepts only partial steps). Without bounds (DDP, FDDP) it is Crocoddyl's.
    pub fn new(variant: DdpVariant) -> Self {
        let croc = Self::crocoddyl(variant);
        if !variant.is_box() {
            return croc;
        }
        Self {
            th_stepinc: 0.5,
            interior_feedback: Some(1e-3),
            project_guess: true,
            box_qp_when_infeasible: true,
            second_order: SecondOrderTerms::WhereProvided,
            ..croc
        }
    }

    /// Crocoddyl 3.2.1's `SolverDDP`/`SolverFDDP`/`SolverBoxDDP`/`SolverBoxFDDP` exactly (what the oracle
    /// tests check), with `max_iter = 1000`.
    pub fn crocoddyl(variant: DdpVariant) -> Self {
        Self {
            variant,
            max_iter: 1000,
            th_stop: if variant.is_box() { 5e-5 } else { 1e-9 },
            th_acceptstep: 0.1,
            th_acceptnegstep: 2.0,
            th_grad: 1e-12,
            th_stepdec: 0.5,
            th_stepinc: 0.01,
            reg_incfactor: 10.0,
            reg_decfactor: 10.0,
            reg_min: 1e-9,
            reg_max: 1e9,
            init_reg: None,
            alphas: halvings(10),
            box_qp: BoxQpParams::default(),
            stationarity: None,
            consistent_clamping: false,
            interior_feedback: None,
            project_guess: false,
            box_qp_when_infeasible: false,
            second_order: SecondOrderTerms::Off,
        }
    }

    /// Checks every parameter once.
    ///
    /// # Errors
    /// [`BoxFddpError::InvalidParameter`] naming the first bad parameter.
    pub fn check(&self) -> Result<ValidParams, BoxFddpError> {
        fn bad(name: &'static str, value: f64, why: &'static str) -> BoxFddpError {
            BoxFddpError::InvalidParameter { name, value, why }
        }
        let positive = |name, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(bad(name, v, "must be positive and finite"))
            }
        };
        positive("th_stop", self.th_stop)?;
        positive("th_acceptstep", self.th_acceptstep)?;
        positive("th_acceptnegstep", self.th_acceptnegstep)?;
        positive("th_grad", self.th_grad)?;
        positive("th_stepdec", self.th_stepdec)?;
        positive("th_stepinc", self.th_stepinc)?;
        positive("reg_min", self.reg_min)?;
        positive("reg_max", self.reg_max)?;
        positive("box_qp.th_acceptstep", self.box_qp.th_acceptstep)?;
        positive("box_qp.th_grad", self.box_qp.th_grad)?;
        if !(self.reg_incfactor > 1.0 && self.reg_incfactor.is_finite()) {
            return Err(bad("reg_incfactor", self.reg_incfactor, "must be > 1"));
        }
        if !(self.reg_decfactor > 1.0 && self.reg_decfactor.is_finite()) {
            return Err(bad("reg_decfactor", self.reg_decfactor, "must be > 1"));
        }
        if self.reg_min > self.reg_max {
            return Err(bad("reg_min", self.reg_min, "must not exceed reg_max"));
        }
        if let Some(r) = self.init_reg
            && !(r >= 0.0 && r.is_finite())
        {
            return Err(bad("init_reg", r, "must be non-negative and finite"));
        }
        if !(self.box_qp.reg >= 0.0 && self.box_qp.reg.is_finite()) {
            return Err(bad(
                "box_qp.reg",
                self.box_qp.reg,
                "must be non-negative and finite",
            ));
        }
        if let Some(tol) = self.interior_feedback
            && !(tol >= 0.0 && tol.is_finite())
        {
            return Err(bad(
                "interior_feedback",
                tol,
                "must be non-negative and finite",
            ));
        }
        if let Some(st) = self.stationarity {
            positive("stationarity.gradient_tol", st.gradient_tol)?;
            positive("stationarity.gap_tol", st.gap_tol)?;
        }
        for (name, alphas) in [
            ("alphas", &self.alphas),
            ("box_qp.alphas", &self.box_qp.alphas),
        ] {
            if alphas.is_empty() {
                return Err(bad(name, 0.0, "needs at least one step length"));
            }
            if let Some(&a) = alphas.iter().find(|a| !(**a > 0.0 && **a <= 1.0)) {
                return Err(bad(name, a, "step lengths must lie in (0, 1]"));
            }
        }
        Ok(ValidParams(self.clone()))
    }
}

/// Parameters that passed [`SolverParams::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct ValidParams(SolverParams);

impl ValidParams {
    /// The project's defaults for `variant` ([`SolverParams::new`]), valid by construction (a test checks
    /// each variant's, and Crocoddyl's, against [`SolverParams::check`]).
    pub fn defaults(variant: DdpVariant) -> Self {
        Self(SolverParams::new(variant))
    }

    /// The checked parameters.
    pub fn get(&self) -> &SolverParams {
        &self.0
    }
}

impl std::ops::Deref for ValidParams {
    type Target = SolverParams;
    fn deref(&self) -> &SolverParams {
        &self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_of_every_variant_pass_the_check() {
        for v in [
            DdpVariant::Ddp,
            DdpVariant::Fddp,
            DdpVariant::BoxDdp,
            DdpVariant::BoxFddp,
        ] {
            assert_eq!(SolverParams::new(v).check(), Ok(ValidParams::defaults(v)));
            assert!(SolverParams::crocoddyl(v).check().is_ok());
        }
    }
}
