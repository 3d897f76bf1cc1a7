//! RRT-Connect (Kuffner and LaValle 2000) in a 3-D box, with shortcut smoothing and resampling by arc length.
//!
//! Edges are collision-checked at a fixed resolution (`edge_resolution`, default 0.05 m, finer than the
//! maze's 0.4 m capsule radius), so a returned path is free at every checked point; the planner is seeded and
//! bounded (`max_samples`), and reports why it failed instead of looping.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Planner settings.
#[derive(Debug, Clone, PartialEq)]
pub struct RrtParams {
    /// Lower corner of the sampling box.
    pub lower: [f64; 3],
    /// Upper corner of the sampling box.
    pub upper: [f64; 3],
    /// Longest edge added per extension (m).
    pub step: f64,
    /// Spacing of collision checks along edges (m).
    pub edge_resolution: f64,
    /// Samples before giving up.
    pub max_samples: usize,
    /// Random shortcut attempts after a path is found.
    pub shortcut_attempts: usize,
}

impl Default for RrtParams {
    fn default() -> Self {
        Self {
            lower: [-4.0; 3],
            upper: [4.0; 3],
            step: 0.4,
            edge_resolution: 0.05,
            max_samples: 20_000,
            shortcut_attempts: 200,
        }
    }
}

/// Why planning failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanFailure {
    /// The start is in collision.
    StartInCollision,
    /// The goal is in collision.
    GoalInCollision,
    /// No path within the sample budget.
    BudgetExhausted,
    /// The settings are unusable (non-positive step or resolution, empty box).
    InvalidParams,
}

impl std::fmt::Display for PlanFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::StartInCollision => "the start is in collision",
            Self::GoalInCollision => "the goal is in collision",
            Self::BudgetExhausted => "no path found within the planner's sample budget",
            Self::InvalidParams => "invalid planner settings",
        })
    }
}

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn lerp(a: &[f64; 3], b: &[f64; 3], t: f64) -> [f64; 3] {
    std::array::from_fn(|i| a[i] + t * (b[i] - a[i]))
}

/// Whether the straight edge from `a` to `b` is free at every `resolution` step (end points included).
pub fn edge_free(
    a: &[f64; 3],
    b: &[f64; 3],
    resolution: f64,
    is_free: &dyn Fn(&[f64; 3]) -> bool,
) -> bool {
    let n = (dist(a, b) / resolution).ceil().max(1.0) as usize;
    (0..=n).all(|i| is_free(&lerp(a, b, i as f64 / n as f64)))
}

struct Tree {
    nodes: Vec<[f64; 3]>,
    parent: Vec<usize>,
}

impl Tree {
    fn new(root: [f64; 3]) -> Self {
        Self {
            nodes: vec![root],
            parent: vec![0],
        }
    }

    fn nearest(&self, q: &[f64; 3]) -> usize {
        let mut best = (0, f64::INFINITY);
        for (i, n) in self.nodes.iter().enumerate() {
            let d = dist(n, q);
            if d < best.1 {
                best = (i, d);
            }
        }
        best.0
    }

    fn path_to_root(&self, mut i: usize) -> Vec<[f64; 3]> {
        let mut path = vec![self.nodes[i]];
        while i != 0 {
            i = self.parent[i];
            path.push(self.nodes[i]);
        }
        path
    }
}

enum Extend {
    Reached(usize),
    Advanced(usize),
    Trapped,
}

