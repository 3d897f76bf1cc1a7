//! Condensed lower-triangular storage of a symmetric matrix with zero diagonal.

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// A stored matrix element: `f32` (half the memory) or `f64`. Sealed.
pub trait Element:
    sealed::Sealed + Copy + Send + Sync + PartialOrd + Default + std::fmt::Debug + 'static
{
    /// Bytes per element.
    const BYTES: usize;
    /// Rounds an `f64` to this type (round to nearest for `f32`).
    fn from_f64(x: f64) -> Self;
    /// Widens to `f64` (exact).
    fn to_f64(self) -> f64;
}

impl Element for f32 {
    const BYTES: usize = 4;
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
}

impl Element for f64 {
    const BYTES: usize = 8;
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
}

/// A symmetric `n x n` matrix with zero diagonal, stored as its strict lower triangle in Ripser's
/// lower-distance order: entry `(i, j)` with `i > j` is at `i * (i - 1) / 2 + j` (row 1 holds `(1,0)`, row 2
/// holds `(2,0), (2,1)`, ...). This is exactly the `lower` slice Ripser-style libraries take.
///
/// ```
/// use traj_distance::CondensedMatrix;
/// let m = CondensedMatrix::<f32>::from_vec(3, vec![1.0, 2.0, 3.0]).unwrap();
/// assert_eq!(m.get(2, 1), 3.0);
/// assert_eq!(m.get(1, 2), 3.0);
/// assert_eq!(m.get(1, 1), 0.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct CondensedMatrix<F: Element> {
    n: usize,
    data: Vec<F>,
}

/// Length of the condensed storage of an `n x n` matrix, as `u128` (never overflows).
pub fn condensed_len(n: usize) -> u128 {
    let n = n as u128;
    if n < 2 { 0 } else { n * (n - 1) / 2 }
}

/// Position of `(i, j)`, `i > j`, in the condensed storage.
#[inline(always)]
pub fn condensed_index(i: usize, j: usize) -> usize {
    i * (i - 1) / 2 + j
}

impl<F: Element> CondensedMatrix<F> {
    /// Wraps a condensed vector of length `n (n - 1) / 2`; `None` if the length is wrong.
    pub fn from_vec(n: usize, data: Vec<F>) -> Option<Self> {
        (condensed_len(n) == data.len() as u128).then_some(Self { n, data })
    }

    /// Number of rows (and columns).
    pub fn n(&self) -> usize {
        self.n
    }

    /// Entry `(i, j)` (symmetric; zero on the diagonal). Panics if out of range.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> F {
        assert!(i < self.n && j < self.n, "index out of range");
        match i.cmp(&j) {
            std::cmp::Ordering::Greater => self.data[condensed_index(i, j)],
            std::cmp::Ordering::Less => self.data[condensed_index(j, i)],
            std::cmp::Ordering::Equal => F::default(),
        }
    }

    /// The condensed storage (Ripser's lower-distance order).
    pub fn as_slice(&self) -> &[F] {
        &self.data
    }

    /// Consumes the matrix, returning the condensed storage.
    pub fn into_vec(self) -> Vec<F> {
        self.data
    }

    /// Row `i` of the strict lower triangle: entries `(i, 0..i)`.
    pub fn row(&self, i: usize) -> &[F] {
        let start = if i == 0 { 0 } else { condensed_index(i, 0) };
        &self.data[start..start + i]
    }

    /// The dense row-major `n x n` matrix as `f64`.
    pub fn to_dense(&self) -> Vec<f64> {
        let n = self.n;
        let mut out = vec![0.0; n * n];
        for i in 1..n {
            for (j, v) in self.row(i).iter().enumerate() {
                out[i * n + j] = v.to_f64();
                out[j * n + i] = v.to_f64();
            }
        }
        out
    }
}

/// Splits condensed storage into its rows `(i, 0..i)` for `i = 0..n` (row 0 is empty).
pub(crate) fn split_rows<F>(data: &mut [F], n: usize) -> Vec<&mut [F]> {
    let mut rows = Vec::with_capacity(n);
    let mut rest = data;
    for i in 0..n {
        let (row, tail) = rest.split_at_mut(i);
        rows.push(row);
        rest = tail;
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_order_matches_ripser_lower() {
        let n = 5;
        let mut k = 0;
        for i in 1..n {
            for j in 0..i {
                assert_eq!(condensed_index(i, j), k);
                k += 1;
            }
        }
        assert_eq!(condensed_len(n), k as u128);
    }

    #[test]
    fn rows_and_dense() {
        let m = CondensedMatrix::<f64>::from_vec(4, (1..=6).map(f64::from).collect()).unwrap();
        assert_eq!(m.row(3), &[4.0, 5.0, 6.0]);
        let d = m.to_dense();
        assert_eq!(d[4 + 3 * 4 - 4], m.get(3, 0));
        assert_eq!(d[2 * 4 + 3], 6.0);
        assert!(CondensedMatrix::<f64>::from_vec(4, vec![0.0; 5]).is_none());
    }
}
