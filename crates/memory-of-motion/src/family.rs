//! Problem families: everything the pipeline needs to know about one parameterised optimal control problem.
//!
//! A [`ProblemFamily`] builds the OCP for a start state, gives its cold guess, samples start states and plans
//! initial guesses for dataset generation, says which features its trajectories are clustered on and with
//! which default options, and judges solutions (the dataset's acceptance rule, and the evaluation's success
//! rule). The paper's systems are implementations in [`crate::families`]; a user's robot is one more
//! implementation, usable with every pipeline call ([`crate::generate`], [`crate::cluster_family`],
//! [`crate::evaluate`]) and, once registered, by name ([`crate::Registry`]).
//!
//! A [`Family`] is a shared handle on a family: it prints as the family's name and parses from one
//! (`"paper-cartpole".parse::<Family>()`, looked up in the built-in registry).

use std::fmt;
use std::sync::Arc;

use homology_cluster::ClusterOptions;
use ocp_core::nalgebra::DVector;
use ocp_core::{InitialGuess, Problem, Solution};
use rand_chacha::ChaCha8Rng;

use crate::MomError;

/// Trajectories in the space a family clusters them in: `n x knots x n_dims`, C order.
#[derive(Debug, Clone, PartialEq)]
pub struct Features {
    /// The values, `data[(i * knots + k) * n_dims + d]`.
    pub data: Vec<f64>,
    /// Dimensions per knot.
    pub n_dims: usize,
    /// A phrase naming the space (e.g. "paper-cartpole states in SO(2) form [x, cos th, sin th, xd, thd]").
    pub description: String,
}

/// One parameterised optimal control problem family.
///
/// Required: the name, the dimensions, the OCP for a start, the cold control, the start sampler and the
/// acceptance rule. Everything else has a default: the cold guess (the start state at every knot and the
/// cold control everywhere), the initial guess of a generation attempt (the cold guess), the evaluation's
/// success rule (the acceptance rule), the clustering features (the states as they are) and options (the
/// paper's defaults).
///
/// ```
/// use memory_of_motion::{Family, ProblemFamily};
/// let family: Family = "paper-cartpole".parse()?;
/// assert_eq!(family.to_string(), "paper-cartpole");
/// let problem = family.problem(&[0.0; 4])?;
/// let guess = family.cold_guess(&problem)?;
/// assert_eq!((guess.xs.len(), guess.us.len()), (50, 49));
/// # Ok::<(), memory_of_motion::MomError>(())
/// ```
pub trait ProblemFamily: Send + Sync + fmt::Debug {
    /// The registry name (`"paper-cartpole"`, `"quadrotor-maze"`, ...), recorded in datasets and models.
    fn name(&self) -> &str;

    /// A sentence describing the settings.
    fn description(&self) -> String;

    /// The settings as JSON, recorded in datasets so that the registry can rebuild this exact family
    /// ([`crate::FamilyEntry::build`]). Default: `null` (a family without settings).
    ///
    /// # Errors
    /// When the settings cannot be encoded.
    fn settings(&self) -> Result<String, MomError> {
        Ok("null".into())
    }

    /// State dimension.
    fn nx(&self) -> usize;

    /// Control dimension.
    fn nu(&self) -> usize;

    /// The problem from start state `x0`.
    ///
    /// # Errors
    /// When `x0` is unusable (wrong dimension, non-finite, inside an obstacle, ...).
    fn problem(&self, x0: &[f64]) -> Result<Problem, MomError>;

    /// The control of the cold start (zero force, hover thrust, ...).
    fn cold_control(&self) -> DVector<f64>;

    /// The cold start: `x0` at every knot, [`ProblemFamily::cold_control`] everywhere.
    ///
    /// # Errors
    /// When the guess does not fit the problem.
    fn cold_guess(&self, problem: &Problem) -> Result<InitialGuess, MomError> {
        Ok(InitialGuess::cold(problem, &self.cold_control())?)
    }

