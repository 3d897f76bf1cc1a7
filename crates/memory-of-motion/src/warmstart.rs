//! Learned warm starts: predict state and control trajectories from a start state with a Mixture-of-Experts
//! trained per topological class, or with the baselines (one MLP, a KNN regressor, the cold start).

use std::path::Path;

use moe::{
    ConcatRegressor, KnnParams, KnnRegressor, Matrix, MixtureOfExperts, MlpParams, MlpRegressor,
    MoeError, Regressor, StoredModel, TrainObserver,
};
use ocp_core::Problem;
use ocp_core::nalgebra::DVector;
use serde::{Deserialize, Serialize};

use crate::{Dataset, MomError, OutcomeGate, Predictor, ProblemFamily};

/// A state expert and a control expert side by side (outputs: states, then controls).
pub type TrajectoryRegressor = ConcatRegressor<MlpRegressor, MlpRegressor>;

/// States (`T + 1`) and controls (`T`) of an initial guess.
pub type Guess = (Vec<DVector<f64>>, Vec<DVector<f64>>);

/// How to produce an initial guess: the paper's four methods, and two ways of using more than the gate's
/// choice.
///
/// Names: `cold`, `mlp`, `knn`, `moe`, `moe-cost-ranked`, `moe-best-of-K` (`K >= 1`), `moe-gated-P`
/// (`1 <= P <= 100`), `moe-fallback`, `moe-routed-M` (`0 <= M <= 100`).
///
/// ```
/// use memory_of_motion::Method;
/// let m: Method = "moe-best-of-3".parse()?;
/// assert_eq!(m, Method::MoeBestOf(3));
/// assert_eq!(m.to_string(), "moe-best-of-3");
/// assert!("moe-best-of-0".parse::<Method>().is_err());
/// assert_eq!("moe-gated-80".parse::<Method>()?, Method::MoeGated(80));
/// assert!("moe-gated-101".parse::<Method>().is_err());
/// assert_eq!("moe-routed-20".parse::<Method>()?, Method::MoeRouted(20));
/// assert!("moe-routed-101".parse::<Method>().is_err());
/// # Ok::<(), memory_of_motion::MomError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(into = "String", try_from = "String")]
pub enum Method {
    /// `x0` at every knot, the family's cold control (hover thrust, zero force) everywhere.
    Cold,
    /// One MLP for the states and one for the controls, trained on all data (modality-agnostic).
    Mlp,
    /// The average of the `k` nearest training solutions (modality-agnostic).
    Knn,
    /// The expert of the gate's most probable class.
    Moe,
    /// Every expert's prediction is evaluated on the problem (one cost evaluation each) and the cheapest
    /// is solved from.
    MoeCostRanked,
    /// The gate's `K` most probable experts are each solved from (in parallel in a deployment) and the
    /// solution of lowest cost is kept.
    MoeBestOf(usize),
    /// The gate's top expert when its probability is at least `P` %; when the gate hesitates (below `P` %),
    /// its top two experts, each solved from (in parallel in a deployment), the solution of lowest cost kept.
    /// `P` is chosen on validation starts ([`crate::gate_threshold_sweep`]).
    MoeGated(u32),
    /// The gate's experts in order of probability, then the MLP's and the KNN's guesses, each solved from in
    /// turn until a solution meets the family's success rule (a check a deployment can make online).
    MoeFallback,
    /// The outcome gate's ([`crate::OutcomeGate`]) first predictor (a class expert, the MLP, the KNN or the
    /// cold start: the one whose guess is estimated most likely to succeed from `x0`) when it is clearly
    /// ahead; when the gate hesitates (other predictors' estimated success within `M` percentage points of
    /// the first's), those as well, in the gate's order and at most [`crate::ROUTED_MAX_TRIES`] in all,
    /// each solved from only if the solves before it failed the family's success rule (in parallel in a
    /// deployment with cores to spare). Needs a model
    /// with an outcome gate ([`WarmStartModel::with_outcome_gate`]); `M` is chosen on validation starts
    /// ([`crate::routed_threshold_sweep`]).
    MoeRouted(u32),
}

impl Method {
    /// The paper's methods, baselines first.
    pub const PAPER: [Method; 4] = [Self::Cold, Self::Mlp, Self::Knn, Self::Moe];

    /// The methods of the warm-start benchmark: the paper's, cost-ranked experts, the best of 3 experts.
    pub const BENCHMARK: [Method; 6] = [
        Self::Cold,
        Self::Mlp,
        Self::Knn,
        Self::Moe,
        Self::MoeCostRanked,
        Self::MoeBestOf(3),
    ];

