//! The humanoid reaching family (`humanoid-reach`): the kinematic reach of
//! [`dynamics::humanoid_reach_problem`] from starts near the home pose, with joint RRT-Connect guesses.

use std::sync::Arc;

use dynamics::{ReachTask, ReachingScene, UrdfModel, humanoid_reach_problem, velocity_limits};
use homology_cluster::ClusterOptions;
use ocp_core::nalgebra::DVector;
use ocp_core::{InitialGuess, Problem, Solution};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::joint_rrt::{JointRrt, JointRrtParams};
use crate::reaching::{MeshPoints, ReachingParams, plan_reach};
use crate::{Features, MomError, ProblemFamily};

/// Trajectories kept for the persistent homology by default (every s-th so that about this many remain;
/// the scale of the authors' notebook and of `cargo xtask humanoid`).
const FILTRATION_TRAJECTORIES: usize = 50;
/// Every this many knots enter the persistent homology (the horizon's 51 knots give 11, 10 segments per
/// trajectory).
const FILTRATION_KNOT_STRIDE: usize = 5;

/// The settings of [`HumanoidReachFamily`] that datasets record (the scene and the OCP are
/// [`ReachingScene::paper`] and [`ReachTask::default`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HumanoidReachSettings {
    /// Starts: joint `j` is home plus `U(-start_noise, start_noise)` (rad), resampled while outside the
    /// limits or in collision.
    pub start_noise: f64,
    /// A kept solution's hand is within this distance of the target (m).
    pub goal_tolerance: f64,
    /// Interpolated configurations checked for collisions inside each segment between knots.
    pub segment_checks: usize,
    /// IK seeds are drawn within this fraction of each joint's range around home
    /// ([`ReachingParams::seed_spread`]).
    pub seed_spread: f64,
    /// The planner's sample budget per plan.
    pub rrt_max_samples: usize,
    /// IK seeds (and plans) tried per guess.
    pub max_goal_attempts: usize,
}

impl Default for HumanoidReachSettings {
    /// Noise 0.05 rad, 2 cm, 4 checks per segment, the reaching memory's seed spread (0.3), 20 000
    /// samples, 50 goal attempts.
    fn default() -> Self {
        Self {
            start_noise: 0.05,
            goal_tolerance: 0.02,
            segment_checks: 4,
            seed_spread: 0.3,
            rrt_max_samples: 20_000,
            max_goal_attempts: 50,
        }
    }
}

/// The humanoid reaching family (`humanoid-reach`).
///
/// - Problem: [`humanoid_reach_problem`] with [`ReachTask::default`] (50 knots of 0.04 s).
/// - Starts: the home pose plus small uniform noise ([`HumanoidReachSettings::start_noise`]), within the
///   limits and collision-free.
/// - Generation guess: a joint RRT-Connect path from the start to an IK goal ([`plan_reach`]), resampled
///   to the knots; controls are the finite differences `(q_{k+1} - q_k) / dt` clamped to the velocity
///   limits (the states are the path's, so the guess is infeasible where a clamp bit).
/// - Acceptance (and success): converged, the hand within 2 cm of the target, controls within the
///   bounds, and no collision at any knot nor at [`HumanoidReachSettings::segment_checks`] interpolated
///   configurations of each segment between knots.
/// - Clustering: the joint angles as they are.
#[derive(Debug, Clone)]
pub struct HumanoidReachFamily {
    scene: Arc<ReachingScene>,
    velocity: Vec<f64>,
    task: ReachTask,
    rrt: JointRrt,
    reaching: ReachingParams,
    settings: HumanoidReachSettings,
}

impl Default for HumanoidReachFamily {
    fn default() -> Self {
        // The embedded scene and the default settings are valid (checked by the tests).
        Self::from_settings(HumanoidReachSettings::default())
            .unwrap_or_else(|e| unreachable!("the default humanoid-reach family: {e}"))
    }
}

