//! The humanoid reaching memory (the paper's Section "Humanoid Reaching: Filtration in alternate state
//! spaces"): kinematic reference trajectories of the upper body of [`dynamics::ReachingScene`], each from
//! the home pose to a goal configuration whose hand is at the target behind the bar, above it or below it.
//!
//! Trajectory `i` ([`generate_reaching_memory`]) draws from its own random stream (ChaCha8 stream `1 + i`
//! of the seed), so the memory depends on the seed only, not on the threads:
//!
//! 1. **goal**: a seed configuration uniform in a box around the home pose within the joint limits
//!    ([`ReachingParams::seed_spread`]), then the damped least-squares
//!    position IK of the hand point to the target ([`dynamics::position_ik`]); kept when it converges, is
//!    free of collisions with [`ReachingParams::goal_margin`] to spare and the arm crosses the bar's plane
//!    ([`dynamics::ReachingScene::bar_side`] is not `None`); else a new seed, up to
//!    [`ReachingParams::max_goal_attempts`];
//! 2. **path**: joint-space RRT-Connect ([`crate::joint_rrt::JointRrt`]) from the home pose to the goal with
//!    the scene's validity check (limits and collisions, margin [`ReachingParams::path_margin`]), shortcut
//!    smoothing, resampled to [`ReachingParams::knots`] knots by arc length; a failed plan draws a new goal;
//! 3. **truth**: the side of the bar the goal passes ([`BarSide`]).
//!
//! [`MeshPoints`] turns the joint trajectories into the points of an interaction mesh (points on the robot
//! from forward kinematics and key points of the scene) for [`traj_distance::InteractionMesh`].

use dynamics::{BarSide, IkSettings, KinematicsData, ReachingScene, position_ik};
use nalgebra::Point3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::MomError;
use crate::joint_rrt::{JointRrt, JointRrtParams};

/// Settings of [`generate_reaching_memory`].
#[derive(Debug, Clone, PartialEq)]
pub struct ReachingParams {
    /// Trajectories in the memory (the paper: 100).
    pub n_trajectories: usize,
    /// Knots per trajectory after resampling (the paper: 200).
    pub knots: usize,
    /// The seed.
    pub seed: u64,
    /// Worker threads (a local rayon pool); the result does not depend on them.
    pub threads: usize,
    /// The IK's settings.
    pub ik: IkSettings,
    /// Clearance a goal must keep from the bar and the robot's other bodies (m).
    pub goal_margin: f64,
    /// Clearance every checked configuration of a path must keep (m; 0: not touching).
    pub path_margin: f64,
    /// The planner's edge-check resolution in every joint (rad); its step is ten of them.
    pub resolution: f64,
    /// The planner's sample budget per plan.
    pub max_samples: usize,
    /// Shortcut attempts per path.
    pub shortcut_attempts: usize,
    /// IK seeds (and plans) tried per trajectory before giving up.
    pub max_goal_attempts: usize,
    /// Where IK seeds are drawn: joint `j` uniform in `home_j +- seed_spread * range_j / 2`, cut to the
    /// limits (`range_j` the joint's range); 1 or more: uniform within the whole limits when home is
    /// central.
    pub seed_spread: f64,
}

impl Default for ReachingParams {
    /// 100 trajectories of 200 knots, seed 0, 1 thread, the default IK, a 1 cm goal margin, paths not
    /// touching, resolution 0.02 rad, 20 000 samples, 200 shortcut attempts, 400 goal attempts, IK seeds
    /// within 30 % of each joint's range around home (about a third of the goals then pass above the
    /// bar; seeds uniform over the whole limits, `seed_spread = 1`, give goals in wild postures whose
    /// straight-line motions sweep the hand far round, see `docs/humanoid.md`).
    fn default() -> Self {
        Self {
            n_trajectories: 100,
            knots: 200,
            seed: 0,
            threads: 1,
            ik: IkSettings::default(),
            goal_margin: 0.01,
            path_margin: 0.0,
            resolution: 0.02,
            max_samples: 20_000,
            shortcut_attempts: 200,
            max_goal_attempts: 400,
            seed_spread: 0.3,
        }
    }
}

