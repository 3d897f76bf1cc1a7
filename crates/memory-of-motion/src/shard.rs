//! Dataset generation in shards (a batch scheduler's job array, one shard per task), checkpointed and
//! resumable, and the merge of the shards into the dataset that one process would have written, byte for
//! byte.
//!
//! **Which starts a shard holds.** All `n_starts` start states are drawn in order from the seed's main
//! stream (cheap), exactly as [`crate::generate`] draws them; shard `I` of `N` keeps the contiguous block of
//! global indices `floor(I n / N) .. floor((I + 1) n / N)` ([`ShardSpec::range`]). Every start's solver
//! attempts use ChaCha8 stream `1 + global index` of the seed, never anything that depends on the shard
//! layout, so a start's outcome is the same in every layout. [`crate::generate`] is one shard of one
//! ([`ShardSpec::whole`]) merged: `merge(shards)` equals `generate` by construction.
//!
//! **Files.** A shard file ([`save_shard`], [`load_shard`]) and a checkpoint (written by
//! [`generate_shard_resumable`]) use the dataset file's container (magic bytes, format version, length,
//! checksum, bincode payload; written atomically, a temporary file renamed into place): magic `MOMSHRD\0`
//! and `MOMCKPT\0`, version [`SHARD_FORMAT_VERSION`]. Both hold a [`Shard`]: the run's family, settings,
//! generation parameters and shard, and the outcome of every finished start, floats stored exactly (their
//! bits), so a merged or resumed run's bytes equal an uninterrupted run's.
//!
//! **Merge checks** ([`merge`], [`merge_files`]): the shards have the same family, settings, description,
//! parameters ([`RunParams`]: the thread count is not part of a run) and shard count, none is missing,
//! none is given twice, every one is complete and consistent; a refusal names the offending file and the
//! reason.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::dataset_file::{self, FileKind, MAX_DIM, MAX_HORIZON};
use crate::generate::solve_start;
use crate::{Dataset, GenerationParams, MomError, ProblemFamily, Progress};

/// Magic bytes of a shard file.
pub(crate) const SHARD_MAGIC: &[u8; 8] = b"MOMSHRD\0";
/// Magic bytes of a checkpoint file.
pub(crate) const CHECKPOINT_MAGIC: &[u8; 8] = b"MOMCKPT\0";
/// The format version of shard and checkpoint files this build writes and reads.
pub const SHARD_FORMAT_VERSION: u32 = 1;

const SHARD_KIND: FileKind = FileKind {
    magic: SHARD_MAGIC,
    what: "shard",
    version: SHARD_FORMAT_VERSION,
    oldest: SHARD_FORMAT_VERSION,
};

const CHECKPOINT_KIND: FileKind = FileKind {
    magic: CHECKPOINT_MAGIC,
    what: "checkpoint",
    version: SHARD_FORMAT_VERSION,
    oldest: SHARD_FORMAT_VERSION,
};

/// Shard `index` of `count`: which part of a generation run's starts one process solves.
///
/// ```
/// use memory_of_motion::ShardSpec;
/// let s: ShardSpec = "2/4".parse()?;
/// assert_eq!((s.index(), s.count()), (2, 4));
/// assert_eq!(s.range(10), 5..7); // 0..2, 2..5, 5..7, 7..10
/// assert_eq!(s.to_string(), "2/4");
/// assert!("4/4".parse::<ShardSpec>().is_err());
/// # Ok::<(), memory_of_motion::MomError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct ShardSpec {
    index: usize,
    count: usize,
}

/// The most shards a run may have.
pub const MAX_SHARDS: usize = 1 << 24;

impl ShardSpec {
    /// Shard `index` of `count`.
    ///
    /// # Errors
    /// [`MomError::BadShardSpec`] unless `1 <= count <= MAX_SHARDS` and `index < count`.
    pub fn new(index: usize, count: usize) -> Result<Self, MomError> {
        let bad = |reason: String| MomError::BadShardSpec {
            given: format!("{index}/{count}"),
            reason,
        };
        if count == 0 {
            return Err(bad("the shard count must be at least 1".into()));
        }
        if count > MAX_SHARDS {
            return Err(bad(format!(
                "the shard count is more than the maximum of {MAX_SHARDS}"
            )));
        }
        if index >= count {
            return Err(bad(format!(
                "the shard index must be below the count (0 to {})",
                count - 1
            )));
        }
        Ok(Self { index, count })
    }

    /// The whole run as one shard (`0/1`).
    pub fn whole() -> Self {
        Self { index: 0, count: 1 }
    }

    /// The shard's index, `0..count`.
    pub fn index(&self) -> usize {
        self.index
    }

