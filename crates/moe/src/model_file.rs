//! Versioned model files, written atomically.
//!
//! Layout: one line of JSON header, then the payload (the model, as JSON or bincode):
//!
//! ```text
//! {"format":"moe-model","version":1,"kind":"mlp-regressor","system":"quadrotor-maze",
//!  "encoding":"bincode","payload_len":123456,"payload_fnv1a64":"8c1f..."}\n
//! <payload_len bytes>
//! ```
//!
//! Reading checks, in order: the format name, the version, the model kind, the `system` string
//! (if the caller names one), the payload length (truncation), the payload checksum
//! (corruption), the decoding, and the decoded model's internal consistency; each failure has
//! its own [`MoeError`] variant. Writing goes to a temporary file in the same directory, which
//! is flushed to disk and then renamed over the target, so readers never see half a file.
//!
//! Hostile payloads: a bincode payload is decoded with [`decode_bincode_bounded`], which bounds every
//! length the payload claims (a string of 2^62 bytes, say) by a limit proportional to the payload's own
//! size, so a crafted file gives [`MoeError::Corrupt`], never a huge allocation.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::MoeError;
use crate::gating::GatingNetwork;
use crate::knn::KnnRegressor;
use crate::mixture::MixtureOfExperts;
use crate::mlp_regressor::MlpRegressor;
use crate::regressor::{ConcatRegressor, Regressor};

/// Format name in every header.
pub const MODEL_FORMAT: &str = "moe-model";
/// Version of the file layout and payload schema this build writes and reads.
pub const MODEL_VERSION: u32 = 1;
/// Longest header line accepted.
const MAX_HEADER_LEN: usize = 64 * 1024;

/// Largest bincode payload [`decode_bincode_bounded`] accepts: 128 GiB.
pub const MAX_BINCODE_PAYLOAD: usize = 1 << 37;

fn decode_with_limit<T: DeserializeOwned, const LIMIT: usize>(
    payload: &[u8],
) -> Result<(T, usize), bincode::error::DecodeError> {
    bincode::serde::decode_from_slice(payload, bincode::config::standard().with_limit::<LIMIT>())
}

/// Decodes a `bincode::serde` payload (standard configuration) without ever allocating more than a small
/// multiple of the payload's size, whatever lengths the payload claims.
///
/// bincode counts, against its limit, `size_of` of every primitive it decodes and the full size of every
/// container before allocating it; a primitive takes at least one payload byte and at most 8 bytes of
/// limit (no `u128` in our formats), so a valid payload of `n` bytes claims at most `8 n`. The limit used
/// is the smallest power of 4 at or above `8 n + 64`: valid payloads always decode, and no allocation of a
/// decoded length exceeds `32 n + 256` bytes. Payloads over [`MAX_BINCODE_PAYLOAD`] are refused.
///
/// # Errors
/// A message saying why the payload does not decode (`LimitExceeded` for a length larger than the
/// payload can hold).
pub fn decode_bincode_bounded<T: DeserializeOwned>(payload: &[u8]) -> Result<(T, usize), String> {
    if payload.len() > MAX_BINCODE_PAYLOAD {
        return Err(format!(
            "payload of {} bytes is over the maximum of {MAX_BINCODE_PAYLOAD}",
            payload.len()
        ));
    }
    let need = payload.len() * 8 + 64;
    macro_rules! dispatch {
        ($($e:literal)*) => {
            $(
                if need <= 1usize << $e {
                    return decode_with_limit::<T, { 1usize << $e }>(payload).map_err(|e| match e {
                        bincode::error::DecodeError::LimitExceeded => {
                            "a length or count is larger than the payload can hold".to_string()
                        }
                        e => e.to_string(),
                    });
                }
            )*
        };
    }
    dispatch!(8 10 12 14 16 18 20 22 24 26 28 30 32 34 36 38 40);
    Err(format!("payload of {} bytes is too large", payload.len()))
}

/// Payload encoding of a model file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Encoding {
    /// Human-readable JSON (larger, slower).
    Json,
    /// Compact bincode (`config::standard()`).
    Bincode,
}

/// The header line of a model file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelHeader {
    /// Always [`MODEL_FORMAT`].
    pub format: String,
    /// [`MODEL_VERSION`] of the writer.
    pub version: u32,
    /// Model kind, from [`StoredModel::kind`].
    pub kind: String,
    /// Free-form name of the system the model was trained for (e.g. `"quadrotor-maze"`).
    pub system: String,
    /// Payload encoding.
    pub encoding: Encoding,
    /// Payload length in bytes.
    pub payload_len: u64,
    /// FNV-1a 64-bit hash of the payload, as 16 hex digits.
    pub payload_fnv1a64: String,
}

