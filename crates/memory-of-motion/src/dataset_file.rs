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

/// Encodes a dataset into the file format.
///
/// # Errors
/// [`MomError::BadFile`] if encoding fails.
pub fn encode(dataset: &Dataset) -> Result<Vec<u8>, MomError> {
    let payload =
        bincode::serde::encode_to_vec(dataset, bincode::config::standard()).map_err(|e| {
            MomError::BadFile {
                path: "<dataset>".into(),
                message: format!("cannot encode the dataset: {e}"),
            }
        })?;
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&DATASET_FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(out)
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
    if bytes.len() < 8 || &bytes[..8] != MAGIC {
        return Err(bad(
            "not a memory-of-motion dataset file (bad magic bytes)".into()
        ));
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
    if version != DATASET_FORMAT_VERSION && version != 1 {
        return Err(bad(format!(
            "dataset format version {version}; this build reads versions 1 to {DATASET_FORMAT_VERSION}"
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
    let (dataset, used): (Dataset, usize) = if version == 1 {
        let (d, used) = decode_payload::<DatasetV1>(payload).map_err(bad)?;
        (d.into(), used)
    } else {
        decode_payload(payload).map_err(bad)?
    };
    if used != payload.len() {
        return Err(bad("corrupt payload: unused bytes".into()));
    }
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