/// The memory: joint trajectories and which side of the bar each passes.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachingMemory {
    /// Joints per knot (the scene's `nq`).
    pub nq: usize,
    /// Knots per trajectory.
    pub knots: usize,
    /// Joint angles, `n x knots x nq` (C order).
    pub q: Vec<f64>,
    /// The side of the bar of each trajectory (its goal's).
    pub sides: Vec<BarSide>,
    /// IK seeds tried per trajectory (the accepted one included).
    pub goal_attempts: Vec<usize>,
    /// Plans that failed per trajectory.
    pub plan_failures: Vec<usize>,
}

impl ReachingMemory {
    /// Number of trajectories.
    pub fn len(&self) -> usize {
        self.sides.len()
    }

    /// Whether the memory holds no trajectory.
    pub fn is_empty(&self) -> bool {
        self.sides.is_empty()
    }

    /// Trajectory `i`, `knots x nq` (C order). Panics for `i >= len()` (as slice indexing).
    pub fn trajectory(&self, i: usize) -> &[f64] {
        let n = self.knots * self.nq;
        &self.q[i * n..(i + 1) * n]
    }

    /// The truth as labels: 0 above the bar, 1 below.
    pub fn side_labels(&self) -> Vec<usize> {
        self.sides
            .iter()
            .map(|s| match s {
                BarSide::Above => 0,
                BarSide::Below => 1,
            })
            .collect()
    }

    /// Trajectories `(above, below)`.
    pub fn side_counts(&self) -> (usize, usize) {
        let above = self.sides.iter().filter(|s| **s == BarSide::Above).count();
        (above, self.len() - above)
    }
}

fn check_params(p: &ReachingParams) -> Result<(), MomError> {
    let bad = |name: &'static str, reason: &str| {
        Err(MomError::InvalidParam {
            name,
            reason: reason.into(),
        })
    };
    if p.n_trajectories == 0 {
        return bad("n_trajectories", "must be at least 1");
    }
    if p.knots < 2 {
        return bad("knots", "must be at least 2");
    }
    if p.threads == 0 || p.threads > crate::MAX_THREADS {
        return bad("threads", "must be between 1 and MAX_THREADS");
    }
    if !(p.goal_margin.is_finite() && p.path_margin.is_finite()) {
        return bad("margin", "must be finite");
    }
    if !(p.seed_spread.is_finite() && p.seed_spread > 0.0) {
        return bad("seed_spread", "must be positive and finite");
    }
    if p.max_goal_attempts == 0 {
        return bad("max_goal_attempts", "must be at least 1");
    }
    Ok(())
}

