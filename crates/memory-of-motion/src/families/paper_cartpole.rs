//! The paper's cart-pole swing-up family: random or zero start states, random initial controls, clustered in
//! SO(2) form.

use std::f64::consts::PI;

use dynamics::{CartpoleTask, paper_cartpole_problem};
use homology_cluster::ClusterOptions;
use ocp_core::nalgebra::DVector;
use ocp_core::{InitialGuess, Problem, Solution};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use traj_distance::Preprocess;

use crate::{Features, MomError, ProblemFamily};

/// Terminal weight of the paper's cart-pole (`CartpoleTask::default().terminal_weight`).
const TERMINAL_WEIGHT: f64 = 100.0;
/// Trajectories kept for the persistent homology (every s-th so that about this many remain).
const FILTRATION_TRAJECTORIES: usize = 25;

/// The cart-pole swing-up family (`paper-cartpole`).
///
/// Clustering (the paper's "Cartpole swing-up"): states in SO(2) form `[x, cos th, sin th, xd, thd]` with the
/// velocities scaled by `velocity_scale`; the persistent homology on every s-th trajectory (about 25 remain)
/// and every 2nd knot; ends joined within the tolerance implied by the acceptance test
/// ([`CartpoleFamily::end_tolerance`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CartpoleFamily {
    /// Half-widths of the start box around 0 in `(x, theta, xdot, thetadot)`; all zero for the zero start.
    pub start_box: [f64; 4],
    /// Initial controls are uniform in `[-r, r]` (N), rolled out from the start.
    pub init_control_range: f64,
    /// A solution is kept when its terminal cost is below this.
    pub terminal_cost_max: f64,
    /// Weight of the velocity dimensions in the clustering space (the paper: 1/5).
    #[serde(default = "default_velocity_scale")]
    pub velocity_scale: f64,
}

fn default_velocity_scale() -> f64 {
    0.2
}

impl Default for CartpoleFamily {
    fn default() -> Self {
        Self::random_starts()
    }
}

impl CartpoleFamily {
    /// The paper's random starts: uniform in +-(1 m, pi rad, 1 m/s, pi/2 rad/s), initial controls in
    /// +-0.5 N, kept when the terminal cost is below 0.1.
    pub fn random_starts() -> Self {
        Self {
            start_box: [1.0, PI, 1.0, PI / 2.0],
            init_control_range: 0.5,
            terminal_cost_max: 0.1,
            velocity_scale: default_velocity_scale(),
        }
    }

    /// The zero-start set: `x0 = 0`, initial controls in +-5 N, kept when the terminal cost is below 1.
    pub fn zero_start() -> Self {
        Self {
            start_box: [0.0; 4],
            init_control_range: 5.0,
            terminal_cost_max: 1.0,
            velocity_scale: default_velocity_scale(),
        }
    }

    /// Checks the settings.
    ///
    /// # Errors
    /// [`MomError::BadSettings`] for negative or non-finite values.
    pub fn check(&self) -> Result<(), MomError> {
        let ok = |v: f64| v >= 0.0 && v.is_finite();
        if !self.start_box.iter().all(|&v| ok(v))
            || !ok(self.init_control_range)
            || !ok(self.terminal_cost_max)
            || !ok(self.velocity_scale)
        {
            return Err(MomError::BadSettings {
                family: "paper-cartpole".into(),
                message: format!("negative or non-finite value in {self:?}"),
            });
        }
        Ok(())
    }

    /// Two accepted ends are at most this far apart in (unweighted) SO(2) features: the terminal cost is
    /// `w |phi(x_T) - phi(goal)|^2` (`w = 100`), so an accepted end lies within `sqrt(c_max / w)` of the goal.
    pub fn end_tolerance(&self) -> f64 {
        2.0 * (self.terminal_cost_max / TERMINAL_WEIGHT).sqrt()
    }

    /// The clustering options with another velocity scale.
    pub fn cluster_options_scaled(
        &self,
        n_trajectories: usize,
        velocity_scale: f64,
    ) -> ClusterOptions {
        let weights = vec![1.0, 1.0, 1.0, velocity_scale, velocity_scale];
        let max_w = weights.iter().copied().fold(0.0, f64::max);
        ClusterOptions {
            preprocess: Preprocess::new().weights(weights),
            filtration_trajectory_stride: n_trajectories.div_ceil(FILTRATION_TRAJECTORIES).max(1),
            filtration_knot_stride: 2,
            join_tolerance: Some(self.end_tolerance() * max_w),
            ..ClusterOptions::default()
        }
    }

    /// The swing direction of every trajectory of `states` (`n x knots x 4`): 1 when the pole's net rotation
    /// `theta_T - theta_0` is negative, else 0.
    pub fn swing_direction(states: &[f64], knots: usize) -> Vec<usize> {
        states
            .chunks_exact(knots * 4)
            .map(|s| usize::from(s[(knots - 1) * 4 + 1] - s[1] < 0.0))
            .collect()
    }
}