/// The part of the header every version shares, read first.
#[derive(Deserialize)]
struct HeaderPrefix {
    format: String,
    version: u32,
}

/// A model that can be stored in a model file.
pub trait StoredModel: Serialize + DeserializeOwned {
    /// Kind name written to the header and checked on reading.
    fn kind() -> String;

    /// Check the internal consistency of a decoded model (dimensions, finiteness).
    ///
    /// # Errors
    /// Any [`MoeError`] describing the inconsistency.
    fn validate(&self) -> Result<(), MoeError>;
}

impl StoredModel for MlpRegressor {
    fn kind() -> String {
        "mlp-regressor".into()
    }
    fn validate(&self) -> Result<(), MoeError> {
        MlpRegressor::validate(self)
    }
}

impl StoredModel for KnnRegressor {
    fn kind() -> String {
        "knn-regressor".into()
    }
    fn validate(&self) -> Result<(), MoeError> {
        KnnRegressor::validate(self)
    }
}

impl StoredModel for GatingNetwork {
    fn kind() -> String {
        "gating-network".into()
    }
    fn validate(&self) -> Result<(), MoeError> {
        GatingNetwork::validate(self)
    }
}

impl<A, B> StoredModel for ConcatRegressor<A, B>
where
    A: StoredModel + Regressor,
    B: StoredModel + Regressor,
{
    fn kind() -> String {
        format!("concat({},{})", A::kind(), B::kind())
    }
    fn validate(&self) -> Result<(), MoeError> {
        self.first().validate()?;
        self.second().validate()?;
        crate::error::check_len(
            "concatenated regressor inputs",
            self.first().n_inputs(),
            self.second().n_inputs(),
        )
    }
}

impl<E: StoredModel + Regressor> StoredModel for MixtureOfExperts<E> {
    fn kind() -> String {
        format!("mixture-of-experts({})", E::kind())
    }
    fn validate(&self) -> Result<(), MoeError> {
        self.gate().validate()?;
        for e in self.experts() {
            e.validate()?;
        }
        self.validate_parts()
    }
}

/// FNV-1a, 64 bit.
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> MoeError + '_ {
    move |source| MoeError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Write `model` to `path` atomically (temporary file in the same directory, then rename).
///
/// # Errors
/// [`MoeError::Encode`] if serialisation fails, [`MoeError::Io`] on file-system errors.
pub fn write_model<T: StoredModel>(
    path: impl AsRef<Path>,
    model: &T,
    system: &str,
    encoding: Encoding,
) -> Result<(), MoeError> {
    let path = path.as_ref();
    let payload = match encoding {
        Encoding::Json => serde_json::to_vec(model).map_err(|e| MoeError::Encode {
            reason: e.to_string(),
        })?,
        Encoding::Bincode => bincode::serde::encode_to_vec(model, bincode::config::standard())
            .map_err(|e| MoeError::Encode {
                reason: e.to_string(),
            })?,
    };
    let header = ModelHeader {
        format: MODEL_FORMAT.into(),
        version: MODEL_VERSION,
        kind: T::kind(),
        system: system.into(),
        encoding,
        payload_len: payload.len() as u64,
        payload_fnv1a64: format!("{:016x}", fnv1a64(&payload)),
    };
    let mut line = serde_json::to_vec(&header).map_err(|e| MoeError::Encode {
        reason: e.to_string(),
    })?;
    line.push(b'\n');

    let file_name = path.file_name().ok_or_else(|| MoeError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "path has no file name"),
    })?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(file_name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let tmp: PathBuf = path.with_file_name(tmp_name);
    let result = (|| {
        // Errors name the target, not the temporary file (which is removed).
        let mut f = std::fs::File::create(&tmp).map_err(io_err(path))?;
        f.write_all(&line).map_err(io_err(path))?;
        f.write_all(&payload).map_err(io_err(path))?;
        f.sync_all().map_err(io_err(path))?;
        drop(f);
        std::fs::rename(&tmp, path).map_err(io_err(path))
    })();
    if result.is_err() {
        // Best effort: do not leave the temporary file behind.
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Split a file into its parsed header and payload, checking format and version.
fn parse_header<'a>(path: &Path, bytes: &'a [u8]) -> Result<(ModelHeader, &'a [u8]), MoeError> {
    let not_model = |reason: String| MoeError::NotAModelFile {
        path: path.to_path_buf(),
        reason,
    };
    let scan = &bytes[..bytes.len().min(MAX_HEADER_LEN)];
    let nl = scan
        .iter()
        .position(|&b| b == b'\n')
        .ok_or_else(|| not_model("no header line".into()))?;
    let line = &bytes[..nl];
    let prefix: HeaderPrefix =
        serde_json::from_slice(line).map_err(|e| not_model(format!("unreadable header: {e}")))?;
    if prefix.format != MODEL_FORMAT {
        return Err(not_model(format!(
            "format is `{}`, expected `{MODEL_FORMAT}`",
            prefix.format
        )));
    }
    if prefix.version != MODEL_VERSION {
        return Err(MoeError::VersionMismatch {
            path: path.to_path_buf(),
            found: prefix.version,
            supported: MODEL_VERSION,
        });
    }
    let header: ModelHeader = serde_json::from_slice(line).map_err(|e| MoeError::Corrupt {
        path: path.to_path_buf(),
        reason: format!("bad header: {e}"),
    })?;
    Ok((header, &bytes[nl + 1..]))
}

/// Read only the header of a model file.
///
/// # Errors
/// [`MoeError::Io`], [`MoeError::NotAModelFile`], [`MoeError::VersionMismatch`],
/// [`MoeError::Corrupt`] for an unreadable header.
pub fn read_header(path: impl AsRef<Path>) -> Result<ModelHeader, MoeError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(io_err(path))?;
    parse_header(path, &bytes).map(|(h, _)| h)
}