    /// The number of shards.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The global start indices of this shard in a run of `n_starts`: the contiguous block
    /// `floor(index n / count) .. floor((index + 1) n / count)` (shard sizes differ by at most one; a shard
    /// is empty when there are fewer starts than shards).
    pub fn range(&self, n_starts: usize) -> Range<usize> {
        let at = |i: usize| ((i as u128 * n_starts as u128) / self.count as u128) as usize;
        at(self.index)..at(self.index + 1)
    }

    /// The shard of a SLURM job array task, from `SLURM_ARRAY_TASK_ID` and `SLURM_ARRAY_TASK_COUNT`;
    /// `None` when neither is set. See [`ShardSpec::from_slurm_vars`].
    ///
    /// # Errors
    /// Those of [`ShardSpec::from_slurm_vars`].
    pub fn from_slurm_env() -> Result<Option<Self>, MomError> {
        Self::from_slurm_vars(|name| std::env::var(name).ok())
    }

    /// The shard of a SLURM job array task from the variables `var` gives: the task id is the shard index
    /// and the task count the shard count; `None` when neither `SLURM_ARRAY_TASK_ID` nor
    /// `SLURM_ARRAY_TASK_COUNT` is set.
    ///
    /// The array must be exactly `0-(N-1)` (`sbatch --array=0-7`, with any `%` limit): an array whose
    /// `SLURM_ARRAY_TASK_MIN` is not 0 or whose `SLURM_ARRAY_TASK_MAX` is not `COUNT - 1` (a step, a list,
    /// a resubmission of some tasks only) is refused, because its task count is not the run's shard count;
    /// give the shard explicitly then (`--shard $SLURM_ARRAY_TASK_ID/N`).
    ///
    /// ```
    /// use memory_of_motion::ShardSpec;
    /// let env = |vars: &'static [(&'static str, &'static str)]| {
    ///     move |n: &str| vars.iter().find(|(k, _)| *k == n).map(|(_, v)| v.to_string())
    /// };
    /// let s = ShardSpec::from_slurm_vars(env(&[
    ///     ("SLURM_ARRAY_TASK_ID", "3"), ("SLURM_ARRAY_TASK_COUNT", "8"),
    ///     ("SLURM_ARRAY_TASK_MIN", "0"), ("SLURM_ARRAY_TASK_MAX", "7"),
    /// ]))?;
    /// assert_eq!(s, Some(ShardSpec::new(3, 8)?));
    /// assert_eq!(ShardSpec::from_slurm_vars(env(&[]))?, None);
    /// // A resubmission of task 3 alone: its count (1) is not the run's.
    /// assert!(ShardSpec::from_slurm_vars(env(&[
    ///     ("SLURM_ARRAY_TASK_ID", "3"), ("SLURM_ARRAY_TASK_COUNT", "1"),
    ///     ("SLURM_ARRAY_TASK_MIN", "3"), ("SLURM_ARRAY_TASK_MAX", "3"),
    /// ])).is_err());
    /// # Ok::<(), memory_of_motion::MomError>(())
    /// ```
    ///
    /// # Errors
    /// [`MomError::BadEnvironment`] naming the variable: one of the two set without the other, a value
    /// that is not a number, a task id not below the count, or an array that is not `0-(COUNT-1)`.
    pub fn from_slurm_vars(var: impl Fn(&str) -> Option<String>) -> Result<Option<Self>, MomError> {
        const ID: &str = "SLURM_ARRAY_TASK_ID";
        const COUNT: &str = "SLURM_ARRAY_TASK_COUNT";
        const MIN: &str = "SLURM_ARRAY_TASK_MIN";
        const MAX: &str = "SLURM_ARRAY_TASK_MAX";
        let bad = |variable: &'static str, value: &str, reason: String| MomError::BadEnvironment {
            variable,
            value: value.to_owned(),
            reason,
        };
        let get = |name: &'static str| -> Result<Option<(String, usize)>, MomError> {
            match var(name) {
                None => Ok(None),
                Some(v) => v
                    .trim()
                    .parse::<usize>()
                    .map(|n| Some((v.clone(), n)))
                    .map_err(|_| bad(name, &v, "not a non-negative integer".into())),
            }
        };
        let (id, count) = match (get(ID)?, get(COUNT)?) {
            (None, None) => return Ok(None),
            (Some((v, _)), None) => {
                return Err(bad(ID, &v, format!("set without {COUNT}")));
            }
            (None, Some((v, _))) => {
                return Err(bad(COUNT, &v, format!("set without {ID}")));
            }
            (Some((_, id)), Some((_, count))) => (id, count),
        };
        let explicit =
            "give the shard explicitly (--shard $SLURM_ARRAY_TASK_ID/N, N the run's shard count)";
        if let Some((v, min)) = get(MIN)?
            && min != 0
        {
            return Err(bad(
                MIN,
                &v,
                format!(
                    "the array does not start at 0, so its task ids are not shard indices 0..{count}; \
                         submit --array=0-{} or {explicit}",
                    count.saturating_sub(1)
                ),
            ));
        }
        if let Some((v, max)) = get(MAX)?
            && (count == 0 || max != count - 1)
        {
            return Err(bad(
                MAX,
                &v,
                format!(
                    "the array is not 0-{} ({count} tasks), so its task count is not the shard \
                         count; {explicit}",
                    count.saturating_sub(1)
                ),
            ));
        }
        Self::new(id, count)
            .map(Some)
            .map_err(|e| bad(ID, &id.to_string(), format!("with {COUNT}={count}: {e}")))
    }
}