/// Generates the memory (see the module documentation); parallel over trajectories on a local pool of
/// [`ReachingParams::threads`], the same for any thread count.
///
/// # Errors
/// - [`MomError::InvalidParam`] for zero trajectories, fewer than 2 knots, 0 (or more than
///   [`crate::MAX_THREADS`]) threads, non-finite margins, no goal attempts, or planner settings that
///   [`JointRrt::new`] refuses; and when a trajectory found no goal and path within its attempts.
/// - [`MomError::ThreadPool`] if the pool cannot start; [`MomError::Dynamics`] from the scene.
pub fn generate_reaching_memory(
    scene: &ReachingScene,
    params: &ReachingParams,
) -> Result<ReachingMemory, MomError> {
    check_params(params)?;
    let tree = scene.tree();
    let rrt = JointRrt::new(JointRrtParams {
        max_samples: params.max_samples,
        shortcut_attempts: params.shortcut_attempts,
        ..JointRrtParams::uniform(
            tree.lower_limits().to_vec(),
            tree.upper_limits().to_vec(),
            params.resolution,
        )
    })?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(params.threads)
        .build()
        .map_err(|e| MomError::ThreadPool {
            threads: params.threads,
            message: e.to_string(),
        })?;
    let results: Vec<Result<OneTrajectory, MomError>> = pool.install(|| {
        (0..params.n_trajectories)
            .into_par_iter()
            .map(|i| one_trajectory(scene, &rrt, params, i))
            .collect()
    });
    let nq = tree.nq();
    let mut memory = ReachingMemory {
        nq,
        knots: params.knots,
        q: Vec::with_capacity(params.n_trajectories * params.knots * nq),
        sides: Vec::with_capacity(params.n_trajectories),
        goal_attempts: Vec::with_capacity(params.n_trajectories),
        plan_failures: Vec::with_capacity(params.n_trajectories),
    };
    for r in results {
        let t = r?;
        for k in &t.knots {
            memory.q.extend_from_slice(k);
        }
        memory.sides.push(t.side);
        memory.goal_attempts.push(t.goal_attempts);
        memory.plan_failures.push(t.plan_failures);
    }
    Ok(memory)
}

struct OneTrajectory {
    knots: Vec<Vec<f64>>,
    side: BarSide,
    goal_attempts: usize,
    plan_failures: usize,
}

fn one_trajectory(
    scene: &ReachingScene,
    rrt: &JointRrt,
    params: &ReachingParams,
    index: usize,
) -> Result<OneTrajectory, MomError> {
    let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
    rng.set_stream(1 + index as u64);
    let (planned, attempts, plan_failures) =
        plan_with_attempts(scene, rrt, scene.home(), params, &mut rng)?;
    if let Some((knots, side)) = planned {
        return Ok(OneTrajectory {
            knots,
            side,
            goal_attempts: attempts,
            plan_failures,
        });
    }
    Err(MomError::InvalidParam {
        name: "max_goal_attempts",
        reason: format!(
            "trajectory {index}: no collision-free IK goal with a path within {} attempts ({plan_failures} plans failed)",
            params.max_goal_attempts
        ),
    })
}

/// A planned reach: the knots (joint angles) and the side of the bar its goal passes.
pub type PlannedReach = (Vec<Vec<f64>>, BarSide);

/// A planned reach from `start` (not necessarily the home pose), as one trajectory of
/// [`generate_reaching_memory`] plans it: IK goals from seeds around the home pose
/// ([`ReachingParams::seed_spread`]), joint RRT-Connect from `start` with the scene's validity check
/// (margin [`ReachingParams::path_margin`]), shortcut smoothing, resampled to [`ReachingParams::knots`]
/// knots by arc length. Up to [`ReachingParams::max_goal_attempts`] seeds; `None` when none gave a goal
/// with a path. The random draws come from `rng` only.
///
/// # Errors
/// [`MomError::InvalidParam`] for bad `params`; [`MomError::ShapeMismatch`] or
/// [`MomError::InvalidParam`] for a `start` of the wrong length or with non-finite entries;
/// [`MomError::Dynamics`] from the scene.
pub fn plan_reach(
    scene: &ReachingScene,
    rrt: &JointRrt,
    start: &[f64],
    params: &ReachingParams,
    rng: &mut ChaCha8Rng,
) -> Result<Option<PlannedReach>, MomError> {
    check_params(params)?;
    Ok(plan_with_attempts(scene, rrt, start, params, rng)?.0)
}

