//! Solver-specific numbers by name (argmin's key-value metrics): what one solver reports beyond what every
//! solver has.

use serde::ser::{Serialize, SerializeMap, Serializer};

/// The most metrics one report holds.
pub const MAX_METRICS: usize = 12;

/// Named values a solver reports with an iteration or a solution (`"preg"`, `"step"`, ...), in the order
/// it gave them; fixed capacity ([`MAX_METRICS`]) and `Copy`, so reporting allocates nothing. A solver
/// documents its names and may offer a typed view of them (boxfddp's `DdpIteration`, `DdpStats`).
///
/// ```
/// use ocp_core::Metrics;
/// let m = Metrics::new().with("preg", 1e-9).with("step", 0.5);
/// assert_eq!(m.get("step"), Some(0.5));
/// assert_eq!(m.get("gap"), None);
/// assert_eq!(m.iter().map(|(k, _)| k).collect::<Vec<_>>(), ["preg", "step"]);
/// ```
#[derive(Clone, Copy)]
pub struct Metrics {
    entries: [(&'static str, f64); MAX_METRICS],
    len: usize,
}

impl Metrics {
    /// No metrics.
    pub const fn new() -> Self {
        Self {
            entries: [("", 0.0); MAX_METRICS],
            len: 0,
        }
    }

    /// These metrics and `name = value` (replacing an earlier value of `name`). Beyond [`MAX_METRICS`]
    /// distinct names the value is dropped: a solver's set of names is fixed, and its tests see them all.
    #[must_use]
    pub fn with(mut self, name: &'static str, value: f64) -> Self {
        self.set(name, value);
        self
    }

    /// Sets `name = value` (see [`Metrics::with`]).
    pub fn set(&mut self, name: &'static str, value: f64) {
        if let Some(e) = self.entries[..self.len].iter_mut().find(|e| e.0 == name) {
            e.1 = value;
        } else if self.len < MAX_METRICS {
            self.entries[self.len] = (name, value);
            self.len += 1;
        }
    }

    /// The value of `name`, if reported.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.entries[..self.len]
            .iter()
            .find(|e| e.0 == name)
            .map(|e| e.1)
    }

    /// The value of `name`, or NaN when not reported.
    pub fn get_or_nan(&self, name: &str) -> f64 {
        self.get(name).unwrap_or(f64::NAN)
    }

    /// `(name, value)` in the order given.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        self.entries[..self.len].iter().copied()
    }

    /// Number of metrics.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

impl Default for Metrics {
    fn default() -> Self {
        Self::new()
    }
}

impl PartialEq for Metrics {
    /// The same names with the same values in the same order.
    fn eq(&self, other: &Self) -> bool {
        self.len == other.len && self.iter().zip(other.iter()).all(|(a, b)| a == b)
    }
}

impl std::fmt::Debug for Metrics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_map().entries(self.iter()).finish()
    }
}

impl Serialize for Metrics {
    /// A map from name to value.
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.len))?;
        for (k, v) in self.iter() {
            m.serialize_entry(k, &v)?;
        }
        m.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_given_twice_keeps_its_place_and_the_last_value() {
        let m = Metrics::new().with("a", 1.0).with("b", 2.0).with("a", 3.0);
        assert_eq!(m.iter().collect::<Vec<_>>(), [("a", 3.0), ("b", 2.0)]);
        assert_eq!(m.len(), 2);
        assert!(m.get_or_nan("c").is_nan());
    }

    #[test]
    fn names_beyond_the_capacity_are_dropped() {
        const NAMES: [&str; MAX_METRICS + 2] = [
            "a", "b", "c", "d", "e", "f", "g", "h", "i", "j", "k", "l", "m", "n",
        ];
        let mut m = Metrics::new();
        for (i, n) in NAMES.iter().enumerate() {
            m.set(n, i as f64);
        }
        assert_eq!(m.len(), MAX_METRICS);
        assert_eq!(m.get("l"), Some(11.0));
        assert_eq!(m.get("m"), None);
        // An existing name can still be updated when full.
        m.set("a", -1.0);
        assert_eq!(m.get("a"), Some(-1.0));
    }

    #[test]
    fn equality_is_by_names_values_and_order() {
        let a = Metrics::new().with("x", 1.0).with("y", 2.0);
        assert_eq!(a, Metrics::new().with("x", 1.0).with("y", 2.0));
        assert_ne!(a, Metrics::new().with("y", 2.0).with("x", 1.0));
        assert_ne!(a, Metrics::new().with("x", 1.0));
        assert_eq!(Metrics::default(), Metrics::new());
    }

    #[test]
    fn serialises_as_a_map() {
        let m = Metrics::new().with("preg", 0.5).with("step", 1.0);
        assert_eq!(
            serde_json::to_string(&m).unwrap(),
            r#"{"preg":0.5,"step":1.0}"#
        );
    }
}
