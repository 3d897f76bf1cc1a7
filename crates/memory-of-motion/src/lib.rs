//! # memory-of-motion: the pipeline and the `mom` command line
//!
//! Scope: everything that ties the crates together for the paper's experiments — named problems
//! ([`ProblemKind`]), single solves from command-line inputs ([`solve`]), and (as their issues land) dataset
//! generation, clustering, training and warm-start queries. The `mom` binary is a thin layer over this
//! library.
//!
//! ```
//! use memory_of_motion::{ProblemKind, SolveRequest, solve};
//! use boxfddp::Variant;
//!
//! let req = SolveRequest {
//!     problem: ProblemKind::PaperCartpole,
//!     x0: vec![-0.5453279550656607, -1.1513413075988739, 1.1894618293309365, 0.5537203787921494],
//!     init: None,
//!     variant: Variant::BoxFddp,
//!     max_iter: 1000,
//!     bounds: None,
//! };
//! let report = solve(&req, &mut ocp_core::NoObserver)?;
//! assert!(report.converged);
//! assert_eq!(report.iterations, 10);
//! assert_eq!((report.xs.len(), report.us.len()), (50, 49));
//! # Ok::<(), memory_of_motion::MomError>(())
//! ```

pub mod cluster_input;
mod dataset;
pub mod dataset_file;
mod error;
mod generate;
mod problems;
pub mod rrt_connect;
pub mod scenarios;
mod solve;
mod warmstart;

pub use dataset::{Dataset, npy_bytes};
pub use error::MomError;
pub use generate::{GenerationParams, NoProgress, Progress, Scenario, generate};
pub use problems::{ProblemKind, with_bounds};
pub use solve::{GuessFile, SolveReport, SolveRequest, prepare, solve};
pub use warmstart::{
    Guess, Method, RankedGuess, TrajectoryRegressor, WarmStartModel, WarmStartParams,
};