fn extend(
    tree: &mut Tree,
    q: &[f64; 3],
    p: &RrtParams,
    is_free: &dyn Fn(&[f64; 3]) -> bool,
) -> Extend {
    let near = tree.nearest(q);
    let from = tree.nodes[near];
    let d = dist(&from, q);
    let (to, reached) = if d <= p.step {
        (*q, true)
    } else {
        (lerp(&from, q, p.step / d), false)
    };
    if !edge_free(&from, &to, p.edge_resolution, is_free) {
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
    tree: &mut Tree,
    q: &[f64; 3],
    p: &RrtParams,
    is_free: &dyn Fn(&[f64; 3]) -> bool,
) -> Option<usize> {
    loop {
        match extend(tree, q, p, is_free) {
            Extend::Reached(id) => return Some(id),
            Extend::Advanced(_) => {}
            Extend::Trapped => return None,
        }
    }
}

/// Plans a collision-free polyline from `start` to `goal`.
///
/// # Errors
/// [`PlanFailure`] saying why no path was returned.
pub fn rrt_connect(
    start: [f64; 3],
    goal: [f64; 3],
    is_free: &dyn Fn(&[f64; 3]) -> bool,
    p: &RrtParams,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<[f64; 3]>, PlanFailure> {
    if !(p.step > 0.0 && p.edge_resolution > 0.0) || (0..3).any(|i| !(p.lower[i] < p.upper[i])) {
        return Err(PlanFailure::InvalidParams);
    }
    if !is_free(&start) {
        return Err(PlanFailure::StartInCollision);
    }
    if !is_free(&goal) {
        return Err(PlanFailure::GoalInCollision);
    }
    if edge_free(&start, &goal, p.edge_resolution, is_free) {
        return Ok(vec![start, goal]);
    }
    let mut a = Tree::new(start);
    let mut b = Tree::new(goal);
    let mut a_is_start = true;
    for _ in 0..p.max_samples {
        let q: [f64; 3] = std::array::from_fn(|i| rng.random_range(p.lower[i]..p.upper[i]));
        let new = match extend(&mut a, &q, p, is_free) {
            Extend::Reached(id) | Extend::Advanced(id) => id,
            Extend::Trapped => {
                std::mem::swap(&mut a, &mut b);
                a_is_start = !a_is_start;
                continue;
            }
        };
        let target = a.nodes[new];
        if let Some(joint) = connect(&mut b, &target, p, is_free) {
            let mut from_a = a.path_to_root(new);
            from_a.reverse();
            let from_b = b.path_to_root(joint);
            // from_a ends at the meeting point, from_b starts at it.
            from_a.extend_from_slice(&from_b[1..]);
            if !a_is_start {
                from_a.reverse();
            }
            return Ok(from_a);
        }
        std::mem::swap(&mut a, &mut b);
        a_is_start = !a_is_start;
    }
    Err(PlanFailure::BudgetExhausted)
}

/// Random shortcutting: replaces the part of the path between two random points by a straight edge when that
/// edge is free.
pub fn shortcut(
    path: &[[f64; 3]],
    is_free: &dyn Fn(&[f64; 3]) -> bool,
    p: &RrtParams,
    rng: &mut ChaCha8Rng,
) -> Vec<[f64; 3]> {
    let mut path = path.to_vec();
    for _ in 0..p.shortcut_attempts {
        if path.len() < 3 {
            break;
        }
        let i = rng.random_range(0..path.len() - 2);
        let j = rng.random_range(i + 2..path.len());
        if edge_free(&path[i], &path[j], p.edge_resolution, is_free) {
            path.drain(i + 1..j);
        }
    }
    path
}

/// `n` points equally spaced by arc length along the polyline (first and last kept).
pub fn resample(path: &[[f64; 3]], n: usize) -> Vec<[f64; 3]> {
    if path.len() < 2 || n < 2 {
        return vec![path.first().copied().unwrap_or([0.0; 3]); n];
    }
    let mut cum = vec![0.0];
    for w in path.windows(2) {
        cum.push(cum[cum.len() - 1] + dist(&w[0], &w[1]));
    }
    let total = cum[cum.len() - 1];
    let mut out = Vec::with_capacity(n);
    let mut seg = 0;
    for k in 0..n {
        let s = total * k as f64 / (n - 1) as f64;
        while seg + 2 < cum.len() && cum[seg + 1] < s {
            seg += 1;
        }
        let len = cum[seg + 1] - cum[seg];
        let t = if len > 0.0 {
            ((s - cum[seg]) / len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push(lerp(&path[seg], &path[seg + 1], t));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// A wall at x = 0 with a hole at |y| < 0.5, |z| < 0.5.
    fn wall(q: &[f64; 3]) -> bool {
        !(q[0].abs() < 0.2 && (q[1].abs() > 0.5 || q[2].abs() > 0.5))
    }

    #[test]
    fn finds_the_hole_and_the_path_is_free() {
        let p = RrtParams {
            lower: [-2.0; 3],
            upper: [2.0; 3],
            ..RrtParams::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let path = rrt_connect([-1.5, 1.5, 1.5], [1.5, -1.5, -1.5], &wall, &p, &mut rng).unwrap();
        assert_eq!(path[0], [-1.5, 1.5, 1.5]);
        assert_eq!(*path.last().unwrap(), [1.5, -1.5, -1.5]);
        let smooth = shortcut(&path, &wall, &p, &mut rng);
        let dense = resample(&smooth, 50);
        assert_eq!(dense.len(), 50);
        for w in smooth.windows(2) {
            assert!(edge_free(&w[0], &w[1], 0.01, &wall));
        }
        for w in dense.windows(2) {
            assert!(edge_free(&w[0], &w[1], 0.01, &wall));
        }
    }

    #[test]
    fn failures_are_reported() {
        let p = RrtParams {
            max_samples: 50,
            ..RrtParams::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let blocked = |q: &[f64; 3]| q[0].abs() > 0.2;
        assert_eq!(
            rrt_connect([-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], &blocked, &p, &mut rng),
            Err(PlanFailure::BudgetExhausted)
        );
        assert_eq!(
            rrt_connect([0.0; 3], [1.0, 0.0, 0.0], &blocked, &p, &mut rng),
            Err(PlanFailure::StartInCollision)
        );
        assert_eq!(
            rrt_connect([1.0, 0.0, 0.0], [0.1, 0.0, 0.0], &blocked, &p, &mut rng),
            Err(PlanFailure::GoalInCollision)
        );
    }

    #[test]
    fn resample_is_uniform_in_arc_length() {
        let path = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 3.0, 0.0]];
        let r = resample(&path, 5);
        for w in r.windows(2) {
            assert!((dist(&w[0], &w[1]) - 1.0).abs() < 1e-12);
        }
    }
}