/// The planning loop of [`plan_reach`] and of every trajectory of [`generate_reaching_memory`]: IK goals
/// from seeds uniform in the box around the home pose, each tried with RRT-Connect from `start`, shortcut
/// and resampled. Returns the reach (or `None` after [`ReachingParams::max_goal_attempts`] seeds), the
/// seeds drawn and the plans that failed.
fn plan_with_attempts(
    scene: &ReachingScene,
    rrt: &JointRrt,
    start: &[f64],
    params: &ReachingParams,
    rng: &mut ChaCha8Rng,
) -> Result<(Option<PlannedReach>, usize, usize), MomError> {
    let tree = scene.tree();
    let (lower, upper) = (tree.lower_limits(), tree.upper_limits());
    let home = scene.home();
    let half = |j: usize| 0.5 * params.seed_spread * (upper[j] - lower[j]);
    let lo: Vec<f64> = (0..lower.len())
        .map(|j| (home[j] - half(j)).max(lower[j]))
        .collect();
    let hi: Vec<f64> = (0..upper.len())
        .map(|j| (home[j] + half(j)).min(upper[j]))
        .collect();
    let mut data = scene.data();
    let mut check_data = scene.data();
    let mut plan_failures = 0;
    for attempt in 1..=params.max_goal_attempts {
        let seed: Vec<f64> = (0..lo.len())
            .map(|j| rng.random_range(lo[j]..hi[j]))
            .collect();
        let Some((goal, side)) = goal_from_seed(scene, &seed, params, &mut data)? else {
            continue;
        };
        let margin = params.path_margin;
        let mut free = |q: &[f64]| scene.is_free(q, margin, &mut check_data).unwrap_or(false);
        let path = match rrt.plan(start, &goal, &mut free, rng) {
            Ok(p) => p,
            Err(MomError::JointPlanning(_)) => {
                plan_failures += 1;
                continue;
            }
            Err(e) => return Err(e),
        };
        let smooth = rrt.shortcut(&path, &mut free, rng);
        let knots = rrt.resample(&smooth, params.knots)?;
        return Ok((Some((knots, side)), attempt, plan_failures));
    }
    Ok((None, params.max_goal_attempts, plan_failures))
}

/// The IK goal from one seed, if it converges, is free and crosses the bar's plane.
fn goal_from_seed(
    scene: &ReachingScene,
    seed: &[f64],
    params: &ReachingParams,
    data: &mut KinematicsData,
) -> Result<Option<(Vec<f64>, BarSide)>, MomError> {
    let sol = match position_ik(
        scene.tree(),
        scene.hand_link(),
        scene.hand_point(),
        scene.target(),
        seed,
        &params.ik,
        data,
    ) {
        Ok(s) => s,
        Err(dynamics::DynamicsError::IkNotConverged { .. }) => return Ok(None),
        Err(e) => return Err(e.into()),
    };
    if !scene.is_free(&sol.q, params.goal_margin, data)? {
        return Ok(None);
    }
    Ok(scene.bar_side(&sol.q, data)?.map(|side| (sol.q, side)))
}

/// A point of an interaction mesh: fixed on a robot link (link frame) or in the world.
#[derive(Debug, Clone, PartialEq)]
pub enum MeshPoint {
    /// A point fixed on a link: the link index and the point in its frame.
    Robot {
        /// The link index (as [`dynamics::KinematicTree::link_index`]).
        link: usize,
        /// The point (link frame, m).
        point: Point3<f64>,
    },
    /// A point of the environment (world, m).
    World(Point3<f64>),
}

/// The points of the reaching scene's interaction mesh, with names.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshPoints {
    /// The points, robot ones first.
    pub points: Vec<(String, MeshPoint)>,
}