    /// Whether the method produces its guess without the problem (one guess from `x0` alone).
    pub fn is_direct(self) -> bool {
        matches!(self, Self::Cold | Self::Mlp | Self::Knn | Self::Moe)
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Cold => f.write_str("cold"),
            Self::Mlp => f.write_str("mlp"),
            Self::Knn => f.write_str("knn"),
            Self::Moe => f.write_str("moe"),
            Self::MoeCostRanked => f.write_str("moe-cost-ranked"),
            Self::MoeBestOf(k) => write!(f, "moe-best-of-{k}"),
            Self::MoeGated(p) => write!(f, "moe-gated-{p}"),
            Self::MoeFallback => f.write_str("moe-fallback"),
            Self::MoeRouted(p) => write!(f, "moe-routed-{p}"),
        }
    }
}

impl std::str::FromStr for Method {
    type Err = MomError;

    fn from_str(name: &str) -> Result<Self, MomError> {
        let unknown = || MomError::UnknownMethod {
            name: name.to_owned(),
        };
        Ok(match name {
            "cold" => Self::Cold,
            "mlp" => Self::Mlp,
            "knn" => Self::Knn,
            "moe" => Self::Moe,
            "moe-cost-ranked" => Self::MoeCostRanked,
            "moe-fallback" => Self::MoeFallback,
            _ if name.starts_with("moe-gated-") || name.starts_with("moe-routed-") => {
                let (prefix, make): (&str, fn(u32) -> Self) = if name.starts_with("moe-gated-") {
                    ("moe-gated-", Self::MoeGated)
                } else {
                    ("moe-routed-", Self::MoeRouted)
                };
                let p: u32 = name
                    .strip_prefix(prefix)
                    .and_then(|p| p.parse().ok())
                    .ok_or_else(unknown)?;
                let lowest = u32::from(prefix == "moe-gated-");
                if !(lowest..=100).contains(&p) {
                    return Err(unknown());
                }
                make(p)
            }
            _ => {
                let k: usize = name
                    .strip_prefix("moe-best-of-")
                    .and_then(|k| k.parse().ok())
                    .ok_or_else(unknown)?;
                if k == 0 {
                    return Err(unknown());
                }
                Self::MoeBestOf(k)
            }
        })
    }
}

impl From<Method> for String {
    fn from(m: Method) -> Self {
        m.to_string()
    }
}

impl TryFrom<String> for Method {
    type Error = MomError;
    fn try_from(s: String) -> Result<Self, MomError> {
        s.parse()
    }
}

/// Hyper-parameters of the learned warm starts.
#[derive(Debug, Clone, PartialEq)]
pub struct WarmStartParams {
    /// Each expert (per class, states and controls): the paper's one hidden layer of 50.
    pub expert: MlpParams,
    /// The gate: one hidden layer of 100.
    pub gate: MlpParams,
    /// The single-MLP baseline for states and for controls: two hidden layers of 200.
    pub baseline: MlpParams,
    /// KNN: `k` in 1..=10 chosen on a validation split.
    pub knn: KnnParams,
}

impl Default for WarmStartParams {
    fn default() -> Self {
        Self {
            expert: MlpParams::expert().max_epochs(300).patience(20),
            gate: MlpParams::gating().max_epochs(300).patience(30),
            baseline: MlpParams::baseline().max_epochs(300).patience(20),
            knn: KnnParams::new(),
        }
    }
}

impl WarmStartParams {
    /// The same settings with every seed derived from `seed`.
    pub fn seeded(mut self, seed: u64) -> Self {
        self.expert = self.expert.seed(seed);
        self.gate = self.gate.seed(seed.wrapping_add(1000));
        self.baseline = self.baseline.seed(seed.wrapping_add(2000));
        self.knn = self.knn.seed(seed.wrapping_add(3000));
        self
    }
}

/// Classes with fewer solutions than this train their expert without a validation split (on all their
/// solutions), see [`WarmStartModel::train_with_labels`].
pub const MIN_EXPERT_VALIDATION_SAMPLES: usize = 5;

