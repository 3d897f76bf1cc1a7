//! `cargo xtask toy`: the paper's toy example (Fig. 2): two pairs of sine trajectories in R^4, one pair that
//! touches at zero velocity and one that crosses with a large velocity.
//!
//! Each trajectory is `T = 30` knots at `t_k = k / (T - 1)` in `[0, 1]` of the position `(x, y) = (3 t, y(t))`
//! and the velocity `(3, y'(t))`, the velocity scaled by `1/20` (the paper's relative scaling of the velocity
//! axis), so a knot is `(3 t, y, 3/20, y'/20)` in R^4. The constant horizontal speed 3 makes each loop about as
//! wide as it is tall; with speed 1 the touching pair's loops are thin (1/2 wide, 2 tall), their Rips H1 bars
//! are no longer equal (lifetimes 0.61 and 0.49, a ratio of 0.80: right at the half-life cut-off) and extra
//! short bars appear. Speeds 2 to 4 all give the expected counts with wide margins. Both pairs start at `y = 0`
//! and end at `y = 0` with `y' = 0`, so their starts and ends coincide in R^4 and are joined
//! (`JoinMode::Auto`).
//!
//! - **Touching** pair: `y = +-sin^2(2 pi t)`. Both curves are at `y = 0` with `y' = 0` at the start, the
//!   middle (`t = 1/2`) and the end: in phase space they meet three times and enclose **two loops**
//!   (`0 < t < 1/2` and `1/2 < t < 1`): two persistent H1 classes.
//! - **Crossing** pair: `y = +-A sin(2 pi t) sin^2(pi t)` with `A` normalising the peak to 1. The curves cross
//!   `y = 0` at `t = 1/2` with velocity `y' = -+2 pi A` (about 9.7, scaled 0.49 each way, so the two curves
//!   are about 0.97 apart there in R^4) and meet only at the start and the end (where `y' = 0`): **one loop**.
//!   The middle crossing closes a second, short-lived hole once the filtration reaches that gap; the half-life
//!   rule rejects it.
//!
//! (`y = +-sin(2 pi t)` would cross in the middle too, but its starts and ends differ in velocity, so nothing
//! would join the two curves into one component; the `sin^2(pi t)` envelope gives zero velocity at both ends.)

use std::f64::consts::PI;

use anyhow::Result;
use homology_cluster::{
    ClusterOptions, ClusterReport, cluster_trajectories, plot_barcode, plot_persistence_diagram,
    plot_trajectories,
};
use serde_json::json;
use traj_distance::Trajectories;

/// Knots per trajectory (the paper's toy example).
pub const KNOTS: usize = 30;
/// Constant horizontal speed: `x = X_SPEED * t`.
pub const X_SPEED: f64 = 3.0;
/// Scale of the velocity dimensions.
pub const VELOCITY_SCALE: f64 = 1.0 / 20.0;

/// The two pairs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pair {
    /// `y = +-sin^2(2 pi t)`: touch at zero velocity at the middle.
    Touching,
    /// `y = +-A sin(2 pi t) sin^2(pi t)`: cross with a large velocity at the middle.
    Crossing,
}

impl Pair {
    fn name(self) -> &'static str {
        match self {
            Pair::Touching => "touching",
            Pair::Crossing => "crossing",
        }
    }

    /// `(y, y')` of the upper curve at `t`.
    fn curve(self, t: f64) -> (f64, f64) {
        match self {
            Pair::Touching => {
                let s = (2.0 * PI * t).sin();
                (s * s, 2.0 * PI * (4.0 * PI * t).sin())
            }
            Pair::Crossing => {
                let a = crossing_amplitude();
                let (s2, c2) = (2.0 * PI * t).sin_cos();
                let s1 = (PI * t).sin();
                let y = s2 * s1 * s1;
                let dy = 2.0 * PI * c2 * s1 * s1 + s2 * PI * (2.0 * PI * t).sin();
                (a * y, a * dy)
            }
        }
    }
}

/// `1 / max_t sin(2 pi t) sin^2(pi t)` (the maximum is at `t = 1/3`: `sin(2pi/3) sin^2(pi/3) = 3 sqrt 3 / 8`).
fn crossing_amplitude() -> f64 {
    8.0 / (3.0 * 3f64.sqrt())
}

/// The pair as `2 x T x 4` values: `(3 t, y, 3 s, y' s)` with `s` = [`VELOCITY_SCALE`]; upper curve first.
pub fn pair_data(pair: Pair, knots: usize) -> Vec<f64> {
    let mut data = Vec::with_capacity(2 * knots * 4);
    for sign in [1.0, -1.0] {
        for k in 0..knots {
            let t = k as f64 / (knots - 1) as f64;
            let (y, dy) = pair.curve(t);
            data.extend([
                X_SPEED * t,
                sign * y,
                X_SPEED * VELOCITY_SCALE,
                sign * dy * VELOCITY_SCALE,
            ]);
        }
    }
    data
}