impl std::fmt::Display for ShardSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for ShardSpec {
    type Err = MomError;

    /// Parses `I/N`.
    fn from_str(s: &str) -> Result<Self, MomError> {
        let bad = |reason: &str| MomError::BadShardSpec {
            given: s.to_owned(),
            reason: reason.to_owned(),
        };
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| bad("expected I/N, e.g. 2/8"))?;
        let i = i
            .trim()
            .parse::<usize>()
            .map_err(|_| bad("the index I of I/N is not a non-negative integer"))?;
        let n = n
            .trim()
            .parse::<usize>()
            .map_err(|_| bad("the count N of I/N is not a positive integer"))?;
        Self::new(i, n).map_err(|e| match e {
            MomError::BadShardSpec { reason, .. } => MomError::BadShardSpec {
                given: s.to_owned(),
                reason,
            },
            other => other,
        })
    }
}

/// One accepted solution of a start, stored exactly.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolutionRecord {
    /// The state trajectory, `(T + 1) x nx`, row-major.
    pub states: Vec<f64>,
    /// The control trajectory, `T x nu`, row-major.
    pub controls: Vec<f64>,
    /// The final cost.
    pub cost: f64,
    /// Solver iterations.
    pub iterations: u32,
}

/// What became of one start: its state, the attempts made and the accepted solutions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartOutcome {
    /// The global start index.
    pub index: usize,
    /// The start state.
    pub x0: Vec<f64>,
    /// Solves attempted.
    pub attempts: usize,
    /// Accepted solutions, in the order found.
    pub solutions: Vec<SolutionRecord>,
}

/// The parameters of a generation run that decide its outcome: [`GenerationParams`] without the thread
/// count, which never changes a result, so that the shard (or checkpoint) of one run is the same bytes
/// whatever the thread count of the process that wrote it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunParams {
    /// Start states of the whole run.
    pub n_starts: usize,
    /// Accepted solutions wanted per start.
    pub solutions_per_start: usize,
    /// Attempts per start before giving up on it.
    pub max_attempts_per_start: usize,
    /// Solver iteration limit.
    pub max_iter: usize,
    /// The seed.
    pub seed: u64,
}

impl From<&GenerationParams> for RunParams {
    fn from(p: &GenerationParams) -> Self {
        Self {
            n_starts: p.n_starts,
            solutions_per_start: p.solutions_per_start,
            max_attempts_per_start: p.max_attempts_per_start,
            max_iter: p.max_iter,
            seed: p.seed,
        }
    }
}

/// What a shard (or checkpoint) file records about its run: family, settings, parameters, shard, shapes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardHeader {
    /// The problem family's registry name.
    pub family: String,
    /// The family's settings as JSON.
    pub family_settings: String,
    /// The family's description.
    pub description: String,
    /// The run's parameters (`n_starts` counts the whole run's starts).
    pub params: RunParams,
    /// Which shard.
    pub shard: ShardSpec,
    /// State dimension.
    pub nx: usize,
    /// Control dimension.
    pub nu: usize,
    /// Running knots.
    pub horizon: usize,
}