/// The classes (with their sizes) whose experts [`WarmStartModel::train_with_labels`] trains without a
/// validation split: those of fewer than [`MIN_EXPERT_VALIDATION_SAMPLES`] solutions.
pub fn small_classes(labels: &[usize]) -> Vec<(usize, usize)> {
    let k = labels.iter().max().map_or(0, |m| m.saturating_add(1));
    let mut sizes = vec![0usize; k.min(labels.len())];
    for &l in labels {
        if let Some(s) = sizes.get_mut(l) {
            *s += 1;
        }
    }
    sizes
        .into_iter()
        .enumerate()
        .filter(|&(_, n)| n < MIN_EXPERT_VALIDATION_SAMPLES)
        .collect()
}

/// One start-state entry outside the range of the training starts (see [`WarmStartModel::out_of_range`]).
#[derive(Debug, Clone, PartialEq)]
pub struct OutOfRange {
    /// The dimension.
    pub dim: usize,
    /// The value given.
    pub value: f64,
    /// The smallest training start's value in that dimension.
    pub min: f64,
    /// The largest.
    pub max: f64,
}

/// One candidate of [`WarmStartModel::predict_ranked`].
#[derive(Debug, Clone, PartialEq)]
pub struct RankedGuess {
    /// The class whose expert produced it.
    pub cluster: usize,
    /// The gate's probability of that class.
    pub probability: f64,
    /// Predicted states (`T + 1`, the first replaced by `x0`).
    pub xs: Vec<DVector<f64>>,
    /// Predicted controls (`T`).
    pub us: Vec<DVector<f64>>,
}

/// The trained warm-start predictors of one system.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WarmStartModel {
    /// The problem family the model was trained on (checked when loading).
    pub family: String,
    /// State dimension.
    pub nx: usize,
    /// Control dimension.
    pub nu: usize,
    /// Running knots.
    pub horizon: usize,
    /// The cold start's control.
    pub cold_control: Vec<f64>,
    /// Mixture of experts over the topological classes.
    pub moe: MixtureOfExperts<TrajectoryRegressor>,
    /// Single-MLP baseline.
    pub mlp: TrajectoryRegressor,
    /// KNN baseline.
    pub knn: KnnRegressor,
    /// The outcome gate over all of them, when one was fitted ([`WarmStartModel::with_outcome_gate`]).
    pub outcome_gate: Option<OutcomeGate>,
}

/// The model's layout before the outcome gate (files written before it are still read).
#[derive(Serialize, Deserialize)]
struct WarmStartModelV1 {
    family: String,
    nx: usize,
    nu: usize,
    horizon: usize,
    cold_control: Vec<f64>,
    moe: MixtureOfExperts<TrajectoryRegressor>,
    mlp: TrajectoryRegressor,
    knn: KnnRegressor,
}

impl StoredModel for WarmStartModelV1 {
    fn kind() -> String {
        WarmStartModel::kind()
    }

    /// Checked after conversion, as a [`WarmStartModel`].
    fn validate(&self) -> Result<(), MoeError> {
        Ok(())
    }
}

impl From<WarmStartModelV1> for WarmStartModel {
    fn from(m: WarmStartModelV1) -> Self {
        Self {
            family: m.family,
            nx: m.nx,
            nu: m.nu,
            horizon: m.horizon,
            cold_control: m.cold_control,
            moe: m.moe,
            mlp: m.mlp,
            knn: m.knn,
            outcome_gate: None,
        }
    }
}

impl StoredModel for WarmStartModel {
    fn kind() -> String {
        "warm-start-model".into()
    }

    fn validate(&self) -> Result<(), MoeError> {
        <MixtureOfExperts<TrajectoryRegressor> as StoredModel>::validate(&self.moe)?;
        <TrajectoryRegressor as StoredModel>::validate(&self.mlp)?;
        <KnnRegressor as StoredModel>::validate(&self.knn)?;
        let outputs = self
            .horizon
            .checked_add(1)
            .and_then(|k| k.checked_mul(self.nx))
            .and_then(|s| s.checked_add(self.horizon.checked_mul(self.nu)?))
            .ok_or(MoeError::InvalidParam {
                name: "horizon, nx, nu",
                reason: format!(
                    "horizon {} with nx {} and nu {} overflows",
                    self.horizon, self.nx, self.nu
                ),
            })?;
        if self.nx == 0 || self.nu == 0 || self.horizon == 0 {
            return Err(MoeError::InvalidParam {
                name: "horizon, nx, nu",
                reason: format!(
                    "horizon {}, nx {}, nu {}: none may be 0",
                    self.horizon, self.nx, self.nu
                ),
            });
        }
        for (what, r) in [
            ("mixture outputs", self.moe.n_outputs()),
            ("MLP outputs", self.mlp.n_outputs()),
            ("KNN outputs", self.knn.n_outputs()),
        ] {
            if r != outputs {
                return Err(MoeError::DimensionMismatch {
                    what,
                    expected: outputs,
                    got: r,
                });
            }
        }
        if self.cold_control.len() != self.nu {
            return Err(MoeError::DimensionMismatch {
                what: "cold control",
                expected: self.nu,
                got: self.cold_control.len(),
            });
        }
        if let Some(g) = &self.outcome_gate {
            g.validate(self.nx, self.moe.n_clusters())?;
        }
        Ok(())
    }
}