impl ProblemFamily for CartpoleFamily {
    fn name(&self) -> &str {
        "paper-cartpole"
    }

    fn description(&self) -> String {
        format!(
            "paper cart-pole; starts uniform in +-{:?}; initial controls uniform in +-{} N (rolled out); kept when converged, terminal cost < {} and |u| <= {}",
            self.start_box,
            self.init_control_range,
            self.terminal_cost_max,
            CartpoleTask::default().u_max
        )
    }

    fn settings(&self) -> Result<String, MomError> {
        super::settings_json(self.name(), self)
    }

    fn nx(&self) -> usize {
        4
    }

    fn nu(&self) -> usize {
        1
    }

    fn problem(&self, x0: &[f64]) -> Result<Problem, MomError> {
        super::check_start(self.name(), 4, x0)?;
        Ok(paper_cartpole_problem(
            DVector::from_row_slice(x0),
            &CartpoleTask::default(),
        )?)
    }

    fn cold_control(&self) -> DVector<f64> {
        DVector::zeros(1)
    }

    fn sample_start(&self, rng: &mut ChaCha8Rng) -> Vec<f64> {
        super::sample_box(&self.start_box, rng)
    }

    fn initial_guess(
        &self,
        problem: &Problem,
        rng: &mut ChaCha8Rng,
    ) -> Result<Option<InitialGuess>, MomError> {
        let r = self.init_control_range;
        let us = (0..problem.horizon())
            .map(|_| {
                DVector::from_element(
                    1,
                    if r > 0.0 {
                        rng.random_range(-r..r)
                    } else {
                        0.0
                    },
                )
            })
            .collect();
        Ok(Some(InitialGuess::from_controls(problem, us)?))
    }

    /// 10 solutions per start (from random initial controls) within 100 attempts.
    fn generation_params(&self) -> crate::GenerationParams {
        crate::GenerationParams {
            solutions_per_start: 10,
            max_attempts_per_start: 100,
            ..crate::GenerationParams::default()
        }
    }

    fn accept(&self, problem: &Problem, solution: &Solution) -> bool {
        let u_max = CartpoleTask::default().u_max;
        let xs = &solution.trajectory.xs;
        solution.converged
            && xs
                .last()
                .is_some_and(|x| problem.terminal().value(x) < self.terminal_cost_max)
            && solution
                .trajectory
                .us
                .iter()
                .all(|u| u.iter().all(|v| v.abs() <= u_max))
    }

    fn success_rules(&self) -> (String, String) {
        let rule = format!(
            "converged, terminal cost < {} and |u| <= {} (the dataset's acceptance rule)",
            self.terminal_cost_max,
            CartpoleTask::default().u_max
        );
        (rule.clone(), rule)
    }

    fn features(&self, states: &[f64], knots: usize) -> Result<Features, MomError> {
        if knots == 0 || !states.len().is_multiple_of(knots * 4) {
            return Err(MomError::ShapeMismatch {
                what: "cart-pole states",
                expected: knots * 4,
                got: states.len(),
            });
        }
        Ok(Features {
            data: states
                .chunks_exact(4)
                .flat_map(|x| dynamics::so2_features(&[x[0], x[1], x[2], x[3]]))
                .collect(),
            n_dims: 5,
            description: "paper-cartpole states in SO(2) form [x, cos th, sin th, xd, thd]".into(),
        })
    }

    fn cluster_options(&self, n_trajectories: usize) -> ClusterOptions {
        self.cluster_options_scaled(n_trajectories, self.velocity_scale)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn end_tolerance_follows_the_acceptance_threshold() {
        assert!((CartpoleFamily::zero_start().end_tolerance() - 0.2).abs() < 1e-12);
        let r = CartpoleFamily::random_starts().end_tolerance();
        assert!((r - 2.0 * 0.001f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn settings_round_trip_and_refuse_negatives() {
        let f = CartpoleFamily::zero_start();
        let back: CartpoleFamily = serde_json::from_str(&f.settings().unwrap()).unwrap();
        assert_eq!(back, f);
        let bad = CartpoleFamily {
            terminal_cost_max: -1.0,
            ..f
        };
        assert!(matches!(bad.check(), Err(MomError::BadSettings { .. })));
    }

    #[test]
    fn swing_direction_reads_the_net_rotation() {
        // Two trajectories of 2 knots: theta 0 -> 3 (positive), 0 -> -3 (negative).
        let states = [
            0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -3.0, 0.0, 0.0,
        ];
        assert_eq!(CartpoleFamily::swing_direction(&states, 2), vec![0, 1]);
    }

    #[test]
    fn so2_features_have_five_dimensions() {
        let f = CartpoleFamily::default()
            .features(&[0.5, std::f64::consts::FRAC_PI_2, 1.0, 2.0], 1)
            .unwrap();
        assert_eq!(f.n_dims, 5);
        assert!((f.data[2] - 1.0).abs() < 1e-12 && f.data[1].abs() < 1e-12);
        assert!(CartpoleFamily::default().features(&[0.0; 3], 1).is_err());
    }
}