impl ShardHeader {
    /// How `self` and `other` differ as parts of one run (everything but the shard index), or `None` when
    /// they are parts of the same run.
    pub fn run_difference(&self, other: &ShardHeader) -> Option<String> {
        let (a, b) = (&self.params, &other.params);
        let diffs: [(bool, &str, String, String); 11] = [
            (
                self.family != other.family,
                "family",
                self.family.clone(),
                other.family.clone(),
            ),
            (
                self.family_settings != other.family_settings,
                "family settings",
                self.family_settings.clone(),
                other.family_settings.clone(),
            ),
            (
                a.seed != b.seed,
                "seed",
                a.seed.to_string(),
                b.seed.to_string(),
            ),
            (
                a.n_starts != b.n_starts,
                "starts",
                a.n_starts.to_string(),
                b.n_starts.to_string(),
            ),
            (
                a.solutions_per_start != b.solutions_per_start,
                "solutions per start",
                a.solutions_per_start.to_string(),
                b.solutions_per_start.to_string(),
            ),
            (
                a.max_attempts_per_start != b.max_attempts_per_start,
                "attempts per start",
                a.max_attempts_per_start.to_string(),
                b.max_attempts_per_start.to_string(),
            ),
            (
                a.max_iter != b.max_iter,
                "iteration limit",
                a.max_iter.to_string(),
                b.max_iter.to_string(),
            ),
            (
                self.shard.count != other.shard.count,
                "shard count",
                self.shard.count.to_string(),
                other.shard.count.to_string(),
            ),
            (
                self.description != other.description,
                "description",
                self.description.clone(),
                other.description.clone(),
            ),
            (
                self.nx != other.nx || self.nu != other.nu,
                "dimensions (nx, nu)",
                format!("({}, {})", self.nx, self.nu),
                format!("({}, {})", other.nx, other.nu),
            ),
            (
                self.horizon != other.horizon,
                "horizon",
                self.horizon.to_string(),
                other.horizon.to_string(),
            ),
        ];
        let found: Vec<String> = diffs
            .into_iter()
            .filter(|d| d.0)
            .map(|(_, what, x, y)| format!("{what} {x} here, {y} there"))
            .collect();
        (!found.is_empty()).then(|| found.join("; "))
    }
}

/// A shard of a generation run: its header and the outcome of each of its starts, in index order (a
/// checkpoint holds the finished ones only).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Shard {
    /// The run and the shard.
    pub header: ShardHeader,
    /// Start outcomes, by increasing global index.
    pub starts: Vec<StartOutcome>,
}

/// A borrowed [`Shard`], encoded identically (for checkpoints written from a map of outcomes).
#[derive(Serialize)]
struct ShardView<'a> {
    header: &'a ShardHeader,
    starts: Vec<&'a StartOutcome>,
}

impl Shard {
    /// The global start indices this shard covers.
    pub fn range(&self) -> Range<usize> {
        self.header.shard.range(self.header.params.n_starts)
    }

    /// Accepted solutions in the shard.
    pub fn n_solutions(&self) -> usize {
        self.starts.iter().map(|s| s.solutions.len()).sum()
    }

    /// Solves attempted in the shard.
    pub fn n_attempts(&self) -> usize {
        self.starts.iter().map(|s| s.attempts).sum()
    }

    /// Checks the shapes and that the starts are in increasing order within the shard's range; with
    /// `complete`, that every start of the range is there.
    ///
    /// # Errors
    /// A message saying what is wrong.
    fn check_consistent(&self, complete: bool) -> Result<(), String> {
        let h = &self.header;
        if h.shard.count == 0 || h.shard.index >= h.shard.count || h.shard.count > MAX_SHARDS {
            return Err(format!("invalid shard {}", h.shard));
        }
        if h.nx > MAX_DIM || h.nu > MAX_DIM || h.horizon > MAX_HORIZON {
            return Err(format!(
                "implausible shape nx = {}, nu = {}, horizon = {}",
                h.nx, h.nu, h.horizon
            ));
        }
        let range = self.range();
        let mut previous: Option<usize> = None;
        for s in &self.starts {
            if !range.contains(&s.index) {
                return Err(format!(
                    "start {} is outside the shard's starts {}..{}",
                    s.index, range.start, range.end
                ));
            }
            if previous.is_some_and(|p| s.index <= p) {
                return Err(format!("start {} is out of order or repeated", s.index));
            }
            previous = Some(s.index);
            if s.x0.len() != h.nx {
                return Err(format!(
                    "start {} has {} state entries, expected {}",
                    s.index,
                    s.x0.len(),
                    h.nx
                ));
            }
            if s.solutions.len() > s.attempts {
                return Err(format!(
                    "start {} has {} solutions from {} attempts",
                    s.index,
                    s.solutions.len(),
                    s.attempts
                ));
            }
            for (k, sol) in s.solutions.iter().enumerate() {
                let xs = (h.horizon + 1).saturating_mul(h.nx);
                let us = h.horizon.saturating_mul(h.nu);
                if sol.states.len() != xs || sol.controls.len() != us {
                    return Err(format!(
                        "solution {k} of start {} has {} state and {} control values, expected {xs} \
                         and {us}",
                        s.index,
                        sol.states.len(),
                        sol.controls.len()
                    ));
                }
            }
        }
        if complete && self.starts.len() != range.len() {
            return Err(format!(
                "incomplete: {} of the shard's {} starts",
                self.starts.len(),
                range.len()
            ));
        }
        Ok(())
    }
}