impl HumanoidReachFamily {
    /// The family with recorded settings.
    ///
    /// # Errors
    /// [`MomError::BadSettings`] for negative or non-finite values or zero budgets;
    /// [`MomError::Dynamics`] from the scene.
    pub fn from_settings(s: HumanoidReachSettings) -> Result<Self, MomError> {
        let bad = |message: String| MomError::BadSettings {
            family: "humanoid-reach".into(),
            message,
        };
        let finite = s.start_noise.is_finite() && s.goal_tolerance.is_finite();
        if !(finite
            && s.start_noise >= 0.0
            && s.goal_tolerance > 0.0
            && s.seed_spread > 0.0
            && s.seed_spread.is_finite()
            && s.rrt_max_samples > 0
            && s.max_goal_attempts > 0)
        {
            return Err(bad(format!("invalid values in {s:?}")));
        }
        let scene = Arc::new(ReachingScene::paper()?);
        let model = UrdfModel::parse(dynamics::HUMANOID_UPPER_BODY_URDF)?;
        let velocity = velocity_limits(&model)?;
        let task = ReachTask::default();
        let tree = scene.tree();
        let reaching = ReachingParams {
            knots: task.horizon + 1,
            max_samples: s.rrt_max_samples,
            max_goal_attempts: s.max_goal_attempts,
            seed_spread: s.seed_spread,
            ..ReachingParams::default()
        };
        let rrt = JointRrt::new(JointRrtParams {
            max_samples: reaching.max_samples,
            shortcut_attempts: reaching.shortcut_attempts,
            ..JointRrtParams::uniform(
                tree.lower_limits().to_vec(),
                tree.upper_limits().to_vec(),
                reaching.resolution,
            )
        })?;
        Ok(Self {
            scene,
            velocity,
            task,
            rrt,
            reaching,
            settings: s,
        })
    }

    /// The recorded settings.
    pub fn settings_struct(&self) -> &HumanoidReachSettings {
        &self.settings
    }

    /// The scene.
    pub fn scene(&self) -> &ReachingScene {
        &self.scene
    }

    /// The OCP's settings.
    pub fn task(&self) -> &ReachTask {
        &self.task
    }

    /// The velocity limits (rad/s, `q` order).
    pub fn velocity_limits(&self) -> &[f64] {
        &self.velocity
    }

    /// Whether a joint trajectory collides (or leaves the limits) at a knot or at one of
    /// [`HumanoidReachSettings::segment_checks`] evenly spaced configurations inside each segment.
    pub fn trajectory_collides(&self, xs: &[DVector<f64>]) -> bool {
        let mut data = self.scene.data();
        let n = self.settings.segment_checks + 1;
        let free = |q: &[f64], data: &mut dynamics::KinematicsData| {
            self.scene.is_free(q, 0.0, data).unwrap_or(false)
        };
        if let Some(first) = xs.first()
            && !free(first.as_slice(), &mut data)
        {
            return true;
        }
        let mut q = vec![0.0; self.scene.tree().nq()];
        for w in xs.windows(2) {
            for k in 1..=n {
                let t = k as f64 / n as f64;
                for (j, v) in q.iter_mut().enumerate() {
                    *v = (1.0 - t) * w[0][j] + t * w[1][j];
                }
                if !free(&q, &mut data) {
                    return true;
                }
            }
        }
        false
    }

    /// The hand's distance to the target at `q` (m); infinite for a bad `q`.
    pub fn hand_error(&self, q: &[f64]) -> f64 {
        let mut data = self.scene.data();
        self.scene
            .hand_position(q, &mut data)
            .map_or(f64::INFINITY, |p| (p - self.scene.target()).norm())
    }

    /// The planned guess from the problem's start: a joint RRT-Connect path to an IK goal, resampled to
    /// the knots, with finite-difference controls clamped to the bounds; `None` when no goal and path
    /// were found within the attempts.
    ///
    /// # Errors
    /// From the planner or the guess's checks.
    pub fn plan_guess(
        &self,
        problem: &Problem,
        rng: &mut ChaCha8Rng,
    ) -> Result<Option<InitialGuess>, MomError> {
        let start = problem.x0().as_slice().to_vec();
        let Some((knots, _side)) = plan_reach(&self.scene, &self.rrt, &start, &self.reaching, rng)?
        else {
            return Ok(None);
        };
        let xs: Vec<DVector<f64>> = knots.iter().map(|q| DVector::from_row_slice(q)).collect();
        let dt = self.task.dt;
        let us = xs
            .windows(2)
            .map(|w| {
                let mut u = (&w[1] - &w[0]) / dt;
                for (v, &lim) in u.iter_mut().zip(&self.velocity) {
                    *v = v.clamp(-lim, lim);
                }
                u
            })
            .collect();
        Ok(Some(InitialGuess::from_states_controls(
            problem, xs, us, false,
        )?))
    }
}

impl ProblemFamily for HumanoidReachFamily {
    fn name(&self) -> &str {
        "humanoid-reach"
    }

