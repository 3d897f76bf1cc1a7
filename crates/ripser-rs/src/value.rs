//! The scalar type the engine computes in (`f32` like Ripser, or `f64`).

/// A non-negative, finite filtration value.
pub(crate) trait Value:
    Copy + PartialOrd + PartialEq + Send + Sync + std::fmt::Debug + 'static
{
    /// Zero.
    const ZERO: Self;
    /// Positive infinity.
    const INFINITY: Self;
    /// The working-heap entry for keys of this type (16 bytes for `f32`).
    type Entry: crate::heap_entry::HeapEntry;
    /// Widening to `f64`.
    fn to_f64(self) -> f64;
    /// A key whose integer order equals the numeric order on non-negative non-NaN values
    /// (with -0.0 normalised away beforehand).
    fn key(self) -> u64;
    /// Inverse of [`Value::key`].
    fn from_key(k: u64) -> Self;
    /// Largest value of this type that is `<= x` (for thresholds given in `f64`).
    fn floor_from_f64(x: f64) -> Self;
    /// Maximum.
    #[inline]
    fn vmax(self, o: Self) -> Self {
        if o > self { o } else { self }
    }
}

impl Value for f32 {
    type Entry = crate::heap_entry::Packed32;
    const ZERO: Self = 0.0;
    const INFINITY: Self = f32::INFINITY;
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline]
    fn key(self) -> u64 {
        u64::from(self.to_bits())
    }
    #[inline]
    fn from_key(k: u64) -> Self {
        f32::from_bits(k as u32)
    }
    fn floor_from_f64(x: f64) -> Self {
        let y = x as f32;
        if f64::from(y) > x { y.next_down() } else { y }
    }
}

impl Value for f64 {
    type Entry = crate::heap_entry::Wide;
    const ZERO: Self = 0.0;
    const INFINITY: Self = f64::INFINITY;
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline]
    fn key(self) -> u64 {
        self.to_bits()
    }
    #[inline]
    fn from_key(k: u64) -> Self {
        f64::from_bits(k)
    }
    fn floor_from_f64(x: f64) -> Self {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_is_monotone() {
        let xs = [0.0f32, 1e-30, 0.5, 1.0, 1.5, 3e20, f32::INFINITY];
        for w in xs.windows(2) {
            assert!(w[0].key() < w[1].key());
        }
        let ys = [0.0f64, 1e-300, 0.5, 1.0, 2.0, f64::INFINITY];
        for w in ys.windows(2) {
            assert!(w[0].key() < w[1].key());
        }
    }

    #[test]
    fn floor_threshold() {
        let t = 0.1f64;
        let f = f32::floor_from_f64(t);
        assert!(f64::from(f) <= t);
        assert!(f64::from(f.next_up()) > t);
        assert_eq!(f32::floor_from_f64(0.5), 0.5);
        assert_eq!(f32::from_key(1.25f32.key()), 1.25);
    }
}
