//! The project's dataset file: a versioned header, a checksum, and a bincode payload; written atomically.
//!
//! Layout: the 8 magic bytes `MOMDATA\0`, the format version (u32, little endian), the payload length
//! (u64 LE), an FNV-1a 64-bit checksum of the payload (u64 LE), then the payload: the [`Dataset`] encoded with
//! `bincode::serde` (bincode 2.0.1, standard configuration). Every encoding detail of bincode lives in this
//! module, so that switching to another serde format (postcard is the maintained alternative; RustSec marks
//! bincode unmaintained) is one change here.
//!
//! Reading refuses, with a message saying which: files that are not datasets (no magic), another format
//! version, truncated files, corrupt payloads (checksum mismatch) and payloads that do not decode.
//! A hostile payload (valid checksum, crafted lengths) never makes the reader allocate more than a small
//! multiple of the file's size ([`moe::model_file::decode_bincode_bounded`]), and a dataset whose
//! dimensions exceed [`MAX_DIM`] (`nx`, `nu`) or [`MAX_HORIZON`] is refused.
//!
//! Versions: 2 (written) records the family's settings and the clustering; 1 (read) has neither, and reads
//! as a dataset of the family's default settings, not clustered.
//!
//! The shard and checkpoint files of a sharded generation ([`crate::shard`]) use the same container with
//! their own magic bytes (`MOMSHRD\0`, `MOMCKPT\0`) and version; a file of one kind given where another is
//! expected is refused saying what it is.

use std::io::Write;
use std::path::Path;

use serde::Deserialize;

use crate::{Dataset, MomError};

const MAGIC: &[u8; 8] = b"MOMDATA\0";
/// The format version this build writes (it also reads version 1).
pub const DATASET_FORMAT_VERSION: u32 = 2;

/// The payload of version 1: a dataset without family settings and clustering.
#[derive(Deserialize)]
struct DatasetV1 {
    system: String,
    description: String,
    seed: u64,
    nx: usize,
    nu: usize,
    horizon: usize,
    x0s: Vec<f64>,
    states: Vec<f64>,
    controls: Vec<f64>,
    costs: Vec<f64>,
    iterations: Vec<u32>,
    start_index: Vec<u32>,
    n_starts: usize,
    n_attempts: usize,
}

impl From<DatasetV1> for Dataset {
    fn from(d: DatasetV1) -> Self {
        Self {
            family: d.system,
            family_settings: String::new(),
            description: d.description,
            seed: d.seed,
            nx: d.nx,
            nu: d.nu,
            horizon: d.horizon,
            x0s: d.x0s,
            states: d.states,
            controls: d.controls,
            costs: d.costs,
            iterations: d.iterations,
            start_index: d.start_index,
            n_starts: d.n_starts,
            n_attempts: d.n_attempts,
            clustering: None,
        }
    }
}

fn decode_payload<T: serde::de::DeserializeOwned>(payload: &[u8]) -> Result<(T, usize), String> {
    moe::model_file::decode_bincode_bounded(payload).map_err(|e| format!("corrupt payload: {e}"))
}
/// Largest state or control dimension a dataset file may declare.
pub const MAX_DIM: usize = 1 << 16;
/// Largest horizon a dataset file may declare.
pub const MAX_HORIZON: usize = 1 << 24;

const HEADER_LEN: usize = 8 + 4 + 8 + 8;

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A kind of file in the project's container format: its magic bytes, the versions this build reads, and
/// the word messages use for it ("dataset", "shard", "checkpoint").
#[derive(Debug, Clone, Copy)]
pub(crate) struct FileKind {
    /// The 8 magic bytes.
    pub magic: &'static [u8; 8],
    /// The word for the kind in messages.
    pub what: &'static str,
    /// The version written.
    pub version: u32,
    /// The oldest version read.
    pub oldest: u32,
}

/// The dataset file kind.
pub(crate) const DATASET_KIND: FileKind = FileKind {
    magic: MAGIC,
    what: "dataset",
    version: DATASET_FORMAT_VERSION,
    oldest: 1,
};

/// The kinds of file of this crate's container format, to say what a file of the wrong kind is.
const KNOWN_MAGICS: [(&[u8; 8], &str); 3] = [
    (MAGIC, "a dataset file"),
    (crate::shard::SHARD_MAGIC, "a shard file"),
    (crate::shard::CHECKPOINT_MAGIC, "a checkpoint file"),
];