impl MeshPoints {
    /// The default mesh of the scene: on the robot, the origins of the torso, head, right shoulder (pitch
    /// and roll links), elbow and wrist links and the hand point; in the environment, the bar's two ends,
    /// its centre, the point of its axis in front of the target, and the target.
    ///
    /// # Errors
    /// [`MomError::InvalidParam`] if the scene's robot lacks one of these links (`torso`, `head`,
    /// `rightShoulderPitchLink`, `rightShoulderRollLink`, `rightElbowPitchLink`, `rightWristRollLink`).
    pub fn paper(scene: &ReachingScene) -> Result<Self, MomError> {
        let tree = scene.tree();
        let mut points = Vec::new();
        for (name, link) in [
            ("torso", "torso"),
            ("head", "head"),
            ("shoulder", "rightShoulderPitchLink"),
            ("upper arm", "rightShoulderRollLink"),
            ("elbow", "rightElbowPitchLink"),
            ("wrist", "rightWristRollLink"),
        ] {
            let l = tree
                .link_index(link)
                .ok_or_else(|| MomError::InvalidParam {
                    name: "scene",
                    reason: format!("the robot has no link `{link}`"),
                })?;
            points.push((
                name.to_owned(),
                MeshPoint::Robot {
                    link: l,
                    point: Point3::origin(),
                },
            ));
        }
        points.push((
            "hand".to_owned(),
            MeshPoint::Robot {
                link: scene.hand_link(),
                point: *scene.hand_point(),
            },
        ));
        let bar = scene.bar();
        let target = *scene.target();
        let axis = bar.b - bar.a;
        let t = ((target - bar.a).dot(&axis) / axis.norm_squared()).clamp(0.0, 1.0);
        for (name, p) in [
            ("bar end a", bar.a),
            ("bar end b", bar.b),
            (
                "bar centre",
                Point3::from((bar.a.coords + bar.b.coords) * 0.5),
            ),
            ("bar before target", bar.a + axis * t),
            ("target", target),
        ] {
            points.push((name.to_owned(), MeshPoint::World(p)));
        }
        Ok(Self { points })
    }

    /// Number of points `P`.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The points of every knot of the memory, `n x knots x P x 3` (C order), ready for
    /// [`traj_distance::InteractionMesh::features`].
    ///
    /// # Errors
    /// [`MomError::ShapeMismatch`] for a memory of another robot (`nq`) or a ragged one;
    /// [`MomError::InvalidParam`] for a link index outside the robot; [`MomError::Dynamics`] from the
    /// forward kinematics.
    pub fn of_memory(
        &self,
        scene: &ReachingScene,
        memory: &ReachingMemory,
    ) -> Result<Vec<f64>, MomError> {
        if memory.nq != scene.tree().nq() {
            return Err(MomError::ShapeMismatch {
                what: "memory joints per knot",
                expected: scene.tree().nq(),
                got: memory.nq,
            });
        }
        let n_knots = memory.len() * memory.knots;
        if memory.q.len() != n_knots * memory.nq {
            return Err(MomError::ShapeMismatch {
                what: "memory joint angles",
                expected: n_knots * memory.nq,
                got: memory.q.len(),
            });
        }
        self.of_configurations(scene, &memory.q)
    }

    /// The points of a sequence of configurations (`k x nq` joint angles, C order), `k x P x 3`.
    ///
    /// # Errors
    /// [`MomError::ShapeMismatch`] when `q` does not hold whole configurations of the scene's robot;
    /// [`MomError::InvalidParam`] for a link index outside the robot; [`MomError::Dynamics`] from the
    /// forward kinematics.
    pub fn of_configurations(
        &self,
        scene: &ReachingScene,
        q: &[f64],
    ) -> Result<Vec<f64>, MomError> {
        let tree = scene.tree();
        let nq = tree.nq();
        if nq == 0 || !q.len().is_multiple_of(nq) {
            return Err(MomError::ShapeMismatch {
                what: "joint angles (whole configurations)",
                expected: nq.max(1) * (q.len() / nq.max(1) + 1),
                got: q.len(),
            });
        }
        if let Some(bad) = self.points.iter().find_map(|(_, p)| match p {
            MeshPoint::Robot { link, .. } if *link >= tree.nlinks() => Some(*link),
            _ => None,
        }) {
            return Err(MomError::InvalidParam {
                name: "mesh point link",
                reason: format!("link {bad} of a robot with {} links", tree.nlinks()),
            });
        }
        let mut data = scene.data();
        let mut out = Vec::with_capacity(q.len() / nq * self.len() * 3);
        for q in q.chunks_exact(nq) {
            tree.forward_kinematics(q, &mut data)?;
            for (_, p) in &self.points {
                let w = match p {
                    MeshPoint::Robot { link, point } => data.poses()[*link] * point,
                    MeshPoint::World(w) => *w,
                };
                out.extend_from_slice(&[w.x, w.y, w.z]);
            }
        }
        Ok(out)
    }
}

