//! Box bounds on the controls of a knot.

use nalgebra::DVector;

use crate::OcpError;

/// Element-wise bounds `lower <= u <= upper`, checked at construction (no NaN, `lower <= upper`).
///
/// Infinite entries are allowed and mean "unbounded" in that direction.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlBounds {
    lower: DVector<f64>,
    upper: DVector<f64>,
}

impl ControlBounds {
    /// Checked bounds.
    ///
    /// # Errors
    /// [`OcpError::Dimension`] if the lengths differ, [`OcpError::InvalidBounds`] if an entry is NaN or
    /// `lower > upper`.
    pub fn new(lower: DVector<f64>, upper: DVector<f64>) -> Result<Self, OcpError> {
        if lower.len() != upper.len() {
            return Err(OcpError::Dimension {
                what: "upper bound".into(),
                expected: lower.len(),
                got: upper.len(),
            });
        }
        for (index, (&lo, &hi)) in lower.iter().zip(upper.iter()).enumerate() {
            // `!(lo <= hi)` also rejects NaN.
            if !(lo <= hi) {
                return Err(OcpError::InvalidBounds {
                    index,
                    lower: lo,
                    upper: hi,
                });
            }
        }
        Ok(Self { lower, upper })
    }

    /// The same scalar bounds on every one of `nu` controls.
    ///
    /// # Errors
    /// As [`ControlBounds::new`].
    pub fn uniform(nu: usize, lower: f64, upper: f64) -> Result<Self, OcpError> {
        Self::new(
            DVector::from_element(nu, lower),
            DVector::from_element(nu, upper),
        )
    }

    /// Lower bounds.
    pub fn lower(&self) -> &DVector<f64> {
        &self.lower
    }

    /// Upper bounds.
    pub fn upper(&self) -> &DVector<f64> {
        &self.upper
    }

    /// Number of bounded controls.
    pub fn len(&self) -> usize {
        self.lower.len()
    }

    /// True when there are no controls.
    pub fn is_empty(&self) -> bool {
        self.lower.is_empty()
    }

    /// Whether the bounds restrict anything: some lower and some upper entry are finite (Crocoddyl's
    /// `has_control_limits`).
    pub fn is_active(&self) -> bool {
        self.lower.iter().any(|v| v.is_finite()) && self.upper.iter().any(|v| v.is_finite())
    }

    /// Clamps `u` into the box in place.
    pub fn clamp(&self, u: &mut DVector<f64>) {
        for ((v, &lo), &hi) in u.iter_mut().zip(self.lower.iter()).zip(self.upper.iter()) {
            *v = v.max(lo).min(hi);
        }
    }
}