/// Encodes `value` with bincode into a file of `kind`: header (magic, version, length, checksum) and payload.
pub(crate) fn encode_kind<T: serde::Serialize>(
    kind: FileKind,
    value: &T,
) -> Result<Vec<u8>, MomError> {
    let payload =
        bincode::serde::encode_to_vec(value, bincode::config::standard()).map_err(|e| {
            MomError::BadFile {
                path: format!("<{}>", kind.what).into(),
                message: format!("cannot encode the {}: {e}", kind.what),
            }
        })?;
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(kind.magic);
    out.extend_from_slice(&kind.version.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(out)
}

/// Checks the header of a file of `kind` and returns its version and payload (checksum verified).
pub(crate) fn open_kind<'a>(
    kind: FileKind,
    path: &Path,
    bytes: &'a [u8],
) -> Result<(u32, &'a [u8]), MomError> {
    let bad = |message: String| MomError::BadFile {
        path: path.to_path_buf(),
        message,
    };
    if bytes.len() < 8 || &bytes[..8] != kind.magic {
        if let Some((_, other)) = KNOWN_MAGICS
            .iter()
            .find(|(m, _)| bytes.len() >= 8 && &bytes[..8] == *m)
        {
            return Err(bad(format!(
                "{other}, not a memory-of-motion {} file",
                kind.what
            )));
        }
        return Err(bad(format!(
            "not a memory-of-motion {} file (bad magic bytes)",
            kind.what
        )));
    }
    if bytes.len() < HEADER_LEN {
        return Err(bad(format!(
            "truncated: {} bytes, the header alone is {HEADER_LEN}",
            bytes.len()
        )));
    }
    let u32_at =
        |i: usize| u32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    let u64_at = |i: usize| {
        let mut b = [0u8; 8];
        b.copy_from_slice(&bytes[i..i + 8]);
        u64::from_le_bytes(b)
    };
    let version = u32_at(8);
    if version < kind.oldest || version > kind.version {
        let reads = if kind.oldest == kind.version {
            format!("version {}", kind.version)
        } else {
            format!("versions {} to {}", kind.oldest, kind.version)
        };
        return Err(bad(format!(
            "{} format version {version}; this build reads {reads}",
            kind.what
        )));
    }
    let len = u64_at(12);
    let payload = &bytes[HEADER_LEN..];
    if (payload.len() as u64) < len {
        return Err(bad(format!(
            "truncated: payload has {} of {len} bytes",
            payload.len()
        )));
    }
    if (payload.len() as u64) > len {
        return Err(bad(format!(
            "{} trailing bytes after the payload",
            payload.len() as u64 - len
        )));
    }
    if fnv1a(payload) != u64_at(20) {
        return Err(bad("corrupt: checksum mismatch".into()));
    }
    Ok((version, payload))
}

/// Decodes a whole bincode payload (bounded, see the module's documentation) of the file `path`.
pub(crate) fn decode_whole<T: serde::de::DeserializeOwned>(
    path: &Path,
    payload: &[u8],
) -> Result<T, MomError> {
    let bad = |message: String| MomError::BadFile {
        path: path.to_path_buf(),
        message,
    };
    let (value, used) = decode_payload::<T>(payload).map_err(bad)?;
    if used != payload.len() {
        return Err(bad("corrupt payload: unused bytes".into()));
    }
    Ok(value)
}

/// Encodes a dataset into the file format.
///
/// # Errors
/// [`MomError::BadFile`] if encoding fails.
pub fn encode(dataset: &Dataset) -> Result<Vec<u8>, MomError> {
    encode_kind(DATASET_KIND, dataset)
}

/// Decodes the file format (`path` names the file in messages).
///
/// # Errors
/// [`MomError::BadFile`] saying what is wrong.
pub fn decode(path: &Path, bytes: &[u8]) -> Result<Dataset, MomError> {
    let bad = |message: String| MomError::BadFile {
        path: path.to_path_buf(),
        message,
    };
    let (version, payload) = open_kind(DATASET_KIND, path, bytes)?;
    let dataset: Dataset = if version == 1 {
        decode_whole::<DatasetV1>(path, payload)?.into()
    } else {
        decode_whole(path, payload)?
    };
    if dataset.nx > MAX_DIM || dataset.nu > MAX_DIM || dataset.horizon > MAX_HORIZON {
        return Err(bad(format!(
            "implausible shape nx = {}, nu = {}, horizon = {} (at most {MAX_DIM}, {MAX_DIM} and \
             {MAX_HORIZON})",
            dataset.nx, dataset.nu, dataset.horizon
        )));
    }
    dataset
        .check()
        .map_err(|e| bad(format!("inconsistent dataset: {e}")))?;
    Ok(dataset)
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, flushed, then renamed, so that
/// an interrupted write leaves no half-written file behind.
///
/// # Errors
/// [`MomError::Io`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), MomError> {
    let io = |source| MomError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(io)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

/// Writes a dataset file atomically.
///
/// # Errors
/// [`MomError`] on encoding or I/O failure.
pub fn save(path: &Path, dataset: &Dataset) -> Result<(), MomError> {
    write_atomic(path, &encode(dataset)?)
}

/// Reads a dataset file.
///
/// # Errors
/// [`MomError::Io`] or [`MomError::BadFile`].
pub fn load(path: &Path) -> Result<Dataset, MomError> {
    let bytes = std::fs::read(path).map_err(|source| MomError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    decode(path, &bytes)
}