/// Clusters one pair with the paper's defaults.
pub fn cluster_pair(pair: Pair, knots: usize) -> Result<ClusterReport> {
    let data = pair_data(pair, knots);
    let t = Trajectories::new(&data, 2, knots, 4)?;
    Ok(cluster_trajectories(&t, &ClusterOptions::default())?)
}

pub fn run(args: &crate::Flags) -> Result<()> {
    let out = args.out_dir("toy")?;
    let knots = args.usize_or("knots", KNOTS)?;
    let mut pairs = serde_json::Map::new();
    for pair in [Pair::Touching, Pair::Crossing] {
        let r = cluster_pair(pair, knots)?;
        let name = pair.name();
        let data = pair_data(pair, knots);
        let t = Trajectories::new(&data, 2, knots, 4)?;
        let cut = Some(r.half_life.cut_lifetime);
        for ext in ["svg", "png"] {
            let f = |stem: &str| out.join(format!("{name}_{stem}.{ext}"));
            plot_persistence_diagram(
                &f("diagram"),
                &r.h0,
                &r.h1,
                cut,
                &format!(
                    "toy, {name} pair: {} persistent H1",
                    r.half_life.accepted.len()
                ),
            )?;
            plot_barcode(&f("barcode"), &r.h0, &r.h1, &format!("toy, {name} pair"))?;
            plot_trajectories(
                &f("positions"),
                &t,
                &[0, 1],
                (0, 1),
                &format!("{name}: (t, y)"),
            )?;
            plot_trajectories(
                &f("phase"),
                &t,
                &[0, 1],
                (1, 3),
                &format!("{name}: phase (y, y'/20)"),
            )?;
        }
        pairs.insert(
            name.into(),
            json!({
                "h1": r.h1,
                "h1_lifetimes_desc": r.half_life.lifetimes_desc,
                "persistent_h1": r.half_life.accepted.len(),
                "num_clusters": r.half_life.num_clusters,
                "h0_components": r.h0.iter().filter(|b| b.1.is_infinite()).count(),
                "separating_distance": r.separating_distance,
                "separating_end": r.half_life.separating_end,
                "joined_start_pairs": r.joined_start_pairs,
                "joined_end_pairs": r.joined_end_pairs,
                "n_segments": r.n_segments,
                "warnings": r.warnings,
            }),
        );
        println!(
            "{name}: {} persistent H1 (lifetimes {:.3?}), {} clusters by the half-life rule, separating distance {:?}",
            r.half_life.accepted.len(),
            &r.half_life.lifetimes_desc[..r.half_life.lifetimes_desc.len().min(4)],
            r.half_life.num_clusters,
            r.separating_distance
        );
    }
    let summary = json!({
        "knots": knots,
        "velocity_scale": VELOCITY_SCALE,
        "touching_curve": "y = +-sin^2(2 pi t)",
        "crossing_curve": "y = +-A sin(2 pi t) sin^2(pi t), A = 8 / (3 sqrt 3)",
        "expected_persistent_h1": {"touching": 2, "crossing": 1},
        "pairs": pairs,
    });
    crate::write_json(&out.join("summary.json"), &summary)?;
    println!("-> {}", out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn touching_pair_has_two_persistent_holes_and_crossing_pair_one() {
        let t = cluster_pair(Pair::Touching, KNOTS).unwrap();
        assert_eq!(t.half_life.accepted.len(), 2, "{:?}", t.half_life);
        assert_eq!(t.half_life.num_clusters, 3);
        let c = cluster_pair(Pair::Crossing, KNOTS).unwrap();
        assert_eq!(c.half_life.accepted.len(), 1, "{:?}", c.half_life);
        assert_eq!(c.half_life.num_clusters, 2);
        // One connected component each: the shared ends are joined.
        for r in [&t, &c] {
            assert_eq!(r.h0.iter().filter(|b| b.1.is_infinite()).count(), 1);
            assert_eq!((r.joined_start_pairs, r.joined_end_pairs), (1, 1));
        }
    }

    #[test]
    fn curves_have_the_designed_contacts() {
        for pair in [Pair::Touching, Pair::Crossing] {
            for t in [0.0, 1.0] {
                let (y, dy) = pair.curve(t);
                assert!(y.abs() < 1e-12 && dy.abs() < 1e-9, "{pair:?} at {t}");
            }
        }
        let (y, dy) = Pair::Touching.curve(0.5);
        assert!(y.abs() < 1e-12 && dy.abs() < 1e-9);
        let (y, dy) = Pair::Crossing.curve(0.5);
        assert!(y.abs() < 1e-12 && (dy + 2.0 * PI * crossing_amplitude()).abs() < 1e-9);
        assert!((Pair::Crossing.curve(1.0 / 3.0).0 - 1.0).abs() < 1e-12);
        // The analytic derivative matches a central difference.
        for pair in [Pair::Touching, Pair::Crossing] {
            for &t in &[0.1, 0.37, 0.8] {
                let h = 1e-6;
                let fd = (pair.curve(t + h).0 - pair.curve(t - h).0) / (2.0 * h);
                assert!((fd - pair.curve(t).1).abs() < 1e-6, "{pair:?} at {t}");
            }
        }
    }
}
