//! RRT-Connect (Kuffner and LaValle 2000) in any configuration space, with shortcut smoothing and
//! resampling by arc length: the joint-space planner of the humanoid reaching family.
//!
//! The 3-D planner of the quadrotor maze ([`crate::rrt_connect`]) is left as it is (its outputs are part
//! of that family's data); this one is its generalisation to `N` dimensions:
//!
//! - **bounds** `lower <= q <= upper` per dimension, sampled uniformly;
//! - **a weighted metric** `d(a, b) = sqrt(sum_i w_i (a_i - b_i)^2)` for nearest neighbours, the extension
//!   step and arc length (weights 1: Euclidean);
//! - **per-dimension resolution** for edge checks: the edge from `a` to `b` is checked at
//!   `n = ceil(max_i |b_i - a_i| / resolution_i)` equal steps (end points included), so no coordinate moves
//!   more than its resolution between two checks;
//! - **a validity closure** `is_free(q) -> bool` (joint limits, collisions, anything).
//!
//! Everything random draws from the caller's seeded [`ChaCha8Rng`]; the planner is bounded
//! ([`JointRrtParams::max_samples`]) and reports why it failed.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use crate::MomError;
use crate::rrt_connect::PlanFailure;

/// Settings of the joint-space planner.
#[derive(Debug, Clone, PartialEq)]
pub struct JointRrtParams {
    /// Lower bound of each dimension (sampling box).
    pub lower: Vec<f64>,
    /// Upper bound of each dimension.
    pub upper: Vec<f64>,
    /// Metric weight of each dimension (positive).
    pub weights: Vec<f64>,
    /// Largest edge added per extension, in the metric.
    pub step: f64,
    /// Edge-check spacing of each dimension (positive).
    pub resolution: Vec<f64>,
    /// Samples before giving up.
    pub max_samples: usize,
    /// Random shortcut attempts in [`JointRrt::shortcut`].
    pub shortcut_attempts: usize,
}

impl JointRrtParams {
    /// Settings for the box `lower..upper`: unit weights, the same `resolution` in every dimension, a step
    /// of ten resolutions, 20 000 samples and 200 shortcut attempts.
    pub fn uniform(lower: Vec<f64>, upper: Vec<f64>, resolution: f64) -> Self {
        let n = lower.len();
        Self {
            lower,
            upper,
            weights: vec![1.0; n],
            step: 10.0 * resolution,
            resolution: vec![resolution; n],
            max_samples: 20_000,
            shortcut_attempts: 200,
        }
    }
}

/// The joint-space RRT-Connect planner, its settings checked.
#[derive(Debug, Clone, PartialEq)]
pub struct JointRrt {
    p: JointRrtParams,
}

struct Tree {
    nodes: Vec<Vec<f64>>,
    parent: Vec<usize>,
}

enum Extend {
    Reached(usize),
    Advanced(usize),
    Trapped,
}

impl JointRrt {
    /// A planner with these settings.
    ///
    /// # Errors
    /// [`MomError::InvalidParam`] for bounds, weights or resolutions of different lengths (or none), an
    /// empty or non-finite box (`lower < upper` in every dimension), non-positive weights, resolutions or
    /// step.
    pub fn new(params: JointRrtParams) -> Result<Self, MomError> {
        let n = params.lower.len();
        let bad = |name: &'static str, reason: String| MomError::InvalidParam { name, reason };
        if n == 0 {
            return Err(bad(
                "lower",
                "the space needs at least one dimension".into(),
            ));
        }
        for (name, len) in [
            ("upper", params.upper.len()),
            ("weights", params.weights.len()),
            ("resolution", params.resolution.len()),
        ] {
            if len != n {
                return Err(bad(name, format!("has {len} entries, lower has {n}")));
            }
        }
        for i in 0..n {
            let (lo, hi) = (params.lower[i], params.upper[i]);
            if !(lo < hi && lo.is_finite() && hi.is_finite()) {
                return Err(bad(
                    "lower",
                    format!("dimension {i}: need finite lower < upper, got {lo}..{hi}"),
                ));
            }
            if !(params.weights[i] > 0.0 && params.weights[i].is_finite()) {
                return Err(bad("weights", format!("dimension {i} must be positive")));
            }
            if !(params.resolution[i] > 0.0 && params.resolution[i].is_finite()) {
                return Err(bad("resolution", format!("dimension {i} must be positive")));
            }
        }
        if !(params.step > 0.0 && params.step.is_finite()) {
            return Err(bad(
                "step",
                format!("must be positive, got {}", params.step),
            ));
        }
        Ok(Self { p: params })
    }