    fn description(&self) -> String {
        let s = &self.settings;
        format!(
            "humanoid upper body reaching behind the bar (kinematic OCP: 10 joint velocities within the URDF's limits, {} knots of {} s, w_u {}, w_T {}, rho {}, margin {} m); starts home + U(-{n}, {n}) rad per joint (collision-free); joint RRT-Connect guess to an IK goal; kept when converged, hand within {} m of the target, controls within bounds and no collision at the knots nor at {} points per segment",
            self.task.horizon + 1,
            self.task.dt,
            self.task.control_weight,
            self.task.terminal_weight,
            self.task.collision_weight,
            self.task.margin,
            s.goal_tolerance,
            s.segment_checks,
            n = s.start_noise,
        )
    }

    fn settings(&self) -> Result<String, MomError> {
        super::settings_json(self.name(), &self.settings)
    }

    fn nx(&self) -> usize {
        self.scene.tree().nq()
    }

    fn nu(&self) -> usize {
        self.scene.tree().nq()
    }

    fn problem(&self, x0: &[f64]) -> Result<Problem, MomError> {
        super::check_start(self.name(), self.nx(), x0)?;
        let mut data = self.scene.data();
        if !self.scene.is_free(x0, 0.0, &mut data)? {
            return Err(MomError::InvalidParam {
                name: "x0",
                reason: "the start configuration is outside the joint limits or in collision"
                    .into(),
            });
        }
        Ok(humanoid_reach_problem(
            DVector::from_row_slice(x0),
            Arc::clone(&self.scene),
            &self.velocity,
            &self.task,
        )?)
    }

    fn cold_control(&self) -> DVector<f64> {
        DVector::zeros(self.nu())
    }

    fn sample_start(&self, rng: &mut ChaCha8Rng) -> Vec<f64> {
        let home = self.scene.home().to_vec();
        let h = self.settings.start_noise;
        if h <= 0.0 {
            return home;
        }
        let mut data = self.scene.data();
        for _ in 0..10_000 {
            let q: Vec<f64> = home.iter().map(|&v| v + rng.random_range(-h..h)).collect();
            if self.scene.is_free(&q, 0.0, &mut data).unwrap_or(false) {
                return q;
            }
        }
        home
    }

    fn initial_guess(
        &self,
        problem: &Problem,
        rng: &mut ChaCha8Rng,
    ) -> Result<Option<InitialGuess>, MomError> {
        self.plan_guess(problem, rng)
    }

    /// One planned guess per attempt, up to 3 attempts per start.
    fn generation_params(&self) -> crate::GenerationParams {
        crate::GenerationParams {
            solutions_per_start: 1,
            max_attempts_per_start: 3,
            ..crate::GenerationParams::default()
        }
    }

    fn accept(&self, _problem: &Problem, solution: &Solution) -> bool {
        let t = &solution.trajectory;
        let reached =
            t.xs.last()
                .is_some_and(|q| self.hand_error(q.as_slice()) <= self.settings.goal_tolerance);
        let within = t.us.iter().all(|u| {
            u.iter()
                .zip(&self.velocity)
                .all(|(v, &lim)| v.abs() <= lim * (1.0 + 1e-9))
        });
        solution.converged && reached && within && !self.trajectory_collides(&t.xs)
    }

    fn in_collision(&self, solution: &Solution) -> Option<bool> {
        Some(self.trajectory_collides(&solution.trajectory.xs))
    }

    fn success_rules(&self) -> (String, String) {
        let rule = format!(
            "converged, hand within {} m of the target, controls within the velocity limits, no collision at the knots nor at {} points per segment",
            self.settings.goal_tolerance, self.settings.segment_checks
        );
        (rule.clone(), rule)
    }

    /// The interaction-mesh space (the paper's for this robot): the Laplace coordinates of
    /// [`MeshPoints::paper`]'s 12 points (7 on the robot by forward kinematics, 5 in the scene) per knot,
    /// 36 values.
    fn features(&self, states: &[f64], knots: usize) -> Result<Features, MomError> {
        let per_trajectory = knots * self.nx();
        if knots == 0 || states.is_empty() || !states.len().is_multiple_of(per_trajectory) {
            return Err(MomError::ShapeMismatch {
                what: "humanoid-reach states (whole trajectories)",
                expected: per_trajectory.max(1),
                got: states.len(),
            });
        }
        let n = states.len() / per_trajectory;
        let points = MeshPoints::paper(&self.scene)?;
        let coordinates = points.of_configurations(&self.scene, states)?;
        let mesh = traj_distance::InteractionMesh::new(points.len())?;
        Ok(Features {
            data: mesh.features(&coordinates, n, knots)?,
            n_dims: mesh.feature_dim(),
            description: format!(
                "humanoid-reach interaction-mesh Laplace coordinates of {} points (7 on the robot, 5 in the scene)",
                points.len()
            ),
        })
    }