/// Read a model of type `T`; if `expected_system` is given, refuse a model of another system.
///
/// # Errors
/// [`MoeError::Io`], [`MoeError::NotAModelFile`], [`MoeError::VersionMismatch`],
/// [`MoeError::KindMismatch`], [`MoeError::SystemMismatch`], [`MoeError::Truncated`],
/// [`MoeError::Corrupt`] (checksum, decoding or consistency failure).
pub fn read_model<T: StoredModel>(
    path: impl AsRef<Path>,
    expected_system: Option<&str>,
) -> Result<(ModelHeader, T), MoeError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(io_err(path))?;
    decode_model(path, &bytes, expected_system)
}

/// Decodes the bytes of a model file of type `T` (`path` names it in messages), with the checks of
/// [`read_model`]. Every length and count the payload claims is bounded by the payload's size
/// ([`decode_bincode_bounded`]); a header line is at most 64 KiB.
///
/// # Errors
/// As [`read_model`], without [`MoeError::Io`].
pub fn decode_model<T: StoredModel>(
    path: &Path,
    bytes: &[u8],
    expected_system: Option<&str>,
) -> Result<(ModelHeader, T), MoeError> {
    let (header, payload) = parse_header(path, bytes)?;
    let corrupt = |reason: String| MoeError::Corrupt {
        path: path.to_path_buf(),
        reason,
    };
    if header.kind != T::kind() {
        return Err(MoeError::KindMismatch {
            path: path.to_path_buf(),
            expected: T::kind(),
            found: header.kind,
        });
    }
    if let Some(sys) = expected_system
        && sys != header.system
    {
        return Err(MoeError::SystemMismatch {
            path: path.to_path_buf(),
            expected: sys.into(),
            found: header.system,
        });
    }
    let found = payload.len() as u64;
    if found < header.payload_len {
        return Err(MoeError::Truncated {
            path: path.to_path_buf(),
            expected: header.payload_len,
            found,
        });
    }
    if found > header.payload_len {
        return Err(corrupt(format!(
            "{} bytes after the announced {}-byte payload",
            found - header.payload_len,
            header.payload_len
        )));
    }
    let sum = format!("{:016x}", fnv1a64(payload));
    if sum != header.payload_fnv1a64 {
        return Err(corrupt(format!(
            "payload checksum {sum} does not match header {}",
            header.payload_fnv1a64
        )));
    }
    let model: T = match header.encoding {
        Encoding::Json => {
            serde_json::from_slice(payload).map_err(|e| corrupt(format!("cannot decode: {e}")))?
        }
        Encoding::Bincode => {
            let (m, used) = decode_bincode_bounded(payload)
                .map_err(|e| corrupt(format!("cannot decode: {e}")))?;
            if used != payload.len() {
                return Err(corrupt(format!(
                    "decoded {used} of {} payload bytes",
                    payload.len()
                )));
            }
            m
        }
    };
    model
        .validate()
        .map_err(|e| corrupt(format!("inconsistent model: {e}")))?;
    Ok((header, model))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_reference_values() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