fn load_kind(kind: FileKind, path: &Path, complete: bool) -> Result<Shard, MomError> {
    let bytes = std::fs::read(path).map_err(|source| MomError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    decode_kind(kind, path, &bytes, complete)
}

fn decode_kind(
    kind: FileKind,
    path: &Path,
    bytes: &[u8],
    complete: bool,
) -> Result<Shard, MomError> {
    let (_, payload) = dataset_file::open_kind(kind, path, bytes)?;
    let shard: Shard = dataset_file::decode_whole(path, payload)?;
    shard
        .check_consistent(complete)
        .map_err(|m| MomError::BadFile {
            path: path.to_path_buf(),
            message: format!("inconsistent {}: {m}", kind.what),
        })?;
    Ok(shard)
}

/// Encodes a shard into the shard file format.
///
/// # Errors
/// [`MomError::BadFile`] if encoding fails.
pub fn encode_shard(shard: &Shard) -> Result<Vec<u8>, MomError> {
    dataset_file::encode_kind(SHARD_KIND, shard)
}

/// Decodes a shard file's bytes (`path` names it in messages); the shard must be complete.
///
/// # Errors
/// [`MomError::BadFile`] saying what is wrong (not a shard file, another version, truncated, corrupt,
/// inconsistent or incomplete).
pub fn decode_shard(path: &Path, bytes: &[u8]) -> Result<Shard, MomError> {
    decode_kind(SHARD_KIND, path, bytes, true)
}

/// Writes a shard file atomically.
///
/// # Errors
/// [`MomError::BadFile`] for a shard that is not complete and consistent; [`MomError::Io`].
pub fn save_shard(path: &Path, shard: &Shard) -> Result<(), MomError> {
    shard.check_consistent(true).map_err(|m| {
        MomError::InvalidInput(format!("cannot save shard {}: {m}", shard.header.shard))
    })?;
    dataset_file::write_atomic(path, &encode_shard(shard)?)
}

/// Reads a shard file.
///
/// # Errors
/// [`MomError::Io`] or [`MomError::BadFile`] naming the file.
pub fn load_shard(path: &Path) -> Result<Shard, MomError> {
    load_kind(SHARD_KIND, path, true)
}

/// Reads a checkpoint file (the finished starts of an interrupted shard).
///
/// # Errors
/// [`MomError::Io`] or [`MomError::BadFile`] naming the file.
pub fn load_checkpoint(path: &Path) -> Result<Shard, MomError> {
    load_kind(CHECKPOINT_KIND, path, false)
}

/// Writes `shard` (complete or not: the finished starts) as a checkpoint file, atomically; what
/// [`generate_shard_resumable`] writes while it runs.
///
/// # Errors
/// [`MomError::InvalidInput`] for an inconsistent shard; [`MomError::Io`].
pub fn save_checkpoint(path: &Path, shard: &Shard) -> Result<(), MomError> {
    shard.check_consistent(false).map_err(|m| {
        MomError::InvalidInput(format!(
            "cannot save a checkpoint of shard {}: {m}",
            shard.header.shard
        ))
    })?;
    dataset_file::write_atomic(path, &dataset_file::encode_kind(CHECKPOINT_KIND, shard)?)
}

/// Removes a checkpoint and the temporary files that interrupted writes of it left beside it.
///
/// # Errors
/// [`MomError::Io`] when the checkpoint exists and cannot be removed.
pub fn remove_checkpoint(path: &Path) -> Result<(), MomError> {
    match std::fs::remove_file(path) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(source) => {
            return Err(MomError::Io {
                path: path.to_path_buf(),
                source,
            });
        }
    }
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if let (Some(name), Ok(entries)) = (path.file_name(), std::fs::read_dir(dir)) {
        let prefix = format!(".{}.tmp-", name.to_string_lossy());
        for entry in entries.flatten() {
            if entry.file_name().to_string_lossy().starts_with(&prefix) {
                let _ = std::fs::remove_file(entry.path());
            }
        }
    }
    Ok(())
}

/// Where and how often [`generate_shard_resumable`] checkpoints.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckpointOptions {
    /// The checkpoint file.
    pub path: PathBuf,
    /// Time between checkpoints (written only when starts finished since the last one); when a write
    /// takes longer than a tenth of it, 9 times the write's duration. Zero: after every finished start.
    pub every: Duration,
}

/// Generates one shard of a run: the starts of `shard` ([`ShardSpec::range`]) of the run `params`
/// describes, each solved exactly as [`crate::generate`] solves it.
///
/// # Errors
/// Those of [`crate::generate`].
pub fn generate_shard(
    family: &dyn ProblemFamily,
    params: &GenerationParams,
    shard: ShardSpec,
    progress: &dyn Progress,
) -> Result<Shard, MomError> {
    generate_shard_resumable(family, params, shard, progress, None)
}

