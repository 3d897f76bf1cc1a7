//! A minimal dense row-major matrix of samples (one row per sample).

use serde::{Deserialize, Serialize};

use crate::error::{MoeError, check_finite, check_len};

/// Dense row-major `rows x cols` matrix of finite `f64`; one row per sample.
///
/// Every constructor rejects NaN and infinite entries, so models never see them.
///
/// A decoded matrix (a model file's) goes through the same checks as [`Matrix::new`]: its shape must
/// match its data and every entry must be finite.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "MatrixData")]
pub struct Matrix {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

/// The serialised form of a [`Matrix`], checked into one by [`Matrix::new`].
#[derive(Deserialize)]
struct MatrixData {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl TryFrom<MatrixData> for Matrix {
    type Error = MoeError;
    fn try_from(m: MatrixData) -> Result<Self, MoeError> {
        Self::new(m.rows, m.cols, m.data)
    }
}

impl Matrix {
    /// Wrap row-major `data` of length `rows * cols`.
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] if the length is wrong, [`MoeError::NonFinite`] naming the
    /// first NaN/inf entry.
    pub fn new(rows: usize, cols: usize, data: Vec<f64>) -> Result<Self, MoeError> {
        let expected = rows.checked_mul(cols).ok_or(MoeError::InvalidParam {
            name: "rows * cols",
            reason: "overflows usize".into(),
        })?;
        check_len("matrix data length", expected, data.len())?;
        check_finite("matrix", &data, cols)?;
        Ok(Self { rows, cols, data })
    }

    /// Build from a slice of equally long rows.
    ///
    /// # Errors
    /// [`MoeError::EmptyDataset`] for no rows, [`MoeError::DimensionMismatch`] for ragged rows,
    /// [`MoeError::NonFinite`] for NaN/inf entries.
    pub fn from_rows<R: AsRef<[f64]>>(rows: &[R]) -> Result<Self, MoeError> {
        let first = rows
            .first()
            .ok_or(MoeError::EmptyDataset { what: "no rows" })?;
        let cols = first.as_ref().len();
        let mut data = Vec::with_capacity(rows.len() * cols);
        for r in rows {
            check_len("row length", cols, r.as_ref().len())?;
            data.extend_from_slice(r.as_ref());
        }
        Self::new(rows.len(), cols, data)
    }

    /// A matrix of zeros.
    pub fn zeros(rows: usize, cols: usize) -> Self {
        Self {
            rows,
            cols,
            data: vec![0.0; rows * cols],
        }
    }

    /// Number of rows (samples).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns (features).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Row-major entries.
    pub fn as_slice(&self) -> &[f64] {
        &self.data
    }

    /// Consume into the row-major entries.
    pub fn into_vec(self) -> Vec<f64> {
        self.data
    }

    /// Row `i`, or `None` if out of range.
    pub fn row(&self, i: usize) -> Option<&[f64]> {
        if i < self.rows {
            Some(&self.data[i * self.cols..(i + 1) * self.cols])
        } else {
            None
        }
    }

    /// Iterator over the rows.
    pub fn iter_rows(&self) -> impl ExactSizeIterator<Item = &[f64]> + '_ {
        let c = self.cols;
        (0..self.rows).map(move |i| &self.data[i * c..(i + 1) * c])
    }

    /// The rows listed in `indices`, in that order.
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] if an index is out of range.
    pub fn select_rows(&self, indices: &[usize]) -> Result<Self, MoeError> {
        let mut data = Vec::with_capacity(indices.len() * self.cols);
        for &i in indices {
            let r = self.row(i).ok_or(MoeError::DimensionMismatch {
                what: "row index (expected < rows)",
                expected: self.rows,
                got: i,
            })?;
            data.extend_from_slice(r);
        }
        Ok(Self {
            rows: indices.len(),
            cols: self.cols,
            data,
        })
    }

    /// Columns `range.start..range.end` of every row (e.g. the state part of a state+control target).
    ///
    /// # Errors
    /// [`MoeError::DimensionMismatch`] if the range is reversed or exceeds the column count.
    pub fn select_columns(&self, range: std::ops::Range<usize>) -> Result<Self, MoeError> {
        if range.start > range.end || range.end > self.cols {
            return Err(MoeError::DimensionMismatch {
                what: "column range end (expected <= cols)",
                expected: self.cols,
                got: range.end,
            });
        }
        let w = range.end - range.start;
        let mut data = Vec::with_capacity(self.rows * w);
        for r in self.iter_rows() {
            data.extend_from_slice(&r[range.clone()]);
        }
        Ok(Self {
            rows: self.rows,
            cols: w,
            data,
        })
    }

    /// Row-major entries, mutable (crate-internal: callers could break finiteness).
    pub(crate) fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.data
    }

    /// Wrap without checks (crate-internal; `data` must be finite and of the right length).
    pub(crate) fn from_raw(rows: usize, cols: usize, data: Vec<f64>) -> Self {
        debug_assert_eq!(data.len(), rows * cols);
        Self { rows, cols, data }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_nan_with_position() {
        let err = Matrix::new(2, 2, vec![1.0, 2.0, 3.0, f64::NAN]).unwrap_err();
        assert!(
            matches!(err, MoeError::NonFinite { row: 1, col: 1, .. }),
            "{err}"
        );
    }

    #[test]
    fn rejects_wrong_length_and_ragged_rows() {
        assert!(matches!(
            Matrix::new(2, 2, vec![1.0; 3]),
            Err(MoeError::DimensionMismatch {
                expected: 4,
                got: 3,
                ..
            })
        ));
        let rows: Vec<Vec<f64>> = vec![vec![1.0, 2.0], vec![1.0]];
        assert!(matches!(
            Matrix::from_rows(&rows),
            Err(MoeError::DimensionMismatch { .. })
        ));
        let none: Vec<Vec<f64>> = vec![];
        assert!(matches!(
            Matrix::from_rows(&none),
            Err(MoeError::EmptyDataset { .. })
        ));
    }

    #[test]
    fn select_rows_and_columns() {
        let m = Matrix::from_rows(&[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]).unwrap();
        let r = m.select_rows(&[1, 0, 1]).unwrap();
        assert_eq!(r.as_slice(), &[4.0, 5.0, 6.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let c = m.select_columns(1..3).unwrap();
        assert_eq!(c.as_slice(), &[2.0, 3.0, 5.0, 6.0]);
        assert!(m.select_columns(2..4).is_err());
        assert!(m.select_rows(&[2]).is_err());
        assert_eq!(m.iter_rows().count(), 2);
    }
}
