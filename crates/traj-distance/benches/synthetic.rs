//! Synthetic trajectories shaped like the quadrotor dataset: random starts, one shared goal, three routes.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `n x t x 3` trajectories (C order): quadratic Bézier curves from a random start to the goal (5, 0, 1) via one
/// of three noisy waypoints.
pub fn quadrotor_like(n: usize, t: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let goal = [5.0, 0.0, 1.0];
    let ways = [[2.5, -1.5, 1.0], [2.5, 0.0, 2.0], [2.5, 1.5, 1.0]];
    let mut out = Vec::with_capacity(n * t * 3);
    for i in 0..n {
        let s = [
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(0.0..0.5),
        ];
        let w0 = ways[i % 3];
        let w = [
            w0[0] + rng.random_range(-0.3..0.3),
            w0[1] + rng.random_range(-0.3..0.3),
            w0[2] + rng.random_range(-0.3..0.3),
        ];
        for k in 0..t {
            let u = k as f64 / (t - 1) as f64;
            for c in 0..3 {
                out.push(
                    (1.0 - u) * (1.0 - u) * s[c] + 2.0 * u * (1.0 - u) * w[c] + u * u * goal[c],
                );
            }
        }
    }
    out
}