/// The adjusted Rand index (Hubert and Arabie 1985) of two labellings of the same items: 1 for identical
/// partitions (whatever the label names), about 0 for independent ones, negative below chance. Two
/// partitions that are both trivial (one cluster each, or all singletons each) give 1.
///
/// ```
/// use memory_of_motion::reaching::adjusted_rand_index;
/// assert_eq!(adjusted_rand_index(&[0, 0, 1, 1], &[1, 1, 0, 0]).unwrap(), 1.0);
/// ```
///
/// # Errors
/// [`MomError::LabelCount`] when the labellings differ in length.
pub fn adjusted_rand_index(a: &[usize], b: &[usize]) -> Result<f64, MomError> {
    if a.len() != b.len() {
        return Err(MomError::LabelCount {
            labels: a.len(),
            solutions: b.len(),
        });
    }
    let relabel = |l: &[usize]| {
        let mut ids = std::collections::BTreeMap::new();
        let v: Vec<usize> = l
            .iter()
            .map(|x| {
                let next = ids.len();
                *ids.entry(*x).or_insert(next)
            })
            .collect();
        (v, ids.len())
    };
    let (a, ka) = relabel(a);
    let (b, kb) = relabel(b);
    let mut table = vec![0usize; ka * kb];
    for (x, y) in a.iter().zip(&b) {
        table[x * kb + y] += 1;
    }
    let c2 = |n: usize| (n * n.saturating_sub(1) / 2) as f64;
    let sum_ij: f64 = table.iter().map(|&n| c2(n)).sum();
    let sum_a: f64 = (0..ka)
        .map(|i| c2(table[i * kb..(i + 1) * kb].iter().sum()))
        .sum();
    let sum_b: f64 = (0..kb)
        .map(|j| c2((0..ka).map(|i| table[i * kb + j]).sum()))
        .sum();
    let total = c2(a.len());
    let expected = if total > 0.0 {
        sum_a * sum_b / total
    } else {
        0.0
    };
    let max = 0.5 * (sum_a + sum_b);
    if (max - expected).abs() < 1e-12 {
        return Ok(1.0);
    }
    Ok((sum_ij - expected) / (max - expected))
}

#[cfg(test)]
mod tests {
    use super::adjusted_rand_index;

    #[test]
    fn ari_of_known_cases() {
        // scikit-learn's documented examples.
        let ari = |a: &[usize], b: &[usize]| adjusted_rand_index(a, b).unwrap();
        assert_eq!(ari(&[0, 0, 1, 1], &[0, 0, 1, 1]), 1.0);
        assert_eq!(ari(&[0, 0, 1, 1], &[1, 1, 0, 0]), 1.0);
        assert!((ari(&[0, 0, 1, 2], &[0, 0, 1, 1]) - 0.571_428_571_428_571_4).abs() < 1e-12);
        assert!((ari(&[0, 0, 1, 1], &[0, 0, 1, 2]) - 0.571_428_571_428_571_4).abs() < 1e-12);
        assert_eq!(ari(&[0, 0, 0, 0], &[0, 1, 2, 3]), 0.0);
        assert!((ari(&[0, 0, 1, 1], &[0, 1, 0, 1]) + 0.5).abs() < 1e-12);
        assert!(adjusted_rand_index(&[0], &[0, 1]).is_err());
    }
}