    /// The settings.
    pub fn params(&self) -> &JointRrtParams {
        &self.p
    }

    /// The dimension of the space.
    pub fn dim(&self) -> usize {
        self.p.lower.len()
    }

    /// The weighted distance `sqrt(sum_i w_i (a_i - b_i)^2)`.
    pub fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .zip(&self.p.weights)
            .map(|((x, y), w)| w * (x - y) * (x - y))
            .sum::<f64>()
            .sqrt()
    }

    /// The length of a polyline in the metric.
    pub fn path_length(&self, path: &[Vec<f64>]) -> f64 {
        path.windows(2).map(|w| self.distance(&w[0], &w[1])).sum()
    }

    /// Whether the straight edge from `a` to `b` is free at every check (see the module documentation;
    /// end points included).
    pub fn edge_free(&self, a: &[f64], b: &[f64], is_free: &mut dyn FnMut(&[f64]) -> bool) -> bool {
        let n = a
            .iter()
            .zip(b)
            .zip(&self.p.resolution)
            .map(|((x, y), r)| ((y - x).abs() / r).ceil())
            .fold(1.0_f64, f64::max) as usize;
        let mut q = vec![0.0; a.len()];
        (0..=n).all(|k| {
            lerp_into(a, b, k as f64 / n as f64, &mut q);
            is_free(&q)
        })
    }

    fn check_point(&self, what: &'static str, q: &[f64]) -> Result<(), MomError> {
        if q.len() != self.dim() {
            return Err(MomError::ShapeMismatch {
                what,
                expected: self.dim(),
                got: q.len(),
            });
        }
        if q.iter().any(|v| !v.is_finite()) {
            return Err(MomError::InvalidParam {
                name: what,
                reason: "must be finite".into(),
            });
        }
        Ok(())
    }

    /// Plans a polyline from `start` to `goal` whose every edge passes [`JointRrt::edge_free`]: the straight
    /// edge if it is free, else RRT-Connect (two trees, one extended towards a uniform sample, the other
    /// connected greedily to the new node, swapped each round).
    ///
    /// # Errors
    /// - [`MomError::ShapeMismatch`] or [`MomError::InvalidParam`] for a start or goal of the wrong length
    ///   or with non-finite entries.
    /// - [`MomError::JointPlanning`] naming the failure: the start or goal is not free, or no path was found
    ///   within the sample budget.
    pub fn plan(
        &self,
        start: &[f64],
        goal: &[f64],
        is_free: &mut dyn FnMut(&[f64]) -> bool,
        rng: &mut ChaCha8Rng,
    ) -> Result<Vec<Vec<f64>>, MomError> {
        self.check_point("start", start)?;
        self.check_point("goal", goal)?;
        if !is_free(start) {
            return Err(MomError::JointPlanning(PlanFailure::StartInCollision));
        }
        if !is_free(goal) {
            return Err(MomError::JointPlanning(PlanFailure::GoalInCollision));
        }
        if self.edge_free(start, goal, is_free) {
            return Ok(vec![start.to_vec(), goal.to_vec()]);
        }
        let mut a = Tree::new(start.to_vec());
        let mut b = Tree::new(goal.to_vec());
        let mut a_is_start = true;
        for _ in 0..self.p.max_samples {
            let q: Vec<f64> = (0..self.dim())
                .map(|i| rng.random_range(self.p.lower[i]..self.p.upper[i]))
                .collect();
            let new = match self.extend(&mut a, &q, is_free) {
                Extend::Reached(id) | Extend::Advanced(id) => id,
                Extend::Trapped => {
                    std::mem::swap(&mut a, &mut b);
                    a_is_start = !a_is_start;
                    continue;
                }
            };
            let target = a.nodes[new].clone();
            if let Some(joint) = self.connect(&mut b, &target, is_free) {
                let mut from_a = a.path_to_root(new);
                from_a.reverse();
                let from_b = b.path_to_root(joint);
                // from_a ends at the meeting point, from_b starts at it.
                from_a.extend(from_b.into_iter().skip(1));
                if !a_is_start {
                    from_a.reverse();
                }
                return Ok(from_a);
            }
            std::mem::swap(&mut a, &mut b);
            a_is_start = !a_is_start;
        }
        Err(MomError::JointPlanning(PlanFailure::BudgetExhausted))
    }

    fn extend(
        &self,
        tree: &mut Tree,
        q: &[f64],
        is_free: &mut dyn FnMut(&[f64]) -> bool,
    ) -> Extend {
        let near = tree.nearest(q, self);
        let from = &tree.nodes[near];
        let d = self.distance(from, q);
        let (to, reached) = if d <= self.p.step {
            (q.to_vec(), true)
        } else {
            let mut to = vec![0.0; q.len()];
            lerp_into(from, q, self.p.step / d, &mut to);
            (to, false)
        };
        if !self.edge_free(from, &to, is_free) {
            return Extend::Trapped;
        }
        tree.nodes.push(to);
        tree.parent.push(near);
        let id = tree.nodes.len() - 1;
        if reached {
            Extend::Reached(id)
        } else {
            Extend::Advanced(id)
        }
    }

    fn connect(
        &self,
        tree: &mut Tree,
        q: &[f64],
        is_free: &mut dyn FnMut(&[f64]) -> bool,
    ) -> Option<usize> {
        loop {
            match self.extend(tree, q, is_free) {
                Extend::Reached(id) => return Some(id),
                Extend::Advanced(_) => {}
                Extend::Trapped => return None,
            }
        }
    }

    /// Random shortcutting: [`JointRrtParams::shortcut_attempts`] times, picks two vertices at least two
    /// apart and replaces the part of the path between them by the straight edge when that edge is free.
    /// The end points are kept; the result is never longer.
    pub fn shortcut(
        &self,
        path: &[Vec<f64>],
        is_free: &mut dyn FnMut(&[f64]) -> bool,
        rng: &mut ChaCha8Rng,
    ) -> Vec<Vec<f64>> {
        let mut path = path.to_vec();
        for _ in 0..self.p.shortcut_attempts {
            if path.len() < 3 {
                break;
            }
            let i = rng.random_range(0..path.len() - 2);
            let j = rng.random_range(i + 2..path.len());
            if self.edge_free(&path[i], &path[j], is_free) {
                path.drain(i + 1..j);
            }
        }
        path
    }

    /// `k` points equally spaced by arc length (in the metric) along the polyline, the first and last
    /// kept: the knots of a trajectory guess.
    ///
    /// # Errors
    /// [`MomError::InvalidParam`] for `k < 2` or an empty path; [`MomError::ShapeMismatch`] for a vertex of
    /// the wrong dimension.
    pub fn resample(&self, path: &[Vec<f64>], k: usize) -> Result<Vec<Vec<f64>>, MomError> {
        if k < 2 {
            return Err(MomError::InvalidParam {
                name: "k",
                reason: format!("need at least 2 knots, got {k}"),
            });
        }
        let Some(first) = path.first() else {
            return Err(MomError::InvalidParam {
                name: "path",
                reason: "is empty".into(),
            });
        };
        for v in path {
            if v.len() != self.dim() {
                return Err(MomError::ShapeMismatch {
                    what: "path vertex",
                    expected: self.dim(),
                    got: v.len(),
                });
            }
        }
        if path.len() < 2 {
            return Ok(vec![first.clone(); k]);
        }
        let mut cum = vec![0.0];
        for w in path.windows(2) {
            cum.push(cum[cum.len() - 1] + self.distance(&w[0], &w[1]));
        }
        let total = cum[cum.len() - 1];
        let mut out = Vec::with_capacity(k);
        let mut seg = 0;
        for i in 0..k {
            let s = total * i as f64 / (k - 1) as f64;
            while seg + 2 < cum.len() && cum[seg + 1] < s {
                seg += 1;
            }
            let len = cum[seg + 1] - cum[seg];
            let t = if len > 0.0 {
                ((s - cum[seg]) / len).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut q = vec![0.0; self.dim()];
            lerp_into(&path[seg], &path[seg + 1], t, &mut q);
            out.push(q);
        }
        // Exactly the end points, free of rounding.
        if let (Some(last), Some(end)) = (out.last_mut(), path.last()) {
            last.clone_from(end);
        }
        Ok(out)
    }
}

impl Tree {
    fn new(root: Vec<f64>) -> Self {
        Self {
            nodes: vec![root],
            parent: vec![0],
        }
    }

    fn nearest(&self, q: &[f64], rrt: &JointRrt) -> usize {
        let mut best = (0, f64::INFINITY);
        for (i, n) in self.nodes.iter().enumerate() {
            let d = rrt.distance(n, q);
            if d < best.1 {
                best = (i, d);
            }
        }
        best.0
    }

    fn path_to_root(&self, mut i: usize) -> Vec<Vec<f64>> {
        let mut path = vec![self.nodes[i].clone()];
        while i != 0 {
            i = self.parent[i];
            path.push(self.nodes[i].clone());
        }
        path
    }
}

fn lerp_into(a: &[f64], b: &[f64], t: f64, out: &mut [f64]) {
    for ((o, x), y) in out.iter_mut().zip(a).zip(b) {
        *o = x + t * (y - x);
    }
}
