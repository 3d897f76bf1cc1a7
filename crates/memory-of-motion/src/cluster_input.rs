//! Inputs of `mom cluster`: an `N x T x M` float64 `.npy` array or a dataset file, validated and read as
//! trajectories (a dataset's in its family's feature space, e.g. SO(2) form for the cart-pole, or as states).
//!
//! Reading is two-phase so that a caller can refuse a too-large input from its shape alone:
//! [`ClusterSource::open`] reads only the `.npy` header (a dataset file is decoded whole, its size is already
//! on disk), [`ClusterSource::shape`] gives `(N, T, M)`, and [`ClusterSource::load`] reads and validates the
//! values.

use std::io::BufReader;
use std::path::{Path, PathBuf};

use crate::{Dataset, Family, FeatureSpace, MomError, Registry, dataset_file, features_of};

/// Largest magnitude of a coordinate [`ClusterSource::load`] accepts: segment distances are stored as
/// `f32` (at most about 3.4e38), and with coordinates within +-1e30, weights up to 1e6
/// ([`MAX_DIM_WEIGHT`]) and up to 10^4 dimensions no distance can overflow.
pub const MAX_ABS_COORDINATE: f64 = 1e30;

/// Largest weight of one dimension (`mom cluster --scale`), see [`MAX_ABS_COORDINATE`].
pub const MAX_DIM_WEIGHT: f64 = 1e6;

/// What the trajectories were read from.
enum Origin {
    Npy {
        npy: Box<npyz::NpyFile<BufReader<std::fs::File>>>,
    },
    Dataset {
        dataset: Box<Dataset>,
        family: Family,
        features: Box<crate::Features>,
    },
}

/// An opened input whose shape is known and whose values are not read yet (for `.npy`).
pub struct ClusterSource {
    path: PathBuf,
    shape: (usize, usize, usize),
    origin: Origin,
}

impl std::fmt::Debug for ClusterSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let kind = match &self.origin {
            Origin::Npy { .. } => "npy",
            Origin::Dataset { .. } => "dataset",
        };
        f.debug_struct("ClusterSource")
            .field("path", &self.path)
            .field("shape", &self.shape)
            .field("kind", &kind)
            .finish()
    }
}

/// Validated trajectories: `n_trajectories x n_knots x n_dims` float64, C order, all finite.
#[derive(Debug, Clone)]
pub struct ClusterInput {
    /// The values, `data[(i * n_knots + k) * n_dims + d]`.
    pub data: Vec<f64>,
    /// `N`.
    pub n_trajectories: usize,
    /// `T`.
    pub n_knots: usize,
    /// `M`.
    pub n_dims: usize,
    /// A phrase saying what the values are (e.g. "paper-cartpole states in SO(2) form").
    pub description: String,
    /// The dataset and its family, when the input was a dataset file.
    pub dataset: Option<(Dataset, Family)>,
}

const NPY_MAGIC: &[u8] = b"\x93NUMPY";

/// A reader that counts the bytes read through it (the `.npy` header's length).
struct Counting<R> {
    inner: R,
    read: u64,
}

impl<R: std::io::Read> std::io::Read for Counting<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.read += n as u64;
        Ok(n)
    }
}