impl WarmStartModel {
    /// Trains every predictor on a clustered dataset (its [`Dataset::clustering`] labels) of `family`, whose
    /// cold control the cold method uses.
    ///
    /// # Errors
    /// [`MomError::NotClustered`] for a dataset without labels; [`MomError::FamilyMismatch`] for a dataset
    /// of another family; the errors of [`WarmStartModel::train_with_labels`].
    pub fn train(
        ds: &Dataset,
        family: &dyn ProblemFamily,
        params: &WarmStartParams,
        observer: &mut dyn TrainObserver,
    ) -> Result<Self, MomError> {
        if ds.family != family.name() {
            return Err(MomError::FamilyMismatch {
                expected: family.name().to_owned(),
                got: ds.family.clone(),
            });
        }
        let labels = ds.labels().ok_or(MomError::NotClustered)?;
        Self::train_with_labels(
            ds,
            labels,
            family.cold_control().as_slice(),
            params,
            observer,
        )
    }

    /// Trains every predictor on a dataset and class labels (one per solution).
    ///
    /// Small classes: the expert of a class of fewer than [`MIN_EXPERT_VALIDATION_SAMPLES`] solutions is
    /// trained on all of them without a validation split (for its full epoch budget, early-stopped on the
    /// training loss), so a clustering with one-member classes trains; the gate still learns every class.
    /// [`small_classes`] lists them.
    ///
    /// # Errors
    /// The errors of [`Dataset::check`] (non-finite values, start indices out of range);
    /// [`MomError::TooFewSolutions`] for fewer than 2 solutions; [`MomError::LabelCount`],
    /// [`MomError::BadLabels`], [`MomError::ShapeMismatch`] for a cold control of the wrong size;
    /// [`MomError::Model`] for training failures.
    pub fn train_with_labels(
        ds: &Dataset,
        labels: &[usize],
        cold_control: &[f64],
        params: &WarmStartParams,
        observer: &mut dyn TrainObserver,
    ) -> Result<Self, MomError> {
        ds.check()?;
        if ds.len() < 2 {
            return Err(MomError::TooFewSolutions {
                what: "training",
                needed: 2,
                got: ds.len(),
            });
        }
        crate::check_labels(labels, ds.len())?;
        if cold_control.len() != ds.nu {
            return Err(MomError::ShapeMismatch {
                what: "cold control",
                expected: ds.nu,
                got: cold_control.len(),
            });
        }
        let n = ds.len();
        let (ns, nc) = (ds.knots() * ds.nx, ds.horizon * ds.nu);
        let x = Matrix::new(n, ds.nx, ds.x0s.clone())?;
        let mut y = Vec::with_capacity(n * (ns + nc));
        for i in 0..n {
            y.extend_from_slice(ds.states_of(i));
            y.extend_from_slice(ds.controls_of(i));
        }
        let y = Matrix::new(n, ns + nc, y)?;
        let fit_pair = |p: &MlpParams,
                        seed: u64,
                        xc: &Matrix,
                        yc: &Matrix,
                        name: &str,
                        obs: &mut dyn TrainObserver| {
            let states = p.clone().seed(seed).check()?.fit_observed(
                xc,
                &yc.select_columns(0..ns)?,
                &format!("{name} states"),
                obs,
            )?;
            let controls = p.clone().seed(seed.wrapping_add(1)).check()?.fit_observed(
                xc,
                &yc.select_columns(ns..ns + nc)?,
                &format!("{name} controls"),
                obs,
            )?;
            ConcatRegressor::new(states, controls)
        };
        let expert_seed = params.expert.clone().check()?.seed();
        let gate = params.gate.check()?;
        let no_split = params.expert.clone().validation_fraction(0.0);
        let moe = MixtureOfExperts::fit_with(&x, &y, labels, &gate, observer, |c, xc, yc, obs| {
            // The small-class rule: see `MIN_EXPERT_VALIDATION_SAMPLES`.
            let p = if xc.rows() < MIN_EXPERT_VALIDATION_SAMPLES {
                &no_split
            } else {
                &params.expert
            };
            fit_pair(
                p,
                expert_seed.wrapping_add(2 * c as u64 + 10),
                xc,
                yc,
                &format!("expert {c}"),
                obs,
            )
        })?;
        let baseline_seed = params.baseline.clone().check()?.seed();
        let mlp = fit_pair(
            &params.baseline,
            baseline_seed,
            &x,
            &y,
            "baseline",
            observer,
        )?;
        let knn = params.knn.check()?.fit(&x, &y)?;
        Ok(Self {
            family: ds.family.clone(),
            nx: ds.nx,
            nu: ds.nu,
            horizon: ds.horizon,
            cold_control: cold_control.to_vec(),
            moe,
            mlp,
            knn,
            outcome_gate: None,
        })
    }