    /// Draws a start state.
    fn sample_start(&self, rng: &mut ChaCha8Rng) -> Vec<f64>;

    /// The initial guess of one generation attempt; `None` records a rejection (e.g. a planner that found no
    /// path). Default: the cold guess.
    ///
    /// # Errors
    /// When the guess cannot be built.
    fn initial_guess(
        &self,
        problem: &Problem,
        rng: &mut ChaCha8Rng,
    ) -> Result<Option<InitialGuess>, MomError> {
        let _ = rng;
        self.cold_guess(problem).map(Some)
    }

    /// The solver settings the family's formulation prescribes, if any (default: none). Generation then
    /// solves with them instead of Crocoddyl 3.2.1's, and `cargo xtask warmstart` evaluates with them
    /// instead of the project's default; the authors' quadrotor maze gives EXOTica's BoxFDDP settings.
    fn solver_params(&self) -> Option<boxfddp::SolverParams> {
        None
    }

    /// The family's generation defaults: solutions per start and attempts per start (default: 1 solution
    /// within 100 attempts; the other fields of [`crate::GenerationParams::default`]).
    fn generation_params(&self) -> crate::GenerationParams {
        crate::GenerationParams::default()
    }

    /// Whether a solution is kept in a dataset; the evaluation's strict success rule.
    fn accept(&self, problem: &Problem, solution: &Solution) -> bool;

    /// The evaluation's success rule (default: [`ProblemFamily::accept`]); the quadrotor maze, as the
    /// authors, counts a final cost below 100.
    fn success(&self, problem: &Problem, solution: &Solution) -> bool {
        self.accept(problem, solution)
    }

    /// Whether any knot of a solution collides with an obstacle (`None`: a family without obstacles);
    /// the evaluation records it to tell why a solve failed.
    fn in_collision(&self, solution: &Solution) -> Option<bool> {
        let _ = solution;
        None
    }

    /// The success rules in words: `(success, strict)`.
    fn success_rules(&self) -> (String, String) {
        let accept = "the dataset's acceptance rule".to_string();
        (accept.clone(), accept)
    }

    /// The trajectories of `states` (`n x knots x nx`, C order) in the space they are clustered in.
    /// Default: the states as they are.
    ///
    /// # Errors
    /// When `states` does not hold whole trajectories of this family.
    fn features(&self, states: &[f64], knots: usize) -> Result<Features, MomError> {
        let _ = knots;
        Ok(Features {
            data: states.to_vec(),
            n_dims: self.nx(),
            description: format!("{} states", self.name()),
        })
    }

    /// The clustering options for `n_trajectories` trajectories of this family (default: the paper's).
    fn cluster_options(&self, n_trajectories: usize) -> ClusterOptions {
        let _ = n_trajectories;
        ClusterOptions::default()
    }
}

/// A shared handle on a problem family; prints as its name, parses from a name of the built-in registry.
#[derive(Debug, Clone)]
pub struct Family(Arc<dyn ProblemFamily>);

impl Family {
    /// Wraps a family.
    pub fn new(family: impl ProblemFamily + 'static) -> Self {
        Self(Arc::new(family))
    }

    /// Wraps a shared family.
    pub fn from_arc(family: Arc<dyn ProblemFamily>) -> Self {
        Self(family)
    }

    /// The family.
    pub fn as_dyn(&self) -> &dyn ProblemFamily {
        &*self.0
    }
}

impl std::ops::Deref for Family {
    type Target = dyn ProblemFamily;
    fn deref(&self) -> &Self::Target {
        &*self.0
    }
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0.name())
    }
}

impl std::str::FromStr for Family {
    type Err = MomError;

    /// Looks `name` up in [`crate::Registry::builtin`] (with the family's default settings).
    fn from_str(name: &str) -> Result<Self, MomError> {
        crate::Registry::builtin().get(name)
    }
}