    fn cluster_options(&self, n_trajectories: usize) -> ClusterOptions {
        ClusterOptions {
            filtration_trajectory_stride: (n_trajectories / FILTRATION_TRAJECTORIES).max(1),
            filtration_knot_stride: FILTRATION_KNOT_STRIDE,
            ..ClusterOptions::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use boxfddp::{DdpSolver, DdpVariant, SolverParams};
    use ocp_core::{NoObserver, Solver};
    use rand::SeedableRng;

    #[test]
    fn registered_and_settings_round_trip() {
        let f: crate::Family = "humanoid-reach".parse().unwrap();
        assert_eq!((f.nx(), f.nu()), (10, 10));
        let s = f.settings().unwrap();
        let again = crate::Registry::builtin()
            .build("humanoid-reach", &s)
            .unwrap();
        assert_eq!(again.settings().unwrap(), s);
        assert!(
            crate::Registry::builtin()
                .build("humanoid-reach", r#"{"start_noise": -1}"#)
                .is_err()
        );
    }

    /// The clustering space is the interaction mesh: 36 values per knot, the Laplace coordinates of the
    /// 12 mesh points of each configuration (checked against `MeshPoints` and `InteractionMesh` directly);
    /// a ragged state array is an error.
    #[test]
    fn features_are_the_interaction_mesh_of_every_knot() {
        let f = HumanoidReachFamily::default();
        let home = f.scene().home().to_vec();
        let mut other = home.clone();
        other[4] += 0.3;
        // Two trajectories of 3 knots.
        let states: Vec<f64> = [&home, &other, &home, &other, &other, &home]
            .iter()
            .flat_map(|q| q.iter().copied())
            .collect();
        let feats = f.features(&states, 3).unwrap();
        assert_eq!(feats.n_dims, 36);
        assert_eq!(feats.data.len(), 2 * 3 * 36);
        assert!(feats.description.contains("interaction-mesh"));
        let points = MeshPoints::paper(f.scene()).unwrap();
        let p = points.of_configurations(f.scene(), &other).unwrap();
        let pts: Vec<[f64; 3]> = p.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
        let mut expected = vec![0.0; 36];
        traj_distance::InteractionMesh::new(12)
            .unwrap()
            .laplace_coordinates(&pts, &mut expected)
            .unwrap();
        // Knot 1 of trajectory 0 is `other`.
        assert_eq!(&feats.data[36..72], &expected[..]);
        // Moving a joint moves the robot's points: the two configurations' features differ.
        assert_ne!(&feats.data[..36], &feats.data[36..72]);
        assert!(f.features(&states[..25], 3).is_err());
        assert!(f.features(&states, 0).is_err());
    }

    #[test]
    fn starts_are_free_and_near_home() {
        let f = HumanoidReachFamily::default();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut data = f.scene().data();
        for _ in 0..20 {
            let q = f.sample_start(&mut rng);
            assert!(f.scene().is_free(&q, 0.0, &mut data).unwrap());
            for (a, b) in q.iter().zip(f.scene().home()) {
                assert!((a - b).abs() <= 0.05);
            }
        }
        assert!(f.problem(&[0.0; 3]).is_err());
        assert!(f.problem(&[9.0; 10]).is_err());
    }

    #[test]
    fn planned_guess_solves_and_is_accepted() {
        let f = HumanoidReachFamily::default();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let x0 = f.sample_start(&mut rng);
        let problem = f.problem(&x0).unwrap();
        let guess = f.plan_guess(&problem, &mut rng).unwrap().expect("a plan");
        assert_eq!((guess.xs.len(), guess.us.len()), (50, 49));
        assert!(!f.trajectory_collides(&guess.xs));
        let mut sp = SolverParams::crocoddyl(DdpVariant::BoxFddp);
        sp.max_iter = 500;
        let mut solver = DdpSolver::new(sp.check().unwrap());
        let sol = solver.solve(&problem, &guess, &mut NoObserver).unwrap();
        assert!(
            f.accept(&problem, &sol),
            "converged {} iterations {} cost {} hand error {} collides {}",
            sol.converged,
            sol.iterations,
            sol.cost,
            f.hand_error(sol.trajectory.xs.last().unwrap().as_slice()),
            f.trajectory_collides(&sol.trajectory.xs)
        );
    }
}