    /// The model with `gate` as its outcome gate (fitted on this model by [`OutcomeGate::fit`]), which
    /// [`Method::MoeRouted`] needs; saved with the model.
    ///
    /// # Errors
    /// [`MomError::Model`] for a gate of another model (other experts or start dimension).
    pub fn with_outcome_gate(mut self, gate: OutcomeGate) -> Result<Self, MomError> {
        gate.validate(self.nx, self.moe.n_clusters())?;
        self.outcome_gate = Some(gate);
        Ok(self)
    }

    /// The guess of one predictor from `x0` (an expert by class, the MLP, the KNN, the cold start).
    ///
    /// # Errors
    /// As [`WarmStartModel::predict`]; [`MomError::Model`] for an expert the model does not have.
    pub fn predictor_guess(&self, predictor: Predictor, x0: &[f64]) -> Result<Guess, MomError> {
        match predictor {
            Predictor::Expert(c) => {
                self.check_x0(x0)?;
                let expert = self.moe.experts().get(c).ok_or(MoeError::InvalidParam {
                    name: "expert",
                    reason: format!("class {c} of a mixture of {}", self.moe.n_clusters()),
                })?;
                Ok(self.unflatten(x0, &expert.predict(x0)?))
            }
            Predictor::Mlp => self.predict(Method::Mlp, x0),
            Predictor::Knn => self.predict(Method::Knn, x0),
            Predictor::Cold => self.predict(Method::Cold, x0),
        }
    }

    fn check_x0(&self, x0: &[f64]) -> Result<(), MomError> {
        if x0.len() != self.nx {
            return Err(MomError::StartDimension {
                family: self.family.clone(),
                expected: self.nx,
                got: x0.len(),
            });
        }
        ocp_core::check_finite("x0", x0)?;
        Ok(())
    }

    fn unflatten(&self, x0: &[f64], out: &[f64]) -> Guess {
        let ns = (self.horizon + 1) * self.nx;
        let mut xs: Vec<DVector<f64>> = out[..ns]
            .chunks(self.nx)
            .map(DVector::from_row_slice)
            .collect();
        xs[0] = DVector::from_row_slice(x0);
        let us = out[ns..]
            .chunks(self.nu)
            .map(DVector::from_row_slice)
            .collect();
        (xs, us)
    }

    /// The initial guess of `method` from `x0`: states (`T + 1`, the first equal to `x0`) and controls.
    ///
    /// # Errors
    /// [`MomError::StartDimension`] or [`MomError::Ocp`] for an `x0` of the wrong dimension or with non-finite
    /// entries; [`MomError::NeedsProblem`] for the methods that need the problem ([`Method::is_direct`]).
    pub fn predict(&self, method: Method, x0: &[f64]) -> Result<Guess, MomError> {
        self.check_x0(x0)?;
        let out = match method {
            Method::Cold => {
                let xs = vec![DVector::from_row_slice(x0); self.horizon + 1];
                let us = vec![DVector::from_row_slice(&self.cold_control); self.horizon];
                return Ok((xs, us));
            }
            Method::Mlp => self.mlp.predict(x0),
            Method::Knn => self.knn.predict(x0),
            Method::Moe => self.moe.predict(x0),
            Method::MoeCostRanked
            | Method::MoeBestOf(_)
            | Method::MoeGated(_)
            | Method::MoeFallback
            | Method::MoeRouted(_) => {
                return Err(MomError::NeedsProblem { method });
            }
        }?;
        Ok(self.unflatten(x0, &out))
    }