/// [`generate_shard`] with checkpoints: when `checkpoint` is given, the finished starts are written to its
/// file atomically every `every` (by a collecting thread, while the workers solve; a checkpoint rewrites
/// all the finished starts, so when writing takes long a non-zero interval grows to 9 times the last
/// write), and a checkpoint found
/// there at the start is resumed: its starts are taken as they are and only the others are solved. The
/// result (and so the shard or dataset written from it) is bit-identical to an uninterrupted run's,
/// whatever the thread count of either run. The checkpoint is left in place: remove it
/// ([`remove_checkpoint`]) once the output that replaces it is written.
///
/// ```
/// use std::time::Duration;
/// use memory_of_motion::shard::{load_checkpoint, remove_checkpoint, save_checkpoint};
/// use memory_of_motion::{
///     CheckpointOptions, Family, GenerationParams, MomError, NoProgress, ShardSpec, generate_shard,
///     generate_shard_resumable,
/// };
/// let family: Family = "paper-cartpole".parse()?;
/// let params = GenerationParams {
///     n_starts: 4, solutions_per_start: 1, max_attempts_per_start: 2, max_iter: 30, seed: 3, threads: 1,
/// };
/// let spec = ShardSpec::new(0, 1)?;
/// let full = generate_shard(&*family, &params, spec, &NoProgress)?;
/// // An interrupted run left a checkpoint with its first two starts.
/// let path = std::env::temp_dir().join(format!("mom-doc-{}.checkpoint", std::process::id()));
/// let mut partial = full.clone();
/// partial.starts.truncate(2);
/// save_checkpoint(&path, &partial)?;
/// let c = CheckpointOptions { path: path.clone(), every: Duration::from_secs(5) };
/// let resumed = generate_shard_resumable(&*family, &params, spec, &NoProgress, Some(&c))?;
/// assert_eq!(resumed, full);
/// remove_checkpoint(&path)?;
/// assert!(load_checkpoint(&path).is_err());
/// # Ok::<(), MomError>(())
/// ```
///
/// # Errors
/// Those of [`crate::generate`]; [`MomError::CheckpointMismatch`] when the checkpoint found belongs to
/// another run (family, settings, parameters, shard) or disagrees with the starts of this one (it is left
/// as it is); [`MomError::BadFile`] for a checkpoint that does not read; [`MomError::Io`] when a
/// checkpoint cannot be written.
pub fn generate_shard_resumable(
    family: &dyn ProblemFamily,
    params: &GenerationParams,
    shard: ShardSpec,
    progress: &dyn Progress,
    checkpoint: Option<&CheckpointOptions>,
) -> Result<Shard, MomError> {
    let valid = params.check()?;
    let params: &GenerationParams = &valid;
    let shard = ShardSpec::new(shard.index, shard.count)?;
    let range = shard.range(params.n_starts);
    // All starts up to the shard's last are drawn in order from the main stream; the shard keeps its own.
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    let mut starts: Vec<(usize, Vec<f64>)> = Vec::with_capacity(range.len());
    let mut first: Option<Vec<f64>> = None;
    for i in 0..range.end.max(1) {
        let x0 = family.sample_start(&mut rng);
        if i == 0 {
            first = Some(x0.clone());
        }
        if range.contains(&i) {
            starts.push((i, x0));
        }
    }
    let probe = family.problem(first.as_deref().unwrap_or(&[]))?;
    let header = ShardHeader {
        family: family.name().to_owned(),
        family_settings: family.settings()?,
        description: family.description(),
        params: RunParams::from(params),
        shard,
        nx: probe.nx(),
        nu: probe.nu(),
        horizon: probe.horizon(),
    };
    let mut finished: BTreeMap<usize, StartOutcome> = BTreeMap::new();
    if let Some(c) = checkpoint
        && c.path.exists()
    {
        let found = load_checkpoint(&c.path)?;
        let mismatch = |reason: String| MomError::CheckpointMismatch {
            path: c.path.clone(),
            reason,
        };
        if let Some(d) = found.header.run_difference(&header) {
            return Err(mismatch(format!(
                "{d} (here: the checkpoint; there: this run)"
            )));
        }
        if found.header.shard != shard {
            return Err(mismatch(format!(
                "it is of shard {}, this run is shard {shard}",
                found.header.shard
            )));
        }
        for s in found.starts {
            let want = &starts[s.index - range.start].1;
            let same = want.len() == s.x0.len()
                && want
                    .iter()
                    .zip(&s.x0)
                    .all(|(a, b)| a.to_bits() == b.to_bits());
            if !same {
                return Err(mismatch(format!(
                    "its start {} is not this run's start {}",
                    s.index, s.index
                )));
            }
            finished.insert(s.index, s);
        }
    }
    let todo: Vec<(usize, Vec<f64>)> = starts
        .into_iter()
        .filter(|(i, _)| !finished.contains_key(i))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(params.threads)
        .build()
        .map_err(|e| MomError::ThreadPool {
            threads: params.threads,
            message: e.to_string(),
        })?;
    let total = range.len();
    let done = AtomicUsize::new(finished.len());
    progress.observe_init(total);
    if !finished.is_empty() {
        progress.observe(finished.len(), total);
    }
    let (tx, rx) = mpsc::channel::<(usize, Result<StartOutcome, MomError>)>();
    let collected = std::thread::scope(|scope| {
        let header = &header;
        let collector = scope.spawn(move || collect(rx, finished, header, checkpoint));
        pool.install(|| {
            todo.into_par_iter().for_each_with(tx, |tx, (i, x0)| {
                let r = solve_start(family, params, i, x0).map(|r| StartOutcome {
                    index: i,
                    x0: r.x0,
                    attempts: r.attempts,
                    solutions: r
                        .solutions
                        .into_iter()
                        .map(|s| SolutionRecord {
                            states: s
                                .trajectory
                                .xs
                                .iter()
                                .flat_map(|x| x.iter().copied())
                                .collect(),
                            controls: s
                                .trajectory
                                .us
                                .iter()
                                .flat_map(|u| u.iter().copied())
                                .collect(),
                            cost: s.cost,
                            iterations: s.iterations as u32,
                        })
                        .collect(),
                });
                progress.observe(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                // The collector lives until every sender is gone; a send cannot fail before.
                let _ = tx.send((i, r));
            });
        });
        collector.join()
    });
    progress.observe_final(total);
    let Collected {
        finished,
        mut errors,
        checkpoint_error,
    } = collected.map_err(|_| {
        MomError::InvalidInput(
            "the checkpoint thread of the generation stopped unexpectedly".into(),
        )
    })?;
    errors.sort_by_key(|(i, _)| *i);
    if let Some((_, e)) = errors.into_iter().next() {
        return Err(e);
    }
    if let Some(e) = checkpoint_error {
        return Err(e);
    }
    Ok(Shard {
        header,
        starts: finished.into_values().collect(),
    })
}

struct Collected {
    finished: BTreeMap<usize, StartOutcome>,
    errors: Vec<(usize, MomError)>,
    checkpoint_error: Option<MomError>,
}

/// Receives finished starts until the workers are done, writing a checkpoint every `checkpoint.every`
/// when starts finished since the last one (and a last one if some start failed).
fn collect(
    rx: mpsc::Receiver<(usize, Result<StartOutcome, MomError>)>,
    mut finished: BTreeMap<usize, StartOutcome>,
    header: &ShardHeader,
    checkpoint: Option<&CheckpointOptions>,
) -> Collected {
    let mut errors = Vec::new();
    let mut checkpoint_error = None;
    let mut dirty = false;
    let mut last = Instant::now();
    // The time between checkpoints: `every`, or 9 times the last write's duration when that is longer,
    // so that rewriting a large checkpoint never takes more than a tenth of the collector's time (an
    // interval of zero is kept: a checkpoint after every finished start).
    let mut pause = checkpoint.map_or(Duration::from_secs(3600), |c| c.every);
    let write = |finished: &BTreeMap<usize, StartOutcome>, c: &CheckpointOptions| {
        let view = ShardView {
            header,
            starts: finished.values().collect(),
        };
        dataset_file::encode_kind(CHECKPOINT_KIND, &view)
            .and_then(|bytes| dataset_file::write_atomic(&c.path, &bytes))
    };
    loop {
        let wait = pause.saturating_sub(last.elapsed());
        let msg = rx.recv_timeout(wait.max(Duration::from_millis(1)));
        match msg {
            Ok((_, Ok(outcome))) => {
                finished.insert(outcome.index, outcome);
                dirty = true;
            }
            Ok((i, Err(e))) => errors.push((i, e)),
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => break,
        }
        if let Some(c) = checkpoint
            && dirty
            && checkpoint_error.is_none()
            && last.elapsed() >= pause
        {
            let started = Instant::now();
            if let Err(e) = write(&finished, c) {
                checkpoint_error = Some(e);
            }
            dirty = false;
            last = Instant::now();
            if !c.every.is_zero() {
                pause = c.every.max(started.elapsed().saturating_mul(9));
            }
        }
    }
    if let Some(c) = checkpoint
        && dirty
        && !errors.is_empty()
        && checkpoint_error.is_none()
        && let Err(e) = write(&finished, c)
    {
        checkpoint_error = Some(e);
    }
    Collected {
        finished,
        errors,
        checkpoint_error,
    }
}

/// Merges the shards of one run into its dataset: byte for byte the dataset [`crate::generate`] makes with
/// the same family, settings and parameters. Each shard comes with the name of its file (or any label)
/// for messages; the order does not matter.
///
/// ```
/// use memory_of_motion::{
///     Family, GenerationParams, MomError, NoProgress, ShardSpec, dataset_file, generate, generate_shard,
///     merge,
/// };
/// let family: Family = "paper-cartpole".parse()?;
/// let params = GenerationParams {
///     n_starts: 3, solutions_per_start: 1, max_attempts_per_start: 2, max_iter: 30, seed: 7, threads: 1,
/// };
/// // Two shards (in a job array: two processes), merged in any order.
/// let mut shards = Vec::new();
/// for i in [1, 0] {
///     let shard = generate_shard(&*family, &params, ShardSpec::new(i, 2)?, &NoProgress)?;
///     shards.push((format!("shard-{i}").into(), shard));
/// }
/// let merged = merge(shards)?;
/// let whole = generate(&*family, &params, &NoProgress)?;
/// assert_eq!(dataset_file::encode(&merged)?, dataset_file::encode(&whole)?);
/// # Ok::<(), MomError>(())
/// ```
///
/// # Errors
/// [`MomError::ShardMerge`] naming the offending shard and why: another run (family, settings, seed,
/// parameters, shard count), a shard given twice, an incomplete or inconsistent shard;
/// [`MomError::ShardsMissing`] listing the missing shards; [`MomError::InvalidInput`] for no shards.
pub fn merge(shards: Vec<(PathBuf, Shard)>) -> Result<Dataset, MomError> {
    let Some((first_path, first)) = shards.first() else {
        return Err(MomError::InvalidInput("no shards to merge".into()));
    };
    let first_path = first_path.clone();
    let head = first.header.clone();
    let count = head.shard.count;
    let mut slots: Vec<Option<(PathBuf, Shard)>> = (0..count).map(|_| None).collect();
    for (path, shard) in shards {
        let refuse = |reason: String| MomError::ShardMerge {
            path: path.clone(),
            reason,
        };
        if let Some(d) = shard.header.run_difference(&head) {
            return Err(refuse(format!(
                "not of the same run as {}: {d} (here: this file; there: {})",
                first_path.display(),
                first_path.display()
            )));
        }
        shard
            .check_consistent(true)
            .map_err(|m| refuse(format!("shard {}: {m}", shard.header.shard)))?;
        let i = shard.header.shard.index;
        if let Some((other, _)) = &slots[i] {
            return Err(refuse(format!(
                "shard {} is given twice: {} is shard {} too",
                shard.header.shard,
                other.display(),
                shard.header.shard
            )));
        }
        slots[i] = Some((path, shard));
    }
    let missing: Vec<usize> = (0..count).filter(|&i| slots[i].is_none()).collect();
    if !missing.is_empty() {
        return Err(MomError::ShardsMissing { count, missing });
    }
    let mut ds = Dataset {
        family: head.family,
        family_settings: head.family_settings,
        description: head.description,
        seed: head.params.seed,
        nx: head.nx,
        nu: head.nu,
        horizon: head.horizon,
        x0s: Vec::new(),
        states: Vec::new(),
        controls: Vec::new(),
        costs: Vec::new(),
        iterations: Vec::new(),
        start_index: Vec::new(),
        n_starts: head.params.n_starts,
        n_attempts: 0,
        clustering: None,
    };
    for (_, shard) in slots.into_iter().flatten() {
        for start in shard.starts {
            ds.n_attempts += start.attempts;
            for s in start.solutions {
                ds.x0s.extend_from_slice(&start.x0);
                ds.states.extend_from_slice(&s.states);
                ds.controls.extend_from_slice(&s.controls);
                ds.costs.push(s.cost);
                ds.iterations.push(s.iterations);
                ds.start_index.push(start.index as u32);
            }
        }
    }
    ds.check()?;
    Ok(ds)
}

/// Reads shard files and merges them ([`merge`]).
///
/// # Errors
/// [`MomError::Io`] or [`MomError::BadFile`] naming a file that does not read as a shard (missing,
/// corrupt, another version, another kind of file); those of [`merge`].
pub fn merge_files(paths: &[PathBuf]) -> Result<Dataset, MomError> {
    let shards = paths
        .iter()
        .map(|p| load_shard(p).map(|s| (p.clone(), s)))
        .collect::<Result<Vec<_>, _>>()?;
    merge(shards)
}