fn bad(path: &Path, message: impl Into<String>) -> MomError {
    MomError::BadFile {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

impl ClusterSource {
    /// Opens `path`: a `.npy` file (recognised by its magic bytes) or a dataset file, whose trajectories are
    /// taken in `space` (a `.npy` array is taken as it is).
    ///
    /// # Errors
    /// [`MomError::Io`]; [`MomError::BadFile`] for a shape that is not 3-D, fewer than 2 trajectories or
    /// knots, no dimension, a dtype other than float64, Fortran order, or a bad dataset file;
    /// [`MomError::UnknownFamily`] for a dataset of a family the registry does not know.
    pub fn open(path: &Path, space: FeatureSpace) -> Result<Self, MomError> {
        let io = |source| MomError::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut head = [0u8; 6];
        {
            use std::io::Read;
            let mut f = std::fs::File::open(path).map_err(io)?;
            let n = f.read(&mut head).map_err(io)?;
            if n < head.len() {
                return Err(bad(path, "too short to be a .npy or dataset file"));
            }
        }
        if head == NPY_MAGIC {
            let f = std::fs::File::open(path).map_err(io)?;
            let file_len = f.metadata().map_err(io)?.len();
            let mut counting = Counting {
                inner: BufReader::new(f),
                read: 0,
            };
            let header = npyz::NpyHeader::from_reader(&mut counting)
                .map_err(|e| bad(path, format!("not a readable .npy file: {e}")))?;
            let data_len = file_len.saturating_sub(counting.read);
            let npy = npyz::NpyFile::with_header(header, counting.inner);
            let dims = npy.shape().to_vec();
            if dims.len() != 3 {
                return Err(bad(
                    path,
                    format!(
                        "array of shape {dims:?}; expected 3-D (N trajectories x T knots x M dims)"
                    ),
                ));
            }
            match npy.dtype() {
                npyz::DType::Plain(ts) if ts.to_string().ends_with("f8") => {}
                other => {
                    return Err(bad(
                        path,
                        format!("dtype {}; expected float64 ('<f8')", other.descr()),
                    ));
                }
            }
            if npy.order() != npyz::Order::C {
                return Err(bad(path, "Fortran-ordered array; expected C order"));
            }
            let conv = |v: u64| usize::try_from(v).unwrap_or(usize::MAX);
            let shape = (conv(dims[0]), conv(dims[1]), conv(dims[2]));
            check_shape(path, shape)?;
            // The data must be exactly the array's bytes: nothing missing, nothing after it.
            let want = dims
                .iter()
                .try_fold(8u64, |acc, &d| acc.checked_mul(d))
                .ok_or_else(|| bad(path, format!("shape {dims:?} overflows")))?;
            if data_len < want {
                return Err(bad(
                    path,
                    format!(
                        "truncated: {data_len} data bytes, the shape {dims:?} of float64 needs {want}"
                    ),
                ));
            }
            if data_len > want {
                return Err(bad(
                    path,
                    format!(
                        "{} trailing bytes after the {want} data bytes of shape {dims:?}",
                        data_len - want
                    ),
                ));
            }
            return Ok(Self {
                path: path.to_path_buf(),
                shape,
                origin: Origin::Npy { npy: Box::new(npy) },
            });
        }
        let dataset = dataset_file::load(path)?;
        let family = Registry::builtin().family_of(&dataset)?;
        let features = features_of(&*family, &dataset, space)?;
        let shape = (dataset.len(), dataset.knots(), features.n_dims);
        check_shape(path, shape)?;
        Ok(Self {
            path: path.to_path_buf(),
            shape,
            origin: Origin::Dataset {
                dataset: Box::new(dataset),
                family,
                features: Box::new(features),
            },
        })
    }

    /// Whether the input is a dataset file (not a `.npy` array).
    pub fn is_dataset(&self) -> bool {
        matches!(self.origin, Origin::Dataset { .. })
    }

    /// The dataset's family, for a dataset file.
    pub fn family(&self) -> Option<&Family> {
        match &self.origin {
            Origin::Dataset { family, .. } => Some(family),
            Origin::Npy { .. } => None,
        }
    }

    /// `(N, T, M)` of the trajectories that [`ClusterSource::load`] will return.
    pub fn shape(&self) -> (usize, usize, usize) {
        self.shape
    }

    /// Reads (for `.npy`) and validates the values.
    ///
    /// # Errors
    /// [`MomError::BadFile`] for unreadable data, a NaN/inf value or one beyond [`MAX_ABS_COORDINATE`] (named
    /// by trajectory, knot and dimension).
    pub fn load(self) -> Result<ClusterInput, MomError> {
        let (n, t, m) = self.shape;
        let path = self.path;
        let (data, description, dataset) = match self.origin {
            Origin::Npy { npy } => {
                let data: Vec<f64> = npy
                    .into_vec()
                    .map_err(|e| bad(&path, format!("cannot read the array: {e}")))?;
                (data, format!("{n} x {t} x {m} array"), None)
            }
            Origin::Dataset {
                dataset,
                family,
                features,
            } => (
                features.data,
                features.description,
                Some((*dataset, family)),
            ),
        };
        if data.len() != n * t * m {
            return Err(bad(
                &path,
                format!("{} values for shape {n} x {t} x {m}", data.len()),
            ));
        }
        if let Some(pos) = data.iter().position(|v| !v.is_finite()) {
            return Err(bad(
                &path,
                format!(
                    "non-finite value {} at trajectory {}, knot {}, dimension {}",
                    data[pos],
                    pos / (t * m),
                    (pos / m) % t,
                    pos % m
                ),
            ));
        }
        if let Some(pos) = data.iter().position(|v| v.abs() > MAX_ABS_COORDINATE) {
            return Err(bad(
                &path,
                format!(
                    "value {:e} at trajectory {}, knot {}, dimension {} is beyond +-{MAX_ABS_COORDINATE:e}: \
                     the distances between segments, stored as f32 (at most {:e}), would overflow",
                    data[pos],
                    pos / (t * m),
                    (pos / m) % t,
                    pos % m,
                    f32::MAX
                ),
            ));
        }
        Ok(ClusterInput {
            data,
            n_trajectories: n,
            n_knots: t,
            n_dims: m,
            description,
            dataset,
        })
    }
}

fn check_shape(path: &Path, (n, t, m): (usize, usize, usize)) -> Result<(), MomError> {
    if n < 2 {
        return Err(bad(
            path,
            format!("{n} trajectories; clustering needs at least 2"),
        ));
    }
    if t < 2 {
        return Err(bad(
            path,
            format!("{t} knots per trajectory; at least 2 are needed (one segment)"),
        ));
    }
    if m == 0 {
        return Err(bad(path, "0 dimensions per knot"));
    }
    if n.checked_mul(t).and_then(|x| x.checked_mul(m)).is_none() {
        return Err(bad(path, format!("shape {n} x {t} x {m} overflows")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, data: &[f64], shape: &[u64]) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("mom-cluster-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, crate::npy_bytes(data, shape).unwrap()).unwrap();
        p
    }

    #[test]
    fn npy_roundtrip_and_nan_is_named() {
        let data: Vec<f64> = (0..2 * 3 * 2).map(f64::from).collect();
        let p = write("ok.npy", &data, &[2, 3, 2]);
        let src = ClusterSource::open(&p, FeatureSpace::Family).unwrap();
        assert_eq!(src.shape(), (2, 3, 2));
        assert_eq!(src.load().unwrap().data, data);
        let mut bad_data = data.clone();
        bad_data[(3 + 2) * 2 + 1] = f64::INFINITY; // trajectory 1, knot 2, dim 1
        let p = write("inf.npy", &bad_data, &[2, 3, 2]);
        let e = ClusterSource::open(&p, FeatureSpace::Family)
            .unwrap()
            .load()
            .unwrap_err()
            .to_string();
        assert!(e.contains("trajectory 1, knot 2, dimension 1"), "{e}");
    }

    /// Issue 15: a `.npy` file with bytes after its array was read as if they were not there.
    /// Fixed in db9998b.
    #[test]
    fn npy_with_trailing_bytes_is_refused() {
        let data = [0.0; 12];
        let mut bytes = crate::npy_bytes(&data, &[2, 3, 2]).unwrap();
        bytes.extend_from_slice(&[0u8; 5]);
        let dir = std::env::temp_dir().join(format!("mom-cluster-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("trailing.npy");
        std::fs::write(&p, &bytes).unwrap();
        let e = ClusterSource::open(&p, FeatureSpace::Family)
            .unwrap_err()
            .to_string();
        assert!(e.contains("5 trailing bytes"), "{e}");
        bytes.truncate(bytes.len() - 5 - 8);
        std::fs::write(&p, &bytes).unwrap();
        let e = ClusterSource::open(&p, FeatureSpace::Family)
            .unwrap_err()
            .to_string();
        assert!(e.contains("truncated"), "{e}");
    }

    /// Issue 15: a value beyond the f32 range was reported by the segment matrix's internal index.
    /// Fixed in db9998b.
    #[test]
    fn value_beyond_the_f32_range_is_named_by_trajectory_knot_and_dimension() {
        let mut data: Vec<f64> = (0..2 * 3 * 2).map(f64::from).collect();
        data[(3 + 1) * 2] = 1e300; // trajectory 1, knot 1, dim 0
        let p = write("huge.npy", &data, &[2, 3, 2]);
        let e = ClusterSource::open(&p, FeatureSpace::Family)
            .unwrap()
            .load()
            .unwrap_err()
            .to_string();
        assert!(e.contains("trajectory 1, knot 1, dimension 0"), "{e}");
        assert!(e.contains("f32"), "{e}");
    }

    #[test]
    fn shapes_are_checked() {
        let p = write("2d.npy", &[0.0; 6], &[2, 3]);
        assert!(
            ClusterSource::open(&p, FeatureSpace::Family)
                .unwrap_err()
                .to_string()
                .contains("3-D")
        );
        let p = write("one.npy", &[0.0; 6], &[1, 3, 2]);
        assert!(
            ClusterSource::open(&p, FeatureSpace::Family)
                .unwrap_err()
                .to_string()
                .contains("at least 2")
        );
        let p = write("so2.npy", &[0.0; 12], &[2, 3, 2]);
        assert!(
            !ClusterSource::open(&p, FeatureSpace::Family)
                .unwrap()
                .is_dataset()
        );
    }
}