    /// The `top` most probable classes' guesses, by decreasing gate probability (the "try the best few
    /// experts" mode).
    ///
    /// # Errors
    /// As [`WarmStartModel::predict`].
    pub fn predict_ranked(&self, x0: &[f64], top: usize) -> Result<Vec<RankedGuess>, MomError> {
        self.check_x0(x0)?;
        let ranked = self.moe.predict_ranked(x0, top)?;
        Ok(ranked
            .into_iter()
            .map(|r| {
                let (xs, us) = self.unflatten(x0, &r.output);
                RankedGuess {
                    cluster: r.cluster,
                    probability: r.probability,
                    xs,
                    us,
                }
            })
            .collect())
    }

    /// The entries of `x0` outside the range of the training starts (per dimension, widened by a tenth of
    /// the range on each side): predictions there are extrapolations. Empty when `x0` is inside.
    pub fn out_of_range(&self, x0: &[f64]) -> Vec<OutOfRange> {
        self.knn
            .input_range()
            .into_iter()
            .zip(x0)
            .enumerate()
            .filter_map(|(dim, ((min, max), &value))| {
                let margin = 0.1 * (max - min);
                (!(value >= min - margin && value <= max + margin)).then_some(OutOfRange {
                    dim,
                    value,
                    min,
                    max,
                })
            })
            .collect()
    }

    /// Clamps the controls of `guess` into the bounds of `problem` (its running knots' control boxes);
    /// returns how many entries were changed. A non-finite prediction becomes the nearest bound (NaN: the
    /// lower one).
    pub fn clamp_to_bounds(guess: &mut Guess, problem: &Problem) -> usize {
        let mut changed = 0;
        for (u, m) in guess.1.iter_mut().zip(problem.running()) {
            let Some(b) = m.bounds.as_ref() else {
                continue;
            };
            for ((v, &lo), &hi) in u.iter_mut().zip(b.lower().iter()).zip(b.upper().iter()) {
                let c = if v.is_nan() { lo } else { v.max(lo).min(hi) };
                if c.to_bits() != v.to_bits() && c.is_finite() {
                    *v = c;
                    changed += 1;
                }
            }
        }
        changed
    }

    /// Number of trainable parameters of the mixture (gate + experts) and of the MLP baseline.
    pub fn parameter_counts(&self) -> (usize, usize) {
        (self.moe.n_params(), self.mlp.n_params())
    }

    /// Writes the model file (versioned header, atomic).
    ///
    /// # Errors
    /// [`MomError::Model`] wrapping the model-file error.
    pub fn save(&self, path: &Path) -> Result<(), MomError> {
        Ok(moe::write_model(
            path,
            self,
            &self.family,
            moe::Encoding::Bincode,
        )?)
    }

    /// Reads a model file, refusing a model of another system (when `system` is given), another format or
    /// version, or a corrupt file.
    ///
    /// # Errors
    /// [`MomError::Model`] wrapping the model-file error.
    pub fn load(path: &Path, family: Option<&str>) -> Result<Self, MomError> {
        let bytes = std::fs::read(path).map_err(|source| MomError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::decode(path, &bytes, family)
    }

    /// Decodes the bytes of a model file (`path` names it in messages), as [`WarmStartModel::load`]; the
    /// header's system must be the family the payload was trained on.
    ///
    /// # Errors
    /// [`MomError::Model`] wrapping the model-file error; [`MomError::BadFile`] for a header whose system
    /// is not the payload's family.
    pub fn decode(path: &Path, bytes: &[u8], family: Option<&str>) -> Result<Self, MomError> {
        let (header, model) = match moe::model_file::decode_model::<Self>(path, bytes, family) {
            Ok(decoded) => decoded,
            // A file of the layout before the outcome gate: read as that, without one.
            Err(e @ MoeError::Corrupt { .. }) => {
                match moe::model_file::decode_model::<WarmStartModelV1>(path, bytes, family) {
                    Ok((header, v1)) => {
                        let model = Self::from(v1);
                        <Self as StoredModel>::validate(&model).map_err(|e| MoeError::Corrupt {
                            path: path.to_path_buf(),
                            reason: format!("inconsistent model: {e}"),
                        })?;
                        (header, model)
                    }
                    Err(_) => return Err(e.into()),
                }
            }
            Err(e) => return Err(e.into()),
        };
        if header.system != model.family {
            return Err(MomError::BadFile {
                path: path.to_path_buf(),
                message: format!(
                    "the header says the model is of `{}` but it was trained on `{}`",
                    header.system, model.family
                ),
            });
        }
        Ok(model)
    }
}
